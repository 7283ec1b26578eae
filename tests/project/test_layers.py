"""ebn_core's subpackages form layers: every import goes down (or stays inside its subpackage), and
no module imports itself back through others. ebn_core never imports rclpy or a ROS package.

The order is docs/architecture.md's picture; a new subpackage takes its place in LAYERS.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from ebn_testing import REPO

CORE = REPO / "src" / "ebn_core" / "ebn_core"
# Lower number = lower layer. A module may import its own subpackage and any lower layer.
LAYERS: dict[str, int] = {
    "worlds": 0,
    "io": 1,
    "teaching": 1,
    "ebn": 2,
    "skills": 3,  # a skill holds its goals (ebn.goals); the learner and everything above read skills
    "learning": 4,
    "analysis": 5,
    "experiments": 6,
    "report": 7,
    "commands": 8,
    "benchmarks": 8,
    "plugins": 8,  # finds the commands and benchmarks (entry points) for cli and `ebn bench`
    "cli": 9,
    "__init__": 0,
    "_exports": 0,
}
ROS_PACKAGES = ("rclpy", "ebn_ros", "ebn_sim_node", "ebn_teach_node", "ebn_exec_node", "launch")


def _module_name(path: Path) -> str:
    parts = path.relative_to(CORE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, *, top_level_only: bool) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), filename=str(path))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found: list[tuple[int, str]] = []
    for node in nodes:
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
            # `from ebn_core.ebn import engine` imports the module ebn_core.ebn.engine
            found += [(node.lineno, f"{node.module}.{alias.name}") for alias in node.names]
    return found


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_every_import_of_ebn_core_goes_down_its_layers() -> None:
    wrong: list[str] = []
    for path in sorted(CORE.rglob("*.py")):
        here = _layer(_module_name(path))
        assert here in LAYERS, f"{path}: subpackage {here!r} has no place in LAYERS (this file)"
        for line, target in _imports(path, top_level_only=False):
            if not target.startswith("ebn_core."):
                continue
            there = _layer(target)
            if there != here and LAYERS.get(there, 99) > LAYERS[here]:
                wrong.append(f"{path.relative_to(REPO)}:{line}: {here} imports {target} (layer {there})")
    assert not wrong, "\n".join(wrong)


def test_ebn_core_never_imports_rclpy_or_a_ros_package() -> None:
    found = [
        f"{path.relative_to(REPO)}:{line}: {target}"
        for path in sorted(CORE.rglob("*.py"))
        for line, target in _imports(path, top_level_only=False)
        if target.split(".")[0] in ROS_PACKAGES
    ]
    assert not found, "\n".join(found)


def test_no_module_of_ebn_core_imports_itself_back_at_import_time() -> None:
    modules = {_module_name(path): path for path in CORE.rglob("*.py")}
    graph = {
        name: {
            target
            for _, target in _imports(path, top_level_only=True)
            if target in modules and target != name
        }
        for name, path in modules.items()
    }
    cycles: list[str] = []
    state: dict[str, int] = {}  # 1 = on the current path, 2 = done

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for target in sorted(graph[name]):
            if state.get(target) == 1:
                cycles.append(" -> ".join([*path[path.index(target) :], target]))
            elif target not in state:
                visit(target, [*path, target])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])
    assert not cycles, "\n".join(cycles)


def test_ebn_core_names_no_module_of_a_ros_package_even_as_a_string() -> None:
    # A registry of "package.module" strings is an import too (import_module); ROS packages plug
    # themselves in through entry points instead. Package names alone (to start executables) are fine.
    found = [
        f"{path.relative_to(REPO)}:{node.lineno}: {node.value!r}"
        for path in sorted(CORE.rglob("*.py"))
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and any(node.value.startswith(f"{package}.") for package in ROS_PACKAGES if package != "launch")
    ]
    assert not found, "\n".join(found)


def test_each_subpackage_states_the_layer_this_test_places_it_in() -> None:
    # The docstrings are what a reader sees first; they drifted once (worlds said 1, this table 0).
    wrong: list[str] = []
    for init in sorted(CORE.glob("*/__init__.py")):
        subpackage = init.parent.name
        docstring = ast.get_docstring(ast.parse(init.read_text())) or ""
        stated = re.search(r"\bLayer (\d+)\b", docstring)
        if stated is None:
            wrong.append(f"{init.relative_to(REPO)}: its docstring states no 'Layer N'")
        elif int(stated.group(1)) != LAYERS[subpackage]:
            wrong.append(
                f"{init.relative_to(REPO)}: says Layer {stated.group(1)}, LAYERS has {LAYERS[subpackage]}"
            )
    assert not wrong, "\n".join(wrong)


def test_the_architecture_page_numbers_the_layers_as_this_test_does() -> None:
    page = (REPO / "docs" / "architecture.md").read_text()
    placed = {name: int(number) for number, name in re.findall(r"^\| (\d+) \| `(\w+)/` \|", page, re.M)}
    subpackages = {init.parent.name for init in CORE.glob("*/__init__.py")}
    assert set(placed) == subpackages, f"docs/architecture.md's table lists {sorted(placed)}"
    assert placed == {name: LAYERS[name] for name in placed}
