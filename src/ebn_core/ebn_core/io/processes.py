"""Starting the workspace's installed node executables, waiting for them, stopping them (no rclpy).

One helper for everything that runs nodes as processes: ``ebn demo``, ``ebn bench ros``, the soak
run and the tests. An executable is the file colcon put at
``ros2_ws/install/<package>/lib/<package>/<executable>`` (what ``ros2 run`` starts), run with the
environment that sourcing ``install/setup.bash`` gives, the venv first on PATH, one ROS domain and
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. Each process gets its own process group (so a stuck
node is killed with whatever it started) and its stdout and stderr in files of their own.

Waiting for topics needs a ROS participant, which this module does not have:
:meth:`NodeProcesses.wait_for` takes any condition (a probe's publisher count, a results file's
length) and fails early, with the process's last lines, when a process died.
"""

from __future__ import annotations

import contextlib
import functools
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import IO

# Variables that sourcing a colcon install's setup.bash sets and a node process needs.
_SOURCED = ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH", "PYTHONPATH", "CMAKE_PREFIX_PATH")


class ProcessError(RuntimeError):
    """A node process could not be started or ended badly; the message says which and why."""


def default_install() -> Path:
    """The colcon install folder of this checkout (``ros2_ws/install``; ``EBN_INSTALL`` overrides)."""
    override = os.environ.get("EBN_INSTALL")
    if override:
        return Path(override)
    return Path(__file__).resolve().parents[4] / "ros2_ws" / "install"


@functools.lru_cache(maxsize=4)
def sourced_environment(install: Path) -> dict[str, str]:
    """The variables that ``source install/setup.bash`` sets (what a ROS user's shell has)."""
    setup = install / "setup.bash"
    if not setup.is_file():
        raise ProcessError(f"{install} holds no colcon build: run scripts/setup first")
    output = subprocess.run(
        ["bash", "-c", f"source '{setup}' >/dev/null 2>&1 && env -0"],
        capture_output=True,
        check=True,
        timeout=60,
    ).stdout.decode()
    pairs = (entry.partition("=") for entry in output.split("\0"))
    return {key: value for key, _, value in pairs if key in _SOURCED}


def node_environment(
    install: Path, *, domain: int | None = None, extra: Mapping[str, str] | None = None
) -> dict[str, str]:
    """The environment of an installed executable: this one, the sourced workspace, the venv first on
    PATH, unbuffered Python output, localhost discovery and (if given) the ROS domain."""
    env = dict(os.environ)
    env.update(sourced_environment(install))
    venv_bin = Path(sys.executable).parent
    env["PATH"] = f"{venv_bin}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(venv_bin.parent)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if domain is not None:
        env["ROS_DOMAIN_ID"] = str(domain)
    env.update(extra or {})
    return env


def parameter_text(value: object) -> str:
    """A ROS parameter value as ``-p name:=value`` expects it (YAML)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(parameter_text(item) for item in value) + "]"
    if isinstance(value, str):
        return f"'{value}'" if value == "" or any(c in value for c in ":,[]{}#") else value
    return repr(value)


def node_command(
    install: Path,
    package: str,
    executable: str,
    *,
    params: Mapping[str, object] | None = None,
    params_file: Path | None = None,
    args: Sequence[str] = (),
) -> list[str]:
    """The command line of ``install/<package>/lib/<package>/<executable> [args] --ros-args ...``."""
    path = install / package / "lib" / package / executable
    command = [str(path), *args]
    ros_args: list[str] = []
    if params_file is not None:
        ros_args += ["--params-file", str(params_file)]
    for key, value in (params or {}).items():
        ros_args += ["-p", f"{key}:={parameter_text(value)}"]
    if ros_args:
        command += ["--ros-args", *ros_args]
    return command


class NodeProcess:
    """One started executable: its own process group, stdout and stderr in ``log_dir``."""

    def __init__(self, command: Sequence[str], *, env: Mapping[str, str], log_dir: Path, name: str) -> None:
        self.name = name
        self.command = list(command)
        log_dir.mkdir(parents=True, exist_ok=True)
        self.stdout_path = log_dir / f"{name}.out"
        self.stderr_path = log_dir / f"{name}.err"
        self._stdout: IO[bytes] = self.stdout_path.open("wb")
        self._stderr: IO[bytes] = self.stderr_path.open("wb")
        self.process = subprocess.Popen(
            self.command, env=dict(env), stdout=self._stdout, stderr=self._stderr, start_new_session=True
        )

    @property
    def pid(self) -> int:
        """The process id (also its process group id)."""
        return self.process.pid

    @property
    def returncode(self) -> int | None:
        """The exit status once it has ended (after poll or wait), else None."""
        return self.process.returncode

    def poll(self) -> int | None:
        """The exit status, or None while it runs."""
        return self.process.poll()

    def send(self, signum: int) -> None:
        """Send a signal to the process itself (as a terminal's Ctrl-C reaches the node)."""
        if self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                self.process.send_signal(signum)

    def wait(self, timeout: float) -> int:
        """Wait for the exit status; raises subprocess.TimeoutExpired."""
        return self.process.wait(timeout=timeout)

    def stop(self, signum: int = signal.SIGINT, timeout: float = 5.0) -> int | None:
        """Signal the process and wait for its status; kill its group (None) if it does not stop."""
        self.send(signum)
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            return None

    def kill(self) -> None:
        """Kill the whole process group (children included)."""
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.process.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=5)

    def stdout(self) -> str:
        """What the process wrote to stdout so far."""
        self._stdout.flush()
        return self.stdout_path.read_text(errors="replace")

    def stderr(self) -> str:
        """What the process wrote to stderr so far (the ROS log lines go there)."""
        self._stderr.flush()
        return self.stderr_path.read_text(errors="replace")

    def output(self) -> str:
        """stdout and stderr so far."""
        return self.stdout() + self.stderr()

    def tail(self, lines: int = 5) -> str:
        """The last lines it wrote (for error messages)."""
        return "\n".join(self.output().strip().splitlines()[-lines:])

    def close(self) -> None:
        """Kill the group if still running (and anything the leader left behind); close the files."""
        if self.process.poll() is None:
            self.kill()
        else:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(self.process.pid, signal.SIGKILL)
        self._stdout.close()
        self._stderr.close()


class NodeProcesses:
    """Starts installed node executables in one ROS domain and stops every one of them at the end.

    Use as a context manager. ``domain`` None keeps the caller's ROS_DOMAIN_ID (a test's).
    """

    def __init__(self, install: Path, log_dir: Path, *, domain: int | None = None) -> None:
        self.install = install
        self.log_dir = log_dir
        self.env = node_environment(install, domain=domain)
        self.running: list[NodeProcess] = []

    def start(
        self,
        package: str,
        executable: str,
        name: str | None = None,
        params: Mapping[str, object] | None = None,
        *,
        params_file: Path | None = None,
        args: Sequence[str] = (),
        env: Mapping[str, str] | None = None,
    ) -> NodeProcess:
        """Start ``install/<package>/lib/<package>/<executable>`` with ``-p`` parameters."""
        command = node_command(
            self.install, package, executable, params=params, params_file=params_file, args=args
        )
        if not Path(command[0]).is_file():
            raise ProcessError(f"{command[0]} is missing: run scripts/setup (it builds the workspace)")
        name = name or f"{executable}-{len(self.running)}"
        environment = {**self.env, **(env or {})}
        process = NodeProcess(command, env=environment, log_dir=self.log_dir, name=name)
        self.running.append(process)
        return process

    def named(self, name: str) -> NodeProcess:
        """The running process started as ``name``."""
        for process in self.running:
            if process.name == name:
                return process
        raise KeyError(name)

    def check_alive(self) -> None:
        """Raise ProcessError naming a process that exited with an error, with its last lines."""
        for process in self.running:
            status = process.poll()
            if status not in (None, 0):
                raise ProcessError(f"{process.name} exited with status {status}:\n{process.tail()}")

    def wait_for(
        self,
        condition: Callable[[], bool],
        *,
        timeout: float,
        what: str,
        interval: float = 0.05,
        tick: Callable[[], None] | None = None,
    ) -> None:
        """Poll ``condition`` until true; ProcessError when a process died or ``timeout`` passed.

        ``tick`` is called on every poll (a progress line).
        """
        deadline = time.monotonic() + timeout
        while not condition():
            self.check_alive()
            if tick is not None:
                tick()
            if time.monotonic() > deadline:
                raise ProcessError(f"{what} did not finish within {timeout:.0f} s (logs in {self.log_dir})")
            time.sleep(interval)
        if tick is not None:
            tick()

    def stop(
        self, names: Sequence[str] | None = None, *, signum: int = signal.SIGINT, timeout: float = 3.0
    ) -> dict[str, int | None]:
        """Signal the processes (all, or those named) at once, wait, kill what still runs; the exit
        status of each by name (None: it had to be killed)."""
        chosen = [process for process in self.running if names is None or process.name in names]
        for process in chosen:
            process.send(signum)
        deadline = time.monotonic() + timeout
        statuses: dict[str, int | None] = {}
        for process in chosen:
            try:
                statuses[process.name] = process.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                statuses[process.name] = None
            process.close()
            self.running.remove(process)
        return statuses

    def __enter__(self) -> NodeProcesses:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
