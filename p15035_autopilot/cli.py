"""The ``p15035`` command: offline simulation and the paper's figures.

Bad arguments print a usage line and exit 2 (argparse), never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys

from .autopilot import apply_model_design, AutopilotConfig, LAWS
from .estimators import ESTIMATORS
from .parameters import CONTROLLER, PLANT_SIM, SURFACES
from .plant import get_model, MODELS
from .references import parse_reference
from .simulation import DEFAULT_STEPS, DEFAULT_X0, PlantOptions, simulate, summary

DEFAULT_MRSMC_REFERENCE = 'square:10:20'


def _floats(count: int | None):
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


def _reference(text: str):
    try:
        return parse_reference(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc))


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer')
    if value < 1:
        raise argparse.ArgumentTypeError('must be >= 1')
    return value


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number')
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError('must be finite')
    return value


def _model(text: str) -> str:
    try:
        get_model(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc))
    return text


def _nonneg_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not an integer')
    if value < 0:
        raise argparse.ArgumentTypeError('must be >= 0')
    return value


def add_dask_arguments(p: argparse.ArgumentParser) -> None:
    """--workers and --scheduler (dask.distributed)."""
    p.add_argument('--workers', type=_positive_int, default=1, metavar='N',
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
    p.add_argument('--model', type=_model, default=_default('model'), metavar='NAME|FILE',
                   help=f'design and plant model: {", ".join(sorted(MODELS))} or a model '
                        'YAML written by p15035 identify')
    p.add_argument('--poles', type=_floats(3), default=None, metavar='P1,P2,P3',
                   help=f'sliding poles (default {_default("sliding_poles")}, or those a '
                        'model file designs)')
    p.add_argument('--reference-poles', type=_floats(4), default=None, metavar='P1,P2,P3,P4',
                   help='MR-SMC reference-model poles (default: the controller table, or '
                        'those a model file designs)')
    p.add_argument('--surface', choices=SURFACES, default=_default('surface'),
                   help='sliding-surface design (pole placement or LQ-optimal)')
    p.add_argument('--q', type=_finite, default=None,
                   help=f'reaching rate q [1/s] (controller parameter q_per_s; default '
                        f'{_default("q_per_s")}, or a model file\'s design)')
    p.add_argument('--eps', type=_finite, default=None,
                   help=f'switching gain eps (default {_default("eps")}, or a model '
                        "file's design)")
    p.add_argument('--phi-r', type=_finite, default=None,
                   help=f'MR-SMC reaching pole (default {_default("phi_r")}, or a model '
                        "file's design)")
    p.add_argument('--de-filter-pole', type=_finite, default=None,
                   help=f'dsmc-de disturbance-estimate filter pole (default '
                        f'{_default("de_filter_pole")}, or a model file\'s design)')
    p.add_argument('--process-var-deg2', type=_finite, default=None,
                   help='Kalman process-noise variance [deg^2] (default: the controller table)')
    p.add_argument('--measurement-var-deg2', type=_finite, default=None,
                   help='Kalman measurement-noise variance [deg^2] (default: the table)')
    # Offline studies run without a deflection limit unless asked (the node's is 25 deg).
    p.add_argument('--limit-deg', type=_finite, default=math.inf,
                   help='per-elevon deflection limit [deg] (default none)')
    p.add_argument('--disturbance', type=_finite, default=PLANT_SIM['disturbance_deg'].default,
                   metavar='DEG', help='constant matched disturbance on dD [deg]')
    p.add_argument('--noise', type=_finite, default=PLANT_SIM['noise_deg'].default,
                   metavar='DEG', help='output noise standard deviation on phi and psi [deg]')
    p.add_argument('--seed', type=int, default=PLANT_SIM['seed'].default, help='noise seed')
    p.add_argument('--gain-scale', type=_finite, default=PLANT_SIM['gain_scale'].default,
                   help='plant mismatch: elevon effectiveness multiplier')
    p.add_argument('--pole-scale', type=_finite, default=PLANT_SIM['pole_scale'].default,
                   help='plant mismatch: continuous-equivalent pole multiplier')


_DESIGN_FLAGS = {'poles': ('sliding_poles', 'sliding_poles'),
                 'reference_poles': ('reference_poles', 'reference_poles'),
                 'q': ('q', 'q_per_s'), 'eps': ('eps', 'eps'), 'phi_r': ('phi_r', 'phi_r'),
                 'de_filter_pole': ('de_filter_pole', 'de_filter_pole')}
"""Flag -> (AutopilotConfig field, controller parameter whose default it has)."""


def config_from_args(args: argparse.Namespace) -> AutopilotConfig:
    """Build the AutopilotConfig from parsed controller options.

    The design of a model file (:func:`~p15035_autopilot.autopilot.apply_model_design`)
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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='p15035', description='P15035 lateral autopilot: DSMC and MR-SMC, offline.')
    sub = parser.add_subparsers(dest='command', required=True)

    sim = sub.add_parser('simulate', help='run the closed loop offline')
    add_controller_arguments(sim)
    sim.add_argument('--steps', type=_positive_int, default=DEFAULT_STEPS,
                     help=f'samples at 5 Hz (default {DEFAULT_STEPS})')
    sim.add_argument('--x0', type=_floats(4), default=None, metavar='V1,V2,V3,V4',
                     help=f'initial state (default {",".join(map(str, DEFAULT_X0))} for '
                          'regulation, zeros for mrsmc)')
    sim.add_argument('--reference', type=_reference, default=None,
                     metavar='SHAPE:AMPLITUDE_DEG:PERIOD_S',
                     help=f'roll reference (default none; {DEFAULT_MRSMC_REFERENCE} for mrsmc)')
    sim.add_argument('--out', type=Path, default=None, metavar='DIR',
                     help='write DIR/trajectory.csv')
    sim.add_argument('--params', type=Path, default=None, metavar='FILE',
                     help='tuned-parameter file (p15035 tune); its law replaces --law')
    sim.add_argument('--json', action='store_true', help='print the summary as JSON')

    fig = sub.add_parser('figures', help="reproduce the paper's Fig. 3-7")
    fig.add_argument('--out', type=Path, required=True, metavar='DIR')

    mc = sub.add_parser('montecarlo', help='Monte Carlo robustness study over a scenario file')
    mc.add_argument('--scenario', type=Path, required=True, metavar='FILE',
                    help='scenario YAML (see config/scenarios/)')
    mc.add_argument('--runs', type=_positive_int, default=200, help='runs (default 200)')
    mc.add_argument('--laws', default='dsmc,mrsmc,dsmc-de,pid,lqr', metavar='LAW,LAW',
                    help=f'comma-separated laws from {sorted(LAWS)}')
    mc.add_argument('--seed', type=_nonneg_int, default=None,
                    help="seed of the draws (default: the scenario's; use another one for "
                         'held-out evaluation of tuned parameters)')
    mc.add_argument('--params', type=Path, default=None, metavar='FILE|DIR',
                    help='tuned parameters: one YAML file, or a directory of LAW.yaml files '
                         '(laws without a file fly the scenario defaults)')
    mc.add_argument('--out', type=Path, required=True, metavar='DIR',
                    help='write DIR/runs.csv and DIR/summary.md (and the figures)')
    add_dask_arguments(mc)
    mc.add_argument('--chunk-runs', type=_positive_int, default=None, metavar='N',
                    help='runs simulated together (default 1000; memory grows with it)')
    mc.add_argument('--figures', action='store_true',
                    help='also draw DIR/boxplots.png and DIR/pareto.png (about 1 s)')
    mc.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    for module in _command_modules().values():
        module.add_parser(sub)
    tn = sub.add_parser('tune', help='tune laws by one procedure on training draws')
    tn.add_argument('--scenario', type=Path, required=True, metavar='FILE',
                    help='scenario YAML whose draws the laws are tuned on')
    tn.add_argument('--laws', default='dsmc,mrsmc,dsmc-de,pid,lqr', metavar='LAW,LAW',
                    help='comma-separated laws to tune')
    tn.add_argument('--budget', type=_positive_int, default=200, metavar='N',
                    help='objective evaluations per law (default 200)')
    tn.add_argument('--train-runs', type=_positive_int, default=300, metavar='N',
                    help='training runs per evaluation (default 300)')
    tn.add_argument('--seed', type=_nonneg_int, default=None,
                    help="training seed (default: the scenario's; keep it apart from the "
                         'evaluation seed)')
    tn.add_argument('--out', type=Path, required=True, metavar='DIR',
                    help='write DIR/LAW.yaml per law and DIR/tune.json')
    add_dask_arguments(tn)
    tn.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    return parser


def _command_modules() -> dict:
    """Subcommands that live in their own modules (add_parser/run pairs)."""
    from . import identify
    from .flight import fly
    return {'fly': fly, 'identify': identify}


def run_simulate(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    if args.params is not None:
        from .tuned import read_params
        law, changes = read_params(args.params)
        config = config.with_changes(law=law, **changes)
        args.law = law
    tracking = args.law == 'mrsmc'
    reference = args.reference or parse_reference(
        DEFAULT_MRSMC_REFERENCE if tracking else 'none')
    x0 = args.x0 if args.x0 is not None else (None if tracking else DEFAULT_X0)
    plant = PlantOptions(model=args.model, disturbance_deg=args.disturbance,
                         noise_deg=args.noise, seed=args.seed, gain_scale=args.gain_scale,
                         pole_scale=args.pole_scale)
    result = simulate(config, steps=args.steps, x0=x0, reference=reference, plant=plant)
    report = summary(result)
    report['reference'] = f'{reference.shape}:{reference.amplitude_deg:g}:{reference.period_s:g}'
    report['disturbance_deg'] = args.disturbance
    report['noise_deg'] = args.noise
    if args.out is not None:
        report['trajectory_csv'] = str(result.write_csv(args.out / 'trajectory.csv'))
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        sys.stdout.write('\n')
    else:
        for key, value in report.items():
            print(f'{key:28s} {value}')
    return 0


def run_figures(args: argparse.Namespace) -> int:
    from .figures import paper_figures
    for path in paper_figures(args.out):
        print(path)
    return 0


def run_montecarlo(args: argparse.Namespace) -> int:
    from .montecarlo import (close_client, DEFAULT_CHUNK_RUNS, montecarlo, open_client,
                             parse_laws)
    from .scenarios import load_scenario
    from .tuned import load_params
    laws = parse_laws(args.laws)
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    params, sources = load_params(args.params, laws) if args.params else ({}, {})
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)
    try:
        result = montecarlo(scenario, args.runs, laws, args.out, params=params,
                            sources=sources, figures=args.figures,
                            chunk_runs=args.chunk_runs or DEFAULT_CHUNK_RUNS, client=client,
                            progress=sys.stderr.isatty())
    finally:
        close_client(client)
    if args.json:
        json.dump(result, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write('\n')
    else:
        print(f'{"law":10s} {"success [95 % CI]":>24s}  ' + '  '.join(
            f'{m + " p50/p95":>30s}' for m in ('rms_tracking_error_deg', 'total_variation_deg')))
        for law, entry in result['laws'].items():
            cells = []
            for m in ('rms_tracking_error_deg', 'total_variation_deg'):
                q = entry[m]
                cells.append(f'{_fmt_opt(q["p50"]):>14s}/{_fmt_opt(q["p95"]):<15s}')
            lo, hi = entry['success_ci95']
            print(f'{law:10s} {entry["success_rate"]:7.1%} [{lo:6.1%}, {hi:6.1%}]  '
                  + '  '.join(cells))
        print(f'wrote {args.out / "runs.csv"}, {args.out / "summary.md"}'
              + (', boxplots.png and pareto.png' if args.figures else ''))
    return 0


def run_tune(args: argparse.Namespace) -> int:
    from .montecarlo import close_client, open_client, parse_laws
    from .scenarios import load_scenario
    from .tune import tune
    laws = parse_laws(args.laws)
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    client = None
    if args.scheduler or args.workers > 1:
        client = open_client(args.workers, args.scheduler)
    try:
        report = tune(scenario, laws, args.out, budget=args.budget,
                      train_runs=args.train_runs, client=client,
                      scenario_path=str(args.scenario))
    finally:
        close_client(client)
    if args.json:
        json.dump(report, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write('\n')
    else:
        for law, r in report['laws'].items():
            t, s0 = r['training'], r['start']['training']
            print(f'{law:10s} J {s0["objective"]:8.4g} -> {t["objective"]:8.4g}  success '
                  f'{s0["success_rate"]:6.1%} -> {t["success_rate"]:6.1%}  '
                  f'{r["evaluations"]} evaluations, {r["seconds"]:.1f} s  {r["file"]}')
        print(f'total {report["seconds"]:.1f} s; wrote {args.out / "tune.json"}')
    return 0


def _fmt_opt(v) -> str:
    return 'inf' if v is None else f'{v:.4g}'


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == 'simulate':
            return run_simulate(args)
        if args.command == 'montecarlo':
            return run_montecarlo(args)
        extra = _command_modules()
        if args.command in extra:
            return extra[args.command].run(args)
        if args.command == 'tune':
            return run_tune(args)
        return run_figures(args)
    except ValueError as exc:
        # A design the core refuses (poles outside the unit circle, 1 - q*tau <= 0, ...).
        parser.error(str(exc))
    except RuntimeError as exc:
        # A Dask scheduler that cannot be reached (SchedulerError): one line, exit 2.
        from .montecarlo import SchedulerError
        if not isinstance(exc, SchedulerError):
            raise
        print(f'{parser.prog}: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
