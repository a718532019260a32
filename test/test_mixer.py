"""Elevon mixing: signs, per-surface limits after mixing, applied dD fed back."""

import math

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.control.mixer import ElevonMixer, unmix
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import simulate
import pytest


def test_signs_and_inverse():
    cmd = ElevonMixer().mix(4.0)
    # positive dD (roll right): left trailing edge down, right up
    assert (cmd.left_deg, cmd.right_deg) == (2.0, -2.0)
    assert cmd.dD_deg == 4.0 and cmd.dA_deg == 0.0 and not cmd.saturated
    cmd = ElevonMixer(trim_deg=1.5).mix(-3.0)
    assert (cmd.left_deg, cmd.right_deg) == (0.0, 3.0)
    assert unmix(cmd.left_deg, cmd.right_deg) == (-3.0, 1.5)


def test_limits_apply_per_surface_after_mixing():
    mixer = ElevonMixer(limit_deg=10.0, trim_deg=4.0)
    cmd = mixer.mix(20.0)
    assert cmd.left_deg == 10.0      # 4 + 10 clipped
    assert cmd.right_deg == -6.0     # 4 - 10 within limits
    assert cmd.dD_deg == 16.0 and cmd.saturated and cmd.demanded_dD_deg == 20.0
    cmd = mixer.mix(-100.0)
    assert (cmd.left_deg, cmd.right_deg) == (-10.0, 10.0)
    assert mixer.neutral().dD_deg == 0.0 and mixer.neutral().dA_deg == 4.0


@pytest.mark.parametrize('kwargs, message', [
    ({'limit_deg': 0.0}, 'limit_deg > 0'),
    ({'limit_deg': 5.0, 'trim_deg': 5.0}, 'trim_deg'),
    ({'trim_deg': math.nan}, 'trim_deg'),
])
def test_bad_mixer_settings_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ElevonMixer(**kwargs)


def test_non_finite_demand_refused():
    with pytest.raises(ValueError, match='finite'):
        ElevonMixer().mix(math.nan)


def test_estimator_sees_the_applied_not_the_demanded_input():
    cfg = AutopilotConfig.of(law='mrsmc', estimator='kalman', elevon_limit_deg=2.0)
    r = simulate(cfg, steps=200, reference=Reference('square', 10.0, 20.0))
    assert np.max(np.abs(r.dL)) <= 2.0 and np.max(np.abs(r.dR)) <= 2.0
    saturated = np.abs(r.dD - r.dD_demanded) > 1e-9
    assert saturated.sum() > 5
    # noise free: the estimate tracks the true state exactly despite saturation
    assert np.max(np.abs(r.x_hat - r.x)) < 1e-9
