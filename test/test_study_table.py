"""tools/study_table.py: the study tables go between their markers in docs/study.md."""

import json
from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tools'))
import study_table  # noqa: E402, I100 (tools/ is not a package)

NAMES = ('robust', 'verdicts', 'harder')


def _entry(success, lo, hi, scale):
    metric = {'p50': 1.0 * scale, 'p95': 2.0 * scale}
    return dict({m: metric for m, _ in study_table.METRICS}, success_rate=success,
                success_ci95=[lo, hi])


def _reports(tmp_path):
    tuned = {'laws': {'dsmc': _entry(0.9, 0.88, 0.92, 1.0), 'pid': _entry(0.97, 0.96, 0.98, 2.0),
                      'lqr': _entry(0.5, 0.45, 0.55, 1.0)}}
    paper = {'laws': {'dsmc': _entry(0.0, 0.0, 0.004, 3.0)}}
    paths = {}
    for name, rep in (('tuned', tuned), ('paper', paper)):
        paths[name] = tmp_path / f'{name}.json'
        paths[name].write_text(json.dumps(rep))
    return paths


def test_shipped_study_page_has_each_block_once():
    text = study_table.DOC.read_text()
    assert study_table.DOC == ROOT / 'docs' / 'study.md'
    for name in NAMES:
        assert text.count(f'<!-- study-table:{name}:begin -->') == 1
        assert text.count(f'<!-- study-table:{name}:end -->') == 1


def test_tables_replace_only_their_blocks(tmp_path, capsys):
    paths = _reports(tmp_path)
    doc = tmp_path / 'study.md'
    doc.write_text('intro\n' + ''.join(
        f'<!-- study-table:{n}:begin -->\nold {n}\n<!-- study-table:{n}:end -->\nprose {n}\n'
        for n in NAMES))
    argv = ['--tuned', str(paths['tuned']), '--paper', str(paths['paper']),
            '--scenario', f'harder1={paths["tuned"]}', '--doc', str(doc)]
    assert study_table.main(argv) == 0
    text = doc.read_text()
    assert 'old ' not in text
    assert text.startswith('intro\n') and all(f'prose {n}\n' in text for n in NAMES)
    assert '| dsmc | paper / default | 0.0% [0.0%, 0.4%] |' in text
    assert '| dsmc | tuned | 90.0% [88.0%, 92.0%] |' in text
    # dsmc's success interval lies below pid's and above lqr's; lower P95s win.
    assert '| dsmc | pid | loses | wins |' in text and '| dsmc | lqr | wins | tie |' in text
    assert '| harder1 | 90.0% (2 / 2) | 97.0% (4 / 4) | 50.0% (2 / 2) |' in text
    assert [f.name for f in tmp_path.iterdir() if f.name.startswith('.')] == []
    assert study_table.main(argv) == 0 and doc.read_text() == text    # idempotent


def test_a_page_without_markers_is_one_line_and_exit_2(tmp_path, capsys):
    paths = _reports(tmp_path)
    doc = tmp_path / 'study.md'
    doc.write_text('no markers\n')
    with pytest.raises(SystemExit) as exit_:
        study_table.main(['--tuned', str(paths['tuned']), '--paper', str(paths['paper']),
                          '--doc', str(doc)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert 'study-table:robust:begin' in err[-1]
    assert doc.read_text() == 'no markers\n'
