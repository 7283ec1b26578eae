"""Teaching as a person does it: the session's state machine, command arbitration, the corrector.

Layer 1 (imports only ``worlds``). Modules:

- ``session``: :class:`TeachingSession`, the state machine of a recording session a person drives
  with gamepad buttons or keys (start when ready, end, discard the last, re-record), and
  :class:`SessionButtons`, the buttons' edges in Joy messages.
- ``arbitration``: :class:`TwistMux`, twist_mux's arbitration of command sources (priorities,
  timeouts, locks), and :class:`JoySources`, one gamepad chosen among several /joy publishers.
- ``corrector``: :class:`ScriptedCorrector`, the scripted teacher taking over from a running
  network by a stated rule (human-gated corrections, as in HG-DAgger).
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "CorrectionRule": "corrector",
    "JoySources": "arbitration",
    "MuxInput": "arbitration",
    "ScriptedCorrector": "corrector",
    "SessionButtons": "session",
    "SessionStatus": "session",
    "TeachingSession": "session",
    "TwistMux": "arbitration",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
