"""The controller refuses an unknown law before its heavy imports, as the node would.

:mod:`p15035_autopilot.params.preflight` reads the law from ``--ros-args`` the way rcl
resolves it; rclpy itself (a node made with the same arguments) is the reference here.
The executable's refusal is checked for its line, its status and that it imported no
rclpy, numpy or scipy (its speed is bench/launch_refusal.py's).
"""

import os
import signal
import subprocess
import sys
import textwrap

from p15035_autopilot.control.autopilot import LAWS
from p15035_autopilot.params import preflight
from p15035_autopilot.params.tables import check, table
import pytest
from support.ros import ros_env

# The node-side comparisons start rclpy (the module's pure checks ride along).
pytestmark = pytest.mark.ros

DOMAIN = 151


def test_law_names_are_the_registry_in_its_order():
    assert preflight.LAW_NAMES == tuple(LAWS)


def test_refusal_is_the_parameter_table_s_own_line():
    with pytest.raises(ValueError) as err:
        check(table('controller')['law'], 'foo')
    assert preflight.law_refusal(['--ros-args', '-p', 'law:=foo']) == str(err.value)


def _file(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


def _cases(tmp_path):
    node_key = _file(tmp_path, 'node.yaml', """\
        /**/controller:
          ros__parameters:
            law: mrsmc
        """)
    global_foo = _file(tmp_path, 'global.yaml', """\
        /**:
          ros__parameters:
            law: foo
        /controller:
          ros__parameters:
            law: pid
        """)
    later_global = _file(tmp_path, 'later.yaml', """\
        /**:
          ros__parameters:
            law: bar
        """)
    other_ns = _file(tmp_path, 'other.yaml', """\
        /wing2/controller:
          ros__parameters:
            law: foo
        """)
    return {
        'p alone': ['-p', 'law:=foo'],
        'p after a node key': ['--params-file', node_key, '-p', 'law:=foo'],
        'p before a node key': ['-p', 'law:=foo', '--params-file', node_key],
        'node key after a wildcard': ['--params-file', global_foo],
        'wildcard seen again later': ['--params-file', global_foo, '--params-file',
                                      later_global],
        'other namespace': ['-r', '__ns:=/wing1', '--params-file', other_ns],
        'its namespace': ['-r', '__ns:=/wing2', '--params-file', other_ns],
        'renamed node': ['-r', '__node:=pilot', '--params-file', node_key],
        'launch layout': ['--log-level', 'info', '--enclave', '/p/controller', '--ros-args',
                          '-r', '__node:=controller', '-r', '__ns:=/', '--params-file',
                          node_key, '--params-file', later_global],
        'no law': ['-p', 'q_per_s:=0.4'],
    }


def _rclpy_law(argv):
    """Return the law rclpy gives a node named controller made with ``argv`` (or None)."""
    import rclpy
    from rclpy.node import Node
    context = rclpy.Context()
    rclpy.init(args=['x', '--ros-args', *argv], context=context)
    try:
        node = Node('controller', context=context,
                    automatically_declare_parameters_from_overrides=True)
        try:
            return node.get_parameter('law').value if node.has_parameter('law') else None
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_law_is_the_one_rclpy_resolves(tmp_path, monkeypatch):
    for key, value in ros_env(DOMAIN).items():
        monkeypatch.setenv(key, value)
    for name, argv in _cases(tmp_path).items():
        expected = _rclpy_law(argv)
        assert preflight.law_value(['--ros-args', *argv]) == expected, name


@pytest.mark.parametrize('argv', [
    ['--ros-args', '-p', 'law:=dsmc-kf'],            # valid
    ['--ros-args', '-p', 'law:=5'],                  # not a string: the node names the type
    ['--ros-args', '-p', 'q_per_s:=5.0'],            # no law: the default is valid
    ['--ros-args', '-p', 'law:=foo', '--bogus'],     # not read with certainty
    ['--ros-args', '-p', 'law:=foo', '--params-file', '/nonexistent.yaml'],
    ['--ros-args', '-p', 'controller:law:=foo'],     # a node-prefixed rule
    ['-p', 'law:=foo'],                              # not a ROS argument
])
def test_no_refusal_unless_certain(argv):
    assert preflight.law_refusal(argv) == ''


def test_executable_refuses_in_one_line_without_rclpy_numpy_or_scipy():
    res = subprocess.run([sys.executable, '-X', 'importtime', '-m', 'p15035_autopilot.cli.entry',
                          'controller', '--ros-args', '-p', 'law:=foo', '-p', 'autostart:=true'],
                         capture_output=True, text=True, timeout=120,
                         env={**os.environ, **ros_env(DOMAIN)})
    assert res.returncode == 1
    lines = res.stderr.splitlines()
    said = [line for line in lines if not line.startswith('import time:')]
    assert said == [f"controller: law must be one of {', '.join(LAWS)}; got 'foo'"]
    imported = {line.split('|')[-1].strip() for line in lines if line.startswith('import time:')}
    assert not {m for m in imported if m.split('.')[0] in ('rclpy', 'numpy', 'scipy')}


NODE_MAIN = """
import sys
from p15035_autopilot.nodes.controller import main
sys.exit(main(['controller', *sys.argv[1:]]))
"""


@pytest.mark.parametrize('autostart', ['true', 'false'])
def test_the_node_itself_refuses_with_the_same_line(autostart):
    argv = ['--ros-args', '-p', 'law:=foo', '-p', f'autostart:={autostart}']
    node = subprocess.run([sys.executable, '-c', NODE_MAIN, *argv], capture_output=True,
                          text=True, timeout=180, env={**os.environ, **ros_env(DOMAIN)})
    assert node.returncode == 1
    assert node.stderr.strip().splitlines()[-1] == 'controller: ' + preflight.law_refusal(argv)


STARTING = """
import sys, time
from p15035_autopilot.system.stop import install
stop = install(None, starting=True)
if sys.argv[1] == 'started':
    stop.started()
print('ready', flush=True)
deadline = time.monotonic() + 60
while time.monotonic() < deadline and (sys.argv[1] == 'importing' or not stop):
    time.sleep(0.01)  # 'importing' looks at no flag, as an import does not
print('stopped in order' if stop else 'not stopped', flush=True)
"""


@pytest.mark.parametrize('phase', ['importing', 'started'])
def test_signal_while_starting_ends_at_once_after_it_in_order(phase):
    proc = subprocess.Popen([sys.executable, '-c', STARTING, phase], stdout=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == 'ready'
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0
    # Before started(): ended at once, long before the 60 s "import" (no line);
    # after it: the program's own stop path.
    assert out.strip() == ('' if phase == 'importing' else 'stopped in order')
