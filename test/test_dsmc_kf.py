"""dsmc-kf (Gao DSMC, Kalman disturbance estimate, boundary layer) and dsmc-hold."""

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.laws.law import LawStepper
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)


def test_without_an_estimate_and_layer_it_is_gaos_dsmc():
    """Estimator 'true' has no disturbance estimate; boundary layer 0 keeps sgn(s)."""
    a = simulate(AutopilotConfig.of(law='dsmc', estimator='true'), steps=150, reference=STEP)
    b = simulate(AutopilotConfig.of(law='dsmc-kf', estimator='true'), steps=150, reference=STEP)
    np.testing.assert_array_equal(a.dD, b.dD)


def test_kalman_estimate_removes_the_disturbance_offset():
    plant = PlantOptions(disturbance_deg=0.5)
    gao = simulate(AutopilotConfig.of(law='dsmc'), steps=300, reference=STEP, plant=plant)
    kf = simulate(AutopilotConfig.of(law='dsmc-kf'), steps=300, reference=STEP, plant=plant)
    assert abs(gao.phi[-30:].mean() - 10.0) > 0.5            # Gao: ~0.75 deg offset
    assert abs(kf.phi[-30:].mean() - 10.0) < 0.01
    ap = LateralAutopilot(AutopilotConfig.of(law='dsmc-kf'))
    y = np.zeros(2)
    for _ in range(3):
        ap.step(y, 0.0)
    assert ap.law.reads_disturbance


def test_boundary_layer_makes_the_switching_term_linear_inside():
    config = AutopilotConfig.of(law='dsmc-kf', boundary_layer=2.0)
    law = LateralAutopilot(config).law
    stepper = LawStepper(law)
    x = np.zeros(4)
    x[0] = 0.5                                        # s = c^T x = 0.5 (c0 = 1), inside
    u_in = stepper.command(x, 0.0, d_hat=0.0)
    u_lin = stepper.lin[3]
    assert u_in == pytest.approx(u_lin - law.switching_gain * 0.25)
    assert stepper.command(x, 0.0, d_hat=0.3) == pytest.approx(u_in - 0.3)
    x[0] = 50.0                                       # far outside: full switching term
    stepper.command(x, 0.0)
    assert stepper.command(x, 0.0) == pytest.approx(stepper.lin[3] - law.switching_gain)


def test_bad_boundary_layer_is_refused():
    with pytest.raises(ValueError, match='0 <= boundary_layer failed'):
        LateralAutopilot(AutopilotConfig.of(law='dsmc-kf', boundary_layer=-1.0))


# --- dsmc-hold: dsmc-kf with a capture and a hold mode -----------------------------------

CAPTURE = {'q_per_s': 2.7, 'eps': 2.4, 'sliding_poles': (0.35, 0.87, 0.87), 'boundary_layer': 2.25,
           'disturbance_var_deg2': 0.01, 'process_var_deg2': 0.17, 'elevon_limit_deg': 20.0}
"""A fast capture design (near the tuned dsmc-kf of the robust set)."""


def test_hold_with_unit_gain_and_no_filter_is_dsmc_kf():
    plant = PlantOptions(gain_scale=1.3, pole_scale=0.8, disturbance_deg=0.5, noise_deg=0.2,
                         seed=7)
    kf = simulate(AutopilotConfig.of(law='dsmc-kf', **CAPTURE), steps=300, reference=STEP,
                  plant=plant)
    hold = simulate(AutopilotConfig.of(law='dsmc-hold', hold_gain=1.0, hold_filter_pole=0.0,
                                       **CAPTURE), steps=300, reference=STEP, plant=plant)
    np.testing.assert_allclose(hold.dD, kf.dD, rtol=0, atol=1e-9)


def test_hold_mode_lowers_the_noise_wander_of_a_strong_plant():
    """Strong elevons, slow poles: the corner where dsmc-kf follows its output noise."""
    from p15035_autopilot.sim.batch import BatchPlant, simulate_batch
    options = [PlantOptions(gain_scale=1.45, pole_scale=0.72, disturbance_deg=0.5,
                            noise_deg=0.2, seed=s) for s in range(16)]
    plant = BatchPlant.from_options(options, steps=300, tau_s=0.2)
    wander = {}
    for law in ('dsmc-kf', 'dsmc-hold'):
        res = simulate_batch(AutopilotConfig.of(law=law, **CAPTURE), plant, steps=300,
                             reference=STEP, record=('phi',))
        settled = res.phi[:, 100:] - 10.0                    # after 20 s
        assert np.all(np.abs(settled.mean(axis=1)) < 0.1)    # no offset either way
        wander[law] = settled.std(axis=1).mean()
    assert wander['dsmc-hold'] < 0.8 * wander['dsmc-kf']


def test_mode_holds_after_capture_and_releases_on_a_new_reference():
    config = AutopilotConfig.of(law='dsmc-hold', **CAPTURE)
    ap = LateralAutopilot(config)
    sim = PlantOptions(disturbance_deg=0.5).build(None, config.tau_s)
    modes = []
    for k in range(300):                                   # +10 deg for 30 s, then -10
        r = 10.0 if k < 150 else -10.0
        out = ap.step(sim.measure(), r)
        sim.advance(out.command.dD_deg)
        modes.append(ap.law_memory['hold'])
    modes = np.array(modes)
    samples = ap.law.capture_samples
    assert samples == round(config.gains.capture_time_s / config.tau_s)
    assert modes[0] == 0.0 and modes[149] == 1.0           # captured, then held
    first = int(np.argmax(modes))
    assert first >= samples                                # never before capture_samples
    assert modes[150] == 0.0                               # the new reference: capture
    assert modes[-1] == 1.0                                # and hold again
    assert abs(sim.true_output()[0] + 10.0) < 0.05


@pytest.mark.parametrize('change, message', [
    ({'capture_band_deg': 0.0}, '0 < capture_band_deg'),
    ({'release_band_deg': 0.2}, 'release_band_deg > capture_band_deg'),
    ({'hold_filter_pole': 1.0}, '0 <= hold_filter_pole < 1'),
    ({'hold_gain': 0.0}, '0 < hold_gain <= 1'),
    ({'hold_gain': 1.5}, '0 < hold_gain <= 1'),
    ({'capture_time_s': -1.0}, '0 <= capture_time_s'),
    ({'hold_ramp_s': -1.0}, '0 <= hold_ramp_s'),
])
def test_bad_hold_parameters_are_refused(change, message):
    with pytest.raises(ValueError, match=message):
        LateralAutopilot(AutopilotConfig.of(law='dsmc-hold', **change))
