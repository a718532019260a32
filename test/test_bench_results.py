"""bench/common.py: benchmarks write under out/ unless asked to update bench/RESULTS.md."""

import argparse
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))
import common  # noqa: E402, I100 (bench/ is not a package)


def test_default_target_is_out_and_the_shipped_file_is_untouched(tmp_path, monkeypatch):
    shipped = tmp_path / 'RESULTS.md'
    shipped.write_text('# Benchmark results\n\n## (a) Step\nold a\n\n## History\nkept\n')
    before = shipped.read_text()
    monkeypatch.setattr(common, 'RESULTS', shipped)
    monkeypatch.setattr(common, 'OUT_RESULTS', tmp_path / 'out' / 'bench' / 'RESULTS.md')
    assert common.OUT_RESULTS.parent.parent.name == 'out'
    assert common.update_results('(b) Batch', 'new b') == common.OUT_RESULTS
    assert shipped.read_text() == before
    assert '## (b) Batch\nnew b' in common.OUT_RESULTS.read_text()
    # --update-results: this section replaced, the others (hand-kept history too) stay.
    assert common.update_results('(a) Step', 'new a', update=True) == shipped
    text = shipped.read_text()
    assert 'new a' in text and 'old a' not in text and '## History\nkept' in text
    assert text.index('## (a) Step') < text.index('## History')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['RESULTS.md', 'out']


def test_the_option_is_off_by_default():
    p = common.add_results_option(argparse.ArgumentParser())
    assert p.parse_args([]).update_results is False
    assert p.parse_args(['--update-results']).update_results is True
    assert common.OUT_RESULTS == ROOT / 'out' / 'bench' / 'RESULTS.md'
