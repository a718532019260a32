"""runs.csv text in bulk: every float exactly as Python's repr, text columns as given."""

import numpy as np
from p15035_autopilot.study.csv_format import format_rows, integers
import pytest


def _reference(values, text, newline='\r\n'):
    """Return the rows by definition: one repr per float, one join per row."""
    rows = []
    for i, row in enumerate(np.asarray(values, dtype=float).tolist()):
        cells = [repr(x) for x in row]
        for j, column in text.items():
            cells[j] = column if isinstance(column, str) else column[i]
        rows.append(','.join(cells))
    return ''.join(r + newline for r in rows)


def _mixed(rng, rows, cols):
    """Floats across every magnitude repr writes, with and without an exponent."""
    kind = rng.integers(0, 8, (rows, cols))
    v = 10.0 ** rng.uniform(-8, 20, (rows, cols)) * np.where(rng.random((rows, cols)) < 0.5,
                                                             -1, 1)
    v = np.where(kind == 1, np.round(v, 3), v)                     # short decimals
    v = np.where(kind == 2, np.floor(v), v)                        # integral values
    v = np.where(kind == 3, rng.integers(0, 1000, (rows, cols)) / 8.0, v)
    v = np.where(kind == 4, np.nextafter(v, 0), v)                 # one ulp off
    special = rng.choice([0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, 1e-4, 1e16,
                          np.nextafter(1e-4, 0), np.nextafter(1e16, 0), 1.0, 0.1],
                         (rows, cols))
    return np.where(kind == 5, special, v)


def test_every_float_is_its_repr():
    rng = np.random.default_rng(19)
    v = _mixed(rng, 20000, 12)
    assert format_rows(v, {}) == _reference(v, {})


def test_positional_range_over_millions_of_values():
    """Where orjson writes the text (1e-4 <= |x| < 1e16), it is repr's, digit for digit."""
    rng = np.random.default_rng(7)
    v = 10.0 ** rng.uniform(-4, 16, (100000, 8))
    v[::3] = np.nextafter(v[::3], np.inf)
    v[1::3] = np.round(v[1::3], 6)
    assert format_rows(v, {}) == _reference(v, {})


@pytest.mark.parametrize('first_last_text', [True, False])
def test_text_columns_and_constant_columns(first_last_text):
    rng = np.random.default_rng(3)
    rows = 3000
    v = _mixed(rng, rows, 9)
    v[:, 4] = np.nan                               # an undefined metric
    v[:, 5] = 0.7071067811865476                   # a fixed draw
    v[:, 3] = rng.uniform(0.5, 2.0, rows)          # a column orjson writes alone
    text = {2: 'seed', -3: [str(i % 2) for i in range(rows)]}      # -3: column 6
    if first_last_text:
        text[0] = integers(100, 100 + rows)
        text[8] = ['law%d' % (i % 3) for i in range(rows)]
    out = format_rows(v, text)
    assert out == _reference(v, text)
    assert out.count('\r\n') == rows and 'null' not in out


def test_integers_and_edge_cases():
    assert integers(98, 103) == ['98', '99', '100', '101', '102']
    assert integers(5, 5) == []
    assert format_rows(np.empty((0, 3)), {}) == ''
    assert format_rows([[1.5, np.nan]], {}, newline='\n') == '1.5,nan\n'
    with pytest.raises(ValueError):
        format_rows(np.zeros((2, 2, 2)), {})
    with pytest.raises(ValueError):
        format_rows(np.zeros((2, 2)), {5: 'x'})
