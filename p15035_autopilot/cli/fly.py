"""``p15035 fly``: fly the JSBSim flying wing with a lateral law."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys

from .common import add_controller_arguments, config_from_args, finite, model, reference
from ..control.autopilot import AutopilotConfig
from ..flight.aircraft import Aircraft, find_aircraft
from ..flight.fly import figures, flight_variances, fly, metrics, write_prior
from ..flight.jsbsim_plant import TURBULENCE
from ..model.plant import check_qualified, get_model
from ..model.rates import check_rate
from ..system.files import atomic_write

PAPER_RATE_HZ = 5.0


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``fly`` to the p15035 subcommands."""
    p = subparsers.add_parser('fly', help='fly the JSBSim flying wing with a lateral law')
    add_controller_arguments(p)
    for action in p._actions:
        if action.dest == 'model':
            action.type = _model_or_prior
            action.default = 'prior'
            action.help = ("design model: prior (the aircraft's first-principles model, "
                           'default), printed, factored or a model YAML from p15035 identify')
    p.add_argument('--aircraft', default='x8',
                   help='aircraft name or ROOT/aircraft/NAME/NAME.xml (default x8)')
    p.add_argument('--reference', type=reference, default=None,
                   metavar='SHAPE:AMPLITUDE_DEG:PERIOD_S', help='roll reference (default none)')
    p.add_argument('--turbulence', choices=list(TURBULENCE), default='none',
                   help='MIL-F-8785C / Tustin turbulence level')
    # Refused by the parser, before the prior model is designed and written into --out.
    p.add_argument('--duration-s', type=_positive, default=60.0, help='flight time [s]')
    p.add_argument('--fdm-rate-hz', type=_positive, default=100.0, help='JSBSim rate [Hz]')
    p.add_argument('--rate-hz', type=finite, default=None,
                   help="loop rate [Hz], 5..100 (default: the model file's; 5 for prior); "
                        'a multiple of it must be the FDM rate')
    p.add_argument('--excite', default='none', metavar='KIND[:AMP_DEG[:HOLD]]',
                   help='excitation on dD: none, prbs or 3211 (default amplitude 3 deg)')
    p.add_argument('--excite-seed', type=int, default=0, help='PRBS seed')
    p.add_argument('--params', type=Path, default=None, metavar='FILE|DIR',
                   help='tuned parameters: a LAW.yaml (its law replaces --law) or a '
                        "directory of them (--law's file, e.g. config/tuned/battery)")
    p.add_argument('--disturbances', type=Path, default=None, metavar='SCENARIO',
                   help="fly a scenario's disturbance profiles (matched) and elevon fault, "
                        'as drawn for run --seed of that scenario')
    p.add_argument('--out', type=Path, required=True, metavar='DIR',
                   help='write DIR/trajectory.csv, DIR/metrics.json and figures')
    p.add_argument('--allow-unqualified-model', action='store_true',
                   help='fly a model file without passing identification figures '
                        '(p15035 identify --force)')
    p.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    p.add_argument('--json', action='store_true', help='print the metrics as JSON')
    return p


def _positive(text: str) -> float:
    value = finite(text)
    if not value > 0:
        raise argparse.ArgumentTypeError('must be > 0')
    return value


def _model_or_prior(text: str) -> str:
    if text == 'prior':
        return text
    return model(text)


def flight_config(args: argparse.Namespace, aircraft: Aircraft) -> AutopilotConfig:
    """Build the AutopilotConfig of ``p15035 fly`` from its arguments (see the CLI help)."""
    rate_hz = getattr(args, 'rate_hz', None)
    if args.model == 'prior':
        tau_s = check_rate(PAPER_RATE_HZ if rate_hz is None else rate_hz)
        args.model = str(write_prior(aircraft, args.out / 'prior_model.yaml', tau_s))
    elif rate_hz is not None:
        tau_s, model_tau_s = check_rate(rate_hz), get_model(args.model).tau_s
        if not math.isclose(tau_s, model_tau_s):
            raise ValueError(f'--rate-hz {rate_hz:g}: the model {args.model} is at '
                             f'{1.0 / model_tau_s:g} Hz (identify the log with --rate-hz '
                             f'{rate_hz:g})')
    check_qualified(args.model, getattr(args, 'allow_unqualified_model', False))
    config = config_from_args(args)
    # The flight's Kalman variances (per sample of the loop's period) unless given on the
    # command line; applied over a tuned set too: they describe the aircraft's attitudes
    # and disturbances, a set's the plant it was tuned on (FLIGHT_DISTURBANCE_VAR_DEG2 in
    # flight/fly.py says what that cost).

    def variances(law):
        return {k: (v if getattr(args, k) is None else getattr(args, k))
                for k, v in flight_variances(config.tau_s, law).items()}
    config = config.with_changes(**variances(config.law))
    if getattr(args, 'params', None) is not None:
        from ..params.files import load_params, ParamsError, read_params
        if args.params.is_dir():
            params, _ = load_params(args.params, [config.law])
            if config.law not in params:
                raise ParamsError(f'{args.params}: no {config.law}.yaml')
            changes = params[config.law]
        else:
            law, changes = read_params(args.params)
            config = config.with_changes(law=law)
        # A tuned set is complete: the aircraft's PID gains do not replace it.
        return config.with_changes(**{**changes, **variances(config.law)})
    if config.law == 'pid':
        defaults = AutopilotConfig()
        # The aircraft's PID gains unless the user chose others.
        changes = {k: v for k, v in aircraft.operating.pid.items()
                   if getattr(config, k) == getattr(defaults, k)}
        config = config.with_changes(**changes)
    return config


def run(args: argparse.Namespace) -> int:
    """Run ``p15035 fly``; 0 on a completed flight (diverged or not)."""
    from ..model.references import parse_reference
    from ..flight.excitation import parse_excitation
    aircraft = find_aircraft(args.aircraft)
    config = flight_config(args, aircraft)
    excitation = parse_excitation(args.excite, args.excite_seed, config.tau_s)
    reference = args.reference or parse_reference('none')
    profiles, fault = (), None
    if args.disturbances is not None:
        from ..sim.scenarios import load_scenario
        drawn = load_scenario(args.disturbances).sample_plants(1, start=max(args.seed, 0))[0]
        profiles, fault = drawn.disturbances, drawn.fault
    flight = fly(aircraft, config, reference, duration_s=args.duration_s,
                 turbulence=args.turbulence, seed=args.seed, excitation=excitation,
                 fdm_rate_hz=args.fdm_rate_hz, disturbances=profiles, fault=fault)
    report = metrics(flight)
    report['excitation'] = args.excite
    report['params'] = None if args.params is None else str(args.params)
    report['disturbances'] = [repr(p) for p in profiles]
    report['fault'] = None if fault is None else repr(fault)
    report['trajectory_csv'] = str(flight.write_csv(args.out / 'trajectory.csv'))
    if not args.no_figures:
        report['figures'] = [str(p) for p in figures(flight, args.out)]
    atomic_write(args.out / 'metrics.json', json.dumps(report, indent=2) + '\n')
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        sys.stdout.write('\n')
    else:
        for key, value in report.items():
            print(f'{key:24s} {value}')
    return 0
