"""The paper's world as its shipped skill files: the one percept path for /ball and /obstacles.

The paper's two skills, ``go_to_ball`` and ``avoid_obstacle`` (``ebn_core/data/skills``), read the
protocol's four percepts from the simulator's topics bit for bit as
:func:`ebn_core.worlds.percepts.percepts_from_positions` computes them
(``tests/core/skills/test_skill_paper.py``), and declare the paper's three actions with their
Twists. So everything that reads the paper's world reads it through them: the executor, the teach
node, the bag reader, the learner and ``ebn replay``; none has a percept path of its own.

A network file without a skill (written before networks recorded one, or learned for the paper's
world without ``--skill``: the experiments' networks) is read with the paper's shipped skill
whose percepts it names (:func:`network_skill`), so such files keep working.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from typing import Final

from ebn_core.ebn.network import Network
from ebn_core.io.yaml_files import read_text
from ebn_core.skills.model import Skill, SkillError
from ebn_core.skills.skill_file import loads_skill, packaged_skills, skill_from_dict

PAPER_SKILL: Final = "go_to_ball"
"""The default skill of the paper's world (the robot's first goal; both share percepts and actions)."""
PAPER_SKILLS: Final = ("go_to_ball", "avoid_obstacle")


def paper_skill(name: str = PAPER_SKILL) -> Skill:
    """The paper's shipped skill ``name`` (default :data:`PAPER_SKILL`), read once per process.

    Always the packaged file, whatever lies in the working directory (``load_skill("go_to_ball")``
    would take a file of that name there); its source is its name, as ``load_skill`` gives it.

    Raises:
        SkillError: ``name`` is not one of :data:`PAPER_SKILLS`.
    """
    if name not in PAPER_SKILLS:
        raise SkillError(f"{name}: not a skill of the paper's world ({', '.join(PAPER_SKILLS)})")
    return _shipped(name)


@cache
def _shipped(name: str) -> Skill:
    path = packaged_skills()[name]
    skill = loads_skill(read_text(path, SkillError), str(path), base=path.parent)
    return replace(skill, source=name)


def paper_skill_for(percept_names: tuple[str, ...], goal_names: tuple[str, ...] = ()) -> Skill | None:
    """The paper's shipped skill that perceives exactly ``percept_names`` (None: no such skill).

    Among the paper's skills (which perceive alike) the one named by a goal in ``goal_names`` is
    taken, else :data:`PAPER_SKILL`.
    """
    default = paper_skill()
    if percept_names != default.percept_names:
        return None
    named = next((goal for goal in goal_names if goal in PAPER_SKILLS), PAPER_SKILL)
    return paper_skill(named)


def network_skill(network: Network, origin: str) -> Skill:
    """The skill whose percepts and actions ``network`` reads and takes.

    The skill the network file records, or for a file without one the paper's shipped skill that
    perceives the network's percepts (:func:`paper_skill_for`, picked by the network's goals).

    Args:
        network: A loaded network.
        origin: What to name in errors, e.g. the network file's path.

    Raises:
        SkillError: One line naming ``origin``: the recorded skill is malformed or perceives other
            percepts than the network reads, or the network records no skill and reads percepts
            that no skill of the paper's world has.
    """
    if network.skill is None:
        found = paper_skill_for(network.percept_names, tuple(goal.name for goal in network.goals))
        if found is None:
            raise SkillError(
                f"{origin}: the network reads {', '.join(network.percept_names)} but records no skill "
                "that says where they come from (learn it with ebn learn --skill)"
            )
        return found
    skill = skill_from_dict(network.skill, f"{origin}: skill")
    if skill.percept_names != network.percept_names:
        raise SkillError(
            f"{origin}: skill: perceives {', '.join(skill.percept_names)}, the network reads "
            f"{', '.join(network.percept_names)}"
        )
    return skill
