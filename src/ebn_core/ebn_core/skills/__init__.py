"""Skills described in a file over standard ROS messages: percepts, step rule, actions, goals.

Layer 3, between ``ebn`` and ``learning`` (uses ``worlds.percepts`` for the bearing and wrap
functions, ``io`` for YAML and bags, ``ebn.goals`` for the goals; ``learning`` and everything above
may use it). Pure Python, no rclpy: the extractors read attributes only, so rosbags' deserialized
messages, rclpy messages and plain objects all work. Modules:

- ``model``: :class:`Skill` and its parts (percept sources, derived percepts, step rule, actions,
  gamepad), :class:`SkillError`.
- ``extractors``: the fixed set of extractors per message type and their units.
- ``skill_file``: reading and checking ``format: ebn-skill`` files; the shipped skills.
- ``filters``: temporal filters of a point's percepts over the steps (``filters:`` of a skill file),
  the same live (step by step) and along a recorded demonstration.
- ``steps``: :class:`PerceptReader`, messages -> percept vectors, exact or latest matching.
- ``action_twists``: actions <-> Twist, gamepad (teleop_twist_joy) -> Twist.
- ``bag_source``: a bag's messages through a skill: the one reader of a demonstration bag
  (:func:`read_demonstration_bag`, the paper's world through its shipped skill by default), and
  ``ebn skill check``'s report.
- ``paper``: the paper's world as its shipped skill files (:func:`paper_skill`), and the skill a
  network reads (:func:`network_skill`: its own, or the paper's for a file without one).
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "PerceptReader": "steps",
    "Skill": "model",
    "SkillError": "model",
    "actions_of_twist": "action_twists",
    "check_bag": "bag_source",
    "demonstration_reader": "bag_source",
    "exact_steps": "steps",
    "latest_steps": "steps",
    "load_skill": "skill_file",
    "loads_skill": "skill_file",
    "network_skill": "paper",
    "paper_skill": "paper",
    "packaged_skills": "skill_file",
    "read_demonstration_bag": "bag_source",
    "skill_from_dict": "skill_file",
    "twist_of": "action_twists",
    "twist_of_joy": "action_twists",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
