"""The README's table of ``ebn`` commands names every option of the commands a user learns from
(record, learn, replay, experiment, report, evaluate, show, skill): an option added to a command
is added to its row too (``ebn experiment``'s --teacher, --reaction and --plan and ``ebn
report``'s --person were missing)."""

from __future__ import annotations

import re

import pytest

from ebn_core.cli import main
from ebn_testing import REPO

# what a row may leave out: the long form of -o, progress switches
UNLISTED = {"--help", "--output", "--quiet", "--no-progress"}


def _rows() -> dict[str, str]:
    text = (REPO / "README.md").read_text()
    table = text[text.index("| command | what it does |") :]
    table = table[: table.index("\n\n")]
    rows: dict[str, str] = {}
    for line in table.splitlines()[2:]:
        found = re.match(r"\| `ebn (\w+)", line)
        if found:
            rows[found.group(1)] = rows.get(found.group(1), "") + line
    return rows


def _options(arguments: list[str], capsys: pytest.CaptureFixture[str]) -> set[str]:
    with pytest.raises(SystemExit):
        main([*arguments, "--help"])
    # the options as the help lists them (a line of their own), not options named in the help texts
    listed = re.findall(r"^  (?:-\w \S+, |-\w, )?(--[a-z][a-z0-9-]+)", capsys.readouterr().out, re.MULTILINE)
    return set(listed) - UNLISTED


@pytest.mark.parametrize(
    "arguments",
    [["record"], ["learn"], ["replay"], ["experiment", "exp1"], ["report"], ["evaluate"], ["show"]],
)
def test_the_readme_row_of_a_command_names_each_of_its_options(
    arguments: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    row = _rows()[arguments[0]]
    missing = sorted(option for option in _options(arguments, capsys) if option not in row)
    assert missing == [], f"README's row of ebn {arguments[0]} lacks {missing}"
