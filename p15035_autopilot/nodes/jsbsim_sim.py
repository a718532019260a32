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

from .plant_sim import PlantSim, RELIABLE
from .spin import run_node


class JSBSimSim(PlantSim):
    """The JSBSim aircraft behind the plant_sim loop (parameters: the jsbsim_sim table)."""

    NODE_NAME = 'jsbsim_sim'

    def sample_period_s(self, values: dict) -> float:
        """Return the sample period [s]: 1 / rate_hz, in lockstep as in real time."""
        return 1.0 / float(values['rate_hz'])

    def build_plant(self, values: dict):
        """Return the FlightPlant (trimmed, started) the parameter values describe."""
        from ..flight.aircraft import find_aircraft
        from ..flight.fly import FlightPlant
        fdm_rate = float(values['fdm_rate_hz'])
        sample_s = self.tau_s
        steps = fdm_rate * sample_s
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(f'fdm_rate_hz ({fdm_rate:g}) must be a whole multiple of the '
                             f'sample rate ({1 / sample_s:g} Hz)')
        craft = FlightPlant(find_aircraft(str(values['aircraft'])), fdm_rate,
                            str(values['turbulence']), int(values['seed']), int(round(steps)))
        self._odom_msg = None
        self.odom_frame_id = str(values['odom_frame_id'])
        self.pub_odom = self.create_publisher(Odometry, 'odom', RELIABLE)
        self.get_logger().info(
            f'{craft.aircraft.name}: trim {craft.trim.airspeed_m_s:g} m/s at '
            f'{craft.trim.altitude_m:g} m, dA {craft.trim.dA_deg:.2f} deg, throttle '
            f'{craft.trim.throttle:.3f}; FDM {fdm_rate:g} Hz, turbulence '
            f'{values["turbulence"]}')
        return _Plant(self, craft)

    def _on_parameters_set(self, _parameters) -> None:
        """Refresh the cached run-time parameters (the aircraft file has the limits)."""
        self.elevon_limit_deg = float('inf')
        self.command_timeout_s = float(self._p('command_timeout_s'))
        self.lockstep_timeout_ns = int(self._p('lockstep_timeout_s') * 1e9)

    def _publish_state(self, stamp_ns: int) -> None:
        st = self.sim.craft.state()
        self._imu_msg = flight_ros.flight_imu(st, stamp_ns, self.frame_id, self.yaw_origin_rad,
                                              self._imu_msg)
        self.pub_imu.publish(self._imu_msg)
        self._odom_msg = flight_ros.flight_odometry(st, stamp_ns, self.odom_frame_id,
                                                    self.frame_id, self._imu_msg,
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
