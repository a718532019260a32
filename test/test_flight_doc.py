"""docs/flight.md's tables are what the commands print now (a small case, run fresh).

``bench/flight_table.py --tune --doc docs/flight.md`` writes the tables between their
markers (``bench/rate_table.py --doc docs/flight.md`` the rate table); this test re-runs
the identification (300 s flight, identify), one cell of the flight table (mrsmc with the
model's design, light turbulence, 120 s) and three of the rate table (dsmc-kf at 5 Hz,
and at 50 Hz dsmc-kf's design and pid tuned with the shipped 50 Hz model and sets, light,
seeds 1-3) and compares them with the doc's numbers as printed (two decimals).
The flights are deterministic (seeded turbulence), so any change of the results shows here.
"""

import json
from pathlib import Path
import re

from p15035_autopilot.cli.fly import flight_config
from p15035_autopilot.cli.main import build_parser, main
from p15035_autopilot.flight.aircraft import find_aircraft
from p15035_autopilot.flight.fly import fly, metrics
from p15035_autopilot.model.references import parse_reference
import pytest

jsbsim = pytest.importorskip('jsbsim', reason='the flight studies need the jsbsim package')

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / 'docs' / 'flight.md'
HALF_LAST_DIGIT = 0.005 + 1e-9


def block(name: str) -> list[list[str]]:
    """Rows (cells) of the Markdown table between <!-- name --> and <!-- /name -->."""
    text = DOC.read_text()
    m = re.search(rf'<!-- {name} -->\n(.*?)<!-- /{name} -->', text, re.S)
    assert m, f'{DOC}: no {name} block'
    rows = [[c.strip() for c in line.strip().strip('|').split('|')]
            for line in m.group(1).splitlines() if line.startswith('|')]
    return rows[2:]                                   # below the header and the rule


@pytest.fixture(scope='module')
def identified(tmp_path_factory):
    out = tmp_path_factory.mktemp('flight_doc')
    assert main(['fly', '--law', 'pid', '--excite', 'prbs', '--duration-s', '300', '--out',
                 str(out / 'ident-flight'), '--no-figures', '--json']) == 0
    assert main(['identify', '--log', str(out / 'ident-flight' / 'trajectory.csv'), '--out',
                 str(out / 'model.yaml'), '--json']) == 0
    return out


def test_identify_table_is_current(identified, capsys):
    capsys.readouterr()
    import yaml
    held = yaml.safe_load((identified / 'model.yaml').read_text())['report']['held_out']
    rows = {r[0]: r for r in block('identify-table')}
    for name, label in (('phi', 'roll phi'), ('psi', 'yaw psi')):
        doc_vaf = float(rows[label][1].rstrip(' %'))
        assert abs(doc_vaf - held[name]['vaf_percent']) <= HALF_LAST_DIGIT, (label, doc_vaf)


def test_flight_table_cell_is_current(identified, capsys):
    rows = {r[0]: r for r in block('flight-table')}
    doc_light = float(rows['mrsmc'][3])
    aircraft = find_aircraft('x8')
    args = build_parser().parse_args(['fly', '--law', 'mrsmc', '--model',
                                      str(identified / 'model.yaml'), '--out',
                                      str(identified / 'table')])
    flight = fly(aircraft, flight_config(args, aircraft), parse_reference('square:15:20'),
                 duration_s=120, turbulence='light')
    fresh = metrics(flight)['rms_tracking_error_deg']
    capsys.readouterr()
    assert abs(doc_light - fresh) <= HALF_LAST_DIGIT, json.dumps(
        {'doc': doc_light, 'fresh': fresh})


def test_rate_table_cell_is_current(identified, capsys):
    """The 5 Hz dsmc-kf light cell (mean and worst of seeds 1-3) of bench/rate_table.py."""
    m = re.search(r'<!-- rate-table -->\n(.*?)<!-- /rate-table -->', DOC.read_text(), re.S)
    assert m, f'{DOC}: no rate-table block'
    first = m.group(1).split('\n\n')[0]             # the nominal X8's table comes first
    assert first.startswith('| x8 |')
    rows = {r[0]: r for r in ([c.strip() for c in line.strip().strip('|').split('|')]
                              for line in first.splitlines()[2:] if line.startswith('|'))}
    mean, worst = (float(v) for v in re.match(r'([\d.]+) \(([\d.]+)\)',
                                              rows['dsmc-kf'][1]).groups())
    aircraft = find_aircraft('x8')
    args = build_parser().parse_args(['fly', '--law', 'dsmc-kf', '--model',
                                      str(identified / 'model.yaml'), '--rate-hz', '5',
                                      '--out', str(identified / 'rates')])
    config = flight_config(args, aircraft)
    rms = [metrics(fly(aircraft, config, parse_reference('square:15:20'), duration_s=120,
                       turbulence='light', seed=seed))['rms_tracking_error_deg']
           for seed in (1, 2, 3)]
    capsys.readouterr()
    assert abs(mean - sum(rms) / 3) <= HALF_LAST_DIGIT, (mean, rms)
    assert abs(worst - max(rms)) <= HALF_LAST_DIGIT, (worst, rms)


def _rate_cells(aircraft: str) -> dict:
    m = re.search(r'<!-- rate-table -->\n(.*?)<!-- /rate-table -->', DOC.read_text(), re.S)
    assert m, f'{DOC}: no rate-table block'
    table = next(t for t in m.group(1).split('\n\n') if t.startswith(f'| {aircraft} |'))
    lines = table.splitlines()
    head = [c.strip() for c in lines[0].strip().strip('|').split('|')]
    return {r[0]: dict(zip(head[1:], r[1:])) for r in (
        [c.strip() for c in line.strip().strip('|').split('|')] for line in lines[2:])}


def test_rate_table_50_hz_cells_are_the_shipped_model_and_sets(tmp_path):
    """Issue 21's 50 Hz comparison: dsmc-kf's design and pid tuned at 50 Hz, x8, light."""
    rows = _rate_cells('x8')
    model = ROOT / 'data' / 'aircraft' / 'x8' / 'identified_model_50hz.yaml'
    sets = ROOT / 'config' / 'tuned' / 'battery' / 'x8_50hz'
    aircraft = find_aircraft('x8')
    for row, extra in (('dsmc-kf', []), ('pid tuned', ['--params', str(sets)])):
        law = row.split(' ')[0]
        args = build_parser().parse_args(['fly', '--law', law, '--model', str(model),
                                          '--rate-hz', '50', '--out', str(tmp_path),
                                          *extra])
        config = flight_config(args, aircraft)
        rms = [metrics(fly(aircraft, config, parse_reference('square:15:20'), duration_s=120,
                           turbulence='light', seed=seed))['rms_tracking_error_deg']
               for seed in (1, 2, 3)]
        mean, worst = (float(v) for v in re.match(r'([\d.]+) \(([\d.]+)\)',
                                                  rows[row]['50 Hz light']).groups())
        assert abs(mean - sum(rms) / 3) <= HALF_LAST_DIGIT, (row, mean, rms)
        assert abs(worst - max(rms)) <= HALF_LAST_DIGIT, (row, worst, rms)
