"""A live controller refuses an unqualified model file unless told otherwise (issue 18.2).

``p15035 identify --force`` on a log whose roll is buried in noise (held-out roll VAF
about 20 %, below the 80 % gate) writes a model file that says so; a running controller
(timer trigger, 5 Hz, fed by the probe's Imu) refuses it over its SetParameters service
with a reason naming the figure and ``allow_unqualified_model``, answered within 1 s,
and flies it once ``allow_unqualified_model`` is set; at start-up the same file is one
line and exit 1. Commands flow throughout. Domain 99.
"""

from __future__ import annotations

from pathlib import Path
import subprocess
import time

import numpy as np
import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]
rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from msg_adapters import ros as adapters  # noqa: E402, I100
from p15035_autopilot.cli.main import main  # noqa: E402
from p15035_autopilot.runners.processes import executable, ros_arguments  # noqa: E402
from rcl_interfaces.srv import SetParameters  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from support.flight_logs import paper_form_log  # noqa: E402
from support.ros import NodeProcess, Probe, ros_env  # noqa: E402
import yaml  # noqa: E402

DOMAIN = 99
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
ANSWER_WITHIN_S = 1.0


def _forced_model(tmp_path: Path) -> Path:
    """Return an identify --force model of a roll buried in noise: unqualified, designable."""
    t, phi, psi, u, _, _ = paper_form_log()
    noisy = phi + 2.0 * np.std(phi) * np.random.default_rng(2).standard_normal(len(t))
    log = tmp_path / 'noisy.csv'
    log.write_text('k,t,phi,psi,dD\n' + '\n'.join(
        ','.join([str(k)] + [repr(float(v)) for v in row])
        for k, row in enumerate(zip(t, noisy, psi, u))) + '\n')
    out = tmp_path / 'model.yaml'
    assert main(['identify', '--log', str(log), '--out', str(out)]) == 2  # refused
    assert not out.exists()
    assert main(['identify', '--log', str(log), '--out', str(out), '--force']) == 0
    q = yaml.safe_load(out.read_text())['report']['qualification']
    assert q['qualified'] is False and 'warning' in q
    return out


def test_an_unqualified_model_at_start_up_is_one_line_and_exit_1(tmp_path):
    model = _forced_model(tmp_path)
    result = subprocess.run(
        [executable('controller'), *ros_arguments({'autostart': True, 'model': str(model)})],
        capture_output=True, text=True, timeout=120, env=ros_env(DOMAIN))
    err = result.stderr.strip().splitlines()
    assert result.returncode == 1, result.stderr
    assert 'Traceback' not in result.stderr
    assert len(err) == 1 and 'allow_unqualified_model' in err[0], err
    assert 'held-out roll VAF' in err[0], err


def test_a_live_controller_refuses_it_unless_allowed(cleanup, tmp_path, capsys):
    model = _forced_model(tmp_path)
    capsys.readouterr()
    probe = Probe(DOMAIN)
    cleanup.append(probe)
    node = probe.node
    imu = node.create_publisher(Imu, 'imu', RELIABLE)
    commands: list[float] = []
    node.create_subscription(JointState, 'elevons', lambda m: commands.append(
        adapters.stamp_to_ns(m.header.stamp) * 1e-9), RELIABLE)
    node.create_timer(0.05, lambda: imu.publish(adapters.attitude_to_imu(
        2.0, 0.0, node.get_clock().now().nanoseconds)))
    ctl = NodeProcess('controller', DOMAIN, {'trigger': 'timer'})
    cleanup.append(ctl)
    client = node.create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=30.0)
    probe.wait_until(lambda: len(commands) > 10, 30, 'commands')

    def request(name, value):
        """Set one parameter, sending again while the controller answers 'designing'."""
        for _ in range(50):
            t0 = time.monotonic()
            future = client.call_async(SetParameters.Request(
                parameters=[Parameter(name, value=value).to_parameter_msg()]))
            probe.wait_until(future.done, 10, f'answer to {name}')
            took = time.monotonic() - t0
            assert took < ANSWER_WITHIN_S, (name, took)
            result = future.result().results[0]
            if not result.reason.startswith('designing:'):
                return result
            probe.spin_for(0.2)
        raise AssertionError(f'{name}: still designing after 50 requests')

    n_before = len(commands)
    refused = request('model', str(model))
    assert not refused.successful
    assert 'allow_unqualified_model' in refused.reason, refused.reason
    assert 'held-out roll VAF' in refused.reason, refused.reason
    assert request('allow_unqualified_model', True).successful
    accepted = request('model', str(model))
    assert accepted.successful, accepted.reason
    probe.spin_for(1.5)
    flown = commands[n_before:]
    gaps = np.diff(flown)
    assert len(flown) >= 5 and gaps.max() < 1.0, gaps.max()  # commands kept flowing
    assert ctl.alive() and ctl.sigint() == 0
