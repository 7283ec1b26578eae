"""The measurement scripts beside the docs run, and the docs name only scripts that exist.

docs/*.md quote numbers with the command that measured them, often ``python docs/<script>.py``.
A script that no longer starts (an import renamed under it) or a page naming a script that was
removed would leave a number nobody can re-measure. ruff lints the scripts (scripts/test); here
each must start and print its usage with ``--help``, and every ``docs/<name>.py`` a page or the
README names must be there.
"""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from ebn_testing import REPO

SCRIPTS = sorted((REPO / "docs").glob("*.py"))
PAGES = [*sorted((REPO / "docs").glob("*.md")), REPO / "README.md"]
NAMED = re.compile(r"docs/([A-Za-z0-9_]+\.py)")


def test_there_are_measurement_scripts_to_check() -> None:
    assert SCRIPTS, "no docs/*.py found: the glob or the layout changed"


@pytest.mark.parametrize("script", SCRIPTS, ids=[path.name for path in SCRIPTS])
def test_each_measurement_script_starts_and_prints_its_usage(script: object) -> None:
    completed = subprocess.run(
        [sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert completed.returncode == 0, completed.stderr[-2000:]
    assert completed.stdout.startswith("usage:"), completed.stdout[:500]


def test_every_script_a_page_names_exists() -> None:
    missing = {
        f"{page.relative_to(REPO)}: docs/{name}"
        for page in PAGES
        for name in NAMED.findall(page.read_text(encoding="utf-8"))
        if not (REPO / "docs" / name).is_file()
    }
    assert not missing, sorted(missing)
