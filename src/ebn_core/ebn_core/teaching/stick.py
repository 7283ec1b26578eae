"""The person's stick as the teach node reads it: one gamepad in charge, its deadman, its silence.

:class:`Stick` keeps the latest /joy of the source in charge (:class:`~ebn_core.teaching.
arbitration.JoySources`: the one that pressed the deadman first drives until it lets go),
teleop_twist_joy's deadman (:class:`Deadman`: one zero command on release) and a timeout per
source: a source silent for the timeout is gone. When the source whose message the stick holds
falls silent (a gamepad unplugged while the teleop window goes on publishing, or the only
publisher stopping) the deadman counts as released and the stick says so once
(:meth:`Stick.expire`); a silent source that held nothing is forgotten quietly.

Pure (no rclpy): fed with the messages' axes, buttons, header stamps and receive times (ns).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Protocol

from ebn_core.teaching.arbitration import NANOSECONDS, JoySources
from ebn_core.worlds.actions import IDLE, Command


class StickLayout(Protocol):
    """What reads a Joy message as a command (the paper's teleop_twist_joy layout, a skill's gamepad)."""

    @property
    def enable_button(self) -> int:
        """The deadman's button index."""
        ...

    @property
    def resources(self) -> int:
        """1: one action a step; 2: walk and a turn together."""
        ...

    def shortfall(self, axes: Sequence[float], buttons: Sequence[int]) -> str | None:
        """Why a Joy message cannot be read, or None."""
        ...

    def enabled(self, buttons: Sequence[int]) -> bool:
        """True while the deadman is held (or always when it is not required)."""
        ...

    def command(self, axes: Sequence[float], buttons: Sequence[int]) -> Command:
        """The command of the stick's position (idle while the deadman is released)."""
        ...


class Deadman:
    """teleop_twist_joy's rule: commands while enabled, one zero command on release, then silence."""

    def __init__(self) -> None:
        self._sent_zero = True

    def update(self, enabled: bool, command: Command) -> Command | None:
        """The command to publish for this Joy message, or None to publish nothing."""
        if enabled:
            self._sent_zero = False
            return command
        if not self._sent_zero:
            self._sent_zero = True
            return IDLE
        return None


@dataclass(frozen=True)
class JoyInput:
    """One /joy message as the stick reads it."""

    source: Hashable  # header.frame_id: who published it
    axes: Sequence[float]
    buttons: Sequence[int]
    stamp_ns: int  # its header stamp (the scripted teacher's: the step it answers)


@dataclass(frozen=True)
class Silence:
    """The source the stick listened to fell silent: the deadman counts as released."""

    source: Hashable
    timeout_s: float
    others: int  # sources still publishing

    def line(self) -> str:
        """Why the robot stops, for the log and the bag."""
        if self.others:
            return f"no /joy from {self.source!r} for {self.timeout_s:g} s while others publish"
        return f"no /joy for {self.timeout_s:g} s"


class Stick:
    """The latest /joy of the source in charge, read through ``layout``.

    Args:
        layout: Reads a message's axes and buttons as a command.
        timeout_s: A source silent this long is gone (> 0).
    """

    def __init__(self, layout: StickLayout, timeout_s: float) -> None:
        if not timeout_s > 0.0:
            raise ValueError(f"must be > 0, not {timeout_s}")
        self.layout = layout
        self.timeout_s = timeout_s
        self.sources = JoySources(layout.enable_button, timeout_s)
        self.deadman = Deadman()
        self.latest: JoyInput | None = None
        self._gone: list[Hashable] = []  # sources gone since the last expire()
        self._silence: Silence | None = None

    def receive(self, joy: JoyInput, now_ns: int) -> bool | None:
        """Take one message: None when another source holds the deadman (ignored), else whether
        the deadman was released just now (teleop_twist_joy's one zero command is due).

        Sources silent for the timeout are forgotten first, so a gamepad that fell silent while
        holding the deadman is a release even when another source's message comes first.
        """
        self._forget(self.sources.expire(now_ns))
        if not self.sources.accept(joy.source, joy.buttons, now_ns):
            return None
        self.latest = joy
        enabled = self.layout.enabled(joy.buttons)
        answer = self.deadman.update(enabled, self.layout.command(joy.axes, joy.buttons))
        return not enabled and answer is not None

    @property
    def stamp_ns(self) -> int:
        """The header stamp of the latest message (-1 before any)."""
        return -1 if self.latest is None else self.latest.stamp_ns

    @property
    def holding(self) -> bool:
        """True while the latest message holds the deadman."""
        return self.latest is not None and self.layout.enabled(self.latest.buttons)

    def command(self) -> Command:
        """The command of the latest message (idle before any, or after its source fell silent)."""
        if self.latest is None:
            return IDLE
        return self.layout.command(self.latest.axes, self.latest.buttons)

    def expire(self, now_ns: int) -> tuple[list[Hashable], Silence | None]:
        """Forget the sources silent for the timeout: (every source gone since the last call, the
        silence that released the stick or None). The stick is released when the source of its
        latest message is gone: its deadman and stick count as let go."""
        self._forget(self.sources.expire(now_ns))
        gone, silence = self._gone, self._silence
        self._gone, self._silence = [], None
        return gone, silence

    def _forget(self, gone: list[Hashable]) -> None:
        self._gone += gone
        if self.latest is None or self.latest.source not in gone:
            return
        self._silence = Silence(self.latest.source, self.timeout_s, self.sources.sources)
        self.latest = None  # every answer from now on is the zero command
        self.deadman.update(False, IDLE)


__all__ = ["NANOSECONDS", "Deadman", "JoyInput", "Silence", "Stick", "StickLayout"]
