"""The executor runs a skill's temporal filters (skills.filters) over the steps it answers: its
commands on noisy percepts are those of the same network run offline on the record filtered along
its commands, and they differ from the unfiltered network's."""

from __future__ import annotations

import dataclasses
import math
import random
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from ebn_core.ebn.network_file import save_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments.striker import Columns
from ebn_core.learning.learner import Learner
from ebn_core.skills.skill_file import resolve_skill_path, skill_from_dict
from ebn_core.skills.steps import PerceptReader, filter_demonstration
from ebn_core.worlds.actions import Command
from ebn_core.worlds.striker.episode import record_striker_demonstrations
from ebn_core.worlds.striker.percepts import percept_names
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]

FILTERS = {
    "ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0.3, "motion": "command", "period_s": 0.1},
    "goal": {"of": ["goal.distance", "goal.bearing"], "gain": 0.3, "motion": "command", "period_s": 0.1},
}


def _skill(filters: Any) -> Any:
    document = yaml.safe_load(resolve_skill_path("striker").read_text())
    document.pop("filters", None)
    if filters:
        document["filters"] = filters
    return skill_from_dict(document, "striker.yaml")


def _cartesian(distance: float, bearing: float) -> tuple[float, float]:
    return distance * math.cos(bearing), distance * math.sin(bearing)


def _points(steps: int) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Noisy ball and goal points (base_link, m): the ball ahead-left, the goal beyond it."""
    rng = random.Random(7)
    found = []
    for _ in range(steps):
        ball = 0.8 * (1 + 0.15 * rng.gauss(0, 1)), math.radians(35 + 13.5 * rng.gauss(0, 1))
        goal = 3.5 * (1 + 0.15 * rng.gauss(0, 1)), math.radians(10 + 13.5 * rng.gauss(0, 1))
        found.append((_cartesian(*ball), _cartesian(*goal)))
    return found


def _stamped(point: tuple[float, float], stamp_ns: int) -> Any:
    from geometry_msgs.msg import PointStamped

    message = PointStamped()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    message.header.frame_id = "base_link"
    message.point.x, message.point.y = point
    return message


def _stamp_ns(message: Any) -> int:
    return int(message.header.stamp.sec) * 1_000_000_000 + int(message.header.stamp.nanosec)


def _offline(skill: Any, network: Any, points: Any, commands: list[Command]) -> list[Command]:
    """The network on the record's rows filtered along the commands the node sent."""
    plain = PerceptReader(skill)
    rows = [plain.row({"/ball": _stamped(b, 0), "/goal": _stamped(g, 0)}) for b, g in points]
    demonstrations = record_striker_demonstrations(1, 1)
    record = dataclasses.replace(
        demonstrations[0],
        percepts=np.array(rows, dtype=np.float64),
        commands=tuple(commands[:-1]),
        poses=np.zeros((len(rows), 3)),
        percept_names=skill.percept_names,
        balls=None,
    )
    policy = NetworkPolicy(network)
    policy.reset()
    return [policy(row) for row in filter_demonstration(skill, record).percepts]


def test_the_executor_filters_as_the_record_is_filtered_offline(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    from geometry_msgs.msg import PointStamped, TwistStamped

    require_workspace()
    skill = _skill(FILTERS)
    columns = Columns(percept_names(False), skill)
    training = [columns.demonstration(d) for d in record_striker_demonstrations(12, 1)]
    network = Learner(skill.goals, seed=1, skill=skill, resources=1).fit(training).network
    path = tmp_path / "striker_filtered.yaml"
    save_network(network, path)
    executor = nodes.start("ebn_exec_node", "executor", params={"network_files": [str(path)]})
    ball = probe.publisher(PointStamped, "/ball")
    goal = probe.publisher(PointStamped, "/goal")
    answers = probe.record(TwistStamped, "/cmd_vel")
    # The executor loads numba and the network before it subscribes: seconds on a loaded machine.
    subscribed = wait_until(
        lambda: ball.get_subscription_count() > 0 and goal.get_subscription_count() > 0, 60
    )
    assert subscribed, executor.output()
    time.sleep(0.5)
    points = _points(40)
    stamp, period = 1_000_000_000, 100_000_000
    sent: list[Any] = []
    for k, (b, g) in enumerate(points):  # lockstep: each step once its answer is in
        goal.publish(_stamped(g, stamp + k * period))
        ball.publish(_stamped(b, stamp + k * period))
        wanted = stamp + k * period

        def answer(wanted: int = wanted) -> Any:
            return next((m for _, m in answers if _stamp_ns(m) == wanted), None)

        assert wait_until(lambda: answer() is not None, 5), executor.output()
        sent.append(answer())
    walk, turn = 0.3, 1.0471975511965976

    def command(message: Any) -> Command:
        z = message.twist.angular.z
        return Command(walk=message.twist.linear.x == walk, turn=0 if z == 0 else (1 if z == turn else -1))

    commands = [command(m) for m in sent]
    assert commands == _offline(skill, network, points, commands)
    # the ball lost (NaN in its point): a zero command, the robot stands
    lost = stamp + len(points) * period
    goal.publish(_stamped(points[0][1], lost))
    ball.publish(_stamped((math.nan, math.nan), lost))
    assert wait_until(lambda: any(_stamp_ns(m) == lost for _, m in answers), 5), executor.output()
    stood = next(m for _, m in answers if _stamp_ns(m) == lost)
    assert (stood.twist.linear.x, stood.twist.angular.z) == (0.0, 0.0)
    assert wait_until(lambda: "invalid percepts" in executor.output(), 3), executor.output()
    unfiltered = _offline(_skill(None), dataclasses.replace(network, skill=None), points, commands)
    assert commands != unfiltered  # the filter decides: without it the same network answers otherwise
