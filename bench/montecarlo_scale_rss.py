"""Wall time, CPU and memory of the whole ``p15035 montecarlo`` command at scale.

    .venv/bin/python bench/montecarlo_scale_rss.py [--runs 1000000] [--laws pid]
                                                   [--jobs N] [--update-results]

Runs the command of issue 19's first done-when line (robust scenario, the shipped tuned
parameters, runs.csv and summary.md, no figures) as a child process and samples its
process tree (the command and its local workers) every 0.2 s from /proc: the peak of
the summed RSS (pages shared by the forked workers counted once per process: an upper
bound) and of the summed PSS (shared pages split between them: what the tree really
holds). CPU is user + system of the tree (rusage of the waited children). The load
average is printed before and after: on this 2-core machine shared by several engineers
a wall time is only comparable at the same load. Targets: pid at most 30 s wall, under
500 MB; all seven tuned laws at most 4 minutes.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import resource
import subprocess
import sys
import tempfile
import threading
import time

from common import add_results_option, update_results, verdict

ROOT = Path(__file__).resolve().parents[1]
SEVEN = 'dsmc,dsmc-de,dsmc-hold,dsmc-kf,lqr,mrsmc,pid'


def _tree(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        try:
            for task in os.listdir(f'/proc/{p}/task'):
                todo.extend(int(c) for c in
                            Path(f'/proc/{p}/task/{task}/children').read_text().split())
        except OSError:
            pass
    return out


def _memory(pids: list[int]) -> tuple[int, int]:
    """Return (sum RSS, sum PSS) [B] of ``pids`` (smaps_rollup; vanished ones skipped)."""
    rss = pss = 0
    for p in pids:
        try:
            for line in Path(f'/proc/{p}/smaps_rollup').read_text().splitlines():
                if line.startswith('Rss:'):
                    rss += int(line.split()[1]) * 1024
                elif line.startswith('Pss:'):
                    pss += int(line.split()[1]) * 1024
        except OSError:
            pass
    return rss, pss


def run(runs: int, laws: str, jobs: int | None) -> dict:
    """Run the study once; return wall, CPU, peaks, worker count and loads."""
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, '-m', 'p15035_autopilot.cli.main', 'montecarlo', '--scenario',
               'config/scenarios/robust.yaml', '--runs', str(runs), '--params',
               'config/tuned/robust', '--laws', laws, '--out', tmp]
        if jobs is not None:
            cmd += ['--jobs', str(jobs)]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL)
        peak = {'rss': 0, 'pss': 0, 'procs': 0}

        def sample() -> None:
            while proc.poll() is None:
                pids = _tree(proc.pid)
                rss, pss = _memory(pids)
                peak['rss'], peak['pss'] = max(peak['rss'], rss), max(peak['pss'], pss)
                peak['procs'] = max(peak['procs'], len(pids))
                time.sleep(0.2)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        rc = proc.wait()
        wall = time.perf_counter() - t0
        sampler.join()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        size = (Path(tmp) / 'runs.csv').stat().st_size if rc == 0 else 0
    if rc != 0:
        raise SystemExit(f'the study failed (exit {rc})')
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {'wall': wall, 'cpu': cpu, **peak, 'csv_mb': size / 1e6, 'load0': load0,
            'load1': os.getloadavg()}


def _load(v) -> str:
    return '/'.join(f'{x:.1f}' for x in v)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--runs', type=int, default=1_000_000)
    p.add_argument('--laws', default='pid', help=f'laws, or "seven" ({SEVEN})')
    p.add_argument('--jobs', type=int, default=None, help="the command's --jobs (default its)")
    add_results_option(p)
    args = p.parse_args()
    laws = SEVEN if args.laws == 'seven' else args.laws
    r = run(args.runs, laws, args.jobs)
    n_laws = len(laws.split(','))
    target_s = 30.0 if n_laws == 1 else 240.0
    ok = r['wall'] <= target_s and r['pss'] < 500e6
    line = (f'{args.runs} runs x {n_laws} law(s) ({laws}), --jobs '
            f'{args.jobs or "default"} on {os.cpu_count()} CPUs ({r["procs"]} processes): '
            f'{r["wall"]:.1f} s wall, {r["cpu"]:.1f} s CPU, peak tree PSS '
            f'{r["pss"] / 1e6:.0f} MB (RSS summed {r["rss"] / 1e6:.0f} MB), runs.csv '
            f'{r["csv_mb"]:.0f} MB; load {_load(r["load0"])} -> {_load(r["load1"])}; target '
            f'<= {target_s:g} s{" and < 500 MB" if n_laws == 1 else ""}: {verdict(ok)}')
    print(line)
    update_results(f'(s2) Monte Carlo at scale, {n_laws} law(s), --jobs '
                   f'{args.jobs or "default"}', line, update=args.update_results)


if __name__ == '__main__':
    main()
