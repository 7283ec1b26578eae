"""The hand-built networks of the tests, kept as YAML files in ``tests/data/networks``.

A test that needs a small known network loads it by name instead of building it in Python, so
each network is written once, reads like the files users keep, and goes through the same loader.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

from ebn_core.ebn.network import Network, Parameters
from ebn_core.ebn.network_file import load_network
from ebn_testing import DATA

NETWORKS = DATA / "networks"


def network_file(name: str) -> Path:
    """The path of ``tests/data/networks/<name>.yaml`` (raises if there is no such network)."""
    path = NETWORKS / f"{name}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in NETWORKS.glob("*.yaml")))
        raise FileNotFoundError(f"no test network {name!r} in {NETWORKS} (known: {known})")
    return path


def hand_built_network(name: str, parameters: Parameters | None = None) -> Network:
    """The network ``name``, with other parameters when given."""
    network = load_network(network_file(name))
    return network if parameters is None else dataclasses.replace(network, parameters=parameters)


def copy_network(name: str, destination: Path) -> Path:
    """Copy the network ``name`` to ``destination`` (a node or command reads it from there)."""
    shutil.copyfile(network_file(name), destination)
    return destination
