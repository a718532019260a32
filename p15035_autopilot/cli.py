"""The ``p15035`` command: offline simulation and the paper's figures.

Bad arguments print a usage line and exit 2 (argparse), never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys

from .autopilot import AutopilotConfig, LAWS
from .estimators import ESTIMATORS
from .parameters import CONTROLLER, PLANT_SIM, SURFACES
from .plant import get_model, model_design, MODELS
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
    p.add_argument('--poles', type=_floats(3), default=_default('sliding_poles'),
                   metavar='P1,P2,P3', help='sliding poles (default %(default)s)')
    p.add_argument('--reference-poles', type=_floats(4), default=None, metavar='P1,P2,P3,P4',
                   help='MR-SMC reference-model poles (default: the controller table, or '
                        'those a model file recommends)')
    p.add_argument('--surface', choices=SURFACES, default=_default('surface'),
                   help='sliding-surface design (pole placement or LQ-optimal)')
    p.add_argument('--q', type=_finite, default=_default('q_per_s'),
                   help='reaching rate q [1/s] (controller parameter q_per_s)')
    p.add_argument('--eps', type=_finite, default=_default('eps'), help='switching gain eps')
    p.add_argument('--phi-r', type=_finite, default=_default('phi_r'),
                   help='MR-SMC reaching pole')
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


def config_from_args(args: argparse.Namespace) -> AutopilotConfig:
    """Build the AutopilotConfig from parsed controller options.

    Poles left at their defaults take those a model file recommends (its ``design``).
    """
    design = model_design(args.model)
    poles = tuple(args.poles)
    if poles == _default('sliding_poles') and 'sliding_poles' in design:
        poles = tuple(design['sliding_poles'])
    reference_poles = args.reference_poles or tuple(design.get('reference_poles',
                                                               _default('reference_poles')))
    noise = {k: getattr(args, k) for k in ('process_var_deg2', 'measurement_var_deg2')
             if getattr(args, k, None) is not None}
    return AutopilotConfig(law=args.law, model=args.model, q=args.q, eps=args.eps,
                           sliding_poles=poles, surface=args.surface,
                           reference_poles=tuple(reference_poles),
                           phi_r=args.phi_r, estimator=args.estimator,
                           elevon_limit_deg=args.limit_deg, **noise)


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
    sim.add_argument('--json', action='store_true', help='print the summary as JSON')

    fig = sub.add_parser('figures', help="reproduce the paper's Fig. 3-7")
    fig.add_argument('--out', type=Path, required=True, metavar='DIR')

    mc = sub.add_parser('montecarlo', help='Monte Carlo robustness study over a scenario file')
    mc.add_argument('--scenario', type=Path, required=True, metavar='FILE',
                    help='scenario YAML (see config/scenarios/)')
    mc.add_argument('--runs', type=_positive_int, default=200, help='runs (default 200)')
    mc.add_argument('--laws', default='dsmc,mrsmc,dsmc-de,pid,lqr', metavar='LAW,LAW',
                    help=f'comma-separated laws from {sorted(LAWS)}')
    mc.add_argument('--out', type=Path, required=True, metavar='DIR',
                    help='write DIR/runs.csv, DIR/summary.md and box plots')
    mc.add_argument('--json', action='store_true', help='print the report as JSON on stdout')
    for module in _command_modules().values():
        module.add_parser(sub)
    return parser


def _command_modules() -> dict:
    """Subcommands that live in their own modules (add_parser/run pairs)."""
    from . import identify
    from .flight import fly
    return {'fly': fly, 'identify': identify}


def run_simulate(args: argparse.Namespace) -> int:
    config = config_from_args(args)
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
    from .montecarlo import montecarlo, parse_laws, terminal_stream
    from .scenarios import load_scenario
    laws = parse_laws(args.laws)
    scenario = load_scenario(args.scenario)
    result = montecarlo(scenario, args.runs, laws, args.out, progress=terminal_stream())
    if args.json:
        json.dump(result, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write('\n')
    else:
        print(f'{"law":8s} {"success":>8s}  ' + '  '.join(
            f'{m + " p50/p95":>30s}' for m in ('rms_tracking_error_deg', 'settling_time_s')))
        for law, entry in result['laws'].items():
            cells = []
            for m in ('rms_tracking_error_deg', 'settling_time_s'):
                q = entry[m]
                cells.append(f'{_fmt_opt(q["p50"]):>14s}/{_fmt_opt(q["p95"]):<15s}')
            print(f'{law:8s} {entry["success_rate"]:8.1%}  ' + '  '.join(cells))
        print(f'wrote {args.out / "runs.csv"}, {args.out / "summary.md"} and box plots')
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
        return run_figures(args)
    except ValueError as exc:
        # A design the core refuses (poles outside the unit circle, 1 - q*tau <= 0, ...).
        parser.error(str(exc))


if __name__ == '__main__':
    sys.exit(main())
