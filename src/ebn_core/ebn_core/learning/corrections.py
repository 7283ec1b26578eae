"""Corrections (human-gated, as in HG-DAgger) as learning data, folded in beside demonstrations.

A correction is recorded while the network drives: whenever the person holds the deadman, the
person's commands drive instead. Its record is an ordinary
:class:`~ebn_core.worlds.demonstration.Demonstration` of the whole episode (the states the network
led to, then the person's stretch, ...), marked in its metadata with ``kind: correction`` and the
steps the person drove (``corrected_steps``, half-open ranges such as ``12..20,41..47``; not
``12:20``, which YAML 1.1 reads back as a number in base 60). So a
correction bag is a valid bag that replays, renders and reads like any other.

For the learner only the person's steps are labels: :func:`fold_corrections` cuts a correction
into its stretches (each run of the person's steps with the state it led to, :func:`stretches`),
so the transition function finds effects only in what the person did, and repeats each stretch
``weight`` times (a correction step counts ``weight`` times in the tree and in the effect
probabilities). ``weight`` 0 leaves corrections out.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Final

from ebn_core.worlds.demonstration import Demonstration

KIND_KEY: Final = "kind"
CORRECTION: Final = "correction"
CORRECTED_STEPS_KEY: Final = "corrected_steps"
# A stretch's leading steps the network drove, kept only for the percepts the person saw when they
# took over (a person reacts late: their first command answers what they saw before); the learner
# takes no pair and no transition from them (set at learn time, never recorded).
CONTEXT_STEPS_KEY: Final = "context_steps"
DEFAULT_CORRECTION_WEIGHT: Final = 1  # measured: 2 did worse in `ebn corrections` (README)


class CorrectionError(ValueError):
    """A correction record whose corrected steps cannot be read; the message names it."""


def format_steps(steps: Iterable[int]) -> str:
    """Step indices as half-open ranges: ``{3, 4, 5, 9}`` -> ``"3..6,9..10"``."""
    ranges: list[list[int]] = []
    for step in sorted(set(steps)):
        if ranges and ranges[-1][1] == step:
            ranges[-1][1] = step + 1
        else:
            ranges.append([step, step + 1])
    return ",".join(f"{low}..{high}" for low, high in ranges)


def parse_steps(text: str, steps: int) -> list[int]:
    """Inverse of :func:`format_steps`, checked against a record of ``steps`` steps."""
    found: list[int] = []
    for part in filter(None, (piece.strip() for piece in text.split(","))):
        low_text, dots, high_text = part.partition("..")
        if not dots or not low_text.isdigit() or not high_text.isdigit():
            raise CorrectionError(f"corrected_steps: {part!r} is not a range 'first..end'")
        low, high = int(low_text), int(high_text)
        if not 0 <= low < high <= steps:
            raise CorrectionError(f"corrected_steps: {part!r} lies outside the record's {steps} steps")
        found.extend(range(low, high))
    return sorted(set(found))


def is_correction(demonstration: Demonstration) -> bool:
    """True for a correction record (metadata ``kind: correction``)."""
    return demonstration.metadata.get(KIND_KEY) == CORRECTION


def corrected_steps(demonstration: Demonstration) -> list[int]:
    """The steps the person drove (all of them for a demonstration)."""
    if not is_correction(demonstration):
        return list(range(demonstration.steps))
    return parse_steps(demonstration.metadata.get(CORRECTED_STEPS_KEY, ""), demonstration.steps)


def correction_record(episode: Demonstration, steps: Iterable[int], **metadata: str) -> Demonstration:
    """The episode marked as a correction in which the person drove ``steps``."""
    chosen = sorted(set(steps))
    if chosen and not 0 <= chosen[0] <= chosen[-1] < episode.steps:
        raise CorrectionError(f"corrected steps {chosen[0]}..{chosen[-1]} outside {episode.steps} steps")
    marked = {**episode.metadata, **metadata, KIND_KEY: CORRECTION, CORRECTED_STEPS_KEY: format_steps(chosen)}
    return dataclasses.replace(episode, metadata=marked)


@dataclass(frozen=True)
class Folded:
    """Demonstrations and corrections ready for the learner, with their counts kept apart."""

    training: list[Demonstration]
    demonstrations: int
    demonstration_steps: int
    corrections: int
    corrected_steps: int
    weight: int


def fold_corrections(
    records: Sequence[Demonstration], *, weight: int = DEFAULT_CORRECTION_WEIGHT, context: int = 0
) -> Folded:
    """Demonstrations as they are, corrections as the person's steps only, each ``weight`` times.

    ``context``: each stretch also keeps up to that many steps before it (``context_steps``), whose
    percepts a late-reacting person's first commands answer (``ebn learn --reaction``; 0: none).

    Raises:
        CorrectionError: a negative weight, or a correction whose ``corrected_steps`` is unreadable.
    """
    if weight < 0:
        raise CorrectionError(f"the correction weight must be >= 0, not {weight}")
    training: list[Demonstration] = []
    demonstrations = demonstration_steps = corrections = corrected = 0
    for record in records:
        if not is_correction(record):
            training.append(record)
            demonstrations += 1
            demonstration_steps += record.steps
            continue
        steps = corrected_steps(record)
        corrections += 1
        corrected += len(steps)
        if weight == 0:
            continue
        for stretch in stretches(record, steps, context=context):
            training.extend([stretch] * weight)
    return Folded(training, demonstrations, demonstration_steps, corrections, corrected, weight)


def stretches(record: Demonstration, steps: Sequence[int], *, context: int = 0) -> list[Demonstration]:
    """Each run of consecutive ``steps`` as a record of its own: its states and the state after it.

    The learner's transition function then looks for an effect only within the person's stretch
    (and the state its last command led to), never in what the network did next. With
    ``context``, up to that many of the record's steps before the stretch come first, marked
    ``context_steps`` (the learner pairs none of their commands, only reads their percepts).
    """
    runs: list[list[int]] = []
    for step in sorted(set(steps)):
        if runs and runs[-1][1] == step:
            runs[-1][1] = step + 1
        else:
            runs.append([step, step + 1])
    pieces = []
    for low, high in runs:
        first = max(0, low - context)
        marks = {CORRECTED_STEPS_KEY: f"{low}..{high}"}
        if low > first:
            marks[CONTEXT_STEPS_KEY] = str(low - first)
        pieces.append(
            dataclasses.replace(
                record,
                percepts=record.percepts[first : high + 1],
                poses=record.poses[first : high + 1],
                balls=None if record.balls is None else record.balls[first : high + 1],
                commands=record.commands[first:high],
                metadata={**record.metadata, **marks},
            )
        )
    return pieces
