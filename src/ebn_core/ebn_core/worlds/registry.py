"""The one interface of a world (:class:`World`) and the registry of worlds.

A world is a subpackage of ``ebn_core.worlds`` (or, outside the core, any importable module) with
one object that implements :class:`World`: it names its situation sets and which of them are
experiments, makes a set's seeded situations, starts an episode that one command per step moves
(:class:`WorldEpisode`), says what the robot perceives in a step (:class:`Perceived`: what the sim
node publishes), gives its scripted teacher, runs an episode in one process, records a training
set, and may draw its field (``drawing``). Everything above the worlds layer (the sim node,
``ebn record``, ``ebn experiment``, ``ebn render``, ``ebn report``, ``ebn bench``) asks this
registry for a world instead of naming one.

Registered worlds, in this order: the built-in ones (``paper``, ``striker``), the entry points of
the group ``ebn.worlds`` (``name = package.module:attribute``), then every ``module:attribute`` of
the environment variable ``EBN_WORLDS`` (comma-separated; how a world defined in tests reaches a
separate process such as ``ebn record`` or the sim node), and whatever :func:`register` was given.
"""

from __future__ import annotations

import importlib
import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, Protocol

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration, Pose, Situation

Point = tuple[float, float]
# A teacher for one situation: (situation, the teacher's seed, resources) -> a policy. A world
# names its own kinds (World.teacher_kinds: scripted, person); a recording may be given any factory.
TeacherFactory = Callable[[Situation, int, int], Any]
SCRIPTED: Final = "scripted"

ENTRY_POINT_GROUP: Final = "ebn.worlds"
ENVIRONMENT_VARIABLE: Final = "EBN_WORLDS"
# The core's own worlds: importable names in this layer, loaded when first asked for.
BUILT_IN: Final = (
    "ebn_core.worlds.paper:PAPER_WORLD",
    "ebn_core.worlds.striker.adapter:STRIKER_WORLD",
)
TRAIN: Final = "train"
TEST: Final = "test"


class WorldRegistryError(ValueError):
    """A world that is not registered, cannot be loaded, or clashes with one registered."""


@dataclass(frozen=True)
class SituationSet:
    """A named, seeded set of situations of a world (``exp1``, ``striker_avoid``).

    Attributes:
        name: Unique over every registered world (the sim's ``experiment`` parameter, ``ebn
            record --experiment``, ``ebn render --experiment``).
        description: One line (the help of ``ebn experiment NAME``).
        skill: What a demonstration on it teaches: its bags go to ``bags/<skill>/``.
        splits: The splits it has (``train``, ``test``).
        training_count: Demonstrations of its training set (0: no training set of its own).
        learns_from: The sets whose training sets its experiment learns from (default: itself).
        obstacle_counts: The obstacle counts its situations take (the first is the default); ()
            when the count is fixed.
        noisy: Its situations carry the run's noise ratio (the sim's ``noise`` parameter).
        experiment: An experiment of ``ebn experiment`` (else a situation set only).
    """

    name: str
    description: str
    skill: str
    splits: tuple[str, ...] = (TRAIN, TEST)
    training_count: int = 0
    learns_from: tuple[str, ...] = ()
    obstacle_counts: tuple[int, ...] = ()
    noisy: bool = False
    experiment: bool = True

    @property
    def training_sets(self) -> tuple[str, ...]:
        """The sets whose training situations a recording of this set's experiment demonstrates."""
        return self.learns_from or ((self.name,) if self.training_count else ())


@dataclass(frozen=True)
class Perceived:
    """What the robot perceives in one step, as the sim node publishes it (metres).

    ``ball`` and ``obstacles`` are in base_link (``/ball``, ``/obstacles``); ``extra`` maps a
    world's own PointStamped topics to (point, frame), e.g. the striker's ``/goal`` (base_link) and
    ``/sim/ball_truth`` (odom). The sim publishes ``extra`` before ``/odom`` and ``/ball`` last.
    """

    ball: Point
    obstacles: tuple[Point, ...]
    extra: Mapping[str, tuple[Point, str]] = field(default_factory=dict)


class WorldEpisode(Protocol):
    """One episode of a world, stepped by one command per step (the paper's ``field.Field``,
    ``StrikerWorld``)."""

    @property
    def situation(self) -> Situation:
        """The situation it started from."""
        ...

    @property
    def steps(self) -> int:
        """Steps taken so far."""
        ...

    @property
    def done(self) -> bool:
        """True once the episode has its outcome."""
        ...

    @property
    def outcome(self) -> str | None:
        """success, collision, timeout, ... (None while running)."""
        ...

    @property
    def pose(self) -> Pose:
        """The robot's pose (mm, degrees)."""
        ...

    def step(self, command: Command) -> str | None:
        """Apply one step's command; returns the outcome once there is one."""
        ...

    def percept_values(self) -> tuple[float, ...]:
        """The perceived percepts, in the world's percept order."""
        ...

    def odometry(self) -> tuple[float, float, float, float]:
        """Ground-truth pose as (x m, y m, yaw quaternion z, w) for /odom."""
        ...

    def world_positions(self) -> tuple[Point, tuple[Point, ...]]:
        """Ball and obstacle centres on the field (metres), for markers."""
        ...


class World(ABC):
    """What a world implements (a subclass, registered once; see the module's docstring).

    Subclasses set ``name``, ``description`` and ``situation_sets`` and implement the abstract
    methods; :meth:`record` and the look-ups have defaults. ``drawing`` (None: the paper's drawing
    of robot, ball and obstacles) is an object with ``extent(situation)``, ``draw_field(axes,
    situation)``, ``legend_handles(situation)`` and ``draw_ball_track(axes, balls)`` (see
    :mod:`ebn_core.analysis.render`). ``extra_topics``: the PointStamped topics of
    :attr:`Perceived.extra`, which the sim node advertises.
    """

    name: str = ""
    description: str = ""
    situation_sets: tuple[SituationSet, ...] = ()
    # the teachers :meth:`teacher` makes, by kind (the first is the default)
    teacher_kinds: tuple[str, ...] = (SCRIPTED,)
    extra_topics: tuple[str, ...] = ()
    drawing: Any = None
    # outcomes its episodes end in beyond success, collision and timeout (their failure classes)
    outcomes: tuple[str, ...] = ()
    # how far one walk step moves the robot (mm): the failure classes' yardstick of "stuck"
    walk_step_mm: float = 100.0
    # ebn_core.experiments.suites.ExperimentSuite (or module:attribute of one) that runs its
    # experiments; the core's worlds have theirs in ebn_core.experiments.suites.BUILT_IN
    experiment_suite: Any = None
    # the sim node's motion:=twist and scan:=true (the paper's world only)
    moves_by_twist: bool = False
    # the ball moves (its episodes have a ``ball`` ground truth in mm, the record's ``balls``)
    ball_rolls: bool = False
    # how the sim node draws the field in its markers: "paper" or "striker_field"
    marker_style: str = "paper"

    # -- look-ups (defaults) ---------------------------------------------------------------

    @property
    def experiments(self) -> tuple[str, ...]:
        """The names of this world's experiments, in order (the one list of them)."""
        return tuple(s.name for s in self.situation_sets if s.experiment)

    @property
    def set_names(self) -> tuple[str, ...]:
        """The names of every situation set of this world, in order."""
        return tuple(s.name for s in self.situation_sets)

    @property
    def recordable(self) -> tuple[str, ...]:
        """The sets whose experiment has training sets to record (``ebn record --experiment``)."""
        return tuple(s.name for s in self.situation_sets if s.training_sets)

    def _teacher_of(self, kind: str) -> TeacherFactory:
        def make(situation: Situation, seed: int, resources: int) -> Any:
            return self.teacher(situation, seed=seed, resources=resources, kind=kind)

        return make

    def situation_set(self, name: str) -> SituationSet:
        """A set of this world by name."""
        for candidate in self.situation_sets:
            if candidate.name == name:
                return candidate
        raise WorldRegistryError(
            f"world {self.name} has no situation set {name!r}; it has {', '.join(self.set_names)}"
        )

    # -- what each world implements ----------------------------------------------------------

    @abstractmethod
    def situations(
        self,
        name: str,
        split: str,
        *,
        count: int | None = None,
        start: int = 0,
        seed: int | None = None,
        obstacles: int | None = None,
        noise_ratio: float = 0.0,
    ) -> list[Situation]:
        """Situations ``start .. count - 1`` of a set (count None: the set's size).

        ``obstacles`` None: the set's default; ``noise_ratio``: written into noisy sets' situations.
        Raises ValueError (one line) for a set, split, count or option the world does not have.
        """

    @abstractmethod
    def start(
        self,
        situation: Situation,
        *,
        noise_ratio: float | None = None,
        noise_seed: int = 0,
        resources: int = 1,
    ) -> WorldEpisode:
        """A new episode from ``situation`` (noise_ratio None: the situation's). ValueError if refused."""

    @abstractmethod
    def perceive(self, episode: WorldEpisode) -> Perceived:
        """What the robot perceives at the episode's current step (the sim node's messages)."""

    @abstractmethod
    def teacher(self, situation: Situation, *, seed: int, resources: int = 1, kind: str = SCRIPTED) -> Any:
        """The world's teacher of ``kind`` (one of :attr:`teacher_kinds`) for one situation: a policy
        for :meth:`run_episode`. ValueError for a kind the world does not have."""

    @abstractmethod
    def run_episode(
        self,
        situation: Situation,
        policy: Any,
        *,
        seed: int = 0,
        noise_ratio: float | None = None,
        resources: int = 1,
    ) -> Demonstration:
        """Run ``policy`` on ``situation`` to its end in this process; the record of the episode."""

    # -- recording (default: the teacher on the set's training situations) --------------------

    def record(
        self,
        name: str,
        count: int,
        seed: int,
        resources: int = 1,
        *,
        start: int = 0,
        scenario_seed: int | None = None,
        teacher: str | TeacherFactory = SCRIPTED,
    ) -> list[Demonstration]:
        """Demonstrations ``start .. count - 1`` of set ``name``'s training situations.

        Demonstration i is the teacher seeded ``teacher_seed(seed, i)`` on situation i, run to
        its end, so any one can be recorded again alone. ``teacher``: a kind of this world's
        (:attr:`teacher_kinds`: the scripted teacher, the person teacher) or any factory
        ``(situation, seed, resources) -> policy``.
        """
        from ebn_core.worlds.teacher import teacher_seed

        make: TeacherFactory = teacher if not isinstance(teacher, str) else self._teacher_of(teacher)
        result = []
        for situation in self.situations(name, TRAIN, count=count, start=start, seed=scenario_seed):
            policy = make(situation, teacher_seed(seed, situation.index), resources)
            result.append(self.run_episode(situation, policy, resources=resources))
        return result


# ----- the registry ------------------------------------------------------------------------------

_WORLDS: dict[str, World] = {}
_loaded = False


def _check(world: object, where: str) -> World:
    if not isinstance(world, World):
        raise WorldRegistryError(f"{where}: {world!r} is not an ebn_core.worlds.registry.World")
    if not world.name:
        raise WorldRegistryError(f"{where}: the world has no name")
    return world


def register(world: World, *, where: str = "register()") -> World:
    """Register ``world`` (again is fine: the same object); returns it.

    Raises:
        WorldRegistryError: Not a World, its name is another world's, or one of its situation sets
            has the name of another world's.
    """
    _check(world, where)
    known = _WORLDS.get(world.name)
    if known is world:
        return world
    if known is not None:
        raise WorldRegistryError(f"{where}: a world named {world.name!r} is registered already")
    taken = {name: other.name for other in _WORLDS.values() for name in other.set_names}
    for name in world.set_names:
        if name in taken:
            raise WorldRegistryError(
                f"{where}: world {world.name}'s situation set {name!r} is world {taken[name]}'s already"
            )
    _WORLDS[world.name] = world
    return world


def unregister(name: str) -> None:
    """Forget the world called ``name`` (tests that register a world for a while; none: no-op)."""
    _WORLDS.pop(name, None)


def load(spec: str) -> World:
    """Import ``module:attribute``, register the World it names and return it (one-line errors)."""
    module_name, _, attribute = spec.partition(":")
    if not module_name or not attribute:
        raise WorldRegistryError(f"world {spec!r}: expected module:attribute (e.g. my_worlds.line:WORLD)")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise WorldRegistryError(f"world {spec!r}: cannot import {module_name} ({error})") from None
    found = getattr(module, attribute, None)
    if found is None:
        raise WorldRegistryError(f"world {spec!r}: {module_name} has no attribute {attribute!r}")
    return register(found, where=f"world {spec!r}")


def _load_all() -> None:
    global _loaded
    if _loaded:
        return
    _loaded = True
    for spec in BUILT_IN:
        load(spec)
    from importlib.metadata import entry_points

    for point in entry_points(group=ENTRY_POINT_GROUP):
        load(point.value)
    for spec in os.environ.get(ENVIRONMENT_VARIABLE, "").split(","):
        if spec.strip():
            load(spec.strip())


def registered() -> tuple[World, ...]:
    """Every registered world, in registration order (the core's first)."""
    _load_all()
    return tuple(_WORLDS.values())


def world(name: str) -> World:
    """The registered world called ``name``, or the one ``module:attribute`` names (loaded)."""
    _load_all()
    if ":" in name:
        return load(name)
    found = _WORLDS.get(name)
    if found is None:
        raise WorldRegistryError(f"no world {name!r}; registered: {', '.join(_WORLDS)}")
    return found


def world_of(set_name: str) -> World:
    """The world that names the situation set (or experiment) ``set_name``."""
    for candidate in registered():
        if set_name in candidate.set_names:
            return candidate
    raise WorldRegistryError(f"no world has a situation set {set_name!r}; known: {', '.join(set_names())}")


def set_names() -> tuple[str, ...]:
    """Every situation set of every registered world."""
    return tuple(name for candidate in registered() for name in candidate.set_names)


def skills() -> tuple[str, ...]:
    """Every skill the registered worlds' situation sets teach, each once, in order."""
    return tuple(
        dict.fromkeys(chosen.skill for candidate in registered() for chosen in candidate.situation_sets)
    )


def experiments() -> tuple[str, ...]:
    """Every experiment of every registered world, in order (exp1 .. exp7, then the others')."""
    return tuple(name for candidate in registered() for name in candidate.experiments)


def experiments_of(names: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """``names`` grouped by world name (every name must be some world's experiment)."""
    grouped: dict[str, list[str]] = {}
    for name in names:
        grouped.setdefault(world_of(name).name, []).append(name)
    return {key: tuple(value) for key, value in grouped.items()}
