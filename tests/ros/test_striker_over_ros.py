"""The striker world over ROS: sim (world:=striker) + the striker's scripted teacher + teach node."""

from __future__ import annotations

import dataclasses
import json
import signal
from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.experiments.striker import Columns
from ebn_core.io.bags import read_bag
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.skills.skill_file import load_skill
from ebn_core.worlds.striker.episode import record_striker_demonstrations
from ebn_core.worlds.striker.percepts import percept_names
from ebn_testing.ros import Nodes, require_workspace, wait_until

pytestmark = [pytest.mark.timeout(150)]


@pytest.mark.ros
def test_striker_demonstrations_over_ros_are_the_in_process_ones_and_learnable_with_the_skill_file(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    seed, count = 2, 2
    bags, results = tmp_path / "bags", tmp_path / "results.jsonl"
    teach = nodes.start(
        "ebn_teach_node", "teach", params={"bag_dir": str(bags), "teacher_seed": seed}, label="teach"
    )
    nodes.start("ebn_teach_node", "teacher", params={"seed": seed}, label="teacher")
    simulator = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "world": "striker",
            "experiment": "exp5",
            "split": "train",
            "episodes": count,
            "exit_when_done": True,
            "results_file": str(results),
        },
        label="sim",
    )
    assert simulator.wait(timeout=120) == 0, simulator.output()
    folder = bags / "striker"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()
    teach.send(signal.SIGINT)
    assert teach.wait(timeout=5) == 0

    expected = record_striker_demonstrations(count, seed)
    # the sim's own record: the same commands, outcome and ball track as in one process
    lines = [json.loads(line) for line in results.read_text().splitlines()]
    for line, reference in zip(lines, expected, strict=True):
        assert line["world"] == "striker" and line["outcome"] == reference.outcome
        assert line["commands"] == [c.label for c in reference.commands]
        assert reference.balls is not None and np.array_equal(np.array(line["balls"]), reference.balls)
        assert np.array_equal(np.array(line["percepts"]), reference.percepts)
    # the bags, read through the shipped striker skill file (its /ball and /goal, the derived angle)
    shipped = load_skill("striker_filtered")  # striker.yaml with temporal filters (exp. 7's)
    read = demonstration_reader(dataclasses.replace(shipped, filters=()))
    filtered = demonstration_reader(shipped)
    columns = Columns(percept_names(False), shipped)
    for bag, reference in zip(sorted(folder.iterdir()), expected, strict=True):
        # with the skill's temporal filters: the experiments' values along the record, bit for bit
        assert np.array_equal(filtered(bag).percepts, columns.demonstration(reference).percepts)
        recorded = read(bag)
        assert recorded.commands == reference.commands and recorded.outcome == reference.outcome
        assert recorded.percept_names[:4] == reference.percept_names
        assert np.array_equal(recorded.percepts[:, :4], reference.percepts)  # bit for bit
        assert recorded.balls is not None and reference.balls is not None
        assert np.array_equal(recorded.balls, reference.balls)
        assert np.allclose(recorded.poses, reference.poses, rtol=0.0, atol=1e-9)  # /odom's quaternion
    # ebn record writes the same training set in one process as bags of the same form: the same
    # topics and types, read into the same record
    offline = tmp_path / "offline"
    args = ["record", "--experiment", "exp5", "--n", str(count), "--seed", str(seed), "--out", str(offline)]
    assert main([*args, "--quiet"]) == 0
    for ours, theirs in zip(sorted(offline.iterdir()), sorted(folder.iterdir()), strict=True):
        assert ours.name == theirs.name
        assert read_bag(ours).topics == read_bag(theirs).topics
        mine, recorded = read(ours), read(theirs)
        assert mine.commands == recorded.commands and mine.outcome == recorded.outcome
        assert np.array_equal(mine.percepts, recorded.percepts)
        assert mine.balls is not None and recorded.balls is not None
        assert np.array_equal(mine.balls, recorded.balls)
    # ebn learn reads them through the striker skill file
    network = tmp_path / "striker.yaml"
    assert main(["learn", str(folder), "--skill", "striker", "-o", str(network), "--quiet"]) == 0
    assert "goal_ball.angle" in network.read_text()
    # ebn render draws a recorded striker bag on its field with the ball's track, and animates it
    picture = tmp_path / "bag.png"
    assert main(["render", str(sorted(folder.iterdir())[0]), "-o", str(picture), "--gif"]) == 0
    assert picture.is_file() and picture.with_suffix(".gif").is_file()


@pytest.mark.ros
def test_the_avoidance_skills_demonstrations_over_ros_are_the_in_process_ones(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    seed, count = 5, 3
    bags = tmp_path / "bags"
    teach = nodes.start("ebn_teach_node", "teach", params={"bag_dir": str(bags), "teacher_seed": seed})
    nodes.start("ebn_teach_node", "teacher", params={"seed": seed})
    simulator = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "world": "striker",
            "experiment": "striker_avoid",
            "split": "train",
            "episodes": count,
            "exit_when_done": True,
        },
    )
    assert simulator.wait(timeout=60) == 0, simulator.output()
    folder = bags / "striker_avoid"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()
    teach.send(signal.SIGINT)
    assert teach.wait(timeout=5) == 0
    read = demonstration_reader(load_skill("striker_avoid"))
    expected = record_striker_demonstrations(count, seed, skill="striker_avoid")
    for bag, reference in zip(sorted(folder.iterdir()), expected, strict=True):
        recorded = read(bag)
        assert recorded.commands == reference.commands and recorded.outcome == reference.outcome
        assert np.array_equal(recorded.percepts[:, :6], reference.percepts)  # with the obstacle's


@pytest.mark.ros
def test_a_set_of_the_other_world_is_one_line_and_status_2(nodes: Nodes) -> None:
    require_workspace()
    cases: list[tuple[dict[str, object], str]] = [
        ({"experiment": "exp5"}, "exp5 is the striker world's; set world:=striker"),
        ({"world": "striker", "experiment": "exp3"}, "exp3 is the paper world's"),
        ({"world": "striker", "experiment": "exp5", "obstacles": 3}, "exp5 has none"),
        ({"world": "striker", "experiment": "exp6", "obstacles": 4}, "obstacle count 4"),
        ({"world": "striker", "experiment": "striker_avoid", "obstacles": 3}, "one obstacle per situation"),
    ]
    started = [nodes.start("ebn_sim_node", "sim", params=params) for params, _ in cases]
    for node, (params, words) in zip(started, cases, strict=True):
        assert node.wait(timeout=60) == 2, (params, node.output())
        (line,) = node.stderr().strip().splitlines()
        assert line.startswith("sim: parameter") and words in line, line


def test_the_striker_markers_draw_the_field_both_goals_robot_ball_and_obstacles() -> None:
    from ebn_sim_node.conversions import striker_markers_message

    message = striker_markers_message((1.0, 2.0, 0.0, 1.0), (3.0, -1.0), [(0.5, 0.5), (-1.0, 1.0)], 5)
    by_namespace: dict[str, list[object]] = {}
    for marker in message.markers:
        by_namespace.setdefault(marker.ns, []).append(marker)
    assert {ns: len(m) for ns, m in by_namespace.items()} == {
        "field": 1,
        "goal_posts": 4,  # two per goal, at x = +-4.5 m, y = +-0.75 m
        "goal_walls": 6,  # back and two sides per goal
        "goal_centre": 1,
        "robot": 1,
        "ball": 1,
        "heading": 1,
        "obstacles": 2,
    }
    posts = sorted((m.pose.position.x, m.pose.position.y) for m in by_namespace["goal_posts"])  # type: ignore[attr-defined]
    assert posts == [(-4.5, -0.75), (-4.5, 0.75), (4.5, -0.75), (4.5, 0.75)]
    ids = [(m.ns, m.id) for m in message.markers]
    assert len(ids) == len(set(ids))  # RViz replaces markers by (namespace, id)
    (ball,) = by_namespace["ball"]
    assert (ball.pose.position.x, ball.pose.position.y, ball.scale.x) == (3.0, -1.0, 0.1)  # type: ignore[attr-defined]
