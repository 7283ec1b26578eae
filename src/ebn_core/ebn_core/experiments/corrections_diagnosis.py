"""Why corrections fall back after a few rounds on experiment 3: measurements beside the study.

``python -m ebn_core.experiments.corrections_diagnosis [--seeds N] [--tests T] [--rounds R]`` runs
the corrections study's teaching (:func:`~ebn_core.experiments.corrections.teach_rounds`, the same
seeds and situations) and prints per round and seed:

- each arm's success on the test set, its failures by outcome, its modules by action, and how
  much of each skill's training data there is, how much of it corrections, and which commands;
- the two arms' networks crossed: go to ball learned from one arm's records with avoid obstacle
  from the other's (which skill's corrections make the difference);
- the corrector's own stretches: how many, why they began, and how the corrected episodes ended
  (a collision while the corrector drove means the labels it recorded led into it).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

from ebn_core.experiments.corrections import (
    ARMS,
    CORRECTIONS,
    FRESH,
    Exp3Study,
    Learned,
    StudySettings,
    combined_network,
    teach_rounds,
)
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, GO_TO_BALL


def _tested(world: Exp3Study, learned: Learned, seed: int) -> dict[str, Any]:
    episodes = [world.test_episode(learned, situation, seed) for situation in world.tests()]
    failures: dict[str, int] = {}
    for episode in episodes:
        if not episode.succeeded:
            failures[episode.outcome] = failures.get(episode.outcome, 0) + 1
    return {"success": sum(e.succeeded for e in episodes) / len(episodes), "failures": failures}


def diagnose_seed(seed: int, settings: StudySettings) -> list[dict[str, Any]]:
    """One row per round: both arms, the crossed networks, the corrector's stretches."""
    from ebn_core.ebn.policy import NetworkPolicy

    world = Exp3Study(settings)
    rows: list[dict[str, Any]] = []
    for state in teach_rounds(seed, settings):
        row: dict[str, Any] = {"seed": seed, "round": state.round}
        for arm in ARMS:
            row[arm] = {**_tested(world, state.learned[arm], seed), **state.learned[arm].info}
            for skill in (GO_TO_BALL, AVOID_OBSTACLE):
                records = state.records[arm][skill]
                row[arm][f"{skill}_records"] = len(records)
                row[arm][f"{skill}_steps"] = sum(len(r.commands) for r in records)
        if state.round:
            for name, go_arm, avoid_arm in (
                ("go_c_avoid_f", CORRECTIONS, FRESH),
                ("go_f_avoid_c", FRESH, CORRECTIONS),
            ):
                network = combined_network(
                    state.records[go_arm][GO_TO_BALL],
                    state.records[avoid_arm][AVOID_OBSTACLE],
                    weight=1,
                    seed=seed,
                )
                row[name] = _tested(world, Learned(NetworkPolicy(network), {}), seed)["success"]
            stretches = sum(w.takeovers for w in state.watched)
            reasons: dict[str, int] = {}
            for watched in state.watched:
                for reason in watched.reasons:
                    reasons[reason] = reasons.get(reason, 0) + 1
            ended: dict[str, int] = {}
            collided_while_correcting = 0
            for watched in state.watched:
                ended[watched.episode.outcome] = ended.get(watched.episode.outcome, 0) + 1
                driven = {s for steps in watched.corrected.values() for s in steps}
                last = watched.episode.steps - 1
                if watched.episode.outcome == "collision" and any(s >= last - 2 for s in driven):
                    collided_while_correcting += 1
            row["corrector"] = {
                "stretches": stretches,
                "reasons": reasons,
                "episodes_ended": ended,
                "collided_while_correcting": collided_while_correcting,
            }
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    """Print the diagnosis as one JSON line per round and seed."""
    parser = argparse.ArgumentParser(prog="python -m ebn_core.experiments.corrections_diagnosis")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--tests", type=int, default=100)
    args = parser.parse_args(argv)
    settings = StudySettings(seeds=tuple(range(1, args.seeds + 1)), rounds=args.rounds, tests=args.tests)
    for seed in settings.seeds:
        diagnose_seed(seed, settings)
    return 0


if __name__ == "__main__":
    sys.exit(main())
