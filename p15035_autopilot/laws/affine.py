"""Affine rows: the linear part of a law or estimator, derived once and evaluated fast.

Every law and estimator writes its linear part the way the paper writes it (numpy, on
vectors). :meth:`AffineRows.derive` turns such a function into a matrix by evaluating it
on the unit vectors of its inputs (and checks on random points that it is affine), so the
matrix is a consequence of the readable formulas, never a second copy of them. The
controller step (:class:`~p15035_autopilot.control.autopilot.LateralAutopilot`) and the batch
simulator both multiply the fused rows with the stacked inputs (one sample's floats, or
the states of all runs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

AFFINE_RTOL = 1e-9
"""Relative tolerance of the affinity check in :meth:`AffineRows.derive`, above rounding."""

ROUNDING_SCALES = (3.0, 5.0, 7.0)
"""Scalings k of the test point whose f(k z) / k measure the function's rounding floor."""

ROUNDING_FACTOR = 16.0
"""Margin of the affinity check over the measured rounding floor."""

ROUNDING_RTOL_MAX = 1e-6
"""Largest rounding floor, relative to the outputs' size, a derivable function may have."""


@dataclass(frozen=True, eq=False)
class AffineRows:
    """out = matrix @ [input blocks, stacked]; no constant term.

    Parameters
    ----------
    names : tuple of str
        One name per output row.
    inputs : tuple of (str, int or None)
        Input blocks (name, size), in the order they are stacked; size None is one float
        (passed to the function as a float, not as a 1-vector).
    matrix : ndarray, shape (len(names), sum of sizes)
    """

    names: tuple
    inputs: tuple
    matrix: np.ndarray

    def __post_init__(self) -> None:
        width = sum(_size(size) for _, size in self.inputs)
        if self.matrix.shape != (len(self.names), width):
            raise ValueError(f'matrix shape {self.matrix.shape} does not match '
                             f'{len(self.names)} rows x {width} inputs')
        self.matrix.setflags(write=False)

    @property
    def width(self) -> int:
        """Total size of the stacked input."""
        return self.matrix.shape[1]

    def index(self, name: str) -> int:
        """Row of the output called ``name``."""
        return self.names.index(name)

    def block(self, name: str) -> np.ndarray:
        """Columns acting on the input block ``name`` (a read-only view)."""
        start = 0
        for block, size in self.inputs:
            if block == name:
                return self.matrix[:, start:start + _size(size)]
            start += _size(size)
        raise KeyError(name)

    def take(self, start: int, stop: int) -> 'AffineRows':
        """Return the rows start..stop-1 alone."""
        return AffineRows(self.names[start:stop], self.inputs, self.matrix[start:stop].copy())

    @classmethod
    def derive(cls, function: Callable, inputs: Sequence[tuple[str, int]],
               names: Sequence[str], *, seed: int = 15035) -> 'AffineRows':
        """Derive the rows of a linear ``function(*blocks) -> sequence of outputs``.

        Each output may be a scalar or a vector (flattened in order). Raises ValueError
        if the function is not linear in its inputs: a constant term, f(k z) / k unequal
        to f(z) at a random point z beyond ROUNDING_RTOL_MAX of its size (k in
        ROUNDING_SCALES), or matrix @ z differing from f(z) by more than AFFINE_RTOL of
        its size plus ROUNDING_FACTOR times that rounding floor.

        The floor is the function's own rounding at z: for a linear function the
        scaled evaluations are equal in exact arithmetic and differ in floating point by
        what its intermediates lose. A law on a model with a near-cancelling pole and
        zero at z = 1 (the 100 Hz X8: x_ss = (I - A)^-1 b u_ss of size 6e8 per degree,
        C x_ss of size 1) loses 1e-9 of its outputs' size that way, which a fixed
        tolerance of 1e-9 judged non-linear; a non-linearity (a product, abs, sgn) moves
        f by a share of its size that the floor cannot hide.
        """
        inputs = tuple((str(n), None if s is None else int(s)) for n, s in inputs)
        sizes = [s for _, s in inputs]
        width = sum(map(_size, sizes))

        def call(z: np.ndarray) -> np.ndarray:
            blocks, start = [], 0
            for size in sizes:
                if size is None:
                    blocks.append(float(z[start]))
                else:
                    blocks.append(z[start:start + size].copy())
                start += _size(size)
            out = function(*blocks)
            return np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)).ravel()
                                   for v in out])

        zero = call(np.zeros(width))
        if np.any(zero != 0.0):
            raise ValueError(f'not linear: outputs at zero input are {zero.tolist()}')
        eye = np.eye(width)
        matrix = np.column_stack([call(eye[j]) for j in range(width)]) if width else (
            np.zeros((zero.size, 0)))
        if matrix.shape[0] != len(names):
            raise ValueError(f'{matrix.shape[0]} outputs but {len(names)} names')
        z = np.random.default_rng(seed).normal(size=width)
        got, want = matrix @ z, call(z)
        scale = max(1.0, float(np.max(np.abs(want), initial=0.0)))
        floor = np.zeros_like(want)
        for k in ROUNDING_SCALES:
            floor = np.maximum(floor, np.abs(call(k * z) / k - want))
        worst = float(np.max(floor, initial=0.0)) / scale
        if not worst <= ROUNDING_RTOL_MAX:
            raise ValueError(f'not linear: f(k z) / k differs from the function at a test '
                             f'point z by {worst:.3g} of its size (rounding explains at '
                             f'most {ROUNDING_RTOL_MAX:g})')
        miss = np.abs(got - want)
        if np.any(miss > AFFINE_RTOL * scale + ROUNDING_FACTOR * floor):
            raise ValueError(f'not linear: matrix @ z differs from the function at a test '
                             f'point by {float(np.max(miss)) / scale:.3g} of its size '
                             f'(rounding floor {worst:.3g})')
        return cls(tuple(names), inputs, matrix)


def _size(size: int | None) -> int:
    return 1 if size is None else size
