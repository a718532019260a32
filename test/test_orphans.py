"""No orphan outlives its runner; a second run beside an orphan is refused (issue 18.3).

Each runner (the main job, mavlink_demo, flight_demo) is started as a child of this
test and killed with SIGKILL once its nodes run; 3 s later no process it started may be
alive (the children's parent-death SIGTERM, ``PR_SET_PDEATHSIG``, stops them with exit
0). This test process is their subreaper (conftest), so the scan sees them even after
their parent died. The count of repetitions is ``P15035_KILL_REPEATS`` (default 3; the
issue's 20 by hand: ``P15035_KILL_REPEATS=20``). Domains 92-95.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
from support import reaper

pytestmark = [pytest.mark.ros, pytest.mark.slow]
pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from p15035_autopilot.runners.processes import ros_environment  # noqa: E402, I100

REPEATS = int(os.environ.get('P15035_KILL_REPEATS', '3'))
SIGINT_REPEATS = int(os.environ.get('P15035_SIGINT_REPEATS', '5'))
GONE_WITHIN_S = 3.0
UP_TIMEOUT_S = 90.0


def _runner(kind: str, out: Path, domain_id: int) -> list[str]:
    py = [sys.executable, '-m']
    if kind == 'closed_loop':
        # 20000 lockstep steps: 25 s or more, so a stop at most seconds in is mid-run; the
        # runner's offline reference run of 100000 took 2.9 s of CPU per repetition.
        return py + ['p15035_autopilot.cli.closed_loop', '--out', str(out), '--steps',
                     '20000', '--domain-id', str(domain_id), '--timeout', '300']
    if kind == 'mavlink_demo':
        return py + ['p15035_autopilot.cli.mavlink_demo', '--out', str(out),
                     '--duration-s', '300']
    from p15035_autopilot.flight.aircraft import find_aircraft
    from p15035_autopilot.flight.fly import write_prior
    model = write_prior(find_aircraft('x8'), out.parent / f'prior-{out.name}.yaml')
    return py + ['p15035_autopilot.cli.flight_demo', '--model', str(model), '--out', str(out),
                 '--steps', '100000', '--domain-id', str(domain_id), '--timeout', '300']


NODES_UP = {'closed_loop': 4, 'mavlink_demo': 2, 'flight_demo': 3}
"""Children each runner has running mid-run."""


def _live(pids) -> list[str]:
    alive = reaper.descendants()
    return [f'{pid} {reaper.command_line(pid)}' for pid in pids
            if pid in alive and not alive[pid]]


def kill_runner_mid_run(kind: str, tmp_path: Path, domain_id: int,
                        sigint_all: bool = False) -> tuple[float, list]:
    """Start ``kind``, SIGKILL it mid-run; (seconds until its children were gone, left).

    ``sigint_all``: SIGINT to the runner and every node at once instead (a terminal's
    Ctrl-C to the process group), and the runner itself must be gone too.
    """
    assert reaper.become_subreaper()
    tmp_path.mkdir(parents=True, exist_ok=True)
    out = tmp_path / kind
    log = (tmp_path / f'{kind}.log').open('wb')
    runner = subprocess.Popen(_runner(kind, out, domain_id), stdout=log,
                              stderr=subprocess.STDOUT, env=ros_environment(domain_id))
    try:
        deadline = time.monotonic() + UP_TIMEOUT_S
        while len([p for p, z in reaper.descendants(runner.pid).items() if not z]) < \
                NODES_UP[kind]:
            assert runner.poll() is None, (tmp_path / f'{kind}.log').read_text()[-2000:]
            assert time.monotonic() < deadline, (
                f'{kind}: nodes not up within {UP_TIMEOUT_S:g} s (load '
                f'{os.getloadavg()[0]:.1f}); running: '
                + '; '.join(reaper.command_line(p)[:120] for p in reaper.descendants(runner.pid))
                + '; log: ' + (tmp_path / f'{kind}.log').read_text()[-2000:])
            time.sleep(0.05)
        if sigint_all:  # mid-run: the lockstep has started (the nodes are stepping)
            started = out / 'plant_sim.log'
            while not (started.exists() and 'start received' in started.read_text()):
                assert runner.poll() is None, (tmp_path / f'{kind}.log').read_text()[-2000:]
                assert time.monotonic() < deadline, f'{kind}: no lockstep start'
                time.sleep(0.05)
            time.sleep(0.5)
        else:
            time.sleep(2.0)  # mid-run: the nodes are up (stepping, or still starting)
        children = list(reaper.descendants(runner.pid))
        if sigint_all:
            for pid in [runner.pid, *children]:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGINT)
            t_signal = time.monotonic()
            try:
                runner.wait(GONE_WITHIN_S)
            except subprocess.TimeoutExpired:
                return time.monotonic() - t_signal, [f'{runner.pid} the runner itself']
            said = (tmp_path / f'{kind}.log').read_text()
            assert 'stopped by SIGINT' in said, said[-2000:]  # a real stop, not the run's end
        else:
            runner.kill()
            runner.wait()
        t0 = time.monotonic()
        while _live(children) and time.monotonic() - t0 < GONE_WITHIN_S:
            reaper.reap_zombies()
            time.sleep(0.05)
        reaper.reap_zombies()
        return time.monotonic() - t0, _live(children)
    finally:
        if runner.poll() is None:
            runner.kill()
            runner.wait()
        log.close()


@pytest.mark.parametrize('kind, domain_id', [('closed_loop', 92), ('mavlink_demo', 93),
                                             ('flight_demo', 94)])
def test_kill_9_of_a_runner_leaves_no_child(tmp_path, kind, domain_id):
    times = []
    for i in range(REPEATS):
        seconds, left = kill_runner_mid_run(kind, tmp_path / str(i), domain_id)
        assert left == [], f'repetition {i}: left running {GONE_WITHIN_S} s after kill -9: {left}'
        times.append(seconds)
    print(f'{kind}: {REPEATS} x kill -9, children gone after at most {max(times):.2f} s '
          f'(load {os.getloadavg()[0]:.1f})')


def test_a_second_main_job_beside_an_orphaned_plant_sim_is_refused(tmp_path):
    from p15035_autopilot.runners.processes import Child, executable, ros_arguments
    from p15035_autopilot.params.tables import config_dir
    domain_id = 95
    env = ros_environment(domain_id)
    # A plant_sim started by hand (no runner, no parent-death signal): free-running.
    orphan = Child([executable('plant_sim'), *ros_arguments(
        {'use_sim_time': False}, config_dir() / 'closed_loop.yaml')], name='orphan',
        env=dict(env, P15035_PARENT_PID=''))
    try:
        result = subprocess.run(
            [sys.executable, '-m', 'p15035_autopilot.cli.closed_loop', '--out',
             str(tmp_path / 'run'), '--steps', '50', '--domain-id', str(domain_id),
             '--timeout', '60'], capture_output=True, text=True, timeout=120, env=env)
    finally:
        assert orphan.stop() == 0
    err = result.stderr.strip().splitlines()
    assert result.returncode == 1, result.stdout + result.stderr
    assert 'Traceback' not in result.stderr
    assert len(err) == 1 and 'refused: another process publishes on ROS_DOMAIN_ID 95' in err[0]
    assert '/imu has 2 publishers' in err[0] or '/clock has 2 publishers' in err[0]


def test_simultaneous_sigint_of_the_main_job_leaves_nothing(tmp_path):
    """The issue's 1-in-70 teardown hang: SIGINT to all at once, ``P15035_SIGINT_REPEATS``."""
    worst, t0 = 0.0, time.monotonic()
    for i in range(SIGINT_REPEATS):
        try:
            seconds, left = kill_runner_mid_run('closed_loop', tmp_path / str(i), 92,
                                                sigint_all=True)
        except AssertionError as exc:
            raise AssertionError(f'repetition {i}: {exc}') from None
        assert left == [], f'repetition {i}: left running {GONE_WITHIN_S} s after SIGINT: {left}'
        worst = max(worst, seconds)
        if i % 10 == 9:
            print(f'{i + 1} stops, worst {worst:.2f} s, {time.monotonic() - t0:.0f} s so far '
                  f'(load {os.getloadavg()[0]:.1f})', flush=True)
    print(f'closed_loop: {SIGINT_REPEATS} x simultaneous SIGINT, gone after at most '
          f'{worst:.2f} s (load {os.getloadavg()[0]:.1f})')
