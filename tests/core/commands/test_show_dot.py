"""``ebn show`` and ``ebn dot`` on a saved network; every command of this part has --help."""

from __future__ import annotations

from pathlib import Path

import pytest

from ebn_core import cli
from ebn_core.commands import dot as dot_command
from ebn_core.ebn.network_file import save_network
from ebn_testing import require_program
from ebn_testing.networks import hand_built_network


@pytest.fixture
def network_path(tmp_path: Path) -> Path:
    path = tmp_path / "kick.yaml"
    save_network(hand_built_network("kick_approach_search_relevance"), path)
    return path


def test_show_prints_goals_modules_resources_parameters_and_link_counts(
    network_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main(["show", str(network_path)]) == 0
    out = capsys.readouterr().out
    assert "3 propositions, 1 goals, 3 competence modules, 1 resources, 4 links" in out
    assert "score: condition scored; importance 0.8; relevance ballVisible" in out
    assert "K: ballNear -> walk -> scored (0.6)  [legs 1]" in out
    assert "S: always -> turn_left -> ballVisible (0.7), not ballNear (0.3)  [_global]" in out
    assert "legs: capacity 1" in out and "_global: implicit, unlimited" in out
    assert "beta: 0.5" in out and "t_norm: min" in out
    assert "goal 1, protected_goal 0, successor 2, conflictor 1; total 4" in out
    assert "source: learned_from=hand" in out


def test_show_lists_links_with_their_weights_on_request(
    network_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main(["show", str(network_path), "--links"]) == 0
    out = capsys.readouterr().out
    assert "goal: score -> K via scored (weight 0.54)" in out
    assert "successor: K -> A via ballNear (weight 0.81)" in out
    assert "conflictor: K -> S via not ballNear (weight -0.24)" in out


def test_show_reports_a_bad_file_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("format: ebn-network\nversion: 9\npropositions: []\ngoals: []\nmodules: []\n")
    assert cli.main(["show", str(path)]) == 1
    err = capsys.readouterr().err.strip()
    assert err == f"ebn show: {path}: version: unknown version 9; this program reads version 1"


def test_dot_writes_goals_modules_and_signed_links(
    network_path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output = tmp_path / "kick.dot"
    assert cli.main(["dot", str(network_path), "-o", str(output)]) == 0
    text = output.read_text()
    assert text.startswith('digraph "kick" {') and text.rstrip().endswith("}")
    assert '"goal:score" [shape=ellipse' in text
    assert '"module:K" [shape=box, label="K\\nballNear\\n-> walk"]' in text
    assert '"goal:score" -> "module:K" [color="#2e7d32", label="scored 0.54"' in text
    assert '"module:K" -> "module:A" [color="#2e7d32", label="ballNear 0.81"' in text
    assert '"module:K" -> "module:S" [color="#c62828", style=dashed, label="not ballNear -0.24"' in text
    assert text.count('" -> "') == 4  # one edge per link


def test_dot_to_standard_output_with_only_some_kinds(
    network_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main(["dot", str(network_path), "--kinds", "conflictor"]) == 0
    out = capsys.readouterr().out
    assert "style=dashed" in out and "#2e7d32" not in out
    assert cli.main(["dot", str(network_path), "--kinds", "predecessor"]) == 2


def test_dot_renders_svg_and_png_with_graphviz(network_path: Path, tmp_path: Path) -> None:
    require_program("dot", "graphviz")
    output = tmp_path / "graph.dot"
    assert cli.main(["dot", str(network_path), "-o", str(output), "--format", "svg"]) == 0
    assert "<svg" in (tmp_path / "graph.svg").read_text()
    assert cli.main(["dot", str(network_path), "-o", str(output), "--format", "png"]) == 0
    assert (tmp_path / "graph.png").read_bytes().startswith(b"\x89PNG")


def test_dot_without_graphviz_keeps_the_dot_text_and_says_so(
    network_path: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(dot_command.shutil, "which", lambda name: None)
    output = tmp_path / "graph.dot"
    assert cli.main(["dot", str(network_path), "-o", str(output), "--format", "svg"]) == 1
    assert output.read_text().startswith("digraph")
    assert not (tmp_path / "graph.svg").exists()
    assert "Graphviz's 'dot' is not installed" in capsys.readouterr().err


@pytest.mark.parametrize(
    "command", [["show", "--help"], ["dot", "--help"], ["bench", "--help"], ["bench", "engine", "--help"]]
)
def test_every_command_has_help(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exited:
        cli.main(command)
    assert exited.value.code == 0
    assert "usage: ebn" in capsys.readouterr().out
