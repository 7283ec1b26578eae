"""The teach node on a robot without a simulator (``episodes:=session``): it steps on its own clock.

The pure pieces are :mod:`ebn_core.teaching.robot`'s (the sources' history, the tick grid, what
each tick is for the demonstration running); :class:`RobotStepping` wires them to ROS: raw
subscriptions of the skill's sources (and /odom), a timer every ``1/rate`` s, the commands on
/cmd_vel and the bag (:class:`~ebn_teach_node.recorder.RobotRecorder`), and the simulator's part of
the session's actions (end, next, repeat: on a robot, wherever the person puts it).
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any, cast

from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.serialization import serialize_message

from ebn_core.io.wire import ODOM_TOPIC
from ebn_core.skills.model import LATEST, Skill, SkillError
from ebn_core.skills.steps import RawPercepts
from ebn_core.teaching import robot
from ebn_core.teaching import session as teaching
from ebn_core.teaching.robot import (
    PAPER_RATE_HZ,
    PERSON_OUTCOME,
    Missing,
    RobotSteps,
    RobotTakes,
    SourceWarnings,
    end_values,
    robot_situation,
    start_values,
)
from ebn_core.teaching.session import Action, TeachingSession
from ebn_core.worlds.actions import IDLE, Command
from ebn_ros.skill_types import SKILL_MESSAGE_TYPES
from ebn_teach_node.recorder import RobotRecorder


class RobotStepping:
    """Steps, records and ends a robot's demonstrations on the node's clock.

    Args:
        node: Subscribes, times and logs.
        skill: Whose sources make a step.
        rate_hz: Ticks per second (0: the skill's step.rate_hz under latest matching, else 10 Hz).
        source_timeout_s: A source's latest message older than this is missing.
        recorder: The bag of each demonstration.
        publish: Publishes (and returns) the /cmd_vel of a command at a tick.
        command: The stick's command now (idle while the person may not drive).
        carry_out: The session's actions this stepping causes.
        stop: Called with the exit status when the node must stop (a wrong frame).
        finished: True once the node stops (no tick is stepped then).
    """

    def __init__(
        self,
        node: Node,
        skill: Skill,
        *,
        rate_hz: float,
        source_timeout_s: float,
        recorder: RobotRecorder,
        publish: Callable[[Command, int], TwistStamped | Twist],
        command: Callable[[], Command],
        carry_out: Callable[[list[Action]], None],
        stop: Callable[[int], None],
        finished: Callable[[], bool],
        qos: Any,
    ) -> None:
        self.node = node
        self.skill = skill
        self.recorder = recorder
        self.publish = publish
        self.command = command
        self.carry_out = carry_out
        self.stop = stop
        self.finished = finished
        self.session: TeachingSession | None = None  # set by start()
        rate = rate_hz or (skill.step.rate_hz if skill.step.match == LATEST else PAPER_RATE_HZ)
        assert rate is not None
        sources = list(skill.topics)
        recorded = [] if ODOM_TOPIC in skill.topics else [ODOM_TOPIC]
        self.steps = RobotSteps(
            sources,
            round(1e9 / rate),
            {topic: min(skill.step.max_age(topic), source_timeout_s) for topic in sources},
            RawPercepts(skill),
            skill.percept_names,
            recorded=recorded,
            percept_topics={p.name: p.topic for p in skill.percepts},
        )
        self.takes = RobotTakes()
        self._episode = 1
        self._warnings = SourceWarnings(grace_ns=round(source_timeout_s * 1e9))
        self._recorded = recorded
        self._qos = qos
        self.resources = 1

    @property
    def rate_hz(self) -> float:
        """Ticks per second."""
        return 1e9 / self.steps.period_ns

    def start(
        self, session: TeachingSession, resources: int, on_source: Callable[[str], Callable[[Any], None]]
    ) -> None:
        """Subscribe to the skill's sources (through ``on_source``, which checks their frames) and
        /odom, step on a timer, hold the first situation for the start button."""
        self.session = session
        self.resources = resources
        for topic, message_type in self.skill.topics.items():
            self.node.create_subscription(
                SKILL_MESSAGE_TYPES[message_type], topic, on_source(topic), self._qos, raw=True
            )
        for topic in self._recorded:
            self.node.create_subscription(
                Odometry, topic, functools.partial(self._raw, topic), self._qos, raw=True
            )
        self.node.create_timer(1.0 / self.rate_hz, self._tick)
        self.carry_out(session.situation_ready(1, robot_situation(self.skill.name, 1).name))

    def _raw(self, topic: str, raw: object) -> None:
        self.message(topic, cast(bytes, raw))

    def message(self, topic: str, raw: bytes) -> None:
        """A source (or /odom) message: kept by receive time, and recorded while a bag is open."""
        now = self.node.get_clock().now().nanoseconds
        self.steps.history.add(topic, now, raw)
        self.recorder.message(topic, raw, now)

    def _tick(self) -> None:
        assert self.session is not None
        if self.finished():
            return
        ticks = self.steps.due(self.node.get_clock().now().nanoseconds)
        jumped = self.steps.jumped_ns
        if jumped:
            self.node.get_logger().warn(f"the clock jumped by {jumped / 1e9:+.1f} s: stepping starts afresh")
            if self.takes.begun:
                self.publish(IDLE, ticks[0])  # the robot stops
                self.carry_out(self.session.interrupted(f"the clock jumped by {jumped / 1e9:+.1f} s"))
        for tick in ticks:
            self._step(tick)

    def _step(self, tick: int) -> None:
        """One tick: the percepts from the latest messages, then what the demonstration makes of it."""
        assert self.session is not None
        try:
            percepts = self.steps.at(tick)
        except SkillError as error:  # a frame other than the declared one
            print(f"teach: {error}", file=sys.stderr)
            self.stop(2)
            return
        self._say(percepts, tick)
        command = self.command()
        kind = self.takes.tick(percepts, moves=not command.is_idle)
        episode = self.takes.episode
        if kind in (robot.NOTHING, robot.HELD) or episode is None:
            return
        situation = robot_situation(self.skill.name, episode)
        if kind == robot.CUT:
            assert isinstance(percepts, Missing)
            self.publish(IDLE, tick)  # the robot stops
            self.carry_out(self.session.interrupted(f"{percepts.line()}: the robot stopped"))
            return
        if kind == robot.FINAL:
            self.publish(IDLE, tick)  # the end state: the robot stops
            self.recorder.end(episode, tick, end_values(situation, self.takes.steps, self.resources))
            self.takes.forget()
            self.carry_out(self.session.episode_ended(episode, PERSON_OUTCOME))
            return
        if kind == robot.BEGIN_STEP:
            first = start_values(situation, tick, self.steps.period_ns, self.resources)
            self.recorder.begin(episode, situation, tick, first, self.steps.history.since_latest(tick))
        message = self.publish(command, tick)
        self.recorder.command(serialize_message(message), tick)
        self.takes.stepped(tick, kind)

    def _say(self, percepts: list[float] | Missing, tick: int) -> None:
        """One warning per outage of a source (naming it), one line when it is back."""
        warnings, notes = self._warnings.update(percepts, tick)
        for line in warnings:
            self.node.get_logger().warn(line)
        for line in notes:
            self.node.get_logger().info(line)

    def begin(self, action: Action) -> None:
        """The person started the take of ``action.episode``: its step 0 is the first moving tick."""
        if action.episode is not None:
            self.takes.begin(action.episode)

    def episode_action(self, action: Action) -> None:
        """The simulator's part of the session's actions, on a robot."""
        assert self.session is not None
        if action.kind == teaching.INTERRUPT_BAG:
            if self.takes.episode == action.episode:
                self.takes.forget()  # cut: no end state to step to
            return
        if action.kind == teaching.END_EPISODE:
            if action.episode is not None and self.takes.end(action.episode):
                return  # its next tick is the end state
            self.takes.forget()
            current = self.session.current
            if current is not None and current.episode == action.episode:
                # ended before the robot moved: there is no step to keep
                self.carry_out(self.session.interrupted("ended before the robot moved: nothing recorded"))
            elif action.episode is not None:
                self.carry_out(self.session.episode_ended(action.episode, PERSON_OUTCOME))
            return
        # the next situation, or the same again: on a robot, wherever the person puts it
        self._episode += 1
        name = robot_situation(self.skill.name, self._episode).name
        self.carry_out(self.session.situation_ready(self._episode, name))
