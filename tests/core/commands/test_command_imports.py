"""A command imports what it needs and no more: the heavy packages (scikit-learn ~1.8 s, numba ~0.7
s, rosbags) stay out of the commands that do not use them. Each command runs in a fresh interpreter;
what it imported is read from ``sys.modules`` after it ran (no timing: which modules, not how fast).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ebn_testing.networks import network_file

HEAVY = ("sklearn", "numba", "rosbags", "rclpy")

_RUN = f"""
import contextlib, io, json, sys
from ebn_core.cli import main
with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):
    main(sys.argv[1:])
print(json.dumps(sorted({{name.split(".")[0] for name in sys.modules}} & set({HEAVY!r}))))
"""


def _heavy_imports(*arguments: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", _RUN, *arguments], capture_output=True, text=True, timeout=120, check=True
    )
    return set(json.loads(done.stdout.splitlines()[-1]))


@pytest.mark.parametrize(
    ("arguments", "allowed"),
    [
        (("--help",), set()),
        (("learn", "--help"), set()),
        (("show", "NET"), set()),
        (("dot", "NET"), set()),
        (("bench", "--help"), set()),
        (("replay", "--help"), set()),
    ],
)
def test_a_command_imports_no_heavy_package_it_does_not_use(
    arguments: tuple[str, ...], allowed: set[str]
) -> None:
    net = str(network_file("go_to_ball_hand_made"))
    assert _heavy_imports(*(net if a == "NET" else a for a in arguments)) <= allowed


def test_a_saved_tree_loads_and_runs_without_scikit_learn(tmp_path: Path) -> None:
    from ebn_core.learning.learner import Learner
    from ebn_core.learning.tree import save_tree
    from ebn_core.worlds.episode import record_demonstrations

    result = Learner("go_to_ball").fit(record_demonstrations("exp1", 10, seed=1))
    assert result.tree is not None
    path = tmp_path / "tree.json"
    save_tree(result.tree, path)
    program = f"""
import sys
from ebn_core.learning.tree import TreePolicy
policy = TreePolicy({str(path)!r})
print(policy([1.0, 0.0, 3.0, 1.0]).label, "sklearn" in sys.modules)
"""
    done = subprocess.run(
        [sys.executable, "-c", program], capture_output=True, text=True, timeout=120, check=True
    )
    label, imported = done.stdout.split()
    assert label and imported == "False"
