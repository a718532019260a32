"""(c) ROS closed-loop latency: state message stamp -> command arrival at the plant.

    .venv/bin/python bench/ros_latency.py [--samples-5hz N] [--samples-200hz N]

The real controller node runs as its own process (``trigger: imu``, reliable QoS, DSMC on
the Kalman estimate); this script is the plant: it publishes sensor_msgs/Imu stamped with
the system clock at 5 Hz and at 200 Hz and, for every elevons JointState that arrives
(stamped by the controller with the Imu stamp it was computed from), records arrival time
minus stamp. Domains 90 (5 Hz) and 91 (200 Hz), loopback only. Target: p99 <= 2 ms at 5 Hz.
"""

from __future__ import annotations

import argparse
import os
import time

from common import update_results, verdict
import numpy as np
from ros_common import ros_env, start_node, stop_node, wait_for

TARGET_P99_MS = 2.0
WARMUP = 5


def measure(rate_hz: float, samples: int, domain_id: int) -> np.ndarray:
    env = ros_env(domain_id)
    os.environ.update(ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'],
                      ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu, JointState

    from msg_adapters import ros as adapters

    controller = start_node('controller', {'law': 'dsmc', 'trigger': 'imu',
                                           'imu_qos': 'reliable'}, env)
    rclpy.init()
    node = rclpy.create_node('bench_latency_plant')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    latencies: list[float] = []

    def on_elevons(msg: JointState) -> None:
        now = time.time_ns()
        latencies.append((now - adapters.stamp_to_ns(msg.header.stamp)) * 1e-6)

    pub = node.create_publisher(Imu, 'imu', qos)
    node.create_subscription(JointState, 'elevons', on_elevons, qos)
    spin = lambda t: rclpy.spin_once(node, timeout_sec=t)  # noqa: E731
    try:
        if not wait_for(lambda: pub.get_subscription_count() >= 1
                        and node.count_publishers('elevons') >= 1, 30.0, spin):
            raise RuntimeError('controller did not match imu/elevons within 30 s')

        def tick() -> None:
            pub.publish(adapters.attitude_to_imu(1.0, 0.0, time.time_ns()))

        node.create_timer(1.0 / rate_hz, tick)
        wait_for(lambda: len(latencies) >= samples + WARMUP,
                 (samples + WARMUP) / rate_hz * 3 + 10, spin)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        stop_node(controller)
    if len(latencies) < WARMUP + 10:
        raise RuntimeError(f'only {len(latencies)} commands arrived at {rate_hz} Hz')
    return np.array(latencies[WARMUP:WARMUP + samples])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--samples-5hz', type=int, default=150)
    p.add_argument('--samples-200hz', type=int, default=4000)
    args = p.parse_args()
    rows = []
    for rate, n, domain in ((5.0, args.samples_5hz, 90), (200.0, args.samples_200hz, 91)):
        ms = measure(rate, n, domain)
        p50, p99 = np.percentile(ms, 50), np.percentile(ms, 99)
        rows.append((rate, ms.size, p50, p99, ms.max()))
        target = f'p99 <= {TARGET_P99_MS:g} ms' if rate == 5.0 else '—'
        v = verdict(p99 <= TARGET_P99_MS) if rate == 5.0 else '—'
        print(f'{rate:5g} Hz: {ms.size} samples, p50 {p50:.3f} ms, p99 {p99:.3f} ms, max '
              f'{ms.max():.3f} ms  ({target}: {v})')
    body = ['Imu stamp -> elevons JointState arrival at the plant (this script), controller '
            'node in its own process (`trigger: imu`, reliable QoS, DSMC + Kalman), Fast DDS '
            'on loopback; `python bench/ros_latency.py`.', '',
            '| rate | samples | p50 [ms] | p99 [ms] | max [ms] | target | verdict |',
            '| --- | --- | --- | --- | --- | --- | --- |']
    for rate, n, p50, p99, mx in rows:
        five = rate == 5.0
        body.append(f'| {rate:g} Hz | {n} | {p50:.3f} | {p99:.3f} | {mx:.3f} | '
                    f'{"p99 <= 2 ms" if five else "—"} | '
                    f'{verdict(p99 <= TARGET_P99_MS) if five else "—"} |')
    update_results('(c) ROS closed-loop latency', '\n'.join(body))


if __name__ == '__main__':
    main()
