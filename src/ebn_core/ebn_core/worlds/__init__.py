"""The worlds: one interface and registry, the paper's world, the one demonstration record.

Layer 0 (imports nothing else of ebn_core). Modules:

- ``registry``: :class:`World`, what every world implements (situation sets and experiments,
  episodes, percepts, teacher, recording, drawing), and the registry of worlds (the core's
  ``paper`` and ``striker``, entry points ``ebn.worlds``, ``EBN_WORLDS``, :func:`register`).
- ``paper``: the paper's world behind that interface; ``striker/``: the striker's MuJoCo world.

- ``protocol``: every constant of PROTOCOL.md (geometry, noise, scenario ranges, teacher errors).
- ``actions``: walk / turn_left / turn_right and :class:`Command`, one step's command.
- ``demonstration``: :class:`Demonstration`, :class:`Situation`, :class:`Pose` - the one record of an
  episode, used by the bag reader, the recorder, the learner and the experiments.
- ``percepts``: the one percept function (positions -> distance/bearing), noise, validation.
- ``field``: ``field.Field``, the paper's 2D field stepped by commands (one episode).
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
    "Perceived": "registry",
    "Pose": "demonstration",
    "Situation": "demonstration",
    "SituationSet": "registry",
    "Teacher": "teacher",
    "World": "registry",
    "WorldError": "field",
    "WorldRegistryError": "registry",
    "register": "registry",
    "registered": "registry",
    "world": "registry",
    "world_of": "registry",
    "percepts_from_positions": "percepts",
    "record_demonstrations": "episode",
    "run_episode": "episode",
    "situation": "scenarios",
    "situations": "scenarios",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
