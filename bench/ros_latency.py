"""(c) ROS closed-loop latency: state message stamp -> command arrival at the plant.

    .venv/bin/python bench/ros_latency.py [--samples-5hz N] [--samples-200hz N] [--repeats R]
    .venv/bin/python bench/ros_latency.py --rates 50 --model out/rates/50hz/model.yaml

``--rates 50 --model FILE``: the loop rate of issue 21, the controller designed on a
50 Hz model file (its own rate), written as section (c50) of RESULTS.md.

The real controller node runs as its own process (``trigger: imu``, reliable QoS, DSMC on
the Kalman estimate); this script is the plant: it publishes sensor_msgs/Imu stamped with
the system clock at 5 Hz and at 200 Hz and, for every elevons JointState that arrives
(stamped by the controller with the Imu stamp it was computed from), records arrival time
(in its subscription callback) minus stamp. Like plant_sim it spins on the events
executor and stamps the sample before it builds and publishes the message. Each rate
runs ``--repeats`` times, each with a fresh controller process; the table gives the
median over the runs and the range. Domains 90 (5 Hz) and 91 (200 Hz), loopback only.

The floor, in the same run: a bare rclpy relay (bench/ros_floor.py ``relay``: subscribe
Imu, publish JointState with its stamp; same QoS, executor and spin loop; no law)
measured the same way, alternating with the controller run by run. Targets: p99 <=
2 ms at 5 Hz, and p99 within 1.2 x the bare relay's.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import argparse
import os
import sys
import time

from common import add_results_option, update_results, verdict
import numpy as np
from ros_common import ros_env, run_main, Spinner, start_floor, start_node, stop_node, wait_for

TARGET_P99_MS = 2.0
TARGET_RATIO = 1.2
WARMUP = 5


def measure(rate_hz: float, samples: int, domain_id: int, floor: bool = False,
            model: str | None = None) -> np.ndarray:
    """Latencies [ms] of ``samples`` commands at ``rate_hz`` (after WARMUP ones).

    ``floor``: against the bare relay instead of the controller node.
    """
    env = ros_env(domain_id)
    os.environ.update(ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'],
                      ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu, JointState

    from msg_adapters import ros as adapters

    controller = (start_floor('relay', env) if floor else
                  start_node('controller', {'law': 'dsmc', 'trigger': 'imu',
                                            'imu_qos': 'reliable',
                                            **({'model': model} if model else {})}, env))
    rclpy.init()
    node = rclpy.create_node('bench_latency_plant')
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    latencies: list[float] = []

    def on_elevons(msg: JointState) -> None:
        now = time.time_ns()
        latencies.append((now - adapters.stamp_to_ns(msg.header.stamp)) * 1e-6)

    pub = node.create_publisher(Imu, 'imu', qos)
    sub = node.create_subscription(JointState, 'elevons', on_elevons, qos)
    spin = Spinner(node)
    imu = [None]
    try:
        if not wait_for(lambda: pub.get_subscription_count() >= 1
                        and sub.get_publisher_count() >= 1, 30.0, spin):
            raise RuntimeError('controller did not match imu/elevons within 30 s')

        def tick() -> None:
            imu[0] = adapters.attitude_to_imu(1.0, 0.0, time.time_ns(), msg=imu[0])
            pub.publish(imu[0])

        node.create_timer(1.0 / rate_hz, tick)
        wait_for(lambda: len(latencies) >= samples + WARMUP,
                 (samples + WARMUP) / rate_hz * 3 + 10, spin)
    finally:
        spin.close()
        node.destroy_node()
        rclpy.shutdown()
        stop_node(controller)
    if len(latencies) < WARMUP + 10:
        raise RuntimeError(f'only {len(latencies)} commands arrived at {rate_hz} Hz')
    return np.array(latencies[WARMUP:WARMUP + samples])


def _row(runs: np.ndarray) -> tuple[np.ndarray, str]:
    med = np.median(runs, axis=0)
    lo, hi = runs.min(axis=0), runs.max(axis=0)
    return med, (f'{med[1]:.3f} ({lo[1]:.3f}-{hi[1]:.3f}) | {med[2]:.3f} ({lo[2]:.3f}-'
                 f'{hi[2]:.3f}) | {med[3]:.3f}')


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--samples-5hz', type=int, default=150)
    p.add_argument('--samples-200hz', type=int, default=4000)
    p.add_argument('--samples-50hz', type=int, default=1500)
    p.add_argument('--repeats', type=int, default=3)
    p.add_argument('--rates', default='5,200', help='comma-separated: 5, 50 and/or 200')
    p.add_argument('--model', default=None, help="the controller's model file (default: "
                   'printed)')
    args = p.parse_args()
    rows = []
    load = os.getloadavg()[0]
    samples = {5.0: args.samples_5hz, 50.0: args.samples_50hz, 200.0: args.samples_200hz}
    rates = [float(r) for r in args.rates.split(',')]
    plan = [(r, samples[r], 90 + i) for i, r in enumerate(rates)]
    for rate, n, domain in plan:
        runs = {'controller': [], 'bare relay': []}
        for _ in range(args.repeats):
            for who in runs:  # alternate: both see the same moment of the machine
                ms = measure(rate, n, domain, floor=who == 'bare relay', model=args.model)
                r = (ms.size, np.percentile(ms, 50), np.percentile(ms, 99), ms.max())
                runs[who].append(r)
                load = max(load, os.getloadavg()[0])
                print(f'{rate:5g} Hz {who}: {ms.size} samples, p50 {r[1]:.3f} ms, p99 '
                      f'{r[2]:.3f} ms, max {r[3]:.3f} ms', flush=True)
        rows.append((rate, np.array(runs['controller']), np.array(runs['bare relay'])))
    print(f'load average (1 min) up to {load:.2f} during the runs')
    body = ['Imu stamp (set by the plant, this script, when it publishes the state) -> '
            "elevons JointState arrival in the plant's subscription callback; controller "
            'node in its own process (`trigger: imu`, reliable QoS, DSMC + Kalman), both on '
            "rclpy's events executor, Fast DDS on loopback (shared memory); "
            '`python bench/ros_latency.py`. The floor: a bare rclpy relay '
            '(bench/ros_floor.py: Imu in, JointState with its stamp out; same QoS, executor '
            'and spin loop, no law), run alternately with the controller. Median of '
            f'{args.repeats} runs each, fresh processes (range in brackets); load average up '
            f'to {load:.2f} (the machine is shared).'
            + (f' Controller model: `{args.model}`.' if args.model else ''), '',
            '| rate | process | samples per run | p50 [ms] | p99 [ms] | max [ms] | '
            'p99 ratio to the relay | target | verdict |',
            '| --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for rate, ours, bare in rows:
        n = int(ours[0, 0])
        med, text = _row(ours)
        bmed, btext = _row(bare)
        ratio = med[2] / bmed[2]
        five = rate == 5.0
        ok = ratio <= TARGET_RATIO and (med[2] <= TARGET_P99_MS or not five)
        target = (f'p99 <= 2 ms, <= {TARGET_RATIO} x relay' if five
                  else f'<= {TARGET_RATIO} x relay')
        body.append(f'| {rate:g} Hz | controller | {n} | {text} | {ratio:.2f} | {target} | '
                    f'{verdict(ok)} |')
        body.append(f'| {rate:g} Hz | bare relay (floor) | {n} | {btext} | 1 | — | — |')
        print(f'{rate:g} Hz median p99: controller {med[2]:.3f} ms, bare relay {bmed[2]:.3f} '
              f'ms, ratio {ratio:.2f} (target <= {TARGET_RATIO}: {verdict(ok)})')
    section = ('(c) ROS closed-loop latency' if rates == [5.0, 200.0] else
               f'(c{",".join(f"{r:g}" for r in rates)}) ROS closed-loop latency at '
               + ', '.join(f'{r:g} Hz' for r in rates))
    update_results(section, '\n'.join(body), update=args.update_results)


if __name__ == '__main__':
    sys.exit(run_main(main))
