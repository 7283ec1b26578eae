"""What a world's experiments run: one :class:`ExperimentSuite` per world, found through the world.

The plan's questions (which behaviours, training sizes, test conditions, jobs) and the running of a
job are a suite's; :mod:`ebn_core.experiments.plan` and the runner ask the suite of the job's
experiment's world. The core's worlds have theirs here (``paper``:
:mod:`ebn_core.experiments.paper`, ``striker``: :mod:`ebn_core.experiments.striker`); a world
from outside the core names its own in its ``experiment_suite`` attribute (an ExperimentSuite, or
``module:attribute`` of one), so ``ebn experiment NAME`` runs it with no core file edited.
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Final

from ebn_core.experiments.plan import Condition, Job, PlanError, Settings, Variant

if TYPE_CHECKING:
    from ebn_core.experiments.trials import JobResult
    from ebn_core.worlds.registry import World

# world name -> module:attribute of its suite (same layer: named, imported when first needed)
BUILT_IN: Final = {
    "paper": "ebn_core.experiments.paper:PAPER_SUITE",
    "striker": "ebn_core.experiments.striker:STRIKER_SUITE",
}


class ExperimentSuite(ABC):
    """The experiments of one world: their behaviours, sizes, conditions, and how a job runs.

    Subclasses set ``world`` (the world's name) and ``variants`` (experiment -> its behaviours in
    order) and implement :meth:`training_sizes`, :meth:`conditions` and :meth:`run_job`; the rest
    has defaults that decide only where and when a job runs, never its rows.
    """

    world: str = ""
    variants: Mapping[str, tuple[Variant, ...]] = {}

    @abstractmethod
    def training_sizes(self, experiment: str, settings: Settings) -> tuple[int, ...]:
        """The training sizes of the experiment's learning curve."""

    @abstractmethod
    def conditions(self, experiment: str, settings: Settings) -> tuple[Condition, ...]:
        """The test conditions as (label, noise ratio, obstacle count)."""

    @abstractmethod
    def run_job(self, job: Job, settings: Settings, shared: dict[Any, Any] | None) -> JobResult:
        """Learn the job's behaviour and run it on every test situation of every condition.

        ``shared``: what the jobs of one task have in common (dropped after the task).
        """

    def sizes_of(self, variant: Variant, experiment: str, settings: Settings) -> tuple[int, ...]:
        """The training sizes one variant runs at (``all``, ``largest``, ``smallest``)."""
        if not variant.learns:
            return (0,)
        sizes = self.training_sizes(experiment, settings)
        if variant.sizes == "largest":
            return (sizes[-1],)
        if variant.sizes == "smallest":
            return sizes[:1] if settings.quick else sizes[:2]
        return sizes

    def jobs(self, experiment: str, settings: Settings) -> list[Job]:
        """Every job of one experiment, in a fixed order (variant, size, seed)."""
        return [
            Job(experiment, variant.name, size, seed)
            for variant in self.variants[experiment]
            for size in self.sizes_of(variant, experiment, settings)
            for seed in settings.training_seeds()
        ]

    def bundle_key(self, job: Job, settings: Settings) -> tuple[object, ...]:
        """Jobs with one key run in one task (default: those that share a training set)."""
        del settings
        return (job.experiment, job.training_size, job.training_seed)

    def cost(self, job: Job, settings: Settings) -> float:
        """A rough relative cost, to start the longest tasks first (never affects results)."""
        return 1.0 * len(self.conditions(job.experiment, settings)) + job.training_size / 200.0

    def use_settings(self, settings: Settings) -> None:
        """Before anything records or learns in this process: what the caches depend on (default:
        nothing; the striker's: who teaches and the learner's reaction option)."""
        del settings

    def prepare(self, planned: Sequence[Job], processes: int, on_phase: Callable[[str], None] | None) -> None:
        """Before a local pool forks: make what several tasks share, once (default: nothing)."""
        del planned, processes, on_phase


_SUITES: dict[str, tuple[World, ExperimentSuite]] = {}


def suite(world: World) -> ExperimentSuite:
    """The experiment suite of a registered world (PlanError if it has none)."""
    cached = _SUITES.get(world.name)
    if cached is not None and cached[0] is world:
        return cached[1]
    spec: Any = BUILT_IN.get(world.name) or getattr(world, "experiment_suite", None)
    if spec is None:
        raise PlanError(f"world {world.name} has no experiment suite (its experiment_suite attribute)")
    if isinstance(spec, str):
        module_name, _, attribute = spec.partition(":")
        try:
            spec = getattr(importlib.import_module(module_name), attribute)
        except (ImportError, AttributeError) as error:
            raise PlanError(
                f"world {world.name}: experiment suite {spec!r} cannot be loaded ({error})"
            ) from None
    if not isinstance(spec, ExperimentSuite):
        raise PlanError(f"world {world.name}: {spec!r} is not an ebn_core.experiments.suites.ExperimentSuite")
    _SUITES[world.name] = (world, spec)
    return spec


def suite_of(experiment: str) -> ExperimentSuite:
    """The suite that runs ``experiment`` (PlanError naming the known experiments if none does)."""
    from ebn_core.worlds.registry import WorldRegistryError, experiments, world_of

    try:
        owner = world_of(experiment)
    except WorldRegistryError:
        owner = None
    if owner is None or experiment not in owner.experiments:
        raise PlanError(f"unknown experiment {experiment!r}; expected one of {', '.join(experiments())}")
    return suite(owner)
