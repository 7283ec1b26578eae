"""What the measuring programs (bench ros, soak) start and read: the loop's parameters, a default
network, and a process's CPU time and memory from /proc."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

DEFAULT_DEMONSTRATIONS = 60
DEFAULT_SEED = 1


def default_network(folder: Path) -> Path:
    """A go-to-ball network learned from 60 of the scripted teacher's demonstrations (seed 1)."""
    from ebn_core.ebn.network_file import save_network
    from ebn_core.learning.learner import Learner
    from ebn_core.worlds.episode import record_demonstrations

    demonstrations = record_demonstrations("exp1", DEFAULT_DEMONSTRATIONS, seed=DEFAULT_SEED)
    network = Learner("go_to_ball").fit(demonstrations).network
    target = folder / "go_to_ball.yaml"
    save_network(network, target)
    return target


def executor_params(
    network: Path, *, status: bool = False, rate: float | None = None, realtime_priority: int = 0
) -> dict[str, Any]:
    """The executor's parameters: the network, /ebn/status on or off, the control rate if given."""
    params: dict[str, Any] = {"network_files": [str(network)], "status": status}
    if rate is not None:
        params["rate"] = rate
    if realtime_priority:
        params["realtime_priority"] = realtime_priority
    return params


def sim_params(
    *,
    episodes: int,
    results_file: Path | None = None,
    realtime_rate: float | None = None,
    realtime_priority: int = 0,
) -> dict[str, Any]:
    """The sim's parameters for experiment 1's test situations without markers: lockstep, or real
    time at ``realtime_rate`` Hz."""
    params: dict[str, Any] = {"experiment": "exp1", "split": "test", "episodes": episodes, "markers": False}
    if results_file is not None:
        params["results_file"] = str(results_file)
    if realtime_rate is not None:
        params.update(stepping="realtime", rate=realtime_rate)
    if realtime_priority:
        params["realtime_priority"] = realtime_priority
    return params


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def rss_mib(pid: int) -> float:
    """Resident set size of a process (VmRSS) in MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise ValueError(f"process {pid} reports no VmRSS")
