r"""Launch the MAVLink bridge (and optionally the controller) for a PX4 or ArduPilot vehicle.

::

    ros2 launch p15035_autopilot mavlink_bridge.launch.py \\
        connection_url:=udpin:0.0.0.0:14550 signing_key_file:=$HOME/.p15035/key
    ros2 launch p15035_autopilot mavlink_bridge.launch.py output_mode:=do_set_actuator \\
        namespace:=wing1 controller:=true

Parameters: the bridge's built-in defaults (``config/mavlink_bridge.yaml``), then
``params_file`` (yours, ``/**/mavlink_bridge:`` keys), then the arguments. With
``controller:=true`` the controller runs beside it on the bridge's ``imu`` (real time,
best-effort imu like MAVROS) and sends ``elevons`` back. Each node has its own SROS2
enclave (``/p15035_autopilot/<node>``; docs/security.md). The bridge sends commands
only while the controller (a managed node, started with ``autostart``) is active and
the vehicle is armed in its companion mode. When the bridge or the controller exits,
the launch shuts down with that reason; a non-zero exit (a bad signing key) ends it
with status 1. ``controller:=true law:=foo`` is refused before any node starts, with the
controller's own line.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit, OnProcessIO
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from p15035_autopilot.runners.launch_rules import exit_verdict, law_conflict, law_help, truthy

PACKAGE = 'p15035_autopilot'
ENCLAVE_ROOT = '/p15035_autopilot'
ARGUMENTS = (
    ('namespace', '', 'namespace of the nodes'),
    ('connection_url', 'udpin:127.0.0.1:14550',
     'MAVLink connection: udpin:/udpout:/tcp:HOST:PORT or serial:DEVICE:BAUD'),
    ('output_mode', 'rc_override',
     'how the elevons are sent: rc_override, do_set_actuator, actuator_control_target, servo'),
    ('signing_key_file', '', '32-byte MAVLink 2 signing key file (mode 600); required unless '
     'signing:=disabled'),
    ('signing', 'required', "'required' or 'disabled' (unsigned: only on a trusted link)"),
    ('params_file', '', 'your parameter file, applied on top of the defaults'),
    ('controller', 'false', 'also run the controller on the bridge imu'),
    ('law', 'dsmc', law_help() + ' (when controller:=true)'),
    ('log_level', 'info', 'log level of the nodes'),
)


def end_with(action, name: str) -> list:
    """Shut the launch down when ``action`` exits; fail it (status 1) on a non-zero exit."""
    last = {'line': ''}

    def on_stderr(event):
        lines = [t for t in event.text.decode(errors='replace').splitlines() if t.strip()]
        if lines:
            last['line'] = lines[-1]

    def on_exit(event, context):
        reason, failed = exit_verdict(name, event.returncode, last['line'])
        if failed and not context.is_shutdown:
            raise RuntimeError(reason)  # launch logs it, shuts down, exits 1
        return [EmitEvent(event=Shutdown(reason=reason))]

    return [RegisterEventHandler(OnProcessIO(target_action=action, on_stderr=on_stderr)),
            RegisterEventHandler(OnProcessExit(target_action=action, on_exit=on_exit))]


def _nodes(context):
    def arg(name):
        return LaunchConfiguration(name).perform(context)

    files = [arg('params_file')] if arg('params_file') else []
    if truthy(arg('controller')):
        conflict = law_conflict(arg('law'), files, arg('namespace'))
        if conflict:
            raise RuntimeError(conflict)  # before any node starts: the controller's line

    def node(executable, extra, **kw):
        return Node(package=PACKAGE, executable=executable, name=executable,
                    namespace=LaunchConfiguration('namespace'), output='screen',
                    parameters=files + [extra],
                    ros_arguments=['--log-level', arg('log_level'),
                                   '--enclave', f'{ENCLAVE_ROOT}/{executable}'], **kw)

    bridge = node('mavlink_bridge', {'connection_url': arg('connection_url'),
                                     'output_mode': arg('output_mode'),
                                     'signing': arg('signing'),
                                     'signing_key_file': arg('signing_key_file')})
    actions = [bridge, *end_with(bridge, 'mavlink_bridge')]
    if truthy(arg('controller')):
        controller = node('controller', {'law': arg('law'), 'imu_qos': 'sensor_data',
                                         'autostart': True})
        actions += [controller, *end_with(controller, 'controller')]
    return actions


def generate_launch_description():
    """Declare the arguments; the nodes follow from them."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, default, text in ARGUMENTS),
        OpaqueFunction(function=_nodes),
    ])
