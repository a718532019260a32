"""``p15035 simulate``: the closed loop offline, one run."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from .common import add_controller_arguments, config_from_args, floats, positive_int, reference
from ..model.references import parse_reference
from ..sim.simulation import DEFAULT_STEPS, DEFAULT_X0, PlantOptions, simulate, summary

DEFAULT_MRSMC_REFERENCE = 'square:10:20'


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add this subcommand to ``p15035``."""
    p = subparsers.add_parser('simulate', help='run the closed loop offline')
    add_controller_arguments(p)
    p.add_argument('--steps', type=positive_int, default=DEFAULT_STEPS,
                   help=f'samples at 5 Hz (default {DEFAULT_STEPS})')
    p.add_argument('--x0', type=floats(4), default=None, metavar='V1,V2,V3,V4',
                   help=f'initial state (default {",".join(map(str, DEFAULT_X0))} for '
                        'regulation, zeros for mrsmc)')
    p.add_argument('--reference', type=reference, default=None,
                   metavar='SHAPE:AMPLITUDE_DEG:PERIOD_S',
                   help=f'roll reference (default none; {DEFAULT_MRSMC_REFERENCE} for mrsmc)')
    p.add_argument('--out', type=Path, default=None, metavar='DIR',
                   help='write DIR/trajectory.csv')
    p.add_argument('--params', type=Path, default=None, metavar='FILE',
                   help='controller parameter file (ROS 2 format: config/controller.yaml, p15035 '
                        'tune output); its values replace the flags')
    p.add_argument('--json', action='store_true', help='print the summary as JSON')
    return p


def run(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    if args.params is not None:
        from ..params.files import read_params
        law, changes = read_params(args.params)
        config = config.with_changes(**changes, **({} if law is None else {'law': law}))
        args.law = config.law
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
