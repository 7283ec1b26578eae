"""The paper's world: its protocol constants, the robot's actions, the one demonstration record.

Layer 0 (imports nothing else of ebn_core). Modules:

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

from typing import Any

from ebn_core._exports import public_attribute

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
    return public_attribute(__name__, _PUBLIC, name)
