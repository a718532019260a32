"""Closed loop vectorised over runs: many plants, one controller design, numpy.

Each run r has its own plant (A_r, b_r from :class:`~p15035_autopilot.simulation.PlantOptions`:
mismatch, disturbance, noise seed, delay, rate limit) and its own copy of the controller
state; the controller gains are those of the single-run :class:`LateralAutopilot` built
from the same :class:`AutopilotConfig`. The arithmetic is the single-run arithmetic (the
same fused gains) on rows of all runs, states stored (n, runs), so :func:`simulate_batch`
agrees with :func:`p15035_autopilot.simulation.simulate` on every run to rounding (tested
to 1e-9),
including the output noise: run r draws ``default_rng(seed_r).normal(0, noise, (steps, 2))``,
the same stream the single-run plant draws two numbers at a time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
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
    dead_band_deg : float
        Servo dead band on dD [deg] (common).
    output_disturbance_deg : ndarray, shape (runs, steps), optional
        Unmatched roll-angle perturbation added to the true roll [deg]; None for none.
    measurement_lags : ndarray, shape (runs, steps), optional
        Age of the outputs the controller reads [samples]; None for the current sample.
    """

    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    x0: np.ndarray
    disturbance_deg: np.ndarray
    noise_deg: np.ndarray | None = None
    delay_steps: int = 0
    rate_limit_deg_s: float = math.inf
    dead_band_deg: float = 0.0
    output_disturbance_deg: np.ndarray | None = None
    measurement_lags: np.ndarray | None = None

    @property
    def runs(self) -> int:
        return self.A.shape[0]

    @classmethod
    def from_options(cls, options: Sequence[PlantOptions], *, steps: int, tau_s: float,
                     x0=None) -> 'BatchPlant':
        """Build the plants that ``PlantOptions.build`` would make, one per options entry."""
        if not options:
            raise ValueError('need at least one run')
        first = options[0]
        for o in options:
            if (o.model, o.delay_steps, o.rate_limit_deg_s, o.dead_band_deg) != (
                    first.model, first.delay_steps, first.rate_limit_deg_s,
                    first.dead_band_deg):
                raise ValueError('all runs must share the plant model, delay, rate limit '
                                 'and dead band')
        nominal = get_model(first.model)
        n, R = nominal.n, len(options)
        A, b = np.zeros((R, n, n)), np.zeros((R, n))
        cache: dict = {}
        for i, o in enumerate(options):
            key = (o.gain_scale, o.pole_scale)
            if key not in cache:
                cache[key] = perturbed(nominal, gain_scale=o.gain_scale, pole_scale=o.pole_scale)
            A[i], b[i] = cache[key].A, cache[key].b
        # The plant-side sequences of each run come from the PlantOptions methods that
        # simulate() uses, so the two simulators see the same numbers.
        d = np.empty((R, steps))
        out_d = lags = None
        for i, o in enumerate(options):
            d[i] = o.matched_sequence(steps, tau_s)
            od = o.output_sequence(steps, tau_s)
            if od is not None:
                out_d = np.zeros((R, steps)) if out_d is None else out_d
                out_d[i] = od
            lg = o.measurement_lags(steps, tau_s)
            if lg is not None:
                lags = np.zeros((R, steps)) if lags is None else lags
                lags[i] = lg
        noise = None
        if any(o.noise_deg > 0 for o in options):
            noise = np.zeros((steps, 2, R))
            for i, o in enumerate(options):
                if o.noise_deg > 0:
                    noise[:, :, i] = np.random.default_rng(o.seed).normal(0.0, o.noise_deg,
                                                                          size=(steps, 2))
        x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
        x0 = np.broadcast_to(x0, (R, n)).copy()
        return cls(A, b, nominal.C, x0, d, None if noise is None else noise.transpose(2, 0, 1),
                   first.delay_steps, first.rate_limit_deg_s, first.dead_band_deg, out_d, lags)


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


# --- estimators ---------------------------------------------------------------------------
# Layout: every per-run quantity is a row of R runs and states are (n, R), so each signal
# is one contiguous row and a fixed linear map over stacked rows is one BLAS call.
# Each estimator owns ``y``, the (2, R) buffer this step's measured outputs go into, and
# ``u``, the (R,) buffer this step's applied dD goes into. ``update(x_true, r)`` returns
# x_hat (n, R) and ``lin`` = law.rows @ x_hat + law.offsets(r), the fixed rows the law
# needs (the Kalman filter folds them into its own product).

class _KalmanBatch:
    """The fused filter of SteadyStateKalman, x_hat(k|k) = [F | g | L] [x_hat(k-1|k-1); u; y].

    Each of two buffers (used in turn) stacks the rows z = [1; u(k-1); y(k) (2);
    x_hat(k-1|k-1) (5); lin (m)], and one product of the first nine rows,

        [x_hat(k|k); lin] = [[0, g, L, F], [offsets(r), rows (g, L, F)_n]] z[:9],

    writes the next x_hat and the law's rows on it into the other buffer (the constant
    row carries the law's reference offsets; (.)_n is the first n rows).
    """

    def __init__(self, est, law, R: int):
        n, rows = est.n, law.rows
        m = rows.shape[0]
        kalman = np.array(est._rows)                      # [F | g | L], 5 states padded
        M = np.zeros((5 + m, 9))
        M[:5, 1] = kalman[:, 5]
        M[:5, 2:4] = kalman[:, 6:8]
        M[:5, 4:9] = kalman[:, :5]
        M[5:] = rows @ M[:n]
        self.M, self.law, self.r = M, law, None
        z = [np.zeros((9 + m, R)), np.zeros((9 + m, R))]
        for zi in z:
            zi[0] = 1.0
        # Views of step k in buffer i: (product input, output, x_hat, lin, y, u).
        self.views = [(z[i][:9], z[1 - i][4:], z[1 - i][4:4 + n], z[1 - i][9:], z[i][2:4],
                       z[1 - i][1]) for i in (0, 1)]
        self._set(0)

    def _set(self, i: int) -> None:
        self.i = i
        self.src, self.out, self.x_hat, self.lin, self.y, self.u = self.views[i]

    def update(self, x_true, r):
        if r != self.r:
            self.M[5:, 0] = self.law.offsets(r)
            self.r = r
        np.matmul(self.M, self.src, out=self.out)
        return self.x_hat, self.lin

    def predict(self):
        self._set(1 - self.i)


class _LawRows:
    """lin = law.rows @ x_hat + law.offsets(r) for the estimators without a product."""

    def __init__(self, law, R: int):
        self.law, self.rows = law, law.rows
        self.lin = np.empty((law.rows.shape[0], R))

    def __call__(self, x, r):
        if self.rows.shape[0]:
            np.matmul(self.rows, x, out=self.lin)
            self.lin += np.array(self.law.offsets(r))[:, None]
        return self.lin


class _ReconstructBatch:
    """[C2^-1 y(k), C2^-1 y(k-2)], keeping C2^-1 y of the two previous samples."""

    def __init__(self, est, law, R: int):
        self.inv = est._inv
        self.y = np.zeros((2, R))
        self.u = np.zeros(R)
        self.v = [np.zeros((2, R)) for _ in range(3)]     # C2^-1 y(k), (k-1), (k-2)
        self.x = np.zeros((4, R))
        self.lin = _LawRows(law, R)

    def update(self, x_true, r):
        now, old, older = self.v
        np.matmul(self.inv, self.y, out=now)
        self.x[0:2] = now
        self.x[2:4] = older
        self.v = [older, now, old]
        return self.x, self.lin(self.x, r)

    def predict(self):
        pass


class _TrueBatch:
    def __init__(self, est, law, R: int):
        self.y = np.zeros((2, R))
        self.u = np.zeros(R)
        self.lin = _LawRows(law, R)

    def update(self, x_true, r):
        return x_true, self.lin(x_true, r)

    def predict(self):
        pass


_ESTIMATORS = {'kalman': _KalmanBatch, 'reconstruct': _ReconstructBatch, 'true': _TrueBatch}


# --- laws ---------------------------------------------------------------------------------
# Vectorised twins of the laws with the single-run law's fused rows: ``rows`` (m, n) and
# ``offsets(r)`` (m,) define lin = rows @ x_hat + offsets, computed by the estimator.
# ``command(x_hat, r, lin)`` returns the demanded dD (R,); ``sigma`` is (R,);
# ``reference_outputs`` is a pair of floats (the same for every run) or (2, R).

class _DSMCBatch:
    """lin = [s, k^T x + u_r r] (see the DSMC Notes); u = lin[1] - (eps tau / c^T b) sgn s."""

    def __init__(self, law, R: int, extra_rows=()):
        self.rows = np.array([law._s_x, law._u_x, *extra_rows])
        self.tmp = np.empty(R)
        self.demanded = np.empty(R)
        self.s_r, self.u_r, self.u_sgn, self.ref_r = law._s_r, law._u_r, law._u_sgn, law._ref_r
        self.extra = (0.0,) * len(extra_rows)

    def offsets(self, r):
        return (-self.s_r * r, self.u_r * r) + self.extra

    def command(self, x, r, lin):
        self.sigma = lin[0]
        self.reference_outputs = (self.ref_r[0] * r, self.ref_r[1] * r)
        np.sign(lin[0], out=self.tmp)
        self.tmp *= self.u_sgn
        return np.subtract(lin[1], self.tmp, out=self.demanded)

    def applied(self, x, u):
        pass


class _DSMCDEBatch(_DSMCBatch):
    """lin also holds (c^T b)^-1 c^T x and (c^T b)^-1 c^T A x for the disturbance estimate."""

    def __init__(self, law, R: int):
        super().__init__(law, R, extra_rows=(law._d_x, law._d_prev))
        self.a = law.filter_pole
        self.d_hat = np.zeros(R)
        self.predicted = None

    def command(self, x, r, lin):
        u = super().command(x, r, lin)
        if self.predicted is not None:
            raw = lin[2] - self.predicted
            self.d_hat = self.a * self.d_hat + (1 - self.a) * raw
        u -= self.d_hat
        self.lin = lin
        return u

    def applied(self, x, u):
        self.predicted = self.lin[3] + u


class _MRSMCBatch:
    """(35) on [w; e]; the rows act on w and e, so nothing is asked of the estimator."""

    rows = np.zeros((0, 4))

    def __init__(self, law, R: int):
        self.law = law
        self.u_row = np.hstack([np.array([law._k_w]), np.array([law._k_e])])   # on [w; e]
        self.S = np.array([law._S])
        self.G = np.array([g[:4] for g in law._GH_rows])
        self.H = np.array([g[4] for g in law._GH_rows])[:, None]
        self.C = np.array(law._C_rows)
        self.we = np.empty((8, R))                        # [w; e]
        self.w_next = np.empty((4, R))
        self.first = True

    def offsets(self, r):
        return ()

    def command(self, x, r, lin):
        law, we = self.law, self.we
        if self.first:
            we[0:4] = x
            self.first = False
        w = we[0:4]
        np.subtract(x, w, out=we[4:8])
        self.sigma = (self.S @ we[4:8])[0]
        self.reference_outputs = self.C @ w
        u = (self.u_row @ we)[0]
        u += law._ff_r * r
        np.matmul(self.G, w, out=self.w_next)
        self.w_next += self.H * r
        we[0:4] = self.w_next
        return u

    def applied(self, x, u):
        pass


class _PIDBatch:
    """lin = [phi, (C_phi - w)^T x / tau]; the rest as PIDRoll, elementwise."""

    def __init__(self, law, R: int):
        self.law = law
        self.rows = np.array([law._phi_x, law._rate_x])
        self.integrator = np.zeros(R)
        self.u_prev = np.zeros(R)
        self.err_prev = None
        self.sat_dir = np.zeros(R)
        self.demanded = np.zeros(R)

    def offsets(self, r):
        return (0.0, 0.0)

    def command(self, x, r, lin):
        p = self.law
        phi = lin[0]
        rate = lin[1] + p._rate_u * self.u_prev
        self.sigma = phi - r
        self.reference_outputs = (p._ref_r[0] * r, p._ref_r[1] * r)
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
    """lin = [phi - r, u_r r - K_x^T x]; u = lin[1] - k_i xi."""

    def __init__(self, law, R: int):
        self.law = law
        self.rows = np.array([law._phi_x, [-k for k in law._K_x]])
        self.xi = np.zeros(R)
        self.demanded = np.zeros(R)

    def offsets(self, r):
        return (-r, self.law._u_r * r)

    def command(self, x, r, lin):
        q = self.law
        self.reference_outputs = (q._ref_r[0] * r, q._ref_r[1] * r)
        self.sigma = lin[0].copy()
        self.demanded = lin[1] - q.k_i * self.xi
        return self.demanded

    def applied(self, x, u):
        diff = self.demanded - u
        sat_dir = np.where(np.abs(diff) <= 1e-12, 0.0, np.sign(diff))
        d_xi = self.law.tau_s * self.sigma
        self.xi = np.where(sat_dir * (-self.law.k_i * d_xi) > 0, self.xi, self.xi + d_xi)


BATCH_LAWS = {'dsmc': _DSMCBatch, 'dsmc-de': _DSMCDEBatch, 'mrsmc': _MRSMCBatch,
              'pid': _PIDBatch, 'lqr': _LQRBatch}
"""Vectorised twin of each law in :data:`p15035_autopilot.autopilot.LAWS`."""


# --- plant --------------------------------------------------------------------------------

class _PlantBatch:
    """x(k+1) = A_r x(k) + b_r w(k) for every run r; the state ``x`` is (n, R).

    Companion-form plants (the paper's shift register, b = b_1 e1, and every mismatch of
    it) are a history of one signal, x(k) = [v(k), ..., v(k-n+1)]: v is kept newest
    first in a small buffer, x(k) is a window of it, and a sample computes one new row
    v(k+1) = a_r^T x(k) + b_r1 w(k) (a BLAS dot when all runs share the plant). When the
    window reaches the top of the buffer it is moved back to the bottom.
    """

    HISTORY = 8

    def __init__(self, plant: BatchPlant):
        A, b = plant.A, plant.b
        R, n = plant.x0.shape
        self.companion = bool(np.all(A[:, 1:, :-1] == np.eye(n - 1))
                              and np.all(A[:, 1:, -1] == 0) and np.all(b[:, 1:] == 0))
        self.shared = bool(np.all(A == A[0]) and np.all(b == b[0]))
        self.n = n
        if self.companion:
            self.a = A[0, 0].copy() if self.shared else np.ascontiguousarray(A[:, 0, :].T)
            self.b1 = float(b[0, 0]) if self.shared else b[:, 0].copy()
            v = np.empty((self.HISTORY + n, R))
            self.rows = list(v)                            # v[top], and the windows
            self.windows = [v[top:top + n] for top in range(self.HISTORY + 1)]
            self.top = self.HISTORY                        # x = v[top:top + n]
            self.x = self.windows[self.top]
            self.x[:] = plant.x0.T
        else:
            self.A, self.b = A, np.ascontiguousarray(b.T)
            self.x = np.ascontiguousarray(plant.x0.T)
        self.tmp = np.empty(R)

    def advance(self, w) -> None:
        """One sample with the input w (R,) (applied dD plus disturbance) [deg]."""
        x = self.x
        if not self.companion:
            self.x = np.einsum('rij,jr->ir', self.A, x) + self.b * w
            return
        if self.top == 0:                                  # move the window down
            self.top = self.HISTORY
            self.windows[self.top][:] = x
            x = self.windows[self.top]
        self.top -= 1
        new = self.rows[self.top]
        if self.shared:
            np.matmul(self.a, x, out=new)
        else:
            np.einsum('ir,ir->r', self.a, x, out=new)
        if self.shared and self.b1 == 1.0:
            new += w
        else:
            np.multiply(w, self.b1, out=self.tmp)
            new += self.tmp
        self.x = self.windows[self.top]


class _SensorBatch:
    """True outputs y = C x (+ the unmatched roll perturbation) and what the controller reads.

    ``measure(k, x, y_true, y_meas)`` fills y_true (2, R) and y_meas (2, R): the outputs
    ``lag`` samples old (linear interpolation, the first sample held before the start)
    plus this sample's noise, as :class:`p15035_autopilot.simulation.Sensor` does.
    """

    def __init__(self, plant: BatchPlant, steps: int):
        R = plant.runs
        self.C = plant.C
        self.out = (None if plant.output_disturbance_deg is None
                    else np.ascontiguousarray(plant.output_disturbance_deg[:, :steps].T))
        self.noise = (None if plant.noise_deg is None
                      else np.ascontiguousarray(plant.noise_deg[:, :steps].transpose(1, 2, 0)))
        self.lags = None
        if plant.measurement_lags is not None:
            lags = plant.measurement_lags[:, :steps].T            # (steps, R)
            whole = np.floor(lags)
            self.frac = np.ascontiguousarray(lags - whole)
            k = np.arange(steps)[:, None]
            self.newer = np.maximum(k - whole, 0).astype(np.intp)
            self.older = np.maximum(k - whole - 1, 0).astype(np.intp)
            self.history = np.empty((steps, 2, R))
            self.cols = np.arange(R)
            self.lags = lags

    def measure(self, k: int, x, y_true, y_meas) -> None:
        np.matmul(self.C, x, out=y_true)
        if self.out is not None:
            y_true[0] += self.out[k]
        if self.lags is None:
            y_meas[:] = y_true
        else:
            h = self.history
            h[k] = y_true
            a = self.frac[k]
            newer = h[self.newer[k], :, self.cols].T
            older = h[self.older[k], :, self.cols].T
            np.multiply(newer, 1.0 - a, out=y_meas)
            y_meas += a * older
        if self.noise is not None:
            y_meas += self.noise[k]


class _ActuatorBatch:
    """Delay queue, dead band and rate limit, as :class:`~p15035_autopilot.simulation.Actuator`."""

    def __init__(self, plant: BatchPlant, tau_s: float):
        R = plant.runs
        self.queue = [np.zeros(R) for _ in range(plant.delay_steps)]
        self.max_step = plant.rate_limit_deg_s * tau_s
        self.dead_band = plant.dead_band_deg
        self.act = np.zeros(R)
        self.active = bool(self.queue) or math.isfinite(self.max_step) or self.dead_band > 0

    def apply(self, u):
        """Return the dD reaching the plant for the mixer output u (R,)."""
        if self.queue:
            self.queue.append(u.copy())
            u = self.queue.pop(0)
        if self.dead_band > 0:
            u = np.where(np.abs(u - self.act) <= self.dead_band, self.act, u)
        if math.isfinite(self.max_step):
            u = self.act + np.minimum(np.maximum(u - self.act, -self.max_step), self.max_step)
        self.act = u
        return u


def _clip(v, lim, out):
    """min(max(v, -lim), lim) into out."""
    np.maximum(v, -lim, out=out)
    np.minimum(out, lim, out=out)
    return out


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
    law = BATCH_LAWS[config.law](single.law, R)
    est = _ESTIMATORS[config.estimator](single.estimator, law, R)
    lim, dA = single.mixer.limit_deg, single.mixer.trim_deg
    t = np.arange(steps) * config.tau_s
    r_all = np.array([reference(tk) for tk in t])
    rec = {name: np.empty((steps, R)) for name in record}
    xs = np.empty((steps, R, n)) if record_states else None
    xhs = np.empty((steps, R, n)) if record_states else None
    sim = _PlantBatch(plant)
    sensor = _SensorBatch(plant, steps)
    actuator = _ActuatorBatch(plant, config.tau_s)
    # Time-major copies, so that each step reads contiguous rows.
    dist = np.ascontiguousarray(plant.disturbance_deg[:, :steps].T)
    disturbed = bool(np.any(dist))
    y_true = np.empty((2, R))
    left, right, w = np.empty(R), np.empty(R), np.empty(R)
    with np.errstate(all='ignore'):
        for k in range(steps):
            r = float(r_all[k])
            x = sim.x
            sensor.measure(k, x, y_true, est.y)
            x_hat, lin = est.update(x, r)
            demanded = law.command(x_hat, r, lin)
            # Mixer: per-surface limits after mixing; u is the applied difference.
            if dA == 0.0:
                # Symmetric about zero: dL = -dR = clip(dD/2, lim) and u = 2 dL, which is
                # clip(dD, 2 lim) bit for bit (halving and doubling are exact).
                u = _clip(demanded, 2.0 * lim, est.u)
                if 'dL' in rec or 'dR' in rec:
                    np.multiply(u, 0.5, out=left)
                    np.negative(left, out=right)
            else:
                np.multiply(demanded, 0.5, out=w)
                _clip(np.add(w, dA, out=left), lim, left)
                _clip(np.subtract(dA, w, out=right), lim, right)
                u = np.subtract(left, right, out=est.u)
            law.applied(x_hat, u)
            for name, v in (('phi', y_true[0]), ('psi', y_true[1]), ('s', law.sigma),
                            ('dD', u), ('dD_demanded', demanded), ('dL', left),
                            ('dR', right)):
                if name in rec:
                    rec[name][k] = v
            for i, name in enumerate(('phi_ref', 'psi_ref')):
                if name in rec:
                    rec[name][k] = law.reference_outputs[i]
            if record_states:
                xs[k], xhs[k] = x.T, x_hat.T
            est.predict()
            # Actuator (delay, dead band, rate limit), then the plant.
            if actuator.active:
                u = actuator.apply(u)
            sim.advance(np.add(u, dist[k], out=w) if disturbed else u)
    # Recorded as (steps, runs) for contiguous writes; returned as (runs, steps) views.
    signals = {name: v.T for name, v in rec.items()}
    return BatchResult(config.law, config, t, r_all, signals,
                       None if xs is None else xs.transpose(1, 0, 2),
                       None if xhs is None else xhs.transpose(1, 0, 2))
