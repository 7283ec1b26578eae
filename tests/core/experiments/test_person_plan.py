"""The person teacher's experiments (issue 21): its plan, its training sets, the reaction facts."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from ebn_core.cli import main
from ebn_core.experiments import behaviours
from ebn_core.experiments.behaviours import add_reaction_info, demonstrations, reaction_info
from ebn_core.experiments.plan import PERSON_PLAN, PlanError, Settings, jobs
from ebn_core.worlds.teacher import REACTION_STEPS_KEY


def test_the_person_plan_runs_its_variants_and_sizes_only_and_the_scripted_plan_is_untouched() -> None:
    scripted = Settings(seeds=3, tests=500)
    person = Settings(seeds=3, tests=500, teacher="person")
    estimated = Settings(seeds=3, tests=500, reaction="auto")
    assert not scripted.person_plan and person.person_plan and estimated.person_plan
    assert jobs("exp5", Settings(seeds=3, plan="person")) == jobs("exp5", person)
    for experiment, (variants, sizes) in PERSON_PLAN.items():
        planned = jobs(experiment, person)
        assert planned == jobs(experiment, estimated)  # the scripted teacher's comparison rows
        assert {job.variant for job in planned} == set(variants)
        assert {job.training_size for job in planned} - {0} == set(sizes)
        # every person job is a job of the scripted plan: the same situations and seeds
        assert set(planned) <= set(jobs(experiment, scripted))
    assert {(j.variant, j.training_size) for j in jobs("exp1", person)} >= {("ebn-expert-1", 90)}
    with pytest.raises(PlanError, match="no person-teacher runs"):
        jobs("exp2", person)


def test_the_training_sets_are_the_person_teachers_and_cached_apart() -> None:
    behaviours.clear_caches()
    quick = Settings(seeds=1, tests=2, quick=True)
    scripted = demonstrations("exp1", 3, 1, 1, quick)
    person = demonstrations("exp1", 3, 1, 1, Settings(seeds=1, tests=2, quick=True, teacher="person"))
    assert all(not d.metadata for d in scripted)
    assert all(d.metadata[REACTION_STEPS_KEY] in ("1", "2") for d in person)
    assert [d.situation for d in person] == [d.situation for d in scripted]
    behaviours.clear_caches()


def test_the_reaction_facts_count_the_estimates_equal_to_the_truth() -> None:
    training = [
        SimpleNamespace(metadata={REACTION_STEPS_KEY: "2"}),
        SimpleNamespace(metadata={REACTION_STEPS_KEY: "1"}),
        SimpleNamespace(metadata={}),  # the scripted teacher: 0
    ]
    estimate = SimpleNamespace(steps=(2, 2, 0), folder=2, estimated=True)
    info = reaction_info(SimpleNamespace(stats={"reaction": estimate}), training)  # type: ignore[arg-type]
    assert info == {"reaction_demonstrations": 3.0, "reaction_correct": 2.0, "reaction_folder": 2.0}
    # nothing estimated (--reaction 0, or a learner without the option): no facts
    assert reaction_info(SimpleNamespace(stats={}), training) == {}  # type: ignore[arg-type]
    assert add_reaction_info(info, info)["reaction_correct"] == 4.0


def test_bad_teaching_options_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", "exp1", "--quick", "--reaction", "soon", "--out", str(tmp_path)]) == 2
    assert "--reaction must be 0, auto or a number of steps" in capsys.readouterr().err
    # a number beyond the range says the range (it said "a number of steps, not '99'")
    assert main(["experiment", "exp1", "--quick", "--reaction", "99", "--out", str(tmp_path)]) == 2
    assert "a number of steps 0..20, not '99'" in capsys.readouterr().err
    code = main(["experiment", "exp2", "--quick", "--teacher", "person", "--out", str(tmp_path)])
    assert code == 1
    assert "exp2 has no person-teacher runs" in capsys.readouterr().err
