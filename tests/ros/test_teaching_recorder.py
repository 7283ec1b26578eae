"""The recorder under a teaching session: bags set apart (never lost, never learned), dropped, marked."""

from __future__ import annotations

from pathlib import Path

from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.learning.corrections import corrected_steps, is_correction
from ebn_core.skills.bag_source import demonstration_reader, read_demonstration_bag
from ebn_testing.ros import raw_step


def _status(values: list[tuple[str, str]]) -> bytes:
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message

    return serialize_message(DiagnosticStatus(values=[KeyValue(key=k, value=v) for k, v in values]))


def _record(
    recorder: object, episode: int, steps: int, *, end: bool = True, mark: dict[str, str] | None = None
) -> None:
    from ebn_core.io.wire import episode_end_values, episode_start_ns, episode_start_values, step_stamp_ns
    from ebn_core.worlds.scenarios import situations

    situation = situations("exp1", "train", count=episode + 1)[episode]
    start = episode_start_ns(episode)
    recorder.episode_started(episode, situation, _status(episode_start_values(situation)), start)  # type: ignore[attr-defined]
    for k in range(steps + 1 if end else steps):
        step = raw_step(step_stamp_ns(k, start), 2.0 - 0.1 * k)
        for topic in ("/odom", "/obstacles", "/ball"):
            recorder.message(topic, step[topic])  # type: ignore[attr-defined]
        if k < steps:
            recorder.message("/cmd_vel", step["/cmd_vel"])  # type: ignore[attr-defined]
    for key, value in (mark or {}).items():
        recorder.mark(episode, key, value)  # type: ignore[attr-defined]
    if end:
        values = _status(episode_end_values(situation, "success", steps))
        recorder.episode_ended(episode, values, steps, "success")  # type: ignore[attr-defined]


def test_discarded_and_interrupted_bags_are_kept_apart_where_learn_never_reads(tmp_path: Path) -> None:
    from ebn_teach_node.recorder import DemonstrationRecorder

    lines: list[str] = []
    recorder = DemonstrationRecorder(tmp_path, teacher="person", log=lines.append)
    _record(recorder, 0, 2)
    _record(recorder, 1, 2)
    kept, thrown = recorder.finished
    moved = recorder.set_apart(1, "discarded", "discard pressed")
    assert moved is not None and moved.parent == tmp_path / "go_to_ball" / "discarded"
    assert read_demonstration_bag(moved).steps == 2  # whole, only elsewhere
    assert not thrown.exists() and recorder.finished == [kept]
    _record(recorder, 2, 3, end=False)  # the gamepad falls silent mid-demonstration
    cut = recorder.set_apart(2, "interrupted", "the gamepad fell silent")
    assert cut is not None and cut.parent.name == "interrupted" and not recorder.recording
    demonstrations, skipped = load_demonstrations([tmp_path / "go_to_ball"], read=demonstration_reader())
    assert len(demonstrations) == 1 and skipped == []
    assert recorder.set_apart(9, "discarded", "no such episode") is None


def test_a_situation_never_started_is_dropped_and_a_correction_is_marked(tmp_path: Path) -> None:
    from ebn_core.io.wire import episode_start_values
    from ebn_core.worlds.scenarios import situations
    from ebn_teach_node.recorder import DemonstrationRecorder

    recorder = DemonstrationRecorder(tmp_path, teacher="person", log=lambda _: None)
    situation = situations("exp1", "train", count=1)[0]
    recorder.episode_started(0, situation, _status(episode_start_values(situation)), 1_000_000_000)
    assert recorder.recording
    recorder.drop(0)  # set up, never started: nothing was demonstrated
    assert not recorder.recording and not any((tmp_path / "go_to_ball").iterdir())
    _record(recorder, 1, 3, mark={"kind": "correction", "corrected_steps": "1..3"})
    (bag,) = recorder.finished
    correction = read_demonstration_bag(bag)
    assert is_correction(correction) and corrected_steps(correction) == [1, 2]


def _cmd_vel_count(bag: Path) -> int:
    import yaml

    information = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    (count,) = [
        entry["message_count"]
        for entry in information["topics_with_message_count"]
        if entry["topic_metadata"]["name"] == "/cmd_vel"
    ]
    return int(count)


def test_an_answer_to_the_end_state_before_the_sim_s_end_is_not_recorded(tmp_path: Path) -> None:
    """Real time: the teach node answers the end state's percepts with the stick's (moving)
    command, and that answer may come before /sim/episode's end: the end state has no command."""
    from ebn_core.io.wire import episode_end_values, episode_start_ns, episode_start_values, step_stamp_ns
    from ebn_core.worlds.scenarios import situations
    from ebn_teach_node.recorder import DemonstrationRecorder

    recorder = DemonstrationRecorder(tmp_path, teacher="person", log=lambda _: None)
    situation = situations("exp1", "train", count=1)[0]
    start, steps = episode_start_ns(0), 3
    recorder.episode_started(0, situation, _status(episode_start_values(situation)), start)
    for k in range(steps + 1):
        step = raw_step(step_stamp_ns(k, start), 2.0 - 0.1 * k)
        for topic in ("/odom", "/obstacles", "/ball", "/cmd_vel"):  # the end state answered too
            recorder.message(topic, step[topic])
    recorder.episode_ended(0, _status(episode_end_values(situation, "success", steps)), steps, "success")
    (bag,) = recorder.finished
    assert _cmd_vel_count(bag) == steps and read_demonstration_bag(bag).steps == steps


def test_a_discarded_bag_says_why_it_was_set_apart(tmp_path: Path) -> None:
    from ebn_teach_node.recorder import DemonstrationRecorder

    recorder = DemonstrationRecorder(tmp_path, teacher="person", log=lambda _: None)
    _record(recorder, 0, 2, mark={"end_reason": "end pressed"})
    moved = recorder.set_apart(0, "discarded", "re-record pressed")
    assert moved is not None
    text = (moved / "metadata.yaml").read_text()
    assert 'metadata.set_apart: "re-record pressed"' in text and "metadata.end_reason: end pressed" in text
    assert read_demonstration_bag(moved).steps == 2  # still a whole bag
