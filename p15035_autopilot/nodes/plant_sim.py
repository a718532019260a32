"""plant_sim: the discrete P15035 lateral plant closing the loop over ROS 2.

Publishes ``imu`` (sensor_msgs/Imu, stamped, orientation only) and, in lockstep
mode, ``/clock``; subscribes ``elevons`` (JointState) and applies dL - dR after
its own per-surface actuator limits, so mixing and limits are inside the loop. A
stale or non-finite command is not applied (dD = 0). The plant is the core's
:class:`~p15035_autopilot.model.plant.PlantSimulator` built from
:class:`~p15035_autopilot.sim.simulation.PlantOptions`, as in ``p15035 simulate``.

Real time (``lockstep: false``): once ``min_imu_subscribers`` imu readers have
matched, every 1/rate_hz s of wall time the latest fresh command is applied and the
next sample is published.

Lockstep (``lockstep: true``): plant_sim drives ``/clock``. It first ticks
``/clock`` = 0 until its own endpoints have matched (``min_imu_subscribers`` imu
readers, an ``elevons`` writer, a writer on each ``lockstep_sync_topics``) and the
references answered two ticks, and, with ``start_topic`` set, a std_msgs/Empty
arrived on it: a runner sends it once its own readers (a recorder's) have matched
every writer of the loop, so that no sample is published before every reader of it
can receive it (a writer that matched a reader does not mean the reader has matched
the writer yet; a sample sent in between is lost to it). Sample k: publish
``/clock`` = k*tau; wait for one message on each ``lockstep_sync_topics`` (the
reference answering that tick); publish imu(k) stamped k*tau; wait for the
``elevons`` command stamped k*tau (the controller copies the Imu stamp); apply it as
u(k) and advance. Every step is driven by the arrival of the message it waits for; a
watchdog timer moves on when a wait lasts longer than ``lockstep_timeout_s`` (wall
time; no command: dD = 0). This
is the step order of ``simulate``, sample for sample.
"""

from __future__ import annotations

import time

from msg_adapters import ros as adapters
from rclpy.clock import Clock as NodeClock
from rclpy.clock import ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Empty, Float64

from .params import declare, on_set_validator
from .qos import LOOP_WRITER
from .spin import run_node
from ..control.mixer import clamp
from ..model.actuators import ActuatedPlant
from ..model.plant import get_model, TAU_S
from ..params.tables import initial_state, plant_options, PLANT_SIM, table

LOG_THROTTLE_S = 1.0
STARTUP_CLOCK_PERIOD_S = 0.05
STARTUP_QUIET_TICKS = 2
WATCHDOG_S = 0.05
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
START_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""QoS of ``start_topic``: a start sent before this reader matched still arrives."""


class PlantSim(Node):
    """The simulated P15035 lateral plant.

    A subclass (jsbsim_sim) sets ``NODE_NAME`` (its parameter table) and
    :meth:`build_plant` (an object with ``measure()`` -> (phi, psi) [deg] and
    ``advance(dD_deg)``) and keeps the real-time and lockstep loop.
    """

    NODE_NAME = 'plant_sim'

    def sample_period_s(self, values: dict) -> float:
        """Return the plant's sample period [s]: the model's (a model file has its own)."""
        return get_model(str(values['model'])).tau_s

    def build_plant(self, values: dict):
        """Return the simulated plant (measure/advance) of the parameter values."""
        options = plant_options(values)
        plant = ActuatedPlant(options.build(initial_state(values), self.tau_s),
                              options.actuator(self.tau_s))
        plant.fault = options.fault        # applied to the surfaces in _applied_dD
        return plant

    def __init__(self) -> None:
        name = self.NODE_NAME
        # Undeclared names reach the on-set validator, which refuses them naming the name.
        super().__init__(name, allow_undeclared_parameters=True)
        values = declare(self, name)
        if self.get_parameter('use_sim_time').value:
            raise ValueError(f'{name} drives the clock itself: do not set use_sim_time')
        p = self._p
        self.tau_s = self.sample_period_s(values)
        # Real time at the model's rate unless rate_hz was set away from its default.
        rate_hz = float(p('rate_hz'))
        if rate_hz == PLANT_SIM['rate_hz'].default and self.tau_s != TAU_S:
            rate_hz = 1.0 / self.tau_s
        self.rate_hz = rate_hz
        self.sim = self.build_plant(values)
        # Read-only parameters, and the run-time ones kept current by _on_parameters_set.
        self.lockstep = bool(p('lockstep'))
        self.max_steps = int(p('max_steps'))
        self.min_imu_subscribers = max(1, int(p('min_imu_subscribers')))
        self.frame_id = str(p('frame_id'))
        self.yaw_origin_rad = float(p('yaw_origin_rad'))
        self.tau_ns = round(self.tau_s * 1e9)
        self.elevon_limit_deg = self.command_timeout_s = self.lockstep_timeout_ns = 0.0
        self._on_parameters_set([])
        self.add_on_set_parameters_callback(on_set_validator(name, self._values,
                                                             log=self.get_logger().warning))
        self.add_post_set_parameters_callback(self._on_parameters_set)

        self.k = 0
        self.phase = 'startup'
        self.command: tuple[int, int, float] | None = None  # (received ns, stamp ns, dD deg)
        self.sync_topics = [t for t in p('lockstep_sync_topics') if t]
        self.sync_pending: set[str] = set()
        self.startup_replies = 0
        self.quiet_ticks = 0
        self.deadline_ns = 0
        self.timeouts = 0
        self._last_log_ns = -10**18
        self.wall = NodeClock(clock_type=ClockType.STEADY_TIME)
        self._imu_msg: Imu | None = None
        self._clock_msg = Clock()

        self.pub_imu = self.create_publisher(Imu, 'imu', LOOP_WRITER)
        self.sub_elevons = self.create_subscription(JointState, 'elevons', self._on_elevons,
                                                    RELIABLE)
        if self.lockstep:
            self.pub_clock = self.create_publisher(Clock, '/clock', LOOP_WRITER)
            self.sync_subs = [
                self.create_subscription(Float64, topic, lambda m, t=topic: self._on_sync(t),
                                         RELIABLE) for topic in self.sync_topics]
            start_topic = str(p('start_topic'))
            self.started = not start_topic
            if start_topic:
                self.create_subscription(Empty, start_topic, self._on_start, START_QOS)
            self.startup_timer = self.create_timer(STARTUP_CLOCK_PERIOD_S, self._on_startup,
                                                   clock=self.wall)
            self.create_timer(WATCHDOG_S, self._on_watchdog, clock=self.wall)
        else:
            self.create_timer(1.0 / self.rate_hz, self._on_tick, clock=self.wall)
        self.finished = False  # spin ends when set (lockstep done and exit_when_done)
        model = values.get('model', values.get('aircraft', ''))  # jsbsim_sim: the aircraft
        timing = (f'lockstep: drives /clock, one step per command (timeout '
                  f'{p("lockstep_timeout_s"):g} s wall), sync on {self.sync_topics or "none"}'
                  if self.lockstep else f'real time: {self.rate_hz:g} Hz wall clock')
        self.get_logger().info(
            f'plant model {model}, tau {self.tau_s:g} s; {timing}; max_steps '
            f'{self.max_steps or "none"}; starts with {self.min_imu_subscribers} imu readers; '
            f'out: {self.resolve_topic_name("imu")}'
            + (', /clock' if self.lockstep else '')
            + f' [reliable, volatile, keep_last 10]; in: {self.resolve_topic_name("elevons")} '
            '[reliable, volatile, keep_last 10]')

    def _p(self, name: str):
        return self.get_parameter(name).value

    def _values(self) -> dict:
        return {name: self._p(name) for name in table(self.NODE_NAME)}

    def _on_parameters_set(self, _parameters) -> None:
        """Refresh the cached run-time parameters (after a set was accepted)."""
        self.elevon_limit_deg = float(self._p('elevon_limit_deg'))
        self.command_timeout_s = float(self._p('command_timeout_s'))
        self.lockstep_timeout_ns = int(self._p('lockstep_timeout_s') * 1e9)

    @staticmethod
    def _wall_ns() -> int:
        return time.monotonic_ns()  # the steady clock of the wall timers

    def _warn(self, text: str) -> None:
        now = self._wall_ns()
        if now - self._last_log_ns >= LOG_THROTTLE_S * 1e9:
            self._last_log_ns = now
            self.get_logger().warning(text)

    def _imu_readers_matched(self) -> bool:
        return self.pub_imu.get_subscription_count() >= self.min_imu_subscribers

    # --- commands -----------------------------------------------------------------------

    def _applied_dD(self, msg: JointState) -> float | None:
        """Return dL - dR [deg] after the actuator limits, None for an unusable command."""
        try:
            left, right = adapters.joint_state_to_elevons(msg)
        except adapters.InvalidCommand as exc:
            self._warn(f'command not applied: {exc}')
            return None
        lim = self.elevon_limit_deg
        left, right = clamp(left, lim), clamp(right, lim)
        fault = getattr(self.sim, 'fault', None)
        if fault is not None and self.sim.k * self.tau_s >= fault.time_s:
            # The faulty surface between the actuator limits and the plant, as offline
            # (the same onset test as Fault.surface_arrays: t_k >= time_s).
            row = 0 if fault.surface == 'left' else 1
            value = ((1.0 - fault.loss) * (left, right)[row] if fault.kind == 'loss'
                     else fault.angle_deg)
            left, right = (value, right) if row == 0 else (left, value)
        return left - right

    def _on_elevons(self, msg: JointState) -> None:
        if self.phase == 'command':
            stamp = msg.header.stamp
            if stamp.sec * 1_000_000_000 + stamp.nanosec == self.k * self.tau_ns:
                dD = self._applied_dD(msg)
                self._advance(0.0 if dD is None else dD)
            return
        try:
            stamp = adapters.check_stamp(msg.header.stamp, 0, clock_known=False)
        except adapters.InvalidStamp as exc:
            self._warn(f'command not applied: {exc}')
            return
        dD = self._applied_dD(msg)
        if dD is not None:
            self.command = (self._wall_ns(), stamp, dD)

    # --- real time ----------------------------------------------------------------------

    def _on_tick(self) -> None:
        if self.phase == 'startup':
            if not self._imu_readers_matched():
                return
            self.phase = 'run'
        if self.k > 0:
            dD = 0.0
            if self.command is not None:
                age = (self._wall_ns() - self.command[0]) * 1e-9
                if age <= self.command_timeout_s:
                    dD = self.command[2]
                else:
                    self._warn(f'command is {age:.2f} s old: not applied (dD = 0)')
            self.sim.advance(dD)
        if self.max_steps and self.k >= self.max_steps:
            return
        self._publish_state(self.get_clock().now().nanoseconds)
        self.k += 1

    # --- lockstep -----------------------------------------------------------------------

    def _publish_clock(self) -> None:
        self._clock_msg.clock = adapters.ns_to_stamp(self.k * self.tau_ns)
        self.pub_clock.publish(self._clock_msg)

    def _ready(self) -> bool:
        """Start condition: this node's own readers and writers of the loop have matched.

        Matched counts, not the graph: a node in the graph is not yet an endpoint
        that receives what is published (DDS matches each pair on its own).
        """
        if (not self.started or not self._imu_readers_matched()
                or self.sub_elevons.get_publisher_count() < 1):
            return False
        return all(sub.get_publisher_count() >= 1 for sub in self.sync_subs)

    def _on_start(self, _msg: Empty) -> None:
        if not self.started:
            self.started = True
            self.get_logger().info('start received: stepping once the loop has matched')

    def _on_sync(self, topic: str) -> None:
        if self.phase == 'startup':
            self.startup_replies += 1
        elif self.phase == 'sync':
            self.sync_pending.discard(topic)
            if not self.sync_pending:
                self._send_state()

    def _on_startup(self) -> None:
        """Tick t = 0 until everyone is there (the references answer each tick), then go."""
        if self.phase == 'quiet':
            # Let the answers to the start-up ticks arrive before step 0.
            self.quiet_ticks += 1
            if self.quiet_ticks >= STARTUP_QUIET_TICKS:
                self.startup_timer.cancel()
                self._begin_step()
            return
        if not self._ready():
            self.startup_replies = 0
        elif self.startup_replies >= 2 * len(self.sync_topics):
            self.phase = 'quiet'
            return
        self._publish_clock()

    def _on_watchdog(self) -> None:
        if self.phase not in ('sync', 'command') or self._wall_ns() < self.deadline_ns:
            return
        self.timeouts += 1
        self._warn(f'lockstep step {self.k}: no {self.phase} within '
                   f'lockstep_timeout_s = {self._p("lockstep_timeout_s")} '
                   f'({self.timeouts} timeouts)')
        if self.phase == 'sync':
            self._send_state()
        else:
            self._advance(0.0)

    def _begin_step(self) -> None:
        if self.max_steps and self.k >= self.max_steps:
            self.phase = 'done'
            # The end of the last sample: /clock = max_steps * tau (a recording on sim
            # time then spans the simulated duration).
            self._publish_clock()
            self.get_logger().info(f'lockstep done after {self.k} steps '
                                   f'({self.timeouts} timeouts)')
            if self._p('exit_when_done'):
                self._finish()
            return
        self._publish_clock()
        if self.sync_topics:
            self.phase, self.sync_pending = 'sync', set(self.sync_topics)
            self.deadline_ns = self._wall_ns() + self.lockstep_timeout_ns
        else:
            self._send_state()

    def _finish(self) -> None:
        """Let every reader acknowledge what was sent (at most 2 s), then end the spin."""
        for pub in (self.pub_clock, self.pub_imu):
            pub.wait_for_all_acked(Duration(seconds=2.0))
        self.finished = True

    def _send_state(self) -> None:
        self.phase = 'command'
        self.deadline_ns = self._wall_ns() + self.lockstep_timeout_ns
        self._publish_state(self.k * self.tau_ns)

    def _advance(self, dD_deg: float) -> None:
        self.sim.advance(dD_deg)
        self.k += 1
        self._begin_step()

    def _publish_state(self, stamp_ns: int) -> None:
        phi, psi = self.sim.measure()
        self._imu_msg = adapters.attitude_to_imu(float(phi), float(psi), stamp_ns, self.frame_id,
                                                 self.yaw_origin_rad, self._imu_msg)
        self.pub_imu.publish(self._imu_msg)


def main(args=None) -> int:
    """Run plant_sim until SIGINT (exit 0)."""
    return run_node(PlantSim, 'plant_sim', args)


if __name__ == '__main__':
    raise SystemExit(main())
