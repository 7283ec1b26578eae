"""Experiments 5-7 (the striker): their plan, the percepts by name, and jobs run for real (small)."""

from __future__ import annotations

import numpy as np
import pytest

from ebn_core.experiments import striker
from ebn_core.experiments.plan import Job, Settings, conditions, experiment_names, jobs
from ebn_core.experiments.striker import Columns, skill
from ebn_core.experiments.trials import run_job
from ebn_core.worlds.striker.percepts import percept_names

QUICK = Settings(seeds=1, tests=2, quick=True)


def test_the_seven_experiments_are_planned_with_the_protocols_sizes() -> None:
    assert experiment_names()[:7] == ("exp1", "exp2", "exp3", "exp4", "exp5", "exp6", "exp7")
    full = Settings(seeds=3)
    sizes = {job.training_size for job in jobs("exp5", full) if job.variant == "ebn-mdlp-1"}
    assert sizes == {30, 60, 120, 240, 480}
    assert {job.training_size for job in jobs("exp5", full) if job.variant == "knn"} == {240}
    assert {job.training_seed for job in jobs("exp5", full)} == {1, 2, 3}
    assert [c[2] for c in conditions("exp6", full)] == [3, 5]
    assert [c[1] for c in conditions("exp7", full)] == [0.0, 0.05, 0.10, 0.15, 0.20]
    assert striker.test_count("exp5", 240, full) == 300 and striker.test_count("exp5", 120, full) == 100
    assert striker.test_count("exp6", 240, full) == 300 and striker.test_count("exp7", 240, full) == 100


def test_exp5_runs_the_trivial_network_at_the_smallest_sizes_on_the_first_100_test_situations() -> None:
    full, quick = Settings(seeds=3), Settings(seeds=1, tests=2, quick=True)
    trivial = [job for job in jobs("exp5", full) if job.variant == "trivial"]
    assert sorted({job.training_size for job in trivial}) == [30, 60]
    assert {job.training_seed for job in trivial} == {1, 2, 3}
    assert all(striker.test_count("exp5", job.training_size, full) == 100 for job in trivial)
    assert [job.training_size for job in jobs("exp5", quick) if job.variant == "trivial"] == [30]
    assert striker.fits_of(trivial[0]) == [("striker", "trivial", "mdlp", 1, 30, 1)]


def test_exp7_learns_on_the_filtered_skill_from_exp5s_demonstrations_and_shares_only_the_teacher() -> None:
    # exp. 7 (noisy percepts) learns on striker_filtered.yaml, exp. 5 and 6 on striker.yaml; all
    # three read the one recorded training set of the striker's teacher
    from ebn_core.experiments.striker import recordings_of, shared_key

    full = Settings(seeds=3)
    assert striker.skill(striker.SKILL_OF["exp7"]).filters
    assert not striker.skill(striker.SKILL_OF["exp5"]).filters
    assert not striker.skill(striker.SKILL_OF["exp6"]).filters
    exp5, exp7 = Job("exp5", "ebn-mdlp-1", 240, 1), Job("exp7", "ebn", 240, 1)
    assert striker.fits_of(exp7) == [("striker_filtered", "tree", "mdlp", 1, 240, 1)]
    assert striker.fits_of(exp5) == [("striker", "tree", "mdlp", 1, 240, 1)]
    assert recordings_of(exp7) == recordings_of(exp5) == [("striker", 1, 1, 240)]
    # another skill, other episodes: only the teacher's noise-free episodes are shared
    assert shared_key(exp5, full) is None and shared_key(exp7, full) is None
    assert shared_key(Job("exp7", "teacher", 0, 1), full) is not None


def test_a_skill_reads_the_worlds_percepts_by_name_and_derives_its_own() -> None:
    columns = Columns(percept_names(True), skill("striker"))
    row = columns.row(np.array([500.0, 170.0, 4000.0, -170.0, 300.0, 10.0]))
    assert columns.names[4:] == ("goal_ball.angle", "p.distance", "p.bearing")
    assert list(row[:4]) == [500.0, 170.0, 4000.0, -170.0]
    assert row[4] == pytest.approx(20.0)  # wrapped: -170 - 170 = -340 -> 20
    # the approach point P, 350 mm behind the ball on the goal's line through it (a new episode:
    # the skill's filters start from this step's measurement)
    columns.reset()
    straight = columns.row(np.array([500.0, 0.0, 4000.0, 0.0, 300.0, 10.0]))
    assert list(straight[5:]) == pytest.approx([150.0, 0.0])
    avoid = Columns(percept_names(False), skill("striker_avoid"))  # no obstacle: its absent values
    values = avoid.row(np.array([500.0, 0.0, 4000.0, 0.0]))
    assert list(values[4:6]) == [5000.0, 0.0]


@pytest.mark.parametrize("obstacles", [False, True])
@pytest.mark.parametrize("name", ["striker", "striker_filtered", "striker_obstacles", "striker_avoid"])
def test_the_derived_columns_from_a_tuple_equal_each_operation_on_its_own(obstacles: bool, name: str) -> None:
    # Columns computes a beyond point's distance and bearing by one call and reads the world's
    # tuple; row_by_operation calls each operation on its own, from an array: equal to the bit.
    columns = Columns(percept_names(obstacles), skill(name))
    rng = np.random.default_rng(5)
    width = len(percept_names(obstacles))
    rows = np.column_stack([rng.uniform(0.0, 6000.0, 300), rng.uniform(-180.0, 180.0, 300)] * (width // 2))
    rows[0, :4] = [500.0, 30.0, 500.0, 30.0]  # ball and goal at one point: the line has no direction
    rows[1, :4] = [0.0, 0.0, 4000.0, 180.0]
    for values in rows:  # each row an episode's first (the skill's filters keep it as it is)
        columns.reset()
        expected = columns.row_by_operation(values)
        columns.reset()
        assert columns.row(values).tobytes() == expected.tobytes()
        columns.reset()
        assert columns.row(tuple(values.tolist())).tobytes() == expected.tobytes()
    demonstration = striker.demonstrations("striker", 1, 1, 1)[0]
    if not obstacles:
        converted = columns.demonstration(demonstration).percepts
        columns.reset()  # along the record as Columns.demonstration runs the filters
        reference = []
        for t, values in enumerate(demonstration.percepts):
            if t > 0:
                columns.command(demonstration.commands[t - 1])
            reference.append(columns.row_by_operation(values))
        assert converted.tobytes() == np.array(reference).tobytes()


def test_teacher_jobs_of_experiments_5_to_7_give_rows_of_every_condition() -> None:
    for experiment, per_job in (("exp5", 2), ("exp6", 4), ("exp7", 4)):
        result = run_job(Job(experiment, "teacher", 0, 1), QUICK)
        assert len(result.rows) == per_job
        assert all(row.steps <= 600 for row in result.rows)
        assert {row.outcome for row in result.rows} <= {"success", "timeout", "out", "own_goal", "collision"}


@pytest.mark.slow
def test_a_learned_striker_tree_runs_from_its_own_training_set() -> None:
    result = run_job(Job("exp5", "tree-mdlp", 30, 1), Settings(seeds=1, tests=1, quick=True))
    assert len(result.rows) == 1 and result.info["modules"] > 0
    again = run_job(Job("exp5", "tree-mdlp", 30, 1), Settings(seeds=1, tests=1, quick=True))
    assert again.rows == result.rows  # seeded: the same rows


@pytest.mark.slow
def test_a_learned_striker_network_acts_and_scores_on_its_first_test_situations() -> None:
    # With the paper's single goal and Pi the striker's network sent no action at all (0 of 100):
    # no executable module had positive activation. The shipped goals file's sub-goals, Pi and
    # leaf_action_share (docs/striker.md) make it score; this guards that from 30 demonstrations.
    result = run_job(Job("exp5", "ebn-mdlp-1", 30, 1), Settings(seeds=1, tests=4, quick=True))
    assert result.info["decisions"] > 0
    assert sum(row.success for row in result.rows) >= 3, [row.outcome for row in result.rows]


@pytest.mark.slow
def test_preparing_the_training_sets_and_fits_in_the_pool_changes_no_row() -> None:
    from ebn_core.experiments import striker
    from ebn_core.experiments.runner import run_jobs

    settings = Settings(seeds=1, tests=1, quick=True)
    planned = [Job("exp5", "tree-mdlp", 30, 1), Job("exp5", "ebn-mdlp-1", 30, 1), Job("exp5", "knn", 60, 1)]
    assert striker.recording_tasks(planned) == [("striker", 1, 1, 0, 40), ("striker", 1, 1, 40, 60)]
    assert striker.fit_tasks(planned) == [  # the tree's and the EBN's (one fit), the kNN's
        ("striker", "tree", "mdlp", 1, 30, 1),
        ("striker", "knn", "", 1, 60, 1),
    ]
    serial = run_jobs(planned, settings, processes=1)
    striker.clear_caches()
    pooled = run_jobs(planned, settings, processes=2)  # records and learns in the pool first
    assert [r.rows for r in pooled] == [r.rows for r in serial]
    assert [r.info.get("modules") for r in pooled] == [r.info.get("modules") for r in serial]


def test_the_striker_goal_propositions_are_named_apart_from_the_expert_intervals() -> None:
    # a learner refuses goal propositions named like a learned interval ("clash"), which stopped
    # every expert fit of experiment 5 once the sub-goal ball_ahead was added
    from pathlib import Path

    import yaml

    expert = yaml.safe_load(Path(striker.striker_expert_path()).read_text())
    intervals = {name for entry in expert["percepts"].values() for name in entry.get("names", [])}
    for name in ("striker", "striker_obstacles", "striker_avoid"):
        goals = skill(name).goals
        assert not {p.name for p in goals.propositions} & intervals, name


def test_exp7s_noise_free_episodes_found_in_exp5s_task_are_the_ones_it_would_run() -> None:
    # Exp. 5's and exp. 7's jobs of one behaviour share a task; exp. 7's noise-free condition
    # takes exp. 5's episodes (shared_key). Its rows, decision count and examples must be those
    # of exp. 7's job run alone.
    from ebn_core.experiments.runner import bundles
    from ebn_core.experiments.striker import shared_key

    settings = Settings(seeds=1, tests=2, quick=True)
    exp5, exp7 = Job("exp5", "teacher", 0, 1), Job("exp7", "teacher", 0, 1)
    assert shared_key(exp5, settings) == shared_key(exp7, settings) is not None
    assert shared_key(Job("exp5", "teacher-2", 0, 1), settings) is None  # no exp. 7 partner
    assert shared_key(Job("exp5", "ebn-mdlp-1", 30, 1), settings) is None  # not exp. 7's size
    assert (exp5, exp7) in bundles([exp7, exp5, Job("exp6", "teacher", 0, 1)], settings)
    shared: dict[object, object] = {}
    run_job(exp5, settings, shared)
    assert len(shared) == 2  # the two noise-free test situations exp. 7 runs
    found = run_job(exp7, settings, shared)
    assert shared == {}
    alone = run_job(exp7, settings)
    assert found.rows == alone.rows
    assert found.info["decisions"] == alone.info["decisions"]
    assert found.examples.keys() == alone.examples.keys()
    for failure, record in found.examples.items():
        other = alone.examples[failure]
        assert record.situation == other.situation and record.percepts.tobytes() == other.percepts.tobytes()
