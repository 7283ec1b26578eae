"""The teach node's teaching session over ROS: buttons in, the session's actions carried out, its state out.

:class:`~ebn_core.teaching.session.TeachingSession` (pure) decides; :class:`SessionControl` feeds it
the session buttons' presses (per /joy source, :class:`~ebn_core.teaching.session.ButtonEdges`),
carries out what it asks (the sim's /sim/end, /sim/next and /sim/repeat services, the recorder's
set-apart and drop) and publishes its state latched on /teach/session for the teleop window. What a
simulator does on a robot without one, and what a begun take means for answering, are the node's
(``on_begin``, ``on_episode_action``).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.node import Node
from std_srvs.srv import Trigger

from ebn_core.teaching import session as teaching
from ebn_core.teaching.session import Action, ButtonEdges, SessionButtons, TeachingSession
from ebn_ros.qos import reliable
from ebn_teach_node.recorder import DemonstrationRecorder

SESSION_TOPIC = "/teach/session"
# the session's actions a simulator carries out, which the node does itself on a robot
EPISODE_ACTIONS = (teaching.END_EPISODE, teaching.NEXT_SITUATION, teaching.REPEAT_SITUATION)
RELEASE_SITUATION = "release_situation"  # corrections: the held situation's clock runs from start
_SIM_SERVICES = {
    teaching.END_EPISODE: "/sim/end",
    teaching.NEXT_SITUATION: "/sim/next",
    teaching.REPEAT_SITUATION: "/sim/repeat",
    RELEASE_SITUATION: "/sim/start",
}
END_REASON_KEY = "end_reason"  # custom_data: why the person's demonstration ended (Back, B, Y)


class SessionControl:
    """A teaching session wired to ROS.

    Args:
        node: Publishes the status and calls the sim's services.
        session: The state machine.
        buttons: The session's buttons on the gamepad.
        recorder: Sets bags apart and drops them as the session says.
        on_begin: Called for each take the person starts (let the answers through).
        on_episode_action: On a robot without a simulator, carries out the sim's part (END_EPISODE,
            NEXT_SITUATION, REPEAT_SITUATION); None: the sim's services do.
    """

    def __init__(
        self,
        node: Node,
        session: TeachingSession,
        buttons: SessionButtons,
        recorder: DemonstrationRecorder,
        *,
        on_begin: Callable[[Action], None],
        on_episode_action: Callable[[Action], None] | None = None,
    ) -> None:
        self.node = node
        self.session = session
        self.edges = ButtonEdges(buttons)
        self.recorder = recorder
        self.on_begin = on_begin
        self.on_episode_action = on_episode_action
        self.status_publisher = node.create_publisher(
            DiagnosticStatus, SESSION_TOPIC, reliable(1, latched=True)
        )
        self._finished_logged = False  # the FINISHED line goes to the log once per finish
        self.sim_services: dict[str, Any] = {}
        if on_episode_action is None:
            self.sim_services = {
                kind: node.create_client(Trigger, name) for kind, name in _SIM_SERVICES.items()
            }
        node.create_timer(1.0, self.publish_status)
        self.publish_status()

    @property
    def may_drive(self) -> bool:
        """True while the person's (or the network's) commands may reach the robot."""
        return self.session.may_drive

    def joy(self, source: Hashable, buttons: Sequence[int]) -> None:
        """A /joy message the stick accepted: its newly pressed session buttons act."""
        for button in self.edges.presses(source, buttons):
            self.carry_out(self.session.press(button))

    def forget(self, source: Hashable) -> None:
        """A /joy source fell silent: its held buttons count as released."""
        self.edges.forget(source)

    def carry_out(self, actions: list[Action]) -> None:
        """Do what the session asks, then publish its state."""
        for action in actions:
            if action.kind == teaching.END_EPISODE and action.episode is not None and action.reason:
                self.recorder.mark(action.episode, END_REASON_KEY, action.reason)  # not the sim's "timeout"
            if action.kind == teaching.BEGIN:
                self.node.get_logger().info(self._beginning())
                self.on_begin(action)
            elif action.kind in EPISODE_ACTIONS and self.on_episode_action is not None:
                self.on_episode_action(action)
            elif action.kind in self.sim_services:
                self.request(action.kind)
            elif action.kind == teaching.DISCARD_BAG and action.episode is not None:
                self.recorder.set_apart(action.episode, teaching.DISCARDED_FOLDER, action.reason)
            elif action.kind == teaching.INTERRUPT_BAG and action.episode is not None:
                if self.on_episode_action is not None:
                    self.on_episode_action(action)  # a robot's take cut: no end state to step to
                self.recorder.set_apart(action.episode, teaching.INTERRUPTED_FOLDER, action.reason)
            elif action.kind == teaching.DROP and action.episode is not None:
                self.recorder.drop(action.episode)
        self.publish_status()

    def request(self, kind: str) -> None:
        """Ask the sim (``kind``: a session action it carries out, or RELEASE_SITUATION); a refusal
        is logged and shown to the person, and the session goes on from what the sim holds."""
        client = self.sim_services.get(kind)
        if client is None:
            return
        if not client.service_is_ready():
            self.node.get_logger().warn(f"{client.srv_name} is not available: is the sim running?")
        future = client.call_async(Trigger.Request())
        future.add_done_callback(lambda done: self._answered(kind, client.srv_name, done))

    def _answered(self, kind: str, service: str, done: Any) -> None:
        response = done.result() if done.exception() is None else None
        if response is None or response.success:
            return
        self.node.get_logger().warn(f"{service} refused: {response.message}")
        if kind != RELEASE_SITUATION:
            self.carry_out(self.session.refused(kind, response.message))

    def _beginning(self) -> str:
        """The log line of a take the person started."""
        status = self.session.status()
        if self.session.corrections:
            run = self.session.current.number if self.session.current is not None else status.number
            return f"correction run {run}: the network drives, hold the deadman to take over"
        return f"recording demonstration {status.number}"

    def publish_status(self) -> None:
        """The session's state, latched on /teach/session."""
        status = self.session.status()
        finished = self.session.phase == teaching.FINISHED
        if finished and not self._finished_logged:
            # a person looking at the terminal, not the window, learns here that they are done
            self.node.get_logger().info(f"session {status.lines()[0]}")
        self._finished_logged = finished
        message = DiagnosticStatus(name="teach session", message=status.lines()[0], hardware_id="teach")
        message.values = [KeyValue(key=key, value=value) for key, value in status.values().items()]
        self.status_publisher.publish(message)
