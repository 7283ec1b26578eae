"""Looking at what a network does: replay over bags, pictures, statistics.

Layer 5 (uses everything below, never ``experiments``). Modules:

- ``replay``: a network over recorded demonstrations (agreement, activation traces, plots).
- ``render``: a situation or a demonstration as PNG / GIF.
- ``statistics``: Wilson intervals and McNemar's paired tests.
- ``evaluation``: a run against the sim as a success rate with its interval, beside the network.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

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
    # Lazy re-export: importing the subpackage stays cheap (no numba, scikit-learn or rosbags
    # until a name that needs them is used), yet ``from ebn_core.analysis import X`` works.
    if name in _PUBLIC:
        return getattr(import_module(f"ebn_core.analysis.{_PUBLIC[name]}"), name)
    raise AttributeError(f"module 'ebn_core.analysis' has no attribute {name!r}")
