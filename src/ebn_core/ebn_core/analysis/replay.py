"""Replaying recorded demonstrations through a network offline (``ebn replay``).

The network runs over a demonstration's recorded percepts step by step, exactly as in execution
(one :class:`~ebn_core.ebn.policy.NetworkPolicy` per demonstration, activations and thresholds carried
from step to step), but the world does not follow the network: every step shows the teacher's
situation. For each step the network's command is compared with the teacher's; the report gives
the agreement per demonstration and overall, a confusion matrix of command labels, and the traces
of activation a and execution value h for plotting.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.network import Network, Parameters
from ebn_core.worlds.actions import IDLE
from ebn_core.worlds.demonstration import Demonstration

DEFAULT_TOP_MODULES: Final = 6
IDLE_LABEL: Final = IDLE.label


@dataclass
class DemonstrationReplay:
    """One demonstration replayed: the teacher's and the network's command label per step and the traces."""

    name: str
    teacher: list[str]
    network: list[str]
    ran: list[tuple[str, ...]]
    activation: npt.NDArray[np.float64]  # (steps, modules), after each tick
    execution_value: npt.NDArray[np.float64]  # (steps, modules)
    module_names: tuple[str, ...]

    @property
    def steps(self) -> int:
        """The number of steps replayed."""
        return len(self.teacher)

    @property
    def agreements(self) -> int:
        """Steps on which the network chose the teacher's command."""
        return sum(
            1 for teacher, network in zip(self.teacher, self.network, strict=True) if teacher == network
        )

    @property
    def agreement(self) -> float:
        """The share of steps on which the network chose the teacher's command (1 for no steps)."""
        return self.agreements / self.steps if self.steps else 1.0

    @property
    def idle_steps(self) -> int:
        """Steps on which the teacher's command was idle (the learner takes no pair from them)."""
        return sum(1 for label in self.teacher if label == IDLE_LABEL)

    @property
    def moving_agreements(self) -> int:
        """Agreements on the steps the teacher moved on."""
        return sum(
            1
            for teacher, network in zip(self.teacher, self.network, strict=True)
            if teacher == network and teacher != IDLE_LABEL
        )


@dataclass
class ReplayReport:
    """All replayed demonstrations, the overall agreement and the confusion matrix."""

    replays: list[DemonstrationReplay]
    labels: list[str] = field(default_factory=list)
    confusion: npt.NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64))

    @property
    def steps(self) -> int:
        """Steps over all demonstrations."""
        return sum(replay.steps for replay in self.replays)

    @property
    def agreement(self) -> float:
        """Agreement over all steps of all demonstrations."""
        steps = self.steps
        return sum(replay.agreements for replay in self.replays) / steps if steps else 1.0

    @property
    def idle_steps(self) -> int:
        """Steps on which the teacher was idle, over all demonstrations."""
        return sum(replay.idle_steps for replay in self.replays)

    @property
    def moving_agreement(self) -> float:
        """Agreement over the steps the teacher moved on (the ones ``ebn learn`` takes pairs from)."""
        moving = self.steps - self.idle_steps
        return sum(replay.moving_agreements for replay in self.replays) / moving if moving else 1.0

    def to_json(self) -> dict[str, Any]:
        """The numbers as plain data (what ``ebn replay --json`` prints)."""
        return {
            "demonstrations": [
                {"name": r.name, "steps": r.steps, "agreement": round(r.agreement, 4)} for r in self.replays
            ],
            "steps": self.steps,
            "idle_steps": self.idle_steps,
            "agreement": round(self.agreement, 4),
            "moving_agreement": round(self.moving_agreement, 4),
            "confusion": {
                "labels": self.labels,
                "rows": "teacher",
                "columns": "network",
                "matrix": self.confusion.tolist(),
            },
        }


def replay_demonstration(
    network: Network,
    demonstration: Demonstration,
    *,
    name: str = "",
    parameters: Parameters | None = None,
    reaction: int = 0,
) -> DemonstrationReplay:
    """Run the network over one demonstration's percepts (state carried between steps).

    With a ``reaction`` d the network is shown at step t what the teacher saw when giving the
    command of step t: the percepts of step max(0, t - d) (:mod:`ebn_core.learning.reaction`).
    """
    from ebn_core.ebn.policy import NetworkPolicy  # the engine's numba kernels: loaded when replaying

    policy = NetworkPolicy(network, parameters)
    policy.reset(demonstration.situation)
    modules = len(network.modules)
    activation = np.zeros((demonstration.steps, modules))
    execution = np.zeros((demonstration.steps, modules))
    chosen: list[str] = []
    ran: list[tuple[str, ...]] = []
    for step in range(demonstration.steps):
        command = policy(demonstration.percepts[max(0, step - reaction)])
        chosen.append(command.label)
        ran.append(policy.ran_names())
        tick = policy.last_tick
        if tick is not None:
            activation[step] = tick.activation
            execution[step] = tick.execution_value
    return DemonstrationReplay(
        name or demonstration.situation.name,
        [command.label for command in demonstration.commands],
        chosen,
        ran,
        activation,
        execution,
        tuple(module.name for module in network.modules),
    )


def replay(
    network: Network,
    demonstrations: Sequence[Demonstration],
    *,
    names: Sequence[str] | None = None,
    parameters: Parameters | None = None,
    reactions: Sequence[int] | None = None,
) -> ReplayReport:
    """Replay every demonstration and gather the agreement and the confusion matrix
    (``reactions``: each demonstration's reaction in steps, default 0: as recorded)."""
    replays = [
        replay_demonstration(
            network,
            demonstration,
            name=names[index] if names else "",
            parameters=parameters,
            reaction=reactions[index] if reactions is not None else 0,
        )
        for index, demonstration in enumerate(demonstrations)
    ]
    seen = {label for r in replays for label in (*r.teacher, *r.network)}
    # the network's actions in its order (its skill's), then their combinations, then idle
    singles = [label for label in network.action_names if label in seen]
    labels = singles + sorted(seen - set(singles) - {IDLE_LABEL}) + [IDLE_LABEL] * (IDLE_LABEL in seen)
    index = {label: position for position, label in enumerate(labels)}
    confusion = np.zeros((len(labels), len(labels)), dtype=np.int64)
    for r in replays:
        for teacher, chosen in zip(r.teacher, r.network, strict=True):
            confusion[index[teacher], index[chosen]] += 1
    return ReplayReport(replays, labels, confusion)


def plot_replay(
    result: DemonstrationReplay, path: str | Path, *, top: int = DEFAULT_TOP_MODULES, title: str = ""
) -> None:
    """A PNG of activation a and execution value h of the top modules over one demonstration.

    The top modules are those with the largest peak execution value. Below the two panels, a strip
    marks per step the teacher's command and the network's, with disagreements highlighted.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = np.arange(result.steps)
    peak = result.execution_value.max(axis=0) if result.steps else np.zeros(len(result.module_names))
    chosen = [int(k) for k in np.argsort(-peak, kind="stable")[:top]]
    figure, (top_axis, middle_axis, bottom_axis) = plt.subplots(
        3, 1, figsize=(11, 7.5), sharex=True, gridspec_kw={"height_ratios": [3, 3, 1.4]}
    )
    colours = plt.get_cmap("tab10")
    for position, k in enumerate(chosen):
        colour = colours(position % 10)
        label = result.module_names[k]
        top_axis.plot(steps, result.activation[:, k], color=colour, label=label, linewidth=1.6)
        middle_axis.plot(steps, result.execution_value[:, k], color=colour, label=label, linewidth=1.6)
        ran_here = [step for step in steps if label in result.ran[step]]
        middle_axis.scatter(ran_here, result.execution_value[ran_here, k], color=colour, s=22, zorder=3)
    top_axis.set_ylabel("activation a")
    middle_axis.set_ylabel("execution value h")
    middle_axis.text(
        0.01, 0.95, "dots: the module ran", transform=middle_axis.transAxes, va="top", fontsize=9
    )
    top_axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9, title="modules (top by h)")
    for axis in (top_axis, middle_axis):
        axis.grid(alpha=0.3)
    labels = sorted({*result.teacher, *result.network}, key=lambda text: (text == "none", text))
    rows = {label: position for position, label in enumerate(labels)}
    bottom_axis.scatter(
        steps,
        [rows[label] + 0.12 for label in result.teacher],
        marker="o",
        s=30,
        color="black",
        label="teacher",
    )
    agree = [t == n for t, n in zip(result.teacher, result.network, strict=True)]
    bottom_axis.scatter(
        steps,
        [rows[label] - 0.12 for label in result.network],
        marker="x",
        s=34,
        color=["tab:green" if same else "tab:red" for same in agree],
        label="network (red: differs)",
    )
    bottom_axis.set_yticks(range(len(labels)), labels)
    bottom_axis.set_ylim(-0.6, len(labels) - 0.4)
    bottom_axis.set_xlabel("step")
    bottom_axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    bottom_axis.grid(alpha=0.3, axis="x")
    figure.suptitle(title or f"{result.name}: agreement with the teacher {100 * result.agreement:.0f} %")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
