"""The MAVLink demo's command line: sim_vehicle, mavlink_bridge, controller, reference.

See :mod:`p15035_autopilot.runners.mavlink_demo`. SIGINT and SIGTERM are handled
before anything else is imported.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act of the program: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import argparse
import json
import math
from pathlib import Path
import sys

from ..runners.mavlink_demo import exit_now, run


def main(args=None) -> int:
    p = argparse.ArgumentParser(prog='mavlink_demo', description=__doc__.split('\n')[0])
    p.add_argument('--duration-s', type=float, default=45.0,
                   help='seconds of loop recorded, from the first roll sample (default 45)')
    p.add_argument('--out', type=Path, default=Path('out/mavlink'))
    p.add_argument('--law', default='mrsmc')
    p.add_argument('--output-mode', default='rc_override',
                   choices=('rc_override', 'do_set_actuator', 'actuator_control_target',
                            'servo'))
    p.add_argument('--reference', default='square:10:20')
    p.add_argument('--x0', help='initial plant state of sim_vehicle, e.g. 10,0,0,0')
    opts = p.parse_args(args)
    if not (math.isfinite(opts.duration_s) and opts.duration_s > 0):
        p.error('--duration-s must be > 0')
    try:
        report = run(opts.duration_s, opts.out, opts.law, opts.output_mode, opts.reference,
                     x0=opts.x0)
    except RuntimeError as exc:
        print(f'mavlink_demo: {exc}', file=sys.stderr)
        return 1
    print(json.dumps(report, indent=2))
    return 0


if __name__ == '__main__':
    exit_now(main())
