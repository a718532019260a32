"""Issue 17's flight table: the recommended law and PID, both battery-tuned, in JSBSim.

Flies ``p15035 fly --law LAW --params SETS --model MODEL --turbulence T --seed S`` (the
command's own configuration path, :func:`p15035_autopilot.cli.fly.flight_config`) on the
nominal X8 and on the heavier variant x8_heavy (mass +25 %, Ixx +40 %, C_l,da -20 %),
both with the NOMINAL aircraft's identified model (data/aircraft/x8/identified_model.yaml),
light and moderate turbulence, seeds 1-3, the square:15:20 reference for 120 s. SETS
(default config/tuned/battery/x8) holds the sets ``p15035 tune --battery
config/scenarios/battery_x8.yaml`` tuned on that model, every law by the same procedure.
dsmc-kf flies its set's law parameters with the flight's Kalman variances (``p15035 fly``
applies them over a set: :data:`p15035_autopilot.flight.fly.FLIGHT_DISTURBANCE_VAR_DEG2`).
Metric: the flight's RMS of roll minus roll command from 2.5 s after each edge. Prints a
Markdown table; writes OUT/flight_battery_table.md and .json; replaces section (m) of
bench/RESULTS.md.

    .venv/bin/python bench/flight_battery_table.py --rec LAW [--out out]
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import time

from common import add_results_option, update_results

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / 'data' / 'aircraft' / 'x8' / 'identified_model.yaml'
SETS = ROOT / 'config' / 'tuned' / 'battery' / 'x8'
AIRCRAFT = ('x8', 'x8_heavy')
TURBULENCE = ('light', 'moderate')
SEEDS = (1, 2, 3)
REFERENCE = 'square:15:20'


def _fmt(m) -> str:
    return 'diverged' if m['diverged'] else f'{m["rms_tracking_error_deg"]:.2f}'


def main(argv=None) -> int:
    from p15035_autopilot.cli.fly import flight_config
    from p15035_autopilot.cli.main import build_parser
    from p15035_autopilot.flight.aircraft import find_aircraft
    from p15035_autopilot.flight.fly import fly, metrics
    from p15035_autopilot.model.references import parse_reference
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rec', required=True, help='the recommended law')
    ap.add_argument('--params', type=Path, default=SETS)
    ap.add_argument('--model', type=Path, default=MODEL)
    ap.add_argument('--duration-s', type=float, default=120.0)
    ap.add_argument('--out', type=Path, default=Path('out'))
    ap.add_argument('--no-results', action='store_true')
    add_results_option(ap)
    args = ap.parse_args(argv)
    laws = (args.rec, 'pid')
    reference = parse_reference(REFERENCE)
    loads = [os.getloadavg()[0]]
    t0 = time.perf_counter()
    raw = []
    for name in AIRCRAFT:
        aircraft = find_aircraft(name)
        for turbulence in TURBULENCE:
            for seed in SEEDS:
                cell = {'aircraft': name, 'turbulence': turbulence, 'seed': seed}
                for law in laws:
                    cli = ['fly', '--law', law, '--params', str(args.params), '--model',
                           str(args.model), '--aircraft', name, '--out', str(args.out / 'x')]
                    config = flight_config(build_parser().parse_args(cli), aircraft)
                    m = metrics(fly(aircraft, config, reference, duration_s=args.duration_s,
                                    turbulence=turbulence, seed=seed))
                    cell[law] = {k: m[k] for k in ('rms_tracking_error_deg', 'diverged',
                                                   'max_abs_dD_deg')}
                raw.append(cell)
                loads.append(os.getloadavg()[0])
                print(name, turbulence, seed, *(f'{law} {_fmt(cell[law])}' for law in laws),
                      flush=True)
    wall = time.perf_counter() - t0
    head = (f'| aircraft | turbulence | seed | {args.rec} RMS [deg] | pid RMS [deg] | '
            f'{args.rec} <= pid |')
    lines = [head, '|---|---|---|---|---|---|']
    verdicts = {}
    for c in raw:
        a, b = c[args.rec], c['pid']
        ok = (not a['diverged']) and (b['diverged'] or a['rms_tracking_error_deg']
                                      <= b['rms_tracking_error_deg'])
        verdicts.setdefault((c['aircraft'], c['turbulence']), []).append(ok)
        lines.append(f'| {c["aircraft"]} | {c["turbulence"]} | {c["seed"]} | {_fmt(a)} | '
                     f'{_fmt(b)} | {"yes" if ok else "no"} |')
    table = '\n'.join(lines) + '\n'
    summary = '; '.join(f'{a} {t}: {sum(v)}/{len(v)} seeds'
                        for (a, t), v in verdicts.items())
    print(table)
    print(summary, f'({wall:.0f} s, load {min(loads):.1f}-{max(loads):.1f})')
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'flight_battery_table.md').write_text(table)
    (args.out / 'flight_battery_table.json').write_text(json.dumps(raw, indent=2) + '\n')
    if not args.no_results:
        update_results('(m) Flight table, battery-tuned sets', (
            f'`python bench/flight_battery_table.py --rec {args.rec}`: {args.rec} and pid with '
            f'their sets of {args.params.relative_to(ROOT)} (tuned by `p15035 tune --battery '
            'config/scenarios/battery_x8.yaml`, the same procedure for both; the Kalman '
            "variances are the flight's) flown on the "
            'nominal X8 and on x8_heavy with the nominal identified model, square:15:20 for '
            f'{args.duration_s:.0f} s. {args.rec} RMS <= pid RMS: {summary}. Wall '
            f'{wall:.0f} s, load average {min(loads):.1f}-{max(loads):.1f}.\n\n' + table),
            update=args.update_results)
    return 0


if __name__ == '__main__':
    sys.exit(main())
