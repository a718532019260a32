"""Write the study tables of docs/study.md from ``p15035 montecarlo --json`` reports.

    .venv/bin/python tools/study_table.py --tuned out/study/tuned.json \
        --paper out/study/paper.json [--scenario NAME=FILE.json ...] [--stdout]

Markdown tables: for every law the paper-parameter and the tuned result side by side
(success rate with its 95 % Wilson interval, P50 / P95 of the headline metrics), for
every law whether it wins or loses against the tuned PID and LQR on each metric (lower
is better; success higher is better; a tie within the intervals is said to be one), and
with ``--scenario`` every law on each harder scenario. Each table replaces the lines
between ``<!-- study-table:NAME:begin -->`` and ``<!-- study-table:NAME:end -->`` in
docs/study.md (NAME: robust, verdicts, harder); ``--stdout`` prints them instead.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import re
import sys
import tempfile

DOC = Path(__file__).resolve().parents[1] / 'docs' / 'study.md'

METRICS = (('rms_tracking_error_deg', 'RMS error [deg]'),
           ('settling_time_spec_s', 'settling, success band [s]'),
           ('overshoot_pct', 'overshoot [%]'),
           ('steady_error_deg', 'steady error [deg]'),
           ('total_variation_deg', 'TV of dD [deg]'),
           ('max_abs_dD_deg', r'max \|dD\| [deg]'))
BASELINES = ('pid', 'lqr')


def _v(x) -> str:
    return 'inf' if x is None else f'{x:.3g}'


def _success(e: dict) -> str:
    lo, hi = e['success_ci95']
    return f'{e["success_rate"]:.1%} [{lo:.1%}, {hi:.1%}]'


def side_by_side(paper: dict, tuned: dict) -> list[str]:
    """One row per law and parameter set."""
    head = '| law | parameters | success [95 % CI] | ' + ' | '.join(
        f'{label} P50 / P95' for _, label in METRICS) + ' |'
    lines = [head, '|' + ' --- |' * (3 + len(METRICS))]
    for law in tuned['laws']:
        for label, rep in (('paper / default', paper), ('tuned', tuned)):
            e = rep['laws'].get(law)
            if e is None:
                continue
            cells = [f'{_v(e[m]["p50"])} / {_v(e[m]["p95"])}' for m, _ in METRICS]
            lines.append(f'| {law} | {label} | {_success(e)} | ' + ' | '.join(cells) + ' |')
    return lines


def _compare(e: dict, b: dict, metric: str) -> str:
    if metric == 'success':
        lo, hi = e['success_ci95']
        blo, bhi = b['success_ci95']
        if lo > bhi:
            return 'wins'
        if hi < blo:
            return 'loses'
        return 'tie'
    x, y = e[metric]['p95'], b[metric]['p95']
    x = float('inf') if x is None else x
    y = float('inf') if y is None else y
    if abs(x - y) <= 0.02 * max(abs(x), abs(y)):
        return 'tie'
    return 'wins' if x < y else 'loses'


def verdicts(tuned: dict) -> list[str]:
    """Win / lose / tie of every tuned law against the tuned PID and LQR (P95s)."""
    cols = [('success', 'success')] + [(m, label.split(' [')[0]) for m, label in METRICS]
    lines = ['| law | against | ' + ' | '.join(label for _, label in cols) + ' |',
             '|' + ' --- |' * (2 + len(cols))]
    for law, e in tuned['laws'].items():
        for base in BASELINES:
            if base == law or base not in tuned['laws']:
                continue
            b = tuned['laws'][base]
            lines.append(f'| {law} | {base} | ' + ' | '.join(
                _compare(e, b, m) for m, _ in cols) + ' |')
    return lines


def scenario_table(reports: dict) -> list[str]:
    """Success [CI] and P95 RMS / P95 TV of every law on every scenario."""
    laws = list(next(iter(reports.values()))['laws'])
    lines = ['| scenario | ' + ' | '.join(laws) + ' |', '|' + ' --- |' * (1 + len(laws))]
    for name, rep in reports.items():
        cells = []
        for law in laws:
            e = rep['laws'][law]
            cells.append(f'{e["success_rate"]:.1%} ({_v(e["rms_tracking_error_deg"]["p95"])}'
                         f' / {_v(e["total_variation_deg"]["p95"])})')
        lines.append(f'| {name} | ' + ' | '.join(cells) + ' |')
    return lines


def replace_block(text: str, name: str, lines: list[str]) -> str:
    """Return ``text`` with the block ``name`` between its markers replaced by ``lines``."""
    begin, end = f'<!-- study-table:{name}:begin -->', f'<!-- study-table:{name}:end -->'
    pattern = re.compile(re.escape(begin) + '.*?' + re.escape(end), flags=re.S)
    if len(pattern.findall(text)) != 1:
        raise ValueError(f'needs one {begin} line followed by one {end} line')
    return pattern.sub(lambda _: '\n'.join([begin, *lines, end]), text)


def _write(path: Path, text: str) -> None:
    # A temporary name in the same folder, renamed once complete.
    fd, tmp = tempfile.mkstemp(prefix=f'.{path.name}.', dir=path.parent)
    try:
        with os.fdopen(fd, 'w') as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--tuned', type=Path, required=True)
    p.add_argument('--paper', type=Path, required=True)
    p.add_argument('--scenario', action='append', default=[], metavar='NAME=FILE')
    p.add_argument('--doc', type=Path, default=DOC, help='markdown file with the markers')
    p.add_argument('--stdout', action='store_true', help='print the tables, write nothing')
    args = p.parse_args(argv)
    try:
        tuned, paper = (json.loads(f.read_text()) for f in (args.tuned, args.paper))
        blocks = {'robust': side_by_side(paper, tuned), 'verdicts': verdicts(tuned)}
        if args.scenario:
            reports = {}
            for item in args.scenario:
                name, _, path = item.partition('=')
                reports[name] = json.loads(Path(path).read_text())
            blocks['harder'] = scenario_table(reports)
        if args.stdout:
            print('\n\n'.join('\n'.join(lines) for lines in blocks.values()))
            return 0
        text = args.doc.read_text()
        new = text
        for name, lines in blocks.items():
            new = replace_block(new, name, lines)
    except (OSError, ValueError, KeyError, StopIteration) as exc:
        p.error(f'{type(exc).__name__}: {exc}')
    if new != text:
        _write(args.doc, new)
    print(f'{args.doc}: study tables written ({", ".join(blocks)})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
