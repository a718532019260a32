"""Run every benchmark in turn; their sections go to out/bench/RESULTS.md.

    .venv/bin/python bench/run_all.py                    # writes out/bench/RESULTS.md
    .venv/bin/python bench/run_all.py --update-results   # refreshes bench/RESULTS.md

(a) step latency, (b) batch throughput vs python-control, (c) ROS latency, (d) lockstep
steps/s, (e) Monte Carlo wall time, (i) Monte Carlo scale and Dask, (j) tuning wall
time. A benchmark that cannot run (e.g. the ROS nodes are not installed) is reported and
the others still run.
"""

import argparse
from pathlib import Path
import subprocess
import sys

from common import add_results_option, OUT_RESULTS, RESULTS

HERE = Path(__file__).resolve().parent
SCRIPTS = ('step_latency.py', 'batch_throughput.py', 'ros_latency.py', 'lockstep.py',
           'montecarlo_wall.py', 'montecarlo_scale.py', 'tune_wall.py')


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    args = p.parse_args()
    extra = ['--update-results'] if args.update_results else []
    failed = []
    for script in SCRIPTS:
        print(f'== {script}', flush=True)
        if subprocess.run([sys.executable, str(HERE / script), *extra]).returncode != 0:
            failed.append(script)
    print(f'results: {RESULTS if args.update_results else OUT_RESULTS}')
    if failed:
        print(f'failed: {", ".join(failed)}', file=sys.stderr)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
