"""The offline learner: demonstrations -> Extended Behavior Network (paper section 3).

The pipeline, one stage per module:

1. **pairs** — every step of every demonstration with a command gives demonstration pairs
   d_t = (l_t, b_t). A step whose command combines walk and a turn (two resources) gives two
   pairs, one per action, with the same state and the same transition: the paper neglects the
   mapping of effects to parallel actions, and so does this learner — both actions are credited
   with the step's change. Idle steps give no pair but still count as time for T.
2. **discretize** — Fayyad–Irani MDLP of each percept against the steps' command labels
   (:mod:`ebn_core.learning.discretize`), or the expert's file; only the percepts the goals file names
   as the skill's are split (all four by default).
3. **fuzzy** — intervals -> propositions with soft edges; the state l_t is the best-matching
   interval of each split percept (eq. 6, :mod:`ebn_core.learning.fuzzy`).
4. **modules** — ``tree``: an entropy decision tree over l_t (one per resource with two resources:
   translation decides walk or not, rotation a turn or not), each root-to-leaf path one competence
   module (:mod:`ebn_core.learning.tree`); ``trivial``: one module per distinct (l_t, b_t).
5. **effects** — T over the vocabulary of the preconditions plus the goals' propositions, and each
   effect's probability over D_k (:mod:`ebn_core.learning.effects`).
6. **network** — goals from the goals file, resources, the paper's parameters.

:class:`Learner` is configured in its constructor and fitted on demonstrations, in the manner of
scikit-learn; :func:`ebn_core.io.bag_folders.load_demonstrations` reads bags into the same records the
in-process experiments use, so both share one path after reading.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.goals import GoalSet, load_goals
from ebn_core.ebn.links import link_counts
from ebn_core.ebn.logic import TruthFunction
from ebn_core.ebn.network import CompetenceModule, Literal, Network, Parameters, Proposition, Resource
from ebn_core.learning.corrections import CONTEXT_STEPS_KEY
from ebn_core.learning.discretize import (
    MDLP,
    Discretization,
    PerceptIntervals,
    load_discretization,
    mdlp_discretization,
)
from ebn_core.learning.effects import DEFAULT_THRESHOLD, effect_probabilities, effects_of, transitions
from ebn_core.learning.fuzzy import DEFAULT_OVERLAP, FuzzyVocabulary, fuzzify
from ebn_core.learning.reaction import (
    DEFAULT_RATE_HZ,
    RATE_KEY,
    Reaction,
    ReactionError,
    ReactionSetting,
    estimate_reaction,
    given_reaction,
    parse_reaction,
    seen_rows,
)
from ebn_core.learning.tree import (
    DEFAULT_FOLDS,
    DEFAULT_LEAF_SIZES,
    NO_ACTION,
    FittedTree,
    Leaf,
    LearnedTree,
    fit_tree,
)
from ebn_core.skills.model import Skill
from ebn_core.skills.paper import paper_skill
from ebn_core.worlds.actions import ACTIONS, Command
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.protocol import PERCEPT_NAMES

TREE: Final = "tree"
TRIVIAL: Final = "trivial"
METHODS: Final = (TREE, TRIVIAL)
LEGS: Final = "legs"
DEFAULT_MIN_EFFECT_PROBABILITY: Final = 0.02


class LearnError(ValueError):
    """The learner cannot learn from its inputs (the message says which and why)."""


def resources_for(
    count: int, skill: Skill | None = None
) -> tuple[tuple[Resource, ...], dict[str, dict[str, int]]]:
    """The resources of a network and the needs of each action of ``skill`` (default: the paper's).

    A skill whose actions are the paper robot's (:data:`~ebn_core.worlds.actions.ACTIONS`, the walk
    and turns of a ``Command``) is learned as the paper's robot with ``count`` resources: 1, one
    resource (legs) that every action needs; 2, the skill's own (the paper's skills: translation
    for walk, rotation for the turns). Any other skill takes its own resources, whatever ``count``.
    """
    if count not in (1, 2):
        raise LearnError(f"resources must be 1 or 2, not {count}")
    acting = paper_skill() if skill is None else skill
    if count == 1 and set(acting.action_names) <= set(ACTIONS):
        return (Resource(LEGS, 1),), {action: {LEGS: 1} for action in acting.action_names}
    own = tuple(Resource(name, capacity) for name, capacity in acting.resources.items())
    return own, {action.name: dict(action.resources) for action in acting.actions}


@dataclass
class LearnResult:
    """What :meth:`Learner.fit` learned: the network, the tree behaviour and statistics per stage."""

    network: Network
    tree: LearnedTree | None
    discretization: Discretization
    vocabulary: FuzzyVocabulary
    stats: dict[str, Any] = field(default_factory=dict)
    times: dict[str, float] = field(default_factory=dict)


@dataclass
class LearningPairs:
    """All rows, steps and pairs of a set of demonstrations, as flat arrays."""

    percepts: npt.NDArray[np.float64]  # every percept row of every demonstration (R, 4)
    groups: npt.NDArray[np.int64]  # demonstration index of each row
    step_rows: npt.NDArray[np.int64]  # rows that have a command other than idle (S,)
    step_labels: npt.NDArray[np.str_]  # command label of each step
    last_rows: npt.NDArray[np.int64]  # last row of each step's demonstration
    pair_steps: npt.NDArray[np.int64]  # index into steps of each pair (P,)
    pair_actions: npt.NDArray[np.str_]
    percept_names: tuple[str, ...] = PERCEPT_NAMES  # the columns of ``percepts``
    step_actions: tuple[tuple[str, ...], ...] = ()  # the actions of each step (a skill's resources)
    first_rows: npt.NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # the row each step's command answers (what the person saw: ``reaction`` rows before); the
    # decision is learned from these rows, the effects from ``step_rows`` (what the robot did)
    seen_rows: npt.NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    context_steps: int = 0  # correction stretches' leading steps the network drove (not counted)

    @property
    def steps(self) -> int:
        """Every step (command) of the demonstrations, idle ones included (Demonstration.steps),
        without the context steps of correction stretches."""
        rows = len(self.percepts) - (int(self.groups[-1]) + 1 if len(self.groups) else 0)
        return rows - self.context_steps


def learning_pairs(demonstrations: Sequence[Demonstration]) -> LearningPairs:
    """The demonstrations' rows, steps and (percepts, action) pairs as the learner reads them
    (one percept order for all; correction stretches' context steps apart)."""
    names = demonstrations[0].percept_names if demonstrations else PERCEPT_NAMES
    for demonstration in demonstrations:
        if demonstration.percept_names != names:
            raise LearnError(
                f"demonstrations perceive different percepts: {', '.join(names)} and "
                f"{', '.join(demonstration.percept_names)}"
            )
    # Commands are coded once per distinct command (a handful), then everything is array work:
    # a million steps take well under a second.
    code_of: dict[Command, int] = {}
    table: list[Command] = []

    def code(command: Command) -> int:
        found = code_of.get(command)
        if found is None:
            found = code_of[command] = len(table)
            table.append(command)
        return found

    codes = np.fromiter(
        (code(command) for demonstration in demonstrations for command in demonstration.commands),
        dtype=np.int64,
    )
    steps_per = np.fromiter((d.steps for d in demonstrations), dtype=np.int64, count=len(demonstrations))
    rows_per = steps_per + 1
    row_starts = np.concatenate([[0], np.cumsum(rows_per)[:-1]]).astype(np.int64)
    step_starts = np.concatenate([[0], np.cumsum(steps_per)[:-1]]).astype(np.int64)
    demonstration_of_step = np.repeat(np.arange(len(demonstrations)), steps_per)
    within = np.arange(len(codes)) - step_starts[demonstration_of_step]
    rows_of_steps = row_starts[demonstration_of_step] + within
    last_rows = row_starts[demonstration_of_step] + steps_per[demonstration_of_step]
    first_rows = row_starts[demonstration_of_step]
    # Nothing to learn from doing nothing: idle steps give no pair (their rows still count for T).
    idle = np.array([command.is_idle for command in table], dtype=bool)
    keep = ~idle[codes] if len(codes) else np.zeros(0, dtype=bool)
    # a correction stretch's leading context steps (the network's): read for their percepts only
    context = np.fromiter(
        (_context_steps(d) for d in demonstrations), dtype=np.int64, count=len(demonstrations)
    )
    if context.any():
        keep &= within >= context[demonstration_of_step]
    codes, rows_of_steps, last_rows = codes[keep], rows_of_steps[keep], last_rows[keep]
    first_rows = first_rows[keep]
    labels = np.array([command.label for command in table] or [""], dtype=str)
    # one pair per action of a step: the table of each distinct command's actions, padded
    width = max([len(command.actions) for command in table] or [1]) or 1
    padded = [(*command.actions, *("",) * (width - len(command.actions))) for command in table]
    action_table = np.array(padded or [("",)], dtype=str).reshape(-1, width)
    counts = np.array([len(command.actions) for command in table] or [0], dtype=np.int64)[codes]
    pair_steps = np.repeat(np.arange(len(codes)), counts)
    pair_within = np.arange(len(pair_steps)) - np.repeat(np.cumsum(counts) - counts, counts)
    pair_codes = codes[pair_steps]
    pair_actions = action_table[pair_codes, pair_within]
    percepts = (
        np.concatenate([np.asarray(d.percepts, dtype=np.float64) for d in demonstrations])
        if demonstrations
        else np.zeros((0, len(names)))
    )
    return LearningPairs(
        percepts,
        np.repeat(np.arange(len(demonstrations)), rows_per),
        rows_of_steps.astype(np.int64),
        labels[codes],
        last_rows.astype(np.int64),
        pair_steps.astype(np.int64),
        pair_actions.astype(str),
        tuple(names),
        tuple(table[code].actions for code in codes.tolist()),
        first_rows.astype(np.int64),
        rows_of_steps.astype(np.int64),
        int(context.sum()),
    )


def _context_steps(demonstration: Demonstration) -> int:
    """A correction stretch's leading steps kept for their percepts only (0 for any other record)."""
    text = demonstration.metadata.get(CONTEXT_STEPS_KEY, "")
    return min(int(text), demonstration.steps) if text.isdigit() else 0


@dataclass(frozen=True)
class _ModuleSpec:
    """A module before its effects: action, allowed interval range per split percept."""

    action: str
    ranges: tuple[tuple[int, int], ...]
    weight: float


def demonstration_rate(demonstrations: Sequence[Demonstration], skill: Skill | None = None) -> float:
    """The rate (Hz) demonstrations were given at, what a reaction in seconds counts in.

    Their common ``rate_hz`` metadata (what a recording says it was taught at), else the step rate
    of the skill they were read with: ``skill``, else the shipped skill file their ``skill`` names
    (``step.rate_hz``, declared where a world's protocol fixes one), else
    :data:`~ebn_core.learning.reaction.DEFAULT_RATE_HZ` (5 Hz, the rate a person teaches at in the
    quickstart). No world is named here: each world's rate is in its skill files or its recordings.
    """
    recorded = {demonstration.metadata.get(RATE_KEY) for demonstration in demonstrations}
    if len(recorded) == 1 and None not in recorded:
        try:
            value = float(recorded.pop() or "")
        except ValueError:
            value = math.nan
        if math.isfinite(value) and value > 0:
            return value
    if skill is not None:
        rate = skill.step.rate_hz
    else:
        names = {demonstration.skill for demonstration in demonstrations}
        rate = _shipped_step_rate(names.pop()) if len(names) == 1 else None
    return float(rate) if rate else DEFAULT_RATE_HZ


@cache
def _shipped_step_rate(name: str) -> float | None:
    """``step.rate_hz`` of the shipped skill file called ``name`` (None: none shipped, or no rate)."""
    from ebn_core.io.yaml_files import read_text
    from ebn_core.skills.model import SkillError
    from ebn_core.skills.skill_file import loads_skill, packaged_skills

    path = packaged_skills().get(name)
    if path is None:
        return None
    return loads_skill(read_text(path, SkillError), str(path), base=path.parent).step.rate_hz


class Learner:
    """Learns an Extended Behavior Network from demonstrations (paper section 3).

    Args:
        goals: the goals and goal propositions: a :class:`GoalSet`, a goals file or a shipped
            goals name (``go_to_ball``, ``avoid_obstacle``).
        discretization: ``"mdlp"`` (Fayyad–Irani on the demonstrations), ``"expert"`` (the shipped
            file), a path to a discretization file, or a :class:`Discretization`.
        method: ``"tree"`` (one module per path of a pruned decision tree) or ``"trivial"`` (one
            per distinct state and action).
        resources: 1 (legs, needed by every action) or 2 (translation for walk, rotation for turns).
        overlap: the soft-edge width of the memberships, relative to the narrower neighbouring
            interval (0 crisp, 1 widest).
        effect_threshold: a truth value must change by more than this for T to see a change.
        min_effect_probability: effects at or below this probability are left out.
        seed: seeds the tree's cross-validation folds and tie-breaking.
        leaf_sizes: candidate minimal leaf sizes for the tree's cross-validation.
        folds: the number of cross-validation folds (grouped by demonstration).
        parameters: Pi of the learned network (default: the goals file's ``parameters``, else the
            paper's values).
        leaf_action_share: None (the paper): one module per tree path, with the leaf's action.
            A share s: also a module on the same path for every other action the teacher took in
            at least s of the leaf's pairs, so that the network, not the tree's majority, chooses
            among the demonstrated actions (each module's effects over its own pairs D_k).
            Default: the goals file's ``learning.leaf_action_share``.
        skill: the skill file the demonstrations were read with; the network records it, reads
            its percepts and takes its actions. None: the paper's world's shipped skill
            (``go_to_ball.yaml``) gives the actions and resources and is not recorded (such a
            network maps back to it by its percepts), the percepts are the demonstrations'.
        reaction: how late the teacher answers (:mod:`ebn_core.learning.reaction`): 0 (default)
            pairs each command with the percepts of its own step (the scripted teacher's, and
            today's networks bit for bit); STEPS pairs it with those STEPS before; ``"auto"``
            estimates it per demonstration. The decision (discretization, tree, preconditions) is
            learned from the percepts the teacher saw, the effects from the recorded transitions.
        rate_hz: the rate the demonstrations were given at, for a reaction in seconds and for the
            seconds reported (default: :func:`demonstration_rate`: the demonstrations' ``rate_hz``
            metadata, else the skill's step rate, else 5 Hz).
    """

    def __init__(
        self,
        goals: GoalSet | str | Path,
        *,
        discretization: str | Path | Discretization = MDLP,
        method: str = TREE,
        resources: int = 1,
        overlap: float = DEFAULT_OVERLAP,
        effect_threshold: float = DEFAULT_THRESHOLD,
        min_effect_probability: float = DEFAULT_MIN_EFFECT_PROBABILITY,
        seed: int = 0,
        leaf_sizes: Sequence[int] = DEFAULT_LEAF_SIZES,
        folds: int = DEFAULT_FOLDS,
        parameters: Parameters | None = None,
        skill: Skill | None = None,
        leaf_action_share: float | None = None,
        reaction: ReactionSetting | int | str = 0,
        rate_hz: float | None = None,
    ) -> None:
        if method not in METHODS:
            raise LearnError(f"method must be one of {', '.join(METHODS)}, not {method!r}")
        if not 0.0 <= overlap <= 1.0:
            raise LearnError(f"overlap must lie in [0, 1], not {overlap}")
        if not 0.0 <= effect_threshold < 1.0:
            raise LearnError(f"effect threshold must lie in [0, 1), not {effect_threshold}")
        self.goals = goals if isinstance(goals, GoalSet) else load_goals(goals)
        if leaf_action_share is None:
            leaf_action_share = self.goals.leaf_action_share
        if leaf_action_share is not None and not 0.0 < leaf_action_share <= 1.0:
            raise LearnError(f"leaf_action_share must lie in (0, 1], not {leaf_action_share}")
        self.leaf_action_share = leaf_action_share
        self.discretization = discretization
        self.method = method
        self.resources = resources
        self.overlap = overlap
        self.effect_threshold = effect_threshold
        self.min_effect_probability = min_effect_probability
        self.seed = seed
        self.leaf_sizes = tuple(leaf_sizes)
        self.folds = folds
        # Pi: given here, else the goals file's, else the paper's values (section 4)
        self.parameters = parameters or self.goals.parameters or Parameters()
        self.skill = skill
        try:
            if isinstance(reaction, ReactionSetting):
                self.reaction = reaction
            elif isinstance(reaction, int) and not isinstance(reaction, bool):
                self.reaction = parse_reaction(str(reaction))
            else:
                self.reaction = parse_reaction(str(reaction))
        except ReactionError as error:
            raise LearnError(str(error)) from None
        if rate_hz is not None and not (math.isfinite(rate_hz) and rate_hz > 0):
            raise LearnError(f"rate_hz must be a positive number, not {rate_hz}")
        self.rate_hz = rate_hz
        # the skill whose actions the network takes: the one given, else the paper's world's
        # (go_to_ball.yaml: walk, turn_left, turn_right with their Twists and resources)
        self._acting = paper_skill() if skill is None else skill
        # the paper's robot with ``resources`` (1: legs; 2: translation and rotation: the paper's
        # networks come out the same), any other action set with its skill file's resources
        self._resources, self._needs = resources_for(resources, self._acting)

    def fit(self, demonstrations: Sequence[Demonstration]) -> LearnResult:
        """Learn the network (and, with ``method="tree"``, the tree behaviour) from demonstrations.

        The six stages of the module's docstring, each timed in ``LearnResult.times``.

        Raises:
            LearnError: no demonstration pair to learn from.
        """
        clock = _StageClock()
        pairs = learning_pairs(demonstrations)
        self._check_percepts(pairs.percept_names)
        self._check_actions(pairs)
        if len(pairs.pair_actions) == 0:
            raise LearnError("no demonstration pairs: every demonstration is empty or idle")
        clock.lap("pairs")
        reaction = self._reaction(demonstrations, pairs)
        if not reaction.is_zero:
            step_reactions = np.asarray(reaction.steps, dtype=np.int64)[pairs.groups[pairs.step_rows]]
            pairs = replace(pairs, seen_rows=seen_rows(pairs.step_rows, pairs.first_rows, step_reactions))
        clock.lap("reaction")
        discretization = self._discretize(pairs)
        clock.lap("discretize")
        vocabulary, states = self._fuzzify(discretization, pairs)
        clock.lap("fuzzy")
        specs, trees = self._module_specs(pairs, vocabulary, states)
        clock.lap("modules")
        propositions, preconditions = self._propositions(vocabulary, specs)
        modules, support = self._competence_modules(pairs, states, specs, preconditions, propositions)
        clock.lap("effects")
        source = self._source(discretization, demonstrations, pairs)
        if not (reaction.is_zero and not reaction.estimated):
            # only then: a network learned as before (--reaction 0) keeps its file bit for bit
            source["reaction"] = reaction.to_source()
        network = self._network(propositions, modules, source, pairs.percept_names)
        links = link_counts(network)
        clock.lap("network")
        learned_tree = _learned_tree(trees, vocabulary, source)
        stats = _stats(len(demonstrations), pairs, vocabulary, network, support, links, trees)
        stats["reaction"] = reaction
        return LearnResult(network, learned_tree, discretization, vocabulary, stats, clock.times)

    def rate_of(self, demonstrations: Sequence[Demonstration]) -> float:
        """The rate (Hz) the demonstrations were given at: ``rate_hz`` as given, else
        :func:`demonstration_rate` (their metadata, else their skill's step rate, else 5 Hz)."""
        if self.rate_hz is not None:
            return self.rate_hz
        return demonstration_rate(demonstrations, self.skill)

    def _reaction(self, demonstrations: Sequence[Demonstration], pairs: LearningPairs) -> Reaction:
        """Stage 1b: the reaction of every demonstration, given or estimated from them."""
        rate = self.rate_of(demonstrations)
        if not self.reaction.auto:
            try:
                steps = self.reaction.given_steps(rate)
            except ReactionError as error:
                raise LearnError(str(error)) from None
            return given_reaction(len(demonstrations), steps, rate)
        columns = [index for index, name in enumerate(pairs.percept_names) if name in self.goals.percepts]
        step_groups = pairs.groups[pairs.step_rows]
        estimated = estimate_reaction(
            pairs.percepts,
            pairs.step_rows,
            pairs.first_rows,
            step_groups,
            pairs.step_labels,
            len(demonstrations),
            columns=columns,
            rate_hz=rate,
        )
        # ebn replay estimates again over the same percepts (the goals', not all the network's)
        return replace(estimated, percepts=tuple(pairs.percept_names[index] for index in columns))

    def _check_percepts(self, names: tuple[str, ...]) -> None:
        """The demonstrations' percepts must be the skill's, and cover what the goals read.

        Without a skill the network takes the demonstrations' percept names (the paper's, or those
        of a skill they were read with); nothing is ever labelled with names it does not have.
        """
        perceived = ", ".join(names)
        if self.skill is not None and names != self.skill.percept_names:
            raise LearnError(
                f"{self.skill.source}: the skill perceives {', '.join(self.skill.percept_names)}, the "
                f"demonstrations {perceived} (read them with this skill: ebn learn --skill)"
            )
        for proposition in self.goals.propositions:
            if proposition.membership is not None and proposition.membership.percept not in names:
                raise LearnError(
                    f"{self.goals.source}: goal proposition {proposition.name} reads percept "
                    f"{proposition.membership.percept}, which the demonstrations do not have ({perceived})"
                )
        if not any(percept in names for percept in self.goals.percepts):
            raise LearnError(
                f"{self.goals.source}: percepts {', '.join(self.goals.percepts)}: none of them is among "
                f"the demonstrations' percepts ({perceived})"
            )

    def _check_actions(self, pairs: LearningPairs) -> None:
        """Every action the demonstrations take must be the skill's (without one: the paper's)."""
        taken = sorted(set(pairs.pair_actions.tolist()))
        other = [action for action in taken if action not in self._acting.action_names]
        if not other:
            return
        if self.skill is None:
            raise LearnError(
                f"the demonstrations take actions {', '.join(other)}, which only a skill file declares "
                "(their Twists and resources): learn them with that skill (ebn learn --skill)"
            )
        declared = ", ".join(self.skill.action_names)
        raise LearnError(
            f"{self.skill.source}: the demonstrations take action {other[0]}, which the skill "
            f"{self.skill.name} does not declare (its actions: {declared})"
        )

    def _discretize(self, pairs: LearningPairs) -> Discretization:
        """Stage 2: the intervals of each percept the goals file names as the skill's."""
        if isinstance(self.discretization, Discretization):
            found = self.discretization
        elif str(self.discretization) == MDLP:
            found = mdlp_discretization(
                pairs.percepts[pairs.seen_rows],
                np.asarray(pairs.step_labels),
                percept_names=pairs.percept_names,
            )
        else:
            found = load_discretization(self.discretization, percept_names=pairs.percept_names)
        # Only the percepts the goals file says the skill depends on are split.
        kept = tuple(
            entry if entry.percept in self.goals.percepts else PerceptIntervals(entry.percept, ())
            for entry in found.percepts
        )
        return replace(found, percepts=kept)

    def _fuzzify(
        self, discretization: Discretization, pairs: LearningPairs
    ) -> tuple[FuzzyVocabulary, npt.NDArray[np.int64]]:
        """Stage 3: the propositions of the intervals, and the state l_t of every row."""
        step_percepts = pairs.percepts[pairs.seen_rows]
        spans = {
            name: (float(np.nanmin(step_percepts[:, index])), float(np.nanmax(step_percepts[:, index])))
            for index, name in enumerate(pairs.percept_names)
        }
        vocabulary = fuzzify(discretization, self.overlap, spans, percept_names=pairs.percept_names)
        return vocabulary, vocabulary.state(pairs.percepts)

    def _module_specs(
        self, pairs: LearningPairs, vocabulary: FuzzyVocabulary, states: npt.NDArray[np.int64]
    ) -> tuple[list[_ModuleSpec], list[FittedTree]]:
        """Stage 4: the modules' actions and state ranges (and the fitted trees, for ``tree``)."""
        if self.method == TREE:
            return self._tree_specs(pairs, states, [fuzzy.count for fuzzy in vocabulary.percepts])
        return self._trivial_specs(pairs, states), []

    def _tree_specs(
        self, pairs: LearningPairs, states: npt.NDArray[np.int64], sizes: list[int]
    ) -> tuple[list[_ModuleSpec], list[FittedTree]]:
        """One tree per resource problem; each path to a leaf with an action is one module."""
        step_states = states[pairs.seen_rows]
        step_groups = pairs.groups[pairs.step_rows]
        problems: list[tuple[str, npt.NDArray[np.int64], npt.NDArray[np.int64], list[str]]] = []
        if len(self._resources) > 1:
            # one tree per resource, over the action that used it in each step (the paper's robot
            # with two: walk or not on translation, a turn or not on rotation)
            for used in self._resources:
                labels = [
                    next((a for a in actions if used.name in self._needs.get(a, {})), NO_ACTION)
                    for actions in pairs.step_actions
                ]
                problems.append((used.name, step_states, step_groups, labels))
        else:  # one resource: one tree over every pair's action
            problems.append(
                (
                    self._resources[0].name,
                    step_states[pairs.pair_steps],
                    step_groups[pairs.pair_steps],
                    list(pairs.pair_actions),
                )
            )
        specs: list[_ModuleSpec] = []
        trees: list[FittedTree] = []
        for resource, problem_states, problem_groups, labels in problems:
            fitted = fit_tree(
                problem_states,
                labels,
                problem_groups,
                seed=self.seed,
                leaf_sizes=self.leaf_sizes,
                folds=self.folds,
                resource=resource,
            )
            trees.append(fitted)
            for path in fitted.paths(sizes):
                for label in _leaf_actions(path.leaf, self.leaf_action_share):
                    specs.append(_ModuleSpec(label, path.ranges, path.leaf.weight))
        return specs, trees

    @staticmethod
    def _trivial_specs(pairs: LearningPairs, states: npt.NDArray[np.int64]) -> list[_ModuleSpec]:
        """One module per distinct (state, action) of the pairs (the paper's trivial network)."""
        pair_states = states[pairs.seen_rows][pairs.pair_steps]
        if len(pairs.pair_actions) == 0:
            return []
        actions, action_codes = np.unique(pairs.pair_actions, return_inverse=True)
        keys = np.concatenate([pair_states, action_codes[:, None]], axis=1)
        # Distinct (state, action) in order of first appearance: the paper's "each occurrence of a
        # new combination" and a stable module order.
        unique, first, counts = np.unique(keys, axis=0, return_index=True, return_counts=True)
        order = np.argsort(first, kind="stable")
        return [
            _ModuleSpec(
                str(actions[unique[index, -1]]),
                tuple((int(value), int(value)) for value in unique[index, :-1]),
                float(counts[index]),
            )
            for index in order
        ]

    def _propositions(
        self, vocabulary: FuzzyVocabulary, specs: Sequence[_ModuleSpec]
    ) -> tuple[tuple[Proposition, ...], list[tuple[Proposition, ...]]]:
        """Stage 5a: each module's precondition, and the network's propositions in vocabulary order.

        The precondition of a module has, per split percept whose range is narrower than all of
        it, the one proposition of that range (an interval or a union of adjacent intervals). The
        network's propositions are the ones some precondition uses (percept by percept, intervals
        ascending), then the goal propositions.
        """
        preconditions = [
            tuple(
                fuzzy.range_proposition(low, high)
                for fuzzy, (low, high) in zip(vocabulary.percepts, spec.ranges, strict=True)
                if (low, high) != (0, fuzzy.count - 1)
            )
            for spec in specs
        ]
        used: dict[str, Proposition] = {}
        for precondition in preconditions:
            for proposition in precondition:
                used.setdefault(proposition.name, proposition)
        ordered = sorted(
            used.values(),
            key=lambda p: (
                vocabulary.percept_names.index(p.membership.percept) if p.membership else 99,
                p.membership.b if p.membership else 0.0,
                p.membership.c if p.membership else 0.0,
            ),
        )
        goal_names = {proposition.name for proposition in self.goals.propositions}
        clashes = sorted(goal_names & set(used))
        if clashes:
            raise LearnError(f"goal propositions clash with learned ones: {', '.join(clashes)}")
        return tuple(ordered) + self.goals.propositions, preconditions

    def _competence_modules(
        self,
        pairs: LearningPairs,
        states: npt.NDArray[np.int64],
        specs: Sequence[_ModuleSpec],
        preconditions: Sequence[tuple[Proposition, ...]],
        propositions: tuple[Proposition, ...],
    ) -> tuple[list[CompetenceModule], dict[str, int]]:
        """Stage 5b: T over the propositions, and each module with its effects over its pairs D_k.

        Returns the modules and the number of pairs behind each (its support), by module name.
        """
        truth = TruthFunction(propositions, pairs.percept_names)(pairs.percepts)
        found = transitions(truth, pairs.step_rows, pairs.last_rows, self.effect_threshold)
        names = [proposition.name for proposition in propositions]
        # D_k: the pairs of k's action whose state matches k's precondition, in the state the robot
        # was in when the command moved it (what the robot did: the network, too, acts on the
        # state it is in); with a reaction the precondition itself came from what the teacher saw
        pair_states = states[pairs.step_rows][pairs.pair_steps]
        needs = self._needs
        modules: list[CompetenceModule] = []
        support: dict[str, int] = {}
        counters: dict[str, int] = {}
        exact = _pairs_by_state(pairs, pair_states, specs)
        for spec, precondition in zip(specs, preconditions, strict=True):
            if spec.action not in needs:
                raise LearnError(
                    f"the demonstrations hold action {spec.action!r}, which the skill does not declare"
                )
            members: npt.NDArray[np.bool_] | npt.NDArray[np.int64]
            if exact is not None and all(low == high for low, high in spec.ranges):
                key = (spec.action, tuple(low for low, _ in spec.ranges))
                members = exact.get(key, np.zeros(0, dtype=np.int64))
            else:
                members = pairs.pair_actions == spec.action
                for column, (low, high) in enumerate(spec.ranges):
                    members &= (pair_states[:, column] >= low) & (pair_states[:, column] <= high)
            rise, fall, size = effect_probabilities(found, pairs.pair_steps, members)
            counters[spec.action] = counters.get(spec.action, 0) + 1
            module = CompetenceModule(
                f"{spec.action}_{counters[spec.action]}",
                tuple(Literal(proposition.name) for proposition in precondition),
                spec.action,
                effects_of(rise, fall, names, min_probability=self.min_effect_probability),
                dict(needs[spec.action]),
            )
            modules.append(module)
            support[module.name] = size
        return modules, support

    def _source(
        self, discretization: Discretization, demonstrations: Sequence[Demonstration], pairs: LearningPairs
    ) -> dict[str, Any]:
        """Stage 6a: how the network was learned, stored in its file."""
        source = {
            "learner": "ebn learn",
            "method": self.method,
            "discretization": (
                discretization.method
                if isinstance(self.discretization, Discretization)
                else str(self.discretization)
            ),
            "goals": self.goals.source,
            "resources": len(self._resources),
            "overlap": self.overlap,
            "effect_threshold": self.effect_threshold,
            "min_effect_probability": self.min_effect_probability,
            "seed": self.seed,
            "demonstrations": len(demonstrations),
            "steps": pairs.steps,
            "idle_steps": pairs.steps - len(pairs.step_rows),
            "pairs": len(pairs.pair_actions),
            "skills": sorted({demonstration.skill for demonstration in demonstrations}),
        }
        if self.leaf_action_share is not None:  # only then: the paper's files stay as they were
            source["leaf_action_share"] = self.leaf_action_share
        return source

    def _network(
        self,
        propositions: tuple[Proposition, ...],
        modules: Sequence[CompetenceModule],
        source: dict[str, Any],
        percept_names: tuple[str, ...],
    ) -> Network:
        """Stage 6b: the network over the demonstrations' percepts and the skill's actions: the
        goals file's goals, the resources, the parameters Pi, and the skill file it was learned
        with (none given: none recorded, and the file maps back to the paper's world's shipped
        skill by its percepts, :func:`ebn_core.skills.paper.network_skill`)."""
        return Network(
            propositions,
            self.goals.goals,
            tuple(modules),
            self._resources,
            self.parameters,
            source,
            percept_names=percept_names,
            action_names=self._acting.action_names,
            skill=None if self.skill is None else dict(self.skill.document),
        )


def _pairs_by_state(
    pairs: LearningPairs, pair_states: npt.NDArray[np.int64], specs: Sequence[_ModuleSpec]
) -> dict[tuple[str, tuple[int, ...]], npt.NDArray[np.int64]] | None:
    """The pairs of each distinct (action, state), their indices ascending; None when no module
    fixes every percept to one interval (a tree's seldom do, every trivial module does).

    The pairs of such a module are exactly those of its action and state: looked up here instead
    of compared with every pair, which for a trivial network's thousands of modules was most of
    a fit (36 of 40 s at 60 striker demonstrations).
    """
    if not any(all(low == high for low, high in spec.ranges) for spec in specs) or not len(pair_states):
        return None
    actions, action_codes = np.unique(pairs.pair_actions, return_inverse=True)
    keys = np.concatenate([pair_states, action_codes.reshape(-1, 1)], axis=1)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    order = np.argsort(inverse, kind="stable")  # ascending pair indices within each key
    bounds = np.cumsum(np.bincount(inverse, minlength=len(unique)))[:-1]
    return {
        (str(actions[row[-1]]), tuple(int(value) for value in row[:-1])): indices
        for row, indices in zip(unique.tolist(), np.split(order, bounds), strict=True)
    }


def _leaf_actions(leaf: Leaf, share: float | None) -> list[str]:
    """The actions of a leaf's modules: its label, and with ``share`` every action the teacher took
    in at least that share of the leaf's pairs (never "no action")."""
    labels = [leaf.label]
    if share is not None and leaf.weight > 0:
        labels += [
            label
            for label, count in leaf.counts.items()
            if label != leaf.label and count / leaf.weight >= share
        ]
    return [label for label in labels if label != NO_ACTION]


class _StageClock:
    """The time of each stage of a fit, lap by lap."""

    def __init__(self) -> None:
        self.times: dict[str, float] = {}
        self._last = time.perf_counter()

    def lap(self, stage: str) -> None:
        """The time since the previous lap is ``stage``'s."""
        now = time.perf_counter()
        self.times[stage] = now - self._last
        self._last = now


# How effects were chosen says nothing about the tree.
_NOT_TREE_SOURCE: Final = ("effect_threshold", "min_effect_probability", "leaf_action_share")


def _learned_tree(
    trees: Sequence[FittedTree], vocabulary: FuzzyVocabulary, source: dict[str, Any]
) -> LearnedTree | None:
    """The decision tree as a behaviour of its own (``tree`` method only)."""
    if not trees:
        return None
    return LearnedTree(
        tuple(fuzzy.intervals for fuzzy in vocabulary.percepts),
        tuple(trees),
        {key: value for key, value in source.items() if key not in _NOT_TREE_SOURCE},
        vocabulary.percept_names,
    )


def _stats(
    demonstrations: int,
    pairs: LearningPairs,
    vocabulary: FuzzyVocabulary,
    network: Network,
    support: dict[str, int],
    links: dict[str, int],
    trees: Sequence[FittedTree],
) -> dict[str, Any]:
    """What ``ebn learn`` reports about a fit: its data, propositions, modules, links and trees."""
    by_action: dict[str, int] = {}
    for module in network.modules:
        by_action[module.action] = by_action.get(module.action, 0) + 1
    return {
        "demonstrations": demonstrations,
        "steps": pairs.steps,  # every recorded command, as Demonstration.steps and ebn replay count
        "idle_steps": pairs.steps - len(pairs.step_rows),  # of which idle: no pair learned
        "pairs": len(pairs.pair_actions),
        "actions": {
            str(a): int(n) for a, n in zip(*np.unique(pairs.pair_actions, return_counts=True), strict=True)
        },
        "propositions": {
            fuzzy.percept: {
                "cuts": [round(cut, 3) for cut in fuzzy.intervals.cuts],
                "intervals": [p.name for p in fuzzy.propositions],
            }
            for fuzzy in vocabulary.percepts
        },
        "unsplit_percepts": [
            name for name in vocabulary.percept_names if vocabulary.for_percept(name) is None
        ],
        "network_propositions": len(network.propositions),
        "modules": len(network.modules),
        "modules_by_action": dict(sorted(by_action.items())),
        "module_support": support,
        "links": links,
        "trees": [
            {
                "resource": tree.resource,
                "leaves": tree.leaves(),
                "min_samples_leaf": tree.min_samples_leaf,
                "ccp_alpha": tree.ccp_alpha,
                "cv_accuracy": tree.cv_accuracy,
                "cv_folds": tree.cv_folds,
            }
            for tree in trees
        ],
    }
