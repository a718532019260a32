"""(d) Lockstep closed-loop steps per second over DDS.

    .venv/bin/python bench/lockstep.py [--steps N]

plant_sim (``lockstep: true``, drives /clock) and the controller (``use_sim_time``,
``trigger: imu``) run as separate processes in domain 92, loopback only; this script only
listens to ``imu`` (the sample k is stamped k*tau) and times the wall clock between the
first and the last sample. Each step is /clock -> imu -> controller -> elevons -> plant
advance, all over DDS. Target: >= 1000 steps/s.
"""

from __future__ import annotations

import argparse
import os
import time

from common import update_results, verdict
from ros_common import ros_env, start_node, stop_node, wait_for

TARGET = 1000.0
TAU_NS = 200_000_000


def measure(steps: int, domain_id: int = 92) -> tuple[int, float, int]:
    env = ros_env(domain_id)
    os.environ.update(ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'],
                      ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    from msg_adapters import ros as adapters

    rclpy.init()
    node = rclpy.create_node('bench_lockstep_observer')
    arrivals: dict[int, int] = {}

    def on_imu(msg: Imu) -> None:
        arrivals[adapters.stamp_to_ns(msg.header.stamp) // TAU_NS] = time.perf_counter_ns()

    node.create_subscription(Imu, 'imu', on_imu,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    controller = start_node('controller', {'law': 'dsmc', 'trigger': 'imu',
                                           'imu_qos': 'reliable', 'use_sim_time': True}, env)
    plant = start_node('plant_sim', {'lockstep': True, 'max_steps': steps,
                                     'min_imu_subscribers': 2, 'lockstep_timeout_s': 2.0}, env)
    spin = lambda t: rclpy.spin_once(node, timeout_sec=t)  # noqa: E731
    try:
        wait_for(lambda: (steps - 1) in arrivals, 60.0 + steps / 50.0, spin)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        plant_log = stop_node(plant)
        stop_node(controller)
    if len(arrivals) < 10:
        raise RuntimeError(f'lockstep produced {len(arrivals)} samples; plant_sim said:\n'
                           f'{plant_log[-2000:]}')
    k0, k1 = min(arrivals), max(arrivals)
    timeouts = plant_log.count('no command within')
    return k1 - k0, (arrivals[k1] - arrivals[k0]) * 1e-9, timeouts


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--steps', type=int, default=3000)
    args = p.parse_args()
    n, wall_s, timeouts = measure(args.steps)
    rate = n / wall_s
    print(f'{n} lockstep steps in {wall_s:.2f} s: {rate:.0f} steps/s '
          f'(target >= {TARGET:g}: {verdict(rate >= TARGET)}); timeout warnings: {timeouts}')
    body = ['plant_sim (lockstep, drives /clock) + controller (use_sim_time, trigger imu) as '
            'two processes over Fast DDS on loopback; wall time between the first and the '
            f'last Imu sample seen by an observer; `python bench/lockstep.py --steps '
            f'{args.steps}`.', '',
            '| steps | wall time [s] | steps/s | target | verdict |',
            '| --- | --- | --- | --- | --- |',
            f'| {n} | {wall_s:.2f} | {rate:.0f} | >= {TARGET:g} | {verdict(rate >= TARGET)} |']
    update_results('(d) Lockstep closed loop over DDS', '\n'.join(body))


if __name__ == '__main__':
    main()
