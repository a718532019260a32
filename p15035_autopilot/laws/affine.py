"""Affine rows: the linear part of a law or estimator, derived once and evaluated fast.

Every law and estimator writes its linear part the way the paper writes it (numpy, on
vectors). :meth:`AffineRows.derive` turns such a function into a matrix by evaluating it
on the unit vectors of its inputs (and checks on random points that it is affine), so the
matrix is a consequence of the readable formulas, never a second copy of them. Two
consumers use the matrix generically:

- :func:`compile_floats` writes it out as straight-line float arithmetic (the 5 Hz
  controller step: numpy calls on 4-vectors cost more than the arithmetic), and
- the batch simulator multiplies it with the stacked states of all runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

AFFINE_RTOL = 1e-9
"""Relative tolerance of the affinity check in :meth:`AffineRows.derive`."""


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
        if the function is not linear in its inputs (a constant term, or a point where
        matrix @ z differs from the function by more than AFFINE_RTOL of its size).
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
        if np.any(np.abs(got - want) > AFFINE_RTOL * scale):
            raise ValueError('not linear: matrix @ z differs from the function at a test point')
        return cls(tuple(names), inputs, matrix)


def _size(size: int | None) -> int:
    return 1 if size is None else size


def _term(coefficient: float, variable: str) -> str:
    if coefficient == 1.0:
        return f' + {variable}'
    if coefficient == -1.0:
        return f' - {variable}'
    sign = ' - ' if coefficient < 0 else ' + '
    return f'{sign}{abs(coefficient)!r} * {variable}'


def _expression(row: np.ndarray, variables: Sequence[str]) -> str:
    """Row @ variables as Python source: zero terms dropped, exact float literals."""
    terms = ''.join(_term(float(a), v) for a, v in zip(row, variables) if a != 0.0)
    if not terms:
        return '0.0'
    return terms[3:] if terms.startswith(' + ') else '-' + terms[3:]


def compile_floats(stages: Sequence[tuple[str, AffineRows, Sequence[str]]],
                   arguments: Sequence, returns: Sequence[str],
                   name: str = 'affine', *, total: str | None = None) -> Callable:
    """Compile chained affine stages into one function of floats.

    Parameters
    ----------
    stages : sequence of (prefix, rows, input variables)
        Each stage defines ``prefix0, prefix1, ...`` = rows @ (input variables), where the
        input variables are argument names or outputs of earlier stages.
    arguments : sequence of str or of sequences of str
        Positional arguments of the function: a float, or a tuple of floats unpacked into
        the names given (cheaper than a star-call at every sample).
    returns : sequence of str
        Prefixes of the stages whose outputs are returned, each as a tuple.
    name : str
        Name of the function (in tracebacks).
    total : str, optional
        Prefix of a stage whose outputs' sum is returned last (one float that is finite
        only if all of them are: a cheap overflow check).

    Coefficients are written as exact float literals and zero terms are left out; a row
    that only copies a variable (a selection or a shift) becomes another name for it, so
    it costs nothing. The arithmetic is the matrix product's, term by term.
    """
    params, unpack, names = [], [], []
    for i, a in enumerate(arguments):
        if isinstance(a, str):
            params.append(a)
            names.append(a)
        else:
            params.append(f'_tuple{i}')
            if a:
                unpack.append(f'    {"".join(f"{v}, " for v in a)}= _tuple{i}')
            names.extend(a)
    lines = [f'def {name}({", ".join(params)}):', *unpack]
    sizes = {}
    alias = {a: a for a in names}              # name -> the variable that holds it
    for prefix, rows, variables in stages:
        if len(variables) != rows.width:
            raise ValueError(f'stage {prefix}: {len(variables)} variables for '
                             f'{rows.width} columns')
        outputs = [f'{prefix}{i}' for i in range(rows.matrix.shape[0])]
        if set(alias).intersection(outputs):
            raise ValueError(f'stage {prefix} would redefine '
                             f'{sorted(set(alias) & set(outputs))}')
        held = [alias.get(v, v) for v in variables]     # unknown: must have zero columns
        for out, row in zip(outputs, rows.matrix):
            nonzero = np.flatnonzero(row)
            if nonzero.size == 1 and row[nonzero[0]] == 1.0:
                alias[out] = held[nonzero[0]]
            else:
                alias[out] = out
                lines.append(f'    {out} = {_expression(row, held)}')
        sizes[prefix] = len(outputs)
    outs = []
    for prefix in returns:
        items = [alias[f'{prefix}{i}'] for i in range(sizes[prefix])]
        outs.append('(' + ''.join(f'{v}, ' for v in items) + ')')
    if total is not None:
        outs.append(' + '.join(alias[f'{total}{i}'] for i in range(sizes[total])) or '0.0')
    lines.append('    return ' + ', '.join(outs))
    namespace: dict = {}
    exec(compile('\n'.join(lines), f'<{name}>', 'exec'), namespace)  # noqa: S102
    function = namespace[name]
    function.source = '\n'.join(lines)
    return function
