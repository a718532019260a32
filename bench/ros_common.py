"""Process helpers of the ROS benchmarks: start nodes in an isolated domain, stop them.

Thin wrappers around :mod:`p15035_autopilot.runners.processes` (the one process runner
of the runners, benchmarks and tests), with the benchmarks' domain range.

Signals: a bench script installs the stop flag first (``if __name__ == '__main__':
install()`` above its imports) and runs ``sys.exit(run_main(main))``; on SIGINT or
SIGTERM :func:`wait_for` raises :class:`Stopped`, the scripts' ``finally`` blocks stop
and reap their nodes, and the script exits 0.
"""

from __future__ import annotations

from pathlib import Path
import sys

from p15035_autopilot.runners import processes
from p15035_autopilot.system.stop import STOP


class Stopped(Exception):
    """SIGINT or SIGTERM arrived: unwind (the nodes are stopped in ``finally``), exit 0."""


def run_main(main) -> int:
    """Call ``main()``; exit status 0, also when stopped by a signal."""
    try:
        main()
    except Stopped:
        print('stopped by a signal: nodes stopped', file=sys.stderr)
    return 0


def ros_env(domain_id: int) -> dict:
    """Environment of the bench processes: own domain, loopback discovery only."""
    if not 90 <= domain_id <= 101:
        raise ValueError('bench ROS_DOMAIN_ID must be in 90..101')
    return processes.ros_environment(domain_id)


def start_node(executable: str, params: dict, env: dict) -> processes.Child:
    """Start ``executable --ros-args -p k:=v ...`` from the venv's bin (raise if missing).

    The controller (a managed node) is started active (``autostart``) unless told.
    """
    if executable == 'controller':
        params = {'autostart': True, **params}
    return processes.Child([processes.executable(executable), *processes.ros_arguments(params)],
                           name=executable, env=env)


def start_floor(kind: str, env: dict, *args: str) -> processes.Child:
    """Start a bare rclpy process of bench/ros_floor.py (``relay``, ``echo-clock``...)."""
    script = Path(__file__).resolve().parent / 'ros_floor.py'
    return processes.Child([sys.executable, str(script), kind, *args], name=f'floor_{kind}',
                           env=env)


def stop_node(proc: processes.Child, timeout_s: float = 10.0) -> str:
    """Stop (SIGINT, SIGTERM, SIGKILL), reap; returns the node's output (its log is removed)."""
    proc.stop(timeout_s)
    out = proc.output()
    proc.log.unlink(missing_ok=True)
    return out


class Spinner:
    """The nodes' executor (rclpy's events executor, see p15035_autopilot.nodes.spin) on a node.

    Call it with a timeout [s] to run at most one callback; ``close()`` before
    destroying the node.
    """

    def __init__(self, node) -> None:
        from p15035_autopilot.nodes.spin import freeze_heap, make_executor
        freeze_heap()  # as the nodes do (run_node): no full collection stalls a callback
        self.node = node
        self.executor = make_executor(node.context)
        self.executor.add_node(node)

    def __call__(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.executor.shutdown()


def wait_for(condition, timeout_s: float, spin) -> bool:
    """Spin until condition() or the deadline (raise Stopped on SIGINT or SIGTERM)."""
    done = processes.wait_for(lambda: condition() or bool(STOP), timeout_s,
                              poll=lambda: spin(0.05))
    if STOP:
        raise Stopped()
    return done
