"""Starting the workspace's installed ROS 2 executables in tests, as ``ros2 run`` would.

Each executable is the file colcon put at ``ros2_ws/install/<pkg>/lib/<pkg>/<exe>``, started with
the environment that sourcing ``install/setup.bash`` gives (AMENT_PREFIX_PATH, PYTHONPATH), the
venv first on PATH, the test's ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST. Every
process runs in its own process group and is killed on teardown, whatever the test did.
"""

from __future__ import annotations

import contextlib
import functools
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from ebn_core.commands.demo import parameter_text
from ebn_testing import REPO

WORKSPACE = REPO / "ros2_ws"
INSTALL = WORKSPACE / "install"
VENV_BIN = Path(sys.executable).parent

# package -> executables it installs (setup.py entry points)
EXECUTABLES: dict[str, tuple[str, ...]] = {
    "ebn_sim_node": ("sim",),
    "ebn_teach_node": ("teach", "teacher", "teleop"),
    "ebn_exec_node": ("executor",),
}


def executable(package: str, name: str) -> Path:
    """The installed executable ``install/<package>/lib/<package>/<name>``."""
    return INSTALL / package / "lib" / package / name


@functools.lru_cache(maxsize=1)
def _sourced_environment() -> dict[str, str]:
    """The variables that ``source install/setup.bash`` sets (what a ROS user has)."""
    setup = INSTALL / "setup.bash"
    if not setup.exists():
        return {}
    output = subprocess.run(
        ["bash", "-c", f"source {setup} >/dev/null 2>&1 && env -0"],
        capture_output=True,
        check=True,
        timeout=30,
    ).stdout.decode()
    wanted = ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH", "PYTHONPATH", "CMAKE_PREFIX_PATH")
    result: dict[str, str] = {}
    for entry in output.split("\0"):
        key, _, value = entry.partition("=")
        if key in wanted:
            result[key] = value
    return result


def workspace_environment(**extra: str) -> dict[str, str]:
    """The environment for an installed executable: the sourced workspace, the venv, this test's domain."""
    env = dict(os.environ)
    env.update(_sourced_environment())
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(VENV_BIN.parent)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("SDL_VIDEODRIVER", "dummy")
    env.setdefault("SDL_AUDIODRIVER", "dummy")
    env.setdefault("MPLBACKEND", "Agg")
    env.update(extra)
    return env


class NodeProcess:
    """One started executable: its own process group, output captured to files."""

    def __init__(self, command: Sequence[str], *, env: dict[str, str], log_dir: Path, name: str) -> None:
        self.name = name
        self.command = list(command)
        self.stdout_path = log_dir / f"{name}.out"
        self.stderr_path = log_dir / f"{name}.err"
        self._stdout = self.stdout_path.open("wb")
        self._stderr = self.stderr_path.open("wb")
        self.process = subprocess.Popen(
            self.command, env=env, stdout=self._stdout, stderr=self._stderr, start_new_session=True
        )

    @property
    def pid(self) -> int:
        """The process id (also its process group id)."""
        return self.process.pid

    def poll(self) -> int | None:
        """The exit status, or None while it runs."""
        return self.process.poll()

    def send(self, signum: int) -> None:
        """Send a signal to the process itself (as a terminal's Ctrl-C reaches the node)."""
        if self.process.poll() is None:
            self.process.send_signal(signum)

    def wait(self, timeout: float) -> int:
        """Wait for the exit status; raises subprocess.TimeoutExpired."""
        return self.process.wait(timeout=timeout)

    def stop(self, signum: int = signal.SIGINT, timeout: float = 5.0) -> int | None:
        """Signal the process and wait; kill its group if it does not stop in time."""
        self.send(signum)
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            return None

    def kill(self) -> None:
        """Kill the whole process group (children included)."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.process.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=5)

    def output(self) -> str:
        """Everything the process wrote to stdout and stderr so far."""
        self._stdout.flush()
        self._stderr.flush()
        return self.stdout_path.read_text(errors="replace") + self.stderr_path.read_text(errors="replace")

    def close(self) -> None:
        """Kill the group if still running and close the log files."""
        if self.process.poll() is None:
            self.kill()
        else:
            # The leader exited; make sure nothing it started stays behind.
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self.process.pid, signal.SIGKILL)
        self._stdout.close()
        self._stderr.close()


class Nodes:
    """Starts installed executables for one test and kills every one of them on teardown."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.started: list[NodeProcess] = []

    def start(
        self,
        package: str,
        name: str,
        *,
        params: dict[str, object] | None = None,
        params_file: Path | None = None,
        args: Sequence[str] = (),
        env: dict[str, str] | None = None,
        label: str | None = None,
    ) -> NodeProcess:
        """Start ``install/<package>/lib/<package>/<name>`` with ROS arguments."""
        command = [str(executable(package, name)), *args]
        ros_args: list[str] = []
        if params_file is not None:
            ros_args += ["--params-file", str(params_file)]
        for key, value in (params or {}).items():
            ros_args += ["-p", f"{key}:={parameter_text(value)}"]
        if ros_args:
            command += ["--ros-args", *ros_args]
        label = label or f"{name}-{len(self.started)}"
        environment = workspace_environment(**(env or {}))
        node = NodeProcess(command, env=environment, log_dir=self.log_dir, name=label)
        self.started.append(node)
        return node

    def close(self) -> None:
        """Stop everything still running: SIGINT first, then kill."""
        for node in self.started:
            if node.poll() is None:
                node.send(signal.SIGINT)
        deadline = time.monotonic() + 3.0
        for node in self.started:
            remaining = max(0.1, deadline - time.monotonic())
            with contextlib.suppress(subprocess.TimeoutExpired):
                node.process.wait(timeout=remaining)
            node.close()


def wait_until(predicate: Callable[[], bool], timeout: float, interval: float = 0.05) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` seconds have passed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return predicate()


def require_workspace() -> None:
    """Skip with a clear reason when the colcon build is missing (run scripts/setup)."""
    if not (INSTALL / "setup.bash").exists():
        pytest.skip("ros2_ws/install is missing: run scripts/setup (it builds the workspace with colcon)")



class RosProbe:
    """An rclpy node inside the test process (its own context), spun in a background thread.

    ``publisher(type, topic)`` and ``record(type, topic)`` (messages with their monotonic receive
    times) let a test drive an executable and watch what it publishes.
    """

    def __init__(self, name: str = "probe") -> None:
        import threading

        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list[tuple[float, object]]] = {}
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:  # shutdown while spinning
                return

    @staticmethod
    def qos(depth: int = 50, *, latched: bool = False) -> object:
        """Reliable, optionally transient-local QoS (what the nodes use)."""
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        return QoSProfile(
            depth=depth,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )

    def publisher(self, message_type: type, topic: str) -> object:
        """A reliable publisher."""
        return self.node.create_publisher(message_type, topic, self.qos())

    def record(self, message_type: type, topic: str, *, latched: bool = False) -> list[tuple[float, object]]:
        """Keep every message of ``topic`` with its receive time; returns the (growing) list."""
        box: list[tuple[float, object]] = []
        self.received[topic] = box

        def keep(message: object) -> None:
            with self._lock:
                box.append((time.monotonic(), message))

        self.node.create_subscription(message_type, topic, keep, self.qos(latched=latched))
        return box

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=2)
        self.node.destroy_node()
        self.context.try_shutdown()
