"""``ebn bench learn``: the time of each learning stage over demonstration counts (issue 4).

- experiment 1's training demonstrations (the scripted teacher), 30, 90 and 360 of them
  (target: 360 demonstrations -> network in <= 1 s);
- a synthetic set of about 1 000 000 steps: the same teacher on fresh training situations
  (other scenario seeds), until the steps add up (target: <= 60 s and peak memory <= 2 GiB).

Each count's timing is the best of ``--repeat`` runs. The large set is learned in a child
process, so its peak resident memory (``ru_maxrss``) is its own, not the parent's; the peak
includes holding the demonstrations themselves.

The "from bags" row (:mod:`ebn_core.benchmarks.bag_reading`) reads and learns N bags (360 freshly
recorded ones, or ``--bags FOLDER``) against mcap's reader iterating every message of the same
files in the same process, and reports the ratios; beside it, the import time of the heavy
modules and of ``ebn learn`` itself.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import resource
import tempfile
import time
from pathlib import Path
from typing import Any, Final

COUNTS: Final = (30, 90, 360)
SYNTHETIC_STEPS: Final = 1_000_000
TARGET_360_S: Final = 1.0
TARGET_SYNTHETIC_S: Final = 60.0
TARGET_MEMORY_GIB: Final = 2.0
_FIRST_SYNTHETIC_SCENARIO_SEED: Final = 50_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn bench learn``."""
    parser.add_argument(
        "--counts", default=",".join(map(str, COUNTS)), help="demonstration counts (default 30,90,360)"
    )
    parser.add_argument(
        "--synthetic-steps",
        type=int,
        default=SYNTHETIC_STEPS,
        help=f"steps of the large synthetic set (default {SYNTHETIC_STEPS}; 0 skips it)",
    )
    parser.add_argument(
        "--method", choices=("tree", "trivial"), default="tree", help="module method (default tree)"
    )
    parser.add_argument("--discretization", default="mdlp", help="mdlp (default), expert or a file")
    parser.add_argument("--repeat", type=int, default=3, help="runs per count; the best counts (default 3)")
    parser.add_argument("--seed", type=int, default=1, help="the teacher's base seed (default 1)")
    parser.add_argument(
        "--bags", type=Path, default=None, help="folder of bags for the from-bags row (default: record them)"
    )
    parser.add_argument(
        "--bag-count", type=int, default=360, help="bags to record for the from-bags row (360; 0 skips it)"
    )
    parser.add_argument(
        "--rounds", type=int, default=5, help="alternating rounds of the from-bags row (default 5)"
    )
    parser.add_argument("--skip-imports", action="store_true", help="do not measure import times")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")


def _learn_once(demonstrations: list[Any], method: str, discretization: str) -> tuple[dict[str, float], int]:
    from ebn_core.learning.learner import Learner

    # reaction "auto", as ebn learn learns: its estimate is a stage of every learn (its time "reaction")
    result = Learner("go_to_ball", method=method, discretization=discretization, reaction="auto").fit(
        demonstrations
    )
    return dict(result.times), len(result.network.modules)


def measure_counts(
    counts: list[int], *, method: str = "tree", discretization: str = "mdlp", repeat: int = 3, seed: int = 1
) -> list[dict[str, Any]]:
    """Per count: steps, modules, and the best time of each stage and in total."""
    from ebn_core.worlds.episode import record_demonstrations

    rows: list[dict[str, Any]] = []
    if not counts:
        return rows
    _learn_once(record_demonstrations("exp1", 10, seed=seed), method, discretization)  # imports, caches
    for count in counts:
        demonstrations = record_demonstrations("exp1", count, seed=seed)
        best: dict[str, float] | None = None
        modules = 0
        for _ in range(max(1, repeat)):
            times, modules = _learn_once(demonstrations, method, discretization)
            if best is None or sum(times.values()) < sum(best.values()):
                best = times
        assert best is not None
        rows.append(
            {
                "demonstrations": count,
                "steps": sum(d.steps for d in demonstrations),
                "modules": modules,
                "stages_s": {stage: round(seconds, 4) for stage, seconds in best.items()},
                "total_s": round(sum(best.values()), 4),
            }
        )
    return rows


def _synthetic_child(steps: int, method: str, discretization: str, seed: int, queue: Any) -> None:
    from ebn_core.worlds.episode import record_demonstrations

    started = time.perf_counter()
    demonstrations: list[Any] = []
    total = 0
    scenario_seed = _FIRST_SYNTHETIC_SCENARIO_SEED
    while total < steps:
        batch = record_demonstrations("exp1", 360, seed=seed, scenario_seed=scenario_seed)
        for demonstration in batch:
            if total >= steps:
                break
            demonstrations.append(demonstration)
            total += demonstration.steps
        scenario_seed += 1
    generated = time.perf_counter() - started
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    times, modules = _learn_once(demonstrations, method, discretization)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    queue.put(
        {
            "demonstrations": len(demonstrations),
            "steps": total,
            "modules": modules,
            "generate_s": round(generated, 2),
            "stages_s": {stage: round(seconds, 3) for stage, seconds in times.items()},
            "total_s": round(sum(times.values()), 3),
            "peak_rss_gib": round(peak / 2**20, 3),  # ru_maxrss is in KiB on Linux
            "rss_before_learning_gib": round(before / 2**20, 3),
        }
    )


def measure_synthetic(
    steps: int = SYNTHETIC_STEPS, *, method: str = "tree", discretization: str = "mdlp", seed: int = 1
) -> dict[str, Any]:
    """Learn from about ``steps`` steps in a child process; its stage times and peak memory."""
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_synthetic_child, args=(steps, method, discretization, seed, queue))
    child.start()
    result: dict[str, Any] = queue.get()
    child.join()
    return result


def run(args: argparse.Namespace) -> int:
    """Run the learning benchmark and print a table (or JSON)."""
    counts = [int(part) for part in str(args.counts).split(",") if part.strip()]
    rows = measure_counts(
        counts, method=args.method, discretization=args.discretization, repeat=args.repeat, seed=args.seed
    )
    synthetic = (
        measure_synthetic(
            args.synthetic_steps, method=args.method, discretization=args.discretization, seed=args.seed
        )
        if args.synthetic_steps > 0
        else None
    )
    from ebn_core.benchmarks.bag_reading import measure_from_bags, measure_imports, record_bags

    from_bags = imports = None
    with tempfile.TemporaryDirectory(prefix="ebn-bench-bags-") as scratch:
        folder = args.bags
        if folder is None and args.bag_count > 0:
            folder = record_bags(Path(scratch) / "bags", args.bag_count, seed=args.seed)
        if folder is not None:
            from_bags = measure_from_bags(
                folder, rounds=args.rounds, method=args.method, discretization=args.discretization
            )
        if not args.skip_imports:
            imports = measure_imports(folder)
    results: dict[str, Any] = {
        "method": args.method,
        "discretization": args.discretization,
        "counts": rows,
        "synthetic": synthetic,
        "from_bags": from_bags,
        "imports": imports,
        "targets": {
            "360_demonstrations_s": TARGET_360_S,
            "synthetic_1e6_steps_s": TARGET_SYNTHETIC_S,
            "synthetic_peak_rss_gib": TARGET_MEMORY_GIB,
        },
    }
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    stages = list(rows[0]["stages_s"]) if rows else []
    header = f"{'demos':>8} {'steps':>9} {'modules':>7} " + " ".join(f"{stage:>10}" for stage in stages)
    print(f"ebn bench learn ({args.method}, {args.discretization}); seconds, best of {args.repeat}")
    print(header + f" {'total':>8}")
    for row in rows:
        cells = " ".join(f"{row['stages_s'][stage]:>10.4f}" for stage in stages)
        print(
            f"{row['demonstrations']:>8} {row['steps']:>9} {row['modules']:>7} {cells} {row['total_s']:>8.4f}"
        )
    for row in rows:
        if row["demonstrations"] == 360:
            verdict = "meets" if row["total_s"] <= TARGET_360_S else "MISSES"
            print(
                f"360 demonstrations -> network in {row['total_s']:.3f} s "
                f"({verdict} the target of {TARGET_360_S} s)"
            )
    if from_bags is not None:
        _print_from_bags(from_bags)
    if imports is not None:
        _print_imports(imports)
    if synthetic is not None:
        cells = " ".join(f"{stage} {seconds:.2f}" for stage, seconds in synthetic["stages_s"].items())
        time_verdict = "meets" if synthetic["total_s"] <= TARGET_SYNTHETIC_S else "MISSES"
        memory_verdict = "meets" if synthetic["peak_rss_gib"] <= TARGET_MEMORY_GIB else "MISSES"
        print(
            f"synthetic: {synthetic['steps']} steps in {synthetic['demonstrations']} demonstrations "
            f"(generated in {synthetic['generate_s']:.1f} s)"
        )
        print(f"  stages (s): {cells}")
        print(
            f"  learned in {synthetic['total_s']:.2f} s "
            f"({time_verdict} the target of {TARGET_SYNTHETIC_S:g} s), "
            f"peak RSS {synthetic['peak_rss_gib']:.2f} GiB "
            f"({memory_verdict} the target of {TARGET_MEMORY_GIB:g} GiB; "
            f"{synthetic['rss_before_learning_gib']:.2f} GiB before learning)"
        )
    return 0


def _print_from_bags(row: dict[str, Any]) -> None:
    bare, read, learn = row["bare_read_s"], row["read_s"], row["learn_s"]
    targets = row["targets"]
    print(
        f"from bags: {row['bags']} bags, {row['messages']} messages, {row['demonstrations']} demonstrations; "
        f"seconds, min / median of {row['rounds']} alternating rounds"
    )
    print(f"  bare mcap read (baseline)  {bare['min']:8.3f} / {bare['median']:.3f}")
    for name, times, key in (("read stage", read, "read"), ("all stages (ebn learn)", learn, "learn")):
        ratio, median, target = row[f"{key}_ratio"], row[f"{key}_ratio_median"], targets[f"{key}_ratio"]
        verdict = "meets" if ratio <= target else "MISSES"
        print(
            f"  {name:<26} {times['min']:8.3f} / {times['median']:.3f}  = {ratio:.2f}x bare "
            f"(median of rounds {median:.2f}x; {verdict} the target of {target:g}x)"
        )
    skill, versus = row["skill_read_s"], row["skill_vs_read"]
    verdict = "meets" if versus <= targets["skill_vs_read"] else "MISSES"
    print(
        f"  {'read stage with --skill':<26} {skill['min']:8.3f} / {skill['median']:.3f}  = "
        f"{row['skill_read_ratio']:.2f}x bare, {versus:.2f}x the read stage (median of rounds "
        f"{row['skill_vs_read_median']:.2f}x; {verdict} the target of {targets['skill_vs_read']:g}x)"
    )
    print(
        f"  memory: the read holds {row['read_holds_kib_per_bag']:.1f} KiB per bag "
        f"({row['rss_before_reading_mib']:.0f} MiB before it); "
        f"peak with the fit {row['peak_rss_mib']:.0f} MiB"
    )


def _print_imports(imports: dict[str, Any]) -> None:
    modules = ", ".join(f"{name} {seconds:.2f}" for name, seconds in imports["modules_s"].items())
    print(f"imports (s, each alone in a fresh interpreter): {modules}")
    learn = imports.get("ebn_learn")
    if learn is not None:
        print(
            f"  ebn learn: process {learn['process_s']:.2f} s, its stages {learn['stages_s']} s, "
            f"its imports {learn['imports_s']:.2f} s ({', '.join(learn['heavy_modules'])})"
        )
