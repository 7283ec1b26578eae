"""ament_python package ebn_ros (see package.xml for what it holds)."""

from setuptools import find_packages, setup

package_name = "ebn_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest for packages that ask for it
    zip_safe=True,
    maintainer="EBN developers",
    maintainer_email="ebn@example.org",
    description=(
        "The ROS 2 layer the EBN nodes share (no nodes of its own): node runtime, conversions, QoS, "
        "percept pairing, latency probe, and the programs ebn play, ebn bench ros and the soak run."
    ),
    license="Apache-2.0",
    entry_points={
        # `ebn play` and `ebn bench ros`, found by ebn_core.plugins (the core never imports ebn_ros):
        # each value is a module with add_arguments(parser) and run(args); its docstring is the help.
        "ebn.commands": [
            "play = ebn_ros.programs.play",
        ],
        "ebn.benchmarks": [
            "ros = ebn_ros.programs.bench",
        ],
        # `ebn skill check FILE --live`: the core's command calls this to listen to live topics
        "ebn.skill_checks": [
            "live = ebn_ros.programs.skill_live:check_live",
        ],
    },
)
