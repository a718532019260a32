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

import numpy as np

from .surface import _ackermann, check_controllable, check_poles, SurfaceDesignError


class MatchingError(ValueError):
    """The reference model (G, H) violates the matching conditions (21)."""


@dataclass(frozen=True, eq=False)
class ReferenceModel:
    """w(k+1) = G w(k) + H r(k); reference outputs C w [deg]."""

    G: np.ndarray
    H: np.ndarray
    C: np.ndarray

    def step(self, w: np.ndarray, r: float) -> np.ndarray:
        """Next reference state."""
        return self.G @ w + self.H * r

    def dc_gains(self) -> np.ndarray:
        """Steady [phi_ref/r, psi_ref/r]."""
        return self.C @ np.linalg.solve(np.eye(self.G.shape[0]) - self.G, self.H)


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
    dc = float(C[0] @ np.linalg.solve(np.eye(A.shape[0]) - G, b))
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


@dataclass
class MRSMC:
    """State-based model-reference DSMC, control (35).

    The reference state w starts at the first state the law sees after
    :meth:`reset`, so tracking starts with zero error (x0 = w0, as Theorem 1 assumes).

    Parameters
    ----------
    A, b : ndarray
        Design model (the 4-state model (5)).
    S : ndarray
        Switching vector (designed like the DSMC surface).
    reference : ReferenceModel
    phi_r : float
        Linear reaching-law pole, 0 < phi_r < 1.

    Notes
    -----
    With e = x - w, (35) is u = ff_w^T w + ff_r r + k_e^T e with the fixed rows
    ff_w^T = S (G - A) / (S b), ff_r = S H / (S b), k_e^T = (phi_r S - S A) / (S b);
    :meth:`command` evaluates them, sigma = S e, C w and w(k+1) = G w + H r in floats.
    """

    A: np.ndarray
    b: np.ndarray
    S: np.ndarray
    reference: ReferenceModel
    phi_r: float = 0.5

    def __post_init__(self) -> None:
        if not (np.isfinite(self.phi_r) and 0.0 < self.phi_r < 1.0):
            raise ValueError(f'0 < phi_r < 1 failed (phi_r = {self.phi_r})')
        matching_gains(self.A, self.b, self.reference.G, self.reference.H)
        self.Sb = float(self.S @ self.b)
        if abs(self.Sb) < 1e-12:
            raise ValueError('S b = 0: the control law (35) is undefined')
        if self.A.shape != (4, 4):
            raise ValueError(f'the MR-SMC is written for the 4-state model, got A{self.A.shape}')
        rm = self.reference
        self._ff_w = self.S @ (rm.G - self.A) / self.Sb
        self._ff_r = float(self.S @ rm.H) / self.Sb
        self._fb_e = self.S @ self.A / self.Sb
        self._S = tuple(self.S.tolist())
        self._k_w = tuple(self._ff_w.tolist())
        self._k_e = tuple((self.phi_r * self.S / self.Sb - self._fb_e).tolist())
        self._C_rows = tuple(tuple(row) for row in rm.C.tolist())
        self._GH_rows = tuple(tuple(g) + (h,) for g, h in zip(rm.G.tolist(), rm.H.tolist()))
        self.reset()

    def reset(self) -> None:
        """Restart the reference model from the next state seen."""
        self._w: tuple | None = None
        self.sigma = 0.0
        self.reference_outputs = (0.0, 0.0)     # (phi, psi) of C w(k) [deg]

    @property
    def w(self) -> np.ndarray | None:
        """Return the reference state (a copy); assigning restarts the reference model there.

        This is w(k) of the reference model.
        """
        return None if self._w is None else np.array(self._w)

    @w.setter
    def w(self, value) -> None:
        self._w = None if value is None else tuple(map(float, value))

    @property
    def reference_state(self) -> np.ndarray | None:
        """Return the current reference state w(k)."""
        return self.w

    def command(self, x, roll_ref_deg: float = 0.0) -> float:
        """Control (35) at this step for the state (estimate) x (4 floats); advances w."""
        if self._w is None:
            self._w = tuple(map(float, x))
        w0, w1, w2, w3 = self._w
        x0, x1, x2, x3 = x
        r = roll_ref_deg
        e0, e1, e2, e3 = x0 - w0, x1 - w1, x2 - w2, x3 - w3
        s0, s1, s2, s3 = self._S
        self.sigma = s0 * e0 + s1 * e1 + s2 * e2 + s3 * e3
        (p0, p1, p2, p3), (q0, q1, q2, q3) = self._C_rows
        self.reference_outputs = (p0 * w0 + p1 * w1 + p2 * w2 + p3 * w3,
                                  q0 * w0 + q1 * w1 + q2 * w2 + q3 * w3)
        f0, f1, f2, f3 = self._k_w
        k0, k1, k2, k3 = self._k_e
        u = (f0 * w0 + f1 * w1 + f2 * w2 + f3 * w3 + self._ff_r * r
             + k0 * e0 + k1 * e1 + k2 * e2 + k3 * e3)
        # w(k+1) = G w + H r, rows written out.
        ((a0, a1, a2, a3, h0), (b0, b1, b2, b3, h1), (c0, c1, c2, c3, h2),
         (d0, d1, d2, d3, h3)) = self._GH_rows
        self._w = (a0 * w0 + a1 * w1 + a2 * w2 + a3 * w3 + h0 * r,
                   b0 * w0 + b1 * w1 + b2 * w2 + b3 * w3 + h1 * r,
                   c0 * w0 + c1 * w1 + c2 * w2 + c3 * w3 + h2 * r,
                   d0 * w0 + d1 * w1 + d2 * w2 + d3 * w3 + h3 * r)
        return u

    def applied(self, x, u_applied: float) -> None:
        """Nothing to remember: the reference model runs open loop."""
