"""Reading the YAML files a user gives the project: safe loader only, one-line errors.

Network files, goals files, skill files, discretization files and combine files all come from
people (and from other people's machines), so they are parsed with the safe loader (libyaml's when
it is there: about 20x faster) and every failure becomes one line that starts with the file's name,
raised as the caller's own error class. Beyond what YAML itself forbids, the loader refuses:

- a key twice in one mapping (PyYAML keeps the last one silently: a second ``name:`` or ``walk:``
  would change the file's meaning without a word); the ``<<`` merge key may still override;
- aliases that expand the document by more than :data:`MAX_ALIAS_EXPANSION` values (an "alias
  bomb": ten aliases of ten aliases ... are a few lines that expand to 10^9 values the moment
  anything prints, copies or saves them), and aliases that contain themselves. This is checked on
  the composed node graph, where an alias is one shared node: nothing is expanded to find it out;
- files that are not regular files (``/dev/zero``, a FIFO: reading would never end) or larger than
  :data:`MAX_FILE_BYTES`.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any, Final

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode, Node, SequenceNode

SAFE_LOADER: Final = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

# values that aliases may add to a document beyond the values written out (a shared mapping of a
# few parameters used by every percept is far below it; 10 x 10 x 10 x 10 aliased leaves is above)
MAX_ALIAS_EXPANSION: Final = 10_000
# the largest file read (a learned network of thousands of modules is a few MB)
MAX_FILE_BYTES: Final = 64 * 1024 * 1024
_MAX_MESSAGE: Final = 200
_MERGE_TAG: Final = "tag:yaml.org,2002:merge"


class _DuplicateKeyError(ConstructorError):
    """A key given twice in one mapping (valid YAML syntax, refused as a file's content)."""


class _Loader(SAFE_LOADER):  # type: ignore[misc,valid-type]
    """The safe loader, refusing a key given twice in one mapping."""

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, MappingNode):
            first: dict[Any, Node] = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue  # '<<: *defaults' merges; the explicit keys override, as YAML says
                key = self.construct_object(key_node, deep=True)
                try:
                    earlier = first.get(key)
                except TypeError:  # an unhashable key: the base constructor says so
                    continue
                if earlier is not None:
                    raise _DuplicateKeyError(
                        None,
                        None,
                        f"duplicate key {_short(key)} (first on line {earlier.start_mark.line + 1})",
                        key_node.start_mark,
                    )
                first[key] = key_node
        return super().construct_mapping(node, deep)


def _short(value: object) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 60 else text[:57] + "..."


def _children(node: Node) -> list[Node]:
    if isinstance(node, MappingNode):
        return [item for pair in node.value for item in pair]
    if isinstance(node, SequenceNode):
        return list(node.value)
    return []


def _check_expansion(root: Node) -> str | None:
    """Why the document's aliases are refused (None: they are not), without expanding them.

    The composed document is a graph in which an alias is the anchored node itself; the size of
    the tree it stands for is counted bottom-up over that graph (each node once), capped so that
    a bomb's sizes stay small numbers.
    """
    cap = 10 * MAX_ALIAS_EXPANSION
    sizes: dict[int, int] = {}
    uses: dict[int, int] = {}
    nodes: dict[int, Node] = {}
    entered: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            entered.discard(key)
            sizes[key] = min(cap, 1 + sum(sizes[id(child)] for child in _children(node)))
            continue
        if key in sizes:
            continue
        if key in entered:
            return f"line {node.start_mark.line + 1}, column {node.start_mark.column + 1}: " + (
                "a YAML alias contains itself (a recursive structure)"
            )
        entered.add(key)
        nodes[key] = node
        stack.append((node, True))
        for child in _children(node):
            uses[id(child)] = uses.get(id(child), 0) + 1
            if id(child) in entered:
                mark = child.start_mark
                return (
                    f"line {mark.line + 1}, column {mark.column + 1}: "
                    "a YAML alias contains itself (a recursive structure)"
                )
            if id(child) not in sizes:
                stack.append((child, False))
    if sizes[id(root)] - len(sizes) <= MAX_ALIAS_EXPANSION:
        return None
    # the anchored value whose repetitions add the most: where the reader should look
    worst = max((k for k, n in uses.items() if n > 1), key=lambda k: sizes[k] * (uses[k] - 1))
    mark = nodes[worst].start_mark
    return (
        f"line {mark.line + 1}, column {mark.column + 1}: the YAML aliases of this value expand the "
        f"document by more than {MAX_ALIAS_EXPANSION} values (an alias bomb?); write the values out"
    )


def parse_yaml(text: str, origin: str, error: type[Exception]) -> object:
    """The document in ``text``; a YAML problem raises ``error("<origin>: ...")`` in one line."""
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        # an alias is written with '*': a text without one has none to expand (rosbag2's
        # metadata.yaml of every bag read skips the walk over its nodes)
        refused = _check_expansion(node) if "*" in text else None
        if refused is not None:
            raise error(f"{origin}: {refused}")
        return loader.construct_document(node)
    except yaml.YAMLError as problem:
        # one line: the position and the problem, not PyYAML's multi-line excerpt of the file
        mark = getattr(problem, "problem_mark", None)
        place = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        reason = getattr(problem, "problem", None) or " ".join(str(problem).split())
        if isinstance(problem, _DuplicateKeyError):
            raise error(f"{origin}: {place}{reason}") from None
        raise error(f"{origin}: {place}not valid YAML ({reason})") from None
    except (RecursionError, ValueError, TypeError) as problem:  # e.g. absurdly deep nesting
        if isinstance(problem, error):
            raise
        reason = " ".join(str(problem).split())[:_MAX_MESSAGE]
        raise error(f"{origin}: not valid YAML ({reason})") from None
    finally:
        loader.dispose()


def read_text(path: str | os.PathLike[str], error: type[Exception]) -> str:
    """The UTF-8 text of a file; a missing, unreadable, binary, special or huge file raises ``error``
    in one line."""
    origin = str(path)
    try:
        status = os.stat(path)
        if stat.S_ISDIR(status.st_mode):
            raise error(f"{origin}: is a directory, not a file")
        if not stat.S_ISREG(status.st_mode):
            raise error(f"{origin}: not a regular file (a device or a pipe?)")
        if status.st_size > MAX_FILE_BYTES:
            raise error(f"{origin}: {status.st_size} bytes, more than the {MAX_FILE_BYTES} a file may have")
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{origin}: no such file") from None
    except IsADirectoryError:
        raise error(f"{origin}: is a directory, not a file") from None
    except UnicodeDecodeError:
        raise error(f"{origin}: not a text file (not UTF-8)") from None
    except OSError as problem:
        raise error(f"{origin}: cannot read ({problem.strerror or problem})") from None


def read_yaml(path: str | os.PathLike[str], error: type[Exception]) -> object:
    """The document of a YAML file, every failure as one line of ``error``."""
    return parse_yaml(read_text(path, error), str(path), error)
