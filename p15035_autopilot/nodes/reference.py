"""reference: roll or heading reference signals (step, square, doublet, sine).

Publishes ``roll_reference`` (std_msgs/Float64, FLU roll [rad]) or, with
``target: heading``, ``heading_reference`` (Float64, ENU yaw [rad]). The signal is
:class:`p15035_autopilot.references.Reference` in degrees.

Timing: without ``use_sim_time`` it publishes at ``rate_hz`` on the wall clock, with
t counted from the node's start. With ``use_sim_time`` it publishes once for each
``/clock`` message that reaches the next sample time (and again when the clock
repeats a time), with t the clock time, so a lockstep plant_sim sees exactly one
reference per sample.
"""

from __future__ import annotations

import math

from msg_adapters import ros as adapters
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from .params import default_parameters, describe
from .spin import run_node
from ..references import Reference, SHAPES


def reference_descriptors() -> dict:
    """Descriptor of every reference parameter."""
    return {
        'target': describe('roll (roll_reference) or heading (heading_reference)',
                           read_only=True),
        'shape': describe(f'signal shape: one of {", ".join(SHAPES)}'),
        'amplitude_deg': describe('amplitude [deg]', lo=-180.0, hi=180.0),
        'period_s': describe('square/sine period, doublet half width [s]', lo=0.2, hi=3600.0),
        'start_s': describe('time the signal starts [s]', lo=0.0, hi=1e6),
        'rate_hz': describe('publishing rate [Hz]', lo=0.1, hi=1000.0, read_only=True),
        'yaw_origin_rad': describe('ENU yaw of psi = 0 [rad] (heading target)',
                                   lo=-2 * math.pi, hi=2 * math.pi),
    }


class ReferenceNode(Node):
    """Publishes one reference signal."""

    def __init__(self) -> None:
        super().__init__('reference')
        defaults = default_parameters('reference')
        for name, descriptor in reference_descriptors().items():
            self.declare_parameter(name, defaults[name], descriptor)
        self.signal = self._signal(self._values())
        self._start_ns: int | None = None
        self._last_t_s: float | None = None
        self.add_on_set_parameters_callback(self._on_set_parameters)
        target = self._p('target')
        if target not in ('roll', 'heading'):
            raise ValueError(f"target must be 'roll' or 'heading', got {target!r}")
        self.pub = self.create_publisher(Float64, f'{target}_reference', 10)
        if self.get_parameter('use_sim_time').value:
            self.create_subscription(Clock, '/clock', self._on_clock,
                                     QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        else:
            self.create_timer(1.0 / self._p('rate_hz'), self._on_timer)

    def _p(self, name: str):
        return self.get_parameter(name).value

    def _values(self) -> dict:
        return {name: self._p(name) for name in reference_descriptors()}

    @staticmethod
    def _signal(values: dict) -> Reference:
        return Reference(values['shape'], float(values['amplitude_deg']),
                         float(values['period_s']), float(values['start_s']))

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        """Refuse a signal the core refuses."""
        values = self._values()
        values.update({p.name: p.value for p in parameters})
        try:
            self.signal = self._signal(values)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _on_timer(self) -> None:
        now = self.get_clock().now().nanoseconds
        if self._start_ns is None:
            self._start_ns = now
        self._publish((now - self._start_ns) * 1e-9)

    def _on_clock(self, msg: Clock) -> None:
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
