"""The flight demo's command line: jsbsim_sim, reference and controller over DDS.

See :mod:`p15035_autopilot.runners.flight_demo`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

from ..model.plant import get_model
from ..runners.flight_demo import DEFAULT_DOMAIN_ID, run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='python -m p15035_autopilot.cli.flight_demo',
        description='Fly the JSBSim X8 with jsbsim_sim, reference and controller over DDS '
                    '(lockstep), record MCAP, compare with the offline flight.')
    parser.add_argument('--model', required=True, metavar='FILE', help='design model YAML')
    parser.add_argument('--out', type=Path, default=Path('out/flight-demo'), metavar='DIR')
    parser.add_argument('--law', default='mrsmc', help='control law (default mrsmc)')
    parser.add_argument('--steps', type=int, default=300, help='samples at 5 Hz (default 300)')
    parser.add_argument('--turbulence', default='light',
                        choices=('none', 'light', 'moderate', 'severe'))
    parser.add_argument('--domain-id', type=int, default=DEFAULT_DOMAIN_ID,
                        help=f'ROS_DOMAIN_ID of the run (default {DEFAULT_DOMAIN_ID})')
    parser.add_argument('--timeout', type=float, default=180.0, metavar='S')
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error('--steps must be >= 1')
    if not 1 <= args.domain_id <= 101:
        parser.error('--domain-id must be in 1..101')
    try:
        get_model(args.model)
    except ValueError as exc:
        parser.error(str(exc))
    try:
        m = run(args.out, args.model, args.steps, args.domain_id, args.turbulence, args.law,
                args.timeout)
    except (OSError, ValueError) as exc:
        print(f'flight-demo: {exc}', file=sys.stderr)
        return 1
    for key, value in m.items():
        if key != 'messages_recorded':
            print(f'{key:40s} {value}')
    print(f'{"messages_recorded":40s} {json.dumps(m["messages_recorded"])}')
    return 1 if m['failed'] else 0


if __name__ == '__main__':
    sys.exit(main())
