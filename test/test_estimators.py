"""Steady-state Kalman filter and the exact two-sample reconstruction."""

import numpy as np
from p15035_autopilot.control.estimators import (KalmanParams, make_estimator,
                                                 SteadyStateKalman, TrueState,
                                                 TwoSampleReconstructor)
from p15035_autopilot.laws.law import EstimatorStepper
from p15035_autopilot.model.plant import LateralModel
import pytest


def _open_loop(model, estimator, steps, *, x0, d=0.0, rng=None):
    """Run the plant under a known input and return the estimation errors."""
    x = np.array(x0, dtype=float)
    estimator = EstimatorStepper(estimator)
    errors = []
    for k in range(steps):
        xh = estimator.update(model.output(x))
        errors.append(np.max(np.abs(xh - x)))
        u = 0.1 * np.sin(0.3 * k)
        estimator.predict(u)
        x = model.step(x, u + d)
    return np.array(errors)


def test_kalman_converges_from_an_unknown_state(printed):
    kf = SteadyStateKalman(printed)
    assert np.all(np.abs(kf.error_poles()) < 1)
    err = _open_loop(printed, kf, 200, x0=[5, 4, 3, 2])
    assert err[0] > 1
    assert err[-1] < 1e-6


def test_kalman_is_offset_free_under_a_matched_disturbance(printed):
    kf = SteadyStateKalman(printed)
    run = EstimatorStepper(kf)
    x = np.zeros(4)
    for k in range(400):
        run.update(printed.output(x))
        u = 0.1 * np.sin(0.3 * k)
        run.predict(u)
        x = printed.step(x, u + 0.5)
    err = _open_loop(printed, kf, 400, x0=[0, 0, 0, 0], d=0.5)
    assert err[-1] < 1e-6
    assert run.disturbance_estimate == pytest.approx(0.5, abs=1e-6)
    plain = SteadyStateKalman(printed, KalmanParams(disturbance_var_deg2=0.0))
    err = _open_loop(printed, plain, 400, x0=[0, 0, 0, 0], d=0.5)
    assert err[-1] > 1e-2   # without the disturbance state the estimate is biased


@pytest.mark.parametrize('kwargs, name', [
    ({'process_var_deg2': 0.0}, 'process_var_deg2'),
    ({'measurement_var_deg2': -1.0}, 'measurement_var_deg2'),
    ({'disturbance_var_deg2': float('nan')}, 'disturbance_var_deg2'),
])
def test_kalman_refuses_bad_variances(printed, kwargs, name):
    with pytest.raises(ValueError, match=name):
        SteadyStateKalman(printed, KalmanParams(**kwargs))


def test_reconstruction_is_exact_after_two_samples(printed):
    rec = TwoSampleReconstructor(printed)
    err = _open_loop(printed, rec, 50, x0=[5, 4, 3, 2])
    assert err[0] > 1
    assert np.max(err[2:]) < 1e-9
    # ... and amplifies measurement noise by ||C2^-1||
    assert rec.noise_gain > 50


def test_reconstruction_needs_the_shift_register(printed, rng):
    T = rng.normal(size=(4, 4)) + 4 * np.eye(4)
    scrambled = LateralModel('scrambled', T @ printed.A @ np.linalg.inv(T), T @ printed.b,
                             printed.C @ np.linalg.inv(T))
    with pytest.raises(ValueError, match='shift-register'):
        TwoSampleReconstructor(scrambled)


def test_true_state_needs_the_plant_state(printed):
    with pytest.raises(ValueError, match='simulation only'):
        EstimatorStepper(TrueState(printed)).update(np.zeros(2))
    with pytest.raises(ValueError, match='unknown estimator'):
        make_estimator('luenberger', printed)
