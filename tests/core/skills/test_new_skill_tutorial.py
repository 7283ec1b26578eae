"""docs/new_skill.md's commands, run as written: a skill no code knows, learned and run offline."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from ebn_testing import REPO

TUTORIAL = REPO / "docs" / "new_skill.md"
BLOCK = re.compile(r"```(\w+)([^\n]*)\n(.*?)```", re.S)


@pytest.mark.timeout(240)
def test_the_tutorial_teaches_a_new_skill_that_reaches_its_goal(tmp_path: Path) -> None:
    commands = []
    for language, info, body in BLOCK.findall(TUTORIAL.read_text()):
        target = re.search(r"file=(\S+)", info)
        if target:
            (tmp_path / target.group(1)).write_text(body)
        elif language == "bash":
            commands.append(body)
    assert len(commands) >= 4 and (tmp_path / "face_marker.yaml").exists()
    environment = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    run = subprocess.run(
        ["bash", "-e", "-c", "\n".join(commands)],
        cwd=tmp_path, env=environment, capture_output=True, text=True, timeout=220,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "the teacher reached the goal in" in run.stdout
    assert "skill: face_marker (recorded in the file)" in run.stdout
    replay = json.loads((tmp_path / "replay.json").read_text())
    assert replay["agreement"] > 0.8
    result = json.loads((tmp_path / "success.json").read_text())
    assert result["situations"] == 50
    assert result["success"] >= 0.7
