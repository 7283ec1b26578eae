"""A person's reaction, estimated from the demonstrations (``ebn_core.learning.reaction``), and the
learner's pairing with it: the decision from what the teacher saw, the effects from what the robot
did; ``--reaction 0`` is the pairing as recorded, bit for bit."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from ebn_core.analysis.replay import replay
from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.io.bags import write_demonstration_bag
from ebn_core.learning.learner import Learner, LearnError
from ebn_core.learning.reaction import (
    MAX_STEPS,
    ReactionError,
    estimate_demonstrations,
    parse_reaction,
)
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.scenarios import TRAIN, situations
from ebn_core.worlds.teacher import REACTION_STEPS_KEY, Teacher, teacher_seed


class _Late:
    """Test data only: the scripted teacher deciding on the percepts of ``d`` steps before (the
    first step's while fewer exist), as PROTOCOL.md's person teacher does."""

    uses_exact_percepts = True

    def __init__(self, teacher: Teacher, d: int) -> None:
        self.teacher, self.d, self.seed = teacher, d, teacher.seed
        self.seen: list[npt.NDArray[np.float64]] = []

    def reset(self, situation: object = None) -> None:
        self.teacher.reset()
        self.seen = []

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        self.seen.append(np.array(percepts))
        return self.teacher(self.seen[max(0, len(self.seen) - 1 - self.d)])


def _late_demonstrations(
    n: int, seed: int, reactions: tuple[int, ...]
) -> tuple[list[Demonstration], list[int]]:
    """Experiment 1's first ``n`` training situations, each with d drawn from ``reactions``."""
    draw = np.random.default_rng(seed)
    demonstrations, truth = [], []
    for situation in situations("exp1", TRAIN, count=n):
        d = int(draw.choice(reactions))
        teacher = Teacher(seed=teacher_seed(seed, situation.index), skill=situation.skill)
        demonstrations.append(run_episode(situation, _Late(teacher, d)))
        truth.append(d)
    return demonstrations, truth


@pytest.fixture(scope="module")
def person() -> tuple[list[Demonstration], list[int]]:
    """PROTOCOL.md's person teacher: 40 demonstrations, d from {1, 2} (its metadata: the truth the
    estimate is checked against here, never read by the learner)."""
    demonstrations = record_demonstrations("exp1", 40, seed=5, teacher="person")
    return demonstrations, [int(d.metadata[REACTION_STEPS_KEY]) for d in demonstrations]


def test_the_estimate_finds_each_demonstrations_reaction(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    demonstrations, truth = person
    reaction = estimate_demonstrations(demonstrations)
    right = sum(1 for found, true in zip(reaction.steps, truth, strict=True) if found == true)
    assert right >= 0.9 * len(truth)
    assert reaction.folder in (1, 2) and reaction.estimated
    assert np.argmax(reaction.scores) in (1, 2)  # the folder's agreement peaks at a person's shift
    assert "from 40 demonstrations; per demonstration" in reaction.summary()
    assert reaction.warnings() == []


def test_the_scripted_teacher_is_estimated_at_zero() -> None:
    demonstrations = record_demonstrations("exp1", 40, seed=5)
    reaction = estimate_demonstrations(demonstrations)
    assert reaction.steps == (0,) * 40 and reaction.folder == 0 and reaction.is_zero


@pytest.mark.slow  # ~10 s: 240 striker demonstrations recorded and learned
def test_one_long_scripted_demonstration_does_not_leave_zero_on_chance_evidence() -> None:
    # The striker's scripted teacher, recording seed 1: demonstration 128 (364 commands) agreed by
    # chance 24 nats better at 1 step, more than the prior's fixed penalty; the per-command margin
    # of a shift no other demonstration is at (RARE_MARGIN) keeps it, and every other, at 0.
    from ebn_core.experiments.striker import Columns
    from ebn_core.experiments.striker import skill as striker_skill
    from ebn_core.worlds.striker.episode import record_striker_demonstrations
    from ebn_core.worlds.striker.percepts import percept_names

    skill = striker_skill("striker")
    columns = Columns(percept_names(False), skill)
    recorded = record_striker_demonstrations(240, 1, 2, teacher="scripted")
    learner = Learner(skill.goals, reaction="auto", skill=skill, resources=2)
    reaction = learner.fit([columns.demonstration(d) for d in recorded]).stats["reaction"]
    assert reaction.folder == 0 and reaction.steps == (0,) * 240


def test_a_folder_of_short_demonstrations_says_when_its_estimate_rests_on_a_tie() -> None:
    # Experiment 2's avoidance (~10 commands each, fewer than MIN_STEPS): the person teacher's
    # (d from {1, 2}) folder agreement is 0.879 at 0 and 0.873 at 2 steps, within its noise: said.
    # The scripted teacher's falls off past 0 (0.899, 0.863, ...): nothing to say.
    obstacle = ("obstacle.distance", "obstacle.bearing")
    person = estimate_demonstrations(
        record_demonstrations("exp2", 400, 1, teacher="person"), percepts=obstacle
    )
    assert person.short > 200 and 2 in person.alike
    assert any("as good at" in line and "uncertain" in line for line in person.warnings())
    scripted = estimate_demonstrations(record_demonstrations("exp2", 400, 1), percepts=obstacle)
    assert scripted.is_zero and scripted.alike == ()
    assert not any("as good at" in line for line in scripted.warnings())


def test_few_demonstrations_are_estimated_but_said_to_be_uncertain() -> None:
    reaction = estimate_demonstrations(record_demonstrations("exp1", 5, seed=5))
    assert sum("estimate is uncertain" in warning for warning in reaction.warnings()) == 1
    # the measured share it quotes (docs/reaction_measure.py at 3 and 5; it quoted 75-85 %)
    assert any("of 3-5 demonstrations 65-84 % are found" in warning for warning in reaction.warnings())


def test_a_shorter_reaction_everywhere_is_found_too() -> None:
    demonstrations, _ = _late_demonstrations(20, 3, (2,))
    reaction = estimate_demonstrations(demonstrations)
    assert reaction.folder == 2 and reaction.steps.count(2) >= 18


def test_short_demonstrations_take_the_folders_estimate_and_say_so(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    demonstrations, _ = person
    short = [
        Demonstration(d.situation, d.skill, d.seed, d.percepts[:6], d.commands[:5], d.poses[:6], d.outcome)
        for d in demonstrations[:3]
    ]
    reaction = estimate_demonstrations(list(demonstrations) + short)
    assert reaction.short == 3
    assert reaction.steps[-3:] == (reaction.folder,) * 3
    assert sum("fewer than" in warning for warning in reaction.warnings()) == 1


def test_an_estimate_at_the_edge_of_the_range_is_reported() -> None:
    demonstrations, _ = _late_demonstrations(20, 4, (MAX_STEPS + 2,))
    reaction = estimate_demonstrations(demonstrations)
    assert reaction.folder == MAX_STEPS and reaction.at_edge
    assert any("largest searched" in warning for warning in reaction.warnings())


def test_reaction_values_parse_or_fail_with_one_reason() -> None:
    assert parse_reaction("auto").auto
    assert parse_reaction("2").steps == 2
    assert parse_reaction("0.3s").given_steps(5.0) == 2  # 1.5 steps at 5 Hz: rounded to even
    assert parse_reaction("0.4").given_steps(10.0) == 4
    for bad in ("-1", "soon", "21", "1e3"):
        with pytest.raises(ReactionError):
            parse_reaction(bad)
    with pytest.raises(ReactionError, match=r"^--reaction: 100s is out of range \(at most 20 s\)$"):
        parse_reaction("100s")  # it said "100s s is out of range"
    with pytest.raises(ReactionError, match=r"0\.\.20 steps"):
        parse_reaction("5s").given_steps(10.0)
    with pytest.raises(LearnError):
        Learner("go_to_ball", reaction="later")


# The network files today's learner (before reactions) wrote for these inputs: --reaction 0 must
# keep them bit for bit (recompute with the learner of 689228d if the file format changes).
TODAY = {
    (1, "tree"): "aa2855fa865ab6ae841783f0173b51eca8d2d21b60edc42e5a65fca2a859f1aa",
    (1, "trivial"): "1dc65b062184d99a1269e7fa9f6d9f8efff876c55aba26eaed9a27c4b90387f7",
    (2, "tree"): "6bb748c16c9cff2eabe2dcf1fef5cf29b0486a152dff5f926d8b5e8e4993dcd3",
    (2, "trivial"): "02c01e52182faed081a3ebac9d443fcc204359a30a92eebb493942aedddd21b5",
}


@pytest.mark.parametrize("resources", [1, 2])
def test_reaction_zero_learns_todays_networks_bit_for_bit(resources: int, tmp_path: Path) -> None:
    demonstrations = record_demonstrations("exp1", 12, seed=7, resources=resources)
    for method in ("tree", "trivial"):
        network = Learner("go_to_ball", method=method, resources=resources, seed=3, reaction=0)
        path = tmp_path / f"{method}.yaml"
        save_network(network.fit(demonstrations).network, path)
        assert hashlib.sha256(path.read_bytes()).hexdigest() == TODAY[(resources, method)]


def test_the_decision_comes_from_what_the_teacher_saw(person: tuple[list[Demonstration], list[int]]) -> None:
    demonstrations, _ = person
    as_recorded = Learner("go_to_ball", reaction=0).fit(demonstrations)
    estimated = Learner("go_to_ball", reaction="auto").fit(demonstrations)
    # the tree predicts the person's commands far better from what they saw
    recorded_accuracy = as_recorded.stats["trees"][0]["cv_accuracy"]
    assert estimated.stats["trees"][0]["cv_accuracy"] > recorded_accuracy + 0.1
    entry = estimated.network.source["reaction"]
    assert isinstance(entry, dict)
    assert entry["steps"] in (1, 2) and entry["estimated"] and sum(entry["per_demonstration"].values()) == 40
    assert "reaction" not in as_recorded.network.source
    # and the network agrees with the person far better when shown what the person saw
    steps = estimated.stats["reaction"].steps
    assert replay(estimated.network, demonstrations, reactions=steps).agreement > (
        replay(estimated.network, demonstrations).agreement + 0.05
    )


def test_the_estimate_does_not_depend_on_the_learners_seed(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    demonstrations, _ = person
    found = {
        Learner("go_to_ball", reaction="auto", seed=seed).fit(demonstrations).stats["reaction"].steps
        for seed in (0, 1, 2)
    }
    assert len(found) == 1


def test_learn_and_replay_print_the_reaction_and_refuse_a_bad_one(
    person: tuple[list[Demonstration], list[int]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    demonstrations, _ = person
    bags = tmp_path / "bags"
    for demonstration in demonstrations[:20]:
        write_demonstration_bag(demonstration, bags)
    output = tmp_path / "net.yaml"
    assert main(["learn", str(bags), "--goals", "go_to_ball", "-o", str(output)]) == 0
    text = capsys.readouterr().out
    assert "reaction: " in text and "at 5 Hz, from 20 demonstrations; per demonstration" in text
    reaction = load_network(output).source["reaction"]
    assert isinstance(reaction, dict) and reaction["estimated"] is True
    assert main(["replay", str(bags), "--network", str(output)]) == 0
    text = capsys.readouterr().out
    assert "with the network shown what the teacher saw: agreement" in text
    assert main(["replay", str(bags), "--network", str(output), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    assert replayed["reaction"]["estimated"] and len(replayed["reaction"]["per_demonstration"]) == 20
    assert replayed["reaction"]["agreement"] > replayed["agreement"]  # shown what the person saw
    zero = tmp_path / "zero.yaml"
    assert (
        main(["learn", str(bags), "--goals", "go_to_ball", "-o", str(zero), "--reaction", "0", "--json"]) == 0
    )
    report = json.loads(capsys.readouterr().out)
    assert report["reaction"]["steps"] == 0 and not report["reaction"]["estimated"]
    assert "reaction" not in load_network(zero).source  # learned as before
    for bad in ("-2", "99", "whenever", "30s"):
        assert (
            main(
                [
                    "learn",
                    str(bags),
                    "--goals",
                    "go_to_ball",
                    "-o",
                    str(tmp_path / "x.yaml"),
                    "--reaction",
                    bad,
                ]
            )
            == 2
        )
        error = capsys.readouterr().err
        assert error.count("\n") == 1 and error.startswith("ebn learn: --reaction")
    assert not (tmp_path / "x.yaml").exists()
    assert main(["replay", str(bags), "--network", str(output), "--reaction", "soon"]) == 2


def test_two_resources_and_a_skill_file_learn_the_decision_from_what_the_teacher_saw() -> None:
    from ebn_core.skills.paper import paper_skill

    draw = np.random.default_rng(8)
    demonstrations = []
    for situation in situations("exp1", TRAIN, count=30):
        teacher = Teacher(seed=teacher_seed(8, situation.index), skill=situation.skill, resources=2)
        late = _Late(teacher, int(draw.choice((1, 2))))
        demonstrations.append(run_episode(situation, late, resources=2))
    two = Learner("go_to_ball", resources=2, reaction="auto").fit(demonstrations)
    at_zero = Learner("go_to_ball", resources=2, reaction=0).fit(demonstrations)
    assert [t["resource"] for t in two.stats["trees"]] == ["translation", "rotation"]
    rotation = 1  # the turn decision is the one a late answer blurs
    assert (
        two.stats["trees"][rotation]["cv_accuracy"] > at_zero.stats["trees"][rotation]["cv_accuracy"] + 0.05
    )
    assert two.stats["reaction"].folder in (1, 2)
    skill = paper_skill("go_to_ball")
    with_skill = Learner(skill.goals, skill=skill, reaction="auto").fit(demonstrations)
    assert with_skill.stats["reaction"].steps == two.stats["reaction"].steps  # the same percepts, cells
    entry = with_skill.network.source["reaction"]
    assert isinstance(entry, dict) and entry["steps"] == two.stats["reaction"].folder


def test_demonstrations_that_disagree_widely_are_reported(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    late, _ = person
    far, _ = _late_demonstrations(20, 9, (5,))
    reaction = estimate_demonstrations(list(late[:20]) + far)
    assert reaction.wide
    assert any("disagree widely" in warning for warning in reaction.warnings())


def test_a_persons_correction_stretch_is_paired_with_what_they_saw(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    from ebn_core.learning.corrections import correction_record, fold_corrections
    from ebn_core.learning.learner import learning_pairs

    demonstrations, _ = person
    long = next(d for d in demonstrations if d.steps >= 30)
    correction = correction_record(long, range(10, 25))
    folded = fold_corrections([correction], context=MAX_STEPS)
    (stretch,) = folded.training
    assert stretch.metadata["context_steps"] == str(MAX_STEPS) and stretch.steps == 15 + MAX_STEPS
    pairs = learning_pairs([stretch])
    assert pairs.steps == 15 and pairs.step_rows[0] == MAX_STEPS  # the network's steps give no pair
    fitted = Learner("go_to_ball", reaction=2).fit([*demonstrations, stretch])
    assert fitted.stats["steps"] == sum(d.steps for d in demonstrations) + 15
    # at 0 the context changes nothing: the same network as from the bare stretch
    bare = fold_corrections([correction]).training
    assert bare[0].steps == 15
    with_context = Learner("go_to_ball", reaction=0).fit([*demonstrations, stretch]).network
    without = Learner("go_to_ball", reaction=0).fit(list(demonstrations) + bare).network
    assert with_context.modules == without.modules and with_context.propositions == without.propositions


def test_the_network_files_reaction_is_checked_on_loading(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    from ebn_core.ebn.network_file import NetworkFileError, network_from_dict, network_to_dict

    demonstrations, _ = person
    data = network_to_dict(Learner("go_to_ball", reaction="auto").fit(demonstrations[:10]).network)
    assert network_from_dict(data).source["reaction"] == data["source"]["reaction"]
    for key, value, message in (
        ("steps", -1, "source.reaction.steps: -1 is outside"),
        ("steps", 1.5, "source.reaction.steps: expected an integer"),
        ("rate_hz", 0, "source.reaction.rate_hz: 0 is outside (0, inf]"),
    ):
        broken = {
            **data,
            "source": {**data["source"], "reaction": {**data["source"]["reaction"], key: value}},
        }
        with pytest.raises(NetworkFileError, match=re.escape(message)):
            network_from_dict(broken)
    with pytest.raises(NetworkFileError, match=r"source\.reaction: expected a mapping"):
        network_from_dict({**data, "source": {**data["source"], "reaction": 2}})


def test_a_folder_of_a_person_and_the_scripted_teacher_keeps_each_at_its_own(
    person: tuple[list[Demonstration], list[int]],
) -> None:
    # 20 person demonstrations (d 1-2) beside 20 of the scripted teacher (d 0) on other situations:
    # started at the folder's d alone, the prior held all 20 scripted ones at 1-2 (19 of 40 right)
    late, truth = person
    scripted = record_demonstrations("exp1", 40, seed=205)[20:]
    reaction = estimate_demonstrations(list(late[:20]) + scripted)
    expected = list(truth[:20]) + [0] * 20
    right = sum(1 for found, true in zip(reaction.steps, expected, strict=True) if found == true)
    assert right >= 34, reaction.steps
    assert reaction.steps[20:].count(0) >= 16
    assert reaction.mixed and any("several teachers" in warning for warning in reaction.warnings())
    assert reaction.to_source()["mixed"] is True
    # one teacher's folder is never taken for several
    assert not estimate_demonstrations(late).mixed
    assert not estimate_demonstrations(record_demonstrations("exp1", 40, seed=205)).mixed


def test_replay_estimates_over_the_percepts_learn_counted(
    person: tuple[list[Demonstration], list[int]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # a goals file that splits fewer percepts than the network reads (the striker's skill does so):
    # ebn replay counted its cells over all of the network's and found 1 x10, 2 x10 where ebn learn
    # had found 1 x20 on the same bags
    from ebn_core.ebn.goals import resolve_goals_path

    demonstrations, _ = person
    bags = tmp_path / "bags"
    for demonstration in demonstrations[:20]:
        write_demonstration_bag(demonstration, bags)
    goals = tmp_path / "goals.yaml"
    shipped = resolve_goals_path("go_to_ball").read_text()
    goals.write_text(shipped + "\npercepts: [ball.distance, obstacle.distance]\n")
    output = tmp_path / "net.yaml"
    assert main(["learn", str(bags), "--goals", str(goals), "-o", str(output), "--json"]) == 0
    learned = json.loads(capsys.readouterr().out)["reaction"]
    source = load_network(output).source["reaction"]
    assert isinstance(source, dict) and source["percepts"] == ["ball.distance", "obstacle.distance"]
    assert main(["replay", str(bags), "--network", str(output), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)["reaction"]
    found = [entry["reaction"] for entry in replayed["per_demonstration"]]
    assert found == learned["per_demonstration_steps"]
