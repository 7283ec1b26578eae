"""The Extended Behavior Network: model, truth values, links, engine, policy, files.

Layer 2 (uses ``worlds`` for the action names and ``io.yaml_files``). Modules:

- ``network``: the immutable model (propositions, goals, competence modules, resources, parameters).
- ``logic``: fuzzy truth values and t-norms; ``links``: successor/predecessor/conflictor links.
- ``engine``: activation spreading (EBN_SPEC.md, numba kernels); ``reference_engine``: the plain
  oracle it is tested against.
- ``policy``: :class:`NetworkPolicy`, percepts -> command, used by the executor, replay and experiments.
- ``goals``, ``combine``, ``network_file``: goal files, joining two skills, the versioned YAML file.
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "CompetenceModule": "network",
    "Effect": "network",
    "Engine": "engine",
    "Goal": "network",
    "Literal": "network",
    "Network": "network",
    "NetworkFileError": "network_file",
    "NetworkPolicy": "policy",
    "Parameters": "network",
    "Proposition": "network",
    "ReferenceEngine": "reference_engine",
    "Resource": "network",
    "TruthFunction": "logic",
    "build_links": "links",
    "combine_networks": "combine",
    "load_goals": "goals",
    "load_network": "network_file",
    "save_network": "network_file",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
