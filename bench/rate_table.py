"""Issue 21's table: identify -> design -> fly on the JSBSim X8 at several loop rates.

For each rate N: the identification flight (``p15035 fly --law pid --excite prbs
--duration-s 300 --rate-hz N``) and ``p15035 identify --rate-hz N`` (the held-out VAF
is printed), then every law with the model file's design flies square:15:20 for 120 s
in each turbulence level on each seed (``p15035 fly --model MODEL``, in-process). The
metric is fly's: RMS of roll minus roll command from 2.5 s after each edge. Prints a
Markdown table (mean and worst over the seeds) with the load average, and writes it
with the raw numbers to OUT/rate_table.md and OUT/rate_table.json.

    .venv/bin/python bench/rate_table.py --out out/rates --rates 5,50 --seeds 1,2,3
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import time

from p15035_autopilot.cli.fly import flight_config
from p15035_autopilot.cli.main import build_parser, main
from p15035_autopilot.flight.aircraft import find_aircraft
from p15035_autopilot.flight.fly import fly, metrics
from p15035_autopilot.model.references import parse_reference

REFERENCE = 'square:15:20'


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


def main_(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=Path('out/rates'))
    ap.add_argument('--rates', type=_csv(float), default=[5.0, 20.0, 50.0, 100.0])
    ap.add_argument('--laws', type=_csv(str),
                    default=['dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr', 'dsmc-kf', 'dsmc-hold'])
    ap.add_argument('--turbulence', type=_csv(str), default=['light', 'moderate'])
    ap.add_argument('--seeds', type=_csv(int), default=[1, 2, 3])
    ap.add_argument('--duration-s', type=float, default=120.0)
    ap.add_argument('--reuse', action='store_true', help='reuse OUT/<N>hz/model.yaml')
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    aircraft = find_aircraft('x8')
    reference = parse_reference(REFERENCE)
    raw, vafs = {}, {}
    wall0, load0 = time.perf_counter(), os.getloadavg()
    for rate in args.rates:
        model, report = identify_at(rate, args.out, args.reuse)
        vafs[rate] = (report['held_out']['phi']['vaf_percent'],
                      report['held_out']['psi']['vaf_percent'])
        for law in args.laws:
            fa = build_parser().parse_args(['fly', '--law', law, '--model', str(model),
                                            '--rate-hz', f'{rate:g}',
                                            '--out', str(args.out / 'unused')])
            config = flight_config(fa, aircraft)
            for turb in args.turbulence:
                rms = []
                for seed in args.seeds:
                    f = fly(aircraft, config, reference, duration_s=args.duration_s,
                            turbulence=turb, seed=seed)
                    m = metrics(f)
                    rms.append(None if m['diverged'] else m['rms_tracking_error_deg'])
                raw[f'{rate:g}/{law}/{turb}'] = rms
                print(f'{rate:g} Hz {law:9s} {turb:8s} {rms}', file=sys.stderr, flush=True)
    load1 = os.getloadavg()

    def cell(values):
        if any(v is None for v in values):
            return 'diverged'
        return f'{sum(values) / len(values):.2f} ({max(values):.2f})'
    head = ['law'] + [f'{r:g} Hz {t}' for r in args.rates for t in args.turbulence]
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for law in args.laws:
        cells = [cell(raw[f'{r:g}/{law}/{t}']) for r in args.rates for t in args.turbulence]
        lines.append('| ' + ' | '.join([law] + cells) + ' |')
    lines.append('')
    lines.append('held-out VAF phi / psi [%]: ' + ', '.join(
        f'{r:g} Hz {v[0]:.2f} / {v[1]:.2f}' for r, v in vafs.items()))
    lines.append(f'RMS roll error [deg], mean (worst) over seeds {args.seeds}, '
                 f'{REFERENCE}, {args.duration_s:g} s; wall {time.perf_counter() - wall0:.0f} s, '
                 f'load {load0[0]:.1f} -> {load1[0]:.1f}')
    text = '\n'.join(lines)
    print(text)
    (args.out / 'rate_table.md').write_text(text + '\n')
    (args.out / 'rate_table.json').write_text(json.dumps({'rms': raw, 'vaf': {
        f'{r:g}': v for r, v in vafs.items()}}, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main_())
