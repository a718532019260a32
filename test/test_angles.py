"""Test the angle helpers of the core (p15035_autopilot.model.angles)."""

import math

from p15035_autopilot.model import angles as a
import pytest


@pytest.mark.parametrize('angle, wrapped', [(0.0, 0.0), (180.0, -180.0), (-180.0, -180.0),
                                            (190.0, -170.0), (-190.0, 170.0), (720.5, 0.5)])
def test_wrap_180_maps_onto_minus_180_to_180(angle, wrapped):
    assert a.wrap_180(angle) == pytest.approx(wrapped)
    assert -180.0 <= a.wrap_180(angle) < 180.0


def test_wrap_pi_maps_onto_minus_pi_to_pi():
    for angle in (0.0, 3.0, 4.0, -4.0, 10 * math.pi + 0.25):
        w = a.wrap_pi(angle)
        assert -math.pi <= w < math.pi
        assert math.isclose(math.remainder(angle - w, 2 * math.pi), 0.0, abs_tol=1e-12)


def test_unwrap_keeps_heading_continuous():
    assert a.unwrap_deg(179.0, -179.0) == pytest.approx(181.0)
    assert a.unwrap_deg(None, -179.0) == -179.0
    assert a.unwrap_deg(-365.0, 0.0) == pytest.approx(-360.0)
