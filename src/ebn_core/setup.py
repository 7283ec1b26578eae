"""ament_python package ebn_core: Extended Behavior Networks learned from demonstration (no rclpy)."""

from setuptools import find_packages, setup

package_name = "ebn_core"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    package_data={package_name: ["data/*", "data/**/*"]},
    include_package_data=True,
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest for packages that ask for it
    zip_safe=True,
    maintainer="EBN developers",
    maintainer_email="ebn@example.org",
    description=(
        "Extended Behavior Networks learned from demonstration: logic, network, engine, learner,"
        " simulator, teacher, experiments, the ebn command (no rclpy)."
    ),
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "ebn = ebn_core.cli:main",
        ],
        # The `ebn` subcommands and `ebn bench` subjects (ebn_core.plugins); ROS packages add theirs.
        "ebn.commands": [
            f"{name} = ebn_core.commands.{name}"
            for name in (
                "record",
                "render",
                "learn",
                "combine",
                "skill",
                "show",
                "dot",
                "replay",
                "experiment",
                "report",
                "bench",
                "demo",
                "corrections",
                "evaluate",
            )
        ],
        "ebn.benchmarks": [f"{name} = ebn_core.benchmarks.{name}" for name in ("engine", "sim", "learn")],
    },
)
