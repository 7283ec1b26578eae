"""One point of an experiment's results: a behaviour at a training size under a test condition.

The runner computes the points (pooled over the training seeds) and writes them to
``summary.json``; the report reads them back. Both use this record, so a field has one name and
one type on each side of the file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any


@dataclass(frozen=True, eq=False)
class ResultPoint:
    """Success of one (experiment, variant, training size, condition), pooled over training seeds.

    ``rate`` is pooled (all successes over all trials) with its 95 % Wilson interval
    (``wilson_low``, ``wilson_high``); ``rate_min`` / ``rate_max`` is the range of the per-seed
    rates. The network's sizes and times are means over the seeds' jobs (NaN for behaviours that
    have none).
    """

    experiment: str
    variant: str
    label: str
    training_size: int
    condition: str
    seeds: tuple[int, ...]
    successes_per_seed: tuple[int, ...]
    tests_per_seed: tuple[int, ...]
    successes: int
    trials: int
    rate: float
    rate_min: float
    rate_max: float
    wilson_low: float
    wilson_high: float
    mean_steps_success: float
    failures: Mapping[str, int]  # failure class -> episodes
    modules: float
    propositions: float
    links: float
    learn_time_s: float
    decision_time_us: float
    decisions: float

    def to_json(self) -> dict[str, Any]:
        """The point as ``summary.json`` holds it (lists for tuples, NaN kept)."""
        data = asdict(self)
        for name in ("seeds", "successes_per_seed", "tests_per_seed"):
            data[name] = list(data[name])
        data["failures"] = dict(self.failures)
        return data

    @classmethod
    def from_json(cls, data: Any) -> ResultPoint:
        """A point read back from ``summary.json``.

        Raises:
            ValueError: Not a mapping, a field missing, or a value of the wrong kind (the message
                names the field).
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"a point must be a mapping, not {type(data).__name__}")
        values: dict[str, Any] = {}
        for field_ in fields(cls):
            if field_.name not in data:
                raise ValueError(f"a point has no {field_.name!r}")
            values[field_.name] = _typed(field_.name, str(field_.type), data[field_.name])
        return cls(**values)

    @property
    def key(self) -> tuple[str, str, int, str]:
        """(experiment, variant, training size, condition): what identifies the point."""
        return (self.experiment, self.variant, self.training_size, self.condition)


def _typed(name: str, kind: str, value: Any) -> Any:
    try:
        if kind == "str":
            return str(value)
        if kind == "int":
            return int(value)
        if kind == "float":
            return float(value) if value is not None else math.nan
        if kind == "tuple[int, ...]":
            return tuple(int(item) for item in value)
        if kind == "Mapping[str, int]":
            return {str(key): int(count) for key, count in dict(value).items()}
    except (TypeError, ValueError) as error:
        raise ValueError(f"a point's {name!r} is not of type {kind}: {value!r}") from error
    raise AssertionError(f"no reader for the field type {kind}")  # a new field needs one here
