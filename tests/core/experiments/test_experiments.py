"""The experiments' framework: plan, failure taxonomy, parallel runner, results files."""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ebn_core.experiments.failures import (
    FAILURE_BEHIND,
    FAILURE_CIRCLING,
    FAILURE_COLLISION,
    FAILURE_OTHER,
    FAILURE_STUCK,
    classify_failure,
)
from ebn_core.experiments.plan import (
    Job,
    PlanError,
    Settings,
    conditions,
    experiment_names,
    jobs,
    training_sizes,
)
from ebn_core.experiments.runner import Progress, run_jobs, write_results
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import (
    COLLISION,
    GO_TO_BALL,
    SUCCESS,
    TIMEOUT,
    Demonstration,
    Pose,
    Situation,
    demonstration_from_json,
)
from ebn_core.worlds.protocol import (
    EXP1_DEMONSTRATION_COUNTS,
    EXP3_OBSTACLE_COUNTS,
    MIN_TRAINING_SEEDS,
    NOISE_RATIOS,
)

QUICK = Settings(seeds=2, tests=8, quick=True)


def test_full_plan_follows_the_protocol() -> None:
    settings = Settings()
    assert len(settings.training_seeds()) >= MIN_TRAINING_SEEDS
    assert training_sizes("exp1", settings) == EXP1_DEMONSTRATION_COUNTS
    assert training_sizes("exp2", settings)[-1] == 400
    assert [label for label, _, _ in conditions("exp3", settings)] == [
        f"{n} obstacles" for n in EXP3_OBSTACLE_COUNTS
    ]
    assert [noise for _, noise, _ in conditions("exp4", settings)] == list(NOISE_RATIOS)
    planned = jobs("exp1", settings)
    ebn = {job.training_size for job in planned if job.variant == "ebn-expert-1"}
    assert ebn == set(EXP1_DEMONSTRATION_COUNTS)
    assert {job.training_seed for job in planned} == {1, 2, 3}
    assert len(planned) == len(set(planned))
    teacher = [job for job in planned if job.variant == "teacher"]
    assert {job.training_size for job in teacher} == {0}


def test_unknown_experiment_is_a_clear_error() -> None:
    with pytest.raises(PlanError, match="unknown experiment 'exp9'"):
        jobs("exp9", Settings())


def test_every_experiment_has_a_quick_plan() -> None:
    for name in experiment_names():
        assert jobs(name, QUICK)


def _episode(
    poses: list[tuple[float, float, float]], outcome: str, final_bearing: float = 0.0
) -> Demonstration:
    situation = Situation("exp1", "test", 0, 1, Pose(*poses[0]), (2000.0, 0.0), (), GO_TO_BALL, 150)
    steps = len(poses) - 1
    percepts = np.zeros((steps + 1, 4))
    percepts[:, 0] = 1000.0
    percepts[-1, 1] = final_bearing
    percepts[:, 2] = 5000.0
    commands = tuple(Command(walk=True) for _ in range(steps))
    return Demonstration(situation, GO_TO_BALL, 0, percepts, commands, np.array(poses), outcome)


def test_failure_classes_follow_their_definitions() -> None:
    straight = [(100.0 * t, 0.0, 0.0) for t in range(151)]
    assert classify_failure(_episode(straight, SUCCESS)) == ""
    assert classify_failure(_episode(straight[:10], COLLISION)) == FAILURE_COLLISION
    on_the_spot = [(0.0, 0.0, (17.0 * (t % 2))) for t in range(151)]
    assert classify_failure(_episode(on_the_spot, TIMEOUT)) == FAILURE_STUCK
    heading = 0.0
    x = y = 0.0
    circle = []
    for _ in range(151):  # walk and turn every step: an orbit of radius ~340 mm
        circle.append((x, y, (heading + 180.0) % 360.0 - 180.0))
        heading += 17.0
        x += 100.0 * np.cos(np.radians(heading))
        y += 100.0 * np.sin(np.radians(heading))
    assert classify_failure(_episode(circle, TIMEOUT)) == FAILURE_CIRCLING
    assert classify_failure(_episode(straight, TIMEOUT, final_bearing=170.0)) == FAILURE_BEHIND
    assert classify_failure(_episode(straight, TIMEOUT, final_bearing=10.0)) == FAILURE_OTHER


_CHEAP = [
    Job("exp1", "teacher", 0, 1),
    Job("exp1", "teacher", 0, 2),
    Job("exp1", "knn", 30, 1),
    Job("exp3", "chaser", 0, 1),
    Job("exp2", "teacher", 0, 1),
]


@pytest.fixture(scope="module")
def cheap_results() -> list:
    return run_jobs(_CHEAP, QUICK, processes=1)


def test_results_do_not_depend_on_the_number_of_processes(cheap_results: list) -> None:
    parallel = run_jobs(_CHEAP, QUICK, processes=2)
    assert [r.job for r in parallel] == [r.job for r in cheap_results] == sorted(_CHEAP)
    assert [r.rows for r in parallel] == [r.rows for r in cheap_results]


def test_each_job_runs_every_test_situation_of_every_condition(cheap_results: list) -> None:
    by_job = {result.job: result for result in cheap_results}
    chaser = by_job[Job("exp3", "chaser", 0, 1)]
    assert {row.condition for row in chaser.rows} == {"6 obstacles", "10 obstacles"}
    assert len(chaser.rows) == 2 * QUICK.tests
    teacher = by_job[Job("exp1", "teacher", 0, 1)]
    assert len(teacher.rows) == QUICK.tests
    assert all(row.success == (row.failure == "") for result in cheap_results for row in result.rows)
    assert by_job[Job("exp1", "knn", 30, 1)].info["learn_time_s"] > 0
    assert by_job[Job("exp1", "knn", 30, 1)].info["decision_time_us"] > 0


def test_written_results_hold_every_episode_and_summary(cheap_results: list, tmp_path: Path) -> None:
    summaries = write_results(cheap_results, QUICK, tmp_path, metadata={"experiments": ["exp1"]})
    assert set(summaries) == {"exp1", "exp2", "exp3"}
    with (tmp_path / "exp1" / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 3 * QUICK.tests
    assert set(rows[0]) >= {
        "experiment",
        "variant",
        "training_size",
        "training_seed",
        "situation",
        "success",
        "steps",
        "failure",
    }
    summary = json.loads((tmp_path / "exp1" / "summary.json").read_text())
    teacher = next(p for p in summary["points"] if p["variant"] == "teacher")
    assert teacher["seeds"] == [1, 2]
    assert teacher["trials"] == 2 * QUICK.tests
    assert teacher["wilson_low"] <= teacher["rate"] <= teacher["wilson_high"]
    assert teacher["rate_min"] <= teacher["rate"] <= teacher["rate_max"]
    examples = list((tmp_path / "exp3" / "examples").glob("*.json"))
    assert examples  # the straight walker collides among obstacles
    data = json.loads(examples[0].read_text())
    episode = demonstration_from_json(data)
    original = next(r for r in cheap_results if r.job == Job(**data["job"])).examples[data["failure"]]
    assert episode.same_as(original)


def test_progress_redraws_one_line(cheap_results: list) -> None:
    stream = io.StringIO()
    progress = Progress(len(cheap_results), stream=stream)
    for result in cheap_results:
        progress.update(result)
    progress.close()
    text = stream.getvalue()
    assert text.count("\n") == 1 and text.count("\r") == len(cheap_results)
    assert f"{len(cheap_results)}/{len(cheap_results)} jobs" in text


def test_experiment_command_writes_results(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ebn_core.cli import main

    status = main(
        [
            "experiment",
            "exp2",
            "--quick",
            "--seeds",
            "1",
            "--tests",
            "4",
            "--jobs",
            "1",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    assert status == 0
    with (tmp_path / "exp2" / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert {row["variant"] for row in rows} >= {"ebn-1", "ebn-2", "tree", "teacher", "knn", "mlp", "trivial"}
    assert all(row["training_seed"] == "1" for row in rows)
    out = capsys.readouterr().out
    assert "next: ebn report" in out
    # The suggestion writes beside the results, never over the shipped docs/results.md.
    assert f"next: ebn report {tmp_path} -o {tmp_path / 'results.md'}" in out


def test_experiment_command_rejects_bad_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ebn_core.cli import main

    assert main(["experiment", "exp1", "--seeds", "0", "--out", str(tmp_path)]) == 2
    assert "--seeds must be at least 1" in capsys.readouterr().err


def test_tuning_adds_relevance_and_inertia_only() -> None:
    from ebn_core.ebn.network import CompetenceModule, Goal, Literal, Network, Proposition, Trapezoid
    from ebn_core.experiments.behaviours import COMBINED_INERTIA, OBSTACLE_FAR, tune_combination

    ball = Proposition("ball_close", Trapezoid("ball.distance", -np.inf, -np.inf, 300.0, 400.0))
    clear = Proposition("obstacle_clear", Trapezoid("obstacle.distance", 400.0, 500.0, np.inf, np.inf))
    network = Network(
        (ball, clear),
        (
            Goal("go_to_ball", (Literal("ball_close"),), 0.6),
            Goal("avoid_obstacle", (Literal("obstacle_clear"),), 1.0),
        ),
        (CompetenceModule("walk_1", (), "walk", ()),),
    )
    assert tune_combination(network, ()) == network
    tuned = tune_combination(network, ("relevance", "inertia"))
    goals = {goal.name: goal for goal in tuned.goals}
    assert goals["go_to_ball"].relevance == (Literal(OBSTACLE_FAR),)
    assert goals["avoid_obstacle"] == network.goals[1]
    far = tuned.propositions[-1]
    assert far.name == OBSTACLE_FAR and far.membership is not None
    assert far.membership.membership(450.0) == 0.0 and far.membership.membership(600.0) == 1.0
    assert tuned.parameters.beta == COMBINED_INERTIA
    assert tuned.modules == network.modules
    with pytest.raises(ValueError, match="unknown tuning"):
        tune_combination(network, ("magic",))


def _started_experiment(out: Path) -> tuple[subprocess.Popen[bytes], list[bytes]]:
    """``ebn experiment exp1 --quick`` in its own process group, its stderr collected by a thread."""
    command = ["experiment", "exp1", "--quick", "--jobs", "2", "--out", str(out)]
    process = subprocess.Popen(
        [sys.executable, "-m", "ebn_core.cli", *command],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,  # a terminal's Ctrl-C reaches the whole group: so do we, below
    )
    chunks: list[bytes] = []
    stream = process.stderr
    assert isinstance(stream, io.BufferedReader)  # unbuffered it would be a FileIO, without read1
    threading.Thread(target=lambda: chunks.extend(iter(lambda: stream.read1(4096), b"")), daemon=True).start()
    return process, chunks


@pytest.mark.parametrize(("signal_name", "status"), [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_in_the_middle_of_work_ends_with_one_line_and_keeps_finished_jobs(
    tmp_path: Path, signal_name: str, status: int
) -> None:
    process, chunks = _started_experiment(tmp_path)
    deadline = time.monotonic() + 120
    while b"".join(chunks).count(b" jobs, ") < 3:  # progress shows: three jobs have finished
        assert process.poll() is None and time.monotonic() < deadline, b"".join(chunks).decode()
        time.sleep(0.05)
    number = getattr(signal, signal_name)
    if number == signal.SIGINT:
        os.killpg(process.pid, number)  # as Ctrl-C in a terminal: the workers get it too
    else:
        process.send_signal(number)  # as `kill PID`
    assert process.wait(timeout=60) == status
    time.sleep(0.2)  # the reader thread's last chunk
    stderr = b"".join(chunks).decode()
    last_lines = stderr.rsplit("\r", 1)[-1].splitlines()  # after the progress bar's last redraw
    assert "Traceback" not in stderr and "ForkPoolWorker" not in stderr, stderr
    message = last_lines[-1]
    assert last_lines[1:] == [message]
    assert message.startswith(f"ebn experiment: interrupted by {signal_name} after ")
    finished = int(message.split(" after ")[1].split(" of ")[0])
    assert finished >= 3
    with (tmp_path / "exp1" / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    jobs_written = {(row["variant"], row["training_size"], row["training_seed"]) for row in rows}
    assert len(jobs_written) == finished
    summary = json.loads((tmp_path / "exp1" / "summary.json").read_text())
    assert summary["metadata"]["interrupted"].startswith(f"{signal_name} after {finished} of ")
