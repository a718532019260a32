"""Controller restart to first command: where the time goes (issue 9, part 5).

    .venv/bin/python bench/restart_latency.py [--repeats N]

This script is the plant: it publishes sensor_msgs/Imu (roll 5 deg) at 50 Hz on
reliable QoS in domain 93 (loopback only) and listens to ``elevons``. A controller
(``trigger: imu``) is started, killed with SIGKILL once it commands, and started
again, ``--repeats`` times. For each start it prints, from the Popen call: the
node in the graph (imports and node made), our Imu writer matched by the new
reader (discovery), and the first command computed from a state (dD != 0). A
separate ``python -c`` run splits the first part into the imports and the node's
making (the law's design). Target: first command < 2 s after the start.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import argparse
import os
import signal
import statistics
import subprocess
import sys
import time

from common import add_results_option, update_results, verdict
from ros_common import ros_env, run_main, Spinner, start_node, wait_for

TARGET_S = 2.0
DOMAIN = 93
SPLIT = """
import time
t0 = time.perf_counter()
import rclpy
from p15035_autopilot.nodes import controller
t1 = time.perf_counter()
rclpy.init()
node = controller.Controller()
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def split_start_up(env: dict) -> tuple[float, float]:
    """Return (imports, node made) [s] of the controller in a fresh interpreter."""
    out = subprocess.run([sys.executable, '-c', SPLIT], env=env, capture_output=True,
                         text=True, timeout=120, check=True)
    imports_s, make_s = (float(v) for v in out.stdout.split()[-2:])
    return imports_s, make_s


def measure(repeats: int) -> list[tuple[float, float, float]]:
    """Per start: (in graph, imu matched, first command) [s] after Popen."""
    env = ros_env(DOMAIN)
    os.environ.update(ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'],
                      ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu, JointState

    from msg_adapters import ros as adapters

    rclpy.init()
    node = rclpy.create_node('bench_restart_plant')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    commands: list[float] = []

    def on_elevons(msg: JointState) -> None:
        left, right = adapters.joint_state_to_elevons(msg)
        if left - right != 0.0:
            commands.append(time.monotonic())

    pub = node.create_publisher(Imu, 'imu', qos)
    node.create_subscription(JointState, 'elevons', on_elevons, qos)
    node.create_timer(0.02, lambda: pub.publish(adapters.attitude_to_imu(
        5.0, 0.0, time.time_ns())))
    spin = Spinner(node)
    rows = []
    try:
        for _ in range(repeats + 1):  # the first start warms the page cache
            commands.clear()
            t0 = time.monotonic()
            proc = start_node('controller', {'trigger': 'imu', 'imu_qos': 'reliable'}, env)
            try:
                wait_for(lambda: 'controller' in node.get_node_names(), 60.0, spin)
                t_graph = time.monotonic() - t0
                wait_for(lambda: pub.get_subscription_count() >= 1, 60.0, spin)
                t_matched = time.monotonic() - t0
                wait_for(lambda: bool(commands), 60.0, spin)
                t_first = (commands[0] - t0) if commands else float('nan')
                proc.signal(signal.SIGKILL)  # as in the issue: kill -9, then restart
            finally:
                proc.stop()
            wait_for(lambda: pub.get_subscription_count() == 0, 30.0, spin)
            rows.append((t_graph, t_matched, t_first))
            print(f'start: in graph {t_graph:.2f} s, imu matched {t_matched:.2f} s, first '
                  f'command {t_first:.2f} s', flush=True)
    finally:
        spin.close()
        node.destroy_node()
        rclpy.shutdown()
    return rows[1:]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--repeats', type=int, default=5)
    args = p.parse_args()
    load = os.getloadavg()[0]
    imports_s, make_s = split_start_up(ros_env(DOMAIN))
    print(f'fresh interpreter: imports {imports_s:.2f} s, Controller() {make_s:.2f} s')
    rows = measure(args.repeats)
    load = max(load, os.getloadavg()[0])
    med = [statistics.median(r[i] for r in rows) for i in range(3)]
    worst = max(r[2] for r in rows)
    ok = worst < TARGET_S
    print(f'median: in graph {med[0]:.2f} s, matched {med[1]:.2f} s, first command '
          f'{med[2]:.2f} s (worst {worst:.2f} s; target < {TARGET_S:g} s: {verdict(ok)}); '
          f'load average up to {load:.2f}')
    body = ['Controller started (`trigger: imu`), killed with SIGKILL once it commands, '
            'started again; the plant (this script) publishes Imu at 50 Hz. Times from the '
            f'Popen call; median of {len(rows)} restarts; `python bench/restart_latency.py`. '
            f'A fresh interpreter spends {imports_s:.2f} s importing (rclpy, numpy, '
            f'scipy.linalg; scipy.signal is no longer imported at start) and {make_s:.2f} s '
            f'making the node (parameters, law design). Load average up to {load:.2f}.', '',
            '| in graph [s] | imu matched [s] | first command [s] | worst [s] | target | '
            'verdict |', '| --- | --- | --- | --- | --- | --- |',
            f'| {med[0]:.2f} | {med[1]:.2f} | {med[2]:.2f} | {worst:.2f} | < {TARGET_S:g} s | '
            f'{verdict(ok)} |']
    update_results('(f) Controller restart to first command', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    sys.exit(run_main(main))
