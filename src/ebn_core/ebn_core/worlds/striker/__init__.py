"""The striker world (``shared/PROTOCOL_STRIKER.md``): a MuJoCo field, ball and goals, and its skill.

Part of the worlds layer (imports only ``ebn_core.worlds``). Modules:

- ``protocol``: every constant of PROTOCOL_STRIKER.md (and the choices where it is silent).
- ``model``: the shipped MJCF file (``ebn_core/data/striker/field.xml``), loaded and checked.
- ``world``: :class:`StrikerWorld`, one episode stepped by one command per 0.1 s.
- ``percepts``: ball, goal and nearest obstacle in base_link, with the protocol's noise.
- ``teacher``: the scripted human-like striker (and its avoidance rule).
- ``scenarios``: the seeded training and test sets; ``episode``: an episode run in one process.
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "StrikerModelError": "model",
    "StrikerTeacher": "teacher",
    "StrikerWorld": "world",
    "StrikerWorldError": "world",
    "avoid_situation": "scenarios",
    "load_model": "model",
    "record_striker_demonstrations": "episode",
    "run_striker_episode": "episode",
    "striker_percepts": "percepts",
    "striker_situation": "scenarios",
    "striker_situations": "scenarios",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
