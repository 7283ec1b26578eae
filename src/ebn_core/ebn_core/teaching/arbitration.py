"""Which command source drives the robot: twist_mux's arbitration, and one gamepad among several.

:class:`TwistMux` follows twist_mux (ros-teleop/twist_mux): every input has a name, a topic, a
timeout and a priority; an input is active while its last command is younger than its timeout;
the active input of the highest priority wins, unless a lock of at least that priority is engaged
(a lock is engaged while its last message is ``True`` and younger than its timeout; a lock whose
timeout is 0 never times out). The defaults are twist_mux's example configuration: ``navigation``
on ``nav_vel`` (priority 10) below ``joystick`` on ``joy_vel`` (priority 100), both with a 0.5 s
timeout, and the output ``cmd_vel_out`` of twist_mux remapped to ``/cmd_vel``. Time is a plain
number of nanoseconds (the stamp of a step in lockstep, the clock in real time), so the
arbitration is the same in one process and over ROS.

:class:`JoySources` keeps one gamepad in charge when two /joy publishers run at once (a gamepad
driver and the teleop window, say): the source that pressed the deadman first holds it until it
releases it or falls silent; the others' messages meanwhile move nothing and press no button.
While nobody holds the deadman every source is heard (a button press of either counts), so button
edges must be taken per source (:class:`~ebn_core.teaching.session.SessionButtons` does).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Final

from ebn_core.teaching.episodes import STEP_PERIOD_NS, EpisodeSpan
from ebn_core.worlds.actions import IDLE, Command

NAVIGATION: Final = "navigation"
JOYSTICK: Final = "joystick"
NAVIGATION_TOPIC: Final = "/nav_vel"  # twist_mux's example topic of a planner (here: the executor)
JOYSTICK_TOPIC: Final = "/joy_vel"  # twist_mux's example topic of the joystick
MUX_OUTPUT_TOPIC: Final = "/cmd_vel"  # twist_mux's cmd_vel_out, remapped to what the robot reads
NANOSECONDS: Final = 1_000_000_000


@dataclass(frozen=True)
class MuxInput:
    """One command source of the mux (twist_mux's ``topics`` entry)."""

    name: str
    topic: str
    timeout_s: float
    priority: int

    def __post_init__(self) -> None:
        if not self.timeout_s > 0.0:
            raise ValueError(f"mux input {self.name}: timeout must be > 0, not {self.timeout_s}")
        if not 0 <= self.priority <= 255:
            raise ValueError(f"mux input {self.name}: priority must be in 0..255, not {self.priority}")


@dataclass(frozen=True)
class MuxLock:
    """A lock of the mux (twist_mux's ``locks`` entry): while engaged, inputs below it are ignored."""

    name: str
    topic: str
    timeout_s: float
    priority: int


DEFAULT_INPUTS: Final = (
    MuxInput(NAVIGATION, NAVIGATION_TOPIC, 0.5, 10),
    MuxInput(JOYSTICK, JOYSTICK_TOPIC, 0.5, 100),
)


class TwistMux:
    """twist_mux's choice among command sources, as a pure object fed with (time, command) pairs.

    Args:
        inputs: The command sources; names must be unique.
        locks: The locks (none by default).
    """

    def __init__(self, inputs: Sequence[MuxInput] = DEFAULT_INPUTS, locks: Sequence[MuxLock] = ()) -> None:
        names = [entry.name for entry in inputs] + [entry.name for entry in locks]
        if len(set(names)) != len(names):
            raise ValueError(f"mux inputs and locks need unique names, not {names}")
        self.inputs = {entry.name: entry for entry in inputs}
        self.locks = {entry.name: entry for entry in locks}
        self._last: dict[str, tuple[int, Command]] = {}
        self._locked: dict[str, tuple[int, bool]] = {}

    def offer(self, name: str, command: Command, now_ns: int) -> None:
        """A command arrived on input ``name`` at ``now_ns``."""
        if name not in self.inputs:
            raise KeyError(f"no mux input {name!r}; inputs: {', '.join(self.inputs)}")
        self._last[name] = (now_ns, command)

    def lock(self, name: str, engaged: bool, now_ns: int) -> None:
        """A message on lock ``name`` at ``now_ns``."""
        if name not in self.locks:
            raise KeyError(f"no mux lock {name!r}; locks: {', '.join(self.locks) or 'none'}")
        self._locked[name] = (now_ns, engaged)

    def clear(self, name: str) -> None:
        """Forget input ``name``'s last command (the source is known to be gone)."""
        self._last.pop(name, None)

    def active(self, name: str, now_ns: int) -> bool:
        """True while input ``name``'s last command is younger than its timeout."""
        last = self._last.get(name)
        return last is not None and now_ns - last[0] < self.inputs[name].timeout_s * NANOSECONDS

    def lock_priority(self, now_ns: int) -> int:
        """The highest priority among engaged locks (-1 when none is)."""
        engaged = [
            self.locks[name].priority
            for name, (stamp, on) in self._locked.items()
            if on
            and (self.locks[name].timeout_s == 0 or now_ns - stamp < self.locks[name].timeout_s * NANOSECONDS)
        ]
        return max(engaged, default=-1)

    def select(self, now_ns: int) -> tuple[str, Command] | None:
        """(winning input, its last command) at ``now_ns``, or None when no input may drive."""
        floor = self.lock_priority(now_ns)
        best: tuple[int, str] | None = None
        for name, entry in self.inputs.items():
            if (
                entry.priority > floor
                and self.active(name, now_ns)
                and (best is None or entry.priority > best[0])
            ):
                best = (entry.priority, name)
        if best is None:
            return None
        return best[1], self._last[best[1]][1]


class JoySources:
    """One gamepad in charge among several /joy publishers.

    Args:
        enable_button: The deadman's button index.
        timeout_s: A source silent this long is forgotten (a gamepad unplugged).
    """

    def __init__(self, enable_button: int, timeout_s: float = 0.5) -> None:
        self.enable_button = enable_button
        self.timeout_ns = int(timeout_s * NANOSECONDS)
        self._seen: dict[Hashable, int] = {}
        self._gone: list[Hashable] = []
        self.holder: Hashable | None = None

    def expire(self, now_ns: int) -> list[Hashable]:
        """Forget every source silent for the timeout (a holder among them lets go); returns the
        sources forgotten since the last call (here or while accepting a message)."""
        self._prune(now_ns)
        gone, self._gone = self._gone, []
        return gone

    def _prune(self, now_ns: int) -> None:
        for other, stamp in list(self._seen.items()):
            if now_ns - stamp > self.timeout_ns:
                del self._seen[other]
                self._gone.append(other)
                del self._gone[:-16]  # nobody asked: keep the newest few
                if other == self.holder:
                    self.holder = None

    def accept(self, source: Hashable, buttons: Sequence[int], now_ns: int) -> bool:
        """Whether this message of ``source`` is the one to act on (False: ignore it)."""
        self._seen[source] = now_ns
        self._prune(now_ns)
        pressed = len(buttons) > self.enable_button and bool(buttons[self.enable_button])
        if self.holder is None:
            if pressed:
                self.holder = source
            return True  # nobody holds the deadman: every source may press a session button
        if source != self.holder:
            return False
        if not pressed:
            self.holder = None  # released: the next one to press the deadman takes over
        return True

    @property
    def sources(self) -> int:
        """How many sources published within the timeout."""
        return len(self._seen)


class CorrectionGate:
    """HG-DAgger's gate per step: the person's held deadman over the network, as twist_mux decides.

    The executor's answer to each step (its /cmd_vel, remapped to /nav_vel) is the navigation
    input, the stick the joystick input, both offered at the step's stamp (its sim time), so after
    the deadman's release teleop_twist_joy's zero command holds for the joystick's timeout before
    the network drives again. The stamps the person drove are kept to mark the correction bag.
    """

    def __init__(self, mux: TwistMux | None = None) -> None:
        self.mux = mux if mux is not None else TwistMux()
        self._navigation: dict[int, Command] = {}  # the executor's answer per step stamp
        self._corrected: set[int] = set()  # stamps of the steps the person drove
        self._was_holding = False

    def navigation(self, stamp: int, command: Command) -> None:
        """The executor's answer to the step at ``stamp``."""
        self._navigation[stamp] = command
        for old in sorted(self._navigation)[:-20]:
            del self._navigation[old]

    def choose(self, stamp: int, holding: bool, stick: Command) -> Command | None:
        """The step's command: the held deadman's, its zero after the release, else the
        executor's; None while the executor's answer has not come and the stick does not drive."""
        if holding:
            self.mux.offer(JOYSTICK, stick, stamp)
            self._corrected.add(stamp)
        elif self._was_holding:
            self.mux.offer(JOYSTICK, IDLE, stamp)  # teleop_twist_joy's one zero command on release
        self._was_holding = holding
        if stamp in self._navigation:
            self.mux.offer(NAVIGATION, self._navigation[stamp], stamp)
        elif not self.mux.active(JOYSTICK, stamp):
            return None
        chosen = self.mux.select(stamp)
        return IDLE if chosen is None else chosen[1]

    def touched(self, span: EpisodeSpan | None) -> bool:
        """Whether the person drove a step of the episode ``span`` so far (nothing is forgotten)."""
        return span is not None and any(span.holds(stamp) for stamp in self._corrected)

    def corrected_steps(self, span: EpisodeSpan | None, length: int) -> set[int]:
        """At an episode's end: the steps (0-based, below ``length``) the person drove; forgets
        them and every earlier stamp."""
        mine = {stamp for stamp in self._corrected if span is not None and span.holds(stamp)}
        self._corrected = {stamp for stamp in self._corrected - mine if span is None or stamp > span.last}
        first = span.first if span is not None else 0
        # an answer to the end state (the sim sends it in real time) is no step of the episode
        return {step for step in ((stamp - first) // STEP_PERIOD_NS for stamp in mine) if step < length}
