"""Mutations of YAML documents, shared by the fuzz tests of the project's file formats.

A fuzz test starts from valid files (network files, skill files), mutates their plain data at
random places with :func:`mutate` (delete, replace with an odd value, add or rename a key,
duplicate, swap with a value from elsewhere, alias, cycle, an alias bomb, empty) and checks what
the loader makes of the result. Two mutations work on the text, where plain data cannot hold them:
:func:`duplicate_key` gives a mapping one of its keys twice, :func:`alias_bomb` writes a value as
aliases of aliases that expand to 10**8 values. What a format's test adds is its own base
documents, its odd names and its check.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from typing import Any

import yaml
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

LONG = settings.get_current_profile_name() == "long"
# The tests' own YAML work goes through libyaml when present (20 times faster), as the loaders do.
DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

HUGE_NUMBERS = [10**20, -(10**20), 2**31, 2**31 - 1, 2**63, 10**300, 10**4000, 1e308, -1e308, 5e-324]
SPECIAL_FLOATS = [math.nan, math.inf, -math.inf, -0.0, 0.0, 1.0, 1.0000001, -1e-9, 0.9999999]
OPERATIONS = (
    "delete",
    "replace",
    "extra_key",
    "rename",
    "duplicate",
    "swap",
    "alias",
    "cycle",
    "bomb",
    "empty",
)
# a name a megabyte long: any name of a file (a skill's, a percept's) is bounded
HUGE_NAME = "n" * 1_000_000


def fuzz_settings(examples: int) -> settings:
    """``examples`` derandomised examples, or 20,000 new ones under ``--hypothesis-profile=long``."""
    return settings(
        max_examples=20_000 if LONG else examples,
        deadline=None,
        database=None,
        derandomize=not LONG,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


def scalars(odd_names: Sequence[str]) -> st.SearchStrategy[Any]:
    """Odd scalar values: None, booleans, small, huge and special numbers, odd names, any text."""
    return st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-5, max_value=70),
        st.sampled_from(HUGE_NUMBERS),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from(SPECIAL_FLOATS),
        st.sampled_from(list(odd_names)),
        st.text(alphabet=st.characters(codec="utf-8"), max_size=12),
    )


def values(odd_names: Sequence[str]) -> st.SearchStrategy[Any]:
    """Odd scalars and small lists and mappings of them (keys among the odd names or any text)."""
    return st.recursive(
        scalars(odd_names),
        lambda children: st.one_of(
            st.lists(children, max_size=4),
            st.dictionaries(
                st.one_of(st.sampled_from(list(odd_names)), st.text(max_size=8)), children, max_size=3
            ),
        ),
        max_leaves=8,
    )


def paths(node: Any, prefix: tuple[Any, ...] = (), seen: set[int] | None = None) -> list[tuple[Any, ...]]:
    """Every path (keys and indices) to a node of the plain YAML data, the root included.

    A list or mapping reached a second time (an alias, a cycle or an alias bomb made by an earlier
    mutation) is not entered again: its places are those of its first path, and a bomb of 10**8
    leaves has a few dozen places, not 10**8.
    """
    seen = set() if seen is None else seen
    found = [prefix]
    if not isinstance(node, dict | list):
        return found
    if id(node) in seen:
        return found
    seen.add(id(node))
    if isinstance(node, dict):
        for key, value in node.items():
            found += paths(value, (*prefix, key), seen)
    else:
        for index, value in enumerate(node):
            found += paths(value, (*prefix, index), seen)
    return found


def get_at(node: Any, path: tuple[Any, ...]) -> Any:
    """The node at ``path`` (as :func:`paths` gives it)."""
    for key in path:
        node = node[key]
    return node


def mutate(data: Any, draw: Any, odd_names: Sequence[str], extra_keys: Sequence[str] = ()) -> Any:
    """One mutation at a random place of the document; returns the (possibly new) root.

    ``extra_keys`` are keys of the format that are added where they do not belong, beside the odd
    names.
    """
    places = paths(data)
    path = draw(st.sampled_from(places))
    operation = draw(st.sampled_from(OPERATIONS))
    target = get_at(data, path)
    parent = get_at(data, path[:-1]) if path else None
    key = path[-1] if path else None
    if operation == "delete" and parent is not None:
        del parent[key]
    elif operation == "replace":
        value = draw(values(odd_names))
        if parent is None:
            return value
        parent[key] = value
    elif operation == "extra_key" and isinstance(target, dict):
        target[draw(st.sampled_from([*odd_names, *extra_keys]))] = draw(values(odd_names))
    elif operation == "rename" and isinstance(parent, dict):
        # the key itself misspelt: the entry is there under another name
        parent[draw(st.sampled_from(list(odd_names)))] = parent.pop(key)
    elif operation == "rename" and isinstance(target, str) and parent is not None:
        parent[key] = draw(st.sampled_from(list(odd_names)))
    elif operation == "duplicate" and isinstance(target, list) and target:
        target.append(copy.deepcopy(target[draw(st.integers(0, len(target) - 1))]))
    elif operation == "swap" and parent is not None:
        # a value from elsewhere in the file: right syntax, wrong place (type confusion)
        parent[key] = copy.deepcopy(get_at(data, draw(st.sampled_from(places))))
    elif operation == "alias" and parent is not None:
        # the same object twice: the YAML dumper writes an anchor and an alias
        parent[key] = get_at(data, draw(st.sampled_from(places)))
    elif operation == "cycle" and parent is not None and path:
        # a node that contains one of its ancestors: a recursive YAML structure (&id ... *id)
        ancestor = get_at(data, path[: draw(st.integers(0, len(path) - 1))])
        parent[key] = [ancestor] if draw(st.booleans()) else {"name": ancestor}
    elif operation == "bomb" and parent is not None:
        # one list shared ten times at each of a few levels: the dumper writes anchors and aliases,
        # a few lines that stand for 10**levels values (the 'billion laughs')
        parent[key] = shared_levels(draw(st.integers(3, 6)))
    elif operation == "empty" and parent is not None:
        parent[key] = draw(st.sampled_from([[], {}, "", None]))
    return data


def shared_levels(levels: int) -> list[Any]:
    """Ten references to one list of ten references to ... ``levels`` deep (10**levels leaves)."""
    node: list[Any] = ["x"] * 10
    for _ in range(levels - 1):
        node = [node] * 10
    return node


def alias_bomb(levels: int = 8) -> tuple[str, str]:
    """(anchor lines to put at the top of a document under a key ``anchors``, the alias to use as a
    value): the alias expands to 10**levels values."""
    lines = ["anchors:", "  l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    for level in range(1, levels + 1):
        lines.append(f"  l{level}: &l{level} [" + ", ".join([f"*l{level - 1}"] * 10) + "]")
    return "\n".join(lines) + "\n", f"*l{levels}"


def duplicate_key(text: str, where: float) -> tuple[str, str | None]:
    """The text with one block mapping key given twice: the key's line copied just below itself
    (the first line at or after the fraction ``where`` of the text that starts a ``key:`` entry);
    and the key (None when the text has no such line)."""
    lines = text.split("\n")
    keyed = [
        k
        for k, line in enumerate(lines)
        if ":" in line and not line.lstrip().startswith(("-", "#", "{", "[", "'", '"', "?"))
    ]
    if not keyed:
        return text, None
    start = min(int(where * len(lines)), len(lines) - 1)
    index = next((k for k in keyed if k >= start), keyed[0])
    line = lines[index]
    key = line.split(":", 1)[0].strip()
    lines.insert(index + 1, line)
    return "\n".join(lines), key
