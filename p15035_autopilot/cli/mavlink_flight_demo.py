"""The MAVLink flight demo's command line: JSBSim sim_vehicle <-> MAVLink <-> ROS 2 controller.

See :mod:`p15035_autopilot.runners.mavlink_flight`. SIGINT and SIGTERM are handled
before anything else is imported. Exit 0 when every process exited 0 and the chain's
roll RMS is within 15 % of ``p15035 fly``'s; 1 otherwise (the report says which).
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

from .common import _default, model
from ..flight.jsbsim_plant import TURBULENCE
from ..runners.mavlink_demo import exit_now


def main(args=None) -> int:
    p = argparse.ArgumentParser(prog='mavlink_flight_demo', description=__doc__.split('\n')[0])
    p.add_argument('--model', type=model, required=True, metavar='FILE',
                   help='design model (p15035 identify); its rate is the loop rate')
    p.add_argument('--law', default=_default('law'),
                   help=f'control law (default: the controller\'s, {_default("law")})')
    p.add_argument('--turbulence', choices=list(TURBULENCE), default='light')
    p.add_argument('--seed', type=int, default=1, help='turbulence seed (default 1)')
    p.add_argument('--duration-s', type=float, default=120.0,
                   help='seconds of loop recorded (default 120)')
    p.add_argument('--reference', default='square:15:20')
    p.add_argument('--output-mode', default='rc_override',
                   choices=('rc_override', 'do_set_actuator', 'actuator_control_target',
                            'servo'))
    p.add_argument('--out', type=Path, default=Path('out/mavlink-flight'))
    opts = p.parse_args(args)
    if not (math.isfinite(opts.duration_s) and opts.duration_s > 0):
        p.error('--duration-s must be > 0')
    from ..runners.mavlink_flight import run
    try:
        report = run(opts.model, opts.out, law=opts.law, turbulence=opts.turbulence,
                     seed=opts.seed, duration_s=opts.duration_s, reference=opts.reference,
                     mode=opts.output_mode)
    except (RuntimeError, ValueError) as exc:
        print(f'mavlink_flight_demo: {exc}', file=sys.stderr)
        return 1
    print(json.dumps(report, indent=2))
    bad = {k: v for k, v in report['exit_codes'].items() if v != 0}
    if bad:
        print(f'mavlink_flight_demo: processes exited non-zero: {bad}', file=sys.stderr)
        return 1
    if not report['within_tolerance']:
        print(f'mavlink_flight_demo: roll RMS {report.get("rms_error_deg")} deg is not within '
              f'{report["tolerance"]:.0%} of p15035 fly\'s '
              f'{report["fly"]["rms_tracking_error_deg"]} deg', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    exit_now(main())
