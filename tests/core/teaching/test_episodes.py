"""Where a stamp falls among the announced episodes: /sim/episode's first stamp and steps alone."""

from __future__ import annotations

from ebn_core.teaching.episodes import STEP_PERIOD_NS, EpisodeTimeline


def test_a_stamp_belongs_to_the_episode_whose_announced_span_holds_it() -> None:
    timeline = EpisodeTimeline()
    assert timeline.locate(5_000_000_000) is None  # nothing announced yet
    timeline.started(0, 5_000_000_000, step_limit=150)
    assert timeline.locate(5_000_000_000) == (0, 0)
    assert timeline.locate(5_000_000_000 + 7 * STEP_PERIOD_NS) == (0, 7)
    assert timeline.is_first_step(5_000_000_000) and not timeline.is_first_step(5_000_000_001)
    assert timeline.episode_of(5_000_000_000 + 151 * STEP_PERIOD_NS) is None  # beyond its step limit
    timeline.ended(0, 20)
    end_state = 5_000_000_000 + 20 * STEP_PERIOD_NS
    assert timeline.locate(end_state) == (0, 20)
    assert timeline.episode_of(end_state + STEP_PERIOD_NS) is None  # the next start has not come
    # back to back: the next episode starts right after the end state, on the same clock
    timeline.started(1, end_state + STEP_PERIOD_NS, step_limit=150)
    assert timeline.locate(end_state + STEP_PERIOD_NS) == (1, 0)
    assert timeline.span(1) is not None and timeline.span(1).final is None  # type: ignore[union-attr]
    # a stamp before the newest episode that no episode holds is a late message
    assert timeline.before_any(4_000_000_000) and not timeline.before_any(end_state)


def test_the_latched_start_again_changes_nothing_and_old_episodes_are_forgotten() -> None:
    timeline = EpisodeTimeline()
    timeline.started(3, 1_000, step_limit=10)
    timeline.ended(3, 4)
    timeline.started(3, 1_000, step_limit=10)  # latched, heard again
    assert timeline.span(3) is not None and timeline.span(3).steps == 4  # type: ignore[union-attr]
    for episode in range(4, 40):
        timeline.started(episode, 1_000 + episode * 10**12, step_limit=10)
    assert timeline.span(3) is None and timeline.span(39) is not None
