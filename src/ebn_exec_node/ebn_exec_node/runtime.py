"""What every node of the project shares (the sim and teach packages depend on this one for it):
declared parameters with help, and the Jazzy main idiom.

A node lists its parameters once (:class:`ParameterSpec`); they are declared from that list, shown
by ``--help``, and a bad value raises :class:`ParameterError`, which ``run_node`` turns into one
line on stderr and exit status 2 before anything was published. SIGINT and SIGTERM end the spin
loop (rclpy's signal handlers shut the context down) and ``close()`` runs in ``finally``.
"""

from __future__ import annotations

import gc
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import rclpy
import rclpy.utilities
from rclpy.exceptions import ParameterUninitializedException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter


class ParameterError(ValueError):
    """A node parameter with a bad value; the message names the parameter."""


@dataclass(frozen=True)
class ParameterSpec:
    """One ROS parameter: name, default (its type is the parameter's type) and what it means."""

    name: str
    default: Any  # a value, or an rclpy Parameter.Type to declare a list that may stay unset
    description: str


class ClosableNode(Protocol):
    """A node that can say it has finished and close what it writes."""

    finished: bool
    exit_status: int

    def close(self) -> None:
        """Release files and stop the robot; called once on the way out."""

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


def declare_parameters(node: Node, specs: Sequence[ParameterSpec]) -> dict[str, Any]:
    """Declare every parameter of ``specs`` and return their values by name."""
    values: dict[str, Any] = {}
    for spec in specs:
        try:
            node.declare_parameter(spec.name, spec.default)
        except Exception as error:  # rclpy raises several types for a value of the wrong type
            raise ParameterError(f"parameter {spec.name}: {error}") from None
        try:
            value = node.get_parameter(spec.name).value
        except ParameterUninitializedException:
            value = None  # declared by type only (a list that may stay empty) and not given
        values[spec.name] = value
    return values


def help_text(program: str, description: str, specs: Sequence[ParameterSpec]) -> str:
    """The ``--help`` text: usage as ``ros2 run`` takes it and every parameter with its default."""
    lines = [
        f"usage: {program} [--help] [--ros-args [--params-file FILE] [-p NAME:=VALUE]...]",
        "",
        description,
        "",
        "parameters (config/*.yaml keyed by node name under ros__parameters, or -p NAME:=VALUE):",
    ]
    width = max((len(spec.name) for spec in specs), default=0)
    for spec in specs:
        default = "unset" if isinstance(spec.default, Parameter.Type) else repr(spec.default)
        lines.append(f"  {spec.name:<{width}}  {spec.description} (default: {default})")
    return "\n".join(lines)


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


def run_node(
    factory: Callable[[], ClosableNode],
    *,
    program: str,
    description: str,
    specs: Sequence[ParameterSpec],
    args: Sequence[str] | None = None,
) -> int:
    """Init rclpy, build the node, spin until shut down or finished, close; the exit status."""
    argv = list(sys.argv if args is None else args)
    try:
        user_args = rclpy.utilities.remove_ros_args(argv)[1:]
        if "-h" in user_args or "--help" in user_args:
            print(help_text(program, description, specs))
            return 0
        rclpy.init(args=argv)
    except Exception as error:  # rcl reports a bad --params-file or -p while parsing the arguments
        print(f"{program}: bad ROS arguments: {str(error).splitlines()[0]}", file=sys.stderr)
        return 2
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
        while rclpy.ok() and not node.finished:
            try:
                executor.spin_once(timeout_sec=0.1)
            except Exception:
                if rclpy.ok():
                    raise
                break  # a signal shut the context down while a callback was publishing: stop
        status = node.exit_status
    except ParameterError as error:
        print(f"{program}: {error}", file=sys.stderr)
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        status = 0 if node is None else node.exit_status
    finally:
        if node is not None:
            node.close()
            status = status or node.exit_status  # close() may find a failure (a bag it could not finish)
            node.destroy_node()
        rclpy.try_shutdown()
    return status
