"""The union of two skills, for the network that combines their networks (``ebn combine``).

Percepts, derived percepts, temporal filters, actions and resources are joined by name: an entry
both skills declare must be the same in both (one topic and extractor per percept name, one filter
per name, one Twist per action). The step rule must agree. The gamepad and the goals are the first
skill's (the combined network holds both skills' goals itself). The result is a skill document,
checked like a file.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import skill_from_dict

_JOINED = ("percepts", "derived", "filters", "actions", "resources")


def combine_skill_documents(
    first: Mapping[str, Any], second: Mapping[str, Any], origin: str
) -> dict[str, Any]:
    """The skill document declaring what both skills read and do.

    Raises:
        SkillError: The skills declare one name differently, or form steps differently.
    """
    combined = copy.deepcopy(dict(first))
    combined["name"] = f"{first.get('name', 'first')}.{second.get('name', 'second')}"
    for section in _JOINED:
        mine = combined.setdefault(section, {}) or {}
        combined[section] = mine
        theirs = second.get(section) or {}
        if not isinstance(mine, dict) or not isinstance(theirs, dict):
            raise SkillError(f"{origin}: {section}: must be mappings in both skills")
        for name, entry in theirs.items():
            if name in mine and mine[name] != entry:
                raise SkillError(f"{origin}: {section}.{name}: the two skills declare it differently")
            mine.setdefault(name, copy.deepcopy(entry))
    if (first.get("step") or {}) != (second.get("step") or {}):
        raise SkillError(f"{origin}: step: the two skills form their steps differently")
    skill_from_dict(combined, origin)  # the union must be a valid skill itself
    return combined
