"""The executor's /ebn/status message (no node state but the message it fills in).

What the executor shares with the other nodes (stamps, /cmd_vel, the percept positions) is
:mod:`ebn_ros.conversions`'.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from ebn_core.io.wire import stamp_to_sec_nanosec
from ebn_core.worlds.actions import Command

STATUS_NAME: Final = "ebn/executor"
HARDWARE_ID: Final = "ebn_exec_node"


class StatusMessage:
    """/ebn/status of one network: a summary (what ran, the command, thresholds) and per module a,
    e, h. The message is built once for the network's modules; :meth:`update` writes a tick's values
    into it (a few string fields per module instead of ~5 new messages per module and tick) and
    returns it. Publishing serialises the message at once, so the one instance can be reused.
    """

    def __init__(self, module_names: Sequence[str], actions: Sequence[str]) -> None:
        self.module_names = tuple(module_names)
        self._ran = KeyValue(key="ran", value="")
        self._command = KeyValue(key="command", value="")
        self._thresholds: dict[str, KeyValue] = {}
        self._summary = DiagnosticStatus(name=STATUS_NAME, hardware_id=HARDWARE_ID)
        self._summary.values = [self._ran, self._command]
        self._modules: list[tuple[KeyValue, KeyValue, KeyValue, KeyValue]] = []
        statuses = [self._summary]
        for name, action in zip(self.module_names, actions, strict=True):
            values = (KeyValue(key="a"), KeyValue(key="e"), KeyValue(key="h"), KeyValue(key="ran"))
            self._modules.append(values)
            statuses.append(
                DiagnosticStatus(
                    level=DiagnosticStatus.OK,
                    name=f"ebn/module/{name}",
                    message=action,
                    hardware_id=HARDWARE_ID,
                    values=list(values),
                )
            )
        self.message = DiagnosticArray()
        self.message.status = statuses

    def update(
        self,
        stamp: int,
        activation: Sequence[float],
        executability: Sequence[float],
        execution_value: Sequence[float],
        ran: Sequence[str],
        command: Command,
        thresholds: dict[str, float],
        note: str = "",
    ) -> DiagnosticArray:
        """The message with one tick's values (``note``: a warning, e.g. invalid percepts)."""
        sec, nanosec = stamp_to_sec_nanosec(stamp)
        self.message.header.stamp.sec = sec
        self.message.header.stamp.nanosec = nanosec
        summary = self._summary
        summary.level = DiagnosticStatus.OK if not note else DiagnosticStatus.WARN
        summary.message = note or f"ran: {', '.join(ran) or 'nothing'}"
        self._ran.value = ",".join(ran)
        self._command.value = command.label
        if thresholds.keys() != self._thresholds.keys():
            self._thresholds = {name: KeyValue(key=f"threshold.{name}") for name in thresholds}
            summary.values = [self._ran, self._command, *self._thresholds.values()]
        for name, value in thresholds.items():
            self._thresholds[name].value = f"{value:.6g}"
        ran_set = set(ran)
        for k, (a, e, h, module_ran) in enumerate(self._modules):
            a.value = f"{activation[k]:.6g}"
            e.value = f"{executability[k]:.6g}"
            h.value = f"{execution_value[k]:.6g}"
            module_ran.value = "true" if self.module_names[k] in ran_set else "false"
        return self.message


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
    """/ebn/status of one tick as a new message (see :class:`StatusMessage`)."""
    return StatusMessage(module_names, actions).update(
        stamp, activation, executability, execution_value, ran, command, thresholds, note
    )
