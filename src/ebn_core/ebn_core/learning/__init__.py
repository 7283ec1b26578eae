"""Learning from demonstration (paper section 3) and the behaviour-cloning baselines.

Layer 4 (uses ``worlds``, ``io``, ``ebn``). Modules:

- ``discretize``: Fayyad-Irani MDLP cuts or an expert file; ``fuzzy``: intervals -> fuzzy propositions.
- ``tree``: the C4.5-style decision tree over the propositions; ``effects``: the transition function
  and effect probabilities.
- ``learner``: :class:`Learner` (the six steps); bags are read by
  :func:`ebn_core.io.bag_folders.load_demonstrations`.
- ``baselines``: kNN and MLP behaviour cloning, the ball chaser.
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "Discretization": "discretize",
    "LearnResult": "learner",
    "Learner": "learner",
    "TreePolicy": "tree",
    "fit_knn": "baselines",
    "fit_mlp": "baselines",
    "fit_tree": "tree",
    "fuzzify": "fuzzy",
    "load_discretization": "discretize",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
