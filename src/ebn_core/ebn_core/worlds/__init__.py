"""The paper's world: its protocol constants, the robot's actions, the one demonstration record.

Layer 1 (imports nothing else of ebn_core). Modules:

- ``protocol``: every constant of PROTOCOL.md (geometry, noise, scenario ranges, teacher errors).
- ``actions``: walk / turn_left / turn_right and :class:`Command`, one step's command.
- ``demonstration``: :class:`Demonstration`, :class:`Situation`, :class:`Pose` - the one record of an
  episode, used by the bag reader, the recorder, the learner and the experiments.
- ``percepts``: the one percept function (positions -> distance/bearing), noise, validation.
- ``field``: :class:`World`, the paper's 2D field stepped by commands.
- ``teacher``, ``scenarios``, ``episode``: the scripted teacher, seeded situation sets, an episode
  run in one process.
- ``geometry``: headings as yaw quaternions (shared with the wire format).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_PUBLIC: dict[str, str] = {
    "Command": "actions",
    "Demonstration": "demonstration",
    "Pose": "demonstration",
    "Situation": "demonstration",
    "Teacher": "teacher",
    "World": "field",
    "WorldError": "field",
    "percepts_from_positions": "percepts",
    "record_demonstrations": "episode",
    "run_episode": "episode",
    "situation": "scenarios",
    "situations": "scenarios",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    # Lazy re-export: importing the subpackage stays cheap (no numba, scikit-learn or rosbags
    # until a name that needs them is used), yet ``from ebn_core.worlds import X`` works.
    if name in _PUBLIC:
        return getattr(import_module(f"ebn_core.worlds.{_PUBLIC[name]}"), name)
    raise AttributeError(f"module 'ebn_core.worlds' has no attribute {name!r}")
