"""The bare baseline of ``ebn bench ros``: an rclpy node that answers each percept set and does nothing else.

It runs in the project's node runtime (:func:`ebn_ros.runtime.run_node`: the same rclpy executor,
spin loop and signal handling as the executor node), subscribes to /ball and /obstacles with the
same QoS, pairs them by stamp with the same :class:`~ebn_ros.pairing.PerceptPairing` and publishes a
zero /cmd_vel stamped with the set's stamp through the same conversion. What the executor takes
longer than this node is the network's and the executor's own doing.

Run: ``python -m ebn_ros.programs.answer_baseline [--ros-args ...]``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
from rclpy.node import Node

from ebn_core.io.wire import BALL_TOPIC, CMD_VEL_TOPIC, OBSTACLES_TOPIC
from ebn_core.worlds.actions import IDLE
from ebn_ros.conversions import cmd_vel_message, header_stamp_ns
from ebn_ros.pairing import PerceptPairing
from ebn_ros.qos import PERCEPT_DEPTH, reliable
from ebn_ros.runtime import run_node


class AnswerBaseline(Node):
    """Pairs /ball and /obstacles by stamp and answers each set with a zero /cmd_vel."""

    def __init__(self) -> None:
        super().__init__("answer_baseline")
        self.finished = False
        self.exit_status = 0
        self._pairing: PerceptPairing[PointStamped | PoseArray] = PerceptPairing()
        qos = reliable(PERCEPT_DEPTH)
        self.cmd_publisher = self.create_publisher(TwistStamped, CMD_VEL_TOPIC, qos)
        self.create_subscription(PointStamped, BALL_TOPIC, self._on_ball, qos)
        self.create_subscription(PoseArray, OBSTACLES_TOPIC, self._on_obstacles, qos)

    def _on_ball(self, message: PointStamped) -> None:
        self._on_percept(BALL_TOPIC, message)

    def _on_obstacles(self, message: PoseArray) -> None:
        self._on_percept(OBSTACLES_TOPIC, message)

    def _on_percept(self, topic: str, message: PointStamped | PoseArray) -> None:
        stamp = header_stamp_ns(message)
        if self._pairing.add(topic, stamp, message) is not None:
            self.cmd_publisher.publish(cmd_vel_message(IDLE, stamp))

    def close(self) -> None:
        """Nothing to release."""


def main(args: Sequence[str] | None = None) -> int:
    """Run the baseline node until SIGINT/SIGTERM."""
    return run_node(
        AnswerBaseline,
        program="answer_baseline",
        package="ebn_ros",
        description="Answers each /ball + /obstacles set with a zero /cmd_vel (the bare baseline).",
        specs=(),
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())
