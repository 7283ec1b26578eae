"""Files and the wire: rosbag2 bags, the ROS wire format as plain values, user YAML files.

Layer 1 (uses ``worlds``). Modules:

- ``bags``: one rosbag2 (MCAP) directory per demonstration, written from raw CDR with one-line
  :class:`BagError`; :func:`read_bag`: any bag's raw messages per topic; ``episode_messages``:
  what a demonstration bag says besides its percepts (a skill reads those:
  :func:`ebn_core.skills.bag_source.read_demonstration_bag` is the one reader of a demonstration).
- ``bag_folders``: :func:`load_demonstrations`, many bags (folders, globs) with skip reasons,
  each read by the reader given.
- ``mcap_records``, ``cdr``: the MCAP records and the five message types, read straight from bytes.
- ``wire``: topic names, message types, frames, stamps and the episode key-values (no rclpy).
- ``yaml_files``: the one safe reader of user YAML files, with one-line errors.
- ``processes``: starting the installed node executables, waiting for them, stopping them by
  signal, their exit status and stderr (no rclpy: ``ebn demo``, the ROS programs and tests).
"""

from __future__ import annotations

from typing import Any

from ebn_core._exports import public_attribute

_PUBLIC: dict[str, str] = {
    "BagError": "bags",
    "BagMessages": "bags",
    "DemonstrationBagWriter": "bags",
    "load_demonstrations": "bag_folders",
    "read_bag": "bags",
    "NodeProcess": "processes",
    "NodeProcesses": "processes",
    "ProcessError": "processes",
    "default_install": "processes",
    "parameter_text": "processes",
    "episode_messages": "bags",
    "read_yaml": "yaml_files",
    "write_demonstration_bag": "bags",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    return public_attribute(__name__, _PUBLIC, name)
