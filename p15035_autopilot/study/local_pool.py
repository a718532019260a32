"""Units of work on local worker processes, results yielded in submission order.

A study's chunks are independent and each one's result is fixed by its arguments (see
:func:`p15035_autopilot.study.montecarlo.simulate_chunk`), so computing them in worker
processes changes the wall time only, never a byte of the output. The workers are forked
(nothing to import again), ignore SIGINT (the parent stops them: a Ctrl-C reaches the
whole process group) and get SIGKILL from the kernel when the parent dies, so none
outlives it. At most ``in_flight`` units are submitted ahead of the one being waited for:
the memory of the parent stays that of a few results.
"""

from __future__ import annotations

from collections import deque
import os
import signal
from typing import Callable, Iterable, Iterator

PR_SET_PDEATHSIG = 1


def available_cpus() -> int:
    """Return the CPUs this process may run on (its affinity mask; 1 if unknown)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _init_worker(parent: int) -> None:
    """Make a worker ignore SIGINT and die with its parent (Linux prctl; else best effort)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL),
                                                0, 0, 0)
    except (OSError, AttributeError, ValueError):
        pass
    if os.getppid() != parent:          # the parent died before the signal was armed
        os._exit(0)


def ordered_map(fn: Callable, args: Iterable[tuple], jobs: int,
                in_flight: int | None = None) -> Iterator:
    """Yield ``fn(*a)`` for every ``a`` of ``args``, in order, computed by ``jobs`` processes.

    Parameters
    ----------
    fn : callable
        A picklable (module-level) function.
    args : iterable of tuple
        Its arguments, one tuple per unit of work.
    jobs : int
        Worker processes (>= 1).
    in_flight : int, optional
        Units submitted and not yet yielded (default ``2 * jobs``).

    Raises
    ------
    concurrent.futures.process.BrokenProcessPool
        A worker died (killed, out of memory); the other units are cancelled.
    Exception
        A unit's own error, as raised in the worker.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if jobs < 1:
        raise ValueError(f'jobs >= 1 failed (jobs = {jobs})')
    limit = max(1, in_flight or 2 * jobs)
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context('fork'),
                               initializer=_init_worker, initargs=(os.getpid(),))
    pending: deque = deque()
    todo = iter(args)
    try:
        for a in todo:
            pending.append(pool.submit(fn, *a))
            if len(pending) >= limit:
                break
        while pending:
            result = pending.popleft().result()
            nxt = next(todo, None)
            if nxt is not None:
                pending.append(pool.submit(fn, *nxt))
            yield result
    finally:
        # Normal end, an error, an interrupt or the consumer closing the generator: no
        # worker is left (those running a unit finish it, then exit).
        pool.shutdown(wait=True, cancel_futures=True)


_OBJECTIVE = None
"""The objective of an :class:`ObjectivePool` worker (set by its initializer)."""


def _init_objective(parent: int, objective) -> None:
    global _OBJECTIVE
    _init_worker(parent)
    _OBJECTIVE = objective


def _evaluate(x):
    return _OBJECTIVE(x)


class ObjectivePool:
    """An objective evaluated point by point on local worker processes (scipy's ``workers``).

    The objective reaches each worker once, when it is forked, and keeps what it builds
    there (a tuner's training plants); a task sends one point and gets back one value, in
    order. Use as a context manager: leaving it ends every worker.
    """

    def __init__(self, objective, jobs: int):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        if jobs < 1:
            raise ValueError(f'jobs >= 1 failed (jobs = {jobs})')
        self.objective = objective
        self.pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context('fork'),
                                        initializer=_init_objective,
                                        initargs=(os.getpid(), objective))

    def __call__(self, func, points) -> list:
        """Map ``func`` over ``points``: on the workers when it wraps this objective.

        scipy hands its own wrapper of the objective (``func.f``); anything else is
        mapped here, in this process.
        """
        if getattr(func, 'f', None) is not self.objective or getattr(func, 'args', ()):
            return list(map(func, points))
        return list(self.pool.map(_evaluate, points))

    def __enter__(self) -> 'ObjectivePool':
        return self

    def __exit__(self, *exc) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)
