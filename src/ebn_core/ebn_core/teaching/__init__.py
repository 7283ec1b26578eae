"""Teaching as a person does it: the session's state machine, command arbitration, the corrector.

Layer 1 (imports ``worlds`` and, beside it, ``io``: where bags go, what /sim/episode says). Modules:

- ``session``: :class:`TeachingSession`, the state machine of a recording session a person drives
  with gamepad buttons or keys (start when ready, end, discard the last, re-record), and
  :class:`SessionButtons`, the buttons' edges in Joy messages.
- ``arbitration``: :class:`TwistMux`, twist_mux's arbitration of command sources (priorities,
  timeouts, locks), and :class:`JoySources`, one gamepad chosen among several /joy publishers.
- ``stick``: :class:`~ebn_core.teaching.stick.Stick`, the person's stick as the teach node reads it
  (the source in charge, teleop_twist_joy's deadman, a timeout per /joy source).
- ``answers``: :class:`~ebn_core.teaching.answers.StepAnswers`, one answer per step.
- ``corrector``: :class:`ScriptedCorrector`, the scripted teacher taking over from a running
  network by a stated rule (human-gated corrections, as in HG-DAgger).
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "CorrectionRule": "corrector",
    "CorrectionGate": "arbitration",
    "JoySources": "arbitration",
    "MuxInput": "arbitration",
    "ScriptedCorrector": "corrector",
    "SessionButtons": "session",
    "SessionStatus": "session",
    "TeachingSession": "session",
    "Stick": "stick",
    "StepAnswers": "answers",
    "TwistMux": "arbitration",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
