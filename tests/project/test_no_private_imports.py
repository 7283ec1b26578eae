"""The tests, the docs' measurement scripts and the benchmarks use the packages' public names only:
no ``from ebn_core.x import _name`` (nor a private module), no ``module._name`` of a module they
imported, so a module's private helpers stay its own to change. What a test needs of a module
gets a public name, or is tested through one."""

from __future__ import annotations

import ast
from pathlib import Path

from ebn_testing import REPO

PACKAGES = ("ebn", "ebn_core", "ebn_ros", "ebn_sim_node", "ebn_teach_node", "ebn_exec_node")
# where each package's modules are (ebn is ebn_core's command-line package)
SOURCES = {
    "ebn": REPO / "src" / "ebn_core" / "ebn",
    **{name: REPO / "src" / name / name for name in PACKAGES if name != "ebn"},
}


def _is_module(dotted: str) -> bool:
    first, *rest = dotted.split(".")
    if first not in SOURCES:
        return False
    path = SOURCES[first].joinpath(*rest)
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _private_attributes(path: Path, root: Path = REPO) -> list[str]:
    """``file:line: module._name`` for each private attribute taken of an imported project module."""
    tree = ast.parse(path.read_text(), str(path))
    modules: dict[str, str] = {}  # local name -> module
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in PACKAGES:
            for alias in node.names:
                if _is_module(f"{node.module}.{alias.name}"):
                    modules[alias.asname or alias.name] = f"{node.module}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in PACKAGES and alias.asname:
                    modules[alias.asname] = alias.name
    return [
        f"{path.relative_to(root)}:{node.lineno}: {modules[node.value.id]}.{node.attr}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Name)
        and node.value.id in modules
        and node.attr.startswith("_")
        and not node.attr.startswith("__")
    ]


def _private_imports(path: Path, root: Path = REPO) -> list[str]:
    """``file:line: what`` (file relative to ``root``) for each import of a private name or module
    of the project's packages."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in PACKAGES:
            names = [alias.name for alias in node.names if alias.name.startswith("_")]
            if any(part.startswith("_") for part in node.module.split(".")):
                names.append(node.module)
            found += [f"{path.relative_to(root)}:{node.lineno}: {name}" for name in names]
        elif isinstance(node, ast.Import):
            found += [
                f"{path.relative_to(root)}:{node.lineno}: {alias.name}"
                for alias in node.names
                if alias.name.split(".")[0] in PACKAGES
                and any(part.startswith("_") for part in alias.name.split("."))
            ]
    return found


def _checked_files() -> list[Path]:
    return sorted(
        [*(REPO / "tests").rglob("*.py"), *(REPO / "docs").glob("*.py"), *(REPO / "bench").rglob("*.py")]
    )


def test_tests_docs_scripts_and_benchmarks_import_no_private_names() -> None:
    files = _checked_files()
    assert len(files) > 100 and any(path.parent.name == "docs" for path in files)
    found = [entry for path in files for entry in _private_imports(path)]
    assert not found, "private names imported (give them a public name):\n" + "\n".join(found)
    taken = [entry for path in files for entry in _private_attributes(path)]
    assert not taken, "private names of a module used (give them a public name):\n" + "\n".join(taken)


def test_the_check_finds_a_private_import(tmp_path: Path) -> None:
    sample = tmp_path / "sample.py"
    sample.write_text(
        "from ebn_core.io.bags import _header, typestore\n"
        "from ebn_core.learning import tree\n"
        "from numpy import _core\n"  # not the project's
        "import ebn_core.io._private\n"
    )
    found = _private_imports(sample, tmp_path)
    assert found == ["sample.py:1: _header", "sample.py:4: ebn_core.io._private"]
    sample.write_text(
        "from ebn_core.experiments import striker as exp\n"
        "from ebn_core.io.bags import typestore\n"
        "exp._LEARNED.clear()\n"
        "exp.skill('striker')\n"
        "typestore()._private\n"  # an object's attribute, not the module's
        "print(exp.__name__)\n"
    )
    assert _private_attributes(sample, tmp_path) == ["sample.py:3: ebn_core.experiments.striker._LEARNED"]
