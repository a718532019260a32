"""Launch plant_sim, reference and controller (and a recorder, a live view) in one namespace.

The paper's MR-SMC square-wave loop by default: lockstep on sim time (plant_sim drives
``/clock``), 400 steps (80 s simulated), and the launch ends by itself when plant_sim
has run them (every process exits 0)::

    ros2 launch p15035_autopilot closed_loop.launch.py
    ros2 launch p15035_autopilot closed_loop.launch.py namespace:=wing1 record:=out/bag
    ros2 launch p15035_autopilot closed_loop.launch.py law:=dsmc params_file:=my.yaml
    ros2 launch p15035_autopilot closed_loop.launch.py lockstep:=false max_steps:=0

Parameters of each node, later ones winning: its built-in defaults (the same values as
``config/<node>.yaml``), ``config/closed_loop.yaml`` (the scenario), ``params_file``
(yours: use ``/**/controller:`` style keys so it applies in any namespace), then the
launch arguments. Each node runs with its own SROS2 enclave
(``/p15035_autopilot/<node>``): with ``ROS_SECURITY_ENABLE=true`` and a keystore holding
those enclaves (docs/security.md) the participants authenticate and encrypt;
without security enabled the enclave argument is ignored.

Ending: when controller or plant_sim exits, the launch shuts down with that reason
(plant_sim's exit 0 after its lockstep steps is the normal end, status 0); a non-zero
exit (a configuration the controller refuses, in one line) ends the launch with
status 1 and the node's last line as the reason. Incompatible arguments
(``lockstep:=true use_sim_time:=false``..., and ``law:=foo`` with the controller's own
line) are refused in one line before any node starts
(:mod:`p15035_autopilot.runners.launch_rules`). The controller is a managed node started
with ``autostart`` (configured and active).

Without a ROS install, ``python -m p15035_autopilot.cli.closed_loop`` runs the same
processes and also plots and compares them with ``p15035 simulate``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit, OnProcessIO
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from p15035_autopilot.runners.launch_rules import argument_conflict, exit_verdict, law_help

PACKAGE = 'p15035_autopilot'
ENCLAVE_ROOT = '/p15035_autopilot'
ARGUMENTS = (
    ('namespace', '', 'namespace of every node (topics become /<namespace>/imu ...)'),
    ('law', 'mrsmc', law_help()),
    ('params_file', '', 'your parameter file, applied on top of the defaults and the '
     'scenario (keys like /**/controller)'),
    ('lockstep', 'true', 'plant_sim drives /clock and steps when the command arrived'),
    ('use_sim_time', LaunchConfiguration('lockstep'),
     'controller, reference and recorder on /clock (default: as lockstep)'),
    ('max_steps', '400', 'plant_sim samples (0: run until stopped); in lockstep the launch '
     'ends after them'),
    ('record', '', 'bag directory to record every topic to (rosbag2 layout, MCAP); '
     "'' records nothing"),
    ('log_level', 'info', 'log level of every node (debug, info, warn, error, fatal)'),
    ('foxglove', 'false', 'start the live view: a Foxglove WebSocket server (live_view node)'),
    ('foxglove_port', '8765', 'port of the live view'),
)


def end_with(action, name: str, finished_ok: bool = False) -> list:
    """Shut the launch down when ``action`` exits; fail it (status 1) on a non-zero exit.

    The node's last stderr line (its one-line reason) becomes the launch's reason.
    """
    last = {'line': ''}

    def on_stderr(event):
        lines = [t for t in event.text.decode(errors='replace').splitlines() if t.strip()]
        if lines:
            last['line'] = lines[-1]

    def on_exit(event, context):
        reason, failed = exit_verdict(name, event.returncode, last['line'],
                                      finished_ok=finished_ok)
        if failed and not context.is_shutdown:
            raise RuntimeError(reason)  # launch logs it, shuts down, exits 1
        return [EmitEvent(event=Shutdown(reason=reason))]

    return [RegisterEventHandler(OnProcessIO(target_action=action, on_stderr=on_stderr)),
            RegisterEventHandler(OnProcessExit(target_action=action, on_exit=on_exit))]


def _nodes(context):
    """Make the nodes once the arguments are known (parameter files are plain paths)."""
    def arg(name):
        return LaunchConfiguration(name).perform(context)

    scenario = os.path.join(get_package_share_directory(PACKAGE), 'config', 'closed_loop.yaml')
    files = [scenario] + ([arg('params_file')] if arg('params_file') else [])
    conflict = argument_conflict({name: arg(name) for name, _, _ in ARGUMENTS}, files)
    if conflict:
        raise RuntimeError(conflict)  # before any node starts: one line, status 1
    lockstep = arg('lockstep').lower() in ('true', '1', 'yes')
    sim_time = ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool)
    recording = bool(arg('record'))
    common = {'package': PACKAGE, 'namespace': LaunchConfiguration('namespace'),
              'output': 'screen'}

    def node(executable, extra, **kw):
        return Node(executable=executable, name=executable, parameters=files + [extra],
                    ros_arguments=['--log-level', arg('log_level'),
                                   '--enclave', f'{ENCLAVE_ROOT}/{executable}'],
                    **common, **kw)

    plant = node('plant_sim', {
        'lockstep': lockstep,
        'max_steps': ParameterValue(LaunchConfiguration('max_steps'), value_type=int),
        # The recorder reads imu too: stepping starts once it has matched.
        'min_imu_subscribers': 2 if recording else 1,
        'exit_when_done': lockstep})
    controller = node('controller', {'use_sim_time': sim_time, 'autostart': True,
                                     'law': LaunchConfiguration('law')})
    actions = [
        # In lockstep the reference answers /clock only once the controller (and the
        # recorder) have matched it: the controller has the reference of step 0.
        node('reference', {'use_sim_time': sim_time,
                           'min_subscribers': (2 if recording else 1) if lockstep else 0}),
        controller, *end_with(controller, 'controller'),
    ]
    if recording:
        actions.append(node('recorder', {'use_sim_time': sim_time,
                                         'path': os.path.abspath(arg('record'))}))
    actions.append(node('live_view', {
        'use_sim_time': sim_time,
        'port': ParameterValue(LaunchConfiguration('foxglove_port'), value_type=int)},
        condition=IfCondition(LaunchConfiguration('foxglove'))))
    actions.append(plant)
    # In lockstep plant_sim exits 0 after max_steps: then stop the others (SIGINT, exit 0).
    actions += end_with(plant, 'plant_sim', finished_ok=lockstep)
    return actions


def generate_launch_description():
    """Declare the arguments; the nodes follow from them."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, default, text in ARGUMENTS),
        OpaqueFunction(function=_nodes),
    ])
