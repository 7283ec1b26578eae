"""The modules of ``ebn_core.skills`` import one another without a loop, lazy imports included.

``model`` is the data, ``filters`` and ``steps`` work on it (``steps`` runs the filters), the file
reader builds it: an import inside a function is a loop all the same, only hidden until it runs.
"""

from __future__ import annotations

import ast
from pathlib import Path

import ebn_core.skills

PACKAGE = Path(ebn_core.skills.__file__).parent


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(path: Path) -> set[str]:
    """The sibling modules ``path`` imports at run time (at the top or in a function)."""
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            return  # for the type checker only: never imported at run time
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("ebn_core.skills."):
            found.add(node.module.split(".")[2])
        elif isinstance(node, ast.ImportFrom) and node.module == "ebn_core.skills":
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("ebn_core.skills."):
                    found.add(alias.name.split(".")[2])
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text()))
    return found - {path.stem}


def test_the_skills_modules_import_one_another_without_a_loop() -> None:
    graph = {path.stem: _imports(path) for path in PACKAGE.glob("*.py") if path.stem != "__init__"}
    assert graph["model"] <= {"extractors"}, graph["model"]
    assert "steps" not in graph["filters"] and "filters" not in graph["model"]
    state: dict[str, int] = {}

    def visit(name: str, path: list[str]) -> None:
        if state.get(name) == 2 or name not in graph:
            return
        assert state.get(name) != 1, " -> ".join([*path[path.index(name) :], name])
        state[name] = 1
        for target in sorted(graph[name]):
            visit(target, [*path, name])
        state[name] = 2

    for name in sorted(graph):
        visit(name, [])


def test_no_module_is_called_commands_beside_the_commands_package() -> None:
    assert not (PACKAGE / "commands.py").exists()
    assert (PACKAGE / "action_twists.py").exists()
