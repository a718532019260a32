"""(g) Soak: 24 h of simulated time in lockstep, RSS growth of every process.

    .venv/bin/python bench/soak.py [--steps 432000] [--samples 12]

The main job's three processes (plant_sim in lockstep, reference, controller with
``use_sim_time`` and ``trigger: imu``, as bench (d)) run ``--steps`` lockstep steps
(432,000 = 24 h at 5 Hz) in domain 94, loopback only; this script listens to ``imu``
and reads each process's resident set size (VmRSS, /proc) ``--samples`` times along
the run. The growth is counted from the first sample, taken after ``--warmup``
steps (the allocator's and DDS's pools filled), to the last. Also printed: lockstep
timeouts, the steps/s. Target: growth <= 5 MB for every process.
"""

from __future__ import annotations

if __name__ == '__main__':  # first act: the stop flag (issue 9)
    from p15035_autopilot.system.stop import install
    install()

import argparse
import os
from pathlib import Path
import sys
import time

from common import add_results_option, update_results, verdict
from ros_common import ros_env, run_main, Spinner, start_node, stop_node, wait_for

TARGET_MB = 5.0
TAU_NS = 200_000_000
DOMAIN = 94


def rss_mb(pid: int) -> float:
    """Resident set size of ``pid`` [MB] (VmRSS)."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f'no VmRSS for {pid}')


def _pid(proc) -> int:
    return proc.pid if hasattr(proc, 'pid') else proc.proc.pid


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_results_option(p)
    p.add_argument('--steps', type=int, default=432_000)
    p.add_argument('--warmup', type=int, default=5000)
    p.add_argument('--samples', type=int, default=12)
    args = p.parse_args()
    if args.steps <= args.warmup:
        p.error('--steps must exceed --warmup')
    env = ros_env(DOMAIN)
    os.environ.update(ROS_DOMAIN_ID=env['ROS_DOMAIN_ID'],
                      ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    rclpy.init()
    node = rclpy.create_node('bench_soak_observer')
    seen = {'k': -1, 'n': 0}

    def on_imu(msg: Imu) -> None:
        seen['k'] = (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec) // TAU_NS
        seen['n'] += 1

    node.create_subscription(Imu, 'imu', on_imu,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    procs = {
        'controller': start_node('controller', {'law': 'mrsmc', 'trigger': 'imu',
                                                'imu_qos': 'reliable', 'use_sim_time': True,
                                                'reference_ack_topic': 'roll_reference_ack'},
                                 env),
        'reference': start_node('reference', {'use_sim_time': True, 'target': 'roll',
                                              'shape': 'square', 'amplitude_deg': 10.0,
                                              'period_s': 20.0}, env),
        'plant_sim': start_node('plant_sim', {'lockstep': True, 'max_steps': args.steps,
                                              'min_imu_subscribers': 2,
                                              'lockstep_timeout_s': 2.0,
                                              'lockstep_sync_topics': '[roll_reference_ack]'},
                                env),
    }
    spin = Spinner(node)
    marks = [args.warmup + i * (args.steps - 1 - args.warmup) // (args.samples - 1)
             for i in range(args.samples)]
    samples: list[tuple[int, float, dict[str, float]]] = []
    logs = {}
    try:
        for mark in marks:
            if not wait_for(lambda: seen['k'] >= mark, 120.0 + (mark - max(seen['k'], 0))
                            / 20.0, spin):
                raise RuntimeError(f'lockstep stalled at step {seen["k"]} (waiting for {mark})')
            samples.append((seen['k'], time.monotonic(),
                            {name: rss_mb(_pid(proc)) for name, proc in procs.items()}))
            print(f'step {seen["k"]:7d}: ' + ', '.join(
                f'{n} {v:.1f} MB' for n, v in samples[-1][2].items()), flush=True)
    finally:
        spin.close()
        node.destroy_node()
        rclpy.shutdown()
        for name, proc in procs.items():
            logs[name] = stop_node(proc)
    (k0, t0, first), (k1, t1, last) = samples[0], samples[-1]
    growth = {n: last[n] - first[n] for n in first}
    peak = {n: max(s[2][n] for s in samples) - first[n] for n in first}
    timeouts = logs['plant_sim'].count('no command within') + logs['plant_sim'].count(
        'no sync within')
    rate = (k1 - k0) / (t1 - t0)
    ok = all(g <= TARGET_MB for g in growth.values())
    print(f'{k1 + 1} steps ({(k1 + 1) * TAU_NS * 1e-9 / 3600:.2f} h simulated), {rate:.0f} '
          f'steps/s; RSS growth from step {k0} to {k1}: ' + ', '.join(
              f'{n} {g:+.2f} MB (peak {peak[n]:+.2f})' for n, g in growth.items())
          + f'; timeouts {timeouts}; target <= {TARGET_MB:g} MB: {verdict(ok)}')
    body = [f'plant_sim (lockstep) + reference + controller (MR-SMC), `python bench/soak.py '
            f'--steps {args.steps}`: {k1 + 1} steps = {(k1 + 1) * TAU_NS * 1e-9 / 3600:.2f} h '
            f'of simulated time at {rate:.0f} steps/s; lockstep timeouts: {timeouts}. RSS '
            f'(VmRSS) growth from step {k0} (after the warm-up) to step {k1}, '
            f'{len(samples)} samples.', '',
            '| process | RSS at warm-up [MB] | RSS at end [MB] | growth [MB] | peak growth '
            '[MB] | target | verdict |', '| --- | --- | --- | --- | --- | --- | --- |']
    for n in first:
        body.append(f'| {n} | {first[n]:.1f} | {last[n]:.1f} | {growth[n]:+.2f} | '
                    f'{peak[n]:+.2f} | <= {TARGET_MB:g} MB | {verdict(growth[n] <= TARGET_MB)} |')
    update_results('(g) Soak: RSS over 24 h of simulated time', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    sys.exit(run_main(main))
