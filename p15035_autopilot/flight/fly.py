"""``p15035 fly``: the lateral autopilot flying the JSBSim aircraft offline (no rclpy).

Timing: the FDM runs at ``fdm_rate_hz`` (>= 100, an integer multiple of the controller's
5 Hz). At each controller sample k (t = k tau) the autopilot reads phi(k) and psi(k) and
its dD(k) (plus any excitation) is held on the surfaces until t = (k+1) tau; the
longitudinal hold updates dA and throttle at every FDM step, and the mixer
dL = dA + dD/2, dR = dA - dD/2 with the per-surface limits feeds the two actuators.

A flight that leaves the envelope (roll, pitch, minimum altitude, altitude band of the
aircraft's ``p15035.yaml``) stops there and reports ``diverged: true``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from pathlib import Path
import time

import numpy as np

from .aircraft import Aircraft
from .excitation import Excitation
from .hold import LongitudinalHold
from .jsbsim_plant import JSBSimPlant
from ..control.autopilot import AutopilotConfig, LateralAutopilot
from ..control.mixer import clamp, ElevonMixer
from ..model.references import Reference
from ..system.files import atomic_open, atomic_savefig

FLIGHT_PROCESS_VAR_DEG2 = 10.0
FLIGHT_MEASUREMENT_VAR_DEG2 = 1e-3
"""Kalman variances of ``p15035 fly`` unless given: JSBSim's attitudes are exact (no
sensor noise: 0.03 deg std stands for an AHRS's resolution) while turbulence and the
modelling gap drive the state, so the filter trusts the measurements. With the core's
defaults (0.01, 0.04, tuned for the paper's noisy-measurement studies) every law tracks
worse in turbulence (measured: mrsmc 2.31 against 1.87 deg rms in light turbulence)."""

FLIGHT_DISTURBANCE_VAR_DEG2 = 3.0
"""Random-walk variance of the Kalman filter's matched-disturbance state in ``p15035 fly``
at 5 Hz [deg^2 per sample], for the laws that cancel the estimate (``reads_disturbance``:
dsmc-kf, dsmc-hold, dsmc-sta), with or without a tuned set. The aircraft's lumped
disturbance on dD (turbulence's rolling moment and the identified model's gap: 1.5 deg
input-referred rms on the identification flight) moves within seconds; the core's
default (1e-3, the paper's near-constant disturbance) and the sets tuned on the linear
model (0.0014-0.37: that plant has no model gap to follow) make the estimate too slow,
and those laws then lose to PID. Measured on the x8, 5 Hz, the battery-tuned x8 set of
dsmc-kf: light turbulence seeds 1-3 1.30-1.51 deg rms with its own 0.0014, 0.94-1.04 at
3, 0.90-0.97 at 10; moderate 1.81-2.04 at 3 but 1.86-2.63 at 10 (the faster estimate
saturates the elevons in the stronger gusts), so 3. At other rates the variance is
3 (T / 0.2 s)^2: at 50 Hz (0.03) light 0.40-0.44, moderate 0.73-0.81 deg, while the
T-linear scaling of a continuous random walk (0.3) gives 0.49 and 0.82 on seed 1. The
square is a fit of what was measured at 5 and 50 Hz, not a derivation; 20 and 100 Hz are
in the rate table. The other laws keep the core's value: for them the state only shifts
the estimate, and their flights, the identification flight (pid) among them, stay what
they were."""


def flight_variances(tau_s: float, law: str | None = None) -> dict:
    """Return the Kalman variances of a flight at sample period ``tau_s`` (config fields).

    The process variance is a continuous white process's (Q_d = Q_c T,
    :func:`~p15035_autopilot.model.rates.scale_variance`); the measurement variance is the
    attitude's resolution. The disturbance variance is set only for a ``law`` that reads
    the disturbance estimate (see :data:`FLIGHT_DISTURBANCE_VAR_DEG2`).
    """
    from ..control.autopilot import LAWS
    from ..model.rates import PAPER_TAU_S, scale_variance
    out = {'process_var_deg2': scale_variance(FLIGHT_PROCESS_VAR_DEG2, tau_s),
           'measurement_var_deg2': FLIGHT_MEASUREMENT_VAR_DEG2}
    if law in LAWS and LAWS[law].reads_disturbance:
        out['disturbance_var_deg2'] = FLIGHT_DISTURBANCE_VAR_DEG2 * (tau_s / PAPER_TAU_S) ** 2
    return out


SETTLE_S = 2.5
"""Tracking error is measured from this long after each reference edge [s]."""

COLUMNS = ('k', 't', 'phi', 'psi', 'phi_ref', 'psi_ref', 'roll_command', 's', 'dD', 'dL',
           'dR', 'excitation', 'theta', 'p', 'q', 'r', 'airspeed', 'altitude', 'north',
           'east', 'throttle', 'dA')
"""Trajectory columns (degrees, deg/s, m, m/s); the first eleven are those of simulate."""


@dataclass
class Flight:
    """A flown trajectory (one row per controller sample) and what defined it."""

    aircraft: Aircraft
    config: AutopilotConfig
    reference: Reference
    turbulence: str
    data: dict = field(default_factory=dict)
    diverged: bool = False
    reason: str = ''
    wall_s: float = 0.0
    trim: object = None

    def column(self, name: str) -> np.ndarray:
        """Return one column as an array."""
        return np.asarray(self.data[name], dtype=float)

    def write_csv(self, path: Path) -> Path:
        """Write the trajectory CSV (columns :data:`COLUMNS`)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        # One string, as csv.writer wrote it row by row (repr of every float: no quoting,
        # CRLF line ends): 3x faster at 5 Hz.
        data = self.data
        columns = [map(str, data['k'])] + [map(repr, map(float, data[c])) for c in COLUMNS[1:]]
        rows = [','.join(COLUMNS)] + [','.join(row) for row in zip(*columns)]
        with atomic_open(path, 'w', newline='') as f:
            f.write('\r\n'.join(rows) + '\r\n')
        return path


def tracking_mask(t: np.ndarray, command: np.ndarray, settle_s: float = SETTLE_S) -> np.ndarray:
    """Mark the samples at least ``settle_s`` after the last change of the command."""
    t = np.asarray(t, dtype=float)
    command = np.asarray(command, dtype=float)
    last_edge = np.zeros_like(t)
    edge = t[0] if t.size else 0.0
    for i in range(t.size):
        if i and command[i] != command[i - 1]:
            edge = t[i]
        last_edge[i] = edge
    return t - last_edge >= settle_s - 1e-9


def rms_tracking_error(t, phi, command, settle_s: float = SETTLE_S) -> float | None:
    """RMS of roll minus roll command [deg] from ``settle_s`` after each edge."""
    mask = tracking_mask(t, command, settle_s)
    if not mask.any():
        return None
    e = np.asarray(phi, dtype=float)[mask] - np.asarray(command, dtype=float)[mask]
    return float(np.sqrt(np.mean(e ** 2)))


class FlightPlant:
    """The aircraft as the lateral loop sees it: JSBSim, longitudinal hold and mixer.

    Shared by :func:`fly` and the jsbsim_sim node. :meth:`measure` gives roll and
    heading (from the start heading) [deg]; :meth:`advance` holds dD on the surfaces
    for ``steps`` FDM steps while the hold updates dA and throttle at every step.

    Parameters
    ----------
    aircraft : Aircraft
    fdm_rate_hz : float
        FDM rate [Hz] (>= 100).
    turbulence : str
        Turbulence level (see :data:`~p15035_autopilot.flight.jsbsim_plant.TURBULENCE`).
    seed : int
        Turbulence seed.
    steps_per_sample : int
        FDM steps per :meth:`advance` by default.
    """

    def __init__(self, aircraft: Aircraft, fdm_rate_hz: float = 100.0,
                 turbulence: str = 'none', seed: int = 0, steps_per_sample: int = 20):
        if int(steps_per_sample) != steps_per_sample or steps_per_sample < 1:
            raise ValueError(f'steps_per_sample >= 1 (integer) failed ({steps_per_sample})')
        op = aircraft.operating
        self.aircraft = aircraft
        self.plant = JSBSimPlant(aircraft, fdm_rate_hz, turbulence, seed)
        self.trim = self.plant.trim()
        self.mixer = ElevonMixer(op.elevon_limit_deg, self.trim.dA_deg)
        self.hold = LongitudinalHold(self.trim, self.plant.dt_s, **op.hold)
        self.steps_per_sample = int(steps_per_sample)
        self.psi0 = self.plant.start(self.trim).psi_deg
        self.dA_deg, self.throttle = self.trim.dA_deg, self.trim.throttle
        self.command = self.mixer.mix(0.0, self.dA_deg)
        self.fault = None                   # a Fault of model/disturbances (set by fly)
        self.t_s = 0.0

    def state(self):
        """Return the current :class:`~p15035_autopilot.flight.jsbsim_plant.FlightState`."""
        return self.plant.state()

    def measure(self) -> tuple[float, float]:
        """Roll and heading from the start heading [deg]."""
        st = self.plant.state()
        return st.phi_deg, st.psi_deg - self.psi0

    def advance(self, dD_deg: float, steps: int | None = None) -> None:
        """Hold dD [deg] (plus the hold's dA) on the surfaces for ``steps`` FDM steps."""
        plant, update, mixer, fault = self.plant, self.hold.update, self.mixer, self.fault
        # The mixer's arithmetic written out (ElevonMixer.mix per FDM step cost more than
        # the hold); mix refuses a non-finite dD once, before the surfaces move.
        mixer.mix(dD_deg, self.dA_deg)
        lim, half, dt = mixer.limit_deg, 0.5 * dD_deg, plant.dt_s
        last = [self.t_s, self.dA_deg, self.throttle]

        def control(theta, q, airspeed, altitude):
            t_s = last[0]
            dA, throttle = update(theta, q, airspeed, altitude)
            left, right = clamp(dA + half, lim), clamp(dA - half, lim)
            if fault is not None and t_s >= fault.time_s:
                # The faulty surface, as in the offline plant: gain x command (loss) or
                # a fixed angle (stuck), between the mixer and the servo.
                if fault.kind == 'loss':
                    v = (1.0 - fault.loss) * (left if fault.surface == 'left' else right)
                else:
                    v = fault.angle_deg
                left, right = (v, right) if fault.surface == 'left' else (left, v)
            last[:] = t_s + dt, dA, throttle
            return left, right, throttle

        try:
            plant.run_steps(self.steps_per_sample if steps is None else steps, control)
        finally:
            self.t_s, self.dA_deg, self.throttle = last
        self.command = mixer.mix(dD_deg, self.dA_deg)

    def outside(self) -> str:
        """Why the aircraft is outside its envelope ('' when inside)."""
        return _outside(self.plant.state(), self.trim.altitude_m,
                        self.aircraft.operating.envelope)


def fly(aircraft: Aircraft, config: AutopilotConfig, reference: Reference, *,
        duration_s: float, turbulence: str = 'none', seed: int = 0,
        excitation: Excitation | None = None, fdm_rate_hz: float = 100.0,
        disturbances: tuple = (), fault=None) -> Flight:
    """Fly the closed loop for ``duration_s`` seconds (see the module notes).

    ``disturbances``: profiles of :mod:`p15035_autopilot.model.disturbances` on the
    matched channel, added to the controller's dD before the mixer (a roll moment the
    surfaces' difference would make; the controller does not know it). ``fault``: one
    elevon's loss of effectiveness or stuck angle, applied between the mixer and that
    servo at every FDM step from its onset.
    """
    from ..model.disturbances import sequence
    if any(p.channel != 'matched' for p in disturbances):
        raise ValueError('a flight takes matched disturbance profiles only (the unmatched '
                         'channel of the offline plant perturbs the roll measurement)')
    tau = config.tau_s
    ratio = fdm_rate_hz * tau
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ValueError(f'fdm_rate_hz * tau_s must be a whole number (got {ratio:g})')
    if not duration_s > 0:
        raise ValueError(f'duration_s > 0 failed (duration_s = {duration_s})')
    op = aircraft.operating
    craft = FlightPlant(aircraft, fdm_rate_hz, turbulence, seed, int(round(ratio)))
    craft.fault = fault
    trim = craft.trim
    config = config.with_changes(elevon_limit_deg=op.elevon_limit_deg, trim_deg=trim.dA_deg)
    autopilot = LateralAutopilot(config)
    steps = int(round(duration_s / tau))
    exc = (excitation or Excitation()).sequence(steps, tau)
    matched = sequence(disturbances, 'matched', steps, tau)
    if matched is not None:
        exc = exc + matched
    flight = Flight(aircraft, config, reference, turbulence, trim=trim)
    data = flight.data = {c: [] for c in COLUMNS}
    wall0 = time.perf_counter()
    for k in range(steps):
        st = craft.state()
        r = reference(k * tau)
        out = autopilot.step((st.phi_deg, st.psi_deg - craft.psi0), r)
        dD = out.command.dD_deg + exc[k]
        cmd = craft.mixer.mix(dD, craft.dA_deg)
        row = (k, k * tau, st.phi_deg, st.psi_deg - craft.psi0, out.reference_outputs[0],
               out.reference_outputs[1], r, out.sigma, cmd.dD_deg, cmd.left_deg,
               cmd.right_deg, exc[k], st.theta_deg, st.p_deg_s, st.q_deg_s, st.r_deg_s,
               st.airspeed_m_s, st.altitude_m, st.north_m, st.east_m, craft.throttle,
               craft.dA_deg)
        for c, v in zip(COLUMNS, row):
            data[c].append(v)
        reason = _outside(st, trim.altitude_m, op.envelope)
        if reason:
            flight.diverged, flight.reason = True, reason
            break
        craft.advance(dD)
    flight.wall_s = time.perf_counter() - wall0
    return flight


def _outside(st, h_ref: float, env: dict) -> str:
    if not all(math.isfinite(v) for v in (st.phi_deg, st.theta_deg, st.altitude_m)):
        return 'non-finite state'
    if abs(st.phi_deg) > env['max_roll_deg']:
        return f'|roll| {abs(st.phi_deg):.1f} > {env["max_roll_deg"]} deg'
    if abs(st.theta_deg) > env['max_pitch_deg']:
        return f'|pitch| {abs(st.theta_deg):.1f} > {env["max_pitch_deg"]} deg'
    if st.altitude_m < env['min_altitude_m']:
        return f'altitude {st.altitude_m:.1f} < {env["min_altitude_m"]} m'
    if abs(st.altitude_m - h_ref) > env['max_altitude_band_m']:
        return f'|altitude - {h_ref:g}| > {env["max_altitude_band_m"]} m'
    return ''


def metrics(flight: Flight) -> dict:
    """JSON metrics of a flight (degrees, metres, seconds)."""
    t, phi = flight.column('t'), flight.column('phi')
    cmd = flight.column('roll_command')
    h = flight.column('altitude')
    flown_s = float(t[-1] + flight.config.tau_s) if t.size else 0.0
    trim = flight.trim
    return {
        'aircraft': flight.aircraft.name,
        'law': flight.config.law,
        'model': flight.config.model,
        'turbulence': flight.turbulence,
        'reference': (f'{flight.reference.shape}:{flight.reference.amplitude_deg:g}:'
                      f'{flight.reference.period_s:g}'),
        'duration_s': flown_s,
        'trim': {'airspeed_m_s': trim.airspeed_m_s, 'altitude_m': trim.altitude_m,
                 'alpha_deg': trim.alpha_deg, 'dA_deg': trim.dA_deg,
                 'throttle': trim.throttle},
        'rms_tracking_error_deg': rms_tracking_error(t, phi, cmd),
        'settle_s': SETTLE_S,
        'max_abs_roll_deg': float(np.max(np.abs(phi))),
        'max_abs_dD_deg': float(np.max(np.abs(flight.column('dD')))),
        'altitude_band_m': float(np.max(np.abs(h - trim.altitude_m))),
        'airspeed_band_m_s': float(np.max(np.abs(flight.column('airspeed')
                                                 - trim.airspeed_m_s))),
        'diverged': flight.diverged,
        'diverged_reason': flight.reason or None,
        'wall_s': flight.wall_s,
        'real_time_factor': flown_s / flight.wall_s if flight.wall_s > 0 else None,
    }


def figures(flight: Flight, out: Path) -> list[Path]:
    """Roll and yaw tracking, elevons and the ground track as PNG files in out."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t = flight.column('t')
    paths = []
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    ax[0].plot(t, flight.column('roll_command'), 'k--', label='roll command')
    ax[0].plot(t, flight.column('phi_ref'), 'C1', lw=0.8, label='law reference')
    ax[0].plot(t, flight.column('phi'), 'C0', label='roll')
    ax[0].set_ylabel('roll [deg]')
    ax[0].legend(loc='upper right')
    ax[1].plot(t, flight.column('psi'), 'C2')
    ax[1].set_ylabel('yaw from start [deg]')
    ax[1].set_xlabel('t [s]')
    fig.suptitle(f'{flight.aircraft.name}, {flight.config.law}, turbulence {flight.turbulence}')
    paths.append(_save(fig, out / 'roll_yaw.png'))
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    ax[0].plot(t, flight.column('dL'), label='dL')
    ax[0].plot(t, flight.column('dR'), label='dR')
    ax[0].plot(t, flight.column('dD'), label='dD')
    ax[0].set_ylabel('elevons [deg]')
    ax[0].legend(loc='upper right')
    ax[1].plot(t, flight.column('altitude'), 'C3')
    ax[1].set_ylabel('altitude [m]')
    ax[1].set_xlabel('t [s]')
    paths.append(_save(fig, out / 'elevons_altitude.png'))
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(flight.column('east'), flight.column('north'))
    ax.set_xlabel('east [m]')
    ax.set_ylabel('north [m]')
    ax.set_aspect('equal', 'datalim')
    ax.set_title('ground track')
    paths.append(_save(fig, out / 'ground_track.png'))
    return paths


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def write_prior(aircraft: Aircraft, path: Path, tau_s: float = 0.2) -> Path:
    """Write the aircraft's prior model (flight/prior.py) at ``tau_s`` as a model YAML."""
    from ..study.identify import Identification, write_model
    from .prior import prior_model
    op = aircraft.operating
    model = prior_model(op.prior, op.airspeed_m_s, tau_s, name=f'{aircraft.name}-prior')
    report = {'source': f'first-principles prior of {aircraft.xml.name}', 'prior': op.prior,
              'qualification': {'qualified': True, 'failed': [], 'figures': {},
                                'basis': 'first-principles prior (not identified)'}}
    return write_model(Identification(model, report, {}), path)
