"""Sliding-surface design by pole placement in regular form and LQ."""

import numpy as np
from p15035_autopilot.model.surface import (
    check_surface, lq_surface, place_surface, regular_form, sliding_poles, SurfaceDesignError)
import pytest


def test_companion_surface_is_characteristic_polynomial(printed):
    c = place_surface(printed.A, printed.b, (0.5, 0.5, 0.5))
    np.testing.assert_allclose(c, [1, -1.5, 0.75, -0.125], atol=1e-12)
    c = place_surface(printed.A, printed.b, (0.2, 0.4 + 0.3j, 0.4 - 0.3j))
    np.testing.assert_allclose(c, np.poly([0.2, 0.4 + 0.3j, 0.4 - 0.3j]).real, atol=1e-12)
    assert c @ printed.b == pytest.approx(1.0)


def test_general_controllable_pair(printed, rng):
    # The same plant in scrambled coordinates: A' = T A T^-1, b' = T b.
    T = rng.normal(size=(4, 4)) + 4 * np.eye(4)
    A, b = T @ printed.A @ np.linalg.inv(T), T @ printed.b
    poles = (0.3, 0.5, 0.7)
    c = place_surface(A, b, poles)
    assert c @ b == pytest.approx(1.0)
    np.testing.assert_allclose(np.sort(sliding_poles(A, b, c).real), poles, atol=1e-7)
    Tr, Abar, beta = regular_form(A, b)
    np.testing.assert_allclose(Tr @ b, [0, 0, 0, beta], atol=1e-12)
    np.testing.assert_allclose(Tr @ Tr.T, np.eye(4), atol=1e-12)


@pytest.mark.parametrize('poles, message', [
    ((1.2, 0.5, 0.5), 'inside the unit circle'),
    ((0.5, 0.5), 'need 3'),
    ((0.5, 0.5 + 0.1j, 0.5 + 0.1j), 'conjugate'),
    ((0.5, float('nan'), 0.5), 'finite'),
])
def test_bad_poles_refused(printed, poles, message):
    with pytest.raises(SurfaceDesignError, match=message):
        place_surface(printed.A, printed.b, poles)


def test_uncontrollable_pair_refused():
    A = np.diag([0.5, 0.6, 0.7])
    b = np.array([1.0, 1.0, 0.0])
    with pytest.raises(SurfaceDesignError, match='not controllable'):
        place_surface(A, b, (0.1, 0.2))
    with pytest.raises(SurfaceDesignError, match='not controllable'):
        lq_surface(A, b)


def test_surface_with_cb_zero_refused(printed):
    with pytest.raises(SurfaceDesignError, match='c\\^T b = 0'):
        check_surface(printed.A, printed.b, np.array([0.0, 1.0, 0.0, 0.0]))
    with pytest.raises(SurfaceDesignError, match='unstable'):
        check_surface(printed.A, printed.b, np.array([1.0, -3.0, 0.0, 0.0]))


def test_lq_surface_is_optimal_over_the_sliding_mode(printed, rng):
    A, b = printed.A, printed.b
    c_lq = lq_surface(A, b)
    c_pp = place_surface(A, b, (0.5, 0.5, 0.5))
    assert np.all(np.abs(sliding_poles(A, b, c_lq)) < 1)
    T, Abar, _ = regular_form(A, b)

    def cost(c, x1):
        cbar = c @ T.T
        K = cbar[:-1] / cbar[-1]
        J = 0.0
        for _ in range(2000):
            x2 = -K @ x1
            J += x1 @ x1 + x2 * x2 + 1.0 * x2 * x2   # Q = I (T orthogonal) plus r = 1
            x1 = Abar[:-1, :-1] @ x1 + Abar[:-1, -1] * x2
        return J

    for _ in range(5):
        x1 = rng.normal(size=3)
        assert cost(c_lq, x1) <= cost(c_pp, x1) + 1e-9
    with pytest.raises(SurfaceDesignError, match='positive semi-definite'):
        lq_surface(A, b, -np.eye(4))
