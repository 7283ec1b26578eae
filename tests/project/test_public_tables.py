"""Every name a subpackage's ``_PUBLIC`` table lists resolves (a name moved or renamed away from
its module would otherwise fail only when someone first used it)."""

from __future__ import annotations

import importlib
import pkgutil

import ebn_core


def test_every_public_name_of_every_subpackage_resolves() -> None:
    unresolved = []
    for info in pkgutil.iter_modules(ebn_core.__path__):
        if not info.ispkg:
            continue
        package = importlib.import_module(f"ebn_core.{info.name}")
        table = getattr(package, "_PUBLIC", None)
        if table is None:  # a subpackage without a lazy table (commands, benchmarks)
            continue
        assert list(package.__all__) == sorted(table), info.name
        for name in table:
            try:
                getattr(package, name)
            except (AttributeError, ImportError) as error:
                unresolved.append(f"ebn_core.{info.name}.{name}: {error}")
    assert not unresolved
