"""numba's ``njit``, compiled on a kernel's first call.

A module that holds a compiled kernel (the learner's tree pruning and transition function) then
imports without numba: ``ebn learn --help``, and ``ebn learn`` on a few bags, which takes the
kernels' numpy / scikit-learn reference paths, never load it (numba's import alone is ~0.7 s;
``tests/core/commands/test_command_imports.py`` checks which commands load it).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any


def njit(*arguments: Any, **options: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """``numba.njit(*arguments, **options)``, or the plain function where numba is missing.

    numba is imported here, on the first decoration, not when this module is: the engine's kernels
    are decorated at the engine's import, the learner's only on their first call.
    """
    try:
        from numba import njit as numba_njit
    except ImportError:  # pragma: no cover - numba is pinned; this keeps the code usable without it

        def identity(function: Callable[..., Any]) -> Callable[..., Any]:
            return function

        return identity
    decorator: Callable[[Callable[..., Any]], Callable[..., Any]] = numba_njit(*arguments, **options)
    return decorator


def lazy_njit(function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` compiled by ``numba.njit(cache=True)`` when it is first called."""
    compiled: Callable[..., Any] | None = None

    @functools.wraps(function)
    def call(*arguments: Any) -> Any:
        nonlocal compiled
        if compiled is None:
            compiled = njit(cache=True)(function)
        return compiled(*arguments)

    return call


# Below this many rows (demonstration steps) the learner takes its reference paths (scikit-learn's
# pruning per alpha, T in numpy: the same results, tested) and numba is never loaded; above it the
# compiled kernels pay for numba's import many times over (a striker fit at 240 demonstrations,
# ~90,000 steps: 14.8 -> 5.2 CPU s). The paper's world at 360 bags is ~14,000 steps.
COMPILED_FROM_ROWS = 20_000
