"""ROS messages of the JSBSim flight (jsbsim_sim): NED/FRD flight state -> ENU/FLU topics.

- sensor_msgs/Imu: orientation FLU in ENU from roll phi, pitch theta (NED, nose up
  positive; FLU pitch is nose down positive, so it changes sign) and heading psi through
  :func:`msg_adapters.ros.attitude_to_quaternion`; angular velocity FLU from FRD body
  rates: (p, -q, -r) [rad/s]. Accelerations are not provided (covariance[0] = -1).
- nav_msgs/Odometry: position ENU (x east, y north, z up: altitude above ground) from
  the start point, orientation as the Imu, twist in the child (body, FLU) frame: the
  inertial velocity rotated into the body, and the body rates.
"""

from __future__ import annotations

import math

from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu

from .ros import attitude_to_quaternion, DEFAULT_YAW_ORIGIN_RAD, ns_to_stamp


def flu_rates(p_deg_s: float, q_deg_s: float, r_deg_s: float) -> tuple[float, float, float]:
    """FLU body rates [rad/s] from FRD body rates [deg/s]."""
    return math.radians(p_deg_s), -math.radians(q_deg_s), -math.radians(r_deg_s)


def flight_imu(state, stamp_ns: int, frame_id: str = 'base_link',
               yaw_origin_rad: float = DEFAULT_YAW_ORIGIN_RAD, msg: Imu | None = None) -> Imu:
    """sensor_msgs/Imu of a :class:`~p15035_autopilot.flight.jsbsim_plant.FlightState`."""
    if msg is None:
        msg = Imu()
        msg.header.frame_id = frame_id
        msg.linear_acceleration_covariance[0] = -1.0
    x, y, z, w = attitude_to_quaternion(state.phi_deg, state.psi_deg, -state.theta_deg,
                                        yaw_origin_rad)
    msg.header.stamp = ns_to_stamp(stamp_ns)
    o = msg.orientation
    o.x, o.y, o.z, o.w = float(x), float(y), float(z), float(w)
    av = msg.angular_velocity
    av.x, av.y, av.z = flu_rates(state.p_deg_s, state.q_deg_s, state.r_deg_s)
    return msg


def flight_odometry(state, stamp_ns: int, frame_id: str = 'map',
                    child_frame_id: str = 'base_link', imu: Imu | None = None,
                    msg: Odometry | None = None) -> Odometry:
    """nav_msgs/Odometry (ENU position from the start, FLU body twist) of a flight state."""
    if msg is None:
        msg = Odometry()
        msg.header.frame_id = frame_id
        msg.child_frame_id = child_frame_id
    msg.header.stamp = ns_to_stamp(stamp_ns)
    pos = msg.pose.pose.position
    pos.x, pos.y, pos.z = float(state.east_m), float(state.north_m), float(state.altitude_m)
    if imu is None:
        imu = flight_imu(state, stamp_ns)
    o = imu.orientation
    msg.pose.pose.orientation = o
    msg.twist.twist.angular = imu.angular_velocity
    v_enu = (state.v_east_m_s, state.v_north_m_s, -state.v_down_m_s)
    lin = msg.twist.twist.linear
    lin.x, lin.y, lin.z = _rotate_inverse((o.x, o.y, o.z, o.w), v_enu)
    return msg


def _rotate_inverse(q_xyzw, v) -> tuple[float, float, float]:
    """Rotate the ENU vector v into the body frame of the FLU-in-ENU quaternion q."""
    x, y, z, w = q_xyzw
    # R(q)^T v = rotation by the conjugate quaternion.
    x, y, z = -x, -y, -z
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return (float(v[0] + w * tx + y * tz - z * ty), float(v[1] + w * ty + z * tx - x * tz),
            float(v[2] + w * tz + x * ty - y * tx))
