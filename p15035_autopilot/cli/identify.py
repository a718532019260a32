"""``p15035 identify``: fit the paper's model form to a flight log."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from msg_adapters.flight_logs import load_log

from .common import finite, positive_int
from ..model.plant import check_designable, model_design
from ..study.identify import (comparison_plot, identify, MIN_HELD_OUT_ROLL_VAF_PERCENT,
                              qualification, STRUCTURES, write_model)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``identify`` to the p15035 subcommands."""
    p = subparsers.add_parser('identify', help="fit the paper's model form to a flight log")
    p.add_argument('--log', type=Path, required=True, metavar='FILE',
                   help='trajectory CSV, MCAP recording, PX4 .ulg or ArduPilot .bin')
    p.add_argument('--out', type=Path, required=True, metavar='FILE',
                   help='model YAML to write (usable as --model FILE)')
    p.add_argument('--order', type=positive_int, default=4, help='model order (default 4)')
    p.add_argument('--rate-hz', type=finite, default=5.0, help='sample rate (default 5)')
    p.add_argument('--structure', choices=STRUCTURES, default='paper',
                   help='paper: the printed shape, phi = g z^2 (z - p0), psi = z^2 (m1 z + m2), '
                        'p0 the heading pole (default); heading: p0 cancelled in roll, other '
                        'numerator terms free; free: all free')
    p.add_argument('--validation-fraction', type=finite, default=0.3,
                   help='held-out tail of the log (default 0.3)')
    p.add_argument('--elevon-range-deg', type=finite, default=25.0,
                   help='ULog/DataFlash: deflection at full servo travel [deg]')
    p.add_argument('--elevon-channels', default='1,2', metavar='LEFT,RIGHT',
                   help='ULog/DataFlash: servo outputs of the left and right elevon (1-based)')
    p.add_argument('--force', action='store_true',
                   help='write a model that fails the quality gates (held-out roll VAF >= '
                        f'{MIN_HELD_OUT_ROLL_VAF_PERCENT:g} %%, excitation, gain, poles), with '
                        'the figures and a warning in the file; the controller and fly refuse '
                        'it unless allow_unqualified_model')
    p.add_argument('--json', action='store_true', help='print the report as JSON')
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``p15035 identify``."""
    try:
        left, right = (int(c) for c in args.elevon_channels.split(','))
    except ValueError:
        raise ValueError('--elevon-channels must be two integers LEFT,RIGHT') from None
    options = {}
    if args.log.suffix.lower() in ('.ulg', '.bin', '.log'):
        options = {'channels': (left, right), 'range_deg': args.elevon_range_deg}
    log = load_log(args.log, args.rate_hz, **options)
    import numpy as np
    import warnings
    with warnings.catch_warnings(), np.errstate(all='ignore'):
        # A garbage log (an input scaled by 1e300) overflows: the gates below say so.
        warnings.simplefilter('ignore', RuntimeWarning)
        result = identify(log, args.order, args.rate_hz, args.validation_fraction,
                          name=args.out.stem, structure=args.structure)
    report = result.report
    try:
        check_designable(result.model, where='identified model')
        report['designable'] = True
    except ValueError as exc:
        report['designable'] = False
        report['refused'] = str(exc)
    gates = report['qualification'] = qualification(result)
    if not gates['qualified']:
        if not args.force:
            print(f'p15035 identify: refused: {gates["failed"][0]}'
                  + (f' (and {len(gates["failed"]) - 1} more)' if len(gates['failed']) > 1
                     else '') + '; nothing written (--force writes it with a warning)',
                  file=sys.stderr)
            return 2
        gates['warning'] = ('written with --force although it failed its gates: '
                            + '; '.join(gates['failed']))
        print(f'p15035 identify: warning: {gates["warning"]}', file=sys.stderr)
    report['model_yaml'] = str(write_model(result, args.out))
    report['design'] = model_design(report['model_yaml'])
    report['plot'] = str(comparison_plot(result, args.out.with_suffix('.png')))
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        sys.stdout.write('\n')
    else:
        held = report['held_out']
        print(f'held-out VAF  phi {held["phi"]["vaf_percent"]:.2f} %  '
              f'psi {held["psi"]["vaf_percent"]:.2f} %')
        print(f'held-out fit  phi {held["phi"]["fit_percent"]:.2f} %  '
              f'psi {held["psi"]["fit_percent"]:.2f} %')
        print(f'poles         {report["poles"]}')
        print(f'DC gains      {report["dc_gains"]}')
        print(f'wrote {report["model_yaml"]} and {report["plot"]}')
    return 0
