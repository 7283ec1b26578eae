"""A person's reaction time, estimated from the demonstrations themselves (issue 21).

A person with a gamepad answers what they saw a moment ago: the command recorded at step t is
their answer to the percepts of step t - d, d steps before (PROTOCOL.md, "The person teacher").
The learner then learns the decision (tree, preconditions, actions) from what the person saw
(the percepts of t - d paired with command t) and the effects from what the robot did (command t
moved the robot from the state of t to the states after it: the recorded transition).

d is estimated per teacher folder (the demonstrations given together) and per demonstration:

- **state cells**: each percept the learner splits is cut into equal-frequency bins over the
  steps with a command, and a row's cell is its bin of each percept (NaN, "not seen", a bin of its
  own). The cells are the same for every shift, so shifts are compared on one footing.
- **the folder's policy at a pairing**: the command label most often given in each cell, counted
  over every *other* demonstration (leave one demonstration out: a demonstration's own steps never
  vote on how well it agrees).
- **the folder's estimate**: the shift s at which that policy, with every demonstration paired at
  s, agrees best with the commands, the shortest within :data:`FOLDER_TOLERANCE` (or the
  agreement's noise, :data:`FOLDER_NOISE`) of the best (a
  cheap stand-in for the grouped cross-validated tree accuracy the issue found to peak at the true
  d); it starts the rounds below.
- **per demonstration**: the shift at which its commands are most likely under the folder's
  policy (learned with every other demonstration at its current estimate; the cell here also
  holds the command given just before, so a person's own repeated commands do not pass for lag)
  and under its own counts of each percept's bins (its own heading tolerance, which the folder's
  policy blurs: :func:`own_consistency`), times a prior from the share of the folder's
  demonstrations at each shift so far (:data:`PRIOR_CAP`; empirical Bayes: a folder of scripted
  demonstrations keeps them at 0, a person's 1-2 steps are not pulled to one value). Three rounds, each
  learning the policy with every demonstration at its own estimate. A demonstration with fewer
  than :data:`MIN_STEPS` commands gets the folder's estimate, the most frequent of the others'.
- **several teachers in one folder** (a person beside the scripted teacher, or two people): the
  rounds start from the folder's d, and the prior then holds a minority at the majority's d. The
  same rounds started from a flat prior are taken when they find a group the first start left
  almost empty and the folder's policy then agrees better (:data:`MIXED_EMPTY`); the estimate
  says so (``Reaction.mixed``, a line under it).

Everything is counting (``numpy.bincount`` over cells and labels): no seed, no fit, and the cost
is a few passes over the steps per shift (measured in the README's ``ebn learn`` section).
Nothing recorded is changed: the estimate changes only which percept row the learner pairs with
each command.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.io.wire import REALTIME_RATE_KEY
from ebn_core.worlds.demonstration import Demonstration

AUTO: Final = "auto"
# The searched shifts 0 .. MAX_STEPS: a person at 10 Hz reacting within 0.6 s (PROTOCOL.md's
# person teacher: 1-2 steps at 5 Hz, 2-3 at 10 Hz).
MAX_STEPS: Final = 6
# The largest reaction --reaction accepts (in steps, or seconds at the demonstrations' rate).
MAX_GIVEN_STEPS: Final = 20
BINS: Final = 12
# Fewer commands than this and a demonstration's own estimate is noise: it takes the folder's.
MIN_STEPS: Final = 12
# The prior's pseudo-count per shift (added to the demonstrations at each shift before sharing);
# shares at or above PRIOR_CAP count alike (no pull between the shifts many of the folder's
# demonstrations share: a person's 1 and 2 steps), a rarer shift is penalised by
# (share / PRIOR_CAP) ** PRIOR_POWER, so a demonstration leaves what most share only on clear
# evidence. Measured, per-demonstration right (docs/reaction_measure.py; experiment 1 at 10 / 30 /
# 90 demonstrations over 20 / 10 / 10 recording seeds, the striker at 60 over 7), person then
# scripted teacher: power 1 uncapped 96.0 / 95.3 / 96.8 %, 99.0 / 100 / 99.9 %, striker 91.0 %,
# 89.5 %; power 3 capped at 0.2: 97.5 / 97.3 / 96.9 %, 99.5 / 100 / 100 %, striker 93.3 %, 96.4 %.
PRIOR_COUNT: Final = 0.5
PRIOR_POWER: Final = 3.0
PRIOR_CAP: Final = 0.2
# The folder's first estimate is the shortest shift whose leave-one-out agreement is within this
# of the best: a reaction is claimed on clear evidence. Measured (as above): 0 -> 0.005, striker
# scripted teacher 96.4 -> 100 % (one folder of 7 had started at 1 step: 0.782 against 0.780 at
# 0, and kept 15 of its 60 demonstrations there), striker person 93.3 -> 93.6 %, experiment 1 the
# same.
FOLDER_TOLERANCE: Final = 0.005
# ... and at least this over the square root of the steps it was counted on (the agreement's noise
# in a small folder). Measured, per-demonstration right over 20 recording seeds, scripted teacher:
# 0 -> 0.5: 3 demonstrations 70 -> 75 %, 5: 60 -> 85 %, striker 10: 91 -> 93 %; person at 3: 87 ->
# 77 %; 10 demonstrations and more the same.
FOLDER_NOISE: Final = 0.5
# A folder of several teachers: the rounds started from a flat prior are taken when they put at
# least PRIOR_CAP of the demonstrations at a shift where the folder's start has fewer than
# PRIOR_CAP * MIXED_EMPTY, and agree better by the agreement's noise (estimate_reaction).
# Measured per-demonstration right, experiment 1, person teacher's first N beside the scripted
# teacher's (other seeds, other situations), 10 recording seeds, before -> after:
# 20 + 20 47.5 -> 83.5 %, 30 + 10 73.8 -> 75.8 %, 10 + 30 22.8 -> 74.2 %, 45 + 45 50.1 -> 75.4 %;
# one teacher's folders (as FOLDER_NOISE's): person 5 / 10 / 30 / 90 84.0 / 86.5 / 96.7 / 96.9 ->
# 84.0 / 89.5 / 96.7 / 96.9 %, scripted 80.0 / 100 / 100 / 100 -> 82.0 / 98.0 / 100 / 100 %.
# Without the share condition (agreement alone) the scripted 90 fell to 98.9 %.
MIXED_EMPTY: Final = 0.25
# From the second round on, a shift with a share of the folder's demonstrations below RARE_SHARE
# costs RARE_MARGIN nats per command of the demonstration besides the prior: the prior's penalty
# does not grow with a demonstration's length, so one long scripted demonstration (striker,
# recording seed 1, 364 commands) had left 0 on a chance gain of 24 nats at 1 step, and a few such
# moves changed result rows. Measured (docs/reaction_measure.py; README "A person reacts late"):
# the striker's scripted teacher at 240, seeds 1-3, 719 -> 720 of 720 at 0; the person teacher's
# and exp1's scripted teacher's the same at 0.03, 0.05 and 0.1.
RARE_MARGIN: Final = 0.05
RARE_SHARE: Final = PRIOR_CAP * MIXED_EMPTY
# Fewer demonstrations than this and the estimate is said to be uncertain (docs/reaction_measure.py,
# 20 recording seeds, on main at ef4b3c6: of 3 / 5 experiment 1 demonstrations 71.7 / 84.0 % of the
# person teacher's and 65.0 / 82.0 % of the scripted teacher's are found at their true d).
FEW_DEMONSTRATIONS: Final = 10
ROUNDS: Final = 3
SMOOTHING: Final = 1.0  # add-one: a cell no other demonstration visited says nothing
# A demonstration's consistency with its own percepts (:func:`own_consistency`): bins per percept,
# smoothing, and its weight beside the folder's policy. Measured (docs/reaction_measure.py, 3
# recording seeds): striker person 82 -> 91 %, scripted 82 -> 92 %; experiment 1 unchanged.
OWN_BINS: Final = 10
OWN_SMOOTHING: Final = 0.5
OWN_WEIGHT: Final = 0.3
# "Demonstrations disagree widely": more than this share is more than one step from the folder's.
WIDE_SHARE: Final = 0.25
# The rate a person teaches the paper's world at in the quickstart (PROTOCOL.md) when neither the
# demonstrations nor a skill file say.
DEFAULT_RATE_HZ: Final = 5.0
# the demonstrations' metadata key: a real-time sim's rate, from its bags
RATE_KEY: Final = REALTIME_RATE_KEY


class ReactionError(ValueError):
    """A --reaction value that cannot be used (the message says why)."""


# --rate's accepted range (Hz): a finite rate a demonstration can be given at (inf gave "0 s at inf
# Hz" and a network file that could not be written; 1e-9 Hz "1e+09 s")
RATE_RANGE_HZ: Final = (0.01, 10_000.0)


def rate_problem(rate: float) -> str | None:
    """Why ``--rate`` cannot be used (one line), or None."""
    low, high = RATE_RANGE_HZ
    if not (math.isfinite(rate) and low <= rate <= high):
        return f"--rate: {rate:g} Hz must be a number of Hz in {low:g}..{high:g}"
    return None


@dataclass(frozen=True)
class ReactionSetting:
    """What ``--reaction`` asked for: ``auto``, a number of steps, or seconds."""

    auto: bool = False
    steps: int | None = None
    seconds: float | None = None

    def given_steps(self, rate_hz: float) -> int:
        """The steps of a given reaction at ``rate_hz`` (seconds rounded to the nearest step)."""
        if self.steps is not None:
            steps = self.steps
        else:
            assert self.seconds is not None
            steps = round(self.seconds * rate_hz)
        if not 0 <= steps <= MAX_GIVEN_STEPS:
            raise ReactionError(
                f"--reaction: {self.text()} is {steps} steps at {rate_hz:g} Hz; it must lie in "
                f"0..{MAX_GIVEN_STEPS} steps"
            )
        return steps

    def text(self) -> str:
        """The setting as ``--reaction`` takes it."""
        if self.auto:
            return AUTO
        return str(self.steps) if self.steps is not None else f"{self.seconds:g}s"


TODAY: Final = ReactionSetting(steps=0)


def parse_reaction(text: str) -> ReactionSetting:
    """``auto``, STEPS (an integer: ``0`` is the pairing as recorded) or SECONDS (``0.3``, ``0.3s``).

    Raises:
        ReactionError: anything else, or a value outside the accepted range.
    """
    value = text.strip().lower()
    if value == AUTO:
        return ReactionSetting(auto=True)
    if re.fullmatch(r"\d+", value):
        steps = int(value)
        if steps > MAX_GIVEN_STEPS:
            raise ReactionError(f"--reaction: {text} steps is out of range 0..{MAX_GIVEN_STEPS}")
        return ReactionSetting(steps=steps)
    match = re.fullmatch(r"(\d+\.\d*|\.\d+|\d+)\s*s?", value)
    if match and (value.endswith("s") or "." in value):
        seconds = float(match.group(1))
        if not math.isfinite(seconds) or seconds > MAX_GIVEN_STEPS:
            raise ReactionError(f"--reaction: {text.strip()} is out of range (at most {MAX_GIVEN_STEPS} s)")
        return ReactionSetting(seconds=seconds)
    raise ReactionError(
        f"--reaction: {text!r} is not 'auto', a number of steps (0, 1, 2 ...) or seconds (0.3s)"
    )


@dataclass(frozen=True)
class Reaction:
    """The reaction (in steps) of every demonstration, and how it came about.

    ``steps[i]`` is demonstration i's d: its command of step t is paired with its percepts of
    step max(0, t - d). ``folder`` is the folder's d; ``scores[s]`` the folder's leave-one-out
    agreement at shift s (empty when the reaction was given, not estimated).
    """

    steps: tuple[int, ...]
    folder: int
    estimated: bool
    rate_hz: float
    searched: int = MAX_STEPS
    scores: tuple[float, ...] = ()
    short: int = 0  # demonstrations too short for an estimate of their own (given the folder's)
    # the demonstrations fall into groups far apart (several teachers): found from a flat start
    mixed: bool = False
    # the percepts whose cells the estimate counted (ebn learn's: the goals'; ebn replay reuses them)
    percepts: tuple[str, ...] = ()
    # most demonstrations too short for their own estimate, and the folder's agreement as good
    # (within its noise) at these other shifts: the folder's d rests on nothing better
    alike: tuple[int, ...] = ()

    @property
    def is_zero(self) -> bool:
        """True when every command is paired with the step it was recorded in (today's pairing)."""
        return not any(self.steps)

    @property
    def at_edge(self) -> bool:
        """The folder's estimate is the largest shift searched: the true reaction may be longer."""
        return self.estimated and self.folder >= self.searched

    @property
    def wide(self) -> bool:
        """The demonstrations disagree widely: many lie more than a step from the folder's d."""
        if not self.estimated or not self.steps:
            return False
        far = sum(1 for d in self.steps if abs(d - self.folder) > 1)
        return far / len(self.steps) > WIDE_SHARE

    def histogram(self) -> dict[int, int]:
        """How many demonstrations have each reaction, by steps ascending."""
        return dict(sorted(Counter(self.steps).items()))

    def summary(self) -> str:
        """The line ``ebn learn`` prints: "reaction: 1 step, 0.2 s at 5 Hz, from 10 demonstrations;
        per demonstration 1 x7, 2 x3"."""
        unit = "step" if self.folder == 1 else "steps"
        how = f"from {len(self.steps)} demonstrations" if self.estimated else "given (--reaction)"
        seconds = self.folder / self.rate_hz
        line = f"reaction: {self.folder} {unit}, {seconds:.2g} s at {self.rate_hz:g} Hz, {how}"
        if self.estimated:
            line += "; per demonstration " + ", ".join(f"{d} x{n}" for d, n in self.histogram().items())
        return line

    def warnings(self) -> list[str]:
        """What the estimate must not hide: short demonstrations, an estimate at the edge of the
        searched range, demonstrations that disagree widely."""
        found = []
        if self.estimated and 0 < len(self.steps) < FEW_DEMONSTRATIONS:
            found.append(
                f"reaction: from {len(self.steps)} demonstrations the estimate is uncertain (measured: "
                "of 3-5 demonstrations 65-84 % are found at their true d); give it with "
                "--reaction STEPS if you know it"
            )
        if self.short:
            found.append(
                f"reaction: {self.short} demonstration(s) with fewer than {MIN_STEPS} commands take the "
                f"folder's estimate ({self.folder} steps)"
            )
        if self.alike:
            shifts = " or ".join(str(d) for d in self.alike)
            found.append(
                f"reaction: most demonstrations are too short for their own estimate and the folder's "
                f"agreement is as good at {shifts} steps as at {self.folder} (0..{self.searched}: "
                + ", ".join(f"{score:.3f}" for score in self.scores)
                + "): the folder's estimate is uncertain; give it with --reaction STEPS if you know it"
            )
        if self.at_edge:
            found.append(
                f"reaction: the estimate {self.folder} steps is the largest searched (0..{self.searched}): "
                "the person may react later still; give it with --reaction STEPS"
            )
        if self.mixed:
            found.append(
                "reaction: the demonstrations fall into groups (per demonstration "
                + ", ".join(f"{d} x{n}" for d, n in self.histogram().items())
                + "): several teachers in one folder? each is paired at its own estimate; learn each "
                "teacher's folder apart, or give --reaction, if you know them"
            )
        elif self.wide:
            found.append(
                "reaction: the demonstrations disagree widely (per demonstration "
                + ", ".join(f"{d} x{n}" for d, n in self.histogram().items())
                + "): several people, or commands that do not follow the percepts"
            )
        return found

    def to_source(self) -> dict[str, Any]:
        """What the network file's ``source.reaction`` records."""
        entry: dict[str, Any] = {
            "steps": self.folder,
            "seconds": round(self.folder / self.rate_hz, 4),
            "rate_hz": self.rate_hz,
            "estimated": self.estimated,
        }
        if self.estimated:
            entry["per_demonstration"] = {str(d): n for d, n in self.histogram().items()}
            entry["searched"] = self.searched
            entry["scores"] = [round(score, 4) for score in self.scores]
            if self.short:
                entry["short"] = self.short
            if self.mixed:
                entry["mixed"] = True
            if self.percepts:
                entry["percepts"] = list(self.percepts)
        return entry


def given_reaction(count: int, steps: int, rate_hz: float) -> Reaction:
    """Every one of ``count`` demonstrations paired at ``steps`` (``--reaction STEPS``)."""
    return Reaction((steps,) * count, steps, False, rate_hz)


def seen_rows(
    step_rows: npt.NDArray[np.int64], first_rows: npt.NDArray[np.int64], reactions: npt.NDArray[np.int64]
) -> npt.NDArray[np.int64]:
    """The row each step's command answers: ``d`` rows before, never before its demonstration's
    first row (the person saw the first percepts while fewer existed)."""
    return np.maximum(step_rows - reactions, first_rows).astype(np.int64)


def percept_bins(
    percepts: npt.NDArray[np.float64], step_rows: npt.NDArray[np.int64], column: int, bins: int
) -> tuple[npt.NDArray[np.int64], int]:
    """Each row's equal-frequency bin (over the steps) of one column, NaN a bin of its own; and
    how many bins there are."""
    values = percepts[:, column]
    stepped = values[step_rows]
    stepped = stepped[np.isfinite(stepped)]
    if len(stepped) == 0:
        return np.zeros(len(values), dtype=np.int64), 1
    edges = np.unique(np.quantile(stepped, np.linspace(0.0, 1.0, bins + 1)[1:-1]))
    code = np.searchsorted(edges, values, side="right")
    code[~np.isfinite(values)] = len(edges) + 1
    return code.astype(np.int64), len(edges) + 2


def state_cells(
    percepts: npt.NDArray[np.float64],
    step_rows: npt.NDArray[np.int64],
    columns: Sequence[int],
    bins: int = BINS,
) -> npt.NDArray[np.int64]:
    """Each row's cell: its equal-frequency bin (over the steps) of every column, NaN a bin of its own."""
    codes = np.zeros(len(percepts), dtype=np.int64)
    for column in columns:
        code, count = percept_bins(percepts, step_rows, column, bins)
        codes = codes * count + code
    return np.unique(codes, return_inverse=True)[1].reshape(-1).astype(np.int64)


class _Votes:
    """Command counts per cell, overall and per demonstration (to leave one demonstration out)."""

    def __init__(
        self,
        cells: npt.NDArray[np.int64],
        labels: npt.NDArray[np.int64],
        groups: npt.NDArray[np.int64],
        n_cells: int,
        n_labels: int,
    ) -> None:
        self.n_cells = n_cells
        self.n_labels = n_labels
        self.total = np.bincount(cells * n_labels + labels, minlength=n_cells * n_labels).reshape(
            n_cells, n_labels
        )
        keys = groups * n_cells + cells
        self.keys, inverse = np.unique(keys, return_inverse=True)
        self.own = np.bincount(
            inverse.reshape(-1) * n_labels + labels, minlength=len(self.keys) * n_labels
        ).reshape(len(self.keys), n_labels)
        self.total_sums = self.total.sum(axis=1)
        self.own_sums = self.own.sum(axis=1)

    def agrees(
        self, cells: npt.NDArray[np.int64], labels: npt.NDArray[np.int64], groups: npt.NDArray[np.int64]
    ) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """Per step: does the other demonstrations' majority of its cell give its label; and did
        the other demonstrations vote there at all."""
        others = self.total[cells].copy()
        keys = groups * self.n_cells + cells
        where = np.searchsorted(self.keys, keys)
        where = np.minimum(where, len(self.keys) - 1)
        found = self.keys[where] == keys
        others[found] -= self.own[where[found]]
        voted = others.sum(axis=1) > 0
        return (np.argmax(others, axis=1) == labels) & voted, voted

    def log_likelihood(
        self, cells: npt.NDArray[np.int64], labels: npt.NDArray[np.int64], groups: npt.NDArray[np.int64]
    ) -> npt.NDArray[np.float64]:
        """Per step: the log-probability of its label under the other demonstrations' counts of its
        cell (add-one smoothing: a cell nobody else visited says nothing, log 1/labels)."""
        # only the step's label and the cell's sum are needed: no (steps, labels) array
        chosen = self.total.ravel()[cells * self.n_labels + labels]
        summed = self.total_sums[cells]
        keys = groups * self.n_cells + cells
        where = np.minimum(np.searchsorted(self.keys, keys), len(self.keys) - 1)
        found = self.keys[where] == keys
        chosen[found] -= self.own.ravel()[where[found] * self.n_labels + labels[found]]
        summed[found] -= self.own_sums[where[found]]
        return np.log((chosen + SMOOTHING) / (summed + SMOOTHING * self.n_labels))


def own_consistency(
    codes: Sequence[tuple[npt.NDArray[np.int64], int]],
    shifted_rows: Sequence[npt.NDArray[np.int64]],
    labels: npt.NDArray[np.int64],
    groups: npt.NDArray[np.int64],
    demonstrations: int,
    n_labels: int,
) -> npt.NDArray[np.float64]:
    """How consistently each demonstration's commands follow its own percepts at each shift:
    per percept, the log-likelihood of the commands under the demonstration's own command counts
    in each of the percept's bins (add-half smoothing), summed over the percepts.

    The folder's policy blurs what differs between demonstrations (each person's, or each scripted
    episode's, heading tolerance): a demonstration that stops turning later than the folder looks
    as if it reacted later. Its own counts carry its own thresholds. The shifted rows are the same
    rows at every shift, so every shift's model has the same cells: the scores compare fairly.
    """
    scores = np.zeros((demonstrations, len(shifted_rows)))
    for s, rows in enumerate(shifted_rows):
        for code, count in codes:
            key = (groups * count + code[rows]) * n_labels + labels
            counts = np.bincount(key, minlength=demonstrations * count * n_labels).reshape(
                demonstrations, count, n_labels
            )
            totals = counts.sum(axis=2, keepdims=True)
            logs = np.log((counts + OWN_SMOOTHING) / (totals + OWN_SMOOTHING * n_labels))
            scores[:, s] += (counts * logs).sum(axis=(1, 2))
    return scores


def estimate_reaction(
    percepts: npt.NDArray[np.float64],
    step_rows: npt.NDArray[np.int64],
    first_rows: npt.NDArray[np.int64],
    step_groups: npt.NDArray[np.int64],
    step_labels: Sequence[str] | npt.NDArray[np.str_],
    demonstrations: int,
    *,
    columns: Sequence[int],
    rate_hz: float = DEFAULT_RATE_HZ,
    max_steps: int = MAX_STEPS,
    bins: int | None = None,
) -> Reaction:
    """The reaction of each demonstration and of the folder (the module docstring says how).

    Args:
        percepts: every percept row of every demonstration.
        step_rows: the row of each step with a command (idle steps left out).
        first_rows: the first row of each step's demonstration.
        step_groups: the demonstration index of each step.
        step_labels: each step's command label.
        demonstrations: how many demonstrations (the largest group + 1, or more).
        columns: the percept columns the learner splits (the cells are made of them).
        rate_hz: the rate the demonstrations were given at (for the seconds reported).
        max_steps: the largest shift searched.
        bins: equal-frequency bins per percept.
    """
    step_rows = np.asarray(step_rows, dtype=np.int64)
    first_rows = np.asarray(first_rows, dtype=np.int64)
    groups = np.asarray(step_groups, dtype=np.int64)
    if len(step_rows) == 0 or demonstrations == 0:
        return Reaction((0,) * demonstrations, 0, True, rate_hz, max_steps, (), demonstrations)
    names, labels = np.unique(np.asarray(step_labels), return_inverse=True)
    labels = labels.reshape(-1).astype(np.int64)
    percepts = np.asarray(percepts, dtype=np.float64)
    cells = state_cells(percepts, step_rows, columns, bins or BINS)
    n_cells, n_labels = int(cells.max()) + 1, len(names)
    shifts = np.arange(max_steps + 1)
    shifted_rows = [seen_rows(step_rows, first_rows, np.full(len(step_rows), s)) for s in shifts]
    shifted = [cells[rows] for rows in shifted_rows]
    # the folder: every demonstration paired at s, scored by the others' majority (leave one out)
    scores = []
    voted_steps = 0
    for cells_at in shifted:
        agree, voted = _Votes(cells_at, labels, groups, n_cells, n_labels).agrees(cells_at, labels, groups)
        scores.append(float(agree.sum() / max(1, voted.sum())))
        voted_steps = int(voted.sum())
    best = max(scores)
    tolerance = max(FOLDER_TOLERANCE, FOLDER_NOISE / math.sqrt(max(1, voted_steps)))
    folder = next(shift for shift, score in enumerate(scores) if score >= best - tolerance)
    plain, plain_cells = np.stack(shifted), n_cells
    # per demonstration, the command given just before is part of the cell: a person's own late
    # reactions (PROTOCOL.md: 15 % of the steps repeat the previous command) then do not pass for lag
    previous = np.concatenate([[n_labels], labels[:-1]])
    previous[np.concatenate([[True], groups[1:] != groups[:-1]])] = n_labels
    shifted = [cells_at * (n_labels + 1) + previous for cells_at in shifted]
    n_cells *= n_labels + 1
    short = np.bincount(groups, minlength=demonstrations) < MIN_STEPS
    own_codes = [percept_bins(percepts, step_rows, column, OWN_BINS) for column in columns]
    own = OWN_WEIGHT * own_consistency(own_codes, shifted_rows, labels, groups, demonstrations, n_labels)
    rounds = _Rounds(np.stack(shifted), labels, groups, n_cells, n_labels, demonstrations, own, short)
    estimate, folder = rounds.run(np.full(demonstrations, folder, dtype=np.int64), folder)
    # A folder of several teachers (a person's 1-2 steps beside a scripted teacher's 0): started
    # at the folder's d, the prior holds the minority's demonstrations at the majority's. The same
    # rounds started from a flat prior find such a group; they are taken when they put a share
    # the prior counts in full (PRIOR_CAP) at a shift the folder's start left almost empty, and
    # the folder's policy, every demonstration paired at its estimate, then agrees better with
    # the commands (leave one out) by more than the agreement's noise. Measured: MIXED_EMPTY.
    found, found_folder = rounds.run(None, folder)
    started = np.bincount(estimate, minlength=len(shifts)) / demonstrations
    from_flat = np.bincount(found, minlength=len(shifts)) / demonstrations
    mixed = False
    if np.any((from_flat >= PRIOR_CAP) & (started < PRIOR_CAP * MIXED_EMPTY)):

        def agreement(at: npt.NDArray[np.int64]) -> float:
            paired = plain[at[groups], np.arange(len(step_rows))]
            votes = _Votes(paired, labels, groups, plain_cells, n_labels)
            agree, voted = votes.agrees(paired, labels, groups)
            return float(agree.sum() / max(1, voted.sum()))

        mixed = agreement(found) > agreement(estimate) + tolerance
    if mixed:
        estimate, folder = found, found_folder
    alike: tuple[int, ...] = ()
    if 2 * int(short.sum()) > demonstrations:
        # experiment 2's avoidance (~10 commands each): a turn that stops d steps late looks like
        # one that stops on time at a wider heading tolerance, so the agreement at 0 and at the
        # person's 2 steps can tie (0.879 / 0.873): said, not hidden
        alike = tuple(
            s for s, score in enumerate(scores) if s != folder and score >= scores[folder] - tolerance
        )
    return Reaction(
        tuple(int(d) for d in estimate),
        folder,
        True,
        rate_hz,
        max_steps,
        tuple(scores),
        int(short.sum()),
        mixed,
        alike=alike,
    )


class _Rounds:
    """The per-demonstration rounds of :func:`estimate_reaction` over fixed cells and scores."""

    def __init__(
        self,
        stacked: npt.NDArray[np.int64],
        labels: npt.NDArray[np.int64],
        groups: npt.NDArray[np.int64],
        n_cells: int,
        n_labels: int,
        demonstrations: int,
        own: npt.NDArray[np.float64],
        short: npt.NDArray[np.bool_],
    ) -> None:
        self.stacked, self.labels, self.groups = stacked, labels, groups
        self.n_cells, self.n_labels, self.demonstrations = n_cells, n_labels, demonstrations
        self.own, self.short = own, short
        self.steps = np.bincount(groups, minlength=demonstrations).astype(np.float64)  # commands each

    def run(self, estimate: npt.NDArray[np.int64] | None, folder: int) -> tuple[npt.NDArray[np.int64], int]:
        """:data:`ROUNDS` rounds from ``estimate`` (None: no estimate yet, so the first round's
        policy pairs every demonstration at ``folder`` and its prior is flat); the estimate per
        demonstration and the folder's d."""
        shifts = np.arange(len(self.stacked))
        every_step = np.arange(self.stacked.shape[1])
        flat = estimate is None
        current = np.full(self.demonstrations, folder, dtype=np.int64) if estimate is None else estimate
        for round_index in range(ROUNDS):
            # the folder's policy with every demonstration at its current estimate ...
            paired = self.stacked[current[self.groups], every_step]
            votes = _Votes(paired, self.labels, self.groups, self.n_cells, self.n_labels)
            # ... and how likely each demonstration's commands are under it at each shift
            likelihood = np.zeros((self.demonstrations, len(shifts)))
            for s, cells_at in enumerate(self.stacked):
                likelihood[:, s] = np.bincount(
                    self.groups,
                    weights=votes.log_likelihood(cells_at, self.labels, self.groups),
                    minlength=self.demonstrations,
                )
            # the prior of a shift: the share of demonstrations at it so far (smoothed; empirical
            # Bayes), so a folder of one person's 1-2 steps is not pulled to one value, and a folder
            # at 0 keeps its demonstrations there; among equals the shorter shift
            if flat:
                prior = np.zeros(len(shifts))
                flat = False
            else:
                counted = np.bincount(current, minlength=len(shifts)) + PRIOR_COUNT
                share = counted / counted.sum()
                prior = PRIOR_POWER * np.log(np.minimum(share, PRIOR_CAP))
                if round_index > 0:
                    # a shift (almost) no other demonstration is at costs RARE_MARGIN per command:
                    # one long demonstration's chance gain does not move it there alone (the first
                    # round is spared: every demonstration then starts at one shift)
                    rare = share < RARE_SHARE
                    prior = prior[None, :] - RARE_MARGIN * self.steps[:, None] * rare[None, :]
            current = np.argmax(likelihood + self.own + prior - 1e-9 * shifts, axis=1).astype(np.int64)
            kept = current[~self.short]
            if len(kept):  # the folder's d: the most frequent of the demonstrations' own
                folder = int(np.argmax(np.bincount(kept, minlength=len(shifts))))
            current[self.short] = folder
        return current, folder


def estimate_demonstrations(
    demonstrations: Sequence[Demonstration],
    *,
    percepts: Sequence[str] | None = None,
    rate_hz: float = DEFAULT_RATE_HZ,
) -> Reaction:
    """:func:`estimate_reaction` over demonstrations as they are (``ebn replay``): every step with
    a command other than idle, cells over ``percepts`` (default: all of the demonstrations')."""
    if not demonstrations:
        return Reaction((), 0, True, rate_hz)
    names = demonstrations[0].percept_names
    wanted = names if percepts is None else tuple(percepts)
    rows = np.concatenate([[0], np.cumsum([d.steps + 1 for d in demonstrations])[:-1]]).astype(np.int64)
    step_rows, first_rows, groups, labels = [], [], [], []
    for index, demonstration in enumerate(demonstrations):
        for step, command in enumerate(demonstration.commands):
            if not command.is_idle:
                step_rows.append(rows[index] + step)
                first_rows.append(rows[index])
                groups.append(index)
                labels.append(command.label)
    return estimate_reaction(
        np.concatenate([np.asarray(d.percepts, dtype=np.float64) for d in demonstrations]),
        np.asarray(step_rows, dtype=np.int64),
        np.asarray(first_rows, dtype=np.int64),
        np.asarray(groups, dtype=np.int64),
        labels,
        len(demonstrations),
        columns=[index for index, name in enumerate(names) if name in wanted],
        rate_hz=rate_hz,
    )
