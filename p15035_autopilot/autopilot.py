"""One lateral controller step: estimator -> law -> mixer, as run at 5 Hz.

This is the single implementation shared by the offline simulator, the ROS
controller node and the MAVLink loop, so that they agree sample for sample.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import Callable

import numpy as np

from . import lqr as _lqr
from . import pid as _pid
from .dsmc import DisturbanceEstimatingDSMC, DSMC, GaoReachingLaw
from .estimators import ESTIMATORS, make_estimator
from .mixer import ElevonCommand, ElevonMixer
from .mrsmc import design_reference_model, MRSMC
from .plant import get_model, LateralModel
from .surface import lq_surface, place_surface, SurfaceDesignError

DEFAULT_SLIDING_POLES = (0.5, 0.5, 0.5)
# One reference pole cancels the roll zero at 0.9044, so the roll reference is a
# clean third-order response (time constant about 0.45 s) instead of overshooting.
DEFAULT_REFERENCE_POLES = (0.9044, 0.6, 0.6, 0.6)


@dataclass(frozen=True)
class AutopilotConfig:
    """Everything that defines a lateral controller.

    Parameters
    ----------
    law : str
        ``dsmc``, ``mrsmc``, ``dsmc-de`` (or a law registered in :data:`LAWS`).
    model : str
        Design model name, ``printed`` (default) or ``factored``.
    q, eps, tau_s : float
        Gao reaching law (17): rate [1/s], switching gain, sample period [s].
    sliding_poles : tuple of float
        Poles of the ideal sliding mode (n-1 of them).
    surface : str
        ``place`` (pole placement) or ``lq`` (LQ-optimal with identity weight).
    reference_poles : tuple of float
        MR-SMC reference-model poles (n of them).
    phi_r : float
        MR-SMC linear reaching-law pole, 0 < phi_r < 1.
    de_filter_pole : float
        dsmc-de disturbance-estimate low-pass pole, 0 <= a < 1.
    estimator : str
        ``kalman``, ``reconstruct`` or ``true`` (simulation only).
    process_var_deg2, measurement_var_deg2, disturbance_var_deg2 : float
        Kalman filter noise variances.
    elevon_limit_deg : float
        Per-surface deflection limit [deg] (inf for none).
    trim_deg : float
        Elevon average held for pitch trim [deg].
    pid_time_constant_s, pid_kp, pid_ki, pid_kd, pid_ff : float
        ``pid`` law (see :mod:`p15035_autopilot.pid`): angle-loop time constant [s], rate
        P [deg/(deg/s)], I [deg/deg], D [deg/(deg/s^2)] and feed-forward [deg/(deg/s)].
    pid_integrator_limit_deg, pid_max_rate_deg_s : float
        ``pid`` integrator clamp [deg of dD] and rate-demand limit [deg/s].
    lqr_q_roll, lqr_q_int, lqr_q_state, lqr_r_input : float
        ``lqr`` law weights (see :mod:`p15035_autopilot.lqr`).
    """

    law: str = 'dsmc'
    model: str = 'printed'
    q: float = 0.4
    eps: float = 0.3
    tau_s: float = 0.2
    sliding_poles: tuple = DEFAULT_SLIDING_POLES
    surface: str = 'place'
    reference_poles: tuple = DEFAULT_REFERENCE_POLES
    phi_r: float = 0.5
    de_filter_pole: float = 0.0
    estimator: str = 'kalman'
    process_var_deg2: float = 1e-2
    measurement_var_deg2: float = 4e-2
    disturbance_var_deg2: float = 1e-3
    elevon_limit_deg: float = math.inf
    trim_deg: float = 0.0
    pid_time_constant_s: float = _pid.PID_TIME_CONSTANT_S
    pid_kp: float = _pid.PID_KP
    pid_ki: float = _pid.PID_KI
    pid_kd: float = _pid.PID_KD
    pid_ff: float = _pid.PID_FF
    pid_integrator_limit_deg: float = _pid.PID_INTEGRATOR_LIMIT_DEG
    pid_max_rate_deg_s: float = _pid.PID_MAX_RATE_DEG_S
    lqr_q_roll: float = _lqr.LQR_Q_ROLL
    lqr_q_int: float = _lqr.LQR_Q_INTEGRAL
    lqr_q_state: float = _lqr.LQR_Q_STATE
    lqr_r_input: float = _lqr.LQR_R_INPUT

    def with_changes(self, **changes) -> 'AutopilotConfig':
        """Return a copy with some fields changed (not yet validated)."""
        return replace(self, **changes)


def design_surface(config: AutopilotConfig, model: LateralModel) -> np.ndarray:
    """Switching vector of the configured surface design."""
    if config.surface == 'place':
        return place_surface(model.A, model.b, config.sliding_poles)
    if config.surface == 'lq':
        return lq_surface(model.A, model.b)
    raise SurfaceDesignError(f"unknown surface design {config.surface!r}; choose 'place' or 'lq'")


def _dsmc(config: AutopilotConfig, model: LateralModel):
    reaching = GaoReachingLaw(config.q, config.eps, config.tau_s)
    return DSMC(model.A, model.b, model.C, design_surface(config, model), reaching)


def _dsmc_de(config: AutopilotConfig, model: LateralModel):
    reaching = GaoReachingLaw(config.q, config.eps, config.tau_s)
    return DisturbanceEstimatingDSMC(model.A, model.b, model.C, design_surface(config, model),
                                     reaching, filter_pole=config.de_filter_pole)


def _mrsmc(config: AutopilotConfig, model: LateralModel):
    reference = design_reference_model(model.A, model.b, model.C, config.reference_poles)
    return MRSMC(model.A, model.b, design_surface(config, model), reference, config.phi_r)


def _pid_law(config: AutopilotConfig, model: LateralModel):
    return _pid.PIDRoll(model.A, model.b, model.C, config.tau_s,
                        time_constant_s=config.pid_time_constant_s, kp=config.pid_kp,
                        ki=config.pid_ki, kd=config.pid_kd, ff=config.pid_ff,
                        integrator_limit_deg=config.pid_integrator_limit_deg,
                        max_rate_deg_s=config.pid_max_rate_deg_s)


def _lqr_law(config: AutopilotConfig, model: LateralModel):
    return _lqr.LQRIntegral(model.A, model.b, model.C, config.tau_s, q_roll=config.lqr_q_roll,
                            q_int=config.lqr_q_int, q_state=config.lqr_q_state,
                            r_input=config.lqr_r_input)


LAWS: dict[str, Callable[[AutopilotConfig, LateralModel], object]] = {
    'dsmc': _dsmc,
    'mrsmc': _mrsmc,
    'dsmc-de': _dsmc_de,
    'pid': _pid_law,
    'lqr': _lqr_law,
}
"""Law factories by name; each returns an object with reset/command/applied/sigma."""


def build_law(config: AutopilotConfig, model: LateralModel):
    """Build the configured law on the design model (raises ValueError with the reason)."""
    try:
        factory = LAWS[config.law]
    except KeyError:
        raise ValueError(f'unknown law {config.law!r}; choose one of {sorted(LAWS)}') from None
    return factory(config, model)


class StepResult:
    """What one controller step produced (immutable).

    Attributes
    ----------
    command : ElevonCommand
        Mixed, limited elevons; ``command.dD_deg`` is the applied dD [deg].
    sigma : float
        Sliding variable of the law (roll error [deg] for pid and lqr).
    x_hat : ndarray, shape (n,)
        State estimate the law used.
    reference_outputs : ndarray, shape (2,)
        Reference [phi, psi] [deg] of the law (C x_ss(r), or C w for mrsmc).

    The two arrays are made from the step's floats when first read: building small
    arrays costs more than the whole step, and most callers read only the command.
    """

    __slots__ = ('_command', '_sigma', '_x_hat', '_reference_outputs')

    def __init__(self, command: ElevonCommand, sigma: float, x_hat, reference_outputs):
        self._command = command
        self._sigma = sigma
        self._x_hat = x_hat
        self._reference_outputs = reference_outputs

    @property
    def command(self) -> ElevonCommand:
        return self._command

    @property
    def sigma(self) -> float:
        return self._sigma

    @property
    def x_hat(self) -> np.ndarray:
        v = self._x_hat
        if not isinstance(v, np.ndarray):
            v = self._x_hat = np.array(v, dtype=float)
        return v

    @property
    def reference_outputs(self) -> np.ndarray:
        v = self._reference_outputs
        if not isinstance(v, np.ndarray):
            v = self._reference_outputs = np.array(v, dtype=float)
        return v

    def __repr__(self) -> str:
        return (f'StepResult(command={self._command!r}, sigma={self._sigma!r}, '
                f'x_hat={self.x_hat!r}, reference_outputs={self.reference_outputs!r})')


class LateralAutopilot:
    """Estimator, law and mixer of one lateral controller.

    Construction validates the whole configuration: an invalid one raises
    ValueError naming the condition that failed, before anything is replaced.
    """

    def __init__(self, config: AutopilotConfig):
        if config.estimator not in ESTIMATORS:
            raise ValueError(f'unknown estimator {config.estimator!r}; '
                             f'choose one of {list(ESTIMATORS)}')
        self.config = config
        self.model = get_model(config.model)
        if not math.isclose(config.tau_s, self.model.tau_s):
            raise ValueError(f'tau_s = {config.tau_s} must equal the model sample period '
                             f'{self.model.tau_s} s')
        self.law = build_law(config, self.model)
        self.estimator = make_estimator(
            config.estimator, self.model, process_var_deg2=config.process_var_deg2,
            measurement_var_deg2=config.measurement_var_deg2,
            disturbance_var_deg2=config.disturbance_var_deg2)
        self.mixer = ElevonMixer(config.elevon_limit_deg, config.trim_deg)

    def reset(self) -> None:
        """Forget estimator and law history (after a failsafe, say)."""
        self.estimator.reset()
        self.law.reset()

    def step(self, y_deg: np.ndarray, roll_ref_deg: float = 0.0, *,
             x_true: np.ndarray | None = None) -> StepResult:
        """One sample: measured [phi, psi] [deg] and roll reference [deg] in, elevons out.

        The applied (post-limit) dD is fed back to the estimator and the law. Everything
        runs on floats (see :meth:`~p15035_autopilot.estimators.SteadyStateKalman.
        update_floats`); test/test_fastpath.py checks it against the formulas in numpy.
        """
        estimator, law = self.estimator, self.law
        x_hat = estimator.update_floats(y_deg, x_true=x_true)
        demanded = float(law.command(x_hat, roll_ref_deg))
        if not math.isfinite(demanded):
            raise FloatingPointError('law produced a non-finite command')
        command = self.mixer.mix(demanded)
        applied = command.dD_deg
        law.applied(x_hat, applied)
        estimator.predict(applied)
        return StepResult(command, float(law.sigma), x_hat, law.reference_outputs)
