"""AffineRows: rows derived from a readable linear function, and their float compilation."""

import numpy as np
from p15035_autopilot.laws.affine import AffineRows
import pytest


def _linear(x, m, r):
    return x[0] - 2.0 * x[1] + r, 3.0 * m, x[1]


def test_rows_are_the_function_on_unit_vectors():
    rows = AffineRows.derive(_linear, (('x', 2), ('m', 2), ('r', None)),
                             ('a', 'b0', 'b1', 'c'))
    np.testing.assert_array_equal(rows.matrix, [[1, -2, 0, 0, 1], [0, 0, 3, 0, 0],
                                                [0, 0, 0, 3, 0], [0, 1, 0, 0, 0]])
    np.testing.assert_array_equal(rows.block('m'), [[0, 0], [3, 0], [0, 3], [0, 0]])
    assert rows.index('c') == 3 and rows.width == 5
    with pytest.raises(ValueError):
        rows.matrix[0, 0] = 5.0          # read-only


@pytest.mark.parametrize('function, message', [
    (lambda x: (x[0] + 1.0,), 'at zero input'),              # a constant term
    (lambda x: (x[0] * x[1],), 'differs from the function'),  # bilinear
    (lambda x: (np.sign(x[0]) * 0.0 + abs(x[1]),), 'differs from the function'),
    (lambda x: (x[0], x[1]), '2 outputs but 1 names'),
])
def test_derive_refuses_what_is_not_linear(function, message):
    names = ('a',)
    with pytest.raises(ValueError, match=message):
        AffineRows.derive(function, (('x', 2),), names)
