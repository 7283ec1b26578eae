"""The executor's /ebn/status message (pure function, no node state).

What the executor shares with the other nodes (stamps, /cmd_vel, the percept positions) is
:mod:`ebn_ros.conversions`'.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from ebn_core.worlds.actions import Command
from ebn_ros.conversions import time_message

STATUS_NAME: Final = "ebn/executor"


def status_message(
    stamp: int,
    module_names: Sequence[str],
    actions: Sequence[str],
    activation: Sequence[float],
    executability: Sequence[float],
    execution_value: Sequence[float],
    ran: Sequence[str],
    command: Command,
    thresholds: dict[str, float],
    note: str = "",
) -> DiagnosticArray:
    """/ebn/status: a summary (what ran, the command, thresholds) and per module a, e, h."""
    array = DiagnosticArray()
    array.header.stamp = time_message(stamp)
    summary = DiagnosticStatus(
        level=DiagnosticStatus.OK if not note else DiagnosticStatus.WARN,
        name=STATUS_NAME,
        message=note or f"ran: {', '.join(ran) or 'nothing'}",
        hardware_id="ebn_exec_node",
        values=[
            KeyValue(key="ran", value=",".join(ran)),
            KeyValue(key="command", value=command.label),
            *(KeyValue(key=f"threshold.{name}", value=f"{value:.6g}") for name, value in thresholds.items()),
        ],
    )
    statuses = [summary]
    for k, name in enumerate(module_names):
        statuses.append(
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=f"ebn/module/{name}",
                message=actions[k],
                hardware_id="ebn_exec_node",
                values=[
                    KeyValue(key="a", value=f"{activation[k]:.6g}"),
                    KeyValue(key="e", value=f"{executability[k]:.6g}"),
                    KeyValue(key="h", value=f"{execution_value[k]:.6g}"),
                    KeyValue(key="ran", value="true" if name in ran else "false"),
                ],
            )
        )
    array.status = statuses
    return array
