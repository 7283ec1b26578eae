"""Many demonstration bags at once: bag directories, bare ``.mcap`` files, folders of bags, globs.

What ``ebn learn``, ``ebn replay`` and ``scripts/demo`` read. Every bag is read on its own (one at
a time, nothing kept but the demonstration), so memory grows with the demonstrations only, not
with the number of files; a bag that cannot be used is skipped with a one-line reason instead of
stopping the read.
"""

from __future__ import annotations

import glob
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Final

from ebn_core.io.bags import BagError
from ebn_core.worlds.demonstration import Demonstration

CORRECTIONS_FOLDER: Final = "corrections"  # bags/<skill>/corrections/: correction bags, read with the rest
# Where a teaching session puts bags that must not reach the learner (bags/<skill>/<folder>/): never read.
DISCARDED_FOLDER: Final = "discarded"
INTERRUPTED_FOLDER: Final = "interrupted"
SET_APART_FOLDERS: Final = (DISCARDED_FOLDER, INTERRUPTED_FOLDER)

Progress = Callable[[int, int], None]
"""Called after each bag with (bags done, bags in all)."""


def _holds_own_mcap(folder: Path) -> bool:
    """Whether a folder without metadata.yaml is a bag (a killed recording, to be reported as such).

    A bag directory holds ``<folder>[_N].mcap`` (or one .mcap if renamed) and no subfolders; a
    folder with bag directories beside bare .mcap files is a folder of bags.
    """
    mcaps = list(folder.glob("*.mcap"))
    if any(mcap.stem == folder.name or mcap.stem.startswith(folder.name + "_") for mcap in mcaps):
        return True
    return len(mcaps) == 1 and not any(child.is_dir() for child in folder.iterdir())


def expand_bag_argument(pattern: str) -> list[Path]:
    """Bag paths of one argument: a bag (directory with metadata.yaml, or .mcap), a folder of bags, a glob."""
    if glob.has_magic(pattern):
        matched: list[Path] = []
        for match in sorted(glob.glob(pattern)):
            matched.extend(expand_bag_argument(match))
        return matched
    path = Path(pattern)
    if path.is_dir() and not (path / "metadata.yaml").exists() and not _holds_own_mcap(path):
        # A folder of bags: its bag directories and bare .mcap files, in name order. The teaching
        # session's discarded/ and interrupted/ hold what the person threw away: never read from
        # a folder (name one explicitly to look at it); corrections/ holds bags to read.
        found: list[Path] = []
        for child in sorted(path.iterdir()):
            if child.is_dir() and child.name in SET_APART_FOLDERS:
                continue
            if child.is_dir() and child.name == CORRECTIONS_FOLDER:
                found.extend(expand_bag_argument(str(child)))
            elif child.is_dir() or child.suffix == ".mcap":
                found.append(child)
        return found
    return [path]


def load_demonstrations(
    paths_or_globs: Sequence[str | os.PathLike[str]],
    *,
    read: Callable[[Path], Demonstration],
    skill: str | None = None,
    progress: Progress | None = None,
) -> tuple[list[Demonstration], list[tuple[str, str]]]:
    """Read demonstrations from bags: bag directories, bare ``.mcap`` files, folders of bags, globs.

    Args:
        paths_or_globs: What the user named; each is expanded by :func:`expand_bag_argument`.
        skill: Skip bags of another skill (None: keep every skill).
        progress: Called after each bag with (done, total), e.g. for a progress line.
        read: Reads one bag (raising :class:`BagError`): a skill file's percepts with
            :func:`ebn_core.skills.bag_source.demonstration_reader` (the paper's world without one).

    Returns:
        The demonstrations read, in argument and name order, and the skipped files with a
        one-line reason each (unreadable, truncated, missing topic, a different ``skill`` than
        asked for, no steps).
    """
    # (path, None): a bag to read; (argument, reason): skipped before reading, reported in place
    work: list[tuple[str | Path, str | None]] = []
    seen: set[Path] = set()
    for argument in paths_or_globs:
        expanded = expand_bag_argument(str(argument))
        if not expanded:
            reason = "an empty folder, no bags" if Path(argument).is_dir() else "no such file or no match"
            work.append((str(argument), reason))
        for path in expanded:
            if path not in seen:
                seen.add(path)
                work.append((path, None))
    total = sum(1 for _, why in work if why is None)
    demonstrations: list[Demonstration] = []
    skipped: list[tuple[str, str]] = []
    done = 0
    for item, before in work:
        if before is not None:
            skipped.append((str(item), before))
            continue
        demonstration, why = _read(Path(item), skill, read)
        if demonstration is not None:
            demonstrations.append(demonstration)
        else:
            skipped.append((str(item), why))
        done += 1
        if progress is not None:
            progress(done, total)
    return demonstrations, skipped


def _read(
    path: Path, skill: str | None, read: Callable[[Path], Demonstration]
) -> tuple[Demonstration | None, str]:
    """The demonstration of one bag, or None and why it is skipped."""
    if not path.exists():
        return None, "no such file or directory"
    try:
        demonstration = read(path)
    except BagError as error:
        reason = str(error)
        # The bag reader's messages name the file already; the report names it once.
        for prefix in (f"{path}: ", f"{path.resolve()}: "):
            reason = reason.removeprefix(prefix)
        return None, reason
    if skill is not None and demonstration.skill != skill:
        return None, f"holds skill {demonstration.skill!r}, not {skill!r}"
    if demonstration.steps == 0:
        return None, "has no steps"
    return demonstration, ""
