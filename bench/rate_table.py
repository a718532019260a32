"""Issue 21's table: identify -> design -> fly on the JSBSim X8 at several loop rates.

For each rate N: the identification flight (``p15035 fly --law pid --excite prbs
--duration-s 300 --rate-hz N``) and ``p15035 identify --rate-hz N`` (the held-out VAF
is printed), then every law with the model file's design flies square:15:20 for 120 s
in each turbulence level on each seed (``p15035 fly --model MODEL``, in-process), on
the nominal X8 and on x8_heavy (mass +25 %, Ixx +40 %, C_l,da -20 %), both with the
nominal X8's model. With ``--tune-laws`` those laws are also tuned at N Hz, every one by
the same procedure (``p15035 tune --battery`` on config/scenarios/battery_flight_x8.yaml carried
to the N Hz model by :mod:`p15035_autopilot.study.at_rate`, ``--tune-budget``
evaluations, 24 runs per family, the battery's seed) and flown with ``--params`` as rows
"LAW tuned"; ``--sets N=DIR`` flies the sets shipped in DIR at N Hz instead of tuning
(config/tuned/battery/x8_50hz: the same procedure on config/scenarios/battery_flight_x8_50hz.yaml).
The footnote states each rate's tuning (budget, runs per family, seed) from the sets'
tune.json. The metric is fly's: RMS of roll minus roll command from 2.5 s after each edge. Prints a
Markdown table per aircraft (mean and worst over the seeds) with the load average,
writes it with the raw numbers to OUT/rate_table.md and OUT/rate_table.json, and with
``--doc FILE`` replaces the block between ``<!-- rate-table -->`` and
``<!-- /rate-table -->`` (test/test_flight_doc.py checks a cell of it); section (r) of
bench/RESULTS.md with ``--update-results`` (out/bench/RESULTS.md without).

    .venv/bin/python bench/rate_table.py --out out/rates --doc docs/flight.md \
        --tune-laws dsmc-kf,pid --tune-budget 60 --sets 50=config/tuned/battery/x8_50hz
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import time

from common import add_results_option, update_results
from p15035_autopilot.cli.fly import flight_config
from p15035_autopilot.cli.main import build_parser, main
from p15035_autopilot.flight.aircraft import find_aircraft
from p15035_autopilot.flight.fly import fly, metrics
from p15035_autopilot.model.references import parse_reference
import yaml

REFERENCE = 'square:15:20'
ROOT = Path(__file__).resolve().parents[1]
BATTERY = ROOT / 'config' / 'scenarios' / 'battery_flight_x8.yaml'
RESULTS_TITLE = '(r) identify -> design -> fly against the loop rate (issue 21)'


def _csv(kind):
    return lambda text: [kind(v) for v in text.split(',')]


def identify_at(rate: float, out: Path, reuse: bool) -> tuple[Path, dict]:
    """Identification flight and identify at ``rate``; the model file and the report."""
    d = out / f'{rate:g}hz'
    model = d / 'model.yaml'
    report = d / 'identify.json'
    if not (reuse and model.exists() and report.exists()):
        if main(['fly', '--law', 'pid', '--excite', 'prbs', '--duration-s', '300',
                 '--rate-hz', f'{rate:g}', '--out', str(d / 'ident-flight'),
                 '--no-figures', '--json']) != 0:
            raise SystemExit(f'identification flight at {rate:g} Hz failed')
        import contextlib
        import io
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            code = main(['identify', '--log', str(d / 'ident-flight' / 'trajectory.csv'),
                         '--rate-hz', f'{rate:g}', '--out', str(model), '--json'])
        if code != 0:
            raise SystemExit(f'identify at {rate:g} Hz failed')
        report.write_text(buf.getvalue())
    return model, json.loads(report.read_text())


def tuned_at(rate: float, model: Path, out: Path, laws, budget: int, reuse: bool,
             shipped: Path | None = None) -> Path:
    """Tune ``laws`` at ``rate`` on the flight battery carried to ``model``; the set dir.

    ``shipped``: a directory holding the sets already (``--sets``), returned as it is.
    """
    from p15035_autopilot.study.at_rate import at_rate
    if shipped is not None:
        missing = [law for law in laws if not (shipped / f'{law}.yaml').exists()]
        if missing:
            raise SystemExit(f'{shipped}: no set for {", ".join(missing)}')
        return shipped
    d = out / f'{rate:g}hz'
    sets = d / 'tuned'
    if reuse and all((sets / f'{law}.yaml').exists() for law in laws):
        return sets
    battery = d / 'flight_battery.yaml'
    battery.write_text(yaml.safe_dump(at_rate(yaml.safe_load(BATTERY.read_text()),
                                              model.resolve()), sort_keys=False))
    if main(['tune', '--battery', str(battery), '--laws', ','.join(laws), '--budget',
             str(budget), '--train-runs', '24', '--out', str(sets)]) != 0:
        raise SystemExit(f'tune at {rate:g} Hz failed')
    return sets


def tuning_of(sets: Path) -> dict:
    """Return how the sets in ``sets`` were tuned (tune.json): battery, budget, runs, seed."""
    try:
        t = json.loads((sets / 'tune.json').read_text())
    except (OSError, ValueError):
        return {'sets': str(sets)}
    return {'sets': str(sets), 'battery': t.get('battery_file') or t.get('battery'),
            'budget': t.get('budget'), 'runs': t.get('train_runs_per_family'),
            'seed': t.get('training_seed'), 'seconds': t.get('seconds')}


def _relative(path: str) -> str:
    p = Path(path)
    try:
        return str(p.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def tuning_note(tuning: dict) -> str:
    """Return the footnote's account of the tuned sets: each procedure and its rates."""
    groups, shipped = {}, []
    for rate, t in sorted(tuning.items(), key=lambda kv: float(kv[0])):
        how = (f'budget {t["budget"]}, {t["runs"]} runs per family, seed {t["seed"]}'
               if 'budget' in t else 'procedure not recorded')
        groups.setdefault(how, []).append(f'{float(rate):g}')
        where = _relative(t['sets'])
        if not where.startswith('out') and Path(where).parts[:1] != (str(ROOT),):
            shipped.append(f'{float(rate):g} Hz: {where}')
    if not groups:
        return ''
    text = '; '.join(f'{how} at {", ".join(rates)} Hz' for how, rates in groups.items())
    return ('; tuned: `p15035 tune --battery` on battery_flight_x8 carried to the rate, pid '
            f'and dsmc-kf alike, {text}' + (f' ({", ".join(shipped)})' if shipped else ''))


def replace_block(doc: Path, name: str, text: str) -> None:
    """Replace the text between <!-- name --> and <!-- /name --> in ``doc``."""
    import re
    from p15035_autopilot.system.files import atomic_write
    old = doc.read_text()
    pattern = re.compile(rf'(<!-- {name} -->\n).*?(<!-- /{name} -->)', re.S)
    if not pattern.search(old):
        raise SystemExit(f'{doc}: no <!-- {name} --> block')
    atomic_write(doc, pattern.sub(lambda m: m.group(1) + text + '\n' + m.group(2), old))


def main_(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=Path('out/rates'))
    ap.add_argument('--rates', type=_csv(float), default=[5.0, 20.0, 50.0, 100.0])
    ap.add_argument('--laws', type=_csv(str),
                    default=['dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr', 'dsmc-kf', 'dsmc-hold',
                             'dsmc-sta'])
    ap.add_argument('--aircraft', type=_csv(str), default=['x8', 'x8_heavy'])
    ap.add_argument('--turbulence', type=_csv(str), default=['light', 'moderate'])
    ap.add_argument('--seeds', type=_csv(int), default=[1, 2, 3])
    ap.add_argument('--duration-s', type=float, default=120.0)
    ap.add_argument('--tune-laws', type=_csv(str), default=[])
    ap.add_argument('--tune-budget', type=int, default=60)
    ap.add_argument('--sets', action='append', default=[], metavar='N=DIR',
                    help='fly the tuned sets in DIR at N Hz instead of tuning there')
    ap.add_argument('--reuse', action='store_true',
                    help='reuse OUT/<N>hz/model.yaml and OUT/<N>hz/tuned')
    ap.add_argument('--doc', type=Path, default=None, metavar='FILE')
    ap.add_argument('--update', action='store_true',
                    help='fly only --laws/--rates/--tune-laws and keep the other cells of '
                         'OUT/rate_table.json (the table shows them all)')
    add_results_option(ap)
    args = ap.parse_args(argv)
    shipped = {}
    for item in args.sets:
        rate, sep, where = item.partition('=')
        try:
            shipped[float(rate)] = Path(where)
        except ValueError:
            sep = ''
        if not sep or not where:
            ap.error(f'--sets {item!r}: N=DIR (a rate in Hz and a directory)')
    args.out.mkdir(parents=True, exist_ok=True)
    reference = parse_reference(REFERENCE)
    raw, vafs, order, tuning = {}, {}, [], {}
    if args.update:
        old = json.loads((args.out / 'rate_table.json').read_text())
        raw, order = old['rms'], old.get('rows', [])
        vafs = {float(r): tuple(v) for r, v in old['vaf'].items()}
        tuning = old.get('tuning', {})
        for rate in {k.split('/')[1] for k in raw if ' tuned/' in k} - set(tuning):
            tuning[rate] = tuning_of(args.out / f'{float(rate):g}hz' / 'tuned')
    wall0, load0 = time.perf_counter(), os.getloadavg()
    rows = [law for law in args.laws if law] + [f'{law} tuned' for law in args.tune_laws]
    for rate in args.rates:
        model, report = identify_at(rate, args.out, args.reuse)
        vafs[rate] = (report['held_out']['phi']['vaf_percent'],
                      report['held_out']['psi']['vaf_percent'])
        sets = (tuned_at(rate, model, args.out, args.tune_laws, args.tune_budget, args.reuse,
                         shipped.get(rate)) if args.tune_laws else None)
        if sets is not None:
            tuning[f'{rate:g}'] = tuning_of(sets)
        for row in rows:
            law, tuned = row.split(' ')[0], row.endswith(' tuned')
            cli = ['fly', '--law', law, '--model', str(model), '--rate-hz', f'{rate:g}',
                   '--out', str(args.out / 'unused')]
            if tuned:
                cli += ['--params', str(sets)]
            for name in args.aircraft:
                aircraft = find_aircraft(name)
                try:
                    config = flight_config(build_parser().parse_args(cli), aircraft)
                    fly(aircraft, config, reference, duration_s=config.tau_s)
                except ValueError as exc:       # the law cannot be built on this model
                    print(f'{name} {rate:g} Hz {row}: refused ({exc})', file=sys.stderr)
                    for turb in args.turbulence:
                        raw[f'{name}/{rate:g}/{row}/{turb}'] = 'refused'
                    continue
                for turb in args.turbulence:
                    rms = []
                    for seed in args.seeds:
                        f = fly(aircraft, config, reference, duration_s=args.duration_s,
                                turbulence=turb, seed=seed)
                        m = metrics(f)
                        rms.append(None if m['diverged'] else m['rms_tracking_error_deg'])
                    raw[f'{name}/{rate:g}/{row}/{turb}'] = rms
                    print(f'{name} {rate:g} Hz {row:15s} {turb:8s} {rms}', file=sys.stderr,
                          flush=True)
    load1 = os.getloadavg()

    def cell(values):
        if values == 'refused':
            return 'refused'
        if any(v is None for v in values):
            return 'diverged'
        return f'{sum(values) / len(values):.2f} ({max(values):.2f})'
    rows = order + [r for r in rows if r not in order]
    rows = ([r for r in rows if not r.endswith(' tuned')]
            + [r for r in rows if r.endswith(' tuned')])
    rates = sorted({float(k.split('/')[1]) for k in raw})

    def cell_of(name, r, row, t):
        key = f'{name}/{r:g}/{row}/{t}'
        return cell(raw[key]) if key in raw else '-'
    lines = []
    for name in args.aircraft:
        head = [name] + [f'{r:g} Hz {t}' for r in rates for t in args.turbulence]
        lines += ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
        for row in rows:
            cells = [cell_of(name, r, row, t) for r in rates for t in args.turbulence]
            lines.append('| ' + ' | '.join([row] + cells) + ' |')
        lines.append('')
    lines.append('held-out VAF phi / psi [%]: ' + ', '.join(
        f'{r:g} Hz {v[0]:.2f} / {v[1]:.2f}' for r, v in sorted(vafs.items())))
    tuned = tuning_note(tuning)
    lines.append(f'RMS roll error [deg], mean (worst) over seeds {args.seeds}, '
                 f'{REFERENCE}, {args.duration_s:g} s, both aircraft with the nominal X8 '
                 f'model at each rate{tuned}; wall {time.perf_counter() - wall0:.0f} s, '
                 f'load {load0[0]:.1f} -> {load1[0]:.1f}'
                 + (' (this update)' if args.update else ''))
    text = '\n'.join(lines)
    print(text)
    (args.out / 'rate_table.md').write_text(text + '\n')
    (args.out / 'rate_table.json').write_text(json.dumps({'rms': raw, 'rows': rows, 'vaf': {
        f'{r:g}': v for r, v in vafs.items()}, 'tuning': tuning}, indent=2) + '\n')
    if args.doc is not None:
        replace_block(args.doc, 'rate-table', text)
    command = ' '.join(['.venv/bin/python bench/rate_table.py', *(argv or sys.argv[1:])])
    update_results(RESULTS_TITLE, f'`{command}` (each rate: its own 300 s PRBS '
                   'identification flight, identify at that rate, the design rules of '
                   'docs/flight.md "Loop rates"; every law with its design, "LAW tuned" '
                   'with its set; both aircraft with the nominal X8 model).\n\n' + text,
                   update=args.update_results)
    return 0


if __name__ == '__main__':
    sys.exit(main_())
