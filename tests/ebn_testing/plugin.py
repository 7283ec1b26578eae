"""Fixtures for the whole suite. ROS tests get their own DDS domain and stay on this machine."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import settings

from ebn_testing import REPO
from ebn_testing.ros import Nodes, RosProbe

# `pytest --hypothesis-profile=long`: the fuzz tests' long run (they read the profile's name and make
# 20,000 examples each); the profile must exist before pytest parses that option, hence here.
settings.register_profile("long", deadline=None, max_examples=2_000)

# Cross-process tests talk over DDS; keep them on localhost and away from other runs.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def repo() -> Path:
    """The repository's root folder."""
    return REPO


# Start at a place that depends on the pid, so two test sessions on one machine rarely share domains.
_domain_counter = [int(os.environ.get("EBN_TEST_DOMAIN_BASE", str(40 + os.getpid() % 150)))]


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """A fresh ROS_DOMAIN_ID for one test (processes it starts inherit it)."""
    _domain_counter[0] = 40 + ((_domain_counter[0] - 40 + 1) % 150)
    domain = _domain_counter[0]
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain


@pytest.fixture
def nodes(ros_domain: int) -> Iterator[Nodes]:
    """Start installed executables in this test's ROS domain; all are killed on teardown."""
    with tempfile.TemporaryDirectory(prefix=f"ebn-ros-{ros_domain}-") as log_dir:
        started = Nodes(Path(log_dir))
        try:
            yield started
        finally:
            started.close()


@pytest.fixture
def probe(ros_domain: int) -> Iterator[RosProbe]:
    """An rclpy node in the test process, in this test's ROS domain."""
    del ros_domain
    node = RosProbe()
    try:
        yield node
    finally:
        node.close()
