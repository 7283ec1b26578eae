"""The teaching session's state machine: start when ready, end, discard, re-record, faults."""

from __future__ import annotations

import pytest

from ebn_core.teaching.session import (
    BEGIN,
    DISCARD,
    DISCARD_BAG,
    DROP,
    END,
    END_EPISODE,
    FINISHED,
    INTERRUPT_BAG,
    KEEP,
    NEXT_SITUATION,
    RECORDING,
    REPEAT_SITUATION,
    RERECORD,
    START,
    WAITING,
    Action,
    ButtonEdges,
    SessionButtons,
    SessionStatus,
    TeachingSession,
)


def kinds(actions: list[Action]) -> list[str]:
    return [action.kind for action in actions]


def test_a_situation_waits_until_the_person_presses_start() -> None:
    session = TeachingSession(target=2)
    assert session.situation_ready(1, "exp1-train-s1000-0000") == []
    assert session.phase == WAITING and not session.may_drive
    assert session.press(END) == []  # nothing to end yet
    assert kinds(session.press(START)) == [BEGIN]
    assert session.phase == RECORDING and session.may_drive
    assert session.status().situation == "exp1-train-s1000-0000"


def test_a_start_pressed_before_the_situation_is_set_up_begins_it_when_it_is() -> None:
    session = TeachingSession()
    assert session.press(START) == []
    assert kinds(session.situation_ready(1, "a")) == [BEGIN]


def test_demonstrations_are_counted_until_the_target_then_the_session_finishes() -> None:
    session = TeachingSession(target=2)
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.episode_ended(1, "success")) == [KEEP, NEXT_SITUATION]
    status = session.status()
    assert (status.phase, status.number, status.target, status.kept) == (WAITING, 2, 2, 1)
    assert status.last == "1 success, kept"
    session.situation_ready(2, "b")
    session.press(START)
    assert session.status().lines()[0].startswith("RECORDING demonstration 2 of 2")
    assert kinds(session.episode_ended(2, "timeout")) == [KEEP]
    assert session.phase == FINISHED and session.press(START) == []


def test_end_asks_the_sim_to_end_and_keeps_the_demonstration() -> None:
    session = TeachingSession()
    session.situation_ready(1, "a")
    session.press(START)
    assert session.press(END) == [Action(END_EPISODE, 1, "end pressed")]
    assert kinds(session.episode_ended(1, "timeout")) == [KEEP, NEXT_SITUATION]
    assert session.status().last == "1 end pressed, kept"  # the person ended it, not a timeout


def test_discard_while_recording_sets_the_demonstration_apart_and_goes_on() -> None:
    session = TeachingSession(target=1)
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.press(DISCARD)) == [END_EPISODE]
    assert kinds(session.episode_ended(1, "collision")) == [DISCARD_BAG, NEXT_SITUATION]
    assert session.kept == 0 and session.status().discarded == 1 and session.phase == WAITING


def test_discard_while_waiting_throws_away_the_last_kept_one_only_once() -> None:
    session = TeachingSession(target=3)
    session.situation_ready(1, "a")
    session.press(START)
    session.episode_ended(1, "success")
    session.situation_ready(2, "b")
    assert session.press(DISCARD) == [Action(DISCARD_BAG, 1, "discard pressed")]
    assert session.press(DISCARD) == []  # nothing kept left
    assert session.status().number == 1 and session.held == (2, "b")  # the next situation stays


def test_rerecord_repeats_the_same_situation_and_drops_the_one_set_up() -> None:
    session = TeachingSession()
    session.situation_ready(1, "a")
    session.press(START)
    session.episode_ended(1, "collision")
    session.situation_ready(2, "b")
    assert kinds(session.press(RERECORD)) == [DISCARD_BAG, REPEAT_SITUATION]
    assert session.press(START) == []  # waits for the re-recorded situation, not the held one
    # the sim sets the held situation aside (an end with no step) and sets up the last one
    assert session.holds(2) and session.episode_ended(2, "timeout") == [
        Action(DROP, 2, "set aside: re-recording the last situation")
    ]
    assert kinds(session.situation_ready(3, "a")) == [BEGIN]  # the start pressed meanwhile
    # re-record while recording: the demonstration is discarded and its situation comes again
    session.press(START)
    assert kinds(session.press(RERECORD)) == [END_EPISODE]
    assert kinds(session.episode_ended(3, "timeout")) == [DISCARD_BAG, REPEAT_SITUATION]
    assert session.status().last == "1 re-record pressed, discarded"


def test_a_refused_rerecord_is_said_and_the_held_situation_stays_the_one_to_start() -> None:
    session = TeachingSession()
    session.situation_ready(1, "a")
    session.press(START)
    session.episode_ended(1, "success")
    session.situation_ready(2, "b")
    session.press(RERECORD)
    assert session.press(START) == []
    assert kinds(session.refused(REPEAT_SITUATION, "situation b is still running")) == [BEGIN]
    assert session.current is not None and session.current.episode == 2
    assert "refused" in session.status().notice and "refused" in session.status().lines()[-1]
    assert SessionStatus.from_values(session.status().values()).notice == session.status().notice
    # end pressed as the goal was reached: the sim's refusal of /sim/end is no news
    session.press(END)
    session.episode_ended(2, "success")
    session.situation_ready(3, "c")
    assert session.refused(END_EPISODE, "no situation is running") == [] and session.status().notice == ""


def test_last_numbers_demonstrations_as_the_headline_does_not_attempts() -> None:
    session = TeachingSession()
    for episode in (1, 2, 3):  # two discarded attempts, then a kept one: demonstration 1 each time
        session.situation_ready(episode, "a")
        session.press(START)
        if episode < 3:
            session.press(DISCARD)
        session.episode_ended(episode, "success")
    assert session.status().number == 2 and session.status().last == "1 success, kept"


def test_a_correction_run_nobody_took_over_cut_short_is_not_kept() -> None:
    session = TeachingSession(corrections=True)
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.joy_lost("no /joy for 0.5 s", taken_over=False)) == [DROP, END_EPISODE]
    assert (session.status().untouched, session.status().interrupted) == (1, 0)
    session.episode_ended(1, "timeout")
    session.situation_ready(2, "b")
    session.press(START)
    assert kinds(session.shutdown(taken_over=False)) == [DROP]
    session = TeachingSession(corrections=True)
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.joy_lost("no /joy for 0.5 s", taken_over=True)) == [INTERRUPT_BAG, END_EPISODE]


def test_discard_after_finishing_reopens_the_session() -> None:
    session = TeachingSession(target=1)
    session.situation_ready(1, "a")
    session.press(START)
    session.episode_ended(1, "success")
    assert session.phase == FINISHED
    assert kinds(session.press(DISCARD)) == [DISCARD_BAG, NEXT_SITUATION]
    assert session.phase == WAITING


def test_a_silent_gamepad_interrupts_the_open_demonstration_at_once() -> None:
    session = TeachingSession()
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.joy_lost()) == [INTERRUPT_BAG, END_EPISODE]
    assert not session.may_drive and session.status().interrupted == 1
    # the sim's end of that episode only sets up the next situation
    assert kinds(session.episode_ended(1, "timeout")) == [NEXT_SITUATION]
    assert session.joy_lost() == []  # nothing open


def test_shutdown_interrupts_the_open_demonstration_and_drops_a_held_situation() -> None:
    session = TeachingSession()
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.shutdown()) == [INTERRUPT_BAG]
    other = TeachingSession()
    other.situation_ready(5, "x")
    assert other.shutdown() == [Action(DROP, 5, "the session was stopped")]


def test_status_round_trips_through_key_values_and_rejects_bad_ones() -> None:
    status = SessionStatus(RECORDING, 3, 10, 2, 1, 0, "exp1-train-s1000-0002", "2 success, kept")
    assert SessionStatus.from_values(status.values()) == status
    with pytest.raises(ValueError, match="without 'kept'"):
        SessionStatus.from_values({k: v for k, v in status.values().items() if k != "kept"})
    with pytest.raises(ValueError, match="phase must be"):
        SessionStatus.from_values({**status.values(), "phase": "dancing"})


def test_button_edges_count_a_press_once_and_per_source() -> None:
    edges = ButtonEdges(SessionButtons(start_button=2, end_button=3, discard_button=4, rerecord_button=5))
    assert edges.presses("pad", [0, 0, 1]) == [START]
    assert edges.presses("pad", [0, 0, 1]) == []  # still held
    # a second publisher at rest does not make the first one's held button flap
    assert edges.presses("window", [0, 0, 0]) == []
    assert edges.presses("pad", [0, 0, 1]) == []
    assert edges.presses("pad", [0, 0, 0, 1, 1]) == [END, DISCARD]
    assert edges.presses("pad", [1]) == []  # a short Joy: missing buttons are released


def test_session_buttons_must_be_distinct_indices() -> None:
    with pytest.raises(ValueError, match="must differ"):
        SessionButtons(start_button=1, end_button=1)
    with pytest.raises(ValueError, match=">= 0"):
        SessionButtons(start_button=-1)
    with pytest.raises(ValueError, match="unknown session button"):
        TeachingSession().press("jump")


def test_corrections_keep_the_runs_taken_over_and_count_the_untouched_apart() -> None:
    session = TeachingSession(target=2, corrections=True)
    session.situation_ready(1, "a")
    assert not session.may_drive  # the network does not drive before the person starts
    assert kinds(session.press(START)) == [BEGIN]
    assert session.may_drive
    # nobody took over: no correction, no bag, counted apart
    assert kinds(session.episode_ended(1, "success", taken_over=False)) == [DROP, NEXT_SITUATION]
    status = session.status()
    assert (status.kept, status.untouched, status.last) == (0, 1, "1 success, untouched")
    assert status.corrections and "correction 1 of 2" in status.lines()[0]
    assert "untouched 1" in status.lines()[1]
    session.situation_ready(2, "b")
    session.press(START)
    assert kinds(session.episode_ended(2, "timeout", taken_over=True)) == [KEEP, NEXT_SITUATION]
    # the last correction thrown away with the same button as a demonstration
    assert kinds(session.press(DISCARD)) == [DISCARD_BAG]
    assert (session.status().kept, session.status().discarded) == (0, 1)
    # re-record during a run: its bag goes, the same situation again
    session.situation_ready(3, "c")
    session.press(START)
    assert kinds(session.press(RERECORD)) == [END_EPISODE]
    assert kinds(session.episode_ended(3, "timeout", taken_over=True)) == [DISCARD_BAG, REPEAT_SITUATION]
    back = SessionStatus.from_values(session.status().values())
    assert back == session.status()


def test_a_silent_gamepad_interrupts_a_correction_run_as_a_demonstration() -> None:
    session = TeachingSession(corrections=True)
    session.situation_ready(1, "a")
    session.press(START)
    assert kinds(session.joy_lost()) == [INTERRUPT_BAG, END_EPISODE]
    assert kinds(session.episode_ended(1, "timeout", taken_over=True)) == [NEXT_SITUATION]
    assert session.status().interrupted == 1 and session.status().kept == 0
