"""Fuzzing the network file: a mutated file either loads or raises NetworkFileError naming the entry.

Valid network files are mutated thousands of times (wrong types, missing and extra keys, unknown
names, huge numbers, NaN and infinities, YAML aliases and cycles, garbled text, empty files) and
loaded. The property: loading never raises anything but :class:`NetworkFileError`; its message is
one line that starts with the file's name and names an entry that exists in the mutated document
(or the YAML position); and a network that loads can be run by the engine and saved again.

The suite makes 4,000 examples (the same ones every run, ~30 s); ``--hypothesis-profile=long``
(registered in conftest.py) makes 20,000 new ones per test.
"""

from __future__ import annotations

import copy
import math
import re
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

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
    NetworkFileError,
    dumps_network,
    load_network,
    loads_network,
    network_to_dict,
)
from ebn_core.ebn.policy import NetworkPolicy
from ebn_testing.yaml_fuzz import (
    DUMPER,
    HUGE_NUMBERS,
    LOADER,
    SPECIAL_FLOATS,
    duplicate_key,
    fuzz_settings,
    get_at,
    mutate,
    paths,
)

ORIGIN = "fuzz.yaml"
_fuzz = fuzz_settings


def _network(resources: int) -> Network:
    """A small but complete network: every section and every optional field is present."""
    inf = math.inf
    propositions = (
        Proposition("ball_near", Trapezoid("ball.distance", -inf, -inf, 300.0, 400.0), "close"),
        Proposition("ball_far", Trapezoid("ball.distance", 300.0, 400.0, inf, inf)),
        Proposition("ball_ahead", Trapezoid("ball.bearing", -25.0, -15.0, 15.0, 25.0)),
        Proposition("obstacle_near", Trapezoid("obstacle.distance", -inf, -inf, 450.0, 550.0)),
        Proposition("scored"),
    )
    goals = (
        Goal("go_to_ball", (Literal("ball_near"), Literal("ball_ahead")), 0.6, (Literal("ball_far"),)),
        Goal("avoid_obstacle", (Literal("obstacle_near", True),), 1.0),
    )
    if resources == 1:
        declared: tuple[Resource, ...] = (Resource("legs", 1),)
        needs = [{"legs": 1}] * 3
    else:
        declared = (Resource("translation", 1), Resource("rotation", 1))
        needs = [{"translation": 1}, {"rotation": 1}, {"rotation": 1}]
    modules = (
        CompetenceModule(
            "approach",
            (Literal("ball_far"), Literal("ball_ahead")),
            "walk",
            (Effect(Literal("ball_near"), 0.8), Effect(Literal("ball_far", True), 0.7)),
            needs[0],
        ),
        CompetenceModule(
            "face_left",
            (Literal("ball_ahead", True),),
            "turn_left",
            (Effect(Literal("ball_ahead"), 0.4),),
            needs[1],
        ),
        CompetenceModule(
            "face_right",
            (Literal("ball_ahead", True), Literal("obstacle_near", True)),
            "turn_right",
            (Effect(Literal("ball_ahead"), 0.4), Effect(Literal("obstacle_near", True), 0.1)),
            needs[2],
        ),
    )
    parameters = Parameters(beta=0.5, gamma=0.9, delta=0.8, theta=0.6, theta_decay=0.9)
    source = {"learned_from": "bags/go_to_ball", "demonstrations": 90, "cuts": [300.0, 15.5]}
    return Network(propositions, goals, modules, declared, parameters, source)


BASES = [network_to_dict(_network(1)), network_to_dict(_network(2))]
BASE_TEXTS = [dumps_network(_network(1)), dumps_network(_network(2))]  # as save_network writes them


# Names that are unknown, reserved, read as a negation, or blank; and real names in wrong places.
ODD_NAMES = [
    "",
    " ",
    "ball_near ",
    "not",
    "not ",
    "not ball_near",
    "not not ball_near",
    "_global",
    "legs",
    "rotation",
    "walk",
    "turn_left",
    "jump",
    "ball.distance",
    "ball.range",
    "approach",
    "go_to_ball",
    "ebn-network",
    "x\ny",
    "\t",
    "ünïcödé",
    "a" * 300,
]
EXTRA_KEYS = ["format", "notes", "probability", "name"]


@st.composite
def mutated_documents(draw: Any) -> Any:
    """A valid network file's data with one to four mutations."""
    data = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 4))):
        data = mutate(data, draw, ODD_NAMES, EXTRA_KEYS)
    return data


_ENTRY = re.compile(r"^[A-Za-z_]\w*(?:\[\d+\])*(?:\.[A-Za-z_]\w*(?:\[\d+\])*)*$")
_TOKEN = re.compile(r"([A-Za-z_]\w*)|\[(\d+)\]")
_TOP_LEVEL = ("missing key", "unknown key", "expected a mapping", "keys must be strings", "not valid YAML")
_YAML_POSITION = re.compile(r"^line \d+, column \d+: ")  # the YAML layer: a position in the text


def _resolve(data: Any, entry: str) -> tuple[bool, Any]:
    """Walk ``modules[3].effects[0].probability`` in the data: (found, node)."""
    node = data
    for name, index in _TOKEN.findall(entry):
        try:
            node = node[int(index)] if index else node[name]
        except (KeyError, IndexError, TypeError):
            return False, None
    return True, node


def _check_error(error: NetworkFileError, data: Any) -> None:
    """The message is one line, starts with the file, and names an entry that exists in ``data``."""
    message = str(error)
    assert "\n" not in message and "\r" not in message, message
    assert message.startswith(f"{ORIGIN}: "), message
    assert len(message) < 600, message
    rest = message[len(ORIGIN) + 2 :]
    # the loader's catch-all means validation missed a case: the message would name no entry
    assert not rest.startswith("invalid network:"), message
    if _YAML_POSITION.match(rest) or rest.startswith(_TOP_LEVEL):
        return
    entry, separator, what = rest.partition(": ")
    assert separator and _ENTRY.match(entry), f"no entry named in {message!r}"
    found, node = _resolve(data, entry)
    assert found, f"{message!r} names {entry!r}, which is not in the document"
    missing = re.match(r"missing key '([^']*)'", what)
    if missing:
        assert isinstance(node, dict) and missing.group(1) not in node, message
    if what.startswith("unknown key "):
        assert isinstance(node, dict), message
        assert any(what.startswith(f"unknown key {key!r};") for key in node), message


def _check_loaded(network: Network) -> None:
    """A network that loads can be run by the engine and saved again unchanged."""
    policy = NetworkPolicy(network)
    for percepts in ([250.0, 3.0, 5000.0, 0.0], [2500.0, -170.0, -20.0, 45.0]):
        policy(np.array(percepts))
    again = loads_network(dumps_network(network), ORIGIN)
    assert again.modules == network.modules and again.goals == network.goals
    assert again.propositions == network.propositions and again.parameters == network.parameters


def _load(text: str, data: Any) -> None:
    try:
        network = loads_network(text, ORIGIN)
    except NetworkFileError as error:
        _check_error(error, data)
    else:
        _check_loaded(network)


def test_the_base_files_load_and_run() -> None:
    for base in BASES:
        text = yaml.safe_dump(base, sort_keys=False)
        network = loads_network(text, ORIGIN)
        _check_loaded(network)


@_fuzz(2_000)
@given(mutated_documents())
def test_mutated_documents_load_or_fail_naming_the_entry(data: Any) -> None:
    # the SafeDumper writes shared and recursive objects as anchors and aliases (&id001 / *id001)
    try:
        text = yaml.dump(data, Dumper=DUMPER, sort_keys=False, allow_unicode=True)
    except (RecursionError, yaml.representer.RepresenterError):
        return  # not a YAML document: nothing a user could hand the loader
    _load(text, yaml.load(text, Loader=LOADER))


@_fuzz(1_500)
@given(
    st.sampled_from(BASES),
    st.lists(
        st.tuples(
            st.sampled_from(("delete", "insert", "truncate", "duplicate_line", "indent")),
            st.floats(0.0, 1.0),
            st.text(alphabet=" \n\t:-[]{},&*!?|>'\"#%@`~.0123456789abcxyz", min_size=1, max_size=6),
        ),
        min_size=1,
        max_size=4,
    ),
)
def test_garbled_text_loads_or_fails_with_one_line(base: Any, edits: list[tuple[str, float, str]]) -> None:
    text = BASE_TEXTS[BASES.index(base)]
    for operation, where, inserted in edits:
        at = int(where * len(text))
        if operation == "delete":
            text = text[:at] + text[at + len(inserted) :]
        elif operation == "insert":
            text = text[:at] + inserted + text[at:]
        elif operation == "truncate":
            text = text[:at]
        else:
            lines = text.split("\n")
            line = min(int(where * len(lines)), len(lines) - 1)
            if operation == "duplicate_line":
                lines.insert(line, lines[line])
            else:
                lines[line] = "  " + lines[line]
            text = "\n".join(lines)
    try:
        data = yaml.load(text, Loader=LOADER)
    except Exception:
        data = None  # the loader must report it as not valid YAML
    _load(text, data)


@_fuzz(500)
@given(
    st.sampled_from([p for p in paths(BASES[0]) if isinstance(get_at(BASES[0], p), int | float)]),
    st.one_of(st.sampled_from(HUGE_NUMBERS + SPECIAL_FLOATS), st.floats(), st.integers()),
)
def test_every_number_replaced_by_an_extreme_one(path: tuple[Any, ...], number: float) -> None:
    data = copy.deepcopy(BASES[0])
    get_at(data, path[:-1])[path[-1]] = number
    _load(yaml.dump(data, Dumper=DUMPER, sort_keys=False), data)


@pytest.mark.parametrize(
    "text",
    [
        "",
        " ",
        "\n\n",
        "---",
        "---\n...\n",
        "~",
        "null",
        "[]",
        "{}",
        "0",
        "ebn-network",
        "- a\n- b",
        "format: ebn-network",
        "format: ebn-network\nversion: 1",
        "\ufeff",
        "%YAML 1.1\n---\n",
        "[" * 5000,
        "{a: " * 3000,
        "- " * 3000 + "x",
        "&a [*a]",
        "&a {x: *a}",
        "*undefined",
        "!!python/object/apply:os.system ['true']",
        "!!binary aGVsbG8=",
        "!!set {a, b}",
        "? [a, b]\n: c",
        "a: 1\na: 2",
        "\x00",
        "\x85\u2028",
    ],
)
def test_empty_and_degenerate_documents_fail_with_one_line(text: str) -> None:
    try:
        data = yaml.load(text, Loader=LOADER)
    except Exception:
        data = None
    with pytest.raises(NetworkFileError) as caught:
        loads_network(text, ORIGIN)
    _check_error(caught.value, data)


def _laughs(levels: int) -> str:
    """YAML whose aliases expand to 10**levels nodes (the 'billion laughs')."""
    lines = ["source:", "  l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    for level in range(1, levels + 1):
        lines.append(f"  l{level}: &l{level} [" + ", ".join([f"*l{level - 1}"] * 10) + "]")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("place", ["format", "version", "goals", "modules", "parameters", "source_only"])
def test_alias_expansion_is_neither_slow_nor_expanded(place: str) -> None:
    # 10**9 nodes if anything walks or prints it in full; it must fail (or load) at once
    head = "format: ebn-network\nversion: 1\n"
    body = "propositions: [{name: p}]\ngoals: [{name: g, condition: [p], importance: 1}]\nmodules: []\n"
    if place == "source_only":
        text = head + _laughs(8) + body
    else:
        document = yaml.safe_load(head + body)
        document[place] = "PLACEHOLDER"
        text = _laughs(8) + yaml.safe_dump(document).replace("PLACEHOLDER", "*l8")
    started = time.perf_counter()
    try:
        network = loads_network(text, ORIGIN)
    except NetworkFileError as error:
        assert "\n" not in str(error) and len(str(error)) < 600
    else:
        assert place == "source_only"
        _check_loaded(network)
    assert time.perf_counter() - started < 2.0


def test_files_that_are_not_text_fail_with_one_line(tmp_path: Path) -> None:
    cases = {
        "binary.yaml": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe",
        "latin1.yaml": "format: ebn-network # caf\u00e9".encode("latin-1"),
        "nul.yaml": b"format: ebn-network\x00\n",
    }
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
    (tmp_path / "folder.yaml").mkdir()
    for name in [*cases, "folder.yaml", "missing.yaml"]:
        path = tmp_path / name
        with pytest.raises(NetworkFileError) as caught:
            load_network(path)
        message = str(caught.value)
        assert message.startswith(f"{path}: ") and "\n" not in message


@_fuzz(300)
@given(st.sampled_from(BASES), st.floats(0.0, 1.0))
def test_a_key_given_twice_never_loads(base: Any, where: float) -> None:
    text, key = duplicate_key(yaml.safe_dump(base, sort_keys=False), where)
    assert key is not None
    with pytest.raises(NetworkFileError) as caught:
        loads_network(text, ORIGIN)
    message = str(caught.value)
    assert message.startswith(f"{ORIGIN}: line ") and "duplicate key" in message and "\n" not in message
