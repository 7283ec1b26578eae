"""Lazy re-exports for the subpackages' ``__init__`` (PEP 562).

Each subpackage states its public API as a table ``name -> module`` and resolves a name on first
use, so ``import ebn_core.ebn.network`` does not pull numba, scikit-learn, rosbags or mujoco in
through the package's ``__init__``, yet ``from ebn_core.ebn import Engine`` works.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any


def public_attribute(package: str, table: dict[str, str], name: str) -> Any:
    """The public ``name`` of ``package``, imported from the module ``table`` names for it."""
    if name in table:
        return getattr(import_module(f"{package}.{table[name]}"), name)
    raise AttributeError(f"module {package!r} has no attribute {name!r}")
