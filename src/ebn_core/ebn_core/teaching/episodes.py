"""Which episode and step a stamp belongs to, told by /sim/episode alone: one rule for every node.

The executor starts an episode afresh from the first stamp an episode start names
(``first_stamp_ns``), assuming nothing about how the source lays out its time; the teach node, its
recorder and the scripted teacher do the same through :class:`EpisodeTimeline`:

- an episode start names its step 0's stamp ``first`` and its step limit; an end names its steps;
- a stamp ``s`` belongs to the announced episode with ``first <= s <= last``, where ``last`` is
  ``first + steps * period`` once the episode ended (its end state) and ``first + step_limit *
  period`` before (no episode runs longer); its step is ``(s - first) // period``;
- a stamp no announced episode claims is unknown (None): its episode's start has not arrived yet
  (DDS orders no topic with another), and whoever holds it waits for the next start.

Pure (no rclpy): fed with the numbers of /sim/episode messages, in any order of arrival.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from ebn_core.worlds.protocol import STEP_PERIOD_S

STEP_PERIOD_NS: Final = round(STEP_PERIOD_S * 1e9)
_KEPT: Final = 16  # episodes remembered (a node runs one at a time; a few late messages at most)


@dataclass
class EpisodeSpan:
    """One announced episode on the stamps' time line."""

    episode: int
    first: int  # the stamp of step 0
    step_limit: int
    steps: int | None = None  # set by its end

    @property
    def last(self) -> int:
        """The last stamp of the episode: its end state once ended, else the latest it may reach."""
        return self.first + (self.steps if self.steps is not None else self.step_limit) * STEP_PERIOD_NS

    @property
    def final(self) -> int | None:
        """The stamp of the end state (None before the end)."""
        return None if self.steps is None else self.first + self.steps * STEP_PERIOD_NS

    def holds(self, stamp: int) -> bool:
        """Whether ``stamp`` lies within the episode."""
        return self.first <= stamp <= self.last


class EpisodeTimeline:
    """The announced episodes, and where a stamp falls among them."""

    def __init__(self) -> None:
        self._spans: dict[int, EpisodeSpan] = {}

    def started(self, episode: int, first_stamp: int, step_limit: int) -> EpisodeSpan:
        """An episode start (the latched one again changes nothing)."""
        span = self._spans.get(episode)
        if span is None or span.first != first_stamp:
            span = self._spans[episode] = EpisodeSpan(episode, first_stamp, max(0, step_limit))
            for old in sorted(self._spans)[:-_KEPT]:
                del self._spans[old]
        return span

    def ended(self, episode: int, steps: int) -> EpisodeSpan | None:
        """An episode end (None if its start was never heard)."""
        span = self._spans.get(episode)
        if span is not None:
            span.steps = max(0, steps)
        return span

    def span(self, episode: int) -> EpisodeSpan | None:
        """The announced episode, or None."""
        return self._spans.get(episode)

    def locate(self, stamp: int) -> tuple[int, int] | None:
        """(episode, step) of ``stamp``, or None while no announced episode holds it."""
        for span in sorted(self._spans.values(), key=lambda s: s.first, reverse=True):
            if span.holds(stamp):
                return span.episode, (stamp - span.first) // STEP_PERIOD_NS
        return None

    def episode_of(self, stamp: int) -> int | None:
        """The episode ``stamp`` belongs to, or None (not announced yet)."""
        found = self.locate(stamp)
        return None if found is None else found[0]

    def is_first_step(self, stamp: int) -> bool:
        """True for the stamp of an announced episode's step 0."""
        return any(span.first == stamp for span in self._spans.values())

    def before_any(self, stamp: int) -> bool:
        """True when ``stamp`` lies before the newest announced episode and in none (a late message)."""
        if not self._spans or self.locate(stamp) is not None:
            return False
        return stamp < max(span.first for span in self._spans.values())
