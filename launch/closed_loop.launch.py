"""Launch plant_sim, reference and controller: the paper's MR-SMC square-wave loop.

Lockstep sim time (plant_sim drives /clock), parameters from each node's installed
defaults plus config/closed_loop.yaml::

    ros2 launch p15035_autopilot closed_loop.launch.py
    ros2 launch p15035_autopilot closed_loop.launch.py namespace:=wing1 max_steps:=0

Without a ROS install, ``python -m p15035_autopilot.runners.closed_loop`` runs the same
three processes and also records and plots them.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    """Three nodes in one namespace, sharing the scenario file."""
    scenario = os.path.join(get_package_share_directory('p15035_autopilot'), 'config',
                            'closed_loop.yaml')
    namespace = LaunchConfiguration('namespace')
    nodes = [
        Node(package='p15035_autopilot', executable=name, name=name, namespace=namespace,
             parameters=[scenario] + extra, output='screen')
        for name, extra in (
            ('plant_sim', [{'max_steps': LaunchConfiguration('max_steps')}]),
            ('reference', []),
            ('controller', []))
    ]
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the three nodes'),
        DeclareLaunchArgument('max_steps', default_value='400',
                              description='plant_sim samples (0: run until stopped)'),
        *nodes,
    ])
