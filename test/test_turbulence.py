"""Dryden turbulence: intensities of MIL-F-8785C, variance and correlation of the samples."""

import math

import numpy as np
from p15035_autopilot.model.turbulence import (AIRSPEED_M_S, gusts, intensities, MATCHED_GAIN,
                                               UNMATCHED_GAIN)
from p15035_autopilot.sim.simulation import PlantOptions
import pytest


def test_low_altitude_intensities():
    light, moderate = intensities('light'), intensities('moderate')
    # sigma_w = 0.1 W20: 15 kt and 30 kt.
    assert light['sigma_w'] == pytest.approx(0.1 * 15 * 0.514444)
    assert moderate['sigma_v'] == pytest.approx(2 * light['sigma_v'])
    h_ft = 50 / 0.3048
    assert light['L_v'] == pytest.approx(h_ft / (0.177 + 0.000823 * h_ft) ** 1.2 * 0.3048)
    with pytest.raises(ValueError, match='severe'):
        intensities('severe')


def test_side_gust_variance_and_correlation():
    d_m, _ = gusts('light', 5, 200_000, 0.2)
    p = intensities('light')
    sigma_beta_deg = p['sigma_v'] / AIRSPEED_M_S * 180 / math.pi
    assert np.std(d_m) == pytest.approx(MATCHED_GAIN * sigma_beta_deg, rel=0.05)
    # Dryden side-gust autocorrelation at lag T = L/V: (1 - 1/2) e^-1 = 0.184.
    lag = int(round(p['L_v'] / AIRSPEED_M_S / 0.2))
    rho = np.corrcoef(d_m[:-lag], d_m[lag:])[0, 1]
    assert rho == pytest.approx(0.5 * math.exp(-1.0), abs=0.05)


def test_seeded_and_channels():
    a = PlantOptions(turbulence='moderate', turbulence_channel='both', seed=3)
    b = PlantOptions(turbulence='moderate', turbulence_channel='both', seed=4)
    np.testing.assert_array_equal(a.matched_sequence(50, 0.2), a.matched_sequence(50, 0.2))
    assert not np.allclose(a.matched_sequence(50, 0.2), b.matched_sequence(50, 0.2))
    matched = PlantOptions(turbulence='light', seed=3)
    assert matched.output_sequence(50, 0.2) is None
    unmatched = PlantOptions(turbulence='light', turbulence_channel='unmatched', seed=3)
    assert np.all(unmatched.matched_sequence(50, 0.2) == 0.0)
    _, d_u = gusts('light', 3, 100_000, 0.2)
    assert 0.3 < np.std(d_u) / UNMATCHED_GAIN / 4.0 < 1.5        # a few degrees of roll
    with pytest.raises(ValueError, match='turbulence'):
        PlantOptions(turbulence='gale')
