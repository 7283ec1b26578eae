"""A teaching session as a person drives it: start when ready, end, discard the last, re-record.

The bar is LeRobot's ``lerobot-record`` (keys to end an episode early, re-record it, stop), made
for a gamepad: four buttons (teleop_twist_joy's naming: ``start_button``, ``end_button``,
``discard_button``, ``rerecord_button``) or the teleop window's keys. The state machine is pure;
the teach node feeds it button presses and the sim's episode events and carries out the
:class:`Action` s it returns (ROS service calls, moving bags).

- ``waiting``: the sim shows a situation and holds it (nothing moves, no clock runs, nothing is
  recorded as a step); start begins the demonstration.
- ``recording``: the person's commands reach the robot; the demonstration ends when the sim's
  episode ends (goal, collision, step limit) or when the person presses end. It is kept, unless
  discard or re-record was pressed during it, or the gamepad fell silent (``interrupted``).
- after a demonstration: the next situation is set up, or with re-record the same one again;
  discard while waiting throws the last kept demonstration away (kept apart, never deleted).
- ``finished``: the target count of kept demonstrations is reached; discard or re-record reopen
  the session.

Demonstrations that are discarded or interrupted never reach the learner: the node moves their
bags into subfolders that ``ebn learn`` does not read (:data:`DISCARDED_FOLDER`,
:data:`INTERRUPTED_FOLDER`).

With ``corrections`` (the network drives, the person takes over with the deadman) a take is one
run of the network on a situation, started and ended with the same buttons: it is kept when the
person took over (a correction), ``untouched`` when nobody did (no bag: nothing to learn), and
discard, re-record and a silent gamepad work as for demonstrations.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final

from ebn_core.io import bag_folders

WAITING: Final = "waiting"
RECORDING: Final = "recording"
FINISHED: Final = "finished"
PHASES: Final = (WAITING, RECORDING, FINISHED)

START: Final = "start"
END: Final = "end"
DISCARD: Final = "discard"
RERECORD: Final = "rerecord"
BUTTONS: Final = (START, END, DISCARD, RERECORD)
BUTTON_NAMES: Final = {START: "start", END: "end", DISCARD: "discard", RERECORD: "re-record"}

KEPT: Final = "kept"
DISCARDED: Final = "discarded"
INTERRUPTED: Final = "interrupted"
UNTOUCHED: Final = "untouched"  # corrections: the network ran and nobody took over

# Where the node puts bags that must not reach the learner (under bags/<skill>/): the bag
# folders' names (io.bag_folders, which never reads them), re-exported for the node.
DISCARDED_FOLDER: Final = bag_folders.DISCARDED_FOLDER
INTERRUPTED_FOLDER: Final = bag_folders.INTERRUPTED_FOLDER
SET_APART_FOLDERS: Final = bag_folders.SET_APART_FOLDERS

# Actions the node carries out.
BEGIN: Final = "begin"  # let the person's commands through: the held situation starts
END_EPISODE: Final = "end_episode"  # ask the sim to end the running episode now
NEXT_SITUATION: Final = "next_situation"  # ask the sim for the next situation
REPEAT_SITUATION: Final = "repeat_situation"  # ask the sim for the same situation again
KEEP: Final = "keep"  # the episode's bag is a demonstration
DISCARD_BAG: Final = "discard_bag"  # move the episode's bag to discarded/
INTERRUPT_BAG: Final = "interrupt_bag"  # close the episode's bag now and move it to interrupted/
DROP: Final = "drop"  # the held situation was never started: its bag holds no demonstration


@dataclass(frozen=True)
class SessionButtons:
    """The session's gamepad buttons (defaults: an Xbox pad under joy_node: Start, Back, B, Y)."""

    start_button: int = 7
    end_button: int = 6
    discard_button: int = 1
    rerecord_button: int = 3

    def __post_init__(self) -> None:
        indices = self.indices()
        if any(index < 0 for index in indices.values()):
            raise ValueError(f"session buttons must be indices >= 0, not {indices}")
        if len(set(indices.values())) != len(indices):
            raise ValueError(f"session buttons must differ: {indices}")

    def indices(self) -> dict[str, int]:
        """Button name -> Joy button index."""
        return {
            START: self.start_button,
            END: self.end_button,
            DISCARD: self.discard_button,
            RERECORD: self.rerecord_button,
        }


class ButtonEdges:
    """The session buttons newly pressed in a Joy message, per source (two gamepads never flap)."""

    def __init__(self, buttons: SessionButtons) -> None:
        self.buttons = buttons
        self._held: dict[Hashable, set[str]] = {}

    def presses(self, source: Hashable, buttons: Sequence[int]) -> list[str]:
        """Names of the buttons that went from released to held since this source's last message."""
        held = {
            name for name, index in self.buttons.indices().items() if index < len(buttons) and buttons[index]
        }
        before = self._held.get(source, set())
        self._held[source] = held
        return [name for name in BUTTONS if name in held and name not in before]

    def forget(self, source: Hashable) -> None:
        """A source went away: its held buttons count as released."""
        self._held.pop(source, None)


@dataclass(frozen=True)
class Action:
    """One thing the node must do: ``kind`` (see the constants above), for ``episode``, with ``reason``."""

    kind: str
    episode: int | None = None
    reason: str = ""


@dataclass
class Take:
    """One attempt at a demonstration: the sim's episode, its situation, how it ended, its fate."""

    number: int  # the attempt's number (every take counts)
    episode: int
    situation: str
    outcome: str | None = None
    fate: str | None = None
    demonstration: int = 0  # the demonstration (correction) it was recorded as: the headline's number
    ended_by: str = ""  # the button that ended it (end, discard, rerecord), "" when the sim did

    def says(self) -> str:
        """How it ended and what became of it, for a person ("3 success, kept")."""
        how = f"{BUTTON_NAMES[self.ended_by]} pressed" if self.ended_by else self.outcome or "unfinished"
        return f"{self.demonstration} {how}, {self.fate}"


@dataclass(frozen=True)
class SessionStatus:
    """What the teleop window shows (and ``/teach/session`` carries as key/values)."""

    phase: str
    number: int  # the demonstration being recorded, or the next one
    target: int  # 0: open-ended
    kept: int
    discarded: int
    interrupted: int
    situation: str = ""
    last: str = ""  # e.g. "3 success, kept"
    corrections: bool = False  # the network drives; a kept take is a correction
    untouched: int = 0  # corrections: runs nobody took over
    notice: str = ""  # something the person must know (the sim refused a request)

    def values(self) -> dict[str, str]:
        """As key/value strings (diagnostic_msgs/KeyValue)."""
        return {
            "mode": "corrections" if self.corrections else "demonstrations",
            "untouched": str(self.untouched),
            "phase": self.phase,
            "number": str(self.number),
            "target": str(self.target),
            "kept": str(self.kept),
            "discarded": str(self.discarded),
            "interrupted": str(self.interrupted),
            "situation": self.situation,
            "last": self.last,
            "notice": self.notice,
        }

    @classmethod
    def from_values(cls, values: Mapping[str, str]) -> SessionStatus:
        """Inverse of :meth:`values`; raises ValueError naming a missing or bad key."""
        try:
            phase = values["phase"]
            counts = [int(values[key]) for key in ("number", "target", "kept", "discarded", "interrupted")]
        except KeyError as error:
            raise ValueError(f"session status without {error.args[0]!r}") from None
        except ValueError as error:
            raise ValueError(f"session status: {error}") from None
        if phase not in PHASES:
            raise ValueError(f"session status: phase must be one of {', '.join(PHASES)}, not {phase!r}")
        number, target, kept, discarded, interrupted = counts
        untouched = values.get("untouched", "0")
        return cls(
            phase,
            number,
            target,
            kept,
            discarded,
            interrupted,
            situation=values.get("situation", ""),
            last=values.get("last", ""),
            corrections=values.get("mode") == "corrections",
            untouched=int(untouched) if untouched.isdigit() else 0,
            notice=values.get("notice", ""),
        )

    def lines(self) -> list[str]:
        """Two lines for a person: what is happening and what to press; the counts and the last."""
        of = f" of {self.target}" if self.target else ""
        what = "correction" if self.corrections else "demonstration"
        if self.phase == WAITING:
            run = " (the network drives, hold the deadman to take over)" if self.corrections else ""
            head = f"WAITING - {what} {self.number}{of}{run}: press start when ready"
        elif self.phase == RECORDING:
            head = f"RECORDING {what} {self.number}{of} - end / discard / re-record"
        else:
            head = f"FINISHED - {self.kept} {what}s kept: stop with Ctrl-C (discard reopens)"
        counts = f"kept {self.kept}  discarded {self.discarded}  interrupted {self.interrupted}"
        if self.corrections:
            counts += f"  untouched {self.untouched}"
        lines = [head, counts + (f"   last: {self.last}" if self.last else "")]
        return lines + ([self.notice] if self.notice else [])


@dataclass
class TeachingSession:
    """The session's state machine.

    Args:
        target: How many demonstrations (corrections) to keep (0: as many as the person records).
        corrections: The network drives each take and the person corrects it (see the module).
    """

    target: int = 0
    corrections: bool = False
    phase: str = WAITING
    takes: list[Take] = field(default_factory=list)
    current: Take | None = None
    held: tuple[int, str] | None = None  # (episode, situation) the sim shows and holds
    _fate: str | None = None  # what becomes of the current take when its episode ends
    _repeat: bool = False  # set up the same situation again after the current take
    _start_pending: bool = False
    _ended_early: set[int] = field(default_factory=set)
    _replacing: int | None = None  # the held episode the sim sets aside to re-record the last one
    notice: str = ""

    def __post_init__(self) -> None:
        if self.target < 0:
            raise ValueError(f"target must be >= 0, not {self.target}")

    # -- counts ---------------------------------------------------------------------------------

    def _count(self, fate: str) -> int:
        return sum(1 for take in self.takes if take.fate == fate)

    @property
    def kept(self) -> int:
        """Demonstrations kept (what the learner will read)."""
        return self._count(KEPT)

    @property
    def may_drive(self) -> bool:
        """True while the person's commands may reach the robot (recording)."""
        return self.phase == RECORDING

    def status(self) -> SessionStatus:
        """The current status for the window."""
        last = ""
        done = [take for take in self.takes if take.fate is not None]
        if done:
            last = done[-1].says()
        situation = self.current.situation if self.current else (self.held[1] if self.held else "")
        return SessionStatus(
            self.phase,
            self.kept + 1 if self.phase != FINISHED else self.kept,
            self.target,
            self.kept,
            self._count(DISCARDED),
            self._count(INTERRUPTED),
            situation,
            last,
            corrections=self.corrections,
            untouched=self._count(UNTOUCHED),
            notice=self.notice,
        )

    # -- events ---------------------------------------------------------------------------------

    def situation_ready(self, episode: int, situation: str) -> list[Action]:
        """The sim set up a situation (its episode start) and holds it until the person starts."""
        if self.phase == RECORDING or (self.held is not None and self.held[0] == episode):
            return []
        actions = [Action(DROP, self.held[0], "another situation was set up")] if self.held else []
        self.held, self._replacing, self.notice = (episode, situation), None, ""
        if self._start_pending and self.phase == WAITING:
            self._start_pending = False
            actions += self._begin()
        return actions

    def press(self, button: str) -> list[Action]:
        """A session button was pressed."""
        if button not in BUTTONS:
            raise ValueError(f"unknown session button {button!r}; expected one of {', '.join(BUTTONS)}")
        if button == START:
            if self.phase != WAITING:
                return []
            if self.held is None or self._replacing is not None:
                self._start_pending = True  # begins as soon as the situation is set up
                return []
            return self._begin()
        pressed = f"{BUTTON_NAMES[button]} pressed"
        if button == END:
            if self.current is None:
                return []
            self.current.ended_by = END
            return [Action(END_EPISODE, self.current.episode, pressed)]
        # discard / re-record
        if self.current is not None:
            self._fate, self._repeat = DISCARDED, button == RERECORD
            self.current.ended_by = button
            return [Action(END_EPISODE, self.current.episode, pressed)]
        last = next((take for take in reversed(self.takes) if take.fate == KEPT), None)
        if last is None:
            return []
        last.fate = DISCARDED
        actions = [Action(DISCARD_BAG, last.episode, pressed)]
        if button == RERECORD:
            if self.held is not None:
                # the sim sets the held situation aside (an end with no step) and sets up the last
                # one; until it has, start waits for it
                self._replacing = self.held[0]
            actions.append(Action(REPEAT_SITUATION, last.episode))
        elif self.phase == FINISHED:
            actions.append(Action(NEXT_SITUATION))
        self.phase = WAITING
        return actions

    def episode_ended(self, episode: int, outcome: str, *, taken_over: bool = True) -> list[Action]:
        """The sim's episode ended (goal, collision, step limit, or ended on request).

        ``taken_over`` (corrections): whether the person drove any step of it; a take nobody
        corrected is ``untouched`` and its bag dropped.
        """
        if self.held is not None and self.held[0] == episode:
            self.held = None
            if self._replacing == episode:  # set aside for the re-recorded one, which comes next
                self._replacing = None
                return [Action(DROP, episode, "set aside: re-recording the last situation")]
            return [Action(DROP, episode, "ended before it was started"), *self._after()]
        if episode in self._ended_early:
            self._ended_early.discard(episode)
            return self._after()
        take = self.current
        if take is None or take.episode != episode:
            return []
        take.outcome = outcome
        take.fate = self._fate or KEPT
        self.current, self._fate = None, None
        if self.corrections and not taken_over:
            if take.fate == KEPT:
                take.fate = UNTOUCHED
            return [Action(DROP, episode, "nobody took over: not a correction"), *self._after()]
        kind = KEEP if take.fate == KEPT else DISCARD_BAG
        return [Action(kind, episode, outcome), *self._after()]

    def holds(self, episode: int) -> bool:
        """Whether ``episode`` is the situation held for the person's start (never started)."""
        return self.held is not None and self.held[0] == episode

    def refused(self, kind: str, answer: str) -> list[Action]:
        """The sim refused a request (``NEXT_SITUATION``, ``REPEAT_SITUATION``, ``END_EPISODE``)
        with ``answer``: the person is told, and a held situation stays the one to start."""
        if kind == END_EPISODE and self.current is None:
            return []  # the episode had ended by itself meanwhile (goal, collision): nothing to say
        name = {NEXT_SITUATION: "the next situation", REPEAT_SITUATION: "the situation again"}.get(
            kind, "the end of the episode"
        )
        self.notice = f"the sim refused {name}: {answer}"
        if kind == REPEAT_SITUATION and self._replacing is not None:
            self._replacing = None
            self.notice += "; start records the situation it shows"
            if self._start_pending and self.held is not None and self.phase == WAITING:
                self._start_pending = False
                return self._begin()
        return []

    def joy_lost(self, reason: str = "the gamepad fell silent", *, taken_over: bool = True) -> list[Action]:
        """No /joy within the timeout: the open demonstration is closed now and set apart."""
        return self.interrupted(reason, taken_over=taken_over)

    def interrupted(self, reason: str, *, taken_over: bool = True) -> list[Action]:
        """The open demonstration cannot go on (the gamepad fell silent, a sensor on a robot went
        missing, it was ended before anything moved): closed now and set apart as interrupted.

        ``taken_over`` (corrections): whether the person drove any step of the run so far; a run
        nobody corrected is ``untouched`` and its bag dropped (runs left alone are not kept).
        """
        take = self.current
        if take is None:
            return []
        self.current, self._fate, self._repeat = None, None, False
        self._ended_early.add(take.episode)
        self.phase = WAITING
        take.fate, bag = INTERRUPTED, Action(INTERRUPT_BAG, take.episode, reason)
        if self.corrections and not taken_over:
            take.fate, bag = (
                UNTOUCHED,
                Action(DROP, take.episode, f"{reason}; nobody took over: not a correction"),
            )
        return [bag, Action(END_EPISODE, take.episode, reason)]

    def shutdown(self, *, taken_over: bool = True) -> list[Action]:
        """The node stops: an open demonstration is interrupted, a held situation dropped
        (``taken_over``: as for :meth:`interrupted`)."""
        actions = []
        if self.current is not None:
            take = self.current
            self.current = None
            if self.corrections and not taken_over:
                take.fate = UNTOUCHED
                actions.append(Action(DROP, take.episode, "stopped; nobody took over: not a correction"))
            else:
                take.fate = INTERRUPTED
                actions.append(Action(INTERRUPT_BAG, take.episode, "the session was stopped"))
        if self.held is not None:
            actions.append(Action(DROP, self.held[0], "the session was stopped"))
            self.held = None
        self.phase = FINISHED
        return actions

    # -- helpers --------------------------------------------------------------------------------

    def _begin(self) -> list[Action]:
        assert self.held is not None
        episode, situation = self.held
        self.held = None
        self.current = Take(len(self.takes) + 1, episode, situation, demonstration=self.kept + 1)
        self.takes.append(self.current)
        self.phase = RECORDING
        return [Action(BEGIN, episode)]

    def _after(self) -> list[Action]:
        """After a take: finished, or the next (or the same) situation."""
        repeat, self._repeat = self._repeat, False
        if self.target and self.kept >= self.target and not repeat:
            self.phase = FINISHED
            return []
        self.phase = WAITING
        if repeat:
            previous = self.takes[-1] if self.takes else None
            return [Action(REPEAT_SITUATION, previous.episode if previous else None)]
        return [Action(NEXT_SITUATION)]
