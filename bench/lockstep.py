"""(d) Lockstep closed-loop steps per second over DDS.

    .venv/bin/python bench/lockstep.py [--steps N]

plant_sim (``lockstep: true``, drives /clock) and the controller (``use_sim_time``,
``trigger: imu``) run as separate processes in domain 92, loopback only; this script only
listens to ``imu`` (the sample k is stamped k*tau) and times the wall clock between the
first and the last sample. Each step is /clock -> imu -> controller -> elevons -> plant
advance, all over DDS. ``--repeats`` runs (fresh processes each); the table gives the
median and the range. Target: >= 1000 steps/s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from common import update_results, verdict
from ros_common import ros_env, Spinner, start_node, stop_node, wait_for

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
    spin = Spinner(node)
    try:
        wait_for(lambda: (steps - 1) in arrivals, 60.0 + steps / 50.0, spin)
    finally:
        spin.close()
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
    p.add_argument('--repeats', type=int, default=3)
    args = p.parse_args()
    runs = []
    load = os.getloadavg()[0]
    for _ in range(args.repeats):
        n, wall_s, timeouts = measure(args.steps)
        runs.append((n, wall_s, n / wall_s, timeouts))
        load = max(load, os.getloadavg()[0])
        print(f'{n} lockstep steps in {wall_s:.2f} s: {n / wall_s:.0f} steps/s; timeout '
              f'warnings: {timeouts}', flush=True)
    n = runs[0][0]
    wall = statistics.median(r[1] for r in runs)
    rates = [r[2] for r in runs]
    rate = statistics.median(rates)
    timeouts = sum(r[3] for r in runs)
    print(f'median {rate:.0f} steps/s (target >= {TARGET:g}: {verdict(rate >= TARGET)}); load '
          f'average (1 min) up to {load:.2f}')
    body = ['plant_sim (lockstep, drives /clock) + controller (use_sim_time, trigger imu) as '
            "two processes over Fast DDS on loopback (shared memory), both on rclpy's events "
            'executor; wall time between the first and the last Imu sample seen by an '
            f'observer; `python bench/lockstep.py --steps {args.steps}`. Median of '
            f'{args.repeats} runs, fresh processes each (range in brackets); lockstep '
            f'timeouts in all runs: {timeouts}; load average up to {load:.2f} (the machine '
            'is shared).', '',
            '| steps | wall time [s] | steps/s | target | verdict |',
            '| --- | --- | --- | --- | --- |',
            f'| {n} | {wall:.2f} | {rate:.0f} ({min(rates):.0f}-{max(rates):.0f}) | '
            f'>= {TARGET:g} | {verdict(rate >= TARGET)} |']
    update_results('(d) Lockstep closed loop over DDS', '\n'.join(body))


if __name__ == '__main__':
    main()
