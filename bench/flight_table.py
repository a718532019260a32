"""Issue 10's table: each law flown on the JSBSim X8 against the same law on the identified model.

Runs (unless --reuse) the identification flight and ``p15035 identify`` exactly as the
docs/flight.md's workflow does, then for each law configuration flies the square:15:20 reference
for 120 s with no, light and moderate turbulence, and simulates the same controller on the
identified linear model (no turbulence, the aircraft's elevon limit; the modelling
gap). The metric is the flight's:
RMS of roll minus roll command from 2.5 s after each edge. Prints a Markdown table and
writes it with the raw numbers to OUT/flight_table.md and OUT/flight_table.json.
``--doc docs/flight.md`` also replaces the doc's tables between their markers
(``<!-- flight-table -->`` ... ``<!-- /flight-table -->``, the same for
``identify-table``); test/test_flight_doc.py checks the doc against a fresh run.

    .venv/bin/python bench/flight_table.py --out out --tune --doc docs/flight.md
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import re
import sys

from p15035_autopilot.cli.fly import flight_config
from p15035_autopilot.cli.main import build_parser, main
from p15035_autopilot.flight.aircraft import find_aircraft
from p15035_autopilot.flight.fly import fly, metrics, rms_tracking_error
from p15035_autopilot.laws.lqr import LQRParams
from p15035_autopilot.laws.pid import PIDParams
from p15035_autopilot.model.references import parse_reference
from p15035_autopilot.sim.simulation import simulate

REFERENCE = 'square:15:20'
_CORE_PID = {k: v for k, v in PIDParams().values().items()
             if k in ('pid_kp_s', 'pid_ki', 'pid_ff_s')}
_CORE_LQR = {k: v for k, v in LQRParams().values().items()
             if k in ('lqr_q_roll', 'lqr_q_int', 'lqr_q_state')}
ROWS = (
    # (row label, law, fly options, AutopilotConfig changes); no options: the design the
    # model file carries (p15035_autopilot/design.py), the other rows for comparison.
    ('mrsmc', 'mrsmc', (), {}),
    ('dsmc', 'dsmc', (), {}),
    ('dsmc-de', 'dsmc-de', (), {}),
    ('pid', 'pid', (), {}),
    ('lqr', 'lqr', (), {}),
    ("mrsmc --phi-r 0.5 (the core's default)", 'mrsmc', ('--phi-r', '0.5'), {}),
    ("dsmc --q-per-s 0.4 (the paper's)", 'dsmc', ('--q-per-s', '0.4'), {}),
    ("dsmc-de --q-per-s 0.4 --de-filter-pole 0 (the core's)", 'dsmc-de',
     ('--q-per-s', '0.4', '--de-filter-pole', '0'), {}),
    ("pid, the core's gains (tuned on the printed model)", 'pid', (), _CORE_PID),
    ("lqr, the core's weights (tuned on the printed model)", 'lqr', (), _CORE_LQR),
)


def _fmt(v) -> str:
    return '-' if v is None else f'{v:.2f}'


def main_(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=Path('out'))
    ap.add_argument('--reuse', action='store_true', help='reuse OUT/model.yaml')
    ap.add_argument('--doc', type=Path, default=None, metavar='FILE',
                    help='replace the tables between the markers of FILE (docs/flight.md)')
    ap.add_argument('--tune', action='store_true',
                    help='add pid and lqr tuned on the identified model by '
                         'tools/tune_baselines.py (minutes)')
    args = ap.parse_args(argv)
    out = args.out
    model = out / 'model.yaml'
    if not (args.reuse and model.is_file()):
        main(['fly', '--law', 'pid', '--excite', 'prbs', '--duration-s', '300',
              '--out', str(out / 'ident-flight'), '--no-figures'])
        main(['identify', '--log', str(out / 'ident-flight' / 'trajectory.csv'),
              '--out', str(model)])
    identify_table = _identify_table(model)
    aircraft = find_aircraft('x8')
    reference = parse_reference(REFERENCE)
    rows, raw = [], []
    rows_todo = list(ROWS)
    if args.tune:
        rows_todo += _tuned_rows(model)
    for label, law, extra, changes in rows_todo:
        cli = ['fly', '--law', law, '--model', str(model), '--out', str(out / 'table'),
               *extra]
        config = flight_config(build_parser().parse_args(cli), aircraft).with_changes(
            **changes)
        cells = {}
        for turbulence in ('none', 'light', 'moderate'):
            cells[turbulence] = metrics(fly(aircraft, config, reference, duration_s=120,
                                            turbulence=turbulence))
        lin = simulate(config.with_changes(elevon_limit_deg=aircraft.operating.elevon_limit_deg),
                       steps=600, reference=reference)
        cells['linear'] = rms_tracking_error(lin.t, lin.phi, lin.roll_command)
        design = {k: (list(v) if isinstance(v, tuple) else v)
                  for k, v in config.gains.values().items()}
        raw.append({'row': label, 'law': law, 'options': list(extra), 'changes': changes,
                    'config': design, 'linear_rms_deg': cells['linear'],
                    **{t: cells[t] for t in ('none', 'light', 'moderate')}})
        row = [label, _fmt(cells['linear'])]
        for t in ('none', 'light', 'moderate'):
            m = cells[t]
            rms = 'diverged' if m['diverged'] else _fmt(m['rms_tracking_error_deg'])
            row.append(rms)
        row += [_fmt(cells['light']['max_abs_dD_deg']),
                _fmt(cells['light']['altitude_band_m']),
                f'{cells["light"]["real_time_factor"]:.0f}']
        rows.append(row)
        print(' | '.join(row), flush=True)
    head = ('| law (fly options) | linear model | none | light | moderate | '
            'max abs dD light [deg] | altitude band light [m] | real-time factor |')
    table = [head, '|' + '---|' * 8] + ['| ' + ' | '.join(r) + ' |' for r in rows]
    text = '\n'.join(table) + '\n'
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'flight_table.md').write_text(text)
    (out / 'flight_table.json').write_text(json.dumps(raw, indent=2, default=str) + '\n')
    if args.doc:
        replace_block(args.doc, 'identify-table', identify_table)
        replace_block(args.doc, 'flight-table', text)
    return 0


def _identify_table(model: Path) -> str:
    """Return section 2's held-out VAF/fit table (identify's report in the model file)."""
    import yaml
    held = yaml.safe_load(model.read_text())['report']['held_out']
    lines = ['| held out | VAF | fit | (ARX alone: VAF) |', '|---|---|---|---|']
    for name, label in (('phi', 'roll phi'), ('psi', 'yaw psi')):
        h = held[name]
        lines.append(f'| {label} | {h["vaf_percent"]:.2f} % | {h["fit_percent"]:.2f} % | '
                     f'{h["arx_vaf_percent"]:.2f} % |')
    return '\n'.join(lines) + '\n'


def replace_block(path: Path, name: str, text: str) -> None:
    """Replace what stands between ``<!-- name -->`` and ``<!-- /name -->`` in path."""
    doc = path.read_text()
    pattern = re.compile(rf'(<!-- {name} -->\n).*?(<!-- /{name} -->)', re.S)
    if not pattern.search(doc):
        raise SystemExit(f'{path}: no <!-- {name} --> ... <!-- /{name} --> block')
    new = pattern.sub(lambda m: m.group(1) + text + m.group(2), doc)
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(new)
    os.replace(tmp, path)


def _tuned_rows(model: Path) -> list:
    """Rows of pid and lqr tuned on the identified model by tools/tune_baselines.py."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
    import tune_baselines as tb
    from p15035_autopilot.control.autopilot import AutopilotConfig
    grids = {'pid': {'pid_time_constant_s': (0.4, 0.5, 0.6, 0.8, 1.0),
                     'pid_kp_s': (0.05, 0.1, 0.2, 0.3, 0.5),
                     'pid_ki': (0.1, 0.2, 0.3, 0.5, 0.7, 1.0),
                     'pid_ff_s': (0.2, 0.3, 0.4, 0.5, 0.6)},
             'lqr': {'lqr_q_roll': (0.1, 0.3, 1.0, 3.0, 10.0),
                     'lqr_q_int': (1e-3, 3e-3, 1e-2, 3e-2, 0.1),
                     'lqr_q_state': (1e-9, 1e-6, 1e-4, 1e-2)}}
    rows = []
    for law, grid in grids.items():
        best = tb.search(grid, AutopilotConfig.of(law=law, model=str(model)))
        if best is not None:
            changes = {k: getattr(best[0], k) for k in grid}
            label = f'{law} tuned on the identified model (' + ', '.join(
                f'{k} {v:g}' for k, v in changes.items()) + ')'
            rows.append((label, law, (), changes))
    return rows


if __name__ == '__main__':
    sys.exit(main_())
