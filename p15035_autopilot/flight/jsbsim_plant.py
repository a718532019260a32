"""The JSBSim 6-DOF plant: trim, surfaces, turbulence and the state the autopilot reads.

Frames: JSBSim works in NED (earth) and FRD (body). Angles here are in degrees and
stay NED/FRD: roll phi (right wing down positive), pitch theta, heading psi (clockwise
from north, unwrapped so that it is continuous through 0/360). Conversion to ENU/FLU
for ROS topics happens once, in :mod:`msg_adapters`.

Turbulence is JSBSim's own: MIL-F-8785C spectra with the Tustin discretisation
(``atmosphere/turb-type`` 4), intensity from the wind speed at 20 ft and the probability
of exceedance, seeded through ``atmosphere/randomseed``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os

import numpy as np

from .aircraft import Aircraft

FT = 0.3048
"""Metres per foot."""
KT = 0.514444
"""Metres per second per knot."""
EARTH_RADIUS_M = 6378137.0

TURBULENCE = {
    # MIL-F-8785C, low altitude: wind speed at 20 ft [kt] and probability-of-exceedance
    # index of JSBSim's table (3: 1e-2 light, 4: 1e-3 moderate, 6: 1e-5 severe).
    'none': (0.0, 0),
    'light': (15.0, 3),
    'moderate': (30.0, 4),
    'severe': (45.0, 6),
}
"""Turbulence levels: (W20 [kt], JSBSim milspec severity index)."""


class TrimError(RuntimeError):
    """No steady level flight was found at the requested condition."""


@dataclass(frozen=True)
class Trim:
    """Steady wings-level flight: angle of attack [deg], elevon average [deg], throttle."""

    alpha_deg: float
    dA_deg: float
    throttle: float
    airspeed_m_s: float
    altitude_m: float
    residual: float


@dataclass(frozen=True)
class FlightState:
    """What the simulator reads from JSBSim after a step (NED/FRD, degrees, metres).

    Attributes
    ----------
    t_s : float
        Simulation time [s].
    phi_deg, theta_deg, psi_deg : float
        Euler angles [deg]; psi unwrapped (continuous) NED heading.
    p_deg_s, q_deg_s, r_deg_s : float
        Body rates (FRD) [deg/s].
    airspeed_m_s, altitude_m : float
        True airspeed [m/s], altitude above ground [m].
    north_m, east_m : float
        Position from the start [m].
    v_north_m_s, v_east_m_s, v_down_m_s : float
        Inertial velocity (NED) [m/s].
    left_deg, right_deg : float
        Elevon positions (after rate limit and travel clip) [deg].
    """

    t_s: float
    phi_deg: float
    theta_deg: float
    psi_deg: float
    p_deg_s: float
    q_deg_s: float
    r_deg_s: float
    airspeed_m_s: float
    altitude_m: float
    north_m: float
    east_m: float
    v_north_m_s: float
    v_east_m_s: float
    v_down_m_s: float
    left_deg: float
    right_deg: float


class JSBSimPlant:
    """A JSBSim aircraft flown through its two elevons and throttle.

    Parameters
    ----------
    aircraft : Aircraft
        Located aircraft (see :func:`~p15035_autopilot.flight.aircraft.find_aircraft`).
    fdm_rate_hz : float
        FDM integration rate [Hz] (>= 100).
    turbulence : str
        ``none``, ``light``, ``moderate`` or ``severe`` (MIL-F-8785C / Tustin).
    seed : int
        Turbulence seed.
    """

    def __init__(self, aircraft: Aircraft, fdm_rate_hz: float = 100.0,
                 turbulence: str = 'none', seed: int = 0):
        # JSBSim prints a banner on stdout unless JSBSIM_DEBUG=0 (stdout carries --json).
        os.environ.setdefault('JSBSIM_DEBUG', '0')
        import jsbsim
        if not fdm_rate_hz >= 100.0:
            raise ValueError(f'fdm_rate_hz >= 100 failed (fdm_rate_hz = {fdm_rate_hz})')
        if turbulence not in TURBULENCE:
            raise ValueError(f'unknown turbulence {turbulence!r}; choose one of '
                             f'{list(TURBULENCE)}')
        self.aircraft = aircraft
        self.fdm_rate_hz = float(fdm_rate_hz)
        self.jsbsim_version = jsbsim.__version__
        self.dt_s = 1.0 / fdm_rate_hz
        self.turbulence = turbulence
        self.seed = int(seed)
        fdm = jsbsim.FGFDMExec(str(aircraft.root), None)
        fdm.set_debug_level(0)
        # Before loading: FCS components (actuator rate limits) take dt at load time.
        fdm.set_dt(self.dt_s)
        if not fdm.load_model(aircraft.name):
            raise ValueError(f'{aircraft.xml}: JSBSim could not load the aircraft')
        self.fdm = fdm
        # Property nodes looked up once: fdm[name] parses the path on every call, and the
        # flight reads or writes ten properties per FDM step.
        self._nodes: dict = {}
        self._set_left = self.node('fcs/left-elevon-cmd-rad').set_double_value
        self._set_right = self.node('fcs/right-elevon-cmd-rad').set_double_value
        self._set_throttle = self.node('fcs/throttle-cmd-norm').set_double_value
        self._get_psi = self.node('attitude/psi-deg').get_double_value
        self._longitudinal = tuple(self.node(name).get_double_value for name in (
            'attitude/theta-deg', 'velocities/q-rad_sec', 'velocities/vt-fps',
            'position/h-agl-ft'))
        self._state = tuple(self.node(name).get_double_value for name in (
            'simulation/sim-time-sec', 'attitude/phi-deg', 'attitude/theta-deg',
            'velocities/p-rad_sec', 'velocities/q-rad_sec', 'velocities/r-rad_sec',
            'velocities/vt-fps', 'position/h-agl-ft', 'position/lat-geod-rad',
            'position/long-gc-rad', 'velocities/v-north-fps', 'velocities/v-east-fps',
            'velocities/v-down-fps', 'fcs/left-elevon-pos-rad', 'fcs/right-elevon-pos-rad'))
        self._psi_prev = 0.0
        self._psi_unwrapped = 0.0
        self._origin = (0.0, 0.0)

    def node(self, name: str):
        """Return the (cached) JSBSim property node ``name``; ValueError if it is absent."""
        node = self._nodes.get(name)
        if node is None:
            node = self.fdm.get_property_manager().get_node(name)
            if node is None:
                raise ValueError(f'{self.aircraft.xml}: no JSBSim property {name}')
            self._nodes[name] = node
        return node

    # -- initial condition and trim -------------------------------------------------
    def _set_ic(self, airspeed_m_s: float, altitude_m: float, alpha_rad: float,
                dA_rad: float, throttle: float, heading_deg: float = 0.0) -> None:
        fdm = self.fdm
        fdm['ic/h-agl-ft'] = altitude_m / FT
        fdm['ic/vt-fps'] = airspeed_m_s / FT
        fdm['ic/alpha-rad'] = alpha_rad
        fdm['ic/beta-rad'] = 0.0
        fdm['ic/gamma-deg'] = 0.0
        fdm['ic/phi-deg'] = 0.0
        fdm['ic/psi-true-deg'] = heading_deg
        for axis in 'pqr':
            fdm[f'ic/{axis}-rad_sec'] = 0.0
        fdm['fcs/left-elevon-cmd-rad'] = dA_rad
        fdm['fcs/right-elevon-cmd-rad'] = dA_rad
        fdm['fcs/throttle-cmd-norm'] = throttle
        fdm['atmosphere/turb-type'] = 0
        fdm.run_ic()

    def trim(self, airspeed_m_s: float | None = None, altitude_m: float | None = None,
             method: str = 'auto') -> Trim:
        """Find steady wings-level flight: udot = wdot = qdot = 0 at gamma = 0.

        Unknowns: angle of attack, elevon average dA (both surfaces alike) and throttle;
        the accelerations come from JSBSim itself at the initial condition.

        Parameters
        ----------
        airspeed_m_s, altitude_m : float, optional
            Condition (default: the aircraft's operating point).
        method : str
            ``auto``: at the operating point the aircraft's stored trim when its key
            matches (:mod:`~p15035_autopilot.flight.stored_trim`; its residual is checked
            here), else ``newton``: Newton's method in the box, the bounded least-squares
            solve if Newton does not settle to 1e-9; ``least_squares``: that solve alone
            (what the stored trim holds).
        """
        if method not in ('auto', 'newton', 'least_squares'):
            raise ValueError(f'unknown trim method {method!r}')
        op = self.aircraft.operating
        V = op.airspeed_m_s if airspeed_m_s is None else airspeed_m_s
        h = op.altitude_m if altitude_m is None else altitude_m
        fdm = self.fdm
        evaluations = self.trim_evaluations = []

        def residual(z):
            alpha, dA, thr = z
            self._set_ic(V, h, alpha, dA, thr)
            fun = [fdm['accelerations/udot-ft_sec2'] * FT,
                   fdm['accelerations/wdot-ft_sec2'] * FT,
                   fdm['accelerations/qdot-rad_sec2']]
            evaluations.append((tuple(map(float, z)), tuple(fun)))
            return fun

        if method == 'auto' and (V, h) == (op.airspeed_m_s, op.altitude_m):
            from .stored_trim import lookup
            stored = lookup(self.aircraft, self.fdm_rate_hz, self.jsbsim_version)
            # The stored solve's evaluations in its order: JSBSim's initial-condition
            # object keeps its velocity vector from one set to the next, so the flight's
            # first state depends (in the last bits) on every point the trim tried.
            # Accepted only if every residual is the stored one bit for bit: then the
            # solver, given the same residuals, would have returned the same point.
            if stored is not None and all(
                    tuple(residual(z)) == fun for z, fun in stored['evaluations']):
                (alpha, dA, thr), fun = stored['evaluations'][stored['solution_index']]
                return Trim(math.degrees(alpha), math.degrees(dA), float(thr), V, h,
                            float(np.max(np.abs(fun))))
            evaluations.clear()
        lim = math.radians(op.elevon_limit_deg)
        fun = None
        if method != 'least_squares':
            lo, hi = np.array([-0.3, -lim, 0.0]), np.array([0.45, lim, 1.0])
            x, fun = _newton_box(residual, np.array([0.1, 0.0, 0.5]), lo, hi)
        if fun is None or not float(np.max(np.abs(fun))) <= 1e-9:
            # The bounded least-squares solver (0.3-0.7 s to import, which is why it is not
            # the first choice of every flight); the very call of the stored trims.
            import scipy.optimize
            found = scipy.optimize.least_squares(
                residual, [0.1, 0.0, 0.5], bounds=([-0.3, -lim, 0.0], [0.45, lim, 1.0]),
                xtol=1e-12, ftol=1e-12, gtol=1e-12)
            x, fun = found.x, found.fun
        sol = _Solution(x, np.asarray(fun))
        res = float(np.max(np.abs(sol.fun)))
        if res > 1e-6:
            raise TrimError(f'no level trim at {V} m/s, {h} m (residual {res:.3g}; '
                            f'throttle {sol.x[2]:.2f}, dA {math.degrees(sol.x[1]):.1f} deg)')
        alpha, dA, thr = sol.x
        return Trim(math.degrees(alpha), math.degrees(dA), float(thr), V, h, res)

    def start(self, trim: Trim, heading_deg: float = 0.0) -> FlightState:
        """Initialise at the trim point and switch the turbulence on."""
        fdm = self.fdm
        self._set_ic(trim.airspeed_m_s, trim.altitude_m, math.radians(trim.alpha_deg),
                     math.radians(trim.dA_deg), trim.throttle, heading_deg)
        w20_kt, severity = TURBULENCE[self.turbulence]
        fdm['atmosphere/randomseed'] = self.seed
        if w20_kt > 0:
            fdm['atmosphere/turb-type'] = 4            # ttTustin
            fdm['atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps'] = w20_kt * KT / FT
            fdm['atmosphere/turbulence/milspec/severity'] = severity
        self._origin = (fdm['position/lat-geod-rad'], fdm['position/long-gc-rad'])
        self._psi_prev = fdm['attitude/psi-deg']
        self._psi_unwrapped = self._psi_prev
        return self.state()

    # -- stepping ---------------------------------------------------------------------
    def command(self, left_deg: float, right_deg: float, throttle: float) -> None:
        """Set the elevon commands [deg] (trailing edge down positive) and throttle 0..1."""
        self._set_left(math.radians(left_deg))
        self._set_right(math.radians(right_deg))
        self._set_throttle(min(max(throttle, 0.0), 1.0))

    def run(self) -> None:
        """Advance one FDM step."""
        if not self.fdm.run():
            raise RuntimeError('JSBSim stopped')
        psi = self._get_psi()
        d = (psi - self._psi_prev + 180.0) % 360.0 - 180.0
        self._psi_unwrapped += d
        self._psi_prev = psi

    def run_steps(self, steps: int, control) -> None:
        """Advance ``steps`` FDM steps, the surfaces set before each by ``control``.

        ``control(theta_deg, q_deg_s, airspeed_m_s, altitude_m)`` (what
        :meth:`longitudinal` returns) gives ``(left_deg, right_deg, throttle)`` (what
        :meth:`command` takes): the loop of those three methods and :meth:`run`, with
        the same arithmetic, in one frame (a flight makes 12000 steps per 120 s).
        """
        theta, q, vt, h = self._longitudinal
        set_left, set_right, set_throttle = self._set_left, self._set_right, self._set_throttle
        run, get_psi, radians, degrees = self.fdm.run, self._get_psi, math.radians, math.degrees
        prev, unwrapped = self._psi_prev, self._psi_unwrapped
        try:
            for _ in range(steps):
                left, right, throttle = control(theta(), degrees(q()), vt() * FT, h() * FT)
                set_left(radians(left))
                set_right(radians(right))
                # min(max(throttle, 0), 1) written out (the same value, NaN included).
                set_throttle(0.0 if throttle < 0.0 else (1.0 if throttle > 1.0 else throttle))
                if not run():
                    raise RuntimeError('JSBSim stopped')
                psi = get_psi()
                unwrapped += (psi - prev + 180.0) % 360.0 - 180.0
                prev = psi
        finally:
            self._psi_prev, self._psi_unwrapped = prev, unwrapped

    def longitudinal(self) -> tuple[float, float, float, float]:
        """Return (theta [deg], q [deg/s], airspeed [m/s], altitude [m]) for the hold."""
        theta, q, vt, h = self._longitudinal
        return theta(), math.degrees(q()), vt() * FT, h() * FT

    def state(self) -> FlightState:
        """Return the current flight condition: NED/FRD, degrees, metres."""
        (t, phi, theta, p, q, r, vt, h, lat, lon, vn, ve, vd, left,
         right) = [get() for get in self._state]
        lat0, lon0 = self._origin
        north = (lat - lat0) * EARTH_RADIUS_M
        east = (lon - lon0) * EARTH_RADIUS_M * math.cos(lat0)
        return FlightState(
            t, phi, theta, self._psi_unwrapped, math.degrees(p), math.degrees(q),
            math.degrees(r), vt * FT, h * FT, north, east, vn * FT, ve * FT, vd * FT,
            math.degrees(left), math.degrees(right))


class _Solution:
    """x and fun of a trim solve (the fields of scipy's OptimizeResult that trim reads)."""

    def __init__(self, x, fun):
        self.x, self.fun = x, fun


def _newton_box(residual, z0, lo, hi, max_iter: int = 40):
    """Solve residual(z) = 0 (square) by Newton steps kept in the box [lo, hi].

    Forward-difference Jacobian, step halved until the largest residual falls. Returns
    (z, residual(z)) of the last iterate; the caller checks the residual.
    """
    z = np.clip(np.asarray(z0, dtype=float), lo, hi)
    f = np.asarray(residual(z), dtype=float)
    for _ in range(max_iter):
        if float(np.max(np.abs(f))) < 1e-12:
            break
        J = np.empty((f.size, z.size))
        for j in range(z.size):
            h = 1e-7 * max(1.0, abs(z[j]))
            zj = z.copy()
            zj[j] += h
            J[:, j] = (np.asarray(residual(zj), dtype=float) - f) / h
        step = np.linalg.lstsq(J, -f, rcond=None)[0]
        t, best = 1.0, float(np.max(np.abs(f)))
        while True:
            zn = np.clip(z + t * step, lo, hi)
            fn = np.asarray(residual(zn), dtype=float)
            if float(np.max(np.abs(fn))) < best or t < 1e-4:
                break
            t /= 2.0
        if float(np.max(np.abs(fn))) >= best:
            break
        z, f = zn, fn
    return z, f
