"""``ebn bench engine``: the compiled engine against the plain reference, side by side.

For each size a synthetic network (:mod:`ebn_core.benchmarks.synthetic`: about 3 precondition
literals over 30 propositions, about 2 effects per module, 2 goals, one resource) is run by both
engines on the same seeded truth vectors. Reported per size: links, median microseconds per
spreading step (:meth:`Engine.step`: one step and one resource pass, including the per-tick
set-up) and per control tick, the ratio reference / engine, and memory (the engine's arrays; the
reference's resident-memory growth while it is built). The reference is measured with fewer
repetitions where it is slow (a time budget per measurement), and skipped above a link count.
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.benchmarks.synthetic import random_network, random_truth
from ebn_core.ebn.engine import Engine
from ebn_core.ebn.reference_engine import ReferenceEngine

DEFAULT_SIZES: Final = (10, 100, 200, 1000, 10000)
TARGET_STEP_US_AT_200: Final = 30.0
TARGET_TICK_US_AT_200: Final = 100.0
TARGET_RATIO_AT_1000: Final = 30.0
CLOCKS: Final[dict[str, Callable[[], float]]] = {"cpu": time.thread_time, "wall": time.perf_counter}


@dataclass
class EngineMeasurement:
    """One row of the table (times in microseconds, memory in bytes; None when not measured)."""

    modules: int
    links: int
    engine_step_us: float
    engine_tick_us: float
    steps_per_tick: float
    engine_ns_per_link_step: float
    engine_build_ms: float
    engine_bytes: int
    reference_step_us: float | None
    reference_tick_us: float | None
    reference_build_ms: float | None
    reference_bytes: int | None
    reference_repetitions: int
    ratio: float | None
    tick_ratio: float | None


def _resident_bytes() -> int:
    """Current resident set size of this process (Linux /proc; 0 where unavailable)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as statm:
            pages = int(statm.read().split()[1])
    except (OSError, ValueError, IndexError):
        return 0
    import resource

    return pages * resource.getpagesize()


def _median_us(
    call: Callable[[npt.NDArray[np.float64]], object],
    truths: npt.NDArray[np.float64],
    *,
    repetitions: int,
    budget_s: float,
    minimum: int = 1,
    clock: Callable[[], float] = time.thread_time,
) -> tuple[float, int]:
    """Median time of ``call(truth)`` over cycling truth vectors, within a (wall) time budget."""
    times: list[float] = []
    spent_from = time.perf_counter()
    for index in range(repetitions):
        truth = truths[index % len(truths)]
        start = clock()
        call(truth)
        times.append(clock() - start)
        if len(times) >= minimum and time.perf_counter() - spent_from > budget_s:
            break
    return statistics.median(times) * 1e6, len(times)


def measure(
    modules: int,
    *,
    seed: int = 0,
    propositions: int = 30,
    repetitions: int = 2000,
    budget_s: float = 2.0,
    reference_max_links: int = 25_000_000,
    clock: str = "cpu",
) -> EngineMeasurement:
    """Measure engine and reference on one synthetic network of ``modules`` modules.

    ``clock``: "cpu" times each call by this thread's CPU time (what it costs on one core, even
    while other processes share the machine), "wall" by the wall clock.
    """
    timer = CLOCKS[clock]
    network = random_network(modules, seed=seed, propositions=propositions)
    truths = random_truth(network, 256, seed=seed + 1)

    start = time.perf_counter()
    engine = Engine(network)
    engine_build_ms = (time.perf_counter() - start) * 1e3
    links = engine.links.total
    engine.tick(truths[0])  # the compiled kernel is loaded (or compiled) once per process
    engine.reset()
    for truth in truths[:20]:
        engine.tick(truth)  # warm caches and reach running activations, as in a control loop
    step_us, _count = _median_us(
        engine.step, truths, repetitions=repetitions, budget_s=budget_s, minimum=50, clock=timer
    )
    engine.reset()
    steps: list[int] = []

    def engine_tick(truth: npt.NDArray[np.float64]) -> None:
        steps.append(engine.tick(truth).steps)

    tick_us, _count = _median_us(
        engine_tick, truths, repetitions=repetitions, budget_s=budget_s, minimum=50, clock=timer
    )
    engine_bytes = engine.nbytes + sum(
        array.nbytes for kind in vars(engine.links).values() for array in vars(kind).values()
    )

    reference_step_us = reference_tick_us = reference_build_ms = None
    reference_bytes: int | None = None
    reference_repetitions = 0
    if links <= reference_max_links:
        gc.collect()
        before = _resident_bytes()
        start = time.perf_counter()
        reference = ReferenceEngine(network)
        reference_build_ms = (time.perf_counter() - start) * 1e3
        reference_bytes = max(0, _resident_bytes() - before)
        for truth in truths[:2]:
            reference.tick(truth)  # the same warm-up as the engine's, shortened
        reference_step_us, reference_repetitions = _median_us(
            reference.step, truths, repetitions=max(1, repetitions // 10), budget_s=budget_s, clock=timer
        )
        reference.reset()
        reference_tick_us, _count = _median_us(
            reference.tick, truths, repetitions=max(1, repetitions // 10), budget_s=budget_s, clock=timer
        )
        del reference
        gc.collect()
    return EngineMeasurement(
        modules=modules,
        links=links,
        engine_step_us=step_us,
        engine_tick_us=tick_us,
        steps_per_tick=float(np.mean(steps)) if steps else 0.0,
        engine_ns_per_link_step=step_us * 1e3 / links if links else 0.0,
        engine_build_ms=engine_build_ms,
        engine_bytes=int(engine_bytes),
        reference_step_us=reference_step_us,
        reference_tick_us=reference_tick_us,
        reference_build_ms=reference_build_ms,
        reference_bytes=reference_bytes,
        reference_repetitions=reference_repetitions,
        ratio=reference_step_us / step_us if reference_step_us is not None and step_us > 0 else None,
        tick_ratio=reference_tick_us / tick_us if reference_tick_us is not None and tick_us > 0 else None,
    )


def _cell(value: float | None, digits: int = 1) -> str:
    if value is None:
        return "-"
    if value >= 1e4:
        return f"{value:,.0f}"
    return f"{value:,.{digits}f}"


def _mib(value: int | None) -> str:
    return "-" if value is None else f"{value / 2**20:.1f}"


def table(rows: Sequence[EngineMeasurement]) -> str:
    """The measurements as a fixed-width text table, with the issue's targets checked below it."""
    header = (
        f"{'modules':>8} {'links':>11} {'step us':>9} {'tick us':>9} {'steps/tick':>10} {'ns/link':>8} "
        f"{'ref step us':>12} {'ref tick us':>12} {'ratio':>7} {'engine MiB':>10} {'ref MiB':>8}"
    )
    lines = [header, "-" * len(header)]
    for row in rows:
        lines.append(
            f"{row.modules:>8,} {row.links:>11,} "
            f"{_cell(row.engine_step_us):>9} {_cell(row.engine_tick_us):>9} "
            f"{row.steps_per_tick:>10.2f} {row.engine_ns_per_link_step:>8.2f} "
            f"{_cell(row.reference_step_us, 0):>12} {_cell(row.reference_tick_us, 0):>12} "
            f"{_cell(row.ratio):>7} {_mib(row.engine_bytes):>10} {_mib(row.reference_bytes):>8}"
        )
    by_size = {row.modules: row for row in rows}
    checks: list[str] = []
    if 200 in by_size:
        row = by_size[200]
        checks.append(_check("step at 200 modules", row.engine_step_us, TARGET_STEP_US_AT_200, "us", True))
        checks.append(_check("tick at 200 modules", row.engine_tick_us, TARGET_TICK_US_AT_200, "us", True))
    if 1000 in by_size and by_size[1000].ratio is not None:
        ratio = by_size[1000].ratio or 0.0
        checks.append(_check("reference/engine at 1000", ratio, TARGET_RATIO_AT_1000, "x", False))
    if checks:
        lines += ["", "targets:", *checks]
    lines.append(
        "step: one spreading step + one resource pass (Engine.step); tick: one control tick on a fresh "
        "random truth vector; ratio: reference step / engine step; ref MiB: resident growth while built"
    )
    return "\n".join(lines)


def _check(name: str, value: float, target: float, unit: str, at_most: bool) -> str:
    passed = value <= target if at_most else value >= target
    relation = "<=" if at_most else ">="
    verdict = "ok" if passed else "MISSED"
    return f"  {name:<26} {value:10.1f} {unit}  target {relation} {target:g} {unit}  {verdict}"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn bench engine``."""
    parser.add_argument(
        "--sizes",
        default=",".join(str(size) for size in DEFAULT_SIZES),
        help="comma-separated module counts (default %(default)s)",
    )
    parser.add_argument(
        "--json", action="store_true", help="print the rows as a JSON list instead of a table"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the synthetic networks (default 0)")
    parser.add_argument(
        "--propositions", type=int, default=30, help="propositions of the synthetic networks (default 30)"
    )
    parser.add_argument(
        "--repetitions", type=int, default=2000, help="engine calls per measurement (reference: a tenth)"
    )
    parser.add_argument(
        "--budget", type=float, default=2.0, help="seconds at most per measurement before stopping early"
    )
    parser.add_argument(
        "--clock",
        choices=tuple(CLOCKS),
        default="cpu",
        help="time calls by this thread's CPU time (default; robust to other load) or the wall clock",
    )
    parser.add_argument(
        "--reference-max-links",
        type=int,
        default=25_000_000,
        help="skip the reference above this many links (default %(default)s)",
    )


def run(args: argparse.Namespace) -> int:
    """Measure every size and print the table (or JSON)."""
    try:
        sizes = [int(size) for size in args.sizes.split(",") if size.strip()]
    except ValueError:
        print(f"ebn bench engine: --sizes must be integers separated by commas, not {args.sizes!r}")
        return 2
    if not sizes or any(size < 1 for size in sizes):
        print("ebn bench engine: --sizes needs at least one positive module count")
        return 2
    start = time.perf_counter()
    rows: list[EngineMeasurement] = []
    for size in sizes:
        rows.append(
            measure(
                size,
                seed=args.seed,
                propositions=args.propositions,
                repetitions=max(1, args.repetitions),
                budget_s=args.budget,
                reference_max_links=args.reference_max_links,
                clock=args.clock,
            )
        )
    if args.json:
        payload: list[dict[str, Any]] = [asdict(row) for row in rows]
        print(json.dumps(payload, indent=2))
    else:
        print(table(rows))
        print(f"({args.clock} clock; {time.perf_counter() - start:.1f} s in all)")
    return 0
