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


def require_program(name: str, package: str) -> str:
    """The path of program ``name``; skips the test where it is missing, but fails it on CI.

    ``scripts/setup`` installs ``package`` (a Debian package) where it may (root with apt-get, as
    on CI), so on CI (``CI`` set, as ``.ci/run`` does) a missing program is a broken set-up, not a
    reason to skip.
    """
    import os
    import shutil

    import pytest

    found = shutil.which(name)
    if found is not None:
        return found
    message = f"{name} is not installed (Debian package {package}; scripts/setup installs it as root)"
    if os.environ.get("CI"):
        pytest.fail(message)
    pytest.skip(message)
