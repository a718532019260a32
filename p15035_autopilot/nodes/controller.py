"""controller: the lateral sliding-mode autopilot as a ROS 2 managed (lifecycle) node.

Lifecycle (rclpy.lifecycle, the states of ``ros2 lifecycle``; docs/ros.md, "Lifecycle and
engage"):

- unconfigured (start-up, unless ``autostart``): parameters declared and checked one by
  one; nothing is designed, nothing published but ``/diagnostics``.
- configure: the law is designed from the parameters (the core's checks: 1 - q*tau > 0,
  poles inside the unit circle, MR-SMC matching, the model file...); the publishers,
  subscriptions and the step timer are made. A refused design fails the transition:
  the reason is logged (ERROR) and shown on ``/diagnostics``; the node stays up,
  unconfigured, and answers GetState.
- inactive: the inputs are read, the law is not stepped and nothing is published on the
  surface topics (like PX4 offboard without a setpoint stream: no command, not a neutral
  one; whoever owns the surfaces then keeps them).
- activate: the law restarts from a fresh estimate; a command goes out on the next
  sample (imu or timer).
- deactivate: the transition returns at once; then dD ramps linearly from its last value
  to neutral over ``deactivate_ramp_s`` (floor(deactivate_ramp_s / tau_s) samples, at
  least one, the last neutral) and publishing stops.
- cleanup: the law and the entities made by configure are destroyed (unconfigured);
  shutdown: the same from any state, then the process exits 0.

``autostart`` (the main job and the launch files set it) configures and activates at
start-up; a refused configuration then ends the process with one line and exit 1. The
``~/engage`` service (std_srvs/SetBool, the MAVROS arming habit) activates (true) or
deactivates (false); it refuses with the reason while unconfigured, and engaging while the
state is unusable (no state yet, stale, out of range: the failsafe would hold).

Subscribes ``imu`` (sensor_msgs/Imu), ``roll_reference`` and ``heading_reference``
(std_msgs/Float64, rad); publishes ``elevons`` (JointState left_elevon/right_elevon,
rad), ``elevon_difference`` (rad), ``sliding_surface`` and ``reference_model_roll``
(rad; MR-SMC's reference-model roll), the scalars as geometry_msgs/Vector3Stamped in
``vector.x`` (:func:`msg_adapters.ros.stamped_scalar`), every one stamped with the Imu
stamp it answers (the node clock when no imu drives the step), and ``/diagnostics``
(lifecycle state, law, estimator, input age, the publishers matched on each input,
failsafe state and reason, the last step's values, the messages dropped on each input
and why the last one was, the callback errors; sent when the lifecycle state, the
failsafe state, its reason or the law change, when an input's publishers change, and
otherwise about once a second).

Every field of an input is checked before use. An Imu whose stamp is invalid (sec < 0,
nanosec >= 1e9, zero, more than 1 s ahead of or 60 s behind the node clock, before the
last accepted stamp) is dropped: no step, no state update. An Imu whose orientation is
not a usable unit quaternion (non-finite, zero, norm not within 1 +- 0.1) is counted
too and its error becomes the state, so the failsafe holds and names it. A reference
that is not finite or larger than 1e6 rad is dropped (the previous one stays). The
published stamps are always valid builtin_interfaces/Time. All math is the core's
:class:`~p15035_autopilot.control.autopilot.LateralAutopilot`, the same code path as
``p15035 simulate``.
"""

from __future__ import annotations

import array
from concurrent.futures import ThreadPoolExecutor, TimeoutError as FutureTimeout
import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from msg_adapters import ros as adapters
from msg_adapters import status
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool

from .params import declare, on_set_validator
from .qos import LOOP_WRITER
from .spin import run_node
from ..control.autopilot import LateralAutopilot
from ..control.failsafe import HOLD, OK, WAITING
from ..control.ramp import neutral_ramp
from ..control.supervisor import command_gaps, Supervisor, SupervisorLimits
from ..model.plant import check_qualified
from ..params.tables import autopilot_config, CONTROLLER, heading_loop

LOG_THROTTLE_S = 1.0
DIAGNOSTICS_PERIOD_S = 1.0
PARAMETER_BUDGET_S = 0.25
"""Time [s] the parameters of one SetParameters request (rclpy runs the callbacks once per
parameter, back to back) may take, waits for the worker included: past it, the rest of
the request is refused at once ('busy', send again), so every request is answered well
within 1 s (a 200-parameter request took 7.5 s before any budget). The commands do not
wait for it: see STEP_CHECK_S."""
STEP_CHECK_S = 0.01
"""The executor that runs parameter work also runs the control step. So parameter work
yields to it: before each parameter of a request, and every STEP_CHECK_S [s] while it
waits for a build, a timer step that is due runs first (:meth:`Controller._step_if_due`).
A step is then late by at most one parameter's own work (a few ms) or this."""
BURST_GAP_S = 0.01
"""Callbacks closer than this belong to one request (the next request needs a round trip)."""
BUILDS_KEPT = 8
"""Candidates (the values, their design) remembered: sent again, a change is answered at
once; the older ones not yet started are dropped."""
RESTART_ONLY = ('use_sim_time',)
"""Parameters that change the node's timing: read only after start-up (restart the node)."""
SUPERVISION_PERIOD_S = 0.2
"""The steady-clock check of silence (no command: WARN/ERROR within 1 s of a stop)."""
INPUTS = ('imu', 'roll_reference', 'heading_reference')
OUTPUTS = ('elevons', 'elevon_difference', 'sliding_surface', 'reference_model_roll',
           '/diagnostics')
QOS_10 = QoSProfile(depth=10)
SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


def qos_text(qos: QoSProfile) -> str:
    """Short text of a QoS profile (reliability, durability, depth) for the start-up line."""
    return (f'{qos.reliability.name.lower()}, {qos.durability.name.lower()}, '
            f'{qos.history.name.lower()} {qos.depth}')


class Controller(LifecycleNode):
    """Lateral DSMC / MR-SMC controller: managed node, input failsafes, validated parameters."""

    def __init__(self) -> None:
        # Undeclared names reach the on-set validator, which refuses them naming the name.
        super().__init__('controller', allow_undeclared_parameters=True)
        values = declare(self, 'controller')  # one line and exit 1 if the table refuses
        self.autopilot: LateralAutopilot | None = None  # designed by configure
        # State age, clock jumps, envelope, reference timeout, silence, hold -> neutral.
        self.supervisor = Supervisor(self._limits(values))
        self.failsafe = self.supervisor.failsafe
        self.heading = heading_loop(values)
        self.roll_ref_deg = 0.0
        self.heading_ref_deg: float | None = None
        self.trigger_imu = self._p('trigger') == 'imu'
        self.publishers_matched = dict.fromkeys(INPUTS, 0)
        self._last_log_ns = -10**18
        self._last_diagnostics_ns = -10**18  # steady clock
        self._diagnosed: tuple = ()  # what the last diagnostics said (see _publish)
        self._step_values: tuple = ()  # the last step's values for the diagnostics
        self._elevons_msg: JointState | None = None
        self.dropped = dict.fromkeys(INPUTS, 0)  # messages refused, per input
        self.drop_reason = ''  # why the last one was
        self._last_drop_log_ns = -10**18
        self.callback_errors = 0  # counted by spin.spin
        self._last_imu: tuple[int, int] | None = None  # (stamp, received) accepted [ns]
        self.lifecycle = 'unconfigured'  # the state label, kept for the diagnostics
        self.configure_error = ''  # why the last configure failed
        self._autostarting = False  # configure at start-up: its error ends the process
        self.commanding = False  # the law's commands reach the surface topics
        self.ramp: list = []  # disengage commands still to publish (see on_deactivate)
        self._last_failsafe = self.failsafe.state
        self.entities: list = []  # made by configure, destroyed by cleanup / shutdown
        self.finished = False  # set by shutdown: spin() returns, the process exits 0
        # values key -> Future of _build(values): (config, autopilot, heading loop)
        self._builds: dict = {}
        self._design_pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix='design')
        self._burst = [0.0, -1.0]  # parameter work of the request in progress [s], end
        self._callback_start = None  # time.monotonic() when the parameter being set began
        self._stepped_period_ns = -10**18  # scheduled time of the last period stepped
        self._half_period_ns = 0
        self._start_values = {name: self._p(name) for name in RESTART_ONLY}
        self._cache_parameters([])

        validator = on_set_validator('controller', self._values, self._candidate,
                                     self.get_logger().warning)
        self.add_on_set_parameters_callback(self._refuse_restart_only)
        self.add_on_set_parameters_callback(validator)
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_service(SetBool, '~/engage', self._on_engage)
        # Diagnostics also when no step runs (unconfigured, inactive, waiting for inputs,
        # or the sim clock stopped): a steady-clock check, published on a change of level
        # (a silent clock: WARN, then ERROR) and about once a second.
        self.create_timer(SUPERVISION_PERIOD_S, self._on_diagnostics_timer,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        if not self._p('autostart'):
            self.get_logger().info(
                'unconfigured (autostart false): ros2 lifecycle set '
                f'{self.get_fully_qualified_name()} configure, then activate (or call '
                f'{self.resolve_service_name("~/engage")} with true)')
            return
        self._autostarting = True
        if self.trigger_configure() != SUCCESS:
            raise ValueError(f'configure failed: {self.configure_error}')
        self._autostarting = False
        if self.trigger_activate() != SUCCESS:
            raise ValueError('activate failed')

    # --- lifecycle ----------------------------------------------------------------------

    def _transition(self, label: str) -> None:
        self.get_logger().debug(f'lifecycle: {self.lifecycle} -> {label}')
        self.lifecycle = label
        self._publish_diagnostics(self._now_ns())

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Design the law; make the publishers, subscriptions and the step timer."""
        try:
            values = self._values()
            check_qualified(values['model'], values['allow_unqualified_model'])
            config = autopilot_config(values)
            autopilot = LateralAutopilot(config)
            heading = heading_loop(values)
            limits = self._limits(values, config.tau_s)
        except (ValueError, TypeError, OSError) as exc:
            self.configure_error = ' '.join(str(exc).split())
            if not self._autostarting:  # at autostart: the process's one line says it
                self.get_logger().error(f'configure failed: {self.configure_error}')
            self._publish_diagnostics(self._now_ns())
            return FAILURE
        self.configure_error = ''
        self.autopilot, self.heading = autopilot, heading
        self.supervisor = Supervisor(limits)
        self.failsafe = self.supervisor.failsafe
        self._last_failsafe = self.failsafe.state
        self.pub_elevons = self.create_publisher(JointState, 'elevons', LOOP_WRITER)
        self.pub_dd = self.create_publisher(Vector3Stamped, 'elevon_difference', LOOP_WRITER)
        self.pub_sigma = self.create_publisher(Vector3Stamped, 'sliding_surface', LOOP_WRITER)
        self.pub_ref_model = self.create_publisher(Vector3Stamped, 'reference_model_roll',
                                                   LOOP_WRITER)
        self.entities = [self.pub_elevons, self.pub_dd, self.pub_sigma, self.pub_ref_model]
        self.pub_status, self._status_msg = None, None
        if status.LateralStatus is not None:  # the interfaces are built (make interfaces)
            self.pub_status = self.create_publisher(status.LateralStatus, 'lateral_status',
                                                    LOOP_WRITER)
            self.entities.append(self.pub_status)
        ack_topic = str(self._p('reference_ack_topic'))
        # Lockstep: plant_sim publishes the state once this node has the step's reference
        # (the reference and the state come from two writers: no order between them).
        self.pub_ack = (self.create_publisher(Float64, ack_topic, LOOP_WRITER) if ack_topic
                        else None)
        if self.pub_ack is not None:
            self.entities.append(self.pub_ack)
        # References first: when both are ready the executor takes them before imu.
        self.entities.append(self.create_subscription(
            Float64, 'roll_reference', self._on_roll_reference, 10,
            event_callbacks=self._matched_events('roll_reference')))
        self.entities.append(self.create_subscription(
            Float64, 'heading_reference', self._on_heading_reference, 10,
            event_callbacks=self._matched_events('heading_reference')))
        imu_qos = (QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
                   if self._p('imu_qos') == 'reliable' else qos_profile_sensor_data)
        self.entities.append(self.create_subscription(
            Imu, 'imu', self._on_imu, imu_qos, event_callbacks=self._matched_events('imu')))
        # The config's period: a model file's own (its rate), not the parameter's 0.2 s.
        self.timer = self.create_timer(self.autopilot.config.tau_s, self._on_timer)
        self._half_period_ns = self.timer.timer_period_ns // 2
        self.entities.append(self.timer)
        self._log_start(imu_qos)
        self._transition('inactive')
        return SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start commanding from a fresh estimate on the next sample."""
        self.autopilot.reset()
        self.heading.reset()
        self.ramp = []
        self.commanding = True
        self.get_logger().info('active: commanding the surfaces')
        self._transition('active')
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the law; ramp dD to neutral over the next samples (at once, not blocking)."""
        self.commanding = False
        last = self.failsafe.last_good if self.failsafe.state in (OK, HOLD) else None
        from_dD = last.dD_deg if last is not None else 0.0
        self.ramp = list(neutral_ramp(self.autopilot.mixer, from_dD,
                                      float(self._p('deactivate_ramp_s')),
                                      self.autopilot.config.tau_s))
        self.get_logger().info(
            f'inactive: dD {from_dD:.3g} deg ramps to neutral in {len(self.ramp)} samples, '
            'then no command is published')
        self._transition('inactive')
        return SUCCESS

    def _destroy_entities(self) -> None:
        for entity in self.entities:
            if entity in self.publishers:
                self.destroy_publisher(entity)
            elif entity in self.subscriptions:
                self.destroy_subscription(entity)
            else:
                self.destroy_timer(entity)
        self.entities = []
        self.pub_ack = self.pub_status = None
        self.autopilot = None
        self.commanding = False
        self.ramp = []
        self.publishers_matched = dict.fromkeys(INPUTS, 0)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy the law and what configure made: back to unconfigured."""
        self._destroy_entities()
        self._transition('unconfigured')
        return SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy what configure made (from any state); the process then exits 0."""
        self._destroy_entities()
        self._transition('finalized')
        self.finished = True
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Drop what configure made after a transition callback raised: unconfigured."""
        self.get_logger().error(f'lifecycle error in state {state.label}: cleaning up')
        self._destroy_entities()
        self._transition('unconfigured')
        return SUCCESS

    def _on_engage(self, request: SetBool.Request, response: SetBool.Response):
        """Engage (activate) or disengage (deactivate); refuse with the reason."""
        state = self.lifecycle
        if state in ('unconfigured', 'finalized'):
            response.success = False
            response.message = (f'refused: not configured (state {state}'
                                + (f': {self.configure_error}' if self.configure_error else '')
                                + '); configure first')
        elif request.data and state == 'active':
            response.success, response.message = True, 'already engaged (active)'
        elif not request.data and state == 'inactive':
            response.success, response.message = True, 'already disengaged (inactive)'
        elif request.data:
            fault = self.supervisor.state_fault(self._now_ns())
            if fault:
                response.success, response.message = False, f'refused: failsafe: {fault}'
            else:
                response.success = self.trigger_activate() == SUCCESS
                response.message = 'engaged (active)' if response.success else 'activate failed'
        else:
            response.success = self.trigger_deactivate() == SUCCESS
            response.message = ('disengaged (inactive): dD ramps to neutral'
                                if response.success else 'deactivate failed')
        # rclpy ties one severity to each call site: two calls.
        if response.success:
            self.get_logger().info(f'engage {request.data}: {response.message}')
        else:
            self.get_logger().warning(f'engage {request.data}: {response.message}')
        return response

    # --- parameters ---------------------------------------------------------------------

    def _p(self, name: str):
        return self.get_parameter(name).value

    def _values(self) -> dict:
        return {name: self._p(name) for name in CONTROLLER}

    def _limits(self, values: dict, tau_s: float | None = None) -> SupervisorLimits:
        """Return the supervisor's limits from the parameter values (loop period ``tau_s``)."""
        if tau_s is None:
            tau_s = self.autopilot.config.tau_s if self.autopilot else float(values['tau_s'])
        return SupervisorLimits(
            state_timeout_s=float(values['state_timeout_s']),
            reference_timeout_s=float(values['reference_timeout_s']),
            hold_s=float(values['hold_s']), max_roll_deg=float(values['max_roll_deg']),
            max_roll_reference_deg=float(values['max_roll_reference_deg']),
            **command_gaps(tau_s))

    def _cache_parameters(self, _parameters) -> None:
        """Copy the parameters the step reads into attributes (after a set is accepted)."""
        self.state_timeout_s = float(self._p('state_timeout_s'))
        self.heading_loop_on = bool(self._p('heading_loop'))
        self.reference_timeout_s = float(self._p('reference_timeout_s'))
        self.yaw_origin_rad = float(self._p('yaw_origin_rad'))

    def _refuse_restart_only(self, parameters):
        """Refuse a change of use_sim_time after start-up (the timers would stop silently)."""
        from rcl_interfaces.msg import SetParametersResult
        for p in parameters:
            if p.name in self._start_values and p.value != self._start_values[p.name]:
                return SetParametersResult(
                    successful=False, reason=f'{p.name} is read only after start-up '
                    f'(it is {self._start_values[p.name]}): restart the node to change it')
        return SetParametersResult(successful=True)

    def set_parameters_atomically(self, parameter_list):
        """Set parameters (rclpy's SetParameters service calls this once per parameter).

        Counts the time of each call, rclpy's own work included, against the request's
        PARAMETER_BUDGET_S, and refuses the rest of the request at once ('busy', send
        again) once it is spent. First runs the control step if it is due (STEP_CHECK_S).
        """
        from rcl_interfaces.msg import SetParametersResult
        t0 = time.monotonic()
        spent, end = self._burst
        if t0 - end > BURST_GAP_S:  # a new request
            spent = 0.0
        elif spent > PARAMETER_BUDGET_S:
            self._burst = [spent, time.monotonic()]
            return SetParametersResult(
                successful=False, reason=f'busy: this request took {spent:.3f} s of parameter '
                f'work (budget {PARAMETER_BUDGET_S:g} s, so that the commands keep flowing): '
                'send the rest again')
        self._step_if_due()
        self._burst, self._callback_start = [spent, t0], t0
        try:
            return super().set_parameters_atomically(parameter_list)
        finally:
            t1 = time.monotonic()
            self._burst, self._callback_start = [spent + (t1 - t0), t1], None

    def _budget_left(self) -> float:
        """Return what is left [s] of the request's PARAMETER_BUDGET_S (this call included)."""
        if self._callback_start is None:  # set from inside the node: no request
            return PARAMETER_BUDGET_S
        spent = self._burst[0] + time.monotonic() - self._callback_start
        return max(0.0, PARAMETER_BUDGET_S - spent)

    @staticmethod
    def _key(values: dict) -> tuple:
        """Return a hashable key of parameter values (rclpy gives arrays as array.array)."""
        return tuple((k, tuple(v) if isinstance(v, (list, tuple, array.array)) else v)
                     for k, v in values.items())

    @staticmethod
    def _build(values: dict):
        """Return what ``values`` fly: (AutopilotConfig, LateralAutopilot, HeadingLoop).

        Runs in the worker thread (reading and checking a model file, designing): never
        on the control path. Raises ValueError (or TypeError, OSError) with the reason.
        """
        config = autopilot_config(values)
        check_qualified(values['model'], values['allow_unqualified_model'])
        return config, LateralAutopilot(config), heading_loop(values)

    def _built(self, values: dict, wait_s: float):
        """Return ``_build(values)``; wait at most ``wait_s`` for it.

        The build (the table's checks, reading and checking a model file, the design:
        1-30 ms for the paper's model, 3 s for the factored model's first design) runs
        in the worker thread; one not done within ``wait_s`` goes on off the control
        path (the current design flies): the change is refused for now ('designing'),
        and accepted or refused at once when it is sent again.
        """
        key = self._key(values)
        future = self._builds.get(key)
        if future is None:
            future = self._remember(key, self._design_pool.submit(self._build, values))
        deadline = time.monotonic() + wait_s
        while True:
            try:
                return future.result(timeout=max(0.0, min(STEP_CHECK_S,
                                                          deadline - time.monotonic())))
            except FutureTimeout:
                self._step_if_due()
                if time.monotonic() >= deadline:
                    break
        raise ValueError(
            'designing: checking and designing these values takes longer than this '
            f"request's parameter budget ({PARAMETER_BUDGET_S:g} s); it goes on off the "
            'control path (the current design flies): send the change again in a moment')

    def _remember(self, key: tuple, future):
        while len(self._builds) >= BUILDS_KEPT:
            self._builds.pop(next(iter(self._builds))).cancel()  # if not yet started
        self._builds[key] = future
        return future

    def _candidate(self, values: dict) -> None:
        """Check what a set of ``values`` would fly (raise with the reason if refused).

        Unconfigured, only the table's checks apply: configure designs (and may refuse).
        The heavy part runs in the worker (:meth:`_built`); the executor waits for it
        only within the request's budget.
        """
        self._limits(values)
        if self.autopilot is None:
            return
        self._built(values, self._budget_left())

    def _on_parameters_set(self, parameters) -> None:
        """Apply an accepted set: fly the design checked a moment ago, heading loop, limits.

        The new autopilot replaces the old one in one assignment between two steps (both
        run in the executor thread): a step flies the old design or the new one, whole.
        """
        values = self._values()
        if self.autopilot is None:  # unconfigured: configure designs from the values
            self._cache_parameters(parameters)
            return
        future = self._builds.pop(self._key(values), None)
        try:
            # Validated a moment ago: done, unless the values were set another way.
            built = (future.result() if future is not None and future.done()
                     else self._build(values))
        except Exception as exc:  # noqa: B902 (validated in on-set: not expected; answer)
            self.get_logger().error(f'parameter change not applied: {exc}')
        else:
            config, autopilot, heading = built
            if config != self.autopilot.config:
                self.autopilot = autopilot
                # Names only: the whole config is long to format and write (ms).
                self.get_logger().info(f're-designed the law ({config.law}): '
                                       + ', '.join(p.name for p in parameters) + ' changed')
            if (heading.gain, heading.integral_gain_per_s, heading.bank_limit_deg) != (
                    self.heading.gain, self.heading.integral_gain_per_s,
                    self.heading.bank_limit_deg):
                self.heading = heading
        self.supervisor.set_limits(self._limits(values))
        self._cache_parameters(parameters)

    # --- inputs -------------------------------------------------------------------------

    def _now_ns(self) -> int:
        """Return the node clock [ns] (the supervisor notes a jump back)."""
        now = self.get_clock().now().nanoseconds
        if self.supervisor.observe_clock(now):
            self.get_logger().warning(
                f'clock went back {self.supervisor.clock_jump_s:.2f} s: holding until a '
                'fresh state arrives')
        return now

    def _log_start(self, imu_qos: QoSProfile) -> None:
        """One INFO line: law, estimator, rates, topics with QoS, lockstep or real time."""
        cfg = self.autopilot.config
        sim = bool(self._p('use_sim_time'))
        step = ('one step per imu sample' if self.trigger_imu
                else f'timer {1.0 / cfg.tau_s:g} Hz on the {"sim" if sim else "wall"} clock')
        ref_timeout = (f'{self.reference_timeout_s:g} s' if self.reference_timeout_s > 0
                       else 'never')
        self.get_logger().info(
            f'configured: law {cfg.law}, estimator {cfg.estimator}, model {cfg.model}, '
            f'tau {cfg.tau_s:g} s '
            f'({step}); {"sim time (/clock)" if sim else "wall time"}; '
            f'in: {self.resolve_topic_name("imu")} [{qos_text(imu_qos)}], '
            f'{self.resolve_topic_name("roll_reference")} and '
            f'{self.resolve_topic_name("heading_reference")} [{qos_text(QOS_10)}] '
            f'(reference timeout {ref_timeout}, heading loop '
            f'{"on" if self.heading_loop_on else "off"}); out: '
            + ', '.join(self.resolve_topic_name(t) for t in OUTPUTS[:-1])
            + f' [{qos_text(LOOP_WRITER)}], /diagnostics [{qos_text(QOS_10)}]; '
            f'elevon limit {cfg.elevon_limit_deg:g} deg; deactivate ramp '
            f'{self._p("deactivate_ramp_s"):g} s; '
            + (f'{self.resolve_topic_name("lateral_status")} (p15035_msgs/LateralStatus)'
               if status.LateralStatus is not None else f'no lateral_status: {status.MISSING}'))

    def _drop(self, topic: str, reason: str) -> None:
        """Count a refused message of ``topic`` (shown on /diagnostics) and log it."""
        self.dropped[topic] += 1
        self.drop_reason = f'{topic}: {reason}'
        self.get_logger().debug(f'dropped {self.drop_reason}')  # every one; the WARN is throttled
        now = time.monotonic_ns()
        if now - self._last_drop_log_ns >= LOG_THROTTLE_S * 1e9:
            self._last_drop_log_ns = now
            self.get_logger().warning(f'dropped {self.drop_reason} '
                                      f'({self.dropped[topic]} dropped on {topic})')

    def _on_roll_reference(self, msg: Float64) -> None:
        try:
            self.roll_ref_deg = math.degrees(adapters.reference_rad(msg))
        except adapters.InvalidReference as exc:
            self._drop('roll_reference', str(exc))
        else:
            self.supervisor.reference(self._now_ns())
        if self.pub_ack is not None:
            self.pub_ack.publish(msg)

    def _on_heading_reference(self, msg: Float64) -> None:
        try:
            value = adapters.reference_rad(msg)
        except adapters.InvalidReference as exc:
            self._drop('heading_reference', str(exc))
        else:
            self.supervisor.reference(self._now_ns())
            self.heading_ref_deg = adapters.enu_yaw_to_psi_deg(value, self.yaw_origin_rad)
        if self.pub_ack is not None:
            self.pub_ack.publish(msg)

    def _matched_events(self, topic: str) -> SubscriptionEventCallbacks:
        def on_matched(info) -> None:
            self.publishers_matched[topic] = info.current_count
            self._publish_diagnostics(self._now_ns())
        return SubscriptionEventCallbacks(matched=on_matched)

    def _imu_stamp(self, msg: Imu, now: int) -> int:
        """Return the checked stamp [ns] of an Imu (InvalidStamp if it is not usable).

        The order check restarts when the source was silent for state_timeout_s or
        the node clock went back (a restarted simulation).
        """
        last = None
        if self._last_imu is not None:
            last_stamp, last_received = self._last_imu
            if last_received <= now <= last_received + self.state_timeout_s * 1e9:
                last = last_stamp
        stamp = adapters.check_stamp(msg.header.stamp, now, last, clock_known=now > 0)
        self._last_imu = (stamp, now)
        return stamp

    def _on_imu(self, msg: Imu) -> None:
        now = self._now_ns()
        try:
            stamp = self._imu_stamp(msg, now)
        except adapters.InvalidStamp as exc:
            self._drop('imu', str(exc))
            return
        try:
            phi, psi = adapters.imu_to_attitude(msg, self.yaw_origin_rad)
        except adapters.InvalidAttitude as exc:
            self._drop('imu', str(exc))
            self.supervisor.state(now, stamp, error=str(exc))
        else:
            last = self.supervisor.sample
            previous = last.psi_deg if last and not last.error else None
            self.supervisor.state(now, stamp, phi, adapters.unwrap_deg(previous, psi))
        if self.trigger_imu:
            self._step(now, stamp)

    def _on_timer(self) -> None:
        """Timer step: one per period of the timer, run by the executor or by parameter work.

        Each step is booked to its period's scheduled time (the timer's grid); the
        executor's call for a period that parameter work already stepped
        (:meth:`_step_if_due`) is skipped, so no period is stepped twice and the steps
        keep the timer's phase.
        """
        left = self.timer.time_until_next_call()
        if self.autopilot is None or left is None:
            return
        now = self._now_ns()
        # rcl has moved the timer on to its next call (left > 0): this call's period began
        # one period before it.
        scheduled = now + left - (2 * self._half_period_ns if left > 0 else 0)
        if scheduled - self._stepped_period_ns < self._half_period_ns:
            return  # this period's step already ran, inside a parameter request
        self._stepped_period_ns = scheduled
        self._timer_step(now)

    def _timer_step(self, now: int) -> None:
        if not self.trigger_imu or self.supervisor.state_fault(now):
            self._step(now, now)

    def _step_if_due(self) -> None:
        """Run the timer's step now if one is due (called from inside parameter work).

        The timer stays ready until the executor calls it, after the request: meanwhile
        the periods are counted here, from the one it is waiting for.
        """
        timer = getattr(self, 'timer', None)
        if self.autopilot is None or timer is None or timer not in self.entities:
            return
        left = timer.time_until_next_call()
        if left is None or left > 0:
            return
        now = self._now_ns()
        due = max(now + left, self._stepped_period_ns + 2 * self._half_period_ns)
        if now >= due:
            self._stepped_period_ns = due
            self._timer_step(now)

    def _on_diagnostics_timer(self) -> None:
        """Publish when the level changed (a silent clock: WARN, then ERROR) or each second."""
        steady = time.monotonic_ns()
        if (steady - self._last_diagnostics_ns >= DIAGNOSTICS_PERIOD_S * 1e9
                or self._diagnosed[:2] != self._status(steady)):
            self._publish_diagnostics(self._now_ns())

    # --- the step -----------------------------------------------------------------------

    def _step(self, now_ns: int, stamp_ns: int) -> None:
        """Active: one law step; deactivated: the next ramp command; else nothing."""
        if self.commanding:
            self._control(now_ns, stamp_ns)
        elif self.ramp:
            self._publish(self.ramp.pop(0), None, stamp_ns, now_ns, math.nan)
            if not self.ramp:
                self.get_logger().debug('deactivate ramp done: surfaces neutral, '
                                        'publishing stopped')

    def _roll_reference(self, now_ns: int) -> tuple[float, str]:
        """Roll reference [deg] for this step and why it is refused ('' if accepted).

        An expired reference (``Supervisor.reference_expired``) gives wings level (0 deg).
        """
        if self.supervisor.reference_expired(now_ns):
            if self.heading_loop_on:
                self.heading.reset()
            return 0.0, ''
        if self.heading_loop_on:
            if self.heading_ref_deg is None:
                ref = 0.0
            elif not math.isfinite(self.heading_ref_deg):
                return math.nan, 'heading reference is not finite'
            else:
                ref = self.heading.step(self.heading_ref_deg, self.supervisor.sample.psi_deg)
        else:
            ref = self.roll_ref_deg
        return ref, self.supervisor.reference_fault(ref)

    def _control(self, now_ns: int, stamp_ns: int) -> None:
        """One controller step: law command if inputs are good, else hold or neutral."""
        sup = self.supervisor
        reason = sup.state_fault(now_ns)
        ref, result = math.nan, None
        if not reason:
            ref, reason = self._roll_reference(now_ns)
        if not reason:
            if sup.recovering():
                self.autopilot.reset()
                self.heading.reset()
            s = sup.sample
            try:
                result = self.autopilot.step(np.array([s.phi_deg, s.psi_deg]), ref)
            except (FloatingPointError, ValueError) as exc:
                reason = f'law failed: {exc}'
        if result is not None and not reason:
            command = sup.good(result.command, now_ns)
        else:
            held = sup.bad(now_ns, reason)
            command = held if held is not None else self.autopilot.mixer.neutral()
            self._log_fault(now_ns, reason)
        if self.failsafe.state != self._last_failsafe:
            self.get_logger().debug(f'failsafe {self._last_failsafe} -> {self.failsafe.state}'
                                    + (f': {reason}' if reason else ''))
            self._last_failsafe = self.failsafe.state
        self._publish(command, result, stamp_ns, now_ns, ref)

    def _log_fault(self, now_ns: int, reason: str) -> None:
        if self.failsafe.state == WAITING:
            return
        if now_ns - self._last_log_ns >= LOG_THROTTLE_S * 1e9 or now_ns < self._last_log_ns:
            self._last_log_ns = now_ns
            self.get_logger().error(f'failsafe {self.failsafe.state}: {reason}')

    def _safe(self, command):
        """Return the command if finite and within limits, else neutral surfaces."""
        lim = self.autopilot.config.mixer.elevon_limit_deg
        ok = all(math.isfinite(v) and abs(v) <= lim + 1e-9
                 for v in (command.left_deg, command.right_deg))
        return command if ok else self.autopilot.mixer.neutral()

    def _publish(self, command, result, stamp_ns: int, now_ns: int, ref: float) -> None:
        """Elevons first (the plant waits for them), then the surfaces and diagnostics.

        Diagnostics go out when the failsafe state, its reason or the law changed,
        else at most once per DIAGNOSTICS_PERIOD_S (ROS convention, about 1 Hz).
        """
        command = self._safe(command)
        stamp_ns = adapters.valid_stamp_ns(stamp_ns, now_ns)
        self._elevons_msg = adapters.elevons_to_joint_state(
            command.left_deg, command.right_deg, stamp_ns, self._elevons_msg)
        self.pub_elevons.publish(self._elevons_msg)
        self.pub_dd.publish(adapters.deg_to_stamped_rad(command.dD_deg, stamp_ns))
        if result is not None and math.isfinite(result.sigma):
            self.pub_sigma.publish(adapters.stamped_scalar(float(result.sigma), stamp_ns))
            roll_model = float(result.reference_outputs[0])
            if self.autopilot.config.law == 'mrsmc' and math.isfinite(roll_model):
                self.pub_ref_model.publish(adapters.deg_to_stamped_rad(roll_model, stamp_ns))
        if self.pub_status is not None:
            fs = self.failsafe
            self._status_msg = status.lateral_status(
                stamp_ns, self.autopilot.config.law,
                fs.state.lower() if self.commanding else 'ramp', ref,
                sample.phi_deg if (sample := self.supervisor.sample) else math.nan,
                result.sigma if result is not None else math.nan, command.dD_deg,
                command.saturated, fs.reason if fs.state != OK else '', self._status_msg)
            self.pub_status.publish(self._status_msg)
        self._step_values = (command.saturated, ref, command.dD_deg)
        steady = time.monotonic_ns()
        self.supervisor.commanded(steady)
        if (self._diagnosed != (*self._status(steady), self.autopilot.config.law,
                                self.lifecycle)
                or steady - self._last_diagnostics_ns >= DIAGNOSTICS_PERIOD_S * 1e9):
            self._publish_diagnostics(now_ns)

    def _status(self, steady_ns: int) -> tuple[str, str]:
        """Level and message of the diagnostics: the supervisor's, or the lifecycle's."""
        if self.lifecycle != 'active':
            # Not commanding is what was asked for: OK, unless configure failed.
            if self.configure_error:
                return 'ERROR', f'{self.lifecycle}: configure failed: {self.configure_error}'
            return 'OK', f'{self.lifecycle}: not commanding'
        return self.supervisor.status(steady_ns)

    def _publish_diagnostics(self, now_ns: int) -> None:
        """Diagnostics: law, estimator, input age and publishers, failsafe, last step."""
        sup = self.supervisor
        fs = sup.failsafe
        law = self.autopilot.config.law if self.autopilot else self._p('law')
        estimator = self.autopilot.config.estimator if self.autopilot else self._p('estimator')
        self._last_diagnostics_ns = steady = time.monotonic_ns()
        level, message = self._status(steady)
        self._diagnosed = (level, message, law, self.lifecycle)
        age = (now_ns - sup.sample.received_ns) * 1e-9 if sup.sample else math.inf
        matched = self.publishers_matched
        step = ()
        if self._step_values:
            saturated, ref, dD = self._step_values
            step = (('saturated', saturated), ('roll_reference_deg', f'{ref:.6g}'),
                    ('dD_deg', f'{dD:.6g}'))
        dropped = self.dropped
        self.pub_diag.publish(adapters.diagnostic_array(
            adapters.valid_stamp_ns(now_ns, 0),
            f'{self.get_fully_qualified_name()}: lateral autopilot',
            self.get_fully_qualified_name(),
            level, message, [
                ('lifecycle_state', self.lifecycle), ('law', law), ('estimator', estimator),
                ('input_age_s', f'{age:.3f}'),
                ('failsafe_state', fs.state), ('reason', fs.reason),
                ('reference', 'expired: wings level' if sup.reference_note else 'ok'),
                ('command', sup.silence(steady)[1] or 'flowing'),
                ('clock_jumps_back', sup.clock_jumps),
                ('imu_publishers', matched['imu']),
                ('roll_reference_publishers', matched['roll_reference']),
                ('heading_reference_publishers', matched['heading_reference']),
                ('imu_dropped', dropped['imu']),
                ('roll_reference_dropped', dropped['roll_reference']),
                ('heading_reference_dropped', dropped['heading_reference']),
                ('last_drop', self.drop_reason), ('callback_errors', self.callback_errors),
                *step]))


def main(args=None) -> int:
    """Run the controller until SIGINT (exit 0)."""
    return run_node(Controller, 'controller', args)


if __name__ == '__main__':
    raise SystemExit(main())
