"""Argument types and the controller options shared by the ``p15035`` subcommands."""

from __future__ import annotations

import argparse
import math

from ..control.autopilot import (apply_model_design, AutopilotConfig, LAWS,
                                 parameter_declarations)
from ..control.estimators import ESTIMATORS
from ..model.plant import get_model, MODELS
from ..model.references import parse_reference
from ..params.tables import CONTROLLER, PLANT_SIM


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


def flag(name: str) -> str:
    """Return the command-line flag of a parameter: ``q_per_s`` -> ``--q-per-s``."""
    return '--' + name.replace('_', '-')


def _parameter_type(d):
    if d.kind == 'float[]':
        return floats(d.length)
    if d.kind == 'float':
        return finite_or_inf if d.default == math.inf else finite
    if d.kind == 'int':
        return int
    return str


def finite_or_inf(text: str) -> float:
    """Parse a finite number or inf."""
    return math.inf if text.strip().lower() in ('inf', '+inf') else finite(text)


_SHARED_FLAGS = ('law', 'model', 'estimator', 'tau_s')


class _Renamed(argparse.Action):
    """A former flag: refused with the one that replaced it (not shown in --help)."""

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error(f'{option_string} renamed to {self.const}')


def add_controller_arguments(p: argparse.ArgumentParser) -> None:
    """Options that define the controller and the simulated plant.

    One flag per declared parameter (``--q-per-s``, ``--pid-kp-s``...), from the
    declarations (:func:`~p15035_autopilot.control.autopilot.parameter_declarations`);
    unset flags keep the declared defaults, or those a model file designs.
    """
    p.add_argument('--law', choices=sorted(LAWS), default=_default('law'), help='control law')
    p.add_argument('--estimator', choices=ESTIMATORS, default=_default('estimator'),
                   help='state estimate the law runs on (true = full state)')
    p.add_argument('--model', type=model, default=_default('model'), metavar='NAME|FILE',
                   help=f'design and plant model: {", ".join(sorted(MODELS))} or a model '
                        'YAML written by p15035 identify')
    group = p.add_argument_group('controller parameters (defaults: the declarations, or '
                                 "a model file's design)")
    for name, d in parameter_declarations().items():
        if name in _SHARED_FLAGS:
            continue
        unit = f' [{d.unit}]' if d.unit else ''
        default = list(d.default) if isinstance(d.default, tuple) else d.default
        group.add_argument(flag(name), dest=name, type=_parameter_type(d), default=None,
                           choices=d.choices,
                           metavar='V,V,...' if d.kind == 'float[]' else None,
                           help=f'{d.why}{unit}; {d.constraints() or "any"} '
                                f'(default {default})')
        for old in d.was:     # an exact match, so argparse does not take it as a prefix
            group.add_argument(flag(old), action=_Renamed, const=flag(name), nargs='?',
                               dest=f'_renamed_{old}', help=argparse.SUPPRESS)
    p.add_argument('--disturbance', type=finite, default=PLANT_SIM['disturbance_deg'].default,
                   metavar='DEG', help='constant matched disturbance on dD [deg]')
    p.add_argument('--noise', type=finite, default=PLANT_SIM['noise_deg'].default,
                   metavar='DEG', help='output noise standard deviation on phi and psi [deg]')
    p.add_argument('--seed', type=int, default=PLANT_SIM['seed'].default, help='noise seed')
    p.add_argument('--gain-scale', type=finite, default=PLANT_SIM['gain_scale'].default,
                   help='plant mismatch: elevon effectiveness multiplier')
    p.add_argument('--pole-scale', type=finite, default=PLANT_SIM['pole_scale'].default,
                   help='plant mismatch: continuous-equivalent pole multiplier')


def config_from_args(args: argparse.Namespace) -> AutopilotConfig:
    """Build the AutopilotConfig from parsed controller options.

    The design of a model file (:func:`~p15035_autopilot.control.autopilot.apply_model_design`)
    fills every law parameter whose flag was not given; an explicit flag always wins. A
    value the declarations refuse raises ValueError naming the condition.
    """
    given = {name: getattr(args, name) for name in parameter_declarations()
             if name not in _SHARED_FLAGS and getattr(args, name, None) is not None}
    config = AutopilotConfig.of(law=args.law, model=args.model, estimator=args.estimator,
                                **given)
    return apply_model_design(config, explicit=given)
