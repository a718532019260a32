"""AffineRows: rows derived from a readable linear function, and their float compilation."""

import numpy as np
from p15035_autopilot.laws.affine import AffineRows, compile_floats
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


def test_compiled_floats_equal_the_matrix_product():
    rng = np.random.default_rng(1)
    first = AffineRows(('p0', 'p1', 'p2'), (('z', 4),), rng.normal(size=(3, 4)))
    shift = AffineRows(('q0', 'q1'), (('p', 3),), np.array([[0.0, 1.0, 0.0], [0.5, 0, -2]]))
    f = compile_floats([('p', first, ['a', 'b', 'c', 'd']), ('q', shift, ['p0', 'p1', 'p2'])],
                       [('a', 'b', 'c'), 'd'], ('p', 'q'), total='q')
    z = rng.normal(size=4)
    p, q, total = f(tuple(z[:3]), float(z[3]))
    np.testing.assert_allclose(p, first.matrix @ z, rtol=1e-15)
    np.testing.assert_allclose(q, shift.matrix @ (first.matrix @ z), rtol=1e-15)
    assert total == pytest.approx(sum(q))
    assert 'q0 =' not in f.source          # a pure copy is another name, not a line


def test_compile_refuses_to_overwrite_its_inputs():
    rows = AffineRows(('a0',), (('a', 1),), np.array([[2.0]]))
    with pytest.raises(ValueError, match='redefine'):
        compile_floats([('a', rows, ['a0'])], ['a0'], ('a',))
