"""dsmc-sta (super-twisting on the paper's surface) and dsmc-hold's release on persistent error."""

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.laws.law import LawStepper
from p15035_autopilot.model.disturbances import Profile
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)


def _law(**changes):
    return LateralAutopilot(AutopilotConfig.of(law='dsmc-sta', estimator='true',
                                               **changes)).law


@pytest.mark.parametrize('s0', [0.02, 0.7, -3.0, 40.0])
def test_the_implicit_step_lands_where_the_backward_euler_equation_says(s0):
    law = _law(sta_k1=2.0, sta_k2=0.0, q_per_s=0.5)
    tau, decay = law.reaching.tau_s, 1.0 - law.reaching.q_per_s * law.reaching.tau_s
    stepper = LawStepper(law)
    x = np.zeros(4)
    x[0] = s0 / law.c[0]
    u = stepper.command(x, 0.0)
    s_next = law.c @ (law.A @ x + law.b * u)                 # the design model, no d
    # s+ + tau k1 |s+|^(1/2) sgn(s+) = (1 - q tau) s, and |s+| < |z| (no overshoot).
    z = decay * s0
    assert s_next + tau * 2.0 * np.sqrt(abs(s_next)) * np.sign(s_next) == pytest.approx(z)
    assert np.sign(s_next) == np.sign(s0) and abs(s_next) < abs(z)


def test_integral_absorbs_a_constant_disturbance_and_stops_when_limited():
    plant = PlantOptions(disturbance_deg=0.5)
    res = simulate(AutopilotConfig.of(law='dsmc-sta', estimator='reconstruct',
                                      boundary_layer=0.5), steps=300, reference=STEP,
                   plant=plant)
    assert abs(res.phi[-50:].mean() - 10.0) < 0.01           # no offset without d_hat
    law = _law(sta_k2=1.0, boundary_layer=0.0)
    stepper = LawStepper(law)
    x = np.zeros(4)
    x[0] = 1.0 / law.c[0]
    u = stepper.command(x, 0.0)
    stepper.applied(u)
    v1 = stepper.state['v']
    assert v1 == pytest.approx(-law.reaching.tau_s * 1.0)
    u = stepper.command(x, 0.0)
    stepper.applied(u - 5.0)                                 # the mixer limited it
    assert stepper.state['v'] == v1


def test_sta_gains_are_checked():
    with pytest.raises(ValueError, match='sta_k1'):
        _law(sta_k1=0.0)
    with pytest.raises(ValueError, match='sta_k2'):
        _law(sta_k2=-1.0)


def test_hold_leaves_hold_on_a_persistent_error_inside_the_release_band():
    capture = {'q_per_s': 2.7, 'eps': 2.4, 'sliding_poles': (0.35, 0.87, 0.87),
               'boundary_layer': 2.25, 'disturbance_var_deg2': 0.01,
               'process_var_deg2': 0.17, 'elevon_limit_deg': 20.0, 'hold_gain': 0.3,
               'hold_filter_pole': 0.95, 'release_band_deg': 5.0}
    config = AutopilotConfig.of(law='dsmc-hold', **capture)
    ap = LateralAutopilot(config)
    # A slow 1.5 deg sine: the held law lags it by more than the capture band for many
    # samples while staying far inside the 5 deg release band.
    sim = PlantOptions(disturbances=(Profile('sine', size_deg=1.5, period_s=30.0,
                                             time_s=20.0),)).build(None, config.tau_s)
    modes, errors = [], []
    for k in range(400):
        out = ap.step(sim.measure(), 10.0)
        sim.advance(out.command.dD_deg)
        modes.append(ap.law_memory['hold'])
        errors.append(abs(sim.true_output()[0] - 10.0))
    modes = np.array(modes)
    assert modes[90] == 1.0                                  # held before the sine
    released = np.nonzero(np.diff(modes[100:]) < 0)[0]
    assert released.size >= 1                                # and left hold in it
    # Released on the persistent error it stays within 1.5 deg; with the release band as
    # the only exit the same design sat in hold until the error passed 5 deg (5.17).
    assert max(errors[100:]) < 1.5
