"""Pairing the two percept messages of a step (/ball and /obstacles) by their stamp.

A source publishes one /ball and one /obstacles per step with the same ``header.stamp``; they travel
on two topics and may arrive in either order, a step may be sent again, and a half whose partner
never comes (a lost message, a source that stopped) must not pile up. :class:`PerceptPairing` holds
the halves by stamp and hands out a step once both are in; the executor, the teach node and
``ebn play`` use it. Pure Python: it never looks inside the items it holds.
"""

from __future__ import annotations

from typing import Final, Generic, TypeVar

from ebn_core.io.wire import BALL_TOPIC, OBSTACLES_TOPIC

Item = TypeVar("Item")

PERCEPT_TOPICS: Final = (BALL_TOPIC, OBSTACLES_TOPIC)
_DEFAULT_LIMIT: Final = 50


class PerceptPairing(Generic[Item]):
    """Halves of percept sets by stamp until both are in.

    Args:
        limit: Halves kept per topic before the oldest (never completed) ones are dropped.
    """

    def __init__(self, limit: int = _DEFAULT_LIMIT) -> None:
        self.limit = limit
        self._halves: dict[str, dict[int, Item]] = {topic: {} for topic in PERCEPT_TOPICS}

    def add(self, topic: str, stamp: int, item: Item) -> tuple[Item, Item] | None:
        """Keep ``item`` of ``topic`` (/ball or /obstacles) for ``stamp``; the (ball, obstacles)
        items once both halves of ``stamp`` are in (halves older than it are then forgotten)."""
        if topic not in self._halves:
            raise ValueError(f"{topic} is not a percept topic ({', '.join(PERCEPT_TOPICS)})")
        self._halves[topic][stamp] = item
        ball, obstacles = (self._halves[name] for name in PERCEPT_TOPICS)
        if stamp not in ball or stamp not in obstacles:
            if len(ball) > self.limit or len(obstacles) > self.limit:
                self.forget_before(stamp)
            return None
        pair = (ball.pop(stamp), obstacles.pop(stamp))
        self.forget_before(stamp)
        return pair

    def forget_before(self, stamp: int) -> None:
        """Drop every half older than ``stamp``."""
        for pending in self._halves.values():
            for old in [s for s in pending if s < stamp]:
                del pending[old]

    def waiting(self) -> int:
        """Halves held (both topics)."""
        return sum(len(pending) for pending in self._halves.values())
