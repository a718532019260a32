"""(lr) How fast a refused controller ends: the executable alone, and ``ros2 launch``.

    unshare -n sh -c 'ip link set lo up && exec .venv/bin/python bench/launch_refusal.py'
    ... bench/launch_refusal.py --launch 'ros2' [--runs N] [--update-results]

Cases, each run ``--runs`` times in a fresh process (closed_loop.yaml as the launch gives
it, ``autostart``):

- ``law:=foo``: refused by the preflight (params/preflight.py) before rclpy, numpy and
  scipy are imported;
- ``q_per_s:=5.0``: refused by the node's own configure (the design's 1 - q*tau > 0),
  after every import; the time from its line to its exit is the exit path (the refusal
  exits at once: cli/entry.py ``refused``).

``--launch CMD``: also ``CMD launch p15035_autopilot closed_loop.launch.py law:=foo``
(CMD is your ``ros2``, with the package installed and sourced): its wall time, status,
its reason line and whether any process of its group is left. Issue 20's target:
non-zero within 5 s. Loopback only: run it in a private network namespace as above.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shlex
import signal
import statistics
import subprocess
import sys
import time

from common import add_results_option, update_results

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / 'config' / 'closed_loop.yaml'
TARGET_S = 5.0
ENV = {'ROS_DOMAIN_ID': '152', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
       'PYTHONUNBUFFERED': '1'}


def timed(argv: list[str]) -> tuple[float, float, int, list[str], bool]:
    """Run ``argv`` in its own group: (s to the last line, s to exit, status, lines, left)."""
    t0 = time.monotonic()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, **ENV}, start_new_session=True)
    lines, last = [], t0
    for line in proc.stdout:
        lines.append(line.rstrip())
        last = time.monotonic()
    proc.wait()
    end = time.monotonic()
    time.sleep(0.3)
    try:
        os.killpg(proc.pid, 0)
        left = True
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        left = False
    return last - t0, end - t0, proc.returncode, lines, left


def controller_case(extra: list[str], runs: int) -> dict:
    argv = [sys.executable, '-m', 'p15035_autopilot.cli.entry', 'controller', '--ros-args',
            '--params-file', str(SCENARIO), '-p', 'autostart:=true', *extra]
    out = [timed(argv) for _ in range(runs)]
    return {'exit': [o[1] for o in out], 'gap': [o[1] - o[0] for o in out],
            'status': {o[2] for o in out}, 'line': out[-1][3][-1] if out[-1][3] else '',
            'left': any(o[4] for o in out)}


def main() -> int:
    p = add_results_option(argparse.ArgumentParser(description=__doc__.split('\n')[0]))
    p.add_argument('--runs', type=int, default=5)
    p.add_argument('--launch', default='', help="your ros2 command (e.g. 'ros2')")
    a = p.parse_args()
    load0 = os.getloadavg()
    rows = []
    for name, extra in (('law:=foo (preflight)', ['-p', 'law:=foo']),
                        ('q_per_s:=5.0 (configure)', ['-p', 'law:=dsmc', '-p', 'q_per_s:=5.0'])):
        r = controller_case(extra, a.runs)
        rows.append(f'| controller {name} | {statistics.median(r["exit"]):.2f} | '
                    f'{max(r["exit"]):.2f} | {statistics.median(r["gap"]):.3f} | '
                    f'{sorted(r["status"])} | {"yes" if r["left"] else "none"} |')
        print(rows[-1], '\n   ', r['line'][:120], flush=True)
    if a.launch:
        cmd = shlex.split(a.launch) + ['launch', 'p15035_autopilot', 'closed_loop.launch.py',
                                       'law:=foo']
        out = [timed(cmd) for _ in range(a.runs)]
        walls = [o[1] for o in out]
        reason = next((t for t in out[-1][3] if 'Caught exception' in t), '')
        rows.append(f'| ros2 launch law:=foo | {statistics.median(walls):.2f} | '
                    f'{max(walls):.2f} | - | {sorted({o[2] for o in out})} | '
                    f'{"yes" if any(o[4] for o in out) else "none"} |')
        print(rows[-1], '\n   ', reason[:160], flush=True)
        worst = max(walls)
        print(f'target: non-zero within {TARGET_S:g} s: '
              f'{"met" if worst <= TARGET_S and all(o[2] for o in out) else "missed"}'
              f' (worst {worst:.2f} s)')
    load1 = os.getloadavg()
    load = f'load average {load0[0]:.1f} at the start, {load1[0]:.1f} at the end'
    print(load)
    body = ('`bench/launch_refusal.py` (issue 20): a refused controller, '
            f'{a.runs} runs each; times from process start [s].\n\n'
            '| case | median exit | worst exit | line -> exit | status | left |\n'
            '|---|---|---|---|---|---|\n' + '\n'.join(rows) + f'\n\n{load}.')
    update_results('(lr) Refused controller: exit time', body, update=a.update_results)
    return 0


if __name__ == '__main__':
    sys.exit(main())
