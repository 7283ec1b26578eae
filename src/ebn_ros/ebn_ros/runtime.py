"""What every node of the project shares: described parameters, the command line, the main loop.

A node lists its parameters once, as :class:`ParameterSpec` entries (name, default, what it means,
its range or choices). From that one table come the ``ParameterDescriptor`` each parameter is
declared with (description, ``FloatingPointRange``/``IntegerRange``, ``read_only``: what
``ros2 param describe`` shows), the check of a given value, and the ``--help`` text. A bad value, a
parameter the node does not have (``-p bta:=0.3``) and a command-line argument it does not take
(``sim --bogus``, ``-p x:=y`` without ``--ros-args``) each give one line on stderr and exit status 2
before anything is published.

Shutdown: SIGINT and SIGTERM only ask the spin loop to stop (rclpy's own handlers, which shut the
context down under a running callback, are not installed). The loop ends after the callback in
progress, ``close()`` runs while the context is still valid (so a node can still publish its zero
command and log), then the node is destroyed and rclpy shut down: no traceback, no "publisher's
context is invalid", no "Failed to publish log message to rosout". Exit status 0; a second signal
while the node is still stopping gives 130 (without waiting for ``close()`` to finish its work).
"""

from __future__ import annotations

import difflib
import gc
import importlib.metadata
import itertools
import math
import os
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any, Protocol

import rclpy
import rclpy.utilities
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

# Parameters every rclpy node declares itself.
_BUILT_IN_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})
# rcl options that only work after --ros-args; found before it they mean a forgotten --ros-args.
_ROS_OPTIONS = frozenset(
    {"-p", "--param", "-r", "--remap", "--params-file", "--log-level", "-e", "--enclave"}
)
_INT64 = (-(2**63), 2**63 - 1)
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class ParameterError(ValueError):
    """A node parameter with a bad value; the message names the parameter."""


@dataclass(frozen=True)
class ParameterSpec:
    """One ROS parameter: name, default (its type is the parameter's type), meaning and limits.

    Args:
        name: The parameter's name.
        default: Its default value, or an rclpy ``Parameter.Type`` for a list that may stay unset.
        description: What it means (``--help`` and ``ros2 param describe``).
        minimum: The lowest value allowed (numbers), None for no bound.
        maximum: The highest value allowed (numbers), None for no bound.
        exclusive_minimum: The minimum itself is not allowed (``> 0`` rather than ``>= 0``).
        exclusive_maximum: The maximum itself is not allowed (``< 1``).
        choices: The values a string parameter may take (empty: any string).
        read_only: The node reads it once at start-up, so setting it later would do nothing: rclpy
            then refuses ``ros2 param set`` instead of pretending.
    """

    name: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    choices: tuple[str, ...] = ()
    read_only: bool = True

    @property
    def is_float(self) -> bool:
        """A double parameter."""
        return isinstance(self.default, float)

    @property
    def is_integer(self) -> bool:
        """An integer parameter (bool is not one)."""
        return isinstance(self.default, int) and not isinstance(self.default, bool)

    def constraint(self) -> str:
        """The allowed values in words: ``in [0, 1)``, ``> 0``, ``lockstep or realtime``; '' for any."""
        if self.choices:
            return " or ".join(self.choices)
        low, high = self.minimum, self.maximum
        if low is not None and high is not None:
            left = "(" if self.exclusive_minimum else "["
            right = ")" if self.exclusive_maximum else "]"
            return f"in {left}{_number(low)}, {_number(high)}{right}"
        if low is not None:
            return f"{'>' if self.exclusive_minimum else '>='} {_number(low)}"
        if high is not None:
            return f"{'<' if self.exclusive_maximum else '<='} {_number(high)}"
        return ""

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is not allowed (one phrase), or None when it is."""
        if isinstance(self.default, Parameter.Type):
            if self.default == Parameter.Type.STRING_ARRAY and not (
                isinstance(value, (list, tuple)) and all(isinstance(item, str) for item in value)
            ):
                return f"must be a list of strings, not {value!r}"
            return None
        if isinstance(self.default, bool):
            return None if isinstance(value, bool) else f"must be true or false, not {value!r}"
        if isinstance(self.default, str):
            if not isinstance(value, str):
                return f"must be a string, not {value!r}"
            if self.choices and value not in self.choices:
                return f"must be {self.constraint()}, not {value!r}"
            return None
        number_ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if self.is_integer and not (number_ok and isinstance(value, int)):
            return f"must be an integer{_also(self.constraint())}, not {value!r}"
        if not number_ok or not math.isfinite(value):
            return f"must be a number{_also(self.constraint())}, not {value!r}"
        if not self._in_range(float(value)):
            return f"must be {self.constraint()}, not {value!r}"
        return None

    def _in_range(self, value: float) -> bool:
        if self.minimum is not None and (
            value < self.minimum or (self.exclusive_minimum and value == self.minimum)
        ):
            return False
        return self.maximum is None or not (
            value > self.maximum or (self.exclusive_maximum and value == self.maximum)
        )

    def descriptor(self) -> ParameterDescriptor:
        """The rclpy descriptor: description, range (closed; an open end is in the constraints
        text and checked by :meth:`problem`), read_only."""
        descriptor = ParameterDescriptor(
            description=self.description,
            additional_constraints=self.constraint(),
            read_only=self.read_only,
        )
        if self.minimum is None and self.maximum is None:
            return descriptor
        if self.is_float:
            low = -math.inf if self.minimum is None else float(self.minimum)
            high = math.inf if self.maximum is None else float(self.maximum)
            descriptor.floating_point_range = [FloatingPointRange(from_value=low, to_value=high, step=0.0)]
        elif self.is_integer:
            low_int = _INT64[0] if self.minimum is None else math.ceil(self.minimum)
            high_int = _INT64[1] if self.maximum is None else math.floor(self.maximum)
            descriptor.integer_range = [IntegerRange(from_value=low_int, to_value=high_int, step=1)]
        return descriptor


def _number(value: float) -> str:
    return f"{value:g}"


def _also(constraint: str) -> str:
    return f" {constraint}" if constraint else ""


class ClosableNode(Protocol):
    """A node that can say it has finished and close what it writes."""

    finished: bool
    exit_status: int

    def close(self) -> None:
        """Release files and stop the robot; called once on the way out, the context still valid."""

    def destroy_node(self) -> None:
        """rclpy's Node.destroy_node."""


def realtime_scheduling(priority: int) -> str | None:
    """Put every thread of this process (the middleware's too) under SCHED_FIFO at ``priority``, as a
    robot's control loop runs, so a busy machine does not delay it; None when done, else why not."""
    try:
        for task in os.listdir("/proc/self/task"):
            os.sched_setscheduler(int(task), os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as error:  # no CAP_SYS_NICE, or not Linux
        return str(error)
    return None


def apply_realtime_priority(node: Node, priority: int) -> None:
    """``realtime_priority`` of a node: 0 leaves the scheduler alone; else SCHED_FIFO, warning once
    when the machine does not allow it (the node runs on, as it would without the parameter)."""
    if priority:
        problem = realtime_scheduling(priority)
        if problem:
            node.get_logger().warn(f"realtime_priority {priority} not applied: {problem}")


def _overrides(node: Node) -> dict[str, Parameter]:
    # rclpy keeps the values given by --params-file and -p, declared or not, in this mapping; it has
    # no public accessor, and it is the only way to see a parameter the node would silently ignore.
    overrides = getattr(node, "_parameter_overrides", None)
    return overrides if isinstance(overrides, dict) else {}


def declare_parameters(
    node: Node, specs: Sequence[ParameterSpec], *, later: Sequence[str] = ()
) -> dict[str, Any]:
    """Declare every parameter of ``specs`` with its descriptor and return the values by name.

    ``later`` names parameters the node declares in another call (whose defaults depend on what
    this call's values load, as the executor's Pi on its network file): given, they are not
    refused as unknown here.

    Raises:
        ParameterError: A given value that is not allowed, or a given parameter not in ``specs``.
    """
    overrides = _overrides(node)
    values: dict[str, Any] = {}
    for spec in specs:
        given = overrides.get(spec.name)
        if given is not None:
            value = given.value
            if spec.is_float and isinstance(value, int) and not isinstance(value, bool):
                # `-p rate:=50` is YAML's integer 50: take it as the number meant, not a type error
                value = float(value)
                overrides[spec.name] = Parameter(spec.name, value=value)
            problem = spec.problem(value)
            if problem:
                raise ParameterError(f"parameter {spec.name}: {problem}")
        try:
            node.declare_parameter(spec.name, spec.default, spec.descriptor())
        except Exception as error:  # rclpy raises several types for a value it refuses
            raise ParameterError(f"parameter {spec.name}: {' '.join(str(error).split())}") from None
        try:
            values[spec.name] = node.get_parameter(spec.name).value
        except ParameterUninitializedException:
            values[spec.name] = None  # declared by type only (a list that may stay empty) and not given
    _refuse_unknown(overrides, specs, later)
    return values


def _refuse_unknown(
    overrides: dict[str, Parameter], specs: Sequence[ParameterSpec], later: Sequence[str] = ()
) -> None:
    known = {spec.name for spec in specs} | _BUILT_IN_PARAMETERS | set(later)
    unknown = sorted(name for name in overrides if name not in known)
    if not unknown:
        return
    name = unknown[0]
    close = difflib.get_close_matches(name, [spec.name for spec in specs], n=1)
    hint = f" (did you mean {close[0]}?)" if close else " (--help lists the parameters)"
    more = f" (and {', '.join(unknown[1:])})" if len(unknown) > 1 else ""
    raise ParameterError(f"unknown parameter {name}{hint}{more}")


def help_text(program: str, description: str, specs: Sequence[ParameterSpec]) -> str:
    """The ``--help`` text: usage as ``ros2 run`` takes it and every parameter with default and range."""
    lines = [
        f"usage: {program} [--help] [--version] [--ros-args [--params-file FILE] [-p NAME:=VALUE]...]",
        "",
        description,
        "",
        "parameters (config/*.yaml keyed by node name under ros__parameters, or -p NAME:=VALUE after",
        "--ros-args):",
    ]
    width = max((len(spec.name) for spec in specs), default=0)
    for spec in specs:
        default = "unset" if isinstance(spec.default, Parameter.Type) else repr(spec.default)
        limits = spec.constraint()
        details = f"default: {default}" + (f"; {limits}" if limits else "")
        lines.append(f"  {spec.name:<{width}}  {spec.description} ({details})")
    return "\n".join(lines)


def user_arguments(argv: Sequence[str]) -> list[str]:
    """The arguments outside ``--ros-args ... [--]`` (the program name left out).

    Split here rather than by rcl: rcl still takes a bare ``x:=y`` before ``--ros-args`` as a
    deprecated remapping, with a warning, where it is almost always a forgotten ``--ros-args``.
    """
    outside: list[str] = []
    in_ros = False
    for argument in argv[1:]:
        if argument == "--ros-args":
            in_ros = True
        elif in_ros and argument == "--":
            in_ros = False
        elif not in_ros:
            outside.append(argument)
    return outside


def argument_problem(program: str, user_args: Sequence[str]) -> str | None:
    """What is wrong with the arguments outside ``--ros-args`` (nodes take none but --help and
    --version), in one line naming the first mistake; None when there is none."""
    if not user_args:
        return None
    argument = user_args[0]
    if argument in _ROS_OPTIONS:
        shown = " ".join(user_args[:2])
        return f"{shown} must come after --ros-args, as in: {program} --ros-args {shown}"
    if ":=" in argument:
        return f"{argument} must come after --ros-args, as in: {program} --ros-args -p {argument}"
    return f"unknown argument {argument!r} (see {program} --help)"


def parameter_file_problem(argv: Sequence[str]) -> str | None:
    """A ``--params-file`` that is not a readable file (rcl would say so in two lines of its own)."""
    for option, value in itertools.pairwise(argv):
        if option == "--params-file" and not Path(value).is_file():
            return f"--params-file {value}: no such file"
    return None


def version_of(package: str) -> str:
    """The installed version of a package ('unknown' when it is not installed as a distribution)."""
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def _executor() -> Executor:
    """rclpy's EventsExecutor (callbacks dispatched from C++, far less overhead per message) unless
    ``EBN_EXECUTOR=single`` asks for the classic SingleThreadedExecutor."""
    if os.environ.get("EBN_EXECUTOR", "events") != "single":
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:  # older rclpy
            pass
        else:
            return EventsExecutor()
    return SingleThreadedExecutor()


class StopRequest:
    """SIGINT/SIGTERM as a request: the first sets ``requested``, a second interrupts at once."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: dict[int, Any] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        del signum, frame
        if self.requested:
            raise KeyboardInterrupt  # asked twice: the shutdown itself is stuck
        self.requested = True

    def __enter__(self) -> StopRequest:
        for signum in (signal.SIGINT, signal.SIGTERM):
            self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)


def run_node(
    factory: Callable[[], ClosableNode],
    *,
    program: str,
    package: str,
    description: str,
    specs: Sequence[ParameterSpec],
    args: Sequence[str] | None = None,
) -> int:
    """Check the command line, init rclpy, build the node, spin until asked to stop or finished,
    close; returns the exit status (0, the node's own, 2 for a usage error, 130 if forced)."""
    argv = list(sys.argv if args is None else args)
    user_args = user_arguments(argv)
    if "-h" in user_args or "--help" in user_args:
        print(help_text(program, description, specs))
        return 0
    if "--version" in user_args:
        print(f"{program} ({package}) {version_of(package)}")
        return 0
    problem = argument_problem(program, user_args) or parameter_file_problem(argv)
    if problem is not None:
        print(f"{program}: {problem}", file=sys.stderr)
        return EXIT_USAGE
    try:
        # rcl parses --ros-args (and a --params-file's YAML) here without logging; rclpy.init would
        # add a line of its own ("Failed to parse global arguments") to the same error
        rclpy.utilities.remove_ros_args(argv)
    except Exception as error:
        print(f"{program}: bad ROS arguments: {str(error).splitlines()[0]}", file=sys.stderr)
        return EXIT_USAGE
    with StopRequest() as stop:
        try:
            return _run(factory, program, argv, stop)
        except KeyboardInterrupt:  # a second signal: the shutdown itself was stuck
            return EXIT_INTERRUPTED


def _run(factory: Callable[[], ClosableNode], program: str, argv: list[str], stop: StopRequest) -> int:
    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as error:  # rcl reports a bad --params-file or -p while parsing the arguments
        print(f"{program}: bad ROS arguments: {str(error).splitlines()[0]}", file=sys.stderr)
        return EXIT_USAGE
    node: ClosableNode | None = None
    status = 0
    try:
        node = factory()
        # Everything built so far (rclpy, numpy, numba, the network) lives as long as the node: take
        # it out of the garbage collector's reach, or a full collection stalls a tick by ~100 ms.
        gc.collect()
        gc.freeze()
        executor = _executor()
        executor.add_node(node)  # type: ignore[arg-type]
        while not stop.requested and not node.finished and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        status = node.exit_status
    except ParameterError as error:
        print(f"{program}: {error}", file=sys.stderr)
        status = EXIT_USAGE
    finally:
        if node is not None:
            try:
                node.close()
                status = status or node.exit_status  # close() may find a failure (a bag it could not finish)
            finally:
                node.destroy_node()
        rclpy.try_shutdown()
    return status
