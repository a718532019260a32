"""Per-run random draws of a study, made in blocks of runs as array operations.

A study's run i draws from streams keyed by the study seed, the block ``i // BLOCK_RUNS``
and the purpose, ``numpy.random.default_rng((seed, purpose, block))``, and takes column
``i % BLOCK_RUNS`` of each block's arrays. Every array keeps the runs on its last axis,
and the time-major sequences (noise, gusts, jitter) put time first, so a shorter run reads
a prefix of a longer one. Run i's numbers therefore depend only on (seed, i): not on how
many runs a study has, how it is cut into chunks, or which worker draws them, and one
run alone is replayed by drawing its block (128 runs cost about as much as one).

Purposes: :data:`UNIFORM` (the scenario's ``{uniform: [low, high]}`` fields, in a fixed
order, as ``low + (high - low) * U[0, 1)``), :data:`NOISE` (output noise on phi and psi,
standard normals (steps, 2, runs)), :data:`GUSTS` (Dryden white noise (steps + 1, 4,
runs)) and :data:`LAGS` (measurement jitter, U[-1, 1) (steps, runs)).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np

BLOCK_RUNS = 128
"""Runs drawn together (a multiple of the SIMD width, so blocks round alike)."""
UNIFORM, NOISE, GUSTS, LAGS = 1, 2, 3, 4


def block_rng(seed: int, purpose: int, block: int) -> np.random.Generator:
    """Return the generator of one block and purpose."""
    return np.random.default_rng((int(seed), int(purpose), int(block)))


def gather(draw: Callable[[int], np.ndarray], start: int, runs: int) -> np.ndarray:
    """Return runs ``start`` .. ``start + runs - 1`` of the block arrays (last axis)."""
    if runs < 1 or start < 0:
        raise ValueError(f'runs >= 1 and start >= 0 failed ({runs}, {start})')
    first, last = start // BLOCK_RUNS, (start + runs - 1) // BLOCK_RUNS
    parts = [draw(b) for b in range(first, last + 1)]
    whole = parts[0] if len(parts) == 1 else np.concatenate(parts, axis=-1)
    lo = start - first * BLOCK_RUNS
    return whole[..., lo:lo + runs]


def scaled_noise(seed: int, start: int, runs: int, steps: int,
                 scale: np.ndarray) -> np.ndarray:
    """Return ``scale`` times the output-noise normals of runs ``start`` .. (steps, 2, runs).

    The numbers of :func:`noise`, gathered as :func:`gather` would and multiplied by
    ``scale`` (runs,): each block is drawn into one reused buffer and written scaled into
    its columns of the result, one pass over the memory instead of a concatenation, a
    slice copy and a product.
    """
    if runs < 1 or start < 0:
        raise ValueError(f'runs >= 1 and start >= 0 failed ({runs}, {start})')
    out = np.empty((steps, 2, runs))
    buf = np.empty((steps, 2, BLOCK_RUNS))
    for b in range(start // BLOCK_RUNS, (start + runs - 1) // BLOCK_RUNS + 1):
        block_rng(seed, NOISE, b).standard_normal(out=buf)
        lo, hi = max(start, b * BLOCK_RUNS), min(start + runs, (b + 1) * BLOCK_RUNS)
        first = b * BLOCK_RUNS
        np.multiply(buf[..., lo - first:hi - first], scale[lo - start:hi - start],
                    out=out[..., lo - start:hi - start])
    return out


def uniform(seed: int, block: int, count: int) -> np.ndarray:
    """Return the U[0, 1) draws (count, BLOCK_RUNS) of one block."""
    return block_rng(seed, UNIFORM, block).random((count, BLOCK_RUNS))


def noise(seed: int, block: int, steps: int) -> np.ndarray:
    """Return the standard normals (steps, 2, BLOCK_RUNS) of one block (output noise)."""
    return block_rng(seed, NOISE, block).standard_normal((steps, 2, BLOCK_RUNS))


def jitter(seed: int, block: int, steps: int) -> np.ndarray:
    """Return the U[-1, 1) draws (steps, BLOCK_RUNS) of one block (measurement jitter)."""
    return block_rng(seed, LAGS, block).uniform(-1.0, 1.0, (steps, BLOCK_RUNS))


@lru_cache(maxsize=64)
def gusts(level: str, seed: int, block: int, steps: int, tau_s: float
          ) -> tuple[np.ndarray, np.ndarray]:
    """Draw one block's matched and unmatched Dryden gust sequences, (steps, runs) each.

    The filters of :func:`p15035_autopilot.model.turbulence.filters`, started in their
    stationary distribution, driven by the block's white noise; cached, since every law
    and channel of a chunk asks for the same block.
    """
    from scipy.linalg import solve_discrete_lyapunov

    from .turbulence import filters
    w = block_rng(seed, GUSTS, block).standard_normal((steps + 1, 4, BLOCK_RUNS))
    out = []
    for (Phi, L, c), rows in zip(filters(level, tau_s), (slice(0, 2), slice(2, 4))):
        P = solve_discrete_lyapunov(Phi, L @ L.T)
        x = np.linalg.cholesky(P + 1e-300 * np.eye(2)) @ w[0, rows]
        y = np.empty((steps, BLOCK_RUNS))
        for k in range(steps):
            y[k] = c @ x
            x = Phi @ x + L @ w[k + 1, rows]
        y.setflags(write=False)
        out.append(y)
    return out[0], out[1]
