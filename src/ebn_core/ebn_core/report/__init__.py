"""The experiments' report: ``docs/results.md`` with its tables and figures, from a results folder.

Reads what :mod:`ebn_core.experiments.runner` wrote (``<results>/<experiment>/summary.json``,
``results.csv``, ``examples/*.json``) and writes the report in the shape the paper used: figure 2
and table 1 (experiment 1), figure 3 (experiment 2), table 2 (experiment 3), figure 4
(experiment 4), plus the baselines, paired McNemar tests where the report claims that one
behaviour beats another, the failure taxonomy with a rendered example of each class, and the
paper's numbers beside ours. Every rate is pooled over the training seeds with its 95 % Wilson
interval, followed by the range of the per-seed rates.

Layer 7 (uses experiments and below). Modules:

- ``results``: a results folder read back (:class:`ExperimentResults` of typed
  :class:`~ebn_core.experiments.points.ResultPoint`).
- ``tables``: the one table builder (rows of points, named columns) and the number formats.
- ``comparisons``: McNemar on paired episodes, the claims checked with it.
- ``figures``: the paper's figures with our curves.
- ``headline``, ``sections``: the document's parts; ``document``: :func:`write_report`.
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "Comparison": "comparisons",
    "ExperimentResults": "results",
    "ReportError": "results",
    "compare": "comparisons",
    "load_results": "results",
    "point_table": "tables",
    "rate_text": "tables",
    "write_report": "document",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
