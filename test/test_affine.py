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


def _near_cancelling(extra=0.0):
    # s = c (x - g u_ss) on a shift register whose (I - A)^-1 b is 6e8 per unit and whose
    # surface c sums to 2e-7 (the 100 Hz X8's dsmc-kf): e = x - x_ss loses 1e-7 of x.
    c = np.array([1.0, -2.82605805, 2.65968223, -0.83362399])
    c[3] -= c.sum() - 1.9e-7
    g = np.full(4, 5.68e9)

    def f(x, r):
        e = x - g * (r / 10.1)
        return (c @ e + extra * abs(x[1]), r)      # z[1] < 0 at the test point
    return f


def test_derive_accepts_a_linear_function_with_a_large_rounding_floor():
    """Rounding of 1e-9 of the outputs' size is not taken for non-linearity (100 Hz X8)."""
    f = _near_cancelling()
    rows = AffineRows.derive(f, (('x', 4), ('r', None)), ('s', 'r'))
    z = np.random.default_rng(7).normal(size=5)
    want = f(z[:4], float(z[4]))[0]
    miss = abs(rows.matrix[0] @ z - want)
    assert 0.0 < miss < 1e-5 * abs(want)           # rounding, not exact, and small
    assert abs(rows.matrix[0, :4].sum() - 1.9e-7) < 1e-12    # the x columns are c exactly


def test_derive_sees_a_small_non_linearity_above_the_rounding_floor():
    """abs() of 1e-4 of the size is found although the floor is 1e-9 of it (2nd check)."""
    with pytest.raises(ValueError, match='matrix @ z differs'):
        AffineRows.derive(_near_cancelling(extra=1e-2), (('x', 4), ('r', None)), ('s', 'r'))
