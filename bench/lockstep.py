"""(d) Lockstep closed-loop steps per second over DDS, against a bare rclpy floor.

    .venv/bin/python bench/lockstep.py [--steps N] [--repeats R]

The main job's three processes: plant_sim (``lockstep: true``, drives /clock), reference
(``use_sim_time``, answers each tick) and the controller (``use_sim_time``, ``trigger:
imu``, echoes each reference on ``roll_reference_ack``), in domain 92, loopback only;
this script only listens to ``imu`` (the sample k is stamped k*tau) and times the wall
clock between the first and the last sample. Each step is /clock -> reference ->
controller (ack) -> plant -> imu -> controller -> elevons -> plant advance, all over
DDS: the main job's handshake (the state goes out once the controller has the step's
reference). The floor, in the same run: the same handshake between three bare rclpy
processes (bench/ros_floor.py ``driver``, ``echo-clock``, ``relay``: same QoS,
executor and spin loop; no plant, law or parameters). ``--repeats`` runs of each,
alternating, fresh processes each; the table gives the median and the range.
Targets: >= 1000 steps/s; >= 0.7 x the floor.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import argparse
import os
import statistics
import sys
import time

from common import add_results_option, update_results, verdict
from ros_common import ros_env, run_main, Spinner, start_floor, start_node, stop_node, wait_for

TARGET = 1000.0
TARGET_RATIO = 0.7
TAU_NS = 200_000_000


def measure(steps: int, domain_id: int = 92, floor: bool = False) -> tuple[int, float, int]:
    """Return (steps seen, wall time [s], timeout warnings) of one lockstep run."""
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
    if floor:
        others = [start_floor('relay', env), start_floor('echo-clock', env)]
        plant = start_floor('driver', env, str(steps))
    else:
        others = [start_node('controller', {'law': 'dsmc', 'trigger': 'imu',
                                            'imu_qos': 'reliable', 'use_sim_time': True,
                                            'reference_ack_topic': 'roll_reference_ack'}, env),
                  start_node('reference', {'use_sim_time': True, 'target': 'roll'}, env)]
        plant = start_node('plant_sim', {'lockstep': True, 'max_steps': steps,
                                         'min_imu_subscribers': 2, 'lockstep_timeout_s': 2.0,
                                         'lockstep_sync_topics': '[roll_reference_ack]'}, env)
    spin = Spinner(node)
    try:
        wait_for(lambda: (steps - 1) in arrivals, 60.0 + steps / 50.0, spin)
    finally:
        spin.close()
        node.destroy_node()
        rclpy.shutdown()
        plant_log = stop_node(plant)
        for proc in others:
            stop_node(proc)
    if len(arrivals) < 10:
        raise RuntimeError(f'lockstep produced {len(arrivals)} samples; plant_sim said:\n'
                           f'{plant_log[-2000:]}')
    k0, k1 = min(arrivals), max(arrivals)
    timeouts = plant_log.count('no command within')
    return k1 - k0, (arrivals[k1] - arrivals[k0]) * 1e-9, timeouts


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--steps', type=int, default=3000)
    p.add_argument('--repeats', type=int, default=3)
    args = p.parse_args()
    runs = {'ours': [], 'floor': []}
    load = os.getloadavg()[0]
    for _ in range(args.repeats):
        for who in runs:  # alternate: both see the same moment of the machine
            n, wall_s, timeouts = measure(args.steps, floor=who == 'floor')
            runs[who].append((n, wall_s, n / wall_s, timeouts))
            load = max(load, os.getloadavg()[0])
            print(f'{who}: {n} lockstep steps in {wall_s:.2f} s: {n / wall_s:.0f} steps/s; '
                  f'timeout warnings: {timeouts}', flush=True)
    med = {who: statistics.median(r[2] for r in rs) for who, rs in runs.items()}
    ratio = med['ours'] / med['floor']
    ok = med['ours'] >= TARGET and ratio >= TARGET_RATIO
    timeouts = sum(r[3] for r in runs['ours'])
    print(f'median: ours {med["ours"]:.0f} steps/s, bare floor {med["floor"]:.0f} steps/s, '
          f'ratio {ratio:.2f} (targets >= {TARGET:g} steps/s and >= {TARGET_RATIO} x floor: '
          f'{verdict(ok)}); load average (1 min) up to {load:.2f}')
    body = ["The main job's three processes: plant_sim (lockstep, drives /clock, waits for "
            "the controller's roll_reference_ack), reference (use_sim_time) and controller "
            '(use_sim_time, trigger imu), over Fast DDS on loopback (shared memory), all on '
            "rclpy's events "
            'executor; wall time between the first and the last Imu sample seen by an '
            'observer. The floor: the same handshake between three bare rclpy processes '
            '(bench/ros_floor.py: same QoS, executor and spin loop; no plant, law, '
            f'parameters). `python bench/lockstep.py --steps {args.steps}`; median of '
            f'{args.repeats} runs each, alternating, fresh processes (range in brackets); '
            f'lockstep timeouts in our runs: {timeouts}; load average up to {load:.2f} '
            '(the machine is shared).', '',
            '| processes | steps | wall time [s] | steps/s | ratio to the floor | target | '
            'verdict |', '| --- | --- | --- | --- | --- | --- | --- |']
    for who, label in (('ours', 'plant_sim + reference + controller'),
                       ('floor', 'bare driver + echo + relay (floor)')):
        rs = runs[who]
        rates = [r[2] for r in rs]
        wall = statistics.median(r[1] for r in rs)
        mine = who == 'ours'
        body.append(f'| {label} | {rs[0][0]} | {wall:.2f} | {med[who]:.0f} ({min(rates):.0f}-'
                    f'{max(rates):.0f}) | {ratio if mine else 1:.2f} | '
                    f'{f">= {TARGET:g}, >= {TARGET_RATIO} x floor" if mine else "—"} | '
                    f'{verdict(ok) if mine else "—"} |')
    update_results('(d) Lockstep closed loop over DDS', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    sys.exit(run_main(main))
