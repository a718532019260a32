"""Child processes of the runners, the benchmarks and the tests (standard library only).

One child = one :class:`Child`: started with its own log file (stdout and stderr),
waited on with :func:`wait_for`, stopped with SIGINT, then SIGTERM, then SIGKILL,
always reaped, and its exit code reported. The log stays on disk (the parent keeps
no handle open), so a failure message can read :meth:`Child.output` before or after
the child was stopped. :class:`Children` stops several at once (all get SIGINT
first, so that they shut down in parallel).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time
from typing import Callable, Iterable, Mapping, Sequence

from ..system.stop import PARENT_ENV

BIN = Path(sys.executable).parent
"""This Python's bin: where ``pip install -e .`` puts the node executables."""

LOG_DIR: Path | None = None
"""Directory of the log files of children started without one (None: the temp directory)."""

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)
"""The order in which :meth:`Child.stop` asks a child to end."""


def ros_environment(domain_id: int, base: Mapping[str, str] | None = None,
                    **extra: str) -> dict[str, str]:
    """Environment of an isolated loopback-only ROS 2 graph.

    Parameters
    ----------
    domain_id : int
        ROS_DOMAIN_ID, 0..232 (the project uses 1..101).
    base : mapping, optional
        Environment to start from (default: this process's).
    **extra : str
        Further variables, e.g. ``MAVLINK20='1'``.
    """
    if not 0 <= int(domain_id) <= 232:
        raise ValueError(f'0 <= domain_id <= 232 failed (domain_id = {domain_id})')
    env = dict(os.environ if base is None else base)
    env.update(ROS_DOMAIN_ID=str(int(domain_id)), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               RMW_IMPLEMENTATION=env.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp'),
               PYTHONUNBUFFERED='1', **extra)
    env.pop('ROS_STATIC_PEERS', None)
    return env


def executable_candidates(name: str) -> list[Path]:
    """Where the node executable ``name`` may be, in the order :func:`executable` looks.

    1. ``lib/p15035_autopilot/`` of the package prefix in the ament index (a sourced
       colcon workspace or ROS install: ``AMENT_PREFIX_PATH``);
    2. ``lib/p15035_autopilot/`` of the install prefix this package was imported from
       (``install/p15035_autopilot/lib/python3.X/site-packages/p15035_autopilot`` ->
       ``install/p15035_autopilot``), so a colcon install works without sourcing too;
    3. the ``bin`` directory of this Python (``pip install -e .`` in a venv).
    """
    package = 'p15035_autopilot'
    found = []
    try:
        from ament_index_python.packages import get_package_prefix
        found.append(Path(get_package_prefix(package)) / 'lib' / package / name)
    except (ImportError, KeyError, LookupError, OSError, ValueError):
        pass
    module_dir = Path(__file__).resolve().parents[1]  # .../site-packages/p15035_autopilot
    if module_dir.parent.name == 'site-packages' and len(module_dir.parents) > 3:
        found.append(module_dir.parents[3] / 'lib' / package / name)
    found.append(BIN / name)
    return found


def executable(name: str) -> str:
    """Return the installed node executable ``name`` (FileNotFoundError naming where it looked)."""
    candidates = executable_candidates(name)
    for path in candidates:
        if path.is_file() and os.access(path, os.X_OK):
            return str(path)
    raise FileNotFoundError(f'executable {name!r} not found in {[str(p) for p in candidates]}: '
                            'run `make setup` (pip install -e .) or source a colcon install')


def _ros_value(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(repr(float(v)) for v in value) + ']'
    return str(value)


def ros_arguments(params: Mapping[str, object] | None = None,
                  params_file: str | Path | None = None) -> list[str]:
    """``--ros-args [--params-file F] -p name:=value ...`` (bools lower case, lists of floats)."""
    args = ['--ros-args']
    if params_file is not None:
        args += ['--params-file', str(params_file)]
    for key, value in (params or {}).items():
        args += ['-p', f'{key}:={_ros_value(value)}']
    return args


class Child:
    """One child process with its own log file.

    Parameters
    ----------
    args : sequence of str
        Command line.
    name : str, optional
        Name in messages and in the default log file name (default: the program).
    log : path, optional
        Log file (stdout and stderr, truncated); default a new file in :data:`LOG_DIR`.
    env : mapping, optional
        Environment of the child (default: this process's).
    cwd : path, optional
        Working directory of the child.
    new_session : bool
        Start the child in its own session, so that a terminal's Ctrl-C reaches only the
        parent, which then stops its children in order.
    """

    def __init__(self, args: Sequence[str], name: str = '', log: str | Path | None = None,
                 env: Mapping[str, str] | None = None, cwd: str | Path | None = None,
                 new_session: bool = True) -> None:
        self.args = [str(a) for a in args]
        self.name = name or Path(self.args[2] if self.args[:2] == [sys.executable, '-m']
                                 else self.args[0]).name
        if log is None:
            fd, log = tempfile.mkstemp(prefix=f'p15035_{self.name}_', suffix='.log',
                                       dir=LOG_DIR)
            os.close(fd)
        self.log = Path(log)
        self.stopped_by: str | None = None
        """Signal that ended the child in :meth:`stop` ('SIGINT', ...), None if it had exited."""
        # The child arms a parent-death SIGTERM on this pid as it installs its stop flag
        # (system/stop.py): a runner killed with SIGKILL leaves no orphan. The kernel
        # sends it when the *thread* that started the child ends: start children from
        # a thread that lives as long as the run (the runners' main thread).
        env = dict(os.environ if env is None else env)
        env[PARENT_ENV] = str(os.getpid())
        with self.log.open('wb') as f:  # the child holds its own copy of the descriptor
            self.proc = subprocess.Popen(self.args, env=env,
                                         cwd=cwd, stdin=subprocess.DEVNULL, stdout=f,
                                         stderr=subprocess.STDOUT,
                                         start_new_session=new_session)

    @property
    def pid(self) -> int:
        """Process id of the child."""
        return self.proc.pid

    @property
    def returncode(self) -> int | None:
        """Exit code once reaped (negative: the signal that ended it), else None."""
        return self.proc.poll()

    def alive(self) -> bool:
        """Tell whether the child is still running."""
        return self.proc.poll() is None

    def output(self) -> str:
        """Everything the child wrote so far (read from its log file)."""
        try:
            return self.log.read_text(errors='replace')
        except FileNotFoundError:
            return f'<log {self.log} removed>'

    def describe(self) -> str:
        """One line for failure messages: name, pid, state and log path."""
        code = self.proc.poll()
        state = 'running' if code is None else f'exit code {code}'
        return f'{self.name} (pid {self.pid}, {state}, log {self.log})'

    def signal(self, sig: int) -> None:
        """Send ``sig`` to the child if it is still running (SIGCONT first, if stopped)."""
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                if sig != signal.SIGKILL:
                    os.kill(self.proc.pid, signal.SIGCONT)
                self.proc.send_signal(sig)

    def wait(self, timeout_s: float | None = None) -> int | None:
        """Wait up to ``timeout_s`` [s] for the child to end; its exit code or None."""
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, timeout_s: float = 10.0, term_timeout_s: float = 5.0) -> int:
        """SIGINT, wait ``timeout_s``; SIGTERM, wait ``term_timeout_s``; SIGKILL; reap.

        Returns
        -------
        int
            The exit code (negative when a signal ended the child, e.g. -9 after SIGKILL).
        """
        for sig, wait_s in zip(STOP_SIGNALS, (timeout_s, term_timeout_s, None)):
            if self.proc.poll() is not None:
                break
            self.signal(sig)
            self.stopped_by = signal.Signals(sig).name
            self.wait(wait_s)
        return self.proc.wait()

    def __enter__(self) -> 'Child':
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


class Children:
    """Several named children, stopped together (SIGINT to all first)."""

    def __init__(self) -> None:
        self.children: dict[str, Child] = {}

    def start(self, name: str, args: Sequence[str], log_dir: str | Path | None = None,
              **kwargs) -> Child:
        """Start ``args`` as child ``name``, logging to ``log_dir/name.log`` if given."""
        if name in self.children:
            raise ValueError(f'child {name!r} already started')
        log = Path(log_dir) / f'{name}.log' if log_dir is not None else None
        child = Child(args, name=name, log=log, **kwargs)
        self.children[name] = child
        return child

    def __getitem__(self, name: str) -> Child:
        return self.children[name]

    def __iter__(self):
        return iter(self.children.values())

    @property
    def logs(self) -> dict[str, Path]:
        """Log file of every child."""
        return {n: c.log for n, c in self.children.items()}

    def alive(self) -> list[str]:
        """Names of the children still running."""
        return [n for n, c in self.children.items() if c.alive()]

    def dead(self) -> list[str]:
        """Names of the children that have ended."""
        return [n for n, c in self.children.items() if not c.alive()]

    def stop(self, timeout_s: float = 10.0, term_timeout_s: float = 5.0) -> dict[str, int]:
        """Stop every child (each signal to all of them, then one shared wait); exit codes."""
        for sig, wait_s in zip(STOP_SIGNALS, (timeout_s, term_timeout_s, None)):
            running = [c for c in self.children.values() if c.alive()]
            if not running:
                break
            for c in running:
                c.signal(sig)
                c.stopped_by = signal.Signals(sig).name
            deadline = None if wait_s is None else time.monotonic() + wait_s
            for c in running:
                c.wait(None if deadline is None else max(0.0, deadline - time.monotonic()))
        return {n: c.proc.wait() for n, c in self.children.items()}

    def failure(self) -> str:
        """Lines naming every child, its state and the tail of its log (for messages)."""
        return '\n'.join(f'{c.describe()}:\n{tail(c.output())}' for c in self)

    def __enter__(self) -> 'Children':
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def tail(text: str, lines: int = 20) -> str:
    """Return the last ``lines`` lines of ``text``."""
    return '\n'.join(text.splitlines()[-lines:])


def wait_for(condition: Callable[[], object], timeout_s: float,
             poll: Callable[[], object] | None = None, period_s: float = 0.02,
             watch: Iterable[Child] = ()) -> bool:
    """Wait until ``condition()`` is truthy; False on timeout or when a watched child ends.

    Parameters
    ----------
    condition : callable
        Checked after every ``poll()`` (or sleep of ``period_s`` [s]).
    timeout_s : float
        Give up after this many seconds [s].
    poll : callable, optional
        Called between checks instead of sleeping, e.g. one executor spin.
    period_s : float
        Sleep between checks when there is no ``poll`` [s].
    watch : iterable of Child
        Children that must stay alive: if one ends, stop waiting (False).
    """
    watch = list(watch)
    deadline = time.monotonic() + timeout_s
    while True:
        if condition():
            return True
        if time.monotonic() > deadline or any(not c.alive() for c in watch):
            return bool(condition())
        if poll is not None:
            poll()
        else:
            time.sleep(period_s)
