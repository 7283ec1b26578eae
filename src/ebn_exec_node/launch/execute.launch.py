"""An execution session on a ROS 2 install: sim + executor running a learned network.

ros2 launch ebn_exec_node execute.launch.py network:=networks/go_to_ball.yaml experiment:=exp1
"""

from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    """sim on a test set and the executor with the packages' configs."""
    sim_config = os.path.join(get_package_share_directory("ebn_sim_node"), "config", "sim.yaml")
    executor_config = os.path.join(get_package_share_directory("ebn_exec_node"), "config", "executor.yaml")
    return LaunchDescription(
        [
            DeclareLaunchArgument("network", default_value="networks/go_to_ball.yaml"),
            DeclareLaunchArgument("experiment", default_value="exp1"),
            DeclareLaunchArgument("stepping", default_value="lockstep", description="lockstep | realtime"),
            DeclareLaunchArgument(
                "rate", default_value="10.0", description="realtime steps / control rate (Hz)"
            ),
            Node(
                package="ebn_sim_node",
                executable="sim",
                name="sim",
                parameters=[
                    sim_config,
                    {
                        "experiment": LaunchConfiguration("experiment"),
                        "split": "test",
                        "stepping": LaunchConfiguration("stepping"),
                        "rate": LaunchConfiguration("rate"),
                    },
                ],
            ),
            Node(
                package="ebn_exec_node",
                executable="executor",
                name="executor",
                parameters=[
                    executor_config,
                    {"network_files": [LaunchConfiguration("network")], "rate": LaunchConfiguration("rate")},
                ],
            ),
        ]
    )
