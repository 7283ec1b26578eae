"""The network file: exact round trip, and a one-line error naming the entry for each kind of mistake."""

from __future__ import annotations

import contextlib
import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from ebn_core.benchmarks.synthetic import random_network
from ebn_core.ebn.network import (
    CompetenceModule,
    Effect,
    Goal,
    Literal,
    Network,
    Parameters,
    Proposition,
    Resource,
    Trapezoid,
)
from ebn_core.ebn.network_file import (
    FORMAT_VERSION,
    NetworkFileError,
    dumps_network,
    load_network,
    loads_network,
    network_from_dict,
    network_to_dict,
    save_network,
)


def sample_network() -> Network:
    """A network using every feature of the format."""
    near = Proposition("ball.near", Trapezoid("ball.distance", -math.inf, -math.inf, 300.0, 400.0), "close")
    far = Proposition("ball.far", Trapezoid("ball.distance", 300.0, 400.0, math.inf, math.inf))
    ahead = Proposition("ahead", Trapezoid("ball.bearing", -20.0, -0.1, 1 / 3, 20.000000000000004))
    reached = Proposition("reached")
    return Network(
        propositions=(near, far, ahead, reached),
        goals=(
            Goal("go_to_ball", (Literal("reached"),), 0.6),
            Goal("keep_close", (Literal("ball.far", True),), 0.1 + 0.2, (Literal("ahead"),)),
        ),
        modules=(
            CompetenceModule(
                "approach",
                (Literal("ahead"), Literal("ball.near", True)),
                "walk",
                (Effect(Literal("ball.near"), 0.9), Effect(Literal("reached"), 1e-07)),
                {"legs": 1},
            ),
            CompetenceModule("search", (), "turn_left", (Effect(Literal("ahead"), 2 / 3),), {}),
            CompetenceModule("lift", (), "turn_right", (), {"legs": 1, "arms": 2}),
        ),
        resources=(Resource("legs", 1), Resource("arms", 3)),
        parameters=Parameters(
            beta=0.25, t_norm="product", sigmoid=True, decay="subtractive", max_steps=3, synchronous=False
        ),
        source={"learned_from": ["bags/a", "bags/b"], "seed": 7, "notes": {"method": "tree"}},
    )


def test_save_then_load_gives_the_same_network(tmp_path: Path) -> None:
    network = sample_network()
    path = tmp_path / "net.yaml"
    save_network(network, path)
    loaded = load_network(path)
    assert loaded == network
    assert loaded.goals[1].importance == 0.1 + 0.2  # repr-exact floats, not rounded
    assert loaded.propositions[2].membership == network.propositions[2].membership
    assert dumps_network(loaded) == path.read_text()


def test_random_networks_round_trip_through_text() -> None:
    for seed in range(5):
        network = random_network(30, seed=seed, resources=3, global_share=0.3, relevance_share=0.5)
        assert loads_network(dumps_network(network)) == network


def test_file_is_human_readable_yaml_with_the_documented_layout() -> None:
    text = dumps_network(sample_network())
    data = yaml.safe_load(text)
    assert data["format"] == "ebn-network" and data["version"] == FORMAT_VERSION
    assert "precondition: [ahead, not ball.near]" in text
    assert "{percept: ball.distance, trapezoid: [-.inf, -.inf, 300.0, 400.0]}" in text
    assert data["modules"][0]["effects"][0] == {"literal": "ball.near", "probability": 0.9}
    assert data["parameters"]["t_norm"] == "product"


def test_missing_parameters_take_their_defaults() -> None:
    data = network_to_dict(sample_network())
    data["parameters"] = {"beta": 0.3}
    assert network_from_dict(data).parameters == Parameters(beta=0.3)
    del data["parameters"], data["resources"], data["source"]
    data["modules"] = [module for module in data["modules"] if not module["resources"]]
    network = network_from_dict(data)
    assert network.parameters == Parameters() and network.resources == () and network.source == {}


def _edited(change: Any) -> dict[str, Any]:
    data = network_to_dict(sample_network())
    change(data)
    return data


def _set(path: tuple[Any, ...], value: Any) -> Any:
    def change(data: dict[str, Any]) -> None:
        target = data
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value

    return change


def _delete(path: tuple[Any, ...]) -> Any:
    def change(data: dict[str, Any]) -> None:
        target = data
        for key in path[:-1]:
            target = target[key]
        del target[path[-1]]

    return change


ERRORS = [
    (
        _set(("modules", 0, "effects", 0, "probability"), 1.7),
        "modules[0].effects[0].probability: 1.7 is outside [0, 1]",
    ),
    (
        _set(("modules", 0, "effects", 0, "probability"), -0.1),
        "modules[0].effects[0].probability: -0.1 is outside",
    ),
    (
        _set(("modules", 0, "precondition", 1), "not ball.close"),
        "modules[0].precondition[1]: unknown proposition 'ball.close'",
    ),
    (
        _set(("modules", 0, "effects", 1, "literal"), "scored"),
        "modules[0].effects[1].literal: unknown proposition 'scored'",
    ),
    (_set(("goals", 0, "condition"), ["nowhere"]), "goals[0].condition[0]: unknown proposition 'nowhere'"),
    (_set(("goals", 1, "relevance"), ["not here"]), "goals[1].relevance[0]: unknown proposition 'here'"),
    (_set(("modules", 0, "resources"), {"wheels": 1}), "modules[0].resources: unknown resource 'wheels'"),
    (_set(("modules", 0, "resources"), {"legs": 0}), "modules[0].resources.legs: 0 is outside [1,"),
    (_set(("modules", 1, "action"), "jump"), "modules[1].action: unknown action 'jump'"),
    (_set(("modules", 2, "name"), "approach"), "modules[2].name: duplicate name 'approach'"),
    (_set(("propositions", 1, "name"), "ahead"), "propositions[2].name: duplicate name 'ahead'"),
    (_set(("resources", 1, "name"), "legs"), "resources[1].name: duplicate name 'legs'"),
    (_set(("goals", 1, "name"), "go_to_ball"), "goals[1].name: duplicate name 'go_to_ball'"),
    (_set(("version",), 2), "version: unknown version 2"),
    (_set(("version",), "1"), "version: unknown version '1'"),
    (_set(("format",), "other"), "format: 'other' is not 'ebn-network'"),
    (_set(("modules", 0, "precondition"), "ahead"), "modules[0].precondition: expected a list, got a string"),
    (
        _set(("modules", 0, "effects", 0), ["ball.near", 0.9]),
        "modules[0].effects[0]: expected a mapping, got a list",
    ),
    (_set(("goals", 0, "importance"), "high"), "goals[0].importance: expected a number, got a string"),
    (_set(("goals", 0, "importance"), True), "goals[0].importance: expected a number, got a boolean"),
    (_set(("goals", 0, "importance"), 1.5), "goals[0].importance: 1.5 is outside [0, 1]"),
    (_set(("goals", 0, "importance"), math.nan), "goals[0].importance: NaN is not allowed"),
    (_set(("modules", 0, "effects", 0, "probability"), math.inf), "probability: inf is not allowed"),
    (_set(("parameters", "beta"), 1.0), "parameters.beta: 1.0 is outside [0, 1)"),
    (_set(("parameters", "gamma"), -0.5), "parameters.gamma: -0.5 is outside [0, inf]"),
    (_set(("parameters", "t_norm"), "max"), "parameters.t_norm: 'max' is not one of min, product"),
    (_set(("parameters", "max_steps"), 2.5), "parameters.max_steps: expected an integer, got a number"),
    (_set(("parameters", "speed"), 2), "parameters: unknown key 'speed'"),
    (
        lambda data: data["parameters"].update(decay="multiplicative", theta_decay=1.5),
        "parameters.theta_decay: 1.5 is outside (0, 1]",
    ),
    (_delete(("modules", 0, "action")), "modules[0]: missing key 'action'"),
    (_delete(("goals",)), "<memory>: missing key 'goals'"),
    (_set(("modules", 0, "colour"), "red"), "modules[0]: unknown key 'colour'"),
    (_set(("extra",), 1), "<memory>: unknown key 'extra'"),
    (_set(("propositions", 0, "membership", "trapezoid"), [1, 2, 3]), "trapezoid: expected 4 points"),
    (_set(("propositions", 0, "membership", "trapezoid"), [3, 2, 1, 0]), "trapezoid: needs a <= b <= c <= d"),
    (
        _set(("propositions", 0, "membership", "trapezoid"), [-math.inf, 0, 1, 2]),
        "infinite points must open a side",
    ),
    (_set(("propositions", 0, "membership", "percept"), "ball.colour"), "unknown percept 'ball.colour'"),
    (_set(("propositions", 0, "name"), "not near"), "propositions[0].name: 'not near' is not a valid name"),
    (_set(("resources", 0, "capacity"), -1), "resources[0].capacity: -1 is outside [1,"),
    (_set(("source",), ["a"]), "source: expected a mapping, got a list"),
    (_set(("goals", 0, "condition"), []), "goals[0].condition: a goal needs at least one literal"),
]


@pytest.mark.parametrize(("change", "message"), ERRORS, ids=[message for _change, message in ERRORS])
def test_each_mistake_is_named_in_a_one_line_message(change: Any, message: str) -> None:
    with pytest.raises(NetworkFileError) as caught:
        network_from_dict(_edited(change))
    text = str(caught.value)
    assert message in text
    assert text.startswith("<memory>: ") and "\n" not in text


def test_load_names_the_file_and_reports_bad_yaml_and_missing_files(tmp_path: Path) -> None:
    path = tmp_path / "net.yaml"
    data = network_to_dict(sample_network())
    data["modules"][2]["effects"] = [{"literal": "ahead", "probability": 1.7}]
    path.write_text(yaml.safe_dump(data))
    expected = r"net\.yaml: modules\[2\]\.effects\[0\]\.probability: 1\.7 is outside \[0, 1\]$"
    with pytest.raises(NetworkFileError, match=expected):
        load_network(path)
    path.write_text("modules: [unclosed\n")
    with pytest.raises(NetworkFileError, match=r"net\.yaml: line \d+, column \d+: not valid YAML"):
        load_network(path)
    path.write_text("- just\n- a list\n")
    with pytest.raises(NetworkFileError, match="expected a mapping, got a list"):
        load_network(path)
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(NetworkFileError, match="not a text file"):
        load_network(path)
    with pytest.raises(NetworkFileError, match="no such file"):
        load_network(tmp_path / "missing.yaml")
    with pytest.raises(NetworkFileError, match="is a directory"):
        load_network(tmp_path)
    path.write_text("format: ebn-network\nversion: 1\npython: !!python/object:os.system ['true']\n")
    with pytest.raises(NetworkFileError, match="not valid YAML"):  # safe_load only
        load_network(path)


yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_loading_is_total_never_another_exception(data: st.DataObject) -> None:
    document: Any = copy.deepcopy(network_to_dict(sample_network()))
    # replace one entry anywhere in a valid document by an arbitrary value
    node: Any = document
    path: list[Any] = []
    while isinstance(node, dict | list) and node and data.draw(st.booleans()):
        key = data.draw(st.sampled_from(sorted(node) if isinstance(node, dict) else list(range(len(node)))))
        path.append(key)
        node = node[key]
    value = data.draw(yaml_values)
    if path:
        parent = document
        for key in path[:-1]:
            parent = parent[key]
        parent[path[-1]] = value
    else:
        document = value
    try:
        network_from_dict(document)
    except NetworkFileError as error:
        assert "\n" not in str(error)


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200))
def test_loading_arbitrary_text_is_total(text: str) -> None:
    with contextlib.suppress(NetworkFileError):
        loads_network(text)
