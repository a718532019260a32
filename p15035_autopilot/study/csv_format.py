"""CSV text of a table of floats, every float written as Python's ``repr``, in bulk.

``repr(float)`` (the shortest text that reads back to the same float) costs about 1.6 us
per 17-digit value on this machine (Python's dtoa works in big integers): for runs.csv,
20 values per run and law, more than the simulation of the run. orjson formats numpy
arrays with the same shortest round-trip digits (Ryu) in about 0.07 us per value, and
writes them as ``repr`` does wherever ``repr`` is positional, 1e-4 <= |x| < 1e16 (and
0); the other values (exponent notation, nan, inf) and the text columns go through
``repr`` / ``str`` one by one. test/test_csv_format.py checks the text against ``repr``
on millions of values across those magnitudes and at their edges.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
import orjson

_NUMPY = orjson.OPT_SERIALIZE_NUMPY
POSITIONAL_LOW, POSITIONAL_HIGH = 1e-4, 1e16
"""``repr`` writes |x| in [low, high) (and 0) without an exponent, as orjson does."""


def integers(start: int, stop: int) -> list[str]:
    """Return ``[str(i) for i in range(start, stop)]`` (formatted by orjson, in bulk)."""
    if stop <= start:
        return []
    return orjson.dumps(np.arange(start, stop, dtype=np.int64),
                        option=_NUMPY).decode()[1:-1].split(',')


def format_rows(values: np.ndarray, text: Mapping[int, Sequence[str] | str],
                newline: str = '\r\n') -> str:
    """Return the CSV rows of ``values``: cell (i, j) is ``repr(float(values[i, j]))``.

    Parameters
    ----------
    values : ndarray, shape (rows, columns)
        The cells, as float64 (the columns named in ``text`` are ignored).
    text : mapping
        Column index -> the text of that column's cells (one str per row, or one str
        for every row), written as given.
    newline : str
        Row terminator (after every row, the last included).

    Returns
    -------
    str
        ``newline.join(','.join(row) for row in cells) + newline``, the cells above.

    Notes
    -----
    Each run of float columns between text columns is one orjson text, split into its
    rows; the rows of every run and the text columns are then joined once, as one list
    of pieces in row-major order.
    """
    v = np.array(values, dtype=np.float64, order='C', ndmin=2)
    if v.ndim != 2:
        raise ValueError(f'values must be (rows, columns), not {v.shape}')
    rows, cols = v.shape
    if rows == 0:
        return ''
    columns: dict = {}
    for j, column in text.items():
        if not -cols <= j < cols:
            raise ValueError(f'text column {j} is not one of the {cols} columns')
        columns[j % cols] = column
    for j in range(cols):                  # a constant column (nan, a fixed draw): once
        if j not in columns and (np.all(v[:, j] == v[0, j]) or np.all(np.isnan(v[:, j]))):
            columns[j] = repr(float(v[0, j]))
    pieces: list = []                      # per row, in order: a str or a list of rows
    j = 0
    while j < cols:
        if j in columns:
            pieces.append(columns[j])
            j += 1
            continue
        end = j
        while end < cols and end not in columns:
            end += 1
        pieces.append(_float_rows(v[:, j:end]))
        j = end
    merged = [''] * (2 * len(pieces) * rows)
    width = 2 * len(pieces)
    for k, piece in enumerate(pieces):
        merged[2 * k::width] = [piece] * rows if isinstance(piece, str) else piece
        merged[2 * k + 1::width] = [','] * rows if k < len(pieces) - 1 else [newline] * rows
    return ''.join(merged)


def _float_rows(block: np.ndarray) -> list[str]:
    """Return the rows of a float block as text, e.g. ``['1.5,0.25', ...]`` (repr of each)."""
    a = np.abs(block)
    own = ~(((a >= POSITIONAL_LOW) & (a < POSITIONAL_HIGH)) | (block == 0.0))  # repr's own
    if not own.any():
        return orjson.dumps(np.ascontiguousarray(block),
                            option=_NUMPY).decode()[2:-2].split('],[')
    # Cells orjson must not write are set to nan (written "null") and filled in, in
    # row-major order, by splitting the text at every "null".
    fills = [repr(x) for x in block[own].tolist()]
    body = orjson.dumps(np.where(own, np.nan, block), option=_NUMPY).decode()[2:-2]
    parts = body.split('null')
    if len(parts) != len(fills) + 1:               # "null" is never a float's text
        raise AssertionError('orjson wrote "null" for a float')
    merged = [''] * (2 * len(fills) + 1)
    merged[0::2] = parts
    merged[1::2] = fills
    return ''.join(merged).split('],[')
