"""Kill the teach node with SIGKILL during recording, again and again, and check what survived.

    scripts/kill_recorder [--kills 20] [--seed 1] [--out DIR] [--min-delay 0.3] [--max-delay 1.2]

The sim (lockstep, experiment 1's training situations) and the scripted teacher run throughout;
the teach node records into one folder and is killed (SIGKILL, no chance to close anything) at a
random moment of each round, then started again. Afterwards every bag is checked: a bag whose
demonstration had ended before a kill must read and equal the demonstration ``ebn record`` makes
for the same situation and seed; the bags of demonstrations in progress at a kill are the only
losses, and ``ebn learn`` must learn from every finished bag and name each lost one with its
reason. Prints a table per round and a summary; exit status 0 when everything held.

Needs the colcon build (scripts/setup). Every random delay comes from ``--seed``.
``scripts/kill_recorder`` is the command; this module is its code (checked by ruff and mypy).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import random
import re
import signal
import sys
import tempfile
import time
from collections.abc import Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from ebn_core.io.processes import NodeProcesses, ProcessError, default_install


@dataclass
class Round:
    """One kill: when, and what was on disk right after it."""

    number: int
    delay_s: float
    finished_before: int
    finished_after: int
    in_progress: list[str] = field(default_factory=list)  # bag folders without metadata.yaml


@dataclass
class Outcome:
    """The whole run, checked."""

    rounds: list[Round]
    finished: int  # bags with metadata.yaml
    readable: int
    identical: int  # equal to ebn record's demonstration of the same situation and seed
    unreadable: list[str]  # finished bags that do not read (must be none but joined-late ones)
    learned: int
    skipped: dict[str, str]  # learner: path -> reason
    lost: list[str]  # bag folders of demonstrations in progress at a kill
    problems: list[str]

    @property
    def held(self) -> bool:
        """Every promise kept."""
        return not self.problems


_INDEX = re.compile(r"-(\d{4})-t(\d+)(?:-\d+)?$")


def _finished(folder: Path) -> set[Path]:
    return {path.parent for path in folder.glob("*/metadata.yaml")}


def _all_bags(folder: Path) -> set[Path]:
    return {path for path in folder.iterdir() if path.is_dir()} if folder.is_dir() else set()


def run_kills(
    kills: int,
    seed: int,
    out: Path,
    *,
    min_delay: float = 0.3,
    max_delay: float = 1.2,
    log: TextIO | None = None,
    install: Path | None = None,
) -> Outcome:
    """Run ``kills`` rounds of record-and-SIGKILL into ``out`` and check the bags (see the module doc).

    The nodes run in the caller's ROS domain (``ROS_DOMAIN_ID``), from ``install`` (default: this
    checkout's ``ros2_ws/install``).
    """
    from ebn_core.cli import main as ebn
    from ebn_core.io.bags import BagError
    from ebn_core.skills.bag_source import read_demonstration_bag
    from ebn_core.worlds.demonstration import Demonstration
    from ebn_core.worlds.episode import record_demonstrations

    def say(text: str) -> None:
        if log is not None:
            print(text, file=log, flush=True)

    rng = random.Random(seed)
    folder = out / "go_to_ball"
    rounds: list[Round] = []
    problems: list[str] = []
    teacher_seed = seed
    with (
        tempfile.TemporaryDirectory(prefix="kill-recorder-") as logs,
        NodeProcesses(install or default_install(), Path(logs)) as nodes,
    ):
        nodes.start("ebn_teach_node", "teacher", "teacher", {"seed": teacher_seed})
        nodes.start(
            "ebn_sim_node",
            "sim",
            "sim",
            {"experiment": "exp1", "split": "train", "markers": False, "resend_period": 0.2},
        )
        for number in range(1, kills + 1):
            before = len(_finished(folder))
            teach = nodes.start(
                "ebn_teach_node",
                "teach",
                f"teach-{number}",
                {"bag_dir": str(out), "teacher_seed": teacher_seed},
            )
            # the delay counts from the node's first recorded message (its start-up is not recording)
            started = time.monotonic()
            while "recorded" not in teach.output():
                if time.monotonic() - started > 30:
                    problems.append(f"round {number}: the teach node did not start recording")
                    break
                time.sleep(0.02)
            delay = rng.uniform(min_delay, max_delay)
            time.sleep(delay)
            teach.send(signal.SIGKILL)
            teach.wait(timeout=5)
            after = _finished(folder)
            in_progress = sorted(p.name for p in _all_bags(folder) - after)
            done = Round(number, delay, before, len(after), in_progress)
            rounds.append(done)
            say(
                f"round {number:2d}: killed after {delay:4.2f} s, {len(after) - before:3d} bags finished "
                f"this round, in progress: {', '.join(in_progress[-1:]) or 'none'}"
            )
    finished = sorted(_finished(folder))
    every = sorted(_all_bags(folder))
    lost = sorted(str(p) for p in every if p not in finished)
    readable = identical = 0
    unreadable: list[str] = []
    references: dict[int, Demonstration] = {}
    for bag in finished:
        try:
            demonstration = read_demonstration_bag(bag)
        except BagError as error:
            unreadable.append(f"{bag.name}: {error}")
            continue
        readable += 1
        match = _INDEX.search(bag.name)
        if match is None:
            problems.append(f"{bag.name}: not named after its situation and seed")
            continue
        index = int(match.group(1))
        if index not in references:
            (references[index],) = record_demonstrations("exp1", index + 1, teacher_seed, start=index)
        if demonstration.same_as(references[index]):
            identical += 1
        else:
            problems.append(f"{bag.name}: differs from ebn record's demonstration of the same seed")
    if unreadable:
        problems += [f"finished bag unreadable: {entry}" for entry in unreadable]
    if len(lost) > kills:
        problems.append(f"{len(lost)} bags lost in {kills} kills (at most one per kill)")
    with tempfile.TemporaryDirectory() as scratch:
        text = io.StringIO()
        with redirect_stdout(text), redirect_stderr(text):
            status = ebn(
                [
                    "learn",
                    str(folder),
                    "--goals",
                    "go_to_ball",
                    "--discretization",
                    "expert",
                    "-o",
                    f"{scratch}/net.yaml",
                    "--json",
                ]
            )
    try:
        report = json.loads(text.getvalue())
    except json.JSONDecodeError:
        report = {"demonstrations": 0, "skipped": []}
        problems.append(f"ebn learn failed (status {status}): {text.getvalue().strip()[:300]}")
    skipped = {entry["path"]: entry["reason"] for entry in report["skipped"]}
    if report["demonstrations"] != readable:
        problems.append(f"ebn learn used {report['demonstrations']} of {readable} readable bags")
    expected_skips = set(lost) | {str(folder / entry.split(": ")[0]) for entry in unreadable}
    if set(skipped) != expected_skips:
        problems.append(f"ebn learn skipped {sorted(skipped)}, expected {sorted(expected_skips)}")
    if status != (3 if skipped else 0):
        problems.append(f"ebn learn exit status {status}, expected {3 if skipped else 0}")
    return Outcome(
        rounds,
        len(finished),
        readable,
        identical,
        unreadable,
        report["demonstrations"],
        skipped,
        lost,
        problems,
    )


def print_table(outcome: Outcome, out: TextIO) -> None:
    """The result table (markdown, for docs/reliability.md)."""
    print("| round | killed after (s) | bags finished in the round | bag in progress at the kill |", file=out)
    print("|---:|---:|---:|---|", file=out)
    for row in outcome.rounds:
        progress = ", ".join(row.in_progress[-1:]) if row.in_progress else "none"
        print(
            f"| {row.number} | {row.delay_s:.2f} | {row.finished_after - row.finished_before} | {progress} |",
            file=out,
        )
    print(file=out)
    print(
        f"kills: {len(outcome.rounds)}; finished bags: {outcome.finished}; readable: {outcome.readable}; "
        f"identical to `ebn record`: {outcome.identical}; lost (in progress at a kill): "
        f"{len(outcome.lost)}; learned from: {outcome.learned}; "
        f"skipped by the learner: {len(outcome.skipped)}",
        file=out,
    )
    reasons = sorted({reason.split(": ", 1)[-1] for reason in outcome.skipped.values()})
    for reason in reasons:
        print(f"  learner's reason: {reason}", file=out)
    for problem in outcome.problems:
        print(f"PROBLEM: {problem}", file=out)
    print("held" if outcome.held else "FAILED", file=out)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: run the kills and print the table."""
    parser = argparse.ArgumentParser(
        prog="scripts/kill_recorder", description=(__doc__ or "").splitlines()[0]
    )
    parser.add_argument("--kills", type=int, default=20, help="rounds of record-and-SIGKILL (default 20)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the delays and the teacher (default 1)")
    parser.add_argument("--out", type=Path, default=None, help="bag folder (default: a fresh temporary one)")
    parser.add_argument("--min-delay", type=float, default=0.3, help="shortest delay before a kill (s)")
    parser.add_argument("--max-delay", type=float, default=1.2, help="longest delay before a kill (s)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (default: 100 + pid %% 100)")
    args = parser.parse_args(argv)
    os.environ["ROS_DOMAIN_ID"] = str(args.domain if args.domain is not None else 100 + os.getpid() % 100)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    install = default_install()
    if not (install / "setup.bash").exists():
        print(f"kill_recorder: {install} is missing; run scripts/setup first", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="kill-recorder-bags-") as scratch:
        out = args.out if args.out is not None else Path(scratch)
        try:
            outcome = run_kills(
                args.kills,
                args.seed,
                out,
                min_delay=args.min_delay,
                max_delay=args.max_delay,
                log=sys.stdout,
                install=install,
            )
        except ProcessError as error:
            print(f"kill_recorder: {error}", file=sys.stderr)
            return 2
        print_table(outcome, sys.stdout)
    return 0 if outcome.held else 1


if __name__ == "__main__":
    sys.exit(main())
