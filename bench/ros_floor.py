"""Bare rclpy processes: the floor our nodes are measured against (bench (c) and (d)).

    python bench/ros_floor.py relay       # imu -> elevons (stamp copied), reference -> ack
    python bench/ros_floor.py echo-clock  # /clock -> roll_reference (a reference's answer)
    python bench/ros_floor.py driver N    # plant_sim's lockstep handshake, N steps

Same QoS (reliable, depth 10), same executor and spin loop as the nodes
(:func:`p15035_autopilot.nodes.spin.run_node`: the events executor, the stop flag,
``gc.freeze`` after start-up), same message types; nothing else: no parameters, no
law, no adapters, no diagnostics. ``driver`` does what plant_sim does in lockstep:
tick ``/clock`` = 0 until the echo and the relay have matched and answered, then per
step publish ``/clock`` = k*tau, wait for one ``roll_reference_ack`` (the relay's
echo of the reference), publish ``imu`` stamped k*tau, wait for the ``elevons``
stamped k*tau, advance: the main job's handshake.
"""

from __future__ import annotations

import sys

from p15035_autopilot.system.stop import install

TAU_NS = 200_000_000


def relay_node():
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node = Node('controller')  # the name the benches wait for
    out = JointState(name=['left_elevon', 'right_elevon'], position=[0.0, 0.0])
    pub = node.create_publisher(JointState, 'elevons', qos)

    def on_imu(msg: Imu) -> None:
        out.header.stamp = msg.header.stamp
        pub.publish(out)

    node.create_subscription(Imu, 'imu', on_imu, qos)
    ack = node.create_publisher(Float64, 'roll_reference_ack', qos)
    node.create_subscription(Float64, 'roll_reference', ack.publish, qos)
    return node


def echo_clock_node():
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node = Node('reference')
    out = Float64(data=0.0)
    pub = node.create_publisher(Float64, 'roll_reference', qos)
    node.create_subscription(Clock, '/clock', lambda _msg: pub.publish(out), qos)
    return node


def driver_node(steps: int):
    from rclpy.clock import Clock as NodeClock, ClockType
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node = Node('plant_sim')
    state = {'k': 0, 'phase': 'startup', 'replies': 0}
    clock, imu = Clock(), Imu()
    pub_clock = node.create_publisher(Clock, '/clock', qos)
    pub_imu = node.create_publisher(Imu, 'imu', qos)

    def set_stamp(stamp, ns):
        stamp.sec, stamp.nanosec = divmod(ns, 1_000_000_000)

    def begin():
        if state['k'] >= steps:
            state['phase'] = 'done'
            return
        set_stamp(clock.clock, state['k'] * TAU_NS)
        state['phase'] = 'sync'
        pub_clock.publish(clock)

    def on_reference(_msg):
        if state['phase'] == 'startup':
            state['replies'] += 1
        elif state['phase'] == 'sync':
            state['phase'] = 'command'
            set_stamp(imu.header.stamp, state['k'] * TAU_NS)
            pub_imu.publish(imu)

    def on_elevons(msg):
        stamp = msg.header.stamp
        if (state['phase'] == 'command'
                and stamp.sec * 1_000_000_000 + stamp.nanosec == state['k'] * TAU_NS):
            state['k'] += 1
            begin()

    ref_sub = node.create_subscription(Float64, 'roll_reference_ack', on_reference, qos)
    elevons_sub = node.create_subscription(JointState, 'elevons', on_elevons, qos)

    def on_startup():
        if state['phase'] != 'startup':
            return
        ready = (pub_imu.get_subscription_count() >= 2 and elevons_sub.get_publisher_count() >= 1
                 and ref_sub.get_publisher_count() >= 1)
        if not ready:
            state['replies'] = 0
        elif state['replies'] >= 2:
            startup.cancel()
            begin()
            return
        set_stamp(clock.clock, 0)
        pub_clock.publish(clock)

    startup = node.create_timer(0.05, on_startup,
                                clock=NodeClock(clock_type=ClockType.STEADY_TIME))
    return node


def main(argv: list[str]) -> int:
    install()  # first: as the nodes' console scripts
    from p15035_autopilot.nodes.spin import run_node
    kind = argv[0] if argv else ''
    makers = {'relay': relay_node, 'echo-clock': echo_clock_node,
              'driver': lambda: driver_node(int(argv[1]))}
    if kind not in makers or (kind == 'driver' and len(argv) < 2):
        print('usage: ros_floor.py relay | echo-clock | driver STEPS', file=sys.stderr)
        return 2
    return run_node(makers[kind], f'ros_floor {kind}')


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
