"""Demonstrations recorded over ROS (sim + scripted teacher + teach node) are `ebn record`'s."""

from __future__ import annotations

import signal
import time
from dataclasses import replace
from pathlib import Path

import pytest
from mcap.reader import make_reader

from ebn_core.io.bags import BagError
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_core.worlds import scenarios
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.teacher import PersonTeacher, Teacher, teacher_seed
from ebn_testing.ros import Nodes, raw_step, require_workspace, wait_until

pytestmark = [pytest.mark.timeout(120)]


def _start_teaching(
    nodes: Nodes,
    bag_dir: Path,
    seed: int,
    episodes: int,
    teacher_params: dict[str, object] | None = None,
    **sim: object,
) -> tuple[object, object, object]:
    teach = nodes.start(
        "ebn_teach_node", "teach", params={"bag_dir": str(bag_dir), "teacher_seed": seed}, label="teach"
    )
    teacher = nodes.start(
        "ebn_teach_node", "teacher", params={"seed": seed, **(teacher_params or {})}, label="teacher"
    )
    simulator = nodes.start(
        "ebn_sim_node",
        "sim",
        params={"experiment": "exp1", "split": "train", "episodes": episodes, "markers": False, **sim},
        label="sim",
    )
    return teach, teacher, simulator


@pytest.mark.ros
def test_demonstrations_recorded_over_ros_equal_ebn_record_for_the_same_seed(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    seed, count = 3, 8
    teach, _teacher, simulator = _start_teaching(nodes, tmp_path / "bags", seed, count, exit_when_done=True)
    assert simulator.wait(timeout=60) == 0, simulator.output()  # type: ignore[attr-defined]
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()  # type: ignore[attr-defined]
    teach.send(signal.SIGINT)  # type: ignore[attr-defined]
    assert teach.wait(timeout=5) == 0  # type: ignore[attr-defined]

    expected = record_demonstrations("exp1", count, seed=seed)
    bags = sorted(folder.iterdir())
    assert [bag.name for bag in bags] == [f"{d.situation.name}-t{d.seed}" for d in expected]
    for bag, reference in zip(bags, expected, strict=True):
        recorded = read_demonstration_bag(bag)
        assert recorded.same_as(reference), bag.name
    # zstd-compressed MCAP, skill/seed/outcome in custom_data
    metadata = (bags[0] / "metadata.yaml").read_text()
    assert "storage_identifier: mcap" in metadata
    with next(bags[0].glob("*.mcap")).open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and {chunk.compression for chunk in summary.chunk_indexes} == {"zstd"}
    for key in ("skill: go_to_ball", f"seed: '{expected[0].seed}'", "outcome: success"):
        assert key in metadata, key


@pytest.mark.ros
def test_the_person_teacher_over_ros_in_lockstep_is_ebn_records_person_teacher(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    seed, count = 4, 4
    teach, teacher, simulator = _start_teaching(
        nodes, tmp_path / "bags", seed, count, {"teacher": "person"}, exit_when_done=True
    )
    assert simulator.wait(timeout=60) == 0, simulator.output()  # type: ignore[attr-defined]
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()  # type: ignore[attr-defined]
    teach.send(signal.SIGINT)  # type: ignore[attr-defined]
    assert teach.wait(timeout=5) == 0  # type: ignore[attr-defined]

    expected = record_demonstrations("exp1", count, seed=seed, teacher="person")
    log = teacher.output()  # type: ignore[attr-defined]
    for bag, reference in zip(sorted(folder.iterdir()), expected, strict=True):
        recorded = read_demonstration_bag(bag)
        # the same demonstration; d is in the in-process record's metadata and in the node's log
        assert replace(recorded, metadata=reference.metadata).same_as(reference), bag.name
        d = reference.metadata["reaction_steps"]
        late = f"{d} step{'' if d == '1' else 's'} late"
        assert f"situation {reference.situation.index}: answering {late}" in log, log


@pytest.mark.ros
def test_a_teacher_node_given_a_reaction_in_lockstep_answers_that_many_steps_late(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    seed, count = 6, 2
    teach, _teacher, simulator = _start_teaching(
        nodes, tmp_path / "bags", seed, count, {"reaction": 1.0}, exit_when_done=True
    )
    assert simulator.wait(timeout=60) == 0, simulator.output()  # type: ignore[attr-defined]
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()  # type: ignore[attr-defined]
    teach.send(signal.SIGINT)  # type: ignore[attr-defined]
    assert teach.wait(timeout=5) == 0  # type: ignore[attr-defined]
    situations = list(scenarios.situations("exp1", "train", count=count))
    for bag, situation in zip(sorted(folder.iterdir()), situations, strict=True):
        scripted = Teacher(seed=teacher_seed(seed, situation.index), skill=situation.skill)
        late = PersonTeacher(scripted, reaction=1)
        expected = run_episode(situation, late)
        assert replace(read_demonstration_bag(bag), metadata=expected.metadata).same_as(expected), bag.name


@pytest.mark.ros
def test_sigterm_during_recording_leaves_every_finished_bag_readable(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    # Real time at 100 steps/s: a demonstration lasts about 0.3 s, so the signal lands mid-way.
    teach, _teacher, _simulator = _start_teaching(
        nodes, tmp_path / "bags", 4, 40, stepping="realtime", rate=100.0
    )
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) >= 3, 30), teach.output()  # type: ignore[attr-defined]
    time.sleep(0.13)
    begin = time.monotonic()
    teach.send(signal.SIGTERM)  # type: ignore[attr-defined]
    assert teach.wait(timeout=5) == 0, teach.output()  # type: ignore[attr-defined]
    assert time.monotonic() - begin < 1.5
    assert "Traceback" not in teach.output()  # type: ignore[attr-defined]
    readable, skipped = 0, []
    bags_in_order = sorted(folder.iterdir())
    for bag in bags_in_order:
        assert (bag / "metadata.yaml").exists(), f"{bag} was left without metadata.yaml"
        try:
            demonstration = read_demonstration_bag(bag)
        except BagError as error:
            skipped.append((bag, str(error)))
            continue
        readable += 1
        assert demonstration.outcome == "success"
        assert demonstration.steps == len(demonstration.commands)
    assert readable >= 3, (readable, skipped, [p.name for p in bags_in_order])
    # at most the one in progress (the last) is lost, and the reader says why: no end of episode
    # yet, or its last steps still on their way when the signal came (as in test_faults)
    assert len(skipped) <= 1, skipped
    assert all(bag == bags_in_order[-1] and reason for bag, reason in skipped), skipped


@pytest.mark.ros
def test_sigkill_during_recording_loses_only_the_demonstration_in_progress(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    from ebn_core.io.bag_folders import load_demonstrations
    from ebn_core.skills.bag_source import demonstration_reader

    teach, _teacher, _simulator = _start_teaching(
        nodes, tmp_path / "bags", 5, 40, stepping="realtime", rate=100.0
    )
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) >= 2, 30), teach.output()  # type: ignore[attr-defined]
    time.sleep(0.17)
    teach.send(signal.SIGKILL)  # type: ignore[attr-defined]
    teach.wait(timeout=5)  # type: ignore[attr-defined]
    finished = sorted(bag.parent for bag in folder.glob("*/metadata.yaml"))
    demonstrations, skipped = load_demonstrations([str(folder)], read=demonstration_reader())
    assert len(demonstrations) == len(finished) >= 2
    # The killed recorder's open bag (no metadata.yaml) is the only one skipped, with its reason.
    assert len(skipped) <= 1
    for path, reason in skipped:
        assert Path(path) not in finished and "metadata.yaml" in reason


def test_recorder_sorts_raw_messages_into_one_complete_bag_per_episode(tmp_path: Path) -> None:
    """Out-of-order arrival, resends, answers to the end state: each bag still holds each step once."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message

    from ebn_core.io.wire import (
        cdr_header_stamp,
        episode_end_values,
        episode_start_ns,
        episode_start_values,
        step_stamp_ns,
    )
    from ebn_core.worlds.scenarios import situations
    from ebn_teach_node.recorder import DemonstrationRecorder

    situation = situations("exp1", "train", count=1)[0]
    lines: list[str] = []
    recorder = DemonstrationRecorder(tmp_path, base_seed=7, log=lines.append)

    def status(values: list[tuple[str, str]]) -> bytes:
        return serialize_message(DiagnosticStatus(values=[KeyValue(key=k, value=v) for k, v in values]))

    start = episode_start_ns(3)
    steps = [raw_step(step_stamp_ns(k, start), 2.0 - 0.1 * k) for k in range(3)]
    assert cdr_header_stamp(steps[1]["/ball"]) == step_stamp_ns(1, start)
    # step 0 arrives before the episode's start status: it waits
    recorder.message("/ball", steps[0]["/ball"])
    recorder.episode_started(3, situation, status(episode_start_values(situation, first_stamp=start)), start)
    for k, step in enumerate(steps):
        for topic in ("/odom", "/obstacles", "/ball"):
            recorder.message(topic, step[topic])
        recorder.message("/ball", step["/ball"])  # sent again: dropped
        if k == 1:
            # the end status overtakes the last command: the bag waits for it
            recorder.episode_ended(3, status(episode_end_values(situation, "success", 2)), 2, "success")
            assert recorder.recording
        recorder.message("/cmd_vel", step["/cmd_vel"])  # step 2's (the end state's) is dropped
    assert not recorder.recording
    (bag,) = recorder.finished
    demonstration = read_demonstration_bag(bag)
    assert demonstration.steps == 2 and demonstration.outcome == "success"
    assert demonstration.percepts[:, 0].tolist() == pytest.approx([2000.0, 1900.0, 1800.0])
    assert [c.label for c in demonstration.commands] == ["walk", "walk"]
    assert bag.name.endswith(f"-t{recorder.seed_of(situation)}")
    # a late message of the closed episode opens nothing
    recorder.message("/ball", steps[0]["/ball"])
    assert not recorder.recording and lines[-1].startswith("recorded")


def test_the_next_episode_starting_before_the_last_messages_arrive_loses_no_bag(tmp_path: Path) -> None:
    """/sim/episode is not ordered with /ball, /obstacles, /cmd_vel: the next start may overtake the
    ended episode's last percepts and command (seen under load). Both demonstrations stay whole."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message

    from ebn_core.io.wire import episode_end_values, episode_start_ns, episode_start_values, step_stamp_ns
    from ebn_core.worlds.scenarios import situations
    from ebn_teach_node.recorder import DemonstrationRecorder

    first, second = situations("exp1", "train", count=2)
    recorder = DemonstrationRecorder(tmp_path, base_seed=7, log=lambda _: None)

    def status(values: list[tuple[str, str]]) -> bytes:
        return serialize_message(DiagnosticStatus(values=[KeyValue(key=k, value=v) for k, v in values]))

    def steps_of(episode: int) -> list[dict[str, bytes]]:
        start = episode_start_ns(episode)
        return [raw_step(step_stamp_ns(k, start), 2.0 - 0.1 * k) for k in range(3)]

    one, two = steps_of(0), steps_of(1)
    recorder.episode_started(0, first, status(episode_start_values(first)), episode_start_ns(0))
    for step in one[:2]:
        for topic in ("/odom", "/obstacles", "/ball"):
            recorder.message(topic, step[topic])
    recorder.message("/cmd_vel", one[0]["/cmd_vel"])
    recorder.episode_ended(0, status(episode_end_values(first, "success", 2)), 2, "success")
    # the next episode's start and first step overtake episode 0's last command and end state
    recorder.episode_started(1, second, status(episode_start_values(second)), episode_start_ns(1))
    for topic in ("/odom", "/obstacles", "/ball"):
        recorder.message(topic, two[0][topic])
    recorder.message("/cmd_vel", one[1]["/cmd_vel"])
    for topic in ("/odom", "/obstacles", "/ball"):
        recorder.message(topic, one[2][topic])
    assert len(recorder.finished) == 1 and recorder.open_episode == 1
    recorder.message("/cmd_vel", two[0]["/cmd_vel"])
    for topic in ("/odom", "/obstacles", "/ball"):
        recorder.message(topic, two[1][topic])
    recorder.episode_ended(1, status(episode_end_values(second, "success", 1)), 1, "success")
    assert not recorder.recording
    assert [read_demonstration_bag(bag).steps for bag in recorder.finished] == [2, 1]


def test_episodes_are_placed_by_what_sim_episode_says_not_by_a_layout_of_sim_time(tmp_path: Path) -> None:
    """One rule for episode boundaries, the executor's: the start names the stamp of step 0, the
    end the steps. A source that runs its episodes back to back (a real robot's clock, another
    simulator) is recorded as well as the sim's 1000 s apart; a step that arrives before its
    episode's start waits for it, a message between episodes is dropped."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message

    from ebn_core.io.wire import episode_end_values, episode_start_values, step_stamp_ns
    from ebn_core.worlds.scenarios import situations
    from ebn_teach_node.recorder import DemonstrationRecorder

    first, second = situations("exp1", "train", count=2)
    recorder = DemonstrationRecorder(tmp_path, base_seed=7, log=lambda _: None)

    def status(values: list[tuple[str, str]]) -> bytes:
        return serialize_message(DiagnosticStatus(values=[KeyValue(key=k, value=v) for k, v in values]))

    one_start = 7_300_000_000  # any clock: 7.3 s
    two_start = step_stamp_ns(3, one_start)  # the next episode begins one step after the end state
    one = [raw_step(step_stamp_ns(k, one_start), 2.0 - 0.1 * k) for k in range(3)]
    two = [raw_step(step_stamp_ns(k, two_start), 1.0 - 0.1 * k) for k in range(2)]
    recorder.episode_started(5, first, status(episode_start_values(first, first_stamp=one_start)), one_start)
    for k, step in enumerate(one):
        for topic in ("/odom", "/obstacles", "/ball"):
            recorder.message(topic, step[topic])
        if k < 2:
            recorder.message("/cmd_vel", step["/cmd_vel"])
    recorder.episode_ended(5, status(episode_end_values(first, "success", 2)), 2, "success")
    # the next episode's first step overtakes its start: it waits for it
    for topic in ("/odom", "/obstacles", "/ball"):
        recorder.message(topic, two[0][topic])
    assert recorder.open_episode is None and len(recorder.finished) == 1
    recorder.episode_started(
        6, second, status(episode_start_values(second, first_stamp=two_start)), two_start
    )
    recorder.message("/ball", raw_step(step_stamp_ns(-2, two_start), 0.0)["/ball"])  # between: dropped
    recorder.message("/cmd_vel", two[0]["/cmd_vel"])
    for topic in ("/odom", "/obstacles", "/ball"):
        recorder.message(topic, two[1][topic])
    recorder.episode_ended(6, status(episode_end_values(second, "success", 1)), 1, "success")
    assert not recorder.recording
    bags = [read_demonstration_bag(bag) for bag in recorder.finished]
    assert [bag.steps for bag in bags] == [2, 1]
    assert bags[1].percepts[:, 0].tolist() == pytest.approx([1000.0, 900.0])
    # a start that names no first stamp places nothing: nothing of it is recorded
    recorder.episode_started(7, first, status(episode_start_values(first)))
    assert not recorder.recording


def test_teacher_node_computes_the_worlds_exact_percepts_bit_for_bit() -> None:
    from ebn_core.worlds.actions import Command
    from ebn_core.worlds.field import Field
    from ebn_core.worlds.percepts import percepts_from_positions
    from ebn_core.worlds.scenarios import situations
    from ebn_teach_node.conversions import exact_positions

    for situation in situations("exp3", "test", count=3, obstacles=6):
        world = Field(situation)
        for k in range(40):
            assert percepts_from_positions(*exact_positions(situation, world.odometry())) == (
                world.exact_percept_values()
            )
            if world.done:
                break
            world.step(Command(walk=k % 3 != 0, turn=0) if k % 3 else Command(turn=1))
