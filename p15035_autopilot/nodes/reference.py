"""reference: roll or heading reference signals (step, square, doublet, sine).

Publishes ``roll_reference`` (std_msgs/Float64, FLU roll [rad]) or, with
``target: heading``, ``heading_reference`` (Float64, ENU yaw [rad]). The signal is
:class:`p15035_autopilot.model.references.Reference` in degrees.

Timing: without ``use_sim_time`` it publishes at ``rate_hz`` on the wall clock, with
t counted from the node's start. With ``use_sim_time`` it publishes once for each
``/clock`` message that reaches the next sample time (and again when the clock
repeats a time), with t the clock time, so a lockstep plant_sim sees exactly one
reference per sample.
"""

from __future__ import annotations


from msg_adapters import ros as adapters
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from .params import declare, on_set_validator
from .qos import LOOP_WRITER
from .spin import run_node
from ..params.tables import REFERENCE, reference_signal


class ReferenceNode(Node):
    """Publishes one reference signal."""

    def __init__(self) -> None:
        # Undeclared names reach the on-set validator, which refuses them naming the name.
        super().__init__('reference', allow_undeclared_parameters=True)
        values = declare(self, 'reference')  # refuses a target other than roll or heading
        self.signal = reference_signal(values)
        self._start_ns: int | None = None
        self._last_t_s: float | None = None
        self.add_on_set_parameters_callback(on_set_validator(
            'reference', self._values, reference_signal, self.get_logger().warning))
        self.add_post_set_parameters_callback(self._on_parameters_set)
        target = values['target']
        self.pub = self.create_publisher(Float64, f'{target}_reference', LOOP_WRITER)
        if self.get_parameter('use_sim_time').value:
            self.create_subscription(Clock, '/clock', self._on_clock,
                                     QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        else:
            self.create_timer(1.0 / self._p('rate_hz'), self._on_timer)
        sig = self.signal
        timing = ('one sample per /clock tick (sim time, lockstep)'
                  if self.get_parameter('use_sim_time').value
                  else f'{self._p("rate_hz"):g} Hz on the wall clock (real time)')
        self.get_logger().info(
            f'{target} reference {sig.shape}, amplitude {sig.amplitude_deg:g} deg, period '
            f'{sig.period_s:g} s, start {sig.start_s:g} s; {timing}; out: '
            f'{self.resolve_topic_name(target + "_reference")} [reliable, volatile, '
            'keep_last 10]')

    def _p(self, name: str):
        return self.get_parameter(name).value

    def _values(self) -> dict:
        return {name: self._p(name) for name in REFERENCE}

    def _on_parameters_set(self, _parameters) -> None:
        """Apply an accepted set: the new signal (validated in the on-set callback)."""
        self.signal = reference_signal(self._values())

    def _on_timer(self) -> None:
        now = self.get_clock().now().nanoseconds
        if self._start_ns is None:
            self._start_ns = now
        self._publish((now - self._start_ns) * 1e-9)

    def _on_clock(self, msg: Clock) -> None:
        if self.pub.get_subscription_count() < self._p('min_subscribers'):
            return  # not every reader has matched yet: plant_sim keeps ticking t = 0
        try:
            t = adapters.check_stamp(msg.clock, 0, clock_known=False) * 1e-9
        except adapters.InvalidStamp as exc:
            self.get_logger().warning(f'/clock dropped: {exc}', throttle_duration_sec=5.0)
            return
        last = self._last_t_s
        if last is None or t == last or t >= last + 1.0 / self._p('rate_hz') - 1e-9:
            self._last_t_s = t
            self._publish(t)

    def _publish(self, t_s: float) -> None:
        value_deg = self.signal(t_s)
        if self._p('target') == 'heading':
            msg = Float64(data=adapters.psi_deg_to_enu_yaw(value_deg, self._p('yaw_origin_rad')))
        else:
            msg = adapters.deg_to_float64(value_deg)
        self.pub.publish(msg)


def main(args=None) -> int:
    """Run the reference node until SIGINT (exit 0)."""
    return run_node(ReferenceNode, 'reference', args)


if __name__ == '__main__':
    raise SystemExit(main())
