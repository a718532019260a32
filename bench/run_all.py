"""Run every benchmark in turn and refresh bench/RESULTS.md.

    .venv/bin/python bench/run_all.py

(a) step latency, (b) batch throughput vs python-control, (c) ROS latency, (d) lockstep
steps/s, (e) Monte Carlo wall time, (i) Monte Carlo scale and Dask, (j) tuning wall
time. A benchmark that cannot run (e.g. the ROS nodes are not installed) is reported and
the others still run.
"""

from pathlib import Path
import subprocess
import sys

HERE = Path(__file__).resolve().parent
SCRIPTS = ('step_latency.py', 'batch_throughput.py', 'ros_latency.py', 'lockstep.py',
           'montecarlo_wall.py', 'montecarlo_scale.py', 'tune_wall.py')


def main() -> int:
    failed = []
    for script in SCRIPTS:
        print(f'== {script}', flush=True)
        if subprocess.run([sys.executable, str(HERE / script)]).returncode != 0:
            failed.append(script)
    print(f'results: {HERE / "RESULTS.md"}')
    if failed:
        print(f'failed: {", ".join(failed)}', file=sys.stderr)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
