"""The test suite's own helpers, loaded as a pytest plugin (``-p ebn_testing.plugin`` in pyproject).

- ``plugin``: the fixtures every test may ask for (``repo``, ``ros_domain``, ``nodes``, ``probe``,
  ``network_data``) and the environment the suite runs in (DDS on localhost, SDL and matplotlib
  headless).
- ``ros``: starting the workspace's installed executables as ``ros2 run`` would, and an rclpy
  probe node in the test process.
- ``networks``: the hand-built networks of the tests, kept as YAML files in ``tests/data/networks``.
"""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
