"""ebn_ros in one process: parameter tables, command-line checks, percept pairing, latency numbers,
the executor's reset rule. No DDS traffic: these run in a second each."""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from typing import Any

import pytest

pytest.importorskip("rclpy")

from rclpy.parameter import Parameter

from ebn_ros.latency import latency_of
from ebn_ros.pairing import PerceptPairing
from ebn_ros.runtime import (
    ParameterError,
    ParameterSpec,
    argument_problem,
    declare_parameters,
    help_text,
    user_arguments,
)

BETA = ParameterSpec("beta", 0.5, "inertia", minimum=0.0, maximum=1.0, exclusive_maximum=True)
RATE = ParameterSpec("rate", 10.0, "control rate", minimum=0.0, exclusive_minimum=True)
RESOURCES = ParameterSpec("resources", 1, "resources", minimum=1, maximum=2)
STEPPING = ParameterSpec("stepping", "lockstep", "how to step", choices=("lockstep", "realtime"))
FILES = ParameterSpec("network_files", Parameter.Type.STRING_ARRAY, "networks")
SPECS = (BETA, RATE, RESOURCES, STEPPING, FILES)


@pytest.fixture
def make_node() -> Iterator[object]:
    """Builds rclpy nodes with parameter overrides (as -p gives them) in a context of their own."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, args=[])
    made = []

    def make(**overrides: object) -> object:
        node = rclpy.create_node(
            "under_test",
            context=context,
            parameter_overrides=[Parameter(name, value=value) for name, value in overrides.items()],
        )
        made.append(node)
        return node

    try:
        yield make
    finally:
        for node in made:
            node.destroy_node()
        context.try_shutdown()


def test_each_range_is_written_once_and_gives_the_descriptor_the_check_and_the_help() -> None:
    descriptor = BETA.descriptor()
    assert descriptor.description == "inertia"
    assert descriptor.read_only
    assert descriptor.additional_constraints == "in [0, 1)"
    (bounds,) = descriptor.floating_point_range
    assert (bounds.from_value, bounds.to_value) == (0.0, 1.0)
    (integers,) = RESOURCES.descriptor().integer_range
    assert (integers.from_value, integers.to_value, integers.step) == (1, 2, 1)
    assert RATE.descriptor().floating_point_range[0].to_value == math.inf
    assert BETA.problem(0.99) is None and BETA.problem(0.0) is None
    assert BETA.problem(1.0) == "must be in [0, 1), not 1.0"
    assert RATE.problem(0.0) == "must be > 0, not 0.0"
    assert RATE.problem(float("nan")) is not None and RATE.problem("fast") is not None
    assert RESOURCES.problem(3) == "must be in [1, 2], not 3"
    assert RESOURCES.problem(1.5) is not None and RESOURCES.problem(True) is not None
    assert STEPPING.problem("sometimes") == "must be lockstep or realtime, not 'sometimes'"
    assert FILES.problem(["a.yaml"]) is None and FILES.problem("a.yaml") is not None
    text = help_text("sim", "The world.", SPECS)
    assert "--version" in text and "--ros-args" in text
    assert re.search(r"^  beta +inertia \(default: 0.5; in \[0, 1\)\)$", text, re.MULTILINE)


def test_declared_parameters_carry_their_descriptors(make_node) -> None:  # type: ignore[no-untyped-def]
    node = make_node(beta=0.25, rate=50)  # an integer for a double is the number meant
    values = declare_parameters(node, SPECS)
    assert values["beta"] == 0.25 and values["rate"] == 50.0 and values["network_files"] is None
    described = node.describe_parameter("beta")
    assert described.read_only and described.floating_point_range[0].to_value == 1.0
    assert "in [0, 1)" in described.additional_constraints


@pytest.mark.parametrize(
    ("overrides", "line"),
    [
        ({"beta": 1.0}, "parameter beta: must be in [0, 1), not 1.0"),
        ({"beta": "high"}, "parameter beta: must be a number in [0, 1), not 'high'"),
        ({"resources": 0}, "parameter resources: must be in [1, 2], not 0"),
        ({"stepping": "fast"}, "parameter stepping: must be lockstep or realtime, not 'fast'"),
        ({"network_files": "net.yaml"}, "parameter network_files: must be a list of strings"),
    ],
)
def test_a_bad_value_is_one_line_naming_the_parameter(make_node, overrides, line) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError) as raised:
        declare_parameters(make_node(**overrides), SPECS)
    assert str(raised.value).startswith(line)
    assert "\n" not in str(raised.value)


def test_an_unknown_parameter_names_the_closest_one(make_node) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=r"^unknown parameter bta \(did you mean beta\?\)$"):
        declare_parameters(make_node(bta=0.3), SPECS)
    with pytest.raises(ParameterError, match=r"^unknown parameter zzz \(--help lists the parameters\)"):
        declare_parameters(make_node(zzz=1), SPECS)


def test_use_sim_time_is_not_unknown(make_node) -> None:  # type: ignore[no-untyped-def]
    assert declare_parameters(make_node(use_sim_time=True), SPECS)["beta"] == 0.5


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (["sim", "--bogus"], "unknown argument '--bogus' (see sim --help)"),
        (["sim", "-p", "x:=y"], "-p x:=y must come after --ros-args, as in: sim --ros-args -p x:=y"),
        (["sim", "rate:=5"], "rate:=5 must come after --ros-args, as in: sim --ros-args -p rate:=5"),
        (["sim", "--params-file", "a.yaml"], "--params-file a.yaml must come after --ros-args"),
        (["sim", "--ros-args", "-p", "a:=1", "--", "extra"], "unknown argument 'extra'"),
    ],
)
def test_an_argument_outside_ros_args_is_one_line_naming_it(argv: list[str], line: str) -> None:
    problem = argument_problem("sim", user_arguments(argv))
    assert problem is not None and problem.startswith(line)


def test_ros_arguments_are_not_user_arguments() -> None:
    argv = ["sim", "--ros-args", "-p", "rate:=5", "--params-file", "a.yaml", "-r", "__node:=x"]
    assert user_arguments(argv) == []
    assert argument_problem("sim", []) is None


def test_pairing_hands_out_a_step_once_both_halves_are_in_whatever_the_order() -> None:
    pairing: PerceptPairing[str] = PerceptPairing(limit=3)
    assert pairing.add("/ball", 10, "ball 10") is None
    assert pairing.add("/obstacles", 20, "obstacles 20") is None
    assert pairing.add("/obstacles", 10, "obstacles 10") == ("ball 10", "obstacles 10")
    assert pairing.add("/ball", 20, "ball 20") == ("ball 20", "obstacles 20")
    assert pairing.waiting() == 0
    for stamp in range(30, 40):  # halves whose partners never come do not pile up
        pairing.add("/ball", stamp, "lonely")
    assert pairing.waiting() <= 4
    with pytest.raises(ValueError, match="/odom is not a percept topic"):
        pairing.add("/odom", 1, "x")


def test_a_complete_step_forgets_older_halves() -> None:
    pairing: PerceptPairing[int] = PerceptPairing()
    pairing.add("/ball", 1, 1)
    pairing.add("/ball", 2, 2)
    pairing.add("/obstacles", 2, 2)
    assert pairing.waiting() == 0


def test_latency_numbers_count_late_and_missing_answers_and_late_ticks() -> None:
    ms = 1_000_000
    # 50 Hz (20 ms): steps at 0, 20, 40, 100 (a late tick), 120 ms; the last is left out (window end)
    balls = {1: 0, 2: 20 * ms, 3: 40 * ms, 4: 100 * ms, 5: 120 * ms}
    commands = {1: 2 * ms, 2: 20 * ms + 3 * ms, 4: 100 * ms + 30 * ms}  # 3 never answered, 4 late
    result = latency_of(balls, commands, 50.0)
    assert result.steps == 4
    assert result.unanswered == 1 and result.late_answers == 1 and result.missed_periods == 2
    assert result.late_sim_ticks == 1
    assert result.latency_median_ms == pytest.approx(3.0)
    assert result.latency_max_ms == pytest.approx(30.0)
    empty = latency_of({}, {}, 50.0)
    assert empty.steps == 0 and math.isnan(empty.latency_p99_ms)


def test_executor_starts_afresh_on_an_announced_episode_time_going_back_or_a_gap() -> None:
    pytest.importorskip("ebn_exec_node")
    from ebn_exec_node.executor_node import EpisodeResets

    step = 100_000_000
    resets = EpisodeResets(gap_ns=300_000_000)
    assert not resets.due(0)  # the first set: nothing to forget
    assert not resets.due(step) and not resets.due(2 * step)
    resets.announced(5 * step)  # announced ahead of its first step (it overtook the last one)
    assert not resets.due(3 * step) and not resets.due(4 * step)
    assert resets.due(5 * step)
    assert not resets.due(6 * step)
    resets.announced(6 * step)  # came after its first step was answered: nothing to do
    assert not resets.due(7 * step)
    assert resets.due(2 * step)  # time went backwards
    assert not resets.due(3 * step)
    assert resets.due(3 * step + 301_000_000)  # a gap longer than the timeout
    resets.announced(None)  # a start without a stamp (a bag of ebn record): the next set
    assert resets.due(3 * step + 401_000_000)
    assert not resets.due(3 * step + 501_000_000)


def _status_fields(array: Any) -> list[tuple[str, ...]]:  # a DiagnosticArray (untyped class)
    rows: list[tuple[str, ...]] = [("stamp", str(array.header.stamp.sec), str(array.header.stamp.nanosec))]
    for status in array.status:
        rows.append((status.name, status.message, status.hardware_id, repr(status.level)))
        rows.extend((item.key, item.value) for item in status.values)
    return rows


def test_the_reused_status_message_says_what_a_new_one_says_tick_after_tick() -> None:
    from ebn_core.worlds.actions import Command
    from ebn_exec_node.conversions import StatusMessage

    names, actions = ["m0", "m1"], ["walk", "turn_left"]
    reused = StatusMessage(names, actions)
    ticks = [
        (1_000_000_007, [0.5, 0.25], [1.0, 0.0], [0.5, 0.0], ("m0",), Command(True, 0), {"r": 0.6}, ""),
        (2_000_000_000, [0.1, 0.9], [0.0, 1.0], [0.0, 0.9], ("m1",), Command(False, 1), {"r": 0.54}, ""),
        (3_000_000_000, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], (), Command(), {}, "invalid percepts: NaN"),
    ]
    for tick in ticks:
        fresh = _status_fields(StatusMessage(names, actions).update(*tick))
        assert _status_fields(reused.update(*tick)) == fresh
    first = _status_fields(StatusMessage(names, actions).update(*ticks[0]))
    assert first[0] == ("stamp", "1", "7")
    assert ("threshold.r", "0.6") in first and ("command", "walk") in first
    assert first[[row[0] for row in first].index("ebn/module/m0") + 1 :][:4] == [
        ("a", "0.5"),
        ("e", "1"),
        ("h", "0.5"),
        ("ran", "true"),
    ]
    last = _status_fields(reused.message)
    assert not any(row[0].startswith("threshold.") for row in last)  # the old thresholds are gone
    assert last[1][1] == "invalid percepts: NaN" and last[1][3] != first[1][3]  # WARN, not OK
