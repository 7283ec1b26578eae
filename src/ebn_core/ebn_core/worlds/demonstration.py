"""The one representation of a demonstration (and of any executed episode).

Used by the bag reader and writer, the teach node's recorder, the learner, ``ebn replay`` and the
experiments alike. A demonstration is the sequence of what the robot perceived, the command of each
step, the ground-truth poses, the outcome, the situation it started from and the seeds.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.actions import Command
from ebn_core.worlds.protocol import PERCEPT_NAMES

SUCCESS: Final = "success"
COLLISION: Final = "collision"
TIMEOUT: Final = "timeout"
# The striker world's outcomes (PROTOCOL_STRIKER.md): the ball left the field elsewhere, went into
# the robot's own goal, or the physics produced a non-finite state (the episode cannot go on).
OUT: Final = "out"
OWN_GOAL: Final = "own_goal"
INVALID: Final = "invalid"
OUTCOMES: Final = (SUCCESS, COLLISION, TIMEOUT, OUT, OWN_GOAL, INVALID)

GO_TO_BALL: Final = "go_to_ball"
AVOID_OBSTACLE: Final = "avoid_obstacle"
BOTH: Final = "both"  # experiment 3: avoid obstacles and go to the ball
SKILLS: Final = (GO_TO_BALL, AVOID_OBSTACLE, BOTH)


@dataclass(frozen=True, slots=True)
class Pose:
    """A robot pose on the plane: millimetres and degrees (counter-clockwise from +x)."""

    x: float
    y: float
    heading: float


@dataclass(frozen=True)
class Situation:
    """The start of an episode: where robot, ball and obstacles are, and what counts as success.

    ``skill`` names the goal whose success ends the episode (``both``: the go-to-ball goal, reached
    without a collision, among obstacles). ``seed`` is the generator seed that made the set and
    ``index`` the situation's place in it, so ``(experiment, split, seed, index)`` names it.
    """

    experiment: str
    split: str
    index: int
    seed: int
    robot: Pose
    ball: tuple[float, float]
    obstacles: tuple[tuple[float, float], ...]
    skill: str
    step_limit: int
    noise_ratio: float = 0.0

    @property
    def name(self) -> str:
        """A short unique name, e.g. ``exp1-test-s1001-0042``."""
        return f"{self.experiment}-{self.split}-s{self.seed}-{self.index:04d}"


@dataclass(frozen=True, eq=False)
class Demonstration:
    """One episode from a situation's start to its end, as the robot lived it.

    ``percepts`` has one row per step plus the final one (``steps + 1`` rows, one column per name
    of ``percept_names``, by default the paper's :data:`ebn_core.worlds.protocol.PERCEPT_NAMES`):
    row t is what the robot perceived before the command of step t, the last row what it perceived
    when the episode ended. ``poses`` holds the ground truth (x, y, heading) on the same rows.
    ``seed`` is the seed of the policy that acted (the teacher's, or the noise seed of an executed
    network).

    ``balls`` (worlds where the ball moves, the striker's) is the ball's ground-truth centre
    (x, y mm, odom frame) on the same rows; None where the ball never moves.
    """

    situation: Situation
    skill: str
    seed: int
    percepts: npt.NDArray[np.float64]
    commands: tuple[Command, ...]
    poses: npt.NDArray[np.float64]
    outcome: str
    resources: int = 1
    metadata: dict[str, str] = field(default_factory=dict)
    percept_names: tuple[str, ...] = PERCEPT_NAMES
    balls: npt.NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        steps = len(self.commands)
        width = len(self.percept_names)
        if len(set(self.percept_names)) != width or width == 0:
            raise ValueError(f"percept_names must be distinct and not empty, not {self.percept_names!r}")
        if self.percepts.shape != (steps + 1, width):
            raise ValueError(
                f"percepts must have shape ({steps + 1}, {width}) for {steps} commands, "
                f"not {self.percepts.shape}"
            )
        if self.poses.shape != (steps + 1, 3):
            raise ValueError(f"poses must have shape ({steps + 1}, 3), not {self.poses.shape}")
        if self.balls is not None and self.balls.shape != (steps + 1, 2):
            raise ValueError(f"balls must have shape ({steps + 1}, 2), not {self.balls.shape}")
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, not {self.outcome!r}")

    @property
    def steps(self) -> int:
        """The number of commands (steps) of the episode: the one definition of a step, used by
        ``ebn learn``, ``ebn replay`` and the recorder alike (an idle command is a step too)."""
        return len(self.commands)

    @property
    def idle_steps(self) -> int:
        """Steps whose command does nothing (the learner takes no pair from them)."""
        return sum(1 for command in self.commands if command.is_idle)

    @property
    def succeeded(self) -> bool:
        """True when the episode reached its goal without a collision within the step limit."""
        return self.outcome == SUCCESS

    def same_as(self, other: Demonstration) -> bool:
        """Field-for-field equality (arrays compared exactly)."""
        return (
            self.situation == other.situation
            and self.skill == other.skill
            and self.seed == other.seed
            and self.commands == other.commands
            and self.outcome == other.outcome
            and self.resources == other.resources
            and self.metadata == other.metadata
            and self.percept_names == other.percept_names
            and np.array_equal(self.percepts, other.percepts)
            and np.array_equal(self.poses, other.poses)
            and _same_optional(self.balls, other.balls)
        )


def _same_optional(a: npt.NDArray[np.float64] | None, b: npt.NDArray[np.float64] | None) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.array_equal(a, b))


def demonstration_to_json(demonstration: Demonstration) -> dict[str, Any]:
    """The record as plain JSON values (the experiments' example files; :func:`demonstration_from_json`
    reads it back field for field)."""
    situation = demonstration.situation
    return {
        "situation": {**asdict(situation), "robot": asdict(situation.robot)},
        "skill": demonstration.skill,
        "seed": demonstration.seed,
        "percepts": demonstration.percepts.tolist(),
        "poses": demonstration.poses.tolist(),
        "commands": [command.label for command in demonstration.commands],
        "outcome": demonstration.outcome,
        "resources": demonstration.resources,
        "metadata": dict(demonstration.metadata),
        "percept_names": list(demonstration.percept_names),
        "balls": None if demonstration.balls is None else demonstration.balls.tolist(),
    }


def demonstration_from_json(data: dict[str, Any]) -> Demonstration:
    """Inverse of :func:`demonstration_to_json` (the report renders the example files with it)."""
    fields = dict(data["situation"])
    fields["robot"] = Pose(**fields["robot"])
    fields["ball"] = tuple(fields["ball"])
    fields["obstacles"] = tuple(tuple(obstacle) for obstacle in fields["obstacles"])
    return Demonstration(
        situation=Situation(**fields),
        skill=data["skill"],
        seed=int(data["seed"]),
        percepts=np.asarray(data["percepts"], dtype=np.float64),
        commands=tuple(Command.from_label(label) for label in data["commands"]),
        poses=np.asarray(data["poses"], dtype=np.float64),
        outcome=data["outcome"],
        resources=int(data["resources"]),
        metadata=dict(data["metadata"]),
        percept_names=tuple(data.get("percept_names", PERCEPT_NAMES)),
        balls=None if data.get("balls") is None else np.asarray(data["balls"], dtype=np.float64),
    )
