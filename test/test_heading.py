"""Test the heading outer loop (p15035_autopilot.model.heading)."""

import numpy as np
from p15035_autopilot.control.autopilot import LateralAutopilot
from p15035_autopilot.model.heading import HeadingLoop
from p15035_autopilot.sim.simulation import PlantOptions
import pytest


def test_heading_loop_is_bank_limited_and_wraps():
    loop = HeadingLoop(gain=2.0, bank_limit_deg=15.0)
    assert loop.step(90.0, 0.0) == 15.0
    assert loop.step(-90.0, 0.0) == -15.0
    assert loop.step(3.0, 0.0) == pytest.approx(6.0)
    assert loop.step(-179.0, 179.0) == pytest.approx(4.0)  # 2 deg to the right, across 180
    with pytest.raises(ValueError, match='bank_limit_deg'):
        HeadingLoop(bank_limit_deg=-1.0)


def _heading_run(psi_ref_deg, bank_limit_deg, samples=600):
    from p15035_autopilot.control.autopilot import AutopilotConfig
    ap = LateralAutopilot(AutopilotConfig.of(law='mrsmc', elevon_limit_deg=25.0))
    loop = HeadingLoop(gain=1.0, integral_gain_per_s=0.2, bank_limit_deg=bank_limit_deg)
    sim = PlantOptions().build(None, 0.2)
    rolls, psis = [], []
    for _ in range(samples):
        phi, psi = sim.measure()
        out = ap.step(sim.measure(), loop.step(psi_ref_deg, psi))
        sim.advance(out.command.dD_deg)
        rolls.append(phi)
        psis.append(psi)
    return np.array(rolls), np.array(psis)


def test_heading_loop_steers_heading_through_roll_on_the_plant():
    """Outer loop + MR-SMC on the printed model: heading reaches 10 deg, bank within limit."""
    rolls, psis = _heading_run(10.0, 20.0)
    assert abs(psis[-1] - 10.0) < 0.05
    assert np.max(np.abs(rolls)) <= 20.0 + 0.5
    # one input: the steady roll is fixed by the heading (rank-one DC map 170 : 140)
    assert rolls[-1] == pytest.approx(10.0 * 170.0 / 140.0, abs=0.1)


def test_heading_loop_bank_limit_caps_the_reachable_heading():
    rolls, psis = _heading_run(20.0, 20.0)
    assert np.max(np.abs(rolls)) <= 20.0 + 1e-6
    assert psis[-1] == pytest.approx(20.0 * 140.0 / 170.0, abs=0.05)
