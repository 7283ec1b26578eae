"""One answer per step: the teach node's bookkeeping of percept sets and the commands answering them.

A step is complete once every step topic of its stamp is in (the node's pairing says so); it then
waits, in order, until the node's rule gives its command (:meth:`StepAnswers.answer`'s
``decide``: a /joy as new as the percepts in lockstep, the person's start in a session, the
executor's answer in corrections). Each step is answered exactly once; a step the sim sends again
(its repeat topic: the last of a step's messages) gets the same answer again, and an unanswered
step of an episode that is over (its end state) never blocks the next episode's.

Pure (no rclpy): the answers are whatever the node publishes (``Message``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final, Generic, TypeVar

from ebn_core.teaching.episodes import EpisodeTimeline
from ebn_core.worlds.actions import Command

Message = TypeVar("Message")

_KEPT_ANSWERS: Final = 10  # answers kept for repeats (a sim repeats only its latest step)


class StepAnswers(Generic[Message]):
    """Pending steps and the answers given.

    Args:
        timeline: Where the episodes lie on the stamps.
        repeat_topic: The topic whose repeated message means the step was sent again.
        complete: Called with (topic, stamp) of each new message part; True once its step is
            complete.
    """

    def __init__(
        self, timeline: EpisodeTimeline, repeat_topic: str, complete: Callable[[str, int], bool]
    ) -> None:
        self.timeline = timeline
        self.repeat_topic = repeat_topic
        self._complete = complete
        self.pending: list[int] = []  # complete steps waiting for their command, oldest first
        self._answered: dict[int, Message] = {}
        self.last_answered = 0

    def part(self, topic: str, stamp: int) -> Message | None:
        """A message of a step topic: the answer to send again for a repeated step, else None."""
        if stamp in self._answered:
            return self._answered[stamp] if topic == self.repeat_topic else None
        if stamp in self.pending or not self._complete(topic, stamp):
            return None  # sent again while it waits, or not complete yet
        episode = self.timeline.episode_of(stamp)
        self.pending = [s for s in self.pending if self.timeline.episode_of(s) == episode]
        self.pending.append(stamp)
        return None

    def answer(
        self, decide: Callable[[int], Command | None], publish: Callable[[Command, int], Message]
    ) -> None:
        """Answer the pending steps in order while ``decide`` gives a command (None: wait)."""
        while self.pending:
            stamp = self.pending[0]
            command = decide(stamp)
            if command is None:
                return
            self.pending.pop(0)
            self._answered[stamp] = publish(command, stamp)
            self.last_answered = stamp
            if len(self._answered) > 2 * _KEPT_ANSWERS:
                for old in sorted(self._answered)[:-_KEPT_ANSWERS]:
                    del self._answered[old]
