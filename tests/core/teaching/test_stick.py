"""The stick: one gamepad in charge, the deadman's zero on release, a timeout per /joy source."""

from __future__ import annotations

from collections.abc import Sequence

from ebn_core.teaching.answers import StepAnswers
from ebn_core.teaching.arbitration import CorrectionGate
from ebn_core.teaching.episodes import STEP_PERIOD_NS, EpisodeTimeline
from ebn_core.teaching.stick import JoyInput, Stick
from ebn_core.worlds.actions import IDLE, Command

S = 1_000_000_000
WALK = Command(walk=True)


class _Layout:
    """Button 0 the deadman, axis 0 > 0.5 walks."""

    enable_button = 0
    resources = 1

    def shortfall(self, axes: Sequence[float], buttons: Sequence[int]) -> str | None:
        return None

    def enabled(self, buttons: Sequence[int]) -> bool:
        return bool(buttons[0])

    def command(self, axes: Sequence[float], buttons: Sequence[int]) -> Command:
        return WALK if buttons[0] and axes[0] > 0.5 else IDLE


def _joy(source: str, *, held: bool, walk: bool = False, stamp: int = 0) -> JoyInput:
    return JoyInput(source, [1.0 if walk else 0.0], [int(held)], stamp)


def test_the_deadman_s_release_is_said_once_and_the_stick_then_stands() -> None:
    stick = Stick(_Layout(), 0.5)
    assert stick.command() == IDLE and stick.stamp_ns == -1
    assert stick.receive(_joy("pad", held=True, walk=True, stamp=7), 0) is False
    assert stick.holding and stick.command() == WALK and stick.stamp_ns == 7
    assert stick.receive(_joy("pad", held=False), S // 10) is True  # the one zero command
    assert stick.receive(_joy("pad", held=False), S // 5) is False
    assert not stick.holding and stick.command() == IDLE


def test_a_holder_falling_silent_is_a_release_though_another_source_keeps_publishing() -> None:
    stick = Stick(_Layout(), 0.5)
    stick.receive(_joy("pad", held=True, walk=True), 0)
    # the teleop window publishes at rest all along: ignored while the pad holds the deadman
    for tick in range(1, 6):
        assert stick.receive(_joy("window", held=False), tick * S // 10) is None
    assert stick.command() == WALK
    assert stick.expire(S // 2) == ([], None)  # 0.5 s: not yet
    # 0.6 s: the window's message comes first and is heard; the pad's silence is still a release
    assert stick.receive(_joy("window", held=False), 6 * S // 10) is False
    gone, silence = stick.expire(6 * S // 10)
    assert gone == ["pad"] and silence is not None and silence.source == "pad"
    assert "'pad'" in silence.line() and "others publish" in silence.line()
    assert stick.expire(7 * S // 10) == ([], None)  # said once


def test_the_only_source_falling_silent_stops_the_stick_and_a_quiet_non_holder_is_forgotten_quietly() -> None:
    stick = Stick(_Layout(), 0.5)
    stick.receive(_joy("window", held=False), 0)
    stick.receive(_joy("pad", held=True, walk=True), S // 10)
    gone, silence = stick.expire(7 * S // 10)  # both silent; the stick listened to the pad
    assert set(gone) == {"window", "pad"} and silence is not None
    assert silence.line() == "no /joy for 0.5 s" and stick.command() == IDLE and stick.latest is None
    stick.receive(_joy("pad", held=True, walk=True), S)
    stick.receive(_joy("window", held=False), S)
    stick.receive(_joy("pad", held=False), 2 * S)  # released: the window's message comes last
    stick.receive(_joy("window", held=False), 2 * S)
    gone, silence = stick.expire(2 * S + 6 * S // 10)
    assert silence is not None  # the window's (the latest) silence
    # a pad at rest falls silent while the window's message is the latest: forgotten quietly
    stick.receive(_joy("pad", held=False), 3 * S)
    stick.receive(_joy("window", held=False), 3 * S + 3 * S // 10)
    assert stick.expire(3 * S + 55 * S // 100) == (["pad"], None)


def test_the_correction_gate_takes_the_held_deadman_then_its_zero_then_the_network() -> None:
    gate = CorrectionGate()
    timeline = EpisodeTimeline()
    span = timeline.started(1, 10 * S, 100)
    step = STEP_PERIOD_NS
    stamps = [10 * S + k * step for k in range(12)]
    assert gate.choose(stamps[0], False, IDLE) is None  # the network's answer has not come
    gate.navigation(stamps[0], WALK)
    assert gate.choose(stamps[0], False, IDLE) == WALK
    gate.navigation(stamps[1], WALK)
    assert gate.choose(stamps[1], True, Command(turn=1)) == Command(turn=1)
    for k in range(2, 7):  # released: the zero holds the joystick's 0.5 s, then the network
        gate.navigation(stamps[k], WALK)
        assert gate.choose(stamps[k], False, IDLE) == IDLE
    gate.navigation(stamps[7], WALK)
    assert gate.choose(stamps[7], False, IDLE) == WALK
    assert gate.corrected_steps(span, 12) == {1}
    assert gate.corrected_steps(span, 12) == set()  # forgotten once marked


def test_step_answers_wait_for_the_rule_answer_once_and_repeat_the_same_answer() -> None:
    timeline = EpisodeTimeline()
    timeline.started(1, 0, 10)
    parts: dict[int, set[str]] = {}

    def complete(topic: str, stamp: int) -> bool:
        parts.setdefault(stamp, set()).add(topic)
        return parts[stamp] == {"/a", "/b"}

    answers: StepAnswers[str] = StepAnswers(timeline, "/b", complete)
    published: list[tuple[Command, int]] = []

    def publish(command: Command, stamp: int) -> str:
        published.append((command, stamp))
        return f"answer {stamp}"

    assert answers.part("/a", 0) is None and answers.pending == []
    assert answers.part("/b", 0) is None and answers.pending == [0]
    answers.answer(lambda stamp: None, publish)  # the rule says wait
    assert published == [] and answers.pending == [0]
    answers.answer(lambda stamp: WALK, publish)
    assert published == [(WALK, 0)] and answers.pending == [] and answers.last_answered == 0
    assert answers.part("/a", 0) is None  # a repeat of another topic: nothing
    assert answers.part("/b", 0) == "answer 0"  # the step sent again: the same answer
    answers.answer(lambda stamp: WALK, publish)
    assert published == [(WALK, 0)]  # never answered twice
