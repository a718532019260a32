"""Argument types and the controller options shared by the ``p15035`` subcommands."""

from __future__ import annotations

import argparse
import math

from ..control.autopilot import apply_model_design, AutopilotConfig, LAWS
from ..control.estimators import ESTIMATORS
from ..model.plant import get_model, MODELS
from ..model.references import parse_reference
from ..params.tables import CONTROLLER, PLANT_SIM, SURFACES


def floats(count: int | None):
    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in text.split(','))
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not a comma-separated list of numbers')
        if count is not None and len(values) != count:
            raise argparse.ArgumentTypeError(
                f'need {count} comma-separated numbers, got {len(values)}')
        if not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError('values must be finite')
        return values
    return parse


def reference(text: str):
    try:
        return parse_reference(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc))


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer')
    if value < 1:
        raise argparse.ArgumentTypeError('must be >= 1')
    return value


def finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number')
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError('must be finite')
    return value


def model(text: str) -> str:
    try:
        get_model(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc))
    return text


def nonneg_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer')
    if value < 0:
        raise argparse.ArgumentTypeError('must be >= 0')
    return value


def add_dask_arguments(p: argparse.ArgumentParser) -> None:
    """--workers and --scheduler (dask.distributed)."""
    p.add_argument('--workers', type=positive_int, default=1, metavar='N',
                   help='Dask workers on this machine (a LocalCluster when N > 1; default 1: '
                        'in this process, no Dask)')
    p.add_argument('--scheduler', default=None, metavar='ADDRESS',
                   help='run on an existing Dask cluster (tcp://host:port); overrides --workers')


def _default(name: str):
    """Return the default of a controller parameter (the node's table) for the CLI."""
    value = CONTROLLER[name].default
    return tuple(value) if isinstance(value, list) else value


def add_controller_arguments(p: argparse.ArgumentParser) -> None:
    """Options that define the controller and the simulated plant (defaults: the tables)."""
    p.add_argument('--law', choices=sorted(LAWS), default=_default('law'), help='control law')
    p.add_argument('--estimator', choices=ESTIMATORS, default=_default('estimator'),
                   help='state estimate the law runs on (true = full state)')
    p.add_argument('--model', type=model, default=_default('model'), metavar='NAME|FILE',
                   help=f'design and plant model: {", ".join(sorted(MODELS))} or a model '
                        'YAML written by p15035 identify')
    p.add_argument('--poles', type=floats(3), default=None, metavar='P1,P2,P3',
                   help=f'sliding poles (default {_default("sliding_poles")}, or those a '
                        'model file designs)')
    p.add_argument('--reference-poles', type=floats(4), default=None, metavar='P1,P2,P3,P4',
                   help='MR-SMC reference-model poles (default: the controller table, or '
                        'those a model file designs)')
    p.add_argument('--surface', choices=SURFACES, default=_default('surface'),
                   help='sliding-surface design (pole placement or LQ-optimal)')
    p.add_argument('--q', type=finite, default=None,
                   help=f'reaching rate q [1/s] (controller parameter q_per_s; default '
                        f'{_default("q_per_s")}, or a model file\'s design)')
    p.add_argument('--eps', type=finite, default=None,
                   help=f'switching gain eps (default {_default("eps")}, or a model '
                        "file's design)")
    p.add_argument('--phi-r', type=finite, default=None,
                   help=f'MR-SMC reaching pole (default {_default("phi_r")}, or a model '
                        "file's design)")
    p.add_argument('--de-filter-pole', type=finite, default=None,
                   help=f'dsmc-de disturbance-estimate filter pole (default '
                        f'{_default("de_filter_pole")}, or a model file\'s design)')
    p.add_argument('--process-var-deg2', type=finite, default=None,
                   help='Kalman process-noise variance [deg^2] (default: the controller table)')
    p.add_argument('--measurement-var-deg2', type=finite, default=None,
                   help='Kalman measurement-noise variance [deg^2] (default: the table)')
    # Offline studies run without a deflection limit unless asked (the node's is 25 deg).
    p.add_argument('--limit-deg', type=finite, default=math.inf,
                   help='per-elevon deflection limit [deg] (default none)')
    p.add_argument('--disturbance', type=finite, default=PLANT_SIM['disturbance_deg'].default,
                   metavar='DEG', help='constant matched disturbance on dD [deg]')
    p.add_argument('--noise', type=finite, default=PLANT_SIM['noise_deg'].default,
                   metavar='DEG', help='output noise standard deviation on phi and psi [deg]')
    p.add_argument('--seed', type=int, default=PLANT_SIM['seed'].default, help='noise seed')
    p.add_argument('--gain-scale', type=finite, default=PLANT_SIM['gain_scale'].default,
                   help='plant mismatch: elevon effectiveness multiplier')
    p.add_argument('--pole-scale', type=finite, default=PLANT_SIM['pole_scale'].default,
                   help='plant mismatch: continuous-equivalent pole multiplier')


_DESIGN_FLAGS = {'poles': ('sliding_poles', 'sliding_poles'),
                 'reference_poles': ('reference_poles', 'reference_poles'),
                 'q': ('q', 'q_per_s'), 'eps': ('eps', 'eps'), 'phi_r': ('phi_r', 'phi_r'),
                 'de_filter_pole': ('de_filter_pole', 'de_filter_pole')}
"""Flag -> (AutopilotConfig field, controller parameter whose default it has)."""


def config_from_args(args: argparse.Namespace) -> AutopilotConfig:
    """Build the AutopilotConfig from parsed controller options.

    The design of a model file (:func:`~p15035_autopilot.control.autopilot.apply_model_design`)
    fills every design field whose flag was not given; an explicit flag always wins.
    """
    given = {}
    for flag, (field, param) in _DESIGN_FLAGS.items():
        value = getattr(args, flag, None)
        if value is not None:
            given[field] = tuple(value) if isinstance(value, (list, tuple)) else value
    noise = {k: getattr(args, k) for k in ('process_var_deg2', 'measurement_var_deg2')
             if getattr(args, k, None) is not None}
    base = {field: _default(param) for field, param in _DESIGN_FLAGS.values()}
    base.update(given)
    config = AutopilotConfig(law=args.law, model=args.model, surface=args.surface,
                             estimator=args.estimator, elevon_limit_deg=args.limit_deg,
                             **base, **noise)
    return apply_model_design(config, explicit=given)
