"""ament_python package ebn_exec_node (see package.xml for what it holds)."""

from glob import glob

from setuptools import find_packages, setup

package_name = "ebn_exec_node"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    package_data={package_name: ["data/*", "data/**/*"]},
    include_package_data=True,
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest for packages that ask for it
    zip_safe=True,
    maintainer="EBN developers",
    maintainer_email="ebn@example.org",
    description=(
        "ROS 2 node executing a learned Extended Behavior Network: percepts to /cmd_vel "
        "with activation spreading."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "executor = ebn_exec_node.executor_node:main",
        ],
    },
)
