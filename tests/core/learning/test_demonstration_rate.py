"""The rate demonstrations were given at (what a reaction in seconds counts in) comes from the
recordings' ``rate_hz`` metadata, else the skill's ``step.rate_hz``, else 5 Hz; no world is named.

The striker's shipped skill files fix its protocol's 10 Hz; the paper's fix none (their protocol
fixes a step's motion, 0.1 s, not the rate steps are shown at: the quickstart's person teaches at 5).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.learning import learner as learner_module
from ebn_core.learning.learner import Learner, demonstration_rate
from ebn_core.skills.model import SkillError
from ebn_core.skills.paper import paper_skill
from ebn_core.skills.skill_file import load_skill, skill_from_dict
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.episode import record_demonstrations


@pytest.fixture(scope="module")
def demonstrations() -> list[Demonstration]:
    return record_demonstrations("exp1", 4, seed=3)


def test_the_shipped_skills_declare_the_rate_their_protocol_fixes() -> None:
    for name in ("striker", "striker_filtered", "striker_avoid", "striker_obstacles"):
        assert load_skill(name).step.rate_hz == 10.0, name
    for name in ("go_to_ball", "avoid_obstacle"):
        assert paper_skill(name).step.rate_hz is None, name
        assert paper_skill(name).step.match == "exact"


def test_metadata_then_skill_then_five_hz(demonstrations: list[Demonstration]) -> None:
    assert demonstration_rate(demonstrations) == 5.0  # go_to_ball's file fixes none
    tagged = [replace(d, metadata={**d.metadata, "rate_hz": "7.5"}) for d in demonstrations]
    assert demonstration_rate(tagged) == 7.5
    assert demonstration_rate(tagged, load_skill("striker")) == 7.5  # the recording says it
    assert demonstration_rate(demonstrations, load_skill("striker")) == 10.0
    # demonstrations that disagree, or say nonsense, say nothing: the skill's rate then
    mixed = [*tagged[:3], *demonstrations[3:]]
    assert demonstration_rate(mixed, load_skill("striker")) == 10.0
    nonsense = [replace(d, metadata={"rate_hz": "-3"}) for d in demonstrations]
    assert demonstration_rate(nonsense) == 5.0
    # no skill given: the shipped file the demonstrations name (a striker recording: 10 Hz)
    named = [replace(d, skill="striker_avoid") for d in demonstrations]
    assert demonstration_rate(named) == 10.0
    assert demonstration_rate([replace(d, skill="my_robot") for d in demonstrations]) == 5.0
    assert demonstration_rate([]) == 5.0


def test_the_learner_counts_a_reaction_in_seconds_at_that_rate(demonstrations: list[Demonstration]) -> None:
    def steps(chosen: list[Demonstration], **options: object) -> list[int]:
        result = Learner(goals="go_to_ball", method="trivial", reaction="0.4s", **options).fit(chosen)  # type: ignore[arg-type]
        return list(result.stats["reaction"].steps)

    assert steps(demonstrations) == [2] * 4  # 0.4 s at 5 Hz
    tagged = [replace(d, metadata={"rate_hz": "10"}) for d in demonstrations]
    assert steps(tagged) == [4] * 4
    assert steps(tagged, rate_hz=2.5) == [1] * 4  # as given wins
    assert Learner(goals="go_to_ball", skill=load_skill("striker")).rate_of(demonstrations) == 10.0


def test_the_learner_names_no_world() -> None:
    text = Path(learner_module.__file__).read_text(encoding="utf-8").lower()
    assert "worlds.striker" not in text and "striker_period" not in text
    rate = text[text.index("def demonstration_rate") : text.index("class learner")]
    rate_of = text[text.index("    def rate_of") : text.index("    def _reaction")]
    for name in ("striker", "paper", "percept_names"):
        assert name not in rate and name not in rate_of, name


def test_exact_matching_takes_a_rate_but_no_ages() -> None:
    document = dict(paper_skill().document)
    document["step"] = {"match": "exact", "rate_hz": 10}
    assert skill_from_dict(document, "x.yaml").step.rate_hz == 10.0
    document["step"] = {"match": "exact", "rate_hz": 0}
    with pytest.raises(SkillError, match=r"step\.rate_hz"):
        skill_from_dict(document, "x.yaml")
    document["step"] = {"match": "exact", "max_age_s": {"default": 1}}
    with pytest.raises(SkillError, match=r"step\.max_age_s: only for match: latest"):
        skill_from_dict(document, "x.yaml")


def test_replay_counts_seconds_at_the_bags_rate(
    demonstrations: list[Demonstration], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from ebn_core.io.bags import write_demonstration_bag

    folder = tmp_path / "bags"
    for demonstration in demonstrations:
        write_demonstration_bag(demonstration, folder)
    network = tmp_path / "net.yaml"
    assert main(["learn", str(folder), "--goals", "go_to_ball", "--reaction", "0", "-o", str(network)]) == 0
    capsys.readouterr()

    def replayed(bags: Path, *extra: str) -> tuple[int, float]:
        assert (
            main(["replay", str(bags), "--network", str(network), "--reaction", "0.4s", "--json", *extra])
            == 0
        )
        reaction = json.loads(capsys.readouterr().out)["reaction"]
        return reaction["steps"], reaction["rate_hz"]

    assert replayed(folder) == (2, 5.0)  # lockstep bags say no rate; the paper's skill fixes none: 5 Hz
    assert replayed(folder, "--rate", "10") == (4, 10.0)
    # bags recorded in real time at 10 Hz say so in their metadata
    timed = tmp_path / "timed"
    for demonstration in demonstrations:
        write_demonstration_bag(replace(demonstration, metadata={"rate_hz": "10"}), timed)
    assert replayed(timed) == (4, 10.0)
    # a rate no demonstration is given at is one line, status 2, before anything is read or written
    # (inf passed: replay printed "0 s at inf Hz", learn learned and then could not write the file)
    learn = ["learn", str(folder), "--goals", "go_to_ball", "-o", str(tmp_path / "new.yaml")]
    for bad in ("inf", "nan", "0", "1e-9", "20000"):
        for command in (learn, ["replay", str(folder), "--network", str(network)]):
            assert main([*command, "--rate", bad]) == 2
            error = capsys.readouterr().err.splitlines()
            assert error == [
                f"ebn {command[0]}: --rate: {float(bad):g} Hz must be a number of Hz in 0.01..10000"
            ]
    assert not (tmp_path / "new.yaml").exists()
