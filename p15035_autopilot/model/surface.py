"""Sliding-surface design (paper Section 3.1) for a single-input pair (A, b).

The system is put in regular form by an orthogonal transformation T with
T b = [0, ..., 0, beta]; the reduced dynamics x1(k+1) = A11 x1 + A12 x2 are given
the chosen sliding poles by x2 = -K x1 (eq. 14-15), and the surface is
s = c^T x with c^T = [K, 1] T, scaled so that c^T b = 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .declare import Declared, param


class SurfaceDesignError(ValueError):
    """A sliding surface cannot be designed or is not admissible."""


def controllability_matrix(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """[b, A b, ..., A^(n-1) b] for a single-input pair."""
    cols = [np.asarray(b, dtype=float).reshape(-1)]
    for _ in range(A.shape[0] - 1):
        cols.append(A @ cols[-1])
    return np.column_stack(cols)


def check_controllable(A: np.ndarray, b: np.ndarray) -> None:
    """Raise SurfaceDesignError unless (A, b) is controllable."""
    n = A.shape[0]
    rank = np.linalg.matrix_rank(controllability_matrix(A, b), tol=1e-9)
    if rank < n:
        raise SurfaceDesignError(f'(A, b) is not controllable: controllability rank {rank} < {n}')


def check_poles(poles, n_expected: int, *, what: str = 'sliding') -> np.ndarray:
    """Validate a pole set: count, conjugate pairs, strictly inside the unit circle."""
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    if p.size != n_expected:
        raise SurfaceDesignError(f'{what} poles: need {n_expected}, got {p.size}')
    if not np.all(np.isfinite(p)):
        raise SurfaceDesignError(f'{what} poles must be finite')
    if np.any(np.abs(p) >= 1.0):
        raise SurfaceDesignError(
            f'{what} poles must lie inside the unit circle (|z| < 1), got {p}')
    if not np.allclose(np.sort_complex(p), np.sort_complex(p.conj())):
        raise SurfaceDesignError(f'{what} poles must be real or in complex-conjugate pairs')
    return p


def regular_form(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Orthogonal T with T b = [0, ..., 0, beta]; returns (T, T A T^T, beta)."""
    b = np.asarray(b, dtype=float).reshape(-1)
    n = b.size
    # Complete b/|b| to an orthonormal basis with b last: QR of [b, I].
    Q, _ = np.linalg.qr(np.column_stack([b, np.eye(n)]))
    T = np.roll(Q[:, :n], -1, axis=1).T
    beta = float(T[-1] @ b)
    return T, T @ A @ T.T, beta


def _ackermann(A: np.ndarray, B: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Gain K placing eig(A - B K) at ``poles`` (single input).

    scipy.signal.place_poles refuses a pole repeated more than rank(B) times, and
    sliding poles are often repeated (0.5, 0.5, 0.5), so Ackermann's formula is used.
    """
    n = A.shape[0]
    coeffs = np.real(np.poly(poles))
    phi_A = sum(c * np.linalg.matrix_power(A, n - i) for i, c in enumerate(coeffs))
    ctrb = controllability_matrix(A, B)
    return np.linalg.solve(ctrb.T, np.eye(n)[-1]) @ phi_A


def place_surface(A: np.ndarray, b: np.ndarray, poles) -> np.ndarray:
    """Switching vector c (c^T b = 1) whose ideal sliding mode has the given poles.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix of the design model.
    b : ndarray, shape (n,)
        Input vector of the design model.
    poles : sequence of n-1 complex
        Eigenvalues of A11 - A12 K (eq. 15); strictly inside the unit circle.

    Returns
    -------
    c : ndarray, shape (n,)
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1)
    check_controllable(A, b)
    n = A.shape[0]
    p = check_poles(poles, n - 1)
    T, Abar, beta = regular_form(A, b)
    A11, A12 = Abar[:-1, :-1], Abar[:-1, -1]
    if n == 1:
        raise SurfaceDesignError('a first-order system has no sliding dynamics to place')
    K = _ackermann(A11, A12, p)
    c = np.concatenate([K, [1.0]]) @ T
    return c / (c @ b)


def lq_surface(A: np.ndarray, b: np.ndarray, Q: np.ndarray | None = None,
               *, r: float = 1.0) -> np.ndarray:
    """LQ-optimal switching vector (c^T b = 1).

    Minimises sum x^T Q x over the sliding mode: in regular form x2 is the
    "control" of x1(k+1) = A11 x1 + A12 x2, and x2 = -K x1 is its discrete LQ gain
    (scipy.linalg.solve_discrete_are, with the cross weight Q12 and R = Q22 + r).
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1)
    check_controllable(A, b)
    n = A.shape[0]
    Q = np.eye(n) if Q is None else np.asarray(Q, dtype=float)
    if Q.shape != (n, n) or not np.allclose(Q, Q.T) or np.min(np.linalg.eigvalsh(Q)) < 0:
        raise SurfaceDesignError('Q must be a symmetric positive semi-definite n x n matrix')
    if not r > 0:
        raise SurfaceDesignError('r must be > 0')
    T, Abar, _ = regular_form(A, b)
    Qb = T @ Q @ T.T
    A11, A12 = Abar[:-1, :-1], Abar[:-1, -1:]
    Q11, Q12, Q22 = Qb[:-1, :-1], Qb[:-1, -1:], Qb[-1:, -1:] + r
    from scipy.linalg import solve_discrete_are   # 0.2 s to import: only when designed
    P = solve_discrete_are(A11, A12, Q11, Q22, s=Q12)
    K = np.linalg.solve(Q22 + A12.T @ P @ A12, A12.T @ P @ A11 + Q12.T).reshape(-1)
    c = np.concatenate([K, [1.0]]) @ T
    return c / (c @ b)


def sliding_poles(A: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Poles of the ideal sliding mode of surface c (eq. 12 without the zero at s)."""
    c = np.asarray(c, dtype=float)
    cb = float(c @ b)
    if abs(cb) < 1e-12:
        raise SurfaceDesignError('c^T b = 0: the surface cannot be reached by the input')
    Aeq = (np.eye(A.shape[0]) - np.outer(b, c) / cb) @ A
    eig = np.linalg.eigvals(Aeq)
    # Aeq has one eigenvalue at 0 (the direction of s); drop the one closest to 0.
    return np.delete(eig, np.argmin(np.abs(eig)))


def check_surface(A: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
    """Refuse a switching vector with c^T b = 0 or an unstable sliding mode."""
    poles = sliding_poles(A, b, c)
    if np.any(np.abs(poles) >= 1.0):
        raise SurfaceDesignError(f'sliding mode of this surface is unstable: poles {poles}')


SURFACES = ('place', 'lq')
"""Surface designs a configuration can name."""


def design_surface(kind: str, A: np.ndarray, b: np.ndarray, sliding_poles) -> np.ndarray:
    """Switching vector of a surface design: ``place`` (pole placement) or ``lq``."""
    if kind == 'place':
        return place_surface(A, b, sliding_poles)
    if kind == 'lq':
        return lq_surface(A, b)
    raise SurfaceDesignError(f'unknown surface design {kind!r}; choose one of {list(SURFACES)}')


@dataclass(frozen=True)
class SurfaceParams(Declared):
    """The sliding surface every sliding-mode law designs (its poles and method)."""

    sliding_poles: tuple = param(
        (0.5, 0.5, 0.5), low=-1.0, high=1.0, low_open=True, high_open=True, tune=(0.2, 0.95),
        was=('poles',),
        why='poles of the ideal sliding mode (n - 1 of them), inside the unit circle')
    surface: str = param('place', choices=SURFACES,
                         why='sliding-surface design: pole placement or LQ-optimal')
