"""Looking at what a network does: replay over bags, pictures, statistics.

Layer 5 (uses everything below, never ``experiments``). Modules:

- ``replay``: a network over recorded demonstrations (agreement, activation traces, plots).
- ``render``: a situation or a demonstration as PNG / GIF.
- ``statistics``: Wilson intervals and McNemar's paired tests.
- ``evaluation``: a run against the sim as a success rate with its interval, beside the network.
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "Evaluation": "evaluation",
    "ReplayReport": "replay",
    "animate_demonstration": "render",
    "evaluate_results": "evaluation",
    "mcnemar_exact": "statistics",
    "render_demonstration": "render",
    "render_situation": "render",
    "replay": "replay",
    "wilson_interval": "statistics",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
