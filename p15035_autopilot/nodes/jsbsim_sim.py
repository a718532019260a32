"""jsbsim_sim: the JSBSim flying wing closing the lateral loop over ROS 2.

The plant_sim node's loop (real time, or lockstep driving ``/clock``; see
:mod:`p15035_autopilot.nodes.plant_sim`) around the 6-DOF aircraft of ``p15035 fly``
(:class:`~p15035_autopilot.flight.fly.FlightPlant`): the longitudinal hold flies pitch,
altitude and airspeed inside, the controller's dD = dL - dR from ``elevons`` is added
through the mixer dL = dA + dD/2, dR = dA - dD/2 (dA from the hold, the per-surface
limits of the aircraft), and the FDM runs at ``fdm_rate_hz`` between samples.

Publishes ``imu`` (sensor_msgs/Imu: orientation FLU in ENU, FLU body rates) at the
sample rate, and ``odom`` (nav_msgs/Odometry: ENU position from the start, FLU twist),
both stamped with the sample time. A flight that leaves the aircraft's envelope stops
stepping and says why in the log.
"""

from __future__ import annotations

from msg_adapters import flight_ros
from nav_msgs.msg import Odometry

from .params import describe
from .plant_sim import plant_descriptors, PlantSim, RELIABLE
from .spin import run_node
from ..plant import TAU_S

PLANT_ONLY = ('model', 'gain_scale', 'pole_scale', 'x0', 'disturbance_deg',
              'disturbance_sine_deg', 'disturbance_period_s', 'noise_deg', 'elevon_limit_deg')
"""plant_sim parameters that have no meaning for the 6-DOF aircraft."""


def jsbsim_descriptors() -> dict:
    """Descriptor of every jsbsim_sim parameter (aircraft changes need a restart)."""
    d = describe
    out = {k: v for k, v in plant_descriptors().items() if k not in PLANT_ONLY}
    out.update({
        'aircraft': d('aircraft name or ROOT/aircraft/NAME/NAME.xml', read_only=True),
        'fdm_rate_hz': d('JSBSim rate [Hz]; a whole multiple of the sample rate', lo=100.0,
                         hi=10000.0, read_only=True),
        'turbulence': d('none, light, moderate or severe (MIL-F-8785C / Tustin)',
                        read_only=True),
        'odom_frame_id': d('Odometry header frame_id', read_only=True),
        'elevon_limit_deg': d('unused: the aircraft file gives the surface limits',
                              lo=0.5, hi=90.0),
    })
    out['seed'] = d('turbulence seed', lo=0, hi=2**31 - 1, integer=True, read_only=True)
    return out


class JSBSimSim(PlantSim):
    """The JSBSim aircraft behind the plant_sim loop."""

    NODE_NAME = 'jsbsim_sim'

    def descriptors(self) -> dict:
        """Parameter descriptors of jsbsim_sim."""
        return jsbsim_descriptors()

    def build_plant(self):
        """Return the FlightPlant (trimmed, started) the parameters describe."""
        from ..flight.aircraft import find_aircraft
        from ..flight.fly import FlightPlant
        p = self._p
        fdm_rate = float(p('fdm_rate_hz'))
        sample_s = TAU_S if p('lockstep') else 1.0 / float(p('rate_hz'))
        steps = fdm_rate * sample_s
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(f'fdm_rate_hz ({fdm_rate:g}) must be a whole multiple of the '
                             f'sample rate ({1 / sample_s:g} Hz)')
        craft = FlightPlant(find_aircraft(str(p('aircraft'))), fdm_rate, str(p('turbulence')),
                            int(p('seed')), int(round(steps)))
        self._odom_msg = None
        self.pub_odom = self.create_publisher(Odometry, 'odom', RELIABLE)
        self.get_logger().info(
            f'{craft.aircraft.name}: trim {craft.trim.airspeed_m_s:g} m/s at '
            f'{craft.trim.altitude_m:g} m, dA {craft.trim.dA_deg:.2f} deg, throttle '
            f'{craft.trim.throttle:.3f}; FDM {fdm_rate:g} Hz, turbulence {p("turbulence")}')
        return _Plant(self, craft)

    def _applied_dD(self, msg):
        """Return dL - dR [deg] of the controller's command (the aircraft clips surfaces)."""
        from msg_adapters import ros as adapters
        try:
            left, right = adapters.joint_state_to_elevons(msg)
        except adapters.InvalidCommand as exc:
            self._warn(f'command not applied: {exc}')
            return None
        return left - right

    def _publish_state(self, stamp_ns: int) -> None:
        st = self.sim.craft.state()
        self._imu_msg = flight_ros.flight_imu(st, stamp_ns, self.frame_id, self.yaw_origin_rad,
                                              self._imu_msg)
        self.pub_imu.publish(self._imu_msg)
        self._odom_msg = flight_ros.flight_odometry(
            st, stamp_ns, str(self._p('odom_frame_id')), self.frame_id, self._imu_msg,
            self._odom_msg)
        self.pub_odom.publish(self._odom_msg)


class _Plant:
    """measure/advance of the plant_sim loop on a FlightPlant, with the envelope stop."""

    def __init__(self, node: JSBSimSim, craft) -> None:
        self.node = node
        self.craft = craft

    def measure(self):
        return self.craft.measure()

    def advance(self, dD_deg: float) -> None:
        if self.node.max_steps and self.node.k >= self.node.max_steps:
            return
        self.craft.advance(dD_deg)
        reason = self.craft.outside()
        if reason:
            self.node.get_logger().error(f'flight left the envelope ({reason}): stopped '
                                         f'at sample {self.node.k + 1}')
            self.node.max_steps = self.node.k + 1


def main(args=None) -> int:
    """Run jsbsim_sim until SIGINT (exit 0)."""
    return run_node(JSBSimSim, 'jsbsim_sim', args)


if __name__ == '__main__':
    raise SystemExit(main())
