"""The main job's command line: plant_sim, reference, controller and recorder over DDS.

    python -m p15035_autopilot.cli.closed_loop --out out/closed_loop

See :mod:`p15035_autopilot.runners.closed_loop` for what it runs and checks. SIGINT and
SIGTERM are handled before anything else is imported.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act of the program: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import argparse
import json
from pathlib import Path
import sys

from ..runners.closed_loop import bag_metrics, DEFAULT_DOMAIN_ID, exit_now, run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='python -m p15035_autopilot.cli.closed_loop',
        description='Run plant_sim, reference and controller over DDS (MR-SMC, lockstep), '
                    'record MCAP, write figures and metrics.')
    parser.add_argument('--out', type=Path, default=Path('out/closed_loop'), metavar='DIR')
    parser.add_argument('--steps', type=int, default=400, help='samples at 5 Hz (default 400)')
    parser.add_argument('--domain-id', type=int, default=DEFAULT_DOMAIN_ID,
                        help=f'ROS_DOMAIN_ID of the run (default {DEFAULT_DOMAIN_ID})')
    parser.add_argument('--timeout', type=float, default=120.0, metavar='S',
                        help='give up after this many seconds of wall time')
    parser.add_argument('--foxglove', type=int, nargs='?', const=8765, default=None,
                        metavar='PORT', help='live view: a Foxglove WebSocket server on '
                        'ws://127.0.0.1:PORT (default 8765) streaming the loop topics')
    parser.add_argument('--foxglove-wait', action='store_true',
                        help='with --foxglove: step 0 waits (within --timeout) until a '
                        'WebSocket client has subscribed to imu and elevons')
    parser.add_argument('--from-bag', type=Path, metavar='DIR',
                        help='only compute the metrics of a recording (a bag directory of '
                        'the recorder node, e.g. from the launch file) against simulate')
    parser.add_argument('--namespace', default='', help='namespace of the recorded topics '
                        '(with --from-bag)')
    args = parser.parse_args(argv)
    if args.from_bag is not None:
        if not args.from_bag.is_dir() or not any(args.from_bag.glob('*.mcap')):
            parser.error(f'--from-bag {args.from_bag}: not a bag directory with an .mcap file')
        m = bag_metrics(args.from_bag, args.steps, args.namespace)
        print(json.dumps({k: v for k, v in m.items() if k != 'messages_recorded'}, indent=2))
        ok = m['lockstep_equal'] and m['steps_recorded_imu'] == m['steps_recorded_elevons'] \
            == m['steps']
        return 0 if ok else 1
    if args.foxglove is not None and not 0 <= args.foxglove <= 65535:
        parser.error('--foxglove PORT must be in 0..65535')
    if args.foxglove_wait and args.foxglove is None:
        parser.error('--foxglove-wait needs --foxglove')
    if args.steps < 1:
        parser.error('--steps must be >= 1')
    if not 0 <= args.domain_id <= 101:
        parser.error('--domain-id must be in 0..101')
    try:
        m = run(args.out, args.steps, args.domain_id, args.timeout, args.foxglove,
                args.foxglove_wait)
    except (OSError, ValueError) as exc:
        from ..system.files import is_output_error, output_error
        print(f'closed-loop: {output_error(exc) if is_output_error(exc) else exc}',
              file=sys.stderr)
        return 1
    if 'stopped' in m:
        print(f'closed-loop: {m["stopped"]}; nodes stopped (exit codes {m["exit_codes"]}, '
              f'left running: {m["left_running"]}); recording finished in {m["bag"]}')
        return 0
    if 'logs' in m and 'steps' not in m:  # failed before any metrics: one line
        print(f'closed-loop: {"; ".join(m["failed"])} (node logs in '
              f'{Path(next(iter(m["logs"].values()))).parent})' if m['logs'] else
              f'closed-loop: {"; ".join(m["failed"])}', file=sys.stderr)
        return 1
    shown = {k: v for k, v in m.items() if k != 'messages_recorded'}
    for key, value in shown.items():
        print(f'{key:38s} {value}')
    print(f'{"messages_recorded":38s} {json.dumps(m.get("messages_recorded", {}))}')
    print(f'metrics written to {args.out / "metrics.json"}')
    return 1 if m['failed'] else 0


if __name__ == '__main__':
    exit_now(main())
