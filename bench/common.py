"""Shared helpers of the benchmarks: machine description and results sections.

Each benchmark prints its numbers and replaces its own ``## <title>`` section of a results
file, leaving the other sections as they were: ``out/bench/RESULTS.md`` by default, the
shipped ``bench/RESULTS.md`` only with ``--update-results``.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
import os
from pathlib import Path
import platform
import re
import sys
import tempfile

RESULTS = Path(__file__).resolve().parent / 'RESULTS.md'
OUT_RESULTS = Path(__file__).resolve().parents[1] / 'out' / 'bench' / 'RESULTS.md'
ORDER = ('(a)', '(b)', '(c)', '(d)', '(e)', '(f)', '(g)', '(h)', '(i)', '(j)', '(k)')


def machine() -> str:
    """One line describing the machine and the software."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    import numpy
    return (f'{cpu}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}, '
            f'Python {sys.version.split()[0]}, numpy {numpy.__version__}')


def add_results_option(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add ``--update-results``: write into bench/RESULTS.md instead of out/bench/."""
    p.add_argument('--update-results', action='store_true',
                   help=f'write the section into bench/RESULTS.md (default: {OUT_RESULTS})')
    return p


def update_results(title: str, body: str, *, update: bool = False) -> Path:
    """Replace (or add) the section ``## title`` of a results file with ``body``.

    Parameters
    ----------
    title : str
        Section title, e.g. ``(a) Controller step latency``.
    body : str
        Markdown of the section.
    update : bool
        Write into the shipped bench/RESULTS.md; otherwise into out/bench/RESULTS.md.

    Returns
    -------
    Path
        The file written.
    """
    path = RESULTS if update else OUT_RESULTS
    path.parent.mkdir(parents=True, exist_ok=True)
    text = path.read_text() if path.exists() else ''
    sections = dict(re.findall(r'^## (.+?)\n(.*?)(?=^## |\Z)', text, flags=re.S | re.M))
    stamp = datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')
    sections[title] = f'{body.rstrip()}\n\nMeasured {stamp} on: {machine()}\n\n'
    key = lambda t: (ORDER.index(t[:3]) if t[:3] in ORDER else len(ORDER), t)  # noqa: E731
    out = ['# Benchmark results', '',
           'Written by the scripts in bench/ with `--update-results` (see '
           'docs/benchmarks.md). Targets are reported beside the measurements, not asserted.',
           '']
    for t in sorted(sections, key=key):
        out.append(f'## {t}\n{sections[t].rstrip()}\n')
    fd, tmp = tempfile.mkstemp(prefix=f'.{path.name}.', dir=path.parent)
    with os.fdopen(fd, 'w') as f:
        f.write('\n'.join(out))
    os.replace(tmp, path)
    print(f'results: {path}')
    return path


def verdict(ok: bool) -> str:
    return 'meets target' if ok else 'misses target'


def series_parser(description: str, *, runs: int, domain_id: int) -> argparse.ArgumentParser:
    """Options of a benchmark run as series with 0, 2, ... busy processes beside it."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument('--runs', type=int, default=runs, help=f'runs per series (default {runs})')
    p.add_argument('--busy', type=int, nargs='*', default=[0, 2],
                   help='busy processes of each series (default: 0, then 2)')
    p.add_argument('--domain-id', type=int, default=domain_id)
    p.add_argument('--out', type=Path, default=None,
                   help='output root (default: a new temporary directory)')
    return add_results_option(p)


def parse_series(p: argparse.ArgumentParser, prefix: str) -> tuple[argparse.Namespace, Path]:
    """Parse and check the options of :func:`series_parser`; return them and the output root."""
    args = p.parse_args()
    if args.runs < 1 or any(b < 0 for b in args.busy):
        p.error('--runs must be >= 1 and --busy >= 0')
    root = args.out or Path(tempfile.mkdtemp(prefix=prefix))
    root.mkdir(parents=True, exist_ok=True)
    return args, root
