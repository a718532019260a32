"""The launch files' decisions (launch_rules): conflicts refused, exits judged, law help.

``launch`` and ``launch_ros`` are not wheels on the package index, so the launch files
themselves are not run here; docs/ros.md records the run with them built from source.
"""

import ast
from pathlib import Path

from p15035_autopilot.control.autopilot import LAWS
from p15035_autopilot.runners.launch_rules import (argument_conflict, ESSENTIAL, exit_verdict,
                                                   law_conflict, law_help, truthy)
import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_law_help_lists_every_law_of_the_registry():
    assert len(LAWS) >= 7
    assert all(law in law_help() for law in LAWS)


@pytest.mark.parametrize('args, needle', [
    ({'lockstep': 'true', 'use_sim_time': 'false'}, 'lockstep:=true needs use_sim_time:=true'),
    ({'lockstep': 'false', 'use_sim_time': 'true'}, 'nothing publishes /clock'),
    ({'lockstep': 'true', 'max_steps': 'ten'}, 'max_steps:=ten is not an integer'),
    ({'lockstep': 'true', 'max_steps': '-1'}, 'must be >= 0'),
])
def test_incompatible_arguments_are_refused_in_one_line(args, needle):
    reason = argument_conflict(args)
    assert needle in reason and '\n' not in reason


@pytest.mark.parametrize('args', [
    {}, {'lockstep': 'true'}, {'lockstep': 'false', 'use_sim_time': 'false', 'max_steps': '0'},
    {'lockstep': 'True', 'use_sim_time': '1', 'law': 'pid'},
    {'law': '5'},  # not a string law: the controller names the type
])
def test_compatible_arguments_pass(args):
    assert argument_conflict(args) == ''


def test_an_unknown_law_is_refused_with_the_controller_s_line():
    reason = argument_conflict({'law': 'foo'}, [str(ROOT / 'config' / 'closed_loop.yaml')])
    assert reason == f"controller: law must be one of {', '.join(LAWS)}; got 'foo'"


def test_a_law_the_params_file_sets_for_the_node_after_the_argument_wins(tmp_path):
    # rcl's order: '/**' (the launch argument, as launch_ros writes it) was seen first,
    # the node's own key later: the controller would fly pid, so nothing is refused.
    own = tmp_path / 'own.yaml'
    own.write_text('/**:\n  ros__parameters:\n    eps: 0.1\n'
                   '/controller:\n  ros__parameters:\n    law: pid\n')
    assert argument_conflict({'law': 'foo'}, [str(own)]) == ''
    assert argument_conflict({'law': 'foo', 'namespace': 'wing1'}, [str(own)]) != ''


def test_use_sim_time_follows_lockstep_by_default():
    assert argument_conflict({'lockstep': 'false'}) == ''
    assert truthy('Yes') and truthy('ON') and not truthy('false') and not truthy('')


def test_a_failed_node_fails_the_launch_with_its_reason():
    line = "controller: law = 'foo' refused (allowed: one of dsmc, mrsmc)"
    reason, failed = exit_verdict('controller', 1, line + '\n')
    assert failed and reason == f'controller exited (exit status 1): {line}'
    assert exit_verdict('mavlink_bridge', -9)[0] == 'mavlink_bridge exited (killed by signal 9)'
    assert exit_verdict('plant_sim', 0, finished_ok=True) == ('plant_sim finished', False)
    assert exit_verdict('controller', 0) == ('controller exited (status 0)', False)


def _calls(path: Path) -> dict[str, list[tuple]]:
    """Name of every function called in ``path`` -> the constant arguments of each call."""
    calls: dict[str, list[tuple]] = {}
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            calls.setdefault(node.func.id, []).append(tuple(
                a.value if isinstance(a, ast.Constant) else None for a in node.args))
    return calls


@pytest.mark.parametrize('name', ['closed_loop', 'mavlink_bridge'])
def test_the_launch_files_end_with_every_essential_node_they_start(name):
    calls = _calls(ROOT / 'launch' / f'{name}.launch.py')
    assert 'law_help' in calls
    if name == 'closed_loop':
        assert 'argument_conflict' in calls
    started = {args[0] for args in calls['node'] if args[0] in ESSENTIAL}
    ended = {args[1] for args in calls['end_with']}
    assert started and started == ended, (started, ended)


def test_the_mavlink_launch_checks_the_law_the_same_way(tmp_path):
    assert law_conflict('foo') == f"controller: law must be one of {', '.join(LAWS)}; got 'foo'"
    assert law_conflict('dsmc') == '' and law_conflict('5') == ''
    calls = _calls(ROOT / 'launch' / 'mavlink_bridge.launch.py')
    assert 'law_conflict' in calls
