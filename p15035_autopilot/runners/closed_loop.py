"""The main job: plant_sim, reference and controller as three processes over DDS.

Runs the paper's MR-SMC square-wave scenario (``config/closed_loop.yaml``) in
lockstep sim time on loopback, records every topic with the ``recorder`` node (a
fourth process, as ``record:=`` in the launch file: a rosbag2 bag directory
``OUT/bag`` with MCAP storage, log time on sim time), writes the tracking figures
from the recording, prints a metrics summary (including the sample-for-sample
comparison with ``p15035 simulate``) and stops the processes with SIGINT, checking
that each exits 0 and none is left::

    python -m p15035_autopilot.cli.closed_loop --out out/closed_loop
    python -m p15035_autopilot.cli.closed_loop --foxglove 8765   # + live view
    python -m p15035_autopilot.cli.closed_loop --foxglove 8765 --foxglove-wait

Exit status 0 when every check passes, 1 otherwise, 2 for bad arguments.

Signals: SIGINT and SIGTERM (whatever disposition was inherited) stop the run: the
processes are stopped together and reaped, the recorder finishes the bag, and the runner
exits 0 (the checks and figures of an interrupted run are skipped). The handlers
are installed before anything else is imported.
"""

from __future__ import annotations

from dataclasses import dataclass
import json
import math
import os
from pathlib import Path
import signal
import sys
import threading
import time

from msg_adapters import ros as adapters
import numpy as np

from .graph import foreign_publishers, refusal
from .processes import Children, executable, ros_environment, wait_for
from ..model.plant import TAU_S
from ..params import tables as parameters
from ..sim.simulation import simulate
from ..system.files import atomic_savefig, atomic_write
from ..system.stop import STOP

NODES = ('plant_sim', 'reference', 'controller')
# The topics of the loop and their types (the flight demo's in-process recorder).
LOOP_TOPICS = {
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/imu': 'sensor_msgs/msg/Imu',
    '/roll_reference': 'std_msgs/msg/Float64',
    '/roll_reference_ack': 'std_msgs/msg/Float64',
    '/heading_reference': 'std_msgs/msg/Float64',
    '/elevons': 'sensor_msgs/msg/JointState',
    '/elevon_difference': 'geometry_msgs/msg/Vector3Stamped',
    '/sliding_surface': 'geometry_msgs/msg/Vector3Stamped',
    '/reference_model_roll': 'geometry_msgs/msg/Vector3Stamped',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
    '/rosout': 'rcl_interfaces/msg/Log',
    '/parameter_events': 'rcl_interfaces/msg/ParameterEvent',
}
# Recorded topics each node publishes: the recorder must have matched them before step 0.
PUBLISHED_BY = {
    'plant_sim': ('/clock', '/imu'),
    'reference': ('/roll_reference',),
    'controller': ('/elevons', '/elevon_difference', '/sliding_surface',
                   '/reference_model_roll', '/diagnostics', '/roll_reference_ack'),
}
START_TOPIC = '/closed_loop/start'
"""std_msgs/Empty that releases plant_sim's step 0 (its ``start_topic``)."""
EQUALITY_TOLERANCE_DEG = 1e-9
DEFAULT_DOMAIN_ID = 42
POLL_S = 0.01


def scenario(config_dir: Path, steps: int):
    """(AutopilotConfig, x0, Reference, PlantOptions) of the closed-loop YAML scenario.

    Each node's values are its table's defaults overridden by ``closed_loop.yaml``.
    """
    scenario_file = config_dir / 'closed_loop.yaml'

    def params(node: str) -> dict:
        values = parameters.defaults(node)
        values.update(parameters.load_parameters(scenario_file, node))
        values.pop('use_sim_time', None)
        return values

    ctl, plant, ref = params('controller'), params('plant_sim'), params('reference')
    if ref['target'] != 'roll':
        raise ValueError('the closed-loop comparison needs a roll reference')
    return (parameters.autopilot_config(ctl), parameters.initial_state(plant),
            parameters.reference_signal(ref), parameters.plant_options(plant))


def node_arguments(scenario_file: Path, steps: int, extra: dict[str, list[str]] | None = None
                   ) -> dict[str, list[str]]:
    """Command-line arguments of the three nodes for the lockstep scenario."""
    extra = extra or {}
    args = {}
    for name in NODES:
        a = ['--ros-args', '--params-file', str(scenario_file)]
        if name == 'plant_sim':
            # Step 0 waits for the runner's start (its recorder has matched every writer).
            a += ['-p', f'max_steps:={steps}', '-p', 'min_imu_subscribers:=2',
                  '-p', f'start_topic:={START_TOPIC}']
        elif name == 'controller':
            a += ['-p', 'autostart:=true']  # a managed node: configure and activate
        args[name] = a + extra.get(name, [])
    return args


RECORDER_STATUS = '/recorder: recorder'
CONTROLLER_STATUS = '/controller: lateral autopilot'
LIVE_VIEW_STATUS = '/live_view: live view'
WATCHED_TOPICS = ('/imu', '/elevons')
"""With ``foxglove_wait``, step 0 waits for a WebSocket client subscribed to these."""
RECORDER_DIAGNOSTICS_PERIOD_S = 0.1
"""How often the recorder node reports what its bag holds (the runner waits on it)."""


class LoopMonitor:
    """The runner's own node: the latest diagnostics of each node, and the start message.

    It reads only ``/diagnostics``: the recorder node's status (publishers matched and
    messages written per topic, last log time: what the bag holds) and the
    controller's (imu and reference writers matched). Spun in a thread of its own.
    """

    def __init__(self, context) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        from ..nodes.spin import make_executor

        self.node = Node('closed_loop_monitor', context=context)
        self._lock = threading.Lock()
        self._status: dict[str, dict[str, str]] = {}
        self._release = {}
        self.node.create_subscription(
            DiagnosticArray, '/diagnostics', self._on_diagnostics,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.executor = make_executor(context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.1)

    def _on_diagnostics(self, msg) -> None:
        with self._lock:
            for status in msg.status:
                self._status[status.name] = {kv.key: kv.value for kv in status.values}

    def status(self, name: str) -> dict[str, str]:
        """Key/value pairs of the latest status called ``name`` ({} before one arrived)."""
        with self._lock:
            return dict(self._status.get(name, {}))

    def release(self, topic: str) -> None:
        """Publish one std_msgs/Empty on ``topic``, e.g. plant_sim's ``start_topic``.

        Reliable and transient local: kept for a reader that matches later.
        """
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Empty
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        if topic not in self._release:
            self._release[topic] = self.node.create_publisher(Empty, topic, qos)
        self._release[topic].publish(Empty())

    def close(self) -> None:
        """Stop spinning and destroy the node."""
        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.remove_node(self.node)
        self.executor.shutdown()
        self.node.destroy_node()


def _int(values: dict[str, str], key: str, default: int = 0) -> int:
    try:
        return int(values.get(key, default))
    except ValueError:
        return default


def recorder_publishers(monitor: LoopMonitor, topic: str) -> int:
    """Writers the recorder node's reader of ``topic`` has matched (its latest report)."""
    return _int(monitor.status(RECORDER_STATUS), f'publishers {topic}')


def recorded(monitor: LoopMonitor, topic: str) -> int:
    """Messages of ``topic`` the recorder node has written to the bag (its latest report)."""
    return _int(monitor.status(RECORDER_STATUS), f'messages {topic}')


def _matched_inputs(values: dict[str, str]) -> bool:
    return _int(values, 'roll_reference_publishers') >= 1 and _int(values, 'imu_publishers') >= 1


def _controller_matched_inputs(recorder) -> bool:
    """Tell whether the controller's latest diagnostics report matched imu and reference writers.

    Its readers' side of the match: the writers' subscription counts do not tell.
    ``recorder``: a :class:`LoopMonitor` or an in-process
    :class:`~p15035_autopilot.runners.recording.Recorder` (the flight demo's).
    """
    if isinstance(recorder, LoopMonitor):
        return _matched_inputs(recorder.status(CONTROLLER_STATUS))
    msg = recorder.last_message('/diagnostics')
    return _matched_inputs(adapters.diagnostic_values(msg) if msg is not None else {})


def _last_step_recorded(monitor: LoopMonitor, steps: int, tail_topics: tuple[str, ...]) -> bool:
    """Tell whether the bag holds the outputs of step steps - 1 and plant_sim's closing tick."""
    end = _int(monitor.status(RECORDER_STATUS), 'log_time_end_ns', -1)
    return (all(recorded(monitor, t) >= steps for t in tail_topics)
            and end >= steps * round(TAU_S * 1e9))


def _client_watching(monitor: LoopMonitor) -> bool:
    """Tell whether the live view reports a WebSocket client subscribed to roll and elevons."""
    values = monitor.status(LIVE_VIEW_STATUS)
    return all(_int(values, f'subscribers {t}') >= 1 for t in WATCHED_TOPICS)


def _remove_old_bag(bag: Path) -> None:
    """Remove the bag directory of an earlier run (only rosbag2 files: else ValueError)."""
    if not bag.exists():
        return
    names = [p.name for p in bag.iterdir()] if bag.is_dir() else [bag.name]
    if not bag.is_dir() or any(n != 'metadata.yaml' and not n.endswith('.mcap') for n in names):
        raise ValueError(f'{bag} exists and is not a bag directory of an earlier run')
    for p in bag.iterdir():
        p.unlink()
    bag.rmdir()


def run_loop(out: Path, steps: int, domain_id: int, timeout_s: float,
             tail_topics: tuple[str, ...] = ('/elevon_difference', '/sliding_surface'),
             foxglove_port: int | None = None, foxglove_wait: bool = False) -> dict:
    """Start the recorder and the nodes, wait until the bag holds ``steps`` steps, stop; facts.

    The recording is the ``recorder`` node's (a child process, as in the launch file):
    the bag directory ``out/bag`` (``bag_0.mcap`` and ``metadata.yaml``, rosbag2
    layout, log time on sim time). With ``foxglove_port`` the live view (``live_view``
    node, a Foxglove WebSocket server on that port) runs beside the nodes; with
    ``foxglove_wait`` too, step 0 also waits (within ``timeout_s``) until the live view
    reports a WebSocket client subscribed to imu and elevons, so that the client sees
    the whole run from its first sample.

    No sample can be lost at the start: the recorder and the three nodes start
    together, plant_sim holding step 0 until the runner's start message
    (``start_topic``). The runner sends it once every reader of the loop has matched
    every writer it reads, on the reader's side: the recorder's diagnostics report a
    matched writer on every topic the nodes publish, and the controller's diagnostics
    report matched imu and roll_reference writers. plant_sim then also waits for its
    own endpoints (and the reference's answers to its start-up ticks) before step 0.
    The run is complete when the recorder reports ``steps`` imu and elevons messages
    written, then the last step's other outputs and the closing ``/clock`` tick.

    Stopping (at the end, on a failure or on SIGINT/SIGTERM): SIGINT to every child at
    once, then one shared wait (the recorder finishes its bag on the signal).
    """
    import rclpy

    env = ros_environment(domain_id)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE',
                                           'RMW_IMPLEMENTATION')})
    from ..params.tables import config_dir
    bag = out / 'bag'
    _remove_old_bag(bag)
    mcap_path = bag / f'{bag.name}_0.mcap'
    context = rclpy.Context()
    rclpy.init(context=context)
    monitor = LoopMonitor(context)
    procs = Children()
    t0 = time.monotonic()
    deadline = t0 + timeout_s

    def wait(condition, until: float) -> bool:
        """Poll ``condition()``: False at the deadline, when a node died or on a signal."""
        return wait_for(lambda: condition() or bool(STOP), until - time.monotonic(),
                        period_s=POLL_S, watch=procs) and not STOP
    complete, error, loop_s, foreign = False, '', math.nan, []
    try:
        scenario_file = config_dir() / 'closed_loop.yaml'
        args = node_arguments(scenario_file, steps)
        procs.start('recorder', [executable('recorder'), '--ros-args', '--params-file',
                                 str(scenario_file), '-p', f'path:={bag}',
                                 '-p', f'diagnostics_period_s:={RECORDER_DIAGNOSTICS_PERIOD_S}'],
                    out, env=env)
        if foxglove_port is not None:
            # The live view reads imu too: stepping starts once it has matched as well.
            args['plant_sim'] += ['-p', 'min_imu_subscribers:=3']
            procs.start('live_view', [executable('live_view'), '--ros-args', '--params-file',
                                      str(scenario_file), '-p', f'port:={foxglove_port}'],
                        out, env=env)
        for name in NODES:
            procs.start(name, [executable(name), *args[name]], out, env=env)
        topics = [t for name in PUBLISHED_BY for t in PUBLISHED_BY[name]]
        if not wait(lambda: all(recorder_publishers(monitor, t) >= 1 for t in topics)
                    and _controller_matched_inputs(monitor), deadline):
            unmatched = [t for t in topics if recorder_publishers(monitor, t) < 1]
            error = (f'the nodes were not matched before the deadline (recorder unmatched: '
                     f'{unmatched}; controller matched imu and reference: '
                     f'{_controller_matched_inputs(monitor)})')
        elif foxglove_port is not None and foxglove_wait and not _client_watching(monitor):
            print(f'closed-loop: step 0 waits for a Foxglove client on ws://127.0.0.1:'
                  f'{foxglove_port} subscribed to {" and ".join(WATCHED_TOPICS)}', flush=True)
            if not wait(lambda: _client_watching(monitor), deadline):
                error = 'no Foxglove client subscribed to the live view before the deadline'
        if not error and not STOP:
            # Alone on the domain? (an orphaned plant_sim would step along with ours)
            foreign = foreign_publishers(monitor.node, PUBLISHED_BY)
            if foreign:
                error = foreign[0]
        if not error and not STOP:
            monitor.release(START_TOPIC)
            complete = wait(lambda: recorded(monitor, '/elevons') >= steps
                            and recorded(monitor, '/imu') >= steps, deadline)
            loop_s = time.monotonic() - t0
            if complete and not wait(lambda: _last_step_recorded(monitor, steps, tail_topics),
                                     min(deadline, time.monotonic() + 10.0)):
                error = 'the outputs of the last step were not all recorded'
        if not complete and not error and not STOP:
            dead = procs.dead()
            error = (', '.join(f'{name} ended (code {procs[name].returncode})'
                               for name in dead) + ' during the run' if dead else
                     f'{steps} steps were not recorded before the deadline')
        if STOP:
            error = f'stopped by {signal_name(STOP.signal)}'
    finally:
        # SIGINT to every child at once (the recorder finishes its bag on it), then
        # one shared wait; the runner's own node is torn down meanwhile.
        for child in procs:
            child.signal(signal.SIGINT)
        monitor.close()
        rclpy.try_shutdown(context=context)
        codes = procs.stop()
    if foreign:
        raise refusal(foreign, domain_id)
    return {'mcap': str(mcap_path), 'bag': str(bag), 'complete': complete, 'error': error,
            'wall_time_s': loop_s, 'exit_codes': codes, 'left_running': procs.alive(),
            'logs': {k: str(v) for k, v in procs.logs.items()}, 'stopped': bool(STOP)}


def signal_name(signum: int | None) -> str:
    """SIGINT, SIGTERM... of a signal number ('' for None)."""
    return signal.Signals(signum).name if signum is not None else ''


@dataclass
class Recording:
    """Per-step trajectories decoded from the MCAP file (degrees)."""

    k: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    dD: np.ndarray
    left: np.ndarray
    right: np.ndarray
    roll_command: np.ndarray
    roll_model: np.ndarray
    sigma: np.ndarray
    counts: dict


def load_recording(path: Path, steps: int, namespace: str = '') -> Recording:
    """Decode imu, elevons, references and surfaces from the MCAP file.

    The roll command of step k is the reference's answer to the /clock tick of step
    k: the reference answers every tick, so its last ``steps`` messages are the steps'
    (those before are its answers to plant_sim's start-up ticks at t = 0; the one after,
    to the closing tick at t = steps * tau, is dropped). ``path`` is an MCAP file or a
    rosbag2 bag directory (the recorder node's); ``namespace`` is stripped from the topics.
    """
    from .recording import read_topics
    path = Path(path)
    if path.is_dir():  # a rosbag2 bag directory (recorder node): its MCAP file
        path = next(iter(sorted(path.glob('*.mcap'))))
    prefix = '/' + namespace.strip('/') if namespace.strip('/') else ''
    tau_ns = round(TAU_S * 1e9)
    nan = np.full(steps, math.nan)
    phi, psi, left, right = nan.copy(), nan.copy(), nan.copy(), nan.copy()
    command, model, sigma = [], [], []
    counts: dict[str, int] = {}
    last_clock_ns = -1
    for topic, _, msg in read_topics(path):
        counts[topic] = counts.get(topic, 0) + 1
        if prefix and topic.startswith(prefix + '/'):
            topic = topic[len(prefix):]
        if topic == '/imu':
            k = adapters.stamp_to_ns(msg.header.stamp) // tau_ns
            if k < steps:
                phi[k], psi[k] = adapters.imu_to_attitude(msg)
        elif topic == '/elevons':
            k = adapters.stamp_to_ns(msg.header.stamp) // tau_ns
            if k < steps:
                left[k], right[k] = adapters.joint_state_to_elevons(msg)
        elif topic == '/roll_reference':
            command.append(math.degrees(msg.data))
        elif topic == '/clock':
            last_clock_ns = adapters.stamp_to_ns(msg.clock)
        elif topic == '/reference_model_roll':
            model.append(math.degrees(adapters.stamped_scalar_value(msg)))
        elif topic == '/sliding_surface':
            sigma.append(adapters.stamped_scalar_value(msg))
    if last_clock_ns == steps * tau_ns and command:
        command.pop()  # the answer to plant_sim's closing tick (t = steps * tau)
    psi = np.unwrap(np.radians(psi), period=2 * math.pi)
    return Recording(np.arange(steps), phi, np.degrees(psi), left - right, left, right,
                     _last(command, steps), _pad(model, steps), _pad(sigma, steps), counts)


def _last(values: list[float], steps: int) -> np.ndarray:
    out = np.full(steps, math.nan)
    tail = values[-steps:]
    out[steps - len(tail):] = tail
    return out


def _pad(values: list[float], steps: int) -> np.ndarray:
    out = np.full(steps, math.nan)
    out[:min(steps, len(values))] = values[:steps]
    return out


def metrics(rec: Recording, sim, run: dict) -> dict:
    """Tracking, effort and lockstep-equality figures of the run."""
    def fmax(a):
        return float(np.nanmax(np.abs(a))) if np.any(np.isfinite(a)) else math.nan

    err_model = rec.phi - rec.roll_model
    err_cmd = rec.phi - rec.roll_command
    d_phi, d_dD = rec.phi - sim.phi, rec.dD - sim.dD
    steps = rec.k.size
    finite = bool(np.all(np.isfinite(rec.phi)) and np.all(np.isfinite(rec.dD)))
    eq = max(fmax(d_phi), fmax(d_dD)) if finite else math.inf
    sim_time_s = steps * TAU_S
    return {
        'scenario': 'MR-SMC, square 10 deg / 20 s, lockstep sim time, 3 processes over DDS',
        'steps': steps,
        'steps_recorded_imu': int(np.sum(np.isfinite(rec.phi))),
        'steps_recorded_elevons': int(np.sum(np.isfinite(rec.dD))),
        'rms_tracking_error_deg': float(np.sqrt(np.nanmean(err_model ** 2))),
        'max_abs_tracking_error_deg': fmax(err_model),
        'rms_error_to_command_deg': float(np.sqrt(np.nanmean(err_cmd ** 2))),
        'max_abs_dD_deg': fmax(rec.dD),
        'max_abs_lockstep_difference_phi_deg': fmax(d_phi),
        'max_abs_lockstep_difference_dD_deg': fmax(d_dD),
        'lockstep_equal': bool(eq <= EQUALITY_TOLERANCE_DEG),
        'simulated_time_s': sim_time_s,
        'wall_time_s': round(run['wall_time_s'], 3),
        'error': run['error'],
        'real_time_factor': round(sim_time_s / run['wall_time_s'], 1),
        'messages_recorded': rec.counts,
        'exit_codes': run['exit_codes'],
        'left_running': run['left_running'],
        'mcap': run['mcap'],
    }


def write_figures(rec: Recording, sim, out: Path) -> list[Path]:
    """Tracking and lockstep-comparison figures from the recording."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    t = rec.k * TAU_S
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    a = axes[0]
    a.step(t, rec.roll_command, where='post', color='0.6', label='roll command (roll_reference)')
    a.plot(t, rec.roll_model, '--', label='reference model roll')
    a.plot(t, rec.phi, label='roll phi (imu)')
    a.plot(t, rec.psi, label='heading psi (imu)', alpha=0.7)
    a.set(ylabel='[deg]', title='MR-SMC over ROS 2 (3 processes, lockstep), from the MCAP file')
    a.legend(fontsize=8, loc='upper right')
    axes[1].plot(t, rec.phi - rec.roll_model)
    axes[1].set(ylabel='phi - phi_model [deg]', title='tracking error')
    axes[2].step(t, rec.dD, where='post')
    axes[2].set(ylabel='dD = dL - dR [deg]', title='elevon difference (elevons)')
    axes[3].semilogy(t, np.abs(rec.phi - sim.phi) + 1e-18, label='|phi_ROS - phi_simulate|')
    axes[3].semilogy(t, np.abs(rec.dD - sim.dD) + 1e-18, label='|dD_ROS - dD_simulate|')
    axes[3].axhline(EQUALITY_TOLERANCE_DEG, color='r', ls=':', label='1e-9 deg')
    axes[3].set(ylabel='[deg]', xlabel='time [s]', title='lockstep equality with p15035 simulate')
    axes[3].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path = out / 'closed_loop_tracking.png'
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def checks(m: dict) -> list[str]:
    """Failed checks of a run (empty when everything passed)."""
    failed = [m['error']] if m['error'] else []
    if m['steps_recorded_imu'] != m['steps'] or m['steps_recorded_elevons'] != m['steps']:
        failed.append('recording is missing steps')
    if not m['lockstep_equal']:
        failed.append(f'lockstep difference above {EQUALITY_TOLERANCE_DEG} deg')
    if any(code != 0 for code in m['exit_codes'].values()):
        failed.append(f'a node did not exit 0 on SIGINT: {m["exit_codes"]}')
    if m['left_running']:
        failed.append(f'processes left running: {m["left_running"]}')
    return failed


def _disk_note(out: Path) -> str:
    """'; the disk of OUT is full' when it has less than 64 kB free ('' otherwise)."""
    import shutil
    try:
        free = shutil.disk_usage(out).free
    except OSError:
        return ''
    return f'; the disk of {out} is full ({free} bytes free)' if free < 65536 else ''


def run(out: Path, steps: int, domain_id: int, timeout_s: float = 120.0,
        foxglove_port: int | None = None, foxglove_wait: bool = False) -> dict:
    """Run the whole main job; return the metrics (with 'failed' checks)."""
    from ..params.tables import config_dir
    out.mkdir(parents=True, exist_ok=True)
    config, x0, reference, options = scenario(config_dir(), steps)
    sim = simulate(config, steps=steps, x0=x0, reference=reference, plant=options)
    tail = ('/elevon_difference', '/sliding_surface') + (
        ('/reference_model_roll',) if config.law == 'mrsmc' else ())
    facts = run_loop(out, steps, domain_id, timeout_s, tail, foxglove_port, foxglove_wait)
    if facts['stopped']:
        return {'stopped': facts['error'], 'mcap': facts['mcap'], 'bag': facts['bag'],
                'exit_codes': facts['exit_codes'], 'left_running': facts['left_running']}
    recorder_code = facts['exit_codes'].get('recorder')
    recorder_ended = recorder_code not in (0, None) and not facts['complete']
    if not Path(facts['mcap']).is_file() or recorder_ended:
        # The recorder never started, or it ended mid-run (its bag is unfinished:
        # p15035 bag-recover makes it readable): no metrics from it.
        error = facts['error'] or f'no recording {facts["mcap"]}'
        if recorder_ended:
            error = f'recorder ended (code {recorder_code}) during the run{_disk_note(out)}'
        if Path(facts['mcap']).is_file():
            error += f' (p15035 bag-recover {facts["bag"]} makes its bag readable)'
        return {'failed': [error], 'exit_codes': facts['exit_codes'],
                'left_running': facts['left_running'], 'logs': facts['logs']}
    try:
        rec = load_recording(Path(facts['mcap']), steps)
    except Exception as exc:  # noqa: B902 (any reader error of a damaged file: one line)
        return {'failed': [f'the recording {facts["bag"]} is unreadable '
                           f'({type(exc).__name__}){_disk_note(out)}'],
                'exit_codes': facts['exit_codes'], 'left_running': facts['left_running'],
                'logs': facts['logs']}
    m = metrics(rec, sim, facts)
    m['bag'] = facts['bag']
    m['figures'] = [str(p) for p in write_figures(rec, sim, out)]
    m['failed'] = checks(m)
    atomic_write(out / 'metrics.json', json.dumps(m, indent=2) + '\n')
    return m


def bag_metrics(bag: Path, steps: int, namespace: str = '') -> dict:
    """Metrics of a recording (e.g. of ``ros2 launch ... record:=DIR``) against ``simulate``."""
    from ..params.tables import config_dir
    config, x0, reference, options = scenario(config_dir(), steps)
    sim = simulate(config, steps=steps, x0=x0, reference=reference, plant=options)
    rec = load_recording(Path(bag), steps, namespace)
    m = metrics(rec, sim, {'wall_time_s': math.nan, 'error': '', 'exit_codes': {},
                           'left_running': [], 'mcap': str(bag)})
    for key in ('wall_time_s', 'real_time_factor', 'exit_codes', 'left_running', 'error'):
        m.pop(key)
    return m


def exit_now(status: int) -> None:
    """Flush stdout and stderr and end the process (every file is closed by now).

    Skips the interpreter's teardown of rclpy, numpy, scipy... (0.1-2 s on a loaded
    machine), so that a stop on SIGINT or SIGTERM ends within its 2 s.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
