"""Faults: killed recorders, signals, a sim that stops, restarts or slows down, a full disk, overwrites.

- SIGKILL of the teach node at random moments while recording (three kills here; twenty in
  ``scripts/kill_recorder``): every bag of a demonstration that had ended is readable and equal to
  ``ebn record``'s for the same seed, the one in progress at each kill is the only loss, and
  ``ebn learn`` uses every finished bag and names each lost one.
- SIGINT / SIGTERM: every node stops within a second and closes what it writes.
- The executor with the sim stopped (SIGSTOP), restarted, and stepping at a tenth of its rate:
  the robot is stopped within one control period of the timeout and moves again, same process.
- A full disk (a small tmpfs) while recording: recording stops with a clear message, finished
  bags stay intact; ``ebn record`` stops with one line.
- Nothing is overwritten: ``ebn learn`` refuses existing outputs without ``--force``; recording
  into a folder that holds the same demonstrations gives fresh names.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from ebn_core.cli import main as ebn
from ebn_core.io.bags import BagError
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_core.worlds.episode import record_demonstrations
from ebn_ros.programs.kill_recorder import run_kills
from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_sigkill_of_the_teach_node_at_random_moments_loses_only_the_demonstration_in_progress(
    ros_domain: int, tmp_path: Path
) -> None:
    require_workspace()
    del ros_domain  # the rounds' processes inherit this test's ROS_DOMAIN_ID
    outcome = run_kills(3, seed=7, out=tmp_path / "bags", max_delay=1.0)
    assert outcome.held, "\n".join(outcome.problems)
    assert len(outcome.rounds) == 3 and outcome.finished >= 3
    assert outcome.readable == outcome.identical == outcome.learned == outcome.finished
    assert len(outcome.lost) <= 3
    for path, reason in outcome.skipped.items():
        assert path in outcome.lost and "metadata.yaml" in reason


def test_kill_recorder_is_a_module_whose_help_names_its_options(capsys: pytest.CaptureFixture[str]) -> None:
    from ebn_ros.programs.kill_recorder import main

    with pytest.raises(SystemExit) as stopped:
        main(["--help"])
    assert stopped.value.code == 0
    text = capsys.readouterr().out
    assert "scripts/kill_recorder" in text and "--kills" in text and "100 + pid % 100" in text


def _stop_within(node: Any, signum: int, limit: float = 1.0) -> float:
    begin = time.monotonic()
    node.send(signum)
    status = node.wait(timeout=5)
    took = time.monotonic() - begin
    assert status == 0, f"{node.name}: status {status}\n{node.output()}"
    assert "Traceback" not in node.output(), node.output()
    assert took < limit + 0.5, f"{node.name} took {took:.2f} s to stop"  # +0.5: process exit, CI load
    return took


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_every_node_stops_within_a_second_on_sigint_or_sigterm_closing_what_it_writes(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    results = tmp_path / "results.jsonl"
    bags = tmp_path / "bags"
    teach = nodes.start("ebn_teach_node", "teach", params={"bag_dir": str(bags), "teacher_seed": 2})
    teacher = nodes.start("ebn_teach_node", "teacher", params={"seed": 2})
    sim = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "experiment": "exp1",
            "split": "train",
            "stepping": "realtime",
            "rate": 100.0,
            "markers": False,
            "results_file": str(results),
        },
    )
    executor = nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network)]})
    teleop = nodes.start("ebn_teach_node", "teleop", params={"rate": 30.0})
    folder = bags / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) >= 2, 40), teach.output()
    assert wait_until(lambda: results.exists() and results.read_text().count("\n") >= 2, 10)
    assert wait_until(lambda: "running" in executor.output() and teleop.poll() is None, 20)
    time.sleep(0.07)  # land inside a demonstration
    took = {"teach": _stop_within(teach, signal.SIGINT)}
    # the open bag was closed: every folder is a bag; the one cut short says so, the rest are whole
    unfinished = []
    bags_in_order = sorted(folder.iterdir())
    for bag in bags_in_order:
        assert (bag / "metadata.yaml").exists(), f"{bag.name} was left open"
        try:
            # whole: read to its end of episode. Its outcome is the sim's business: in real time
            # at 100 Hz on a loaded machine a late teacher can time out (seen at load 20)
            assert read_demonstration_bag(bag).outcome in {"success", "timeout", "collision"}
        except BagError as error:
            unfinished.append((bag, str(error)))
    # only the demonstration in progress at the signal (the last one) may be unfinished, and the
    # reader says why (no end of episode yet, or its last steps still on their way)
    assert len(unfinished) <= 1, unfinished
    assert all(bag == bags_in_order[-1] for bag, _ in unfinished), unfinished
    took["sim"] = _stop_within(sim, signal.SIGTERM)
    lines = results.read_text().splitlines()
    assert lines and all(json.loads(line)["outcome"] for line in lines)  # no line cut in half
    took["teacher"] = _stop_within(teacher, signal.SIGTERM)
    took["executor"] = _stop_within(executor, signal.SIGINT)
    took["teleop"] = _stop_within(teleop, signal.SIGTERM)
    print("stop times (s):", {name: round(seconds, 3) for name, seconds in took.items()})


def _moving(message: Any) -> bool:
    return bool(message.twist.linear.x != 0.0 or message.twist.angular.z != 0.0)


def _stamp(message: Any) -> int:
    return int(message.header.stamp.sec) * 1_000_000_000 + int(message.header.stamp.nanosec)


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_executor_stops_the_robot_when_the_sim_stops_restarts_or_slows_and_resumes(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    from geometry_msgs.msg import PointStamped, TwistStamped

    rate, timeout = 10.0, 0.3
    period = 1.0 / rate
    slack = 0.15  # DDS delivery, timer jitter and this VM's stalls (up to ~0.14 s, docs/reliability.md)
    commands = probe.record(TwistStamped, "/cmd_vel")
    balls = probe.record(PointStamped, "/ball")
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    executor = nodes.start(
        "ebn_exec_node",
        "executor",
        params={"network_files": [str(network)], "rate": rate, "timeout": timeout, "status": False},
    )
    sim_params: dict[str, object] = {
        "experiment": "exp1",
        "split": "test",
        "stepping": "realtime",
        "rate": rate,
        "markers": False,
        "episodes": 500,
    }
    sim = nodes.start("ebn_sim_node", "sim", params=sim_params, label="sim-1")

    def moving_after(moment: float) -> bool:
        return any(t > moment and _moving(m) for t, m in list(commands))

    assert wait_until(lambda: moving_after(0.0) and len(balls) > 5, 30), executor.output() + sim.output()
    time.sleep(1.0)

    step_ns = 100_000_000

    def stopped_in_time(ball: tuple[float, Any], until: float, phase: str) -> float:
        """Seconds from the last percept set to the first zero command after its answer; asserts
        that nothing moved the robot after that until ``until``, except answers to newer percepts.

        This process receives /ball and /cmd_vel independently, so an answer may come in before
        its percepts: commands are told apart by their stamps, not by the order of arrival."""
        arrived, message = ball
        stamp = _stamp(message)
        received = list(commands)
        answers = [t for t, m in received if _stamp(m) == stamp and t > arrived - 0.5]
        assert answers, f"{phase}: the percepts of stamp {stamp} were never answered"
        first_zero = next(t for t, m in received if t > answers[0] and not _moving(m))
        delay = first_zero - arrived
        assert delay <= timeout + period + slack, f"{phase}: stopped {delay:.3f} s after the last percept"
        window = [(t, m) for t, m in received if first_zero < t < until and _stamp(m) < stamp + step_ns]
        moved = [(round(t - arrived, 3), _stamp(m)) for t, m in window if _moving(m)]
        assert not moved, f"{phase}: moved while stopped: {moved} (s after the last percept, stamp)"
        return delay

    # 1. the sim stops (SIGSTOP: no exit, no goodbye)
    os.killpg(sim.pid, signal.SIGSTOP)
    stopped_at = time.monotonic()
    try:
        time.sleep(1.5)
        # a stopped sim sends nothing: what arrived until now was sent before (late, under load)
        last_ball = max(list(balls), key=lambda entry: entry[0])
        assert last_ball[0] < stopped_at + 0.5
        delays = [stopped_in_time(last_ball, time.monotonic(), "sim stopped")]
    finally:
        os.killpg(sim.pid, signal.SIGCONT)
    resumed = time.monotonic()
    assert wait_until(lambda: moving_after(resumed), 3), "no motion after the sim continued"
    assert "no percepts" in executor.output()

    # 2. the sim is restarted (a new process; its stamps start again from the beginning) ...
    sim.stop(signal.SIGINT)
    down = time.monotonic()
    # 3. ... stepping at a tenth of the rate
    slow = nodes.start("ebn_sim_node", "sim", params={**sim_params, "rate": rate / 10}, label="sim-slow")
    assert wait_until(lambda: any(t > down for t, _ in list(balls)), 30), slow.output()
    first_new = min(t for t, _ in list(balls) if t > down)
    last_ball = max((entry for entry in list(balls) if entry[0] < first_new), key=lambda entry: entry[0])
    # The new sim's stamps start again from the first step, and the executor may hear it before
    # this process does: the restart shows first as an answer to a stamp older than the last one.
    old_stamp = _stamp(last_ball[1])
    restart = min(
        [first_new]
        + [t for t, m in list(commands) if t > down and _stamp(m) % step_ns == 0 and _stamp(m) < old_stamp]
    )
    delays.append(stopped_in_time(last_ball, restart - 0.05, "sim restarted"))
    time.sleep(4.5)
    window = [(t, m) for t, m in list(balls) if t >= first_new]
    assert len(window) >= 4, f"{len(window)} percept sets at a tenth of the rate"
    answered = {_stamp(m) for _, m in list(commands)}
    for (arrived, ball), (next_arrival, _) in itertools.pairwise(window):
        assert _stamp(ball) in answered, "a percept set of the slow sim was not answered"
        delays.append(stopped_in_time((arrived, ball), next_arrival, "tenth of the rate"))
    assert moving_after(first_new), "the network never moved the robot of the restarted sim"
    assert executor.poll() is None  # the same executor process throughout
    print(f"stop delays after the last percept (s): {[round(d, 3) for d in delays]}")


def _mount_tmpfs(folder: Path, size: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    try:
        subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
            check=True,
            capture_output=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError) as error:
        pytest.skip(f"cannot mount a tmpfs here ({error}); the full-disk test needs root and mount")


def _unmount(folder: Path) -> None:
    with contextlib.suppress(OSError, subprocess.SubprocessError):
        subprocess.run(["umount", "-l", str(folder)], check=False, capture_output=True, timeout=10)


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_a_full_disk_stops_recording_with_a_clear_message_and_keeps_finished_bags(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, "150k")  # room for about ten bags
    try:
        teach = nodes.start("ebn_teach_node", "teach", params={"bag_dir": str(disk), "teacher_seed": 4})
        nodes.start("ebn_teach_node", "teacher", params={"seed": 4})
        nodes.start("ebn_sim_node", "sim", params={"experiment": "exp1", "split": "train", "markers": False})
        assert wait_until(lambda: "recording stopped" in teach.output(), 60), teach.output()
        message = next(line for line in teach.output().splitlines() if "recording stopped" in line)
        assert "No space left on device" in message and "finished bags are intact" in message, message
        print(message)
        time.sleep(0.5)
        teach.stop(signal.SIGINT)
        assert "Traceback" not in teach.output()
        recorded = re.findall(r": recorded (\S+)", teach.output())
        assert len(recorded) >= 3, teach.output()
        references = record_demonstrations("exp1", len(recorded), seed=4)
        for path, reference in zip(sorted(recorded), references, strict=True):
            assert read_demonstration_bag(path).same_as(reference), path
        folder = disk / "go_to_ball"
        leftovers = [bag for bag in folder.iterdir() if str(bag) not in recorded]
        assert len(leftovers) <= 1  # the bag being written when the disk filled up
    finally:
        nodes.close()
        _unmount(disk)


def test_ebn_record_on_a_full_disk_stops_with_one_line_and_keeps_finished_bags(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, "100k")
    try:
        status = ebn(["record", "--n", "20", "--out", str(disk / "bags"), "--quiet"])
        error = capsys.readouterr().err.strip()
        assert status == 1 and "Traceback" not in error
        assert error.splitlines()[-1].startswith("ebn record: ") and "No space left on device" in error
        bags = sorted((disk / "bags").iterdir())
        assert 2 <= len(bags) < 20
        references = record_demonstrations("exp1", len(bags), seed=1)
        for bag, reference in zip(bags, references, strict=True):
            assert read_demonstration_bag(bag).same_as(reference), bag.name  # no half-written bag left
    finally:
        _unmount(disk)


def _digest(folder: Path) -> str:
    hasher = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        if path.is_file():
            hasher.update(str(path.relative_to(folder)).encode() + path.read_bytes())
    return hasher.hexdigest()


def test_nothing_is_overwritten_silently(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bags = tmp_path / "bags"
    assert ebn(["record", "--n", "4", "--seed", "3", "--out", str(bags), "--quiet"]) == 0
    first = _digest(bags)
    names = sorted(path.name for path in bags.iterdir())
    # the same demonstrations again into the same folder: fresh names, the first ones untouched
    assert ebn(["record", "--n", "4", "--seed", "3", "--out", str(bags), "--quiet"]) == 0
    assert "numeric suffix" in capsys.readouterr().out
    after = sorted(path.name for path in bags.iterdir())
    assert len(after) == 8 and set(names) <= set(after)
    assert {name for name in after if name not in names} == {f"{name}-1" for name in names}
    for name in names:
        assert read_demonstration_bag(bags / name).same_as(read_demonstration_bag(bags / f"{name}-1"))
    original = tmp_path / "original"
    original.mkdir()
    for name in names:
        (bags / name).rename(original / name)
    assert _digest(original) == first

    network, tree = tmp_path / "net.yaml", tmp_path / "tree.json"
    learn = ["learn", str(original), "--goals", "go_to_ball", "--discretization", "expert"]
    assert ebn([*learn, "-o", str(network), "--tree-out", str(tree)]) == 0
    capsys.readouterr()
    before = network.read_bytes(), tree.read_bytes()
    other = tmp_path / "other.yaml"
    for outputs in (["-o", str(network)], ["-o", str(other), "--tree-out", str(tree)]):
        assert ebn([*learn, "--method", "trivial", *outputs]) == 1
        error = capsys.readouterr().err
        assert "exists; use --force" in error and len(error.strip().splitlines()) == 1
    assert (network.read_bytes(), tree.read_bytes()) == before and not other.exists()
    assert ebn([*learn, "--method", "trivial", "-o", str(network), "--force"]) == 0
    assert network.read_bytes() != before[0]


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_invalid_percepts_are_answered_with_zero_and_one_throttled_warning(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    import math

    from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray, TwistStamped

    from ebn_core.worlds.percepts import validate_percepts

    # the percept check itself: every kind of absurd value, and a valid vector passes
    for percepts in (
        [-1.0, 0, 5000, 0],
        [10, 181, 5000, 0],
        [10, 0, -301, 0],
        [10, 0, 0, -180.5],
        [math.nan, 0, 0, 0],
        [10, 0, math.inf, 0],
        [10, 0, 0],
    ):
        assert validate_percepts(percepts) is not None, percepts
    assert validate_percepts([10.0, 180.0, -300.0, -180.0]) is None

    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    executor = nodes.start(
        "ebn_exec_node", "executor", params={"network_files": [str(network)], "status": False}
    )
    commands = probe.record(TwistStamped, "/cmd_vel")
    ball = probe.publisher(PointStamped, "/ball")
    obstacles = probe.publisher(PoseArray, "/obstacles")

    def listening() -> bool:
        return bool(ball.get_subscription_count() > 0 and obstacles.get_subscription_count() > 0)

    assert wait_until(listening, 20)
    time.sleep(0.3)

    def send(stamp: int, x: float, y: float, obstacle: tuple[float, float] | None = None) -> None:
        sec, nanosec = divmod(stamp, 1_000_000_000)
        message = PointStamped()
        message.header.stamp.sec, message.header.stamp.nanosec = sec, nanosec
        message.header.frame_id = "base_link"
        message.point.x, message.point.y = x, y
        poses = PoseArray()
        poses.header = message.header
        if obstacle is not None:
            poses.poses = [Pose(position=Point(x=obstacle[0], y=obstacle[1]))]
        ball.publish(message)
        obstacles.publish(poses)

    stamp = 1_000_000_000
    bad = [(math.nan, 0.0, None), (math.inf, 1.0, None), (1e308, 1e308, None), (2.0, 0.0, (math.nan, 0.0))]
    sent = []
    for k in range(24):
        x, y, obstacle = bad[k % len(bad)]
        send(stamp, x, y, obstacle)
        sent.append(stamp)
        stamp += 100_000_000
        time.sleep(0.04)
    assert wait_until(lambda: {_stamp(m) for _, m in list(commands)} >= set(sent), 10), executor.output()
    answers = [m for _, m in list(commands) if _stamp(m) in set(sent)]
    assert answers and not any(_moving(m) for m in answers)  # a zero command for every bad set
    send(stamp, 2.0, 0.0)  # the ball ahead: valid again, the robot walks, no restart
    assert wait_until(lambda: any(_stamp(m) == stamp and _moving(m) for _, m in list(commands)), 5)
    assert executor.output().count("invalid percepts") == 1, executor.output()  # throttled: one line
