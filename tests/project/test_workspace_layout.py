"""After ``colcon build`` every executable sits where ``ros2 run`` looks for it, and starts."""

from __future__ import annotations

import os
import subprocess

import pytest

from ebn_testing.ros import EXECUTABLES, INSTALL, executable, require_workspace, workspace_environment


def _ros2_run_lookup(package: str, name: str, env: dict[str, str]) -> str:
    """What ``ros2 run`` does: the package's prefix from the ament index, then lib/<pkg>/<exe>."""
    code = (
        "import sys, ament_index_python.packages as p;"
        f"print(p.get_package_prefix({package!r}) + '/lib/{package}/{name}')"
    )
    completed = subprocess.run(
        [str(INSTALL.parent.parent / ".venv" / "bin" / "python"), "-c", code],
        env=env,
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    )
    return completed.stdout.strip()


@pytest.mark.parametrize(
    ("package", "name"), [(package, name) for package, names in EXECUTABLES.items() for name in names]
)
def test_installed_executable_is_found_by_the_ament_index_and_starts(package: str, name: str) -> None:
    require_workspace()
    path = executable(package, name)
    assert path.is_file(), f"{path} is missing: colcon build did not install it"
    assert os.access(path, os.X_OK), f"{path} is not executable"
    marker = INSTALL / package / "share" / "ament_index" / "resource_index" / "packages" / package
    assert marker.is_file(), f"the ament index marker {marker} is missing"
    assert (INSTALL / package / "share" / package / "package.xml").is_file()

    env = workspace_environment()
    assert _ros2_run_lookup(package, name, env) == str(path)

    completed = subprocess.run([str(path), "--help"], env=env, capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, completed.stderr
    assert "--ros-args" in completed.stdout
    assert "parameters" in completed.stdout.lower()


@pytest.mark.parametrize("package", sorted(EXECUTABLES))
def test_each_node_package_installs_its_config_and_launch_files(package: str) -> None:
    require_workspace()
    share = INSTALL / package / "share" / package
    assert any((share / "config").glob("*.yaml")), f"no config/*.yaml installed for {package}"
    if package != "ebn_sim_node":
        assert any((share / "launch").glob("*.launch.py")), f"no launch file installed for {package}"


def test_launch_files_are_valid_python_with_a_launch_description() -> None:
    import ast

    from ebn_testing.ros import REPO

    files = sorted(REPO.glob("src/ebn_*/launch/*.launch.py"))
    assert {path.name for path in files} >= {"teach.launch.py", "execute.launch.py"}
    for path in files:
        tree = ast.parse(path.read_text(), filename=str(path))
        names = {node.name for node in ast.walk(tree) if isinstance(node, ast.FunctionDef)}
        assert "generate_launch_description" in names, path


def test_config_files_are_keyed_by_node_name_under_ros_parameters() -> None:
    import yaml

    from ebn_testing.ros import REPO

    expected = {
        "ebn_sim_node": {"sim"},
        "ebn_teach_node": {"teach", "teacher", "teleop"},
        "ebn_exec_node": {"executor"},
    }
    for package, names in expected.items():
        found = set()
        for path in (REPO / "src" / package / "config").glob("*.yaml"):
            data = yaml.safe_load(path.read_text())
            for name, section in data.items():
                assert set(section) == {"ros__parameters"}, path
                found.add(name)
        assert found == names, package
