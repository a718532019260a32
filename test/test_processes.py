"""Test the one process runner (p15035_autopilot.runners.processes) with small Python children."""

import signal
import sys

from p15035_autopilot.runners.processes import (Child, Children, ros_arguments, ros_environment,
                                                wait_for)
import pytest

# A child that installs the given dispositions, says so, then waits for signals.
CHILD = """
import signal, sys, time
for name in sys.argv[1:]:
    sig, action = name.split('=')
    handler = {'ignore': signal.SIG_IGN,
               'exit0': lambda *_: sys.exit(0),
               'exit3': lambda *_: sys.exit(3)}[action]
    signal.signal(getattr(signal, sig), handler)
print('ready', flush=True)
print('to stderr', file=sys.stderr, flush=True)
while True:
    time.sleep(0.01)
"""


def start(tmp_path, *dispositions, name='child'):
    child = Child([sys.executable, '-c', CHILD, *dispositions], name=name,
                  log=tmp_path / f'{name}.log')
    assert wait_for(lambda: 'to stderr' in child.output(), 20.0, watch=[child]), child.output()
    return child


def test_sigint_ends_a_well_behaved_child_with_its_exit_code(tmp_path):
    child = start(tmp_path, 'SIGINT=exit0')
    assert child.stop(timeout_s=20.0) == 0
    assert child.stopped_by == 'SIGINT' and not child.alive()
    # The log (stdout and stderr) is still readable after the stop.
    assert child.output().splitlines() == ['ready', 'to stderr']


def test_sigterm_follows_when_sigint_is_ignored(tmp_path):
    child = start(tmp_path, 'SIGINT=ignore', 'SIGTERM=exit3')
    assert child.stop(timeout_s=0.3, term_timeout_s=20.0) == 3
    assert child.stopped_by == 'SIGTERM'


def test_sigkill_ends_a_child_that_ignores_sigint_and_sigterm(tmp_path):
    child = start(tmp_path, 'SIGINT=ignore', 'SIGTERM=ignore')
    assert child.stop(timeout_s=0.2, term_timeout_s=0.2) == -signal.SIGKILL
    assert child.stopped_by == 'SIGKILL' and child.returncode == -signal.SIGKILL


def test_a_child_that_already_exited_is_reaped_and_not_signalled(tmp_path):
    child = Child([sys.executable, '-c', 'import sys; print("bye"); sys.exit(5)'],
                  log=tmp_path / 'x.log')
    assert child.wait(20.0) == 5
    assert child.stop() == 5 and child.stopped_by is None
    assert child.output() == 'bye\n'


def test_wait_for_stops_waiting_when_a_watched_child_ends(tmp_path):
    child = Child([sys.executable, '-c', 'pass'], log=tmp_path / 'x.log')
    assert not wait_for(lambda: False, 60.0, watch=[child])  # returns well before 60 s
    assert child.returncode == 0
    calls = []
    assert wait_for(lambda: len(calls) >= 3, 60.0, poll=lambda: calls.append(1))
    assert len(calls) == 3


def test_children_stop_together_and_report_every_exit_code(tmp_path):
    group = Children()
    with group:
        group.children['a'] = start(tmp_path, 'SIGINT=exit0', name='a')
        group.children['b'] = start(tmp_path, 'SIGINT=ignore', 'SIGTERM=exit3', name='b')
        assert group.alive() == ['a', 'b'] and group.dead() == []
        codes = group.stop(timeout_s=0.5, term_timeout_s=20.0)
    assert codes == {'a': 0, 'b': 3}
    assert group['a'].stopped_by == 'SIGINT' and group['b'].stopped_by == 'SIGTERM'
    assert 'b (pid' in group.failure() and 'to stderr' in group.failure()
    with pytest.raises(ValueError, match="child 'a' already started"):
        group.start('a', [sys.executable, '-c', 'pass'])


def test_ros_helpers_format_arguments_and_isolate_the_graph():
    assert ros_arguments({'law': 'pid', 'lockstep': True, 'x0': (1, 0)}, 'p.yaml') == [
        '--ros-args', '--params-file', 'p.yaml', '-p', 'law:=pid', '-p', 'lockstep:=true',
        '-p', 'x0:=[1.0,0.0]']
    env = ros_environment(7, base={'ROS_STATIC_PEERS': 'x', 'PATH': '/bin'})
    assert env['ROS_DOMAIN_ID'] == '7' and env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 'ROS_STATIC_PEERS' not in env and env['PATH'] == '/bin'
    with pytest.raises(ValueError, match='domain_id <= 232'):
        ros_environment(300)
