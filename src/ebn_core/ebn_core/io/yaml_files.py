"""Reading the YAML files a user gives the project: safe loader only, one-line errors.

Network files, goals files and discretization files all come from people (and from other people's
machines), so they are parsed with the safe loader (libyaml's when it is there: about 20x faster)
and every failure becomes one line that starts with the file's name, raised as the caller's own
error class.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Final

import yaml

SAFE_LOADER: Final = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_MAX_MESSAGE: Final = 200


def parse_yaml(text: str, origin: str, error: type[Exception]) -> object:
    """The document in ``text``; a YAML problem raises ``error("<origin>: ...")`` in one line."""
    try:
        return yaml.load(text, Loader=SAFE_LOADER)
    except yaml.YAMLError as problem:
        # one line: the position and the problem, not PyYAML's multi-line excerpt of the file
        mark = getattr(problem, "problem_mark", None)
        place = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        reason = getattr(problem, "problem", None) or " ".join(str(problem).split())
        raise error(f"{origin}: {place}not valid YAML ({reason})") from None
    except (RecursionError, ValueError, TypeError) as problem:  # e.g. absurdly deep nesting
        reason = " ".join(str(problem).split())[:_MAX_MESSAGE]
        raise error(f"{origin}: not valid YAML ({reason})") from None


def read_text(path: str | os.PathLike[str], error: type[Exception]) -> str:
    """The UTF-8 text of a file; a missing, unreadable or binary file raises ``error`` in one line."""
    origin = str(path)
    try:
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
