"""The float fast path of LateralAutopilot.step agrees with the formulas as written.

The estimator, the laws and the mixer run on plain floats with fused gains (see the Notes of
each class). Here the same controller is written the straightforward way, in numpy, as the
paper's equations read (the code the fast path replaced), and both run the same long closed
loops: every law x every estimator, mismatched plants, disturbance, output noise and
active surface limits. Every signal must agree to 1e-12 relative to its size (see
FROM_STATES for the few measured against the size of the states they are formed from).
"""

import math

import numpy as np
from p15035_autopilot.autopilot import AutopilotConfig, LateralAutopilot, LAWS
from p15035_autopilot.mixer import ElevonCommand, ElevonMixer
from p15035_autopilot.references import Reference
from p15035_autopilot.simulation import PlantOptions
import pytest

RTOL = 1e-12
STEPS = 1500


# --- the reference: formulas as written, numpy --------------------------------------------

class KalmanReference:
    """x_hat(k|k) = prior + L (y - C prior); prior(k+1) = A x_hat(k|k) + b u(k)."""

    def __init__(self, est):
        self.L, self.A, self.b, self.C, self.n = est.gain, est._A, est._b, est._C, est.n
        self.augmented = est.augmented
        self.prior = np.zeros(self.A.shape[0])
        self.post = self.prior.copy()

    def update(self, y, x_true):
        self.post = self.prior + self.L @ (y - self.C @ self.prior)
        return self.post[:self.n].copy()

    def predict(self, u):
        self.prior = self.A @ self.post + self.b * u

    @property
    def disturbance_estimate(self):
        return float(self.post[self.n]) if self.augmented else 0.0


class ReconstructReference:
    """x(k) = [C2^-1 y(k), C2^-1 y(k-2)]."""

    def __init__(self, est):
        self.inv = est._inv
        self.history = [np.zeros(2), np.zeros(2)]
        self.disturbance_estimate = 0.0

    def update(self, y, x_true):
        older = self.history[0]
        self.history = [self.history[1], np.asarray(y, dtype=float)]
        return np.concatenate([self.inv @ y, self.inv @ older])

    def predict(self, u):
        pass


class TrueReference:
    disturbance_estimate = 0.0

    def __init__(self, est):
        pass

    def update(self, y, x_true):
        return np.array(x_true, dtype=float)

    def predict(self, u):
        pass


class DSMCReference:
    """(19) on e = x - x_ss(r): u = u_ss - (c^T A e - s + q tau s + eps tau sgn s) / c^T b."""

    def __init__(self, law):
        self.A, self.b, self.C, self.c = law.A, law.b, law.C, law.c
        self.cb = float(self.c @ self.b)
        self.g = np.linalg.solve(np.eye(4) - self.A, self.b)
        rl = law.reaching
        self.q, self.eps, self.tau = rl.q, rl.eps, rl.tau_s

    def command(self, x, r):
        u_ss = r / float(self.C[0] @ self.g)
        x_ss = self.g * u_ss
        self.reference_outputs = self.C @ x_ss
        e = x - x_ss
        s = float(self.c @ e)
        self.sigma = s
        return u_ss - (self.c @ self.A @ e - s + self.q * self.tau * s
                       + self.eps * self.tau * np.sign(s)) / self.cb

    def applied(self, x, u):
        pass


class DSMCDEReference(DSMCReference):
    """d_hat(k) = (c^T b)^-1 c^T (x(k) - A x(k-1) - b u(k-1)), filtered; u = u_gao - d_f."""

    def __init__(self, law):
        super().__init__(law)
        self.a = law.filter_pole
        self.d_hat = 0.0
        self.prev = None

    def command(self, x, r):
        if self.prev is not None:
            x_prev, u_prev = self.prev
            raw = float(self.c @ (x - self.A @ x_prev - self.b * u_prev)) / self.cb
            self.d_hat = self.a * self.d_hat + (1 - self.a) * raw
        return super().command(x, r) - self.d_hat

    def applied(self, x, u):
        self.prev = (np.array(x, dtype=float), float(u))


class MRSMCReference:
    """(35): u = (S b)^-1 (S (G - A) w + S H r) + (S b)^-1 (phi_r sigma - S A e)."""

    def __init__(self, law):
        self.A, self.b, self.S, self.phi_r = law.A, law.b, law.S, law.phi_r
        rm = law.reference
        self.G, self.H, self.C = rm.G, rm.H, rm.C
        self.Sb = float(self.S @ self.b)
        self.w = None

    def command(self, x, r):
        if self.w is None:
            self.w = np.array(x, dtype=float)
        w = self.w
        e = x - w
        self.sigma = float(self.S @ e)
        self.reference_outputs = self.C @ w
        u = (self.S @ (self.G - self.A) @ w + float(self.S @ self.H) * r) / self.Sb + (
            self.phi_r * self.sigma - self.S @ self.A @ e) / self.Sb
        self.w = self.G @ w + self.H * r
        return float(u)

    def applied(self, x, u):
        pass


class PIDReference:
    """Angle loop, rate loop P/I/D + FF, integrator clamp, no integration into a limit."""

    def __init__(self, law):
        self.law = law
        self.c_phi = np.asarray(law.C, dtype=float)[0]
        self.w_prev = self.c_phi @ np.linalg.inv(law.A)
        self.g_prev = float(self.w_prev @ law.b)
        self.g = np.linalg.solve(np.eye(4) - law.A, law.b)
        self.integrator, self.u_prev, self.err_prev, self.sat_dir = 0.0, 0.0, None, 0.0

    def command(self, x, r):
        p = self.law
        phi = float(self.c_phi @ x)
        rate = (phi - (float(self.w_prev @ x) - self.g_prev * self.u_prev)) / p.tau_s
        self.sigma = phi - r
        self.reference_outputs = p.C @ (self.g * (r / float(self.c_phi @ self.g)))
        rate_dem = min(max((r - phi) / p.time_constant_s, -p.max_rate_deg_s), p.max_rate_deg_s)
        err = rate_dem - rate
        d_int = p.ki * err * p.tau_s
        if not self.sat_dir * d_int > 0:
            lim = p.integrator_limit_deg
            self.integrator = min(max(self.integrator + d_int, -lim), lim)
        deriv = 0.0 if self.err_prev is None else (err - self.err_prev) / p.tau_s
        self.err_prev = err
        self.demanded = p.ff * rate_dem + p.kp * err + self.integrator + p.kd * deriv
        return self.demanded

    def applied(self, x, u):
        diff = self.demanded - u
        self.sat_dir = 0.0 if abs(diff) <= 1e-12 else math.copysign(1.0, diff)
        self.u_prev = float(u)


class LQRReference:
    """u = u_ss - K_x (x - x_ss) - k_i xi; xi += tau (phi - r) unless into a limit."""

    def __init__(self, law):
        self.law = law
        self.c_phi = np.asarray(law.C, dtype=float)[0]
        self.g = np.linalg.solve(np.eye(4) - law.A, law.b)
        self.xi = 0.0

    def command(self, x, r):
        q = self.law
        u_ss = r / float(self.c_phi @ self.g)
        x_ss = self.g * u_ss
        self.reference_outputs = q.C @ x_ss
        self.sigma = float(self.c_phi @ x) - r
        self.demanded = u_ss - float(q.K_x @ (x - x_ss)) - q.k_i * self.xi
        return self.demanded

    def applied(self, x, u):
        diff = self.demanded - u
        sat_dir = 0.0 if abs(diff) <= 1e-12 else math.copysign(1.0, diff)
        d_xi = self.law.tau_s * self.sigma
        if not sat_dir * (-self.law.k_i * d_xi) > 0:
            self.xi += d_xi


ESTIMATOR_REFERENCES = {'kalman': KalmanReference, 'reconstruct': ReconstructReference,
                        'true': TrueReference}
LAW_REFERENCES = {'dsmc': DSMCReference, 'dsmc-de': DSMCDEReference, 'mrsmc': MRSMCReference,
                  'pid': PIDReference, 'lqr': LQRReference}


def reference_step(est, law, lim, trim, y, r, x_true):
    """One step of the reference controller: (left, right, demanded, sigma, x_hat, ref)."""
    x_hat = est.update(y, x_true)
    demanded = float(law.command(x_hat, r))
    left = min(max(trim + 0.5 * demanded, -lim), lim)
    right = min(max(trim - 0.5 * demanded, -lim), lim)
    law.applied(x_hat, left - right)
    est.predict(left - right)
    return left, right, demanded, float(law.sigma), x_hat, np.array(law.reference_outputs)


# --- the comparison -----------------------------------------------------------------------

def _run_both(config, plant_options, steps=STEPS, x0=(2.0, 1.0, 0.0, -1.0)):
    """Close the loop with the fast path; feed the reference the same measurements."""
    fast = LateralAutopilot(config)
    est = ESTIMATOR_REFERENCES[config.estimator](fast.estimator)
    law = LAW_REFERENCES[config.law](fast.law)
    lim, trim = fast.mixer.limit_deg, fast.mixer.trim_deg
    sim = plant_options.build(x0, config.tau_s)
    ref = Reference('square', 10.0, 24.0)
    names = ('left', 'right', 'demanded', 'sigma', 'x_hat', 'reference_outputs', 'd_est')
    a = {n: [] for n in names}
    b = {n: [] for n in names}
    extra_a, extra_b = [], []
    for k in range(steps):
        r = ref(k * config.tau_s)
        y = sim.measure()
        out = fast.step(y, r, x_true=sim.x)
        c = out.command
        for n, v in zip(names, (c.left_deg, c.right_deg, c.demanded_dD_deg, out.sigma,
                                out.x_hat, out.reference_outputs,
                                fast.estimator.disturbance_estimate)):
            a[n].append(v)
        for n, v in zip(names, reference_step(est, law, lim, trim, y, r, sim.x)
                        + (est.disturbance_estimate,)):
            b[n].append(v)
        if config.law == 'dsmc-de':
            extra_a.append(fast.law.d_hat)
            extra_b.append(law.d_hat)
        elif config.law == 'mrsmc':
            extra_a.append(fast.law.w)
            extra_b.append(law.w)
        elif config.law == 'pid':
            extra_a.append(fast.law.integrator)
            extra_b.append(law.integrator)
        elif config.law == 'lqr':
            extra_a.append(fast.law.xi)
            extra_b.append(law.xi)
        sim.advance(c.dD_deg)
    if extra_a:
        a['law_state'], b['law_state'] = extra_a, extra_b
    return ({n: np.asarray(v, dtype=float) for n, v in a.items()},
            {n: np.asarray(v, dtype=float) for n, v in b.items()})


# Small differences of state-sized terms (s = c^T (x - x_ss), S (x - w), the disturbance
# estimates): their rounding is that of the states (~600 here), so they are measured
# against the state size; every other signal against its own size.
FROM_STATES = ('sigma', 'd_est', 'law_state')


def _worst_relative(a, b):
    worst = {}
    state_size = float(np.max(np.abs(b['x_hat'])))
    for n in a:
        scale = max(1.0, float(np.max(np.abs(b[n]))))
        if n in FROM_STATES:
            scale = max(scale, state_size)
        worst[n] = float(np.max(np.abs(a[n] - b[n]))) / scale
    return worst


PLANTS = {
    'noise+disturbance': PlantOptions(gain_scale=1.3, pole_scale=0.8, disturbance_deg=0.5,
                                      disturbance_sine_deg=0.3, disturbance_period_s=9.0,
                                      noise_deg=0.2, seed=5),
    'nominal': PlantOptions(),
}


@pytest.mark.parametrize('plant', sorted(PLANTS))
@pytest.mark.parametrize('estimator', ['kalman', 'reconstruct', 'true'])
@pytest.mark.parametrize('law', sorted(LAWS))
def test_fast_path_matches_the_formulas(law, estimator, plant):
    config = AutopilotConfig(law=law, estimator=estimator, elevon_limit_deg=4.0, trim_deg=0.5)
    a, b = _run_both(config, PLANTS[plant])
    worst = _worst_relative(a, b)
    assert max(worst.values()) <= RTOL, worst
    # The limits were active, so the applied-dD feedback is exercised.
    saturated = np.abs((b['left'] - b['right']) - b['demanded']) > 1e-9
    assert saturated.mean() > 0.01


@pytest.mark.parametrize('law', sorted(LAWS))
def test_fast_path_matches_without_the_disturbance_state(law):
    config = AutopilotConfig(law=law, disturbance_var_deg2=0.0, elevon_limit_deg=6.0)
    a, b = _run_both(config, PLANTS['noise+disturbance'], steps=600)
    assert max(_worst_relative(a, b).values()) <= RTOL


@pytest.mark.parametrize('law', sorted(LAWS))
def test_reset_replays_the_same_run(law):
    config = AutopilotConfig(law=law, elevon_limit_deg=5.0)
    ys = np.random.default_rng(3).normal(0.0, 2.0, size=(80, 2))
    ap = LateralAutopilot(config)
    first = [ap.step(y, 5.0) for y in ys]
    ap.reset()
    again = [ap.step(y, 5.0) for y in ys]
    fresh = LateralAutopilot(config)
    new = [fresh.step(y, 5.0) for y in ys]
    for p, q, s in zip(first, again, new):
        assert p.command == q.command == s.command
        assert p.sigma == q.sigma == s.sigma
        np.testing.assert_array_equal(p.x_hat, q.x_hat)
        np.testing.assert_array_equal(p.reference_outputs, s.reference_outputs)


def test_step_result_and_command_types():
    ap = LateralAutopilot(AutopilotConfig(law='mrsmc', elevon_limit_deg=1.0))
    out = ap.step(np.array([3.0, -1.0]), 10.0)
    assert isinstance(out.x_hat, np.ndarray) and out.x_hat.shape == (4,)
    assert isinstance(out.reference_outputs, np.ndarray) and out.reference_outputs.shape == (2,)
    assert type(out.sigma) is float and type(out.command.dD_deg) is float
    assert out.command.saturated and abs(out.command.left_deg) <= 1.0
    with pytest.raises(AttributeError):
        out.command.left_deg = 0.0
    with pytest.raises(AttributeError):
        out.sigma = 0.0
    assert ElevonMixer(2.0).mix(1.0) == ElevonCommand(0.5, -0.5, 1.0)
    assert hash(ElevonMixer(2.0).mix(1.0)) == hash(ElevonCommand(0.5, -0.5, 1.0))
    assert 'left_deg=0.5' in repr(ElevonCommand(0.5, -0.5, 1.0))
    # The MR-SMC reference state reads as an array and can be set (restarting the model).
    w = ap.law.w
    assert isinstance(w, np.ndarray) and w.shape == (4,)
    ap.law.w = np.zeros(4)
    np.testing.assert_array_equal(ap.law.w, np.zeros(4))


def test_non_finite_input_never_reaches_the_surfaces():
    ap = LateralAutopilot(AutopilotConfig(law='dsmc'))
    with pytest.raises(FloatingPointError):
        ap.step(np.array([math.nan, 0.0]), 0.0)


# --- the batch simulator's special paths --------------------------------------------------

def _batch_vs_single(config, options, steps=150, x0=(1.0, 0.5, 0.0, 0.0)):
    from p15035_autopilot.batch import RECORDED, BatchPlant, simulate_batch
    from p15035_autopilot.simulation import simulate
    reference = Reference('square', 8.0, 10.0)
    plant = BatchPlant.from_options(options, steps=steps, tau_s=config.tau_s, x0=x0)
    batch = simulate_batch(config, plant, steps=steps, reference=reference,
                           record_states=True)
    worst = 0.0
    for i, o in enumerate(options):
        single = simulate(config, steps=steps, x0=x0, reference=reference, plant=o)
        pairs = [(getattr(single, n), batch.signals[n][i]) for n in RECORDED]
        pairs += [(single.x, batch.x[i]), (single.x_hat, batch.x_hat[i])]
        for a, b in pairs:
            worst = max(worst, np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a))))
    return worst


@pytest.mark.parametrize('law', sorted(LAWS))
def test_batch_with_trim_and_a_shared_plant(law):
    """Trim != 0 (the general mixer) and identical plants (the shared-plant product)."""
    config = AutopilotConfig(law=law, elevon_limit_deg=3.0, trim_deg=1.0)
    options = [PlantOptions(noise_deg=0.05, seed=s) for s in (1, 2, 3)]
    assert _batch_vs_single(config, options) < 1e-9
    config = AutopilotConfig(law=law, elevon_limit_deg=3.0)
    assert _batch_vs_single(config, [PlantOptions()] * 3) < 1e-9


def test_batch_plant_outside_companion_form():
    """A plant in other coordinates (x' = T x) takes the general update, same outputs."""
    from p15035_autopilot.batch import BatchPlant, simulate_batch
    config = AutopilotConfig(law='dsmc', elevon_limit_deg=4.0)
    options = [PlantOptions(gain_scale=g, disturbance_deg=0.3, noise_deg=0.05, seed=s)
               for g, s in ((1.0, 1), (0.7, 2))]
    steps = 100
    plant = BatchPlant.from_options(options, steps=steps, tau_s=0.2, x0=(1.0, 0, 0, 0))
    T = np.eye(4) + 0.3 * np.random.default_rng(0).normal(size=(4, 4))
    Ti = np.linalg.inv(T)
    moved = BatchPlant(T @ plant.A @ Ti, plant.b @ T.T, plant.C @ Ti, plant.x0 @ T.T,
                       plant.disturbance_deg, plant.noise_deg)
    ref = Reference('step', 5.0)
    a = simulate_batch(config, plant, steps=steps, reference=ref)
    b = simulate_batch(config, moved, steps=steps, reference=ref)
    for name in ('phi', 'psi', 'dD', 's'):
        scale = max(1.0, np.max(np.abs(a.signals[name])))
        assert np.max(np.abs(a.signals[name] - b.signals[name])) / scale < 1e-9
