"""A teaching session on a ROS 2 install: sim + teach (+ the scripted teacher or the teleop window).

    ros2 launch ebn_teach_node teach.launch.py teacher:=scripted seed:=1 episodes:=60
    ros2 launch ebn_teach_node teach.launch.py teacher:=person stepping:=realtime

Bags land in bags/<skill>/ (one per demonstration).
"""

from __future__ import annotations

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    """sim, teach and either the scripted teacher or the teleop window, with the packages' configs."""
    sim_config = os.path.join(get_package_share_directory("ebn_sim_node"), "config", "sim.yaml")
    teach_share = get_package_share_directory("ebn_teach_node")
    scripted = PythonExpression(["'", LaunchConfiguration("teacher"), "' == 'scripted'"])
    return LaunchDescription(
        [
            DeclareLaunchArgument("teacher", default_value="scripted", description="scripted | person"),
            DeclareLaunchArgument("seed", default_value="1", description="the scripted teacher's seed"),
            DeclareLaunchArgument("experiment", default_value="exp1"),
            DeclareLaunchArgument("episodes", default_value="60"),
            DeclareLaunchArgument("stepping", default_value="lockstep", description="lockstep | realtime"),
            DeclareLaunchArgument("bag_dir", default_value="bags"),
            Node(
                package="ebn_sim_node",
                executable="sim",
                name="sim",
                parameters=[
                    sim_config,
                    {
                        "experiment": LaunchConfiguration("experiment"),
                        "split": "train",
                        "episodes": LaunchConfiguration("episodes"),
                        "stepping": LaunchConfiguration("stepping"),
                    },
                ],
            ),
            Node(
                package="ebn_teach_node",
                executable="teach",
                name="teach",
                parameters=[
                    os.path.join(teach_share, "config", "teach.yaml"),
                    {
                        "teacher": LaunchConfiguration("teacher"),
                        "teacher_seed": LaunchConfiguration("seed"),
                        "stepping": LaunchConfiguration("stepping"),
                        "bag_dir": LaunchConfiguration("bag_dir"),
                    },
                ],
            ),
            Node(
                package="ebn_teach_node",
                executable="teacher",
                name="teacher",
                condition=IfCondition(scripted),
                parameters=[
                    os.path.join(teach_share, "config", "teacher.yaml"),
                    {"seed": LaunchConfiguration("seed")},
                ],
            ),
            Node(
                package="ebn_teach_node",
                executable="teleop",
                name="teleop",
                condition=UnlessCondition(scripted),
                parameters=[os.path.join(teach_share, "config", "teleop.yaml")],
            ),
        ]
    )
