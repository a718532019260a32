"""The signal matrix: every executable, started as ``bash -c 'EXE ... &'``, stops cleanly.

A non-interactive bash starts a background job with SIGINT (and SIGQUIT) ignored;
the program must install its own handlers and exit 0 on SIGINT and on SIGTERM,
within ``STOP_WITHIN_S`` once it is up, and with status 0 also when the signal
arrives during its start-up (imports). The test process is the subreaper of its
descendants (conftest), so it collects the exit status of the orphaned program.
Domains 80-89.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
import shlex
import signal
import subprocess
import sys
import time

import pytest
from support import reaper

pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from support.mavlink import free_udp_port  # noqa: E402, I100
from support.ros import ros_env  # noqa: E402

# ros: starts rclpy nodes or DDS participants; slow: takes more than about 20 s
pytestmark = [pytest.mark.ros, pytest.mark.slow]

BIN = Path(sys.executable).parent
STOP_WITHIN_S = 2.0  # issue 9: exit 0 within 2 s of SIGINT or SIGTERM
UP_TIMEOUT_S = 60.0
SIGINT_IGNORED = 1 << (signal.SIGINT - 1)


def _sig_ignored(pid: int) -> int:
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('SigIgn:'):
            return int(line.split()[1], 16)
    raise AssertionError(f'no SigIgn for {pid}')


def start_in_background(argv: list[str], env: dict, log: Path) -> int:
    """Start ``argv`` as ``bash -c 'argv > log 2>&1 &'``; the background job's pid."""
    assert reaper.become_subreaper()
    script = f'{shlex.join(argv)} > {shlex.quote(str(log))} 2>&1 & echo $!'
    out = subprocess.run(['bash', '-c', script], env=env, capture_output=True, text=True,
                         timeout=10, check=True)
    return int(out.stdout.strip())


def wait_exit(pid: int, timeout_s: float) -> int | None:
    """Exit status of the (re-parented) child ``pid``, None if still running after timeout."""
    end = time.monotonic() + timeout_s
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        if time.monotonic() > end:
            return None
        time.sleep(0.01)


def kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except (ProcessLookupError, ChildProcessError):
        pass


def test_a_background_job_inherits_sigint_ignored(tmp_path):
    """The hostile start the matrix relies on: ``bash -c 'cmd &'`` ignores SIGINT."""
    pid = start_in_background(['sleep', '30'], dict(os.environ), tmp_path / 'sleep.log')
    try:
        assert _sig_ignored(pid) & SIGINT_IGNORED
    finally:
        kill(pid)


def _executables(port: int) -> dict[str, tuple[list[str], str]]:
    """Map each name to (argv, the log text that says it is up)."""
    ros = ['--ros-args', '-p']
    return {
        'controller': ([str(BIN / 'controller'), *ros, 'trigger:=timer'], ''),
        'plant_sim': ([str(BIN / 'plant_sim'), *ros, 'lockstep:=false'], ''),
        'reference': ([str(BIN / 'reference')], ''),
        'mavlink_bridge': ([str(BIN / 'mavlink_bridge'), *ros,
                            f'connection_url:=udpin:127.0.0.1:{port}', '-p',
                            'signing:=disabled'], ''),
        'sim_vehicle': ([str(BIN / 'sim_vehicle'), '--url', f'udpout:127.0.0.1:{port}'],
                        'fixed wing'),
        'px4_bridge': ([str(BIN / 'px4_bridge')], ''),
    }


def _is_up(name: str, up_text: str, log: Path, probe) -> bool:
    if up_text:
        return log.exists() and up_text in log.read_text(errors='replace')
    return name in probe.node.get_node_names()


BACKGROUND = ('controller', 'plant_sim', 'reference', 'mavlink_bridge', 'sim_vehicle',
              'px4_bridge')
PX4_BUILT = importlib.util.find_spec('px4_msgs') is not None


@pytest.mark.parametrize('name', [
    *BACKGROUND[:-1], pytest.param('px4_bridge', marks=pytest.mark.skipif(
        not PX4_BUILT, reason='px4_msgs not built (make interfaces)'))])
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_executable_started_in_background_stops_on_signal(tmp_path, name, sig):
    """Up and running, SIGINT ignored at start: exit 0 within 2 s of the signal."""
    from support.ros import Probe
    domain = 80 + BACKGROUND.index(name)
    argv, up_text = _executables(free_udp_port())[name]
    log = tmp_path / f'{name}.log'
    probe = Probe(domain)
    pid = start_in_background(argv, ros_env(domain), log)
    try:
        probe.wait_until(lambda: _is_up(name, up_text, log, probe), UP_TIMEOUT_S,
                         f'{name} up')
        os.kill(pid, sig)
        code = wait_exit(pid, STOP_WITHIN_S)
        assert code == 0, (code, log.read_text(errors='replace')[-2000:])
    finally:
        kill(pid)
        probe.close()


def _caught(pid: int) -> int:
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('SigCgt:'):
            return int(line.split()[1], 16)
    return 0


STOP_MASK = (1 << (signal.SIGINT - 1)) | (1 << (signal.SIGTERM - 1))


@pytest.mark.parametrize('name', ['controller', 'sim_vehicle'])
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_during_start_up_still_exits_zero(tmp_path, name, sig):
    """A signal as soon as the handlers are in, while rclpy/numpy/scipy still import: exit 0.

    The handlers are the first act of the console script (before the heavy imports);
    only the interpreter's own start-up (tens of ms) comes before them.
    """
    argv, up_text = _executables(free_udp_port())[name]
    log = tmp_path / f'{name}.log'
    pid = start_in_background(argv, ros_env(88), log)
    try:
        end = time.monotonic() + UP_TIMEOUT_S
        while _caught(pid) & STOP_MASK != STOP_MASK:
            assert time.monotonic() < end, 'the handlers were never installed'
            time.sleep(0.001)
        os.kill(pid, sig)
        code = wait_exit(pid, 30.0)
        text = log.read_text(errors='replace')
        assert code == 0, (code, text[-2000:])
        assert 'Traceback' not in text
    finally:
        kill(pid)


RUNNER_NODES = ('plant_sim', 'reference', 'controller', 'recorder')


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_closed_loop_stopped_mid_run_leaves_no_process(tmp_path, sig):
    """The main job in the background, signalled mid-run: exit 0, its nodes reaped, bag done.

    Its four children (the three nodes and the recorder) stop together; the recorder
    finishes the bag (MCAP summary, metadata.yaml) within the same 2 s.
    """
    from mcap.reader import make_reader
    out = tmp_path / 'run'
    argv = [sys.executable, '-m', 'p15035_autopilot.cli.closed_loop', '--steps', '200000',
            '--domain-id', '89', '--out', str(out)]
    log = tmp_path / 'closed_loop.log'
    pid = start_in_background(argv, dict(os.environ), log)
    plant_log = out / 'plant_sim.log'
    try:
        end = time.monotonic() + UP_TIMEOUT_S
        while not (plant_log.exists() and 'start received' in plant_log.read_text()):
            assert time.monotonic() < end and wait_exit(pid, 0) is None, log.read_text()
            time.sleep(0.05)
        nodes = {p: reaper.command_line(p) for p in reaper.descendants(pid)}
        assert sum(any(n in cmd for n in RUNNER_NODES) for cmd in nodes.values()) == 4, nodes
        os.kill(pid, sig)
        code = wait_exit(pid, STOP_WITHIN_S)
        text = log.read_text(errors='replace')
        assert code == 0, (code, text[-2000:])
        assert 'stopped by' in text and 'Traceback' not in text, text[-2000:]
        left = [p for p in nodes if Path(f'/proc/{p}').exists() and not
                reaper.descendants().get(p, False)]
        assert left == [], [nodes[p] for p in left]
        with open(out / 'bag' / 'bag_0.mcap', 'rb') as f:  # finished: summary and index
            summary = make_reader(f).get_summary()
        assert summary is not None and summary.statistics.message_count >= 10
        assert (out / 'bag' / 'metadata.yaml').is_file()
    finally:
        kill(pid)
        reaper.stop_all(grace_s=1.0)
