"""Model-reference sliding-mode control (paper Section IV).

Reference model (20):   w(k+1) = G w(k) + H r(k)
Matching (21):          A - G = b dAG,  H = b dH            (Theorem 1)
Switching function (31): sigma = S (x - w)
Linear reaching law (34): sigma(k+1) = phi_r sigma(k),  0 < phi_r < 1
Control (35):           u = (S b)^-1 (S (G - A) w + S H r) + (S b)^-1 (phi_r sigma - S A e)

With b = e1 a matched G differs from A only in its first row: the reference poles are
free, its zeros are the plant's. The reference model is built here as G = A - b k^T,
k placing the chosen reference poles, and H = b dH with unit DC gain from r to roll.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np

from .law import AffineLaw
from ..model.declare import param
from ..model.plant import steady_state_gain
from ..model.surface import (_ackermann, check_controllable, check_poles, design_surface,
                             SurfaceDesignError, SurfaceParams)


@dataclass(frozen=True)
class MRSMCParams(SurfaceParams):
    """Parameters of MR-SMC: the sliding surface, the reference model and the reaching pole.

    One default reference pole cancels the roll zero at 0.9044, so the roll reference is
    a clean third-order response (time constant about 0.45 s) instead of overshooting.
    """

    reference_poles: tuple = param((0.9044, 0.6, 0.6, 0.6), low=-1.0, high=1.0,
                                   low_open=True, high_open=True, tune=(0.3, 0.9),
                                   why='reference-model poles (n), inside the unit circle')
    phi_r: float = param(0.5, low=0.0, high=1.0, low_open=True, high_open=True,
                         tune=(0.05, 0.95), why='linear reaching-law pole (34)')


class MatchingError(ValueError):
    """The reference model (G, H) violates the matching conditions (21)."""


@dataclass(frozen=True, eq=False)
class ReferenceModel:
    """w(k+1) = G w(k) + H r(k); reference outputs C w [deg]."""

    G: np.ndarray
    H: np.ndarray
    C: np.ndarray

    def dc_gains(self) -> np.ndarray:
        """Steady [phi_ref/r, psi_ref/r]."""
        return self.C @ steady_state_gain(self.G, self.H)


def design_reference_model(A: np.ndarray, b: np.ndarray, C: np.ndarray,
                           poles) -> ReferenceModel:
    """Design the matched reference model with the given poles and unit DC gain r -> roll.

    Parameters
    ----------
    A, b, C : ndarray
        Plant model.
    poles : sequence of n complex
        Reference-model poles, strictly inside the unit circle.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1)
    check_controllable(A, b)
    try:
        p = check_poles(poles, A.shape[0], what='reference')
    except SurfaceDesignError as exc:
        raise MatchingError(str(exc)) from None
    k = _ackermann(A, b, p)
    G = A - np.outer(b, k)
    dc = float(C[0] @ steady_state_gain(G, b))
    if abs(dc) < 1e-12:
        raise MatchingError('reference model has zero DC gain to roll (a zero at z = 1)')
    return ReferenceModel(G, b / dc, np.asarray(C, dtype=float))


def matching_gains(A: np.ndarray, b: np.ndarray, G: np.ndarray,
                   H: np.ndarray, *, tol: float = 1e-9) -> tuple[np.ndarray, float]:
    """(dAG, dH) of Theorem 1, or MatchingError naming the condition that fails."""
    b = np.asarray(b, dtype=float).reshape(-1)
    H = np.asarray(H, dtype=float).reshape(-1)
    proj = b / (b @ b)
    dAG = proj @ (A - G)
    residual = (A - G) - np.outer(b, dAG)
    if np.max(np.abs(residual)) > tol * max(1.0, np.max(np.abs(A))):
        raise MatchingError(f'matching condition A - G = b*dAG fails: residual '
                            f'{np.max(np.abs(residual)):.3g} outside span(b)')
    dH = float(proj @ H)
    if np.max(np.abs(H - b * dH)) > tol * max(1.0, np.max(np.abs(H))):
        raise MatchingError(f'matching condition H = b*dH fails: residual '
                            f'{np.max(np.abs(H - b * dH)):.3g} outside span(b)')
    G_eig = np.abs(np.linalg.eigvals(G))
    if np.any(G_eig >= 1.0):
        raise MatchingError(f'reference model is unstable: |eig(G)| max {G_eig.max():.4g} >= 1')
    return dAG, dH


@dataclass(frozen=True, eq=False)
class MRSMC(AffineLaw):
    """State-based model-reference DSMC, control (35).

    The reference state w is the law's memory; it starts at the first state the law sees
    after a reset, so tracking starts with zero error (x0 = w0, as Theorem 1 assumes), and
    advances open loop, w(k+1) = G w(k) + H r(k).

    Parameters
    ----------
    A, b : ndarray
        Design model.
    S : ndarray
        Switching vector (designed like the DSMC surface).
    reference : ReferenceModel
    phi_r : float
        Linear reaching-law pole, 0 < phi_r < 1.
    """

    name: ClassVar[str] = 'mrsmc'
    Params: ClassVar[type] = MRSMCParams

    A: np.ndarray
    b: np.ndarray
    S: np.ndarray
    reference: ReferenceModel
    phi_r: float = 0.5

    @classmethod
    def from_config(cls, config, model) -> 'MRSMC':
        """Build from an AutopilotConfig (``gains``, an :class:`MRSMCParams`)."""
        p = config.gains
        reference = design_reference_model(model.A, model.b, model.C, p.reference_poles)
        S = design_surface(p.surface, model.A, model.b, p.sliding_poles)
        return cls(model.A, model.b, S, reference, p.phi_r)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.phi_r) and 0.0 < self.phi_r < 1.0):
            raise ValueError(f'0 < phi_r < 1 failed (phi_r = {self.phi_r})')
        matching_gains(self.A, self.b, self.reference.G, self.reference.H)
        if abs(self.Sb) < 1e-12:
            raise ValueError('S b = 0: the control law (35) is undefined')
        self.rows      # derive now: a design that cannot be built fails here

    @property
    def outputs(self) -> tuple:
        """After sigma and the reference outputs: u and w(k+1)."""
        return (('u', None), ('w_next', self.n))

    @property
    def memory(self) -> tuple:
        """Return the memory blocks: the reference state w(k)."""
        return (('w', self.n),)

    @cached_property
    def Sb(self) -> float:
        """S b."""
        return float(self.S @ self.b)

    def linear(self, x, w, r):
        """Return sigma (31), C w, control (35) and the reference model (20), as written."""
        G, H, C = self.reference.G, self.reference.H, self.reference.C
        S, A, Sb = self.S, self.A, self.Sb
        e = x - w
        sigma = S @ e                                                             # (31)
        u = (S @ (G - A) @ w + S @ H * r) / Sb + (self.phi_r * sigma - S @ A @ e) / Sb  # (35)
        phi_ref, psi_ref = C @ w
        return sigma, phi_ref, psi_ref, u, G @ w + H * r                          # (20)

    def start(self, x_hat):
        """w(0) = x_hat(0)."""
        return x_hat

    def control(self, lin, memory, r, ops):
        """(35) is linear: the control is its row."""
        return lin.u, None

    def advance(self, lin, memory, pending, demanded, applied, ops):
        """w(k+1), open loop."""
        return self.block(lin, 'w_next')
