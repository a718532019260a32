"""Closed loop vectorised over runs: many plants, one controller design, numpy.

Each run r has its own plant (A_r, b_r from :class:`~p15035_autopilot.simulation.PlantOptions`:
mismatch, disturbance, noise seed, delay, rate limit) and its own copy of the controller
state; the controller gains are those of the single-run :class:`LateralAutopilot` built
from the same :class:`AutopilotConfig`. The arithmetic is the single-run arithmetic on
arrays of shape (runs, n), so :func:`simulate_batch` agrees with
:func:`p15035_autopilot.simulation.simulate` on every run to rounding (tested to 1e-9),
including the output noise: run r draws ``default_rng(seed_r).normal(0, noise, (steps, 2))``,
the same stream the single-run plant draws two numbers at a time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .autopilot import AutopilotConfig, LateralAutopilot
from .plant import get_model, perturbed
from .references import Reference
from .simulation import PlantOptions

RECORDED = ('phi', 'psi', 'phi_ref', 'psi_ref', 's', 'dD', 'dD_demanded', 'dL', 'dR')
"""Per-step signals a :class:`BatchResult` can hold, each (runs, steps)."""


@dataclass(eq=False)
class BatchPlant:
    """Plants of all runs.

    Parameters
    ----------
    A : ndarray, shape (runs, n, n)
    b : ndarray, shape (runs, n)
    C : ndarray, shape (2, n)
        Output matrix, common to all runs (mismatch keeps the zeros).
    x0 : ndarray, shape (runs, n)
    disturbance_deg : ndarray, shape (runs, steps)
        Matched disturbance on dD [deg].
    noise_deg : ndarray, shape (runs, steps, 2), optional
        Output noise added to [phi, psi] [deg]; None for none.
    delay_steps : int
        Extra samples of delay (common).
    rate_limit_deg_s : float
        dD rate limit [deg/s] (common).
    """

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    x0: np.ndarray
    disturbance_deg: np.ndarray
    noise_deg: np.ndarray | None = None
    delay_steps: int = 0
    rate_limit_deg_s: float = math.inf

    @property
    def runs(self) -> int:
        return self.A.shape[0]

    @classmethod
    def from_options(cls, options: Sequence[PlantOptions], *, steps: int, tau_s: float,
                     x0=None) -> 'BatchPlant':
        """The plants that ``PlantOptions.build`` would make, one per options entry."""
        if not options:
            raise ValueError('need at least one run')
        first = options[0]
        for o in options:
            if (o.model, o.delay_steps, o.rate_limit_deg_s) != (
                    first.model, first.delay_steps, first.rate_limit_deg_s):
                raise ValueError('all runs must share the plant model, delay and rate limit')
        nominal = get_model(first.model)
        n, R = nominal.n, len(options)
        A, b = np.zeros((R, n, n)), np.zeros((R, n))
        cache: dict = {}
        for i, o in enumerate(options):
            key = (o.gain_scale, o.pole_scale)
            if key not in cache:
                cache[key] = perturbed(nominal, gain_scale=o.gain_scale, pole_scale=o.pole_scale)
            A[i], b[i] = cache[key].A, cache[key].b
        k = np.arange(steps)
        d = np.empty((R, steps))
        for i, o in enumerate(options):
            if o.disturbance_sine_deg:
                d[i] = o.disturbance_deg + o.disturbance_sine_deg * np.sin(
                    2 * math.pi * k * tau_s / o.disturbance_period_s)
            else:
                d[i] = o.disturbance_deg
        noise = None
        if any(o.noise_deg > 0 for o in options):
            noise = np.zeros((R, steps, 2))
            for i, o in enumerate(options):
                if o.noise_deg > 0:
                    noise[i] = np.random.default_rng(o.seed).normal(0.0, o.noise_deg,
                                                                    size=(steps, 2))
        x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
        x0 = np.broadcast_to(x0, (R, n)).copy()
        return cls(A, b, nominal.C, x0, d, noise, first.delay_steps, first.rate_limit_deg_s)


@dataclass(eq=False)
class BatchResult:
    """Trajectories of all runs, degrees; each signal (runs, steps)."""

    law: str
    config: AutopilotConfig
    t: np.ndarray
    roll_command: np.ndarray
    signals: dict = field(default_factory=dict)
    x: np.ndarray | None = None
    x_hat: np.ndarray | None = None

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__['signals'][name]
        except KeyError:
            raise AttributeError(name) from None


# --- estimators -------------------------------------------------------------------------

class _KalmanBatch:
    def __init__(self, est, R: int):
        self.L, self.A, self.b, self.C, self.n = est.gain, est._A, est._b, est._C, est.n
        self.prior = np.zeros((R, self.A.shape[0]))
        self.post = self.prior

    def update(self, y, x_true):
        self.post = self.prior + (y - self.prior @ self.C.T) @ self.L.T
        return self.post[:, :self.n]

    def predict(self, u):
        self.prior = self.post @ self.A.T + self.b * u[:, None]


class _ReconstructBatch:
    def __init__(self, est, R: int):
        self.inv = est._inv
        self.hist = [np.zeros((R, 2)), np.zeros((R, 2))]

    def update(self, y, x_true):
        older = self.hist[0]
        self.hist = [self.hist[1], y]
        return np.concatenate([y @ self.inv.T, older @ self.inv.T], axis=1)

    def predict(self, u):
        pass


class _TrueBatch:
    def __init__(self, est, R: int):
        pass

    def update(self, y, x_true):
        return x_true.copy()

    def predict(self, u):
        pass


_ESTIMATORS = {'kalman': _KalmanBatch, 'reconstruct': _ReconstructBatch, 'true': _TrueBatch}


# --- laws ------------------------------------------------------------------------------

class _DSMCBatch:
    def __init__(self, law, R: int):
        self.law, self.C = law, law.C
        self.cA = law.c @ law.A
        rl = law.reaching
        self.qt, self.et = rl.q * rl.tau_s, rl.eps * rl.tau_s
        self.ss_phi = float(law.C[0] @ law._gain)

    def command(self, x, r):
        u_ss = r / self.ss_phi
        x_ss = self.law._gain * u_ss
        self.reference_outputs = self.C @ x_ss
        e = x - x_ss
        s = e @ self.law.c
        self.sigma = s
        return u_ss + -(e @ self.cA - s + self.qt * s + self.et * np.sign(s)) / self.law.cb

    def applied(self, x, u):
        pass


class _DSMCDEBatch(_DSMCBatch):
    def __init__(self, law, R: int):
        super().__init__(law, R)
        self.d_hat = np.zeros(R)
        self.prev = None

    def command(self, x, r):
        law = self.law
        if self.prev is not None:
            x_prev, u_prev = self.prev
            raw = (x - x_prev @ law.A.T - law.b * u_prev[:, None]) @ law.c / law.cb
            a = law.filter_pole
            self.d_hat = a * self.d_hat + (1 - a) * raw
        return super().command(x, r) - self.d_hat

    def applied(self, x, u):
        self.prev = (x.copy(), u.copy())


class _MRSMCBatch:
    def __init__(self, law, R: int):
        self.law = law
        self.w = None

    def command(self, x, r):
        law = self.law
        if self.w is None:
            self.w = x.copy()
        w = self.w
        e = x - w
        self.sigma = e @ law.S
        self.reference_outputs = w @ law.reference.C.T
        u = (w @ law._ff_w + law._ff_r * r + (law.phi_r * self.sigma) / law.Sb - e @ law._fb_e)
        self.w = w @ law.reference.G.T + law.reference.H * r
        return u

    def applied(self, x, u):
        pass


class _PIDBatch:
    def __init__(self, law, R: int):
        self.law = law
        self.integrator = np.zeros(R)
        self.u_prev = np.zeros(R)
        self.err_prev = None
        self.sat_dir = np.zeros(R)
        self.demanded = np.zeros(R)

    def command(self, x, r):
        p = self.law
        phi = x @ p.c_phi
        rate = (phi - (x @ p.w_prev - p.g_prev * self.u_prev)) / p.tau_s
        self.sigma = phi - r
        self.reference_outputs = np.asarray(p.C) @ (p._ss_gain * (r / p._ss_phi))
        lim = p.max_rate_deg_s
        rate_dem = np.minimum(np.maximum((r - phi) / p.time_constant_s, -lim), lim)
        err = rate_dem - rate
        d_int = p.ki * err * p.tau_s
        ilim = p.integrator_limit_deg
        self.integrator = np.where(self.sat_dir * d_int > 0, self.integrator,
                                   np.minimum(np.maximum(self.integrator + d_int, -ilim), ilim))
        deriv = 0.0 if self.err_prev is None else (err - self.err_prev) / p.tau_s
        self.err_prev = err
        self.demanded = p.ff * rate_dem + p.kp * err + self.integrator + p.kd * deriv
        return self.demanded

    def applied(self, x, u):
        diff = self.demanded - u
        self.sat_dir = np.where(np.abs(diff) <= 1e-12, 0.0, np.sign(diff))
        self.u_prev = u.copy()


class _LQRBatch:
    def __init__(self, law, R: int):
        self.law = law
        self.xi = np.zeros(R)
        self.demanded = np.zeros(R)

    def command(self, x, r):
        q = self.law
        u_ss = r / q._ss_phi
        x_ss = q._ss_gain * u_ss
        self.reference_outputs = np.asarray(q.C) @ x_ss
        self.sigma = x @ q.c_phi - r
        self.demanded = u_ss - (x - x_ss) @ q.K_x - q.k_i * self.xi
        return self.demanded

    def applied(self, x, u):
        diff = self.demanded - u
        sat_dir = np.where(np.abs(diff) <= 1e-12, 0.0, np.sign(diff))
        d_xi = self.law.tau_s * self.sigma
        self.xi = np.where(sat_dir * (-self.law.k_i * d_xi) > 0, self.xi, self.xi + d_xi)


BATCH_LAWS = {'dsmc': _DSMCBatch, 'dsmc-de': _DSMCDEBatch, 'mrsmc': _MRSMCBatch,
              'pid': _PIDBatch, 'lqr': _LQRBatch}
"""Vectorised twin of each law in :data:`p15035_autopilot.autopilot.LAWS`."""


def _companion(A: np.ndarray) -> bool:
    n = A.shape[1]
    return bool(np.all(A[:, 1:, :-1] == np.eye(n - 1)) and np.all(A[:, 1:, -1] == 0))


def simulate_batch(config: AutopilotConfig, plant: BatchPlant, *, steps: int,
                   reference: Reference | None = None, record: Sequence[str] = RECORDED,
                   record_states: bool = False) -> BatchResult:
    """Run the closed loop of ``config`` on every plant of ``plant`` for ``steps`` samples.

    Parameters
    ----------
    config : AutopilotConfig
        Controller (validated by building the single-run LateralAutopilot).
    plant : BatchPlant
        Plants, initial states, disturbances and noise of all runs.
    steps : int
        Samples (tau_s each); ``plant.disturbance_deg`` must have at least this many.
    reference : Reference, optional
        Roll reference common to all runs.
    record : sequence of str
        Signals of :data:`RECORDED` to keep.
    record_states : bool
        Also keep x and x_hat, (runs, steps, n).
    """
    if steps < 1:
        raise ValueError(f'steps >= 1 failed (steps = {steps})')
    if plant.disturbance_deg.shape[1] < steps:
        raise ValueError('plant disturbance array is shorter than steps')
    unknown = set(record) - set(RECORDED)
    if unknown:
        raise ValueError(f'unknown signals {sorted(unknown)}; choose from {RECORDED}')
    if config.law not in BATCH_LAWS:
        raise ValueError(f'law {config.law!r} has no batch implementation; '
                         f'choose one of {sorted(BATCH_LAWS)}')
    reference = reference or Reference()
    single = LateralAutopilot(config)
    R, n = plant.x0.shape
    est = _ESTIMATORS[config.estimator](single.estimator, R)
    law = BATCH_LAWS[config.law](single.law, R)
    lim, dA = single.mixer.limit_deg, single.mixer.trim_deg
    t = np.arange(steps) * config.tau_s
    r_all = np.array([reference(tk) for tk in t])
    rec = {name: np.empty((steps, R)) for name in record}
    xs = np.empty((steps, R, n)) if record_states else None
    xhs = np.empty((steps, R, n)) if record_states else None
    A, b, C = plant.A, plant.b, plant.C
    companion = _companion(A)
    a_row = A[:, 0, :]
    queue = [np.zeros(R) for _ in range(plant.delay_steps)]
    max_step = plant.rate_limit_deg_s * config.tau_s
    act = np.zeros(R)
    x = plant.x0.copy()
    noise = plant.noise_deg
    with np.errstate(all='ignore'):
        for k in range(steps):
            r = float(r_all[k])
            y_true = x @ C.T
            y = y_true if noise is None else y_true + noise[:, k]
            x_hat = est.update(y, x)
            demanded = law.command(x_hat, r)
            left = np.minimum(np.maximum(dA + 0.5 * demanded, -lim), lim)
            right = np.minimum(np.maximum(dA - 0.5 * demanded, -lim), lim)
            u = left - right
            law.applied(x_hat, u)
            est.predict(u)
            for name, v in (('phi', y_true[:, 0]), ('psi', y_true[:, 1]), ('s', law.sigma),
                            ('dD', u), ('dD_demanded', demanded), ('dL', left),
                            ('dR', right)):
                if name in rec:
                    rec[name][k] = v
            if 'phi_ref' in rec:
                ro = law.reference_outputs
                rec['phi_ref'][k] = ro[..., 0] if np.ndim(ro) == 2 else ro[0]
                if 'psi_ref' in rec:
                    rec['psi_ref'][k] = ro[..., 1] if np.ndim(ro) == 2 else ro[1]
            elif 'psi_ref' in rec:
                ro = law.reference_outputs
                rec['psi_ref'][k] = ro[..., 1] if np.ndim(ro) == 2 else ro[1]
            if record_states:
                xs[k], xhs[k] = x, x_hat
            # Actuator (delay, rate limit), then the plant.
            if queue:
                queue.append(u)
                u = queue.pop(0)
            if math.isfinite(max_step):
                u = act + np.minimum(np.maximum(u - act, -max_step), max_step)
            act = u
            w = u + plant.disturbance_deg[:, k]
            if companion:
                x_new = np.empty_like(x)
                x_new[:, 0] = np.einsum('ij,ij->i', a_row, x)
                x_new[:, 1:] = x[:, :-1]
                x = x_new + b * w[:, None]
            else:
                x = np.einsum('rij,rj->ri', A, x) + b * w[:, None]
    # Recorded as (steps, runs) for contiguous writes; returned as (runs, steps) views.
    signals = {name: v.T for name, v in rec.items()}
    return BatchResult(config.law, config, t, r_all, signals,
                       None if xs is None else xs.transpose(1, 0, 2),
                       None if xhs is None else xhs.transpose(1, 0, 2))
