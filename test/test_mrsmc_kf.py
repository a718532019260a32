"""mrsmc-kf (MR-SMC (35) minus the Kalman disturbance estimate) and the d, d-dot filter.

batch = simulate to 1e-9 for this law on every disturbance profile and fault is
test_disturbances.py's (parametrised over every registered law).
"""

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.control.estimators import KalmanParams, SteadyStateKalman
from p15035_autopilot.laws.law import EstimatorStepper, LawStepper
from p15035_autopilot.model.disturbances import Profile
from p15035_autopilot.model.references import Reference
from p15035_autopilot.sim.simulation import PlantOptions, simulate
import pytest

STEP = Reference('step', 10.0)


def test_without_a_disturbance_estimate_it_is_mrsmc():
    """The reconstruct estimator has no d_hat and the boost is 0: the law is (35) itself."""
    plant = PlantOptions(disturbance_deg=0.3, noise_deg=0.05, seed=3)
    a = simulate(AutopilotConfig.of(law='mrsmc', estimator='reconstruct'), steps=150,
                 reference=STEP, plant=plant)
    b = simulate(AutopilotConfig.of(law='mrsmc-kf', estimator='reconstruct'), steps=150,
                 reference=STEP, plant=plant)
    np.testing.assert_allclose(b.dD, a.dD, rtol=0, atol=1e-12)


def test_the_estimate_removes_mrsmcs_constant_disturbance_offset():
    plant = PlantOptions(disturbance_deg=0.5, gain_scale=0.8, pole_scale=1.1)
    mr = simulate(AutopilotConfig.of(law='mrsmc'), steps=300, reference=STEP, plant=plant)
    kf = simulate(AutopilotConfig.of(law='mrsmc-kf'), steps=300, reference=STEP, plant=plant)
    assert abs(mr.phi[-50:].mean() - 10.0) > 0.1             # (35) alone: an offset
    assert abs(kf.phi[-50:].mean() - 10.0) < 0.01
    assert np.max(np.abs(kf.phi[50:] - 10.0)) < 0.5          # settled within 10 s
    assert np.max(np.abs(kf.phi)) < 12.0                     # overshoot < 20 %
    assert np.max(np.abs(kf.dD)) < 20.0                      # inside the elevon limit


@pytest.mark.parametrize('boost, pole', [(0.0, 0.0), (0.7, 0.9)])
def test_reaching_law_on_the_design_model_carries_the_estimate_error(boost, pole):
    """sigma(k+1) = phi(k) sigma(k) + S b (d - d_f) on x+ = A x + b (u + d)."""
    law = LateralAutopilot(AutopilotConfig.of(
        law='mrsmc-kf', phi_r=0.4, reaching_boost=boost, reaching_width=0.5,
        compensation_pole=pole)).law
    rng = np.random.default_rng(5)
    stepper = LawStepper(law)
    x = rng.normal(size=4)
    stepper.command(x, 2.0)                                  # w(0) = x(0)
    stepper.applied(stepper.command(x, 2.0))
    d_f = 0.0
    for _ in range(5):
        d, d_hat, r = rng.normal(scale=0.5, size=3)
        u = stepper.command(x, r, d_hat=d_hat)
        sigma, w = stepper.sigma, np.array(stepper.memory[:4])
        d_f = pole * d_f + (1.0 - pole) * d_hat
        stepper.applied(u)
        x = law.A @ x + law.b * (u + d)
        w_next = np.array(stepper.memory[:4])
        assert stepper.state['d_filtered'] == pytest.approx(d_f)
        assert np.allclose(w_next, law.reference.G @ w + law.reference.H * r)
        phi = law.phi_r * (1.0 - boost * abs(sigma) / (abs(sigma) + 0.5))
        assert 0.4 * (1.0 - boost) <= phi <= 0.4
        assert law.S @ (x - w_next) == pytest.approx(phi * sigma + law.Sb * (d - d_f))


@pytest.mark.parametrize('changes, name', [
    ({'phi_r': 1.0}, 'phi_r'),
    ({'phi_r': 0.0}, 'phi_r'),
    ({'reference_poles': (0.9044, 1.2, 0.6, 0.6)}, 'reference_poles'),
    ({'sliding_poles': (0.5, 0.5)}, 'sliding_poles'),
    ({'disturbance_rate_var_deg2': -1e-3}, 'disturbance_rate_var_deg2'),
    ({'reaching_boost': 1.0}, 'reaching_boost'),
    ({'reaching_width': 0.0}, 'reaching_width'),
    ({'compensation_pole': 1.0}, 'compensation_pole'),
])
def test_bad_parameters_are_refused_with_their_name(changes, name):
    with pytest.raises(ValueError, match=name):
        LateralAutopilot(AutopilotConfig.of(law='mrsmc-kf', **changes))


def test_second_order_disturbance_model_tracks_a_ramp_without_lag(printed):
    """d, d-dot: a ramp of the matched disturbance is estimated with no steady lag."""
    def lag(params):
        run = EstimatorStepper(SteadyStateKalman(printed, params))
        x, errors = np.zeros(4), []
        for k in range(600):
            d = 0.004 * k                                     # 0.02 deg/s
            run.update(printed.output(x))
            errors.append(run.disturbance_estimate - d)
            u = 0.1 * np.sin(0.3 * k)
            run.predict(u)
            x = printed.step(x, u + d)
        return abs(errors[-1])
    constant = lag(KalmanParams(disturbance_var_deg2=1e-3))
    second = lag(KalmanParams(disturbance_var_deg2=1e-3, disturbance_rate_var_deg2=1e-5))
    assert constant > 0.01                                    # a constant model lags
    assert second < 1e-6


def test_rate_variance_zero_is_todays_filter(printed):
    a = SteadyStateKalman(printed, KalmanParams(disturbance_var_deg2=1e-3))
    assert a.size == 5 and a.gain.shape == (5, 2)
    b = SteadyStateKalman(printed, KalmanParams(disturbance_var_deg2=1e-3,
                                                disturbance_rate_var_deg2=1e-5))
    assert b.size == 6 and np.all(np.abs(b.error_poles()) < 1)


def test_a_sine_on_a_constant_disturbance_leaves_no_offset_and_a_smaller_error():
    """A 0.3 deg sine of 10 s period on a constant 0.4 deg (defaults of both laws)."""
    plant = PlantOptions(disturbance_deg=0.4, disturbances=(
        Profile('sine', size_deg=0.3, period_s=10.0, time_s=0.0),))
    err = {}
    for law in ('mrsmc', 'mrsmc-kf'):
        res = simulate(AutopilotConfig.of(law=law), steps=400, reference=STEP, plant=plant)
        err[law] = res.phi[100:] - 10.0                     # 20 s to 80 s: 6 periods
    assert abs(err['mrsmc'].mean()) > 0.1 and abs(err['mrsmc-kf'].mean()) < 0.02
    rms = {law: np.sqrt(np.mean(e ** 2)) for law, e in err.items()}
    assert rms['mrsmc-kf'] < rms['mrsmc']
