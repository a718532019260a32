"""Closed loop vectorised over runs: many plants, one controller design, numpy.

Each run r has its own plant (A_r, b_r from :class:`~p15035_autopilot.sim.simulation.PlantOptions`:
mismatch, disturbance, noise seed, delay, rate limit) and its own copy of the controller
state; the controller gains are those of the single-run :class:`LateralAutopilot` built
from the same :class:`AutopilotConfig`. The arithmetic is the single-run arithmetic (the
same fused gains) on rows of all runs, states stored (n, runs), so :func:`simulate_batch`
agrees with :func:`p15035_autopilot.sim.simulation.simulate` on every run to rounding (tested
to 1e-9),
including the output noise: run r draws ``default_rng(seed_r).normal(0, noise, (steps, 2))``,
the same stream the single-run plant draws two numbers at a time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Sequence

import numpy as np

from ..control.autopilot import AutopilotConfig, LateralAutopilot
from ..control.mixer import clamp_rows
from ..laws.law import ARRAY_OPS, Estimator, Law
from ..model.actuators import Actuator
from ..model.plant import get_model, perturbed
from ..model.plant_options import PlantDraws, PlantOptions
from ..model.references import Reference
from ..model.sensors import SensorBatch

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
    fault_gain, fault_offset : ndarray, shape (runs, 2, steps), optional
        Elevon fault: each surface [left, right] reaches the plant as gain * command +
        offset (:mod:`p15035_autopilot.model.disturbances`); None for no fault in any run.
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
    fault_gain: np.ndarray | None = None
    fault_offset: np.ndarray | None = None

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
        # Stored time-major (the simulator reads one sample of all runs at a time) and
        # handed out as (runs, steps) views, so that the simulator copies nothing.
        d = np.empty((steps, R))
        out_d = lags = noise = None
        for i, o in enumerate(options):
            d[:, i] = o.matched_sequence(steps, tau_s)
            od = o.output_sequence(steps, tau_s)
            if od is not None:
                out_d = np.zeros((steps, R)) if out_d is None else out_d
                out_d[:, i] = od
            lg = o.measurement_lags(steps, tau_s)
            if lg is not None:
                lags = np.zeros((steps, R)) if lags is None else lags
                lags[:, i] = lg
            nz = o.noise_sequence(steps)
            if nz is not None:
                noise = np.zeros((steps, 2, R)) if noise is None else noise
                noise[:, :, i] = nz
        plant = cls._time_major(A, b, nominal.C, x0, d, noise, first, out_d, lags)
        if any(o.fault is not None for o in options):
            gain, offset = np.ones((R, 2, steps)), np.zeros((R, 2, steps))
            for i, o in enumerate(options):
                if o.fault is not None:
                    gain[i], offset[i] = o.fault_arrays(steps, tau_s)
            plant.fault_gain, plant.fault_offset = gain, offset
        return plant

    @classmethod
    def from_draws(cls, plants: PlantDraws, *, steps: int, tau_s: float,
                   x0=None) -> 'BatchPlant':
        """Build the plants of a study's runs from their draws, as array operations.

        The same plants as :meth:`from_options` on ``[plants.options(i) for i in ...]``
        (the per-run PlantOptions methods, on arrays of runs).
        """
        A, b = plants.perturbed()
        plant = cls._time_major(A, b, get_model(plants.base.model).C, x0,
                                plants.matched_sequences(steps, tau_s),
                                plants.noise_sequences(steps), plants.base,
                                plants.output_sequences(steps, tau_s),
                                plants.measurement_lags(steps, tau_s))
        faults = plants.fault_arrays(steps, tau_s)
        if faults is not None:
            plant.fault_gain, plant.fault_offset = faults
        return plant

    @classmethod
    def _time_major(cls, A, b, C, x0, d, noise, first, out_d, lags) -> 'BatchPlant':
        """Hold time-major (steps, ..., runs) sequences as (runs, steps, ...) views."""
        R, n = b.shape
        x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
        x0 = np.broadcast_to(x0, (R, n)).copy()
        return cls(A, b, C, x0, d.T, None if noise is None else noise.transpose(2, 0, 1),
                   first.delay_steps, first.rate_limit_deg_s, first.dead_band_deg,
                   None if out_d is None else out_d.T, None if lags is None else lags.T)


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


# --- controller ---------------------------------------------------------------------------
# Layout: every per-run quantity is a row of R runs and states are (rows, R), so each signal
# is one contiguous row and the controller's linear part is one BLAS product per sample.

class _Controller:
    """The estimator and law of ``LateralAutopilot`` on the rows of all runs.

    Stacked input z = [u(k-1); y(k); x_true(k); m(k); r(k); e(k-1)] (x_true only for the
    ``true`` estimator) and one product with the fused rows give everything linear:

        [e(k); lin(k)] = M z,    M = [[E], [L_x O_x E | L_m | L_r]]

    (E the estimator's rows, O_x its output rows, L the law's rows, columns reordered to
    z). Two buffers are used in turn, and the product of one writes e(k) and lin(k)
    straight below the inputs of the other, so nothing is copied; the law's ``control``
    and ``advance`` run on rows with :data:`~p15035_autopilot.laws.law.ARRAY_OPS`, exactly as
    on floats.
    """

    def __init__(self, est: Estimator, law: Law, R: int):
        self.law = law
        m, n, p = est.size, est.n, len(law.memory_names)
        nt = n if est.uses_true_state else 0
        E = est.rows.matrix[:, :m + 3 + nt]                 # [e(k-1) | u | y | x_true]
        E = np.hstack([E[:, m:], E[:, :m]])                 # -> [u | y | x_true | e(k-1)]
        out_x, L = est.output_rows.matrix[:n], law.rows
        # A law that reads the disturbance estimate takes [x_hat; d_hat].
        out_xd = est.output_rows.matrix[:n + int(getattr(law, 'reads_disturbance', False))]
        k = L.matrix.shape[0]
        width = 3 + nt + p + 1 + m
        cols_e = [*range(3 + nt), *range(3 + nt + p + 1, width)]
        M = np.zeros((m + k, width))
        M[:m, cols_e] = E
        M[m:, cols_e] = L.block('x') @ out_xd @ E
        M[m:, 3 + nt:3 + nt + p] = L.block('memory')
        M[m:, 3 + nt + p] = L.block('r')[:, 0]
        self.M = M
        self.out_x = out_x
        self.sizes = (m, n, p, nt, width)
        self.buffers = [np.zeros((width + k, R)), np.zeros((width + k, R))]
        self.last_r = [0.0, 0.0]
        self.i = 0
        self.started = False
        self._views()

    def _views(self) -> None:
        """Point the views at buffer ``i`` (made once per buffer: they never move)."""
        if not hasattr(self, '_cache'):
            m, n, p, nt, width = self.sizes
            law, cache = self.law, []
            for i in (0, 1):
                z, other = self.buffers[i], self.buffers[1 - i]
                memory = z[3 + nt:3 + nt + p]
                cache.append((z[:width], other[width - m:], other[0], z[1:3],
                              z[3:3 + nt] if nt else None, memory,
                              other[3 + nt:3 + nt + p], z[width - m:width], z[width:],
                              law.Lin._make(other[width:]), law.Memory._make(memory)))
            self._cache = cache
        (self.z, self.out, self.u_next, self.y, self.x_true, self.memory, self.memory_next,
         self.e_prev, self.lin, self._lin_named, self._memory_named) = self._cache[self.i]

    def update(self, r: float) -> np.ndarray:
        """lin(k) from the inputs already in place (y, x_true); written to the other buffer."""
        if self.last_r[self.i] != r:
            self.z[3 + self.sizes[3] + self.sizes[2]] = r
            self.last_r[self.i] = r
        if not self.started:            # m(0) = start(x_hat(0)): x_hat first
            m = self.sizes[0]
            x_hat = self.out_x @ (self.M[:m] @ self.z)
            for row, value in zip(self.memory, self.law.start(x_hat)):
                row[...] = value
            self.started = True
        np.matmul(self.M, self.z, out=self.out)
        self.lin = self.out[self.sizes[0]:]
        return self.lin

    def x_hat(self) -> np.ndarray:
        """Return the state estimate (n, R) of the last update."""
        return self.out_x @ self.out[:self.sizes[0]]

    def control(self, r: float):
        """Demanded dD (R,) and the law's pending values."""
        return self.law.control(self._lin_named, self._memory_named, r, ARRAY_OPS)

    def advance(self, pending, demanded, applied) -> None:
        """Law memory for the next sample (``applied`` is already in place); swap buffers."""
        memory = self.law.advance(self._lin_named, self._memory_named, pending, demanded,
                                  applied, ARRAY_OPS)
        for row, value in zip(self.memory_next, memory):
            row[...] = value
        self.i = 1 - self.i
        self._views()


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


def simulate_batch(config: AutopilotConfig, plant: BatchPlant, *, steps: int,
                   reference: Reference | None = None, record: Sequence[str] = RECORDED,
                   record_states: bool = False, parts: tuple | None = None) -> BatchResult:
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
    parts : tuple, optional
        (estimator, law, mixer) already built and validated from ``config`` (a tuner
        that changes one law's parameters builds that law alone); None: built here by
        :class:`LateralAutopilot`, which validates the whole configuration.
    """
    if steps < 1:
        raise ValueError(f'steps >= 1 failed (steps = {steps})')
    if plant.disturbance_deg.shape[1] < steps:
        raise ValueError('plant disturbance array is shorter than steps')
    unknown = set(record) - set(RECORDED)
    if unknown:
        raise ValueError(f'unknown signals {sorted(unknown)}; choose from {RECORDED}')
    reference = reference or Reference()
    if parts is None:
        single = LateralAutopilot(config)
        parts = single.estimator, single.law, single.mixer
    estimator, law, mixer = parts
    R, n = plant.x0.shape
    ctl = _Controller(estimator, law, R)
    lim, dA = mixer.limit_deg, mixer.trim_deg
    t = np.arange(steps) * config.tau_s
    r_all = np.array([reference(tk) for tk in t])
    rec = {name: np.empty((steps, R)) for name in record}
    xs = np.empty((steps, R, n)) if record_states else None
    xhs = np.empty((steps, R, n)) if record_states else None
    sim = _PlantBatch(plant)
    sensor = SensorBatch(
        plant.C, steps,
        None if plant.output_disturbance_deg is None else plant.output_disturbance_deg.T,
        None if plant.noise_deg is None else plant.noise_deg.transpose(1, 2, 0),
        None if plant.measurement_lags is None else plant.measurement_lags.T)
    actuator = Actuator(plant.delay_steps, plant.rate_limit_deg_s, config.tau_s,
                        plant.dead_band_deg, runs=R)
    # Time-major copies, so that each step reads contiguous rows.
    dist = np.ascontiguousarray(plant.disturbance_deg[:, :steps].T)
    disturbed = bool(np.any(dist))
    faulted = plant.fault_gain is not None
    if faulted:
        f_gain = np.ascontiguousarray(plant.fault_gain[:, :, :steps].transpose(2, 1, 0))
        f_off = np.ascontiguousarray(plant.fault_offset[:, :, :steps].transpose(2, 1, 0))
        f_left, f_right = np.empty(R), np.empty(R)
    y_true = np.empty((2, R))
    left, right, w = np.empty(R), np.empty(R), np.empty(R)
    # What each step records, bound once (a tuner's narrow batches spent a fifth of a
    # step building and walking the list of every signal): rows that never move, the
    # rows of lin by index, and the two arrays that change every step.
    fixed = [(rec[name], v) for name, v in (('phi', y_true[0]), ('psi', y_true[1]),
                                            ('dL', left), ('dR', right)) if name in rec]
    of_lin = [(rec[name], i) for i, name in enumerate(('s', 'phi_ref', 'psi_ref'))
              if name in rec]
    rec_u, rec_demanded = rec.get('dD'), rec.get('dD_demanded')
    with np.errstate(all='ignore'):
        for k in range(steps):
            r = float(r_all[k])
            x = sim.x
            sensor.measure(k, x, y_true, ctl.y)
            if ctl.x_true is not None:
                ctl.x_true[...] = x
            lin = ctl.update(r)
            demanded, pending = ctl.control(r)
            # Mixer: per-surface limits after mixing; u is the applied difference.
            if dA == 0.0:
                # Symmetric about zero: dL = -dR = clip(dD/2, lim) and u = 2 dL, which is
                # clip(dD, 2 lim) bit for bit (halving and doubling are exact).
                u = clamp_rows(demanded, 2.0 * lim, ctl.u_next)
                if 'dL' in rec or 'dR' in rec or faulted:
                    np.multiply(u, 0.5, out=left)
                    np.negative(left, out=right)
            else:
                np.multiply(demanded, 0.5, out=w)
                clamp_rows(np.add(w, dA, out=left), lim, left)
                clamp_rows(np.subtract(dA, w, out=right), lim, right)
                u = np.subtract(left, right, out=ctl.u_next)
            for dest, v in fixed:
                dest[k] = v
            for dest, i in of_lin:
                dest[k] = lin[i]
            if rec_u is not None:
                rec_u[k] = u
            if rec_demanded is not None:
                rec_demanded[k] = demanded
            if record_states:
                xs[k], xhs[k] = x.T, ctl.x_hat().T
            ctl.advance(pending, demanded, u)
            if faulted:
                # The fault acts on each surface between the mixer and the plant; the
                # controller keeps the mixer's u (it does not know of the fault).
                np.multiply(f_gain[k, 0], left, out=f_left)
                f_left += f_off[k, 0]
                np.multiply(f_gain[k, 1], right, out=f_right)
                f_right += f_off[k, 1]
                u = np.subtract(f_left, f_right, out=f_left)
            # Actuator (delay, dead band, rate limit), then the plant.
            if actuator.active:
                u = actuator.apply(u)
            sim.advance(np.add(u, dist[k], out=w) if disturbed else u)
    # Recorded as (steps, runs) for contiguous writes; returned as (runs, steps) views.
    signals = {name: v.T for name, v in rec.items()}
    return BatchResult(config.law, config, t, r_all, signals,
                       None if xs is None else xs.transpose(1, 0, 2),
                       None if xhs is None else xhs.transpose(1, 0, 2))
