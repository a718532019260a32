"""``make flight-demo``: jsbsim_sim, reference and controller as three processes over DDS.

The controller flies the JSBSim X8 (the 6-DOF plant of ``p15035 fly``) with the law
designed on a model file (``p15035 identify``'s), on the square:15:20 roll reference in
lockstep sim time; every topic is recorded to MCAP. Then the same controller is flown
offline by ``p15035 fly``'s loop and the two trajectories are compared sample for
sample. The three processes are stopped with SIGINT; each must exit 0, none may be left::

    python -m p15035_autopilot.cli.flight_demo --model out/model.yaml --out out/flight-demo

Exit status 0 when every check passes, 1 otherwise, 2 for bad arguments.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import threading
import time

import numpy as np
import yaml

from .closed_loop import (_controller_matched_inputs, load_recording, LOOP_TOPICS, POLL_S,
                          PUBLISHED_BY, signal_name, START_TOPIC)
from .processes import Children, executable, ros_environment, wait_for
from ..model.plant import get_model, TAU_S
from ..system.files import atomic_savefig, atomic_write

NODES = ('jsbsim_sim', 'reference', 'controller')
TOPICS = dict(LOOP_TOPICS, **{'/odom': 'nav_msgs/msg/Odometry'})
DEFAULT_DOMAIN_ID = 43
REFERENCE = ('square', 15.0, 20.0)
EQUALITY_TOLERANCE_DEG = 1e-6
"""ROS against offline: the attitude passes through a quaternion (float64) and back."""


def scenario(model: str, steps: int, turbulence: str, law: str) -> dict:
    """Parameters of the three nodes (a ROS 2 params file as a dict)."""
    # the controller loads the model file's design (its `model`)
    tau_s = get_model(model).tau_s
    from ..flight.fly import flight_variances
    controller = {'use_sim_time': True, 'autostart': True, 'law': law,
                  'model': str(Path(model).resolve()),
                  'trigger': 'imu', 'imu_qos': 'reliable', 'elevon_limit_deg': 25.0,
                  **flight_variances(tau_s, law),
                  # the state of step k goes out once the controller has the reference of
                  # step k (as in config/closed_loop.yaml)
                  'reference_ack_topic': 'roll_reference_ack'}
    shape, amplitude, period = REFERENCE
    return {
        'controller': {'ros__parameters': controller},
        'jsbsim_sim': {'ros__parameters': {
            'lockstep': True, 'max_steps': steps, 'turbulence': turbulence,
            'lockstep_sync_topics': ['roll_reference_ack'], 'min_imu_subscribers': 2,
            'start_topic': START_TOPIC}},
        'reference': {'ros__parameters': {
            'use_sim_time': True, 'target': 'roll', 'shape': shape, 'amplitude_deg': amplitude,
            'period_s': period}},
    }


def run_loop(out: Path, params_file: Path, steps: int, domain_id: int, timeout_s: float
             ) -> dict:
    """Start recorder and the three nodes, release step 0 once matched, stop; run facts.

    As the main job (:func:`p15035_autopilot.runners.closed_loop.run_loop`): jsbsim_sim
    holds step 0 until the start message, sent once the recorder has matched every
    topic the nodes publish and the controller reports matched imu and roll_reference.
    """
    import rclpy

    from ..nodes.spin import make_executor
    from ..system.stop import STOP
    from .recording import Recorder

    env = ros_environment(domain_id)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE',
                                           'RMW_IMPLEMENTATION')})
    mcap_path = out / 'flight_demo.mcap'
    context = rclpy.Context()
    rclpy.init(context=context)
    recorder = Recorder(mcap_path, TOPICS, context=context)
    executor = make_executor(context)
    executor.add_node(recorder)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.1)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    procs = Children()
    t0 = time.monotonic()
    deadline = t0 + timeout_s

    def wait(condition) -> bool:
        return wait_for(lambda: condition() or bool(STOP), deadline - time.monotonic(),
                        period_s=POLL_S, watch=procs) and not STOP
    complete, error, loop_s = False, '', math.nan
    args = ['--ros-args', '--params-file', str(params_file)]
    try:
        for name in NODES:
            procs.start(name, [executable(name), *args], out, env=env)
        topics = [t for name in PUBLISHED_BY for t in PUBLISHED_BY[name]] + ['/odom', '/imu']
        if not wait(lambda: all(recorder.publishers_matched(t) >= 1 for t in topics)
                    and _controller_matched_inputs(recorder)):
            error = 'the nodes were not matched before the deadline'
        else:
            recorder.release(START_TOPIC)
            complete = wait(lambda: recorder.count('/elevons') >= steps
                            and recorder.count('/odom') >= steps)
            loop_s = time.monotonic() - t0
            if not complete:
                error = f'{recorder.count("/elevons")} of {steps} commands recorded'
        if STOP:
            error = f'stopped by {signal_name(STOP.signal)}'
    finally:
        codes = procs.stop()
        stop.set()
        spinner.join(timeout=5)
        executor.remove_node(recorder)
        executor.shutdown()
        recorder.close()
        recorder.destroy_node()
        rclpy.try_shutdown(context=context)
    return {'mcap': str(mcap_path), 'complete': complete, 'error': error, 'wall_time_s': loop_s,
            'exit_codes': codes, 'left_running': procs.alive(),
            'logs': {k: str(v) for k, v in procs.logs.items()}}


def _altitudes(path: Path, steps: int) -> np.ndarray:
    from .recording import read_topics
    h = [msg.pose.pose.position.z for topic, _, msg in read_topics(path) if topic == '/odom']
    return np.array(h[:steps], dtype=float)


def run(out: Path, model: str, steps: int, domain_id: int, turbulence: str = 'light',
        law: str = 'mrsmc', timeout_s: float = 180.0) -> dict:
    """Run the demo; return the metrics (with 'failed' checks)."""
    from ..flight.aircraft import find_aircraft
    from ..flight.fly import fly, rms_tracking_error
    from ..params.tables import autopilot_config, defaults
    from ..model.references import Reference
    out.mkdir(parents=True, exist_ok=True)
    params = scenario(model, steps, turbulence, law)
    params_file = out / 'flight_demo_params.yaml'
    params_file.write_text(yaml.safe_dump(params, sort_keys=False))
    facts = run_loop(out, params_file, steps, domain_id, timeout_s)
    rec = load_recording(Path(facts['mcap']), steps)
    t = rec.k * TAU_S
    ros_rms = rms_tracking_error(t, rec.phi, rec.roll_command)
    h = _altitudes(Path(facts['mcap']), steps)
    # The same controller offline (fly), for the sample-for-sample comparison.
    ctl = defaults('controller')
    ctl.update(params['controller']['ros__parameters'])
    ctl.pop('use_sim_time')
    config = autopilot_config(ctl)
    shape, amplitude, period = REFERENCE
    offline = fly(find_aircraft('x8'), config, Reference(shape, amplitude, period),
                  duration_s=steps * TAU_S, turbulence=turbulence)
    n = min(len(offline.data['phi']), steps)
    d_phi = np.abs(rec.phi[:n] - offline.column('phi')[:n])
    d_dD = np.abs(rec.dD[:n] - offline.column('dD')[:n])
    m = {
        'scenario': f'{law} on {model}, X8 in JSBSim, square 15 deg / 20 s, turbulence '
                    f'{turbulence}, lockstep, 3 processes over DDS',
        'steps': steps,
        'steps_recorded_imu': int(np.sum(np.isfinite(rec.phi))),
        'steps_recorded_elevons': int(np.sum(np.isfinite(rec.dD))),
        'rms_tracking_error_deg': ros_rms,
        'offline_rms_tracking_error_deg': rms_tracking_error(
            offline.column('t'), offline.column('phi'), offline.column('roll_command')),
        'max_abs_difference_to_offline_phi_deg': float(np.nanmax(d_phi)),
        'max_abs_difference_to_offline_dD_deg': float(np.nanmax(d_dD)),
        'altitude_band_m': float(np.max(np.abs(h - h[0]))) if h.size else math.nan,
        'max_abs_dD_deg': float(np.nanmax(np.abs(rec.dD))),
        'wall_time_s': round(facts['wall_time_s'], 3),
        'real_time_factor': round(steps * TAU_S / facts['wall_time_s'], 1),
        'error': facts['error'],
        'messages_recorded': rec.counts,
        'exit_codes': facts['exit_codes'],
        'left_running': facts['left_running'],
        'mcap': facts['mcap'],
    }
    m['figures'] = [str(p) for p in _figure(rec, offline, out)]
    m['failed'] = checks(m)
    atomic_write(out / 'metrics.json', json.dumps(m, indent=2, default=str) + '\n')
    return m


def checks(m: dict) -> list[str]:
    """Return the demo's pass conditions that failed."""
    failed = []
    if m['error']:
        failed.append(m['error'])
    if m['steps_recorded_imu'] < m['steps'] or m['steps_recorded_elevons'] < m['steps']:
        failed.append('not every step recorded')
    if any(code != 0 for code in m['exit_codes'].values()):
        failed.append(f'exit codes {m["exit_codes"]}')
    if m['left_running']:
        failed.append(f'left running: {m["left_running"]}')
    if not m['max_abs_difference_to_offline_phi_deg'] <= EQUALITY_TOLERANCE_DEG:
        failed.append('ROS loop differs from the offline flight')
    return failed


def _figure(rec, offline, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t = rec.k * TAU_S
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    ax[0].plot(t, rec.roll_command, 'k--', label='roll command')
    ax[0].plot(t, rec.phi, 'C0', label='roll (ROS, jsbsim_sim)')
    ax[0].plot(offline.column('t'), offline.column('phi'), 'C1:', label='roll (offline fly)')
    ax[0].set_ylabel('roll [deg]')
    ax[0].legend(loc='upper right')
    ax[1].plot(t, rec.dD, 'C2')
    ax[1].set_ylabel('dD [deg]')
    ax[1].set_xlabel('t [s]')
    fig.tight_layout()
    path = out / 'flight_demo.png'
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return [path]
