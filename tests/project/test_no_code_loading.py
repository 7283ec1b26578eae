"""Nothing the project loads can run code.

Users exchange network files, goals and discretization files, decision trees and bags. The source
check reads every module of the project (by its syntax tree, so comments and docstrings do not
count) and refuses pickle, joblib and their kin, eval/exec/compile, YAML loaders other than the
safe ones, numpy loading with pickles, and imports whose module name is computed, except the few
whose names come from a fixed registry or are validated. Then each loader is handed a file that
would run a command if it were deserialized unsafely, and must refuse it without running it.
"""

from __future__ import annotations

import ast
import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from ebn_testing import REPO

PYTHON_SHEBANG = b"#!/usr/bin/env python"
SOURCES = sorted(
    path
    for folder in ("src", "scripts", "bench")
    for path in (REPO / folder).rglob("*")
    if path.is_file()
    and ".egg-info" not in str(path)
    and "__pycache__" not in path.parts
    and (path.suffix == ".py" or (path.suffix == "" and path.read_bytes()[:40].startswith(PYTHON_SHEBANG)))
)
FORBIDDEN_MODULES = {
    "pickle",
    "_pickle",
    "cPickle",
    "joblib",
    "dill",
    "cloudpickle",
    "shelve",
    "marshal",
    "torch",
}
FORBIDDEN_CALLS = {"eval", "exec", "compile", "__import__"}
FORBIDDEN_ATTRIBUTES = {
    "unsafe_load",
    "unsafe_load_all",
    "full_load",
    "full_load_all",
    "Loader",
    "FullLoader",
    "UnsafeLoader",
    "CLoader",
    "CFullLoader",
    "CUnsafeLoader",
    "read_pickle",
    "load_pickle",
}
SAFE_YAML_LOADERS = {"SafeLoader", "CSafeLoader", "BaseLoader", "CBaseLoader", "SAFE_LOADER"}
# import_module with a computed name: where the name comes from and why that is safe
COMPUTED_IMPORTS = {
    "src/ebn_core/ebn_core/_exports.py": "the subpackages' _PUBLIC re-export tables (fixed names)",
    "src/ebn_core/ebn_core/plugins.py": "entry points of ebn.commands / ebn.benchmarks (installed packages)",
    "src/ebn_core/ebn_core/worlds/registry.py": "the built-in worlds (fixed names), ebn.worlds entry points "
    "(installed packages) and the modules a user names in EBN_WORLDS or world:= (code they run anyway)",
    "src/ebn_core/ebn_core/experiments/suites.py": "the built-in suites (fixed names) and a registered "
    "world's own experiment_suite",
    "src/ebn_ros/ebn_ros/programs/play.py": "a bag's message type, checked: a ROS interface package only",
}
PAYLOAD = "!!python/object/apply:os.system ['touch {marker}']"


def _violations(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    relative = str(path.relative_to(REPO))
    found = []
    for node in ast.walk(tree):
        where = f"{relative}:{getattr(node, 'lineno', 0)}"
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
            found += [f"{where}: import {name}" for name in names if name.split(".")[0] in FORBIDDEN_MODULES]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in FORBIDDEN_MODULES:
            found.append(f"{where}: from {node.module} import")
        elif isinstance(node, ast.Attribute) and node.attr in FORBIDDEN_ATTRIBUTES:
            found.append(f"{where}: .{node.attr}")
        elif isinstance(node, ast.Call):
            function = node.func
            name = function.id if isinstance(function, ast.Name) else getattr(function, "attr", "")
            keywords = {k.arg: k.value for k in node.keywords}
            if isinstance(function, ast.Name) and name in FORBIDDEN_CALLS:
                found.append(f"{where}: {name}()")
            if name in ("load", "load_all") and _module_of(function) == "yaml":
                loader = keywords.get("Loader") or (node.args[1] if len(node.args) > 1 else None)
                loader_name = getattr(loader, "attr", getattr(loader, "id", None))
                if loader_name not in SAFE_YAML_LOADERS:
                    found.append(f"{where}: yaml.{name} without a safe Loader")
            if name == "YAML":  # ruamel: only typ='safe'
                typ = keywords.get("typ")
                if not (isinstance(typ, ast.Constant) and typ.value == "safe"):
                    found.append(f"{where}: ruamel YAML() not typ='safe'")
            allow = keywords.get("allow_pickle")
            if allow is not None and not (isinstance(allow, ast.Constant) and allow.value is False):
                found.append(f"{where}: allow_pickle")
            computed = not (node.args and isinstance(node.args[0], ast.Constant))
            if name == "import_module" and computed and relative not in COMPUTED_IMPORTS:
                found.append(f"{where}: import_module of a computed name")
    return found


def _module_of(function: ast.expr) -> str | None:
    if isinstance(function, ast.Attribute) and isinstance(function.value, ast.Name):
        return function.value.id
    return None


def test_the_source_check_sees_every_package_and_catches_what_it_should(tmp_path: Path) -> None:
    folders = {path.relative_to(REPO).parts[1] for path in SOURCES if path.parts[len(REPO.parts)] == "src"}
    assert {"ebn_core", "ebn_ros", "ebn_sim_node", "ebn_teach_node", "ebn_exec_node"} <= folders
    bad = tmp_path / "bad.py"
    bad.write_text(
        "import pickle\nimport yaml, numpy as np, importlib\nfrom joblib import load\n"
        "yaml.load(text)\nyaml.load(text, Loader=yaml.FullLoader)\nyaml.unsafe_load(text)\n"
        "np.load('x.npy', allow_pickle=True)\neval('1')\nimportlib.import_module(name)\n"
        "yaml.load(text, Loader=yaml.CSafeLoader)\n"
    )
    original = REPO
    try:
        globals()["REPO"] = tmp_path
        found = _violations(bad)
    finally:
        globals()["REPO"] = original
    assert len(found) == 9, found  # everything but the last line


def test_no_module_of_the_project_can_deserialize_code() -> None:
    found = [violation for path in SOURCES for violation in _violations(path)]
    assert not found, "\n".join(found)


def test_the_exceptions_are_still_there() -> None:
    # an entry of COMPUTED_IMPORTS that no longer needs it must go, so the list stays honest
    for relative in COMPUTED_IMPORTS:
        text = (REPO / relative).read_text(encoding="utf-8")
        assert "import_module(" in text, relative


def test_loaders_refuse_python_tags_without_running_them(tmp_path: Path) -> None:
    from ebn_core.ebn.goals import GoalsError, load_goals
    from ebn_core.ebn.network_file import NetworkFileError, load_network
    from ebn_core.learning.discretize import DiscretizationError, load_discretization

    cases: list[tuple[Callable[[Path], object], type[Exception], str]] = [
        (
            load_network,
            NetworkFileError,
            "format: ebn-network\nversion: 1\nsource: {x: PAYLOAD}\n"
            "propositions: []\ngoals: []\nmodules: []\n",
        ),
        (load_network, NetworkFileError, "PAYLOAD\n"),
        (load_goals, GoalsError, "goals: PAYLOAD\n"),
        (load_discretization, DiscretizationError, "percepts: PAYLOAD\n"),
    ]
    for index, (loader, error, text) in enumerate(cases):
        marker = tmp_path / f"ran-{index}"
        file = tmp_path / f"file-{index}.yaml"
        file.write_text(text.replace("PAYLOAD", PAYLOAD.format(marker=marker)))
        with pytest.raises(error) as caught:
            loader(file)
        assert str(file) in str(caught.value) and "\n" not in str(caught.value)
        assert not marker.exists(), f"{loader.__name__} ran the command"
        file.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00")  # and a file that is not text at all
        with pytest.raises(error) as caught:
            loader(file)
        assert "\n" not in str(caught.value)


def test_a_bag_whose_metadata_carries_a_python_tag_is_skipped_without_running_it(tmp_path: Path) -> None:
    from ebn_core.io.bags import BagError, write_demonstration_bag
    from ebn_core.skills.bag_source import read_demonstration_bag
    from ebn_core.worlds.episode import record_demonstrations

    (demonstration,) = record_demonstrations("exp1", 1, seed=3)
    bag = write_demonstration_bag(demonstration, tmp_path / "bags")
    marker = tmp_path / "ran"
    metadata = bag / "metadata.yaml"
    evil = f"custom_data:\n    evil: {PAYLOAD.format(marker=marker)}"
    metadata.write_text(metadata.read_text().replace("custom_data:", evil, 1))
    with pytest.raises(BagError):
        read_demonstration_bag(bag)
    assert not marker.exists()


def test_a_bag_cannot_make_ebn_play_import_a_module() -> None:
    from ebn_ros.programs.play import PlayError, message_class

    assert message_class("geometry_msgs/msg/PointStamped").__name__ == "PointStamped"
    for msgtype in ("this/msg/Zen", "antigravity/msg/Fly", "ebn_core.commands.demo/msg/X", "os/msg/Path"):
        with pytest.raises(PlayError):
            message_class(msgtype)
    assert "this" not in sys.modules and "antigravity" not in sys.modules


def _only_plain_json(value: object) -> bool:
    if isinstance(value, dict):
        return all(isinstance(key, str) and _only_plain_json(item) for key, item in value.items())
    if isinstance(value, list):
        return all(_only_plain_json(item) for item in value)
    return value is None or isinstance(value, bool | int | float | str)


def test_the_saved_decision_tree_and_network_are_readable_text(tmp_path: Path) -> None:
    from ebn_core.cli import main
    from ebn_core.ebn.network_file import load_network
    from ebn_core.io.bags import write_demonstration_bag
    from ebn_core.learning.tree import TreePolicy, load_tree
    from ebn_core.worlds.episode import record_demonstrations

    for demonstration in record_demonstrations("exp1", 6, seed=9):
        write_demonstration_bag(demonstration, tmp_path / "bags")
    network, tree = tmp_path / "net.yaml", tmp_path / "tree.json"
    arguments = ["learn", str(tmp_path / "bags"), "--goals", "go_to_ball", "--discretization", "expert"]
    assert main([*arguments, "-o", str(network), "--tree-out", str(tree)]) == 0
    for path in (network, tree):
        text = path.read_bytes().decode("utf-8")  # text, not a binary blob
        assert "!!" not in text and "base64" not in text.lower()
    document = json.loads(tree.read_text(encoding="utf-8"))
    assert document["format"] == "ebn-tree" and document["trees"]
    assert _only_plain_json(document)  # numbers, strings, lists and mappings: nothing to execute
    assert load_tree(tree).trees and TreePolicy(tree)(np.array([2000.0, 60.0, 5000.0, 0.0])) is not None
    assert load_network(network).modules
