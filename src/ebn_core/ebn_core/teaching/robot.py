"""Demonstrations on a robot without a simulator: the teaching session's buttons make the episodes.

On a real robot nothing publishes /sim/episode, nothing holds a step until it is answered and the
sensors come at their own rates. The teach node (``episodes:=session``) then plays the
simulator's part itself, with the pieces of this module (pure: no rclpy, fed with receive times):

- :class:`SourceHistory` keeps each source's recent messages (raw CDR bytes) by receive time.
- :class:`RobotSteps` steps on a fixed grid of ticks (``period_ns``: the paper's 10 Hz unless the
  skill or the node says otherwise): at tick ``t`` each source's latest message received at or
  before ``t`` gives the percepts, as :func:`ebn_core.skills.steps.latest_steps` reads them from
  a bag; a source with no message yet, one older than its maximum age or a NaN percept make the
  tick *no step* (:class:`Missing`, naming the topic or percept).
- :class:`SourceWarnings` says each outage of a source once, naming it.
- :class:`RobotTakes` decides what each tick is for the demonstration the person runs with the
  session's buttons (:class:`~ebn_core.teaching.session.TeachingSession`): nothing while waiting;
  after start, step 0 is the first tick whose command moves the robot (idle time before the
  person drives is not recorded, as the simulator holds its first step); each later tick is a
  step answered with the stick's command; after end (or discard / re-record) the next tick is
  the end state (no command). A tick that is no step while a demonstration runs cuts it: the
  robot stops and the bag is set apart as interrupted (a demonstration with a hole in its steps
  would teach the wrong effects), the session waits for start again.
- :func:`robot_situation`, :func:`start_values`, :func:`end_values`: what /sim/episode would have
  said (the situation, the stamp of step 0, the steps, the outcome), for the bag. The start also
  names the tick period (:data:`~ebn_core.io.wire.STEP_PERIOD_KEY`), so the reader knows the
  grid: step k is at ``first + k * period``.

The person gives the outcome with the buttons: end keeps the demonstration as a ``success``
(what the person showed is what the skill should do), discard and re-record set it apart as now;
a failed attempt is discarded, not learned.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Final

from ebn_core.io.wire import ROBOT_EXPERIMENT, STEP_PERIOD_KEY, episode_end_values, episode_start_values
from ebn_core.worlds.demonstration import SUCCESS, Pose, Situation

ROBOT_SPLIT: Final = "session"
PAPER_RATE_HZ: Final = 10.0  # the protocol's control rate (STEP_PERIOD_S)
PERSON_OUTCOME: Final = SUCCESS  # what the end button says

# What a tick is (RobotTakes.tick)
NOTHING: Final = "nothing"  # no demonstration runs, or the robot has not moved yet: no step
HELD: Final = "held"  # a demonstration started but a source is missing: no step, the robot stands
BEGIN_STEP: Final = "begin_step"  # step 0: open the bag, answer with the command
STEP: Final = "step"  # a step: answer with the command
FINAL: Final = "final"  # the end state: write the end, close the bag, no command
CUT: Final = "cut"  # a source went missing mid-demonstration: stop the robot, interrupt the take

NO_MESSAGE_YET: Final = "no message yet"
CLOCK_JUMP_NS: Final = 5_000_000_000  # a timer this late is a clock that jumped, not a slow node


@dataclass(frozen=True)
class Missing:
    """Why a tick is no step: ``topic`` (a source topic or a percept's name) and the reason."""

    topic: str
    reason: str

    def line(self) -> str:
        """One line for the log."""
        return f"{self.topic}: {self.reason}"


class SourceHistory:
    """Each topic's messages of the last ``keep_ns`` (receive time, raw bytes), oldest first."""

    def __init__(self, topics: Iterable[str], keep_ns: int) -> None:
        self.keep_ns = keep_ns
        self._messages: dict[str, deque[tuple[int, bytes]]] = {topic: deque() for topic in topics}

    @property
    def topics(self) -> list[str]:
        """The topics kept."""
        return list(self._messages)

    def add(self, topic: str, time_ns: int, raw: bytes) -> None:
        """A message of ``topic`` received at ``time_ns`` (receive times only grow per topic)."""
        messages = self._messages.get(topic)
        if messages is None:
            return
        messages.append((time_ns, raw))
        # keep the newest message older than the horizon: it is the latest at a tick on it
        while len(messages) > 1 and messages[1][0] < time_ns - self.keep_ns:
            messages.popleft()

    def latest(self, topic: str, tick_ns: int) -> tuple[int, bytes] | None:
        """The last message of ``topic`` received at or before ``tick_ns`` (None: none yet)."""
        found = None
        for item in self._messages.get(topic, ()):
            if item[0] > tick_ns:
                break
            found = item
        return found

    def since_latest(self, tick_ns: int) -> list[tuple[str, int, bytes]]:
        """(topic, time, raw) from each topic's latest message at ``tick_ns`` on, in time order:
        what a bag opened at that tick must hold so that its step 0 reads as the node read it."""
        found = []
        for topic, messages in self._messages.items():
            latest = self.latest(topic, tick_ns)
            start = latest[0] if latest is not None else -math.inf
            found += [(topic, time, raw) for time, raw in messages if time >= start]
        return sorted(found, key=lambda item: item[1])


class RobotSteps:
    """A fixed grid of ticks and the percepts at each from the latest message of every source.

    Args:
        sources: The skill's source topics (every step needs each).
        period_ns: The tick period.
        max_age_s: Topic -> the age (s) after which its latest message counts as missing (the
            smaller of the skill's maximum age and the node's timeout).
        percepts: Raw bytes per source topic -> the percept row (the skill's extractors).
        names: The percepts' names, in row order (a NaN names its percept).
        recorded: Further topics kept in the history for the bag (/odom as ground truth).
        percept_topics: Percept name -> its source topic (a NaN names the topic too).
    """

    def __init__(
        self,
        sources: Sequence[str],
        period_ns: int,
        max_age_s: Mapping[str, float],
        percepts: Callable[[Mapping[str, bytes]], Sequence[float]],
        names: Sequence[str],
        recorded: Iterable[str] = (),
        percept_topics: Mapping[str, str] | None = None,
    ) -> None:
        if period_ns <= 0:
            raise ValueError(f"the tick period must be > 0 ns, not {period_ns}")
        self.sources = list(sources)
        self.period_ns = period_ns
        self.max_age_ns = {topic: max_age_s[topic] * 1e9 for topic in self.sources}
        self.percepts = percepts
        self.names = list(names)
        self.percept_topics = dict(percept_topics or {})
        finite = [age for age in self.max_age_ns.values() if math.isfinite(age)]
        keep = int(max(finite, default=1e9)) + 2 * period_ns
        self.history = SourceHistory([*self.sources, *(t for t in recorded if t not in self.sources)], keep)
        self.next_tick: int | None = None
        self.jumped_ns = 0

    def due(self, now_ns: int) -> list[int]:
        """The ticks that have come by ``now_ns`` and were not handed out yet (the first call
        starts the grid at ``now_ns``); a late timer gets every tick it missed, in order.

        A clock that jumps (back, or ahead by more than :data:`CLOCK_JUMP_NS`: an NTP step on a
        robot) starts the grid afresh at ``now_ns``; :attr:`jumped_ns` says by how much (0: no
        jump), so a demonstration running across it is cut, not stretched.
        """
        self.jumped_ns = 0
        if self.next_tick is not None and (
            now_ns < self.next_tick - self.period_ns or now_ns > self.next_tick + CLOCK_JUMP_NS
        ):
            self.jumped_ns = now_ns - self.next_tick
            self.next_tick = None
        if self.next_tick is None:
            self.next_tick = now_ns
        ticks = []
        while self.next_tick <= now_ns:
            ticks.append(self.next_tick)
            self.next_tick += self.period_ns
        return ticks

    def at(self, tick_ns: int) -> list[float] | Missing:
        """The percept row at ``tick_ns``, or why there is none."""
        raw: dict[str, bytes] = {}
        for topic in self.sources:
            latest = self.history.latest(topic, tick_ns)
            if latest is None:
                return Missing(topic, NO_MESSAGE_YET)
            age = tick_ns - latest[0]
            if age > self.max_age_ns[topic]:
                return Missing(
                    topic, f"no message for {age / 1e9:.2f} s (max age {self.max_age_ns[topic] / 1e9:g} s)"
                )
            raw[topic] = latest[1]
        row = list(self.percepts(raw))
        for name, value in zip(self.names, row, strict=True):
            if value != value:
                source = self.percept_topics.get(name)
                if source is None:
                    return Missing(f"percept {name}", "NaN (from its inputs)")
                return Missing(source, f"NaN in percept {name}")
        return row


class SourceWarnings:
    """What to tell the person about missing sources: one warning per outage naming the topic,
    one line when it is back; a source not heard yet only once ``grace_ns`` have passed since
    the first tick (discovery takes a moment)."""

    def __init__(self, grace_ns: int) -> None:
        self.grace_ns = grace_ns
        self._first_tick: int | None = None
        self._said: set[str] = set()

    def update(self, percepts: list[float] | Missing, tick_ns: int) -> tuple[list[str], list[str]]:
        """(warnings, notes) for this tick's outcome."""
        if self._first_tick is None:
            self._first_tick = tick_ns
        if not isinstance(percepts, Missing):
            back, self._said = sorted(self._said), set()
            return [], [f"{topic}: back" for topic in back]
        if percepts.topic in self._said:
            return [], []
        if percepts.reason == NO_MESSAGE_YET and tick_ns - self._first_tick < self.grace_ns:
            return [], []
        self._said.add(percepts.topic)
        return [f"{percepts.line()}: no step (the robot is not driven)"], []


@dataclass
class _Running:
    episode: int
    first: int | None = None  # the stamp of step 0 (None: the robot has not moved yet)
    steps: int = 0
    ending: bool = False


class RobotTakes:
    """What each tick is for the demonstration the session runs (see the module)."""

    def __init__(self) -> None:
        self._running: _Running | None = None

    @property
    def episode(self) -> int | None:
        """The episode of the running demonstration (None: none)."""
        return self._running.episode if self._running is not None else None

    @property
    def first(self) -> int | None:
        """The stamp of the running demonstration's step 0 (None: not begun)."""
        return self._running.first if self._running is not None else None

    @property
    def steps(self) -> int:
        """The steps answered in the running demonstration."""
        return self._running.steps if self._running is not None else 0

    @property
    def begun(self) -> bool:
        """True once the running demonstration has its step 0."""
        return self._running is not None and self._running.first is not None

    def begin(self, episode: int) -> None:
        """The person pressed start (the session's BEGIN)."""
        self._running = _Running(episode)

    def end(self, episode: int) -> bool:
        """The session asks to end ``episode`` (end, discard, re-record): its next tick is the end
        state. False when it has no step to end (not begun, or not this demonstration)."""
        running = self._running
        if running is None or running.episode != episode or running.first is None:
            return False
        running.ending = True
        return True

    def forget(self) -> None:
        """The demonstration is over (ended, interrupted, stopped)."""
        self._running = None

    def tick(self, percepts: list[float] | Missing, moves: bool) -> str:
        """What this tick is: :data:`NOTHING`, :data:`HELD`, :data:`BEGIN_STEP`, :data:`STEP`,
        :data:`FINAL` or :data:`CUT`; ``moves``: the stick's command moves the robot."""
        running = self._running
        if running is None:
            return NOTHING
        if running.first is None:
            if isinstance(percepts, Missing):
                return HELD
            return BEGIN_STEP if moves else NOTHING
        if isinstance(percepts, Missing):
            return CUT
        return FINAL if running.ending else STEP

    def stepped(self, tick_ns: int, kind: str) -> None:
        """The node carried out ``kind`` at ``tick_ns``."""
        running = self._running
        if running is None:
            return
        if kind == BEGIN_STEP:
            running.first, running.steps = tick_ns, 1
        elif kind == STEP:
            running.steps += 1


def robot_situation(skill: str, episode: int) -> Situation:
    """The situation of take ``episode`` on a robot: only its name and skill are known (the
    robot, the world and the goal are where the person left them; no step limit)."""
    return Situation(
        experiment=ROBOT_EXPERIMENT,
        split=ROBOT_SPLIT,
        index=episode,
        seed=0,
        robot=Pose(0.0, 0.0, 0.0),
        ball=(0.0, 0.0),
        obstacles=(),
        skill=skill,
        step_limit=0,
    )


def start_values(
    situation: Situation, first_ns: int, period_ns: int, resources: int
) -> list[tuple[str, str]]:
    """The /sim/episode start a simulator would have sent, plus the tick period."""
    return [
        *episode_start_values(situation, resources=resources, first_stamp=first_ns),
        (STEP_PERIOD_KEY, str(period_ns)),
    ]


def end_values(
    situation: Situation, steps: int, resources: int, outcome: str = PERSON_OUTCOME
) -> list[tuple[str, str]]:
    """The /sim/episode end a simulator would have sent: the steps and the person's outcome."""
    return episode_end_values(situation, outcome, steps, resources=resources)
