"""ROS 2 launch file of the gaitopt node.

    ros2 launch launch_scripts/gaitopt.launch.py [params_file:=/path/to.yaml] [namespace:=/robot]

Needs `gaitopt_node` on PATH (e.g. cargo install --path . --bin gaitopt_node,
or add target/release to PATH) and gaitopt_msgs built in the workspace
(colcon build --paths msg) for clients to use the interfaces.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

DEFAULT_PARAMS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config", "gaitopt_node.yaml")


def generate_launch_description():
    params_file = LaunchConfiguration("params_file")
    namespace = LaunchConfiguration("namespace")
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value=os.path.normpath(DEFAULT_PARAMS),
                              description="gaitopt_node parameters (ros__parameters YAML)"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of the node"),
        Node(
            executable="gaitopt_node",
            name="gaitopt",
            namespace=namespace,
            parameters=[params_file],
            output="screen",
        ),
    ])
