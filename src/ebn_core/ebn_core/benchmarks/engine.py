"""``ebn bench engine``: the compiled engine against the plain reference, side by side.

For each size a synthetic network (:mod:`ebn_core.benchmarks.synthetic`: about 3 precondition
literals over 30 propositions, about 2 effects per module, 2 goals, one resource) is run by both
engines on the same seeded truth vectors. Reported per size: links, microseconds per spreading
step (:meth:`Engine.step`: one step and one resource pass, including the per-tick set-up) and per
control tick, the ratio reference / engine, and memory (the engine's arrays; the reference's
resident-memory growth while it is built). The reference is measured with fewer repetitions where
it is slow (a time budget per measurement), and skipped above a link count.

Then the same for networks of the trivial method's shape (:func:`~ebn_core.benchmarks.synthetic.
trivial_network`: one module per state and action, 5 percepts of 6 intervals, 4 goals; millions
of links at a few thousand modules), where the engine spreads through the literals: beside the
reference (its step alone: one of its ticks takes up to ten steps of seconds each) the engine's
own per-link passes (``Engine(spreading="links")``) on the same network, as a second ratio.

Calls are timed in batches of about 2 ms (a call of 20 us is too short to time alone), and each
time is given as the minimum and the median over the batches. The minimum is the least disturbed
batch: on this shared machine two back-to-back runs agree on it within a few per cent given enough
batches (1,000 within 8 s; see DEFAULT_BATCHES), where the medians of single calls once differed
by half (44.8 and 29.3 us at 200 modules). The targets are checked on the minimum.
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

from ebn_core.benchmarks.synthetic import random_network, random_truth, trivial_network
from ebn_core.ebn.engine import LINKS, LITERALS, Engine
from ebn_core.ebn.reference_engine import ReferenceEngine

DEFAULT_SIZES: Final = (10, 100, 200, 1000, 10000)
DEFAULT_TRIVIAL_SIZES: Final = (1000, 3000)
TRIVIAL_REFERENCE_MAX_LINKS: Final = 1_000_000  # the reference's step at 1000 modules: ~2.5 s
TARGET_STEP_US_AT_200: Final = 30.0
TARGET_TICK_US_AT_200: Final = 100.0
TARGET_RATIO_AT_1000: Final = 30.0
CLOCKS: Final[dict[str, Callable[[], float]]] = {"cpu": time.thread_time, "wall": time.perf_counter}
BATCH_S: Final = 0.002  # calls are timed in batches of about 2 ms
# 1,000 batches within 8 s: two back-to-back runs at a load of 15 on the 2 cores agreed within 2 %
# (step) and 6 % (tick) on the minimum at 200 modules, where 200 batches within 2 s (stopped early
# by the budget at 114) differed by 60 % on the tick (32.7 and 53.0 us).
DEFAULT_BATCHES: Final = 1000
DEFAULT_BUDGET_S: Final = 8.0
REFERENCE_BUDGET_S: Final = 2.0  # the reference is 5-600x slower: its ratio needs less precision


@dataclass
class EngineMeasurement:
    """One row of the table (times in microseconds, memory in bytes; None when not measured).

    ``*_us`` are minima over batches of calls (the targets are stated on them), ``*_median_us``
    the medians beside them; ``ratio`` is reference / engine on the minima.
    """

    modules: int
    links: int
    engine_step_us: float
    engine_step_median_us: float
    engine_tick_us: float
    engine_tick_median_us: float
    engine_batches: int
    steps_per_tick: float
    engine_ns_per_link_step: float
    engine_build_ms: float
    engine_bytes: int
    reference_step_us: float | None
    reference_step_median_us: float | None
    reference_tick_us: float | None
    reference_tick_median_us: float | None
    reference_build_ms: float | None
    reference_bytes: int | None
    reference_repetitions: int
    ratio: float | None
    tick_ratio: float | None
    shape: str = "random"
    spreading: str = LINKS
    links_step_us: float | None = None
    links_ratio: float | None = None


def _resident_bytes() -> int:
    """Current resident set size of this process (Linux /proc; 0 where unavailable)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as statm:
            pages = int(statm.read().split()[1])
    except (OSError, ValueError, IndexError):
        return 0
    import resource

    return pages * resource.getpagesize()


@dataclass(frozen=True)
class Timing:
    """Microseconds per call: the minimum and the median over batches of calls."""

    minimum_us: float
    median_us: float
    calls: int
    batches: int


def _timed_us(
    call: Callable[[npt.NDArray[np.float64]], object],
    truths: npt.NDArray[np.float64],
    *,
    batches: int,
    budget_s: float,
    minimum_batches: int = 1,
    batch_s: float = BATCH_S,
    clock: Callable[[], float] = time.thread_time,
) -> Timing:
    """Time ``call(truth)`` over cycling truth vectors, in batches of about ``batch_s`` each.

    A single call of a few microseconds is too short to time alone (the clock's own cost and
    resolution are a good part of it, and one interruption decides a sample), so calls are timed
    in batches; the minimum over batches is the least disturbed (stable from run to run on a
    shared machine), the median shows the typical load. Stops after ``batches`` batches, or when
    ``budget_s`` (wall) is spent and ``minimum_batches`` are done.
    """
    start = clock()
    call(truths[0])
    once = max(clock() - start, 1e-7)
    size = max(1, min(len(truths), round(batch_s / once)))
    per_call: list[float] = []
    index = 0
    spent_from = time.perf_counter()
    while len(per_call) < batches:
        start = clock()
        for _ in range(size):
            call(truths[index % len(truths)])
            index += 1
        per_call.append((clock() - start) / size)
        if len(per_call) >= minimum_batches and time.perf_counter() - spent_from > budget_s:
            break
    return Timing(min(per_call) * 1e6, statistics.median(per_call) * 1e6, index, len(per_call))


def measure(
    modules: int,
    *,
    seed: int = 0,
    propositions: int = 30,
    repetitions: int = DEFAULT_BATCHES,
    budget_s: float = DEFAULT_BUDGET_S,
    reference_max_links: int = 25_000_000,
    clock: str = "cpu",
    shape: str = "random",
) -> EngineMeasurement:
    """Measure engine and reference on one synthetic network of ``modules`` modules.

    ``shape``: ``random`` (:func:`random_network` over ``propositions`` propositions) or
    ``trivial`` (:func:`trivial_network`; the reference's tick is not timed, and where the engine
    spreads through the literals its per-link passes are timed beside it).

    ``repetitions``: batches of calls per measurement (the reference: a quarter), each batch
    about 2 ms of calls, within ``budget_s`` per measurement. ``clock``: "cpu" times by this
    thread's CPU time (what it costs on one core, even while other processes share the
    machine), "wall" by the wall clock.
    """
    timer = CLOCKS[clock]
    if shape == "trivial":
        network = trivial_network(modules, seed=seed)
    else:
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

    def timed(call: Callable[[npt.NDArray[np.float64]], object]) -> Timing:
        return _timed_us(
            call, truths, batches=repetitions, budget_s=budget_s, minimum_batches=20, clock=timer
        )

    step = timed(engine.step)
    engine.reset()
    steps: list[int] = []

    def engine_tick(truth: npt.NDArray[np.float64]) -> None:
        steps.append(engine.tick(truth).steps)

    tick = timed(engine_tick)
    engine_bytes = engine.nbytes
    if engine.spreading == LINKS:  # the links it reads (through the literals it reads none)
        engine_bytes += sum(
            array.nbytes for kind in vars(engine.links).values() for array in vars(kind).values()
        )
    links_step: Timing | None = None
    if engine.spreading == LITERALS:
        per_link = Engine(network, spreading=LINKS)
        per_link.tick(truths[0])
        per_link.reset()
        for truth in truths[:20]:
            per_link.tick(truth)
        links_step = timed(per_link.step)
        del per_link

    reference_step: Timing | None = None
    reference_tick: Timing | None = None
    reference_build_ms: float | None = None
    reference_bytes: int | None = None
    if links <= reference_max_links:
        gc.collect()
        before = _resident_bytes()
        start = time.perf_counter()
        reference = ReferenceEngine(network)
        reference_build_ms = (time.perf_counter() - start) * 1e3
        reference_bytes = max(0, _resident_bytes() - before)
        for truth in truths[:2]:
            reference.tick(truth)  # the same warm-up as the engine's, shortened
        batches = max(1, repetitions // 4)
        reference_budget = min(budget_s, REFERENCE_BUDGET_S)
        reference_step = _timed_us(
            reference.step, truths, batches=batches, budget_s=reference_budget, clock=timer
        )
        reference.reset()
        if shape != "trivial":
            reference_tick = _timed_us(
                reference.tick, truths, batches=batches, budget_s=reference_budget, clock=timer
            )
        del reference
        gc.collect()
    return EngineMeasurement(
        modules=modules,
        links=links,
        engine_step_us=step.minimum_us,
        engine_step_median_us=step.median_us,
        engine_tick_us=tick.minimum_us,
        engine_tick_median_us=tick.median_us,
        engine_batches=step.batches,
        steps_per_tick=float(np.mean(steps)) if steps else 0.0,
        engine_ns_per_link_step=step.minimum_us * 1e3 / links if links else 0.0,
        engine_build_ms=engine_build_ms,
        engine_bytes=int(engine_bytes),
        reference_step_us=reference_step.minimum_us if reference_step else None,
        reference_step_median_us=reference_step.median_us if reference_step else None,
        reference_tick_us=reference_tick.minimum_us if reference_tick else None,
        reference_tick_median_us=reference_tick.median_us if reference_tick else None,
        reference_build_ms=reference_build_ms,
        reference_bytes=reference_bytes,
        reference_repetitions=reference_step.calls if reference_step else 0,
        ratio=reference_step.minimum_us / step.minimum_us if reference_step else None,
        tick_ratio=reference_tick.minimum_us / tick.minimum_us if reference_tick else None,
        shape=shape,
        spreading=engine.spreading,
        links_step_us=links_step.minimum_us if links_step else None,
        links_ratio=links_step.minimum_us / step.minimum_us if links_step else None,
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
        f"{'modules':>8} {'links':>11} {'step us min/med':>17} {'tick us min/med':>17} "
        f"{'steps/tick':>10} {'ns/link':>8} {'ref step us':>12} {'ref tick us':>12} {'ratio':>7} "
        f"{'engine MiB':>10} {'ref MiB':>8}"
    )
    lines = [header, "-" * len(header)]
    trivial = [row for row in rows if row.shape == "trivial"]
    rows = [row for row in rows if row.shape != "trivial"]
    for row in rows:
        step = f"{_cell(row.engine_step_us)} / {_cell(row.engine_step_median_us)}"
        tick = f"{_cell(row.engine_tick_us)} / {_cell(row.engine_tick_median_us)}"
        lines.append(
            f"{row.modules:>8,} {row.links:>11,} {step:>17} {tick:>17} "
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
        "random truth vector;\nmin / med: minimum and median over batches of about 2 ms of calls (targets on "
        "the minimum); ratio: reference step / engine step (minima); ref MiB: resident growth while built"
    )
    if trivial:
        lines += ["", *_trivial_table(trivial)]
    return "\n".join(lines)


def _trivial_table(rows: Sequence[EngineMeasurement]) -> list[str]:
    header = (
        f"{'trivial':>8} {'links':>11} {'spreading':>9} {'step us min/med':>17} {'tick us min/med':>17} "
        f"{'links step us':>13} {'links/lit':>9} {'ref step us':>12} {'ratio':>7} {'engine MiB':>10}"
    )
    lines = [header, "-" * len(header)]
    for row in rows:
        step = f"{_cell(row.engine_step_us)} / {_cell(row.engine_step_median_us)}"
        tick = f"{_cell(row.engine_tick_us)} / {_cell(row.engine_tick_median_us)}"
        lines.append(
            f"{row.modules:>8,} {row.links:>11,} {row.spreading:>9} {step:>17} {tick:>17} "
            f"{_cell(row.links_step_us, 0):>13} {_cell(row.links_ratio):>9} "
            f"{_cell(row.reference_step_us, 0):>12} {_cell(row.ratio):>7} {_mib(row.engine_bytes):>10}"
        )
    lines.append(
        "trivial: modules of a network of the trivial method's shape (synthetic.trivial_network); links "
        "step: the engine's\nper-link passes (spreading='links') on the same network; links/lit: their step "
        "/ the engine's (minima); ratio: reference step / engine step"
    )
    return lines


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
        "--trivial",
        default=",".join(str(size) for size in DEFAULT_TRIVIAL_SIZES),
        help="comma-separated module counts of trivial-shaped networks (default %(default)s; '' for none)",
    )
    parser.add_argument(
        "--trivial-reference-max-links",
        type=int,
        default=TRIVIAL_REFERENCE_MAX_LINKS,
        help="skip the reference on trivial-shaped networks above this many links (default %(default)s)",
    )
    parser.add_argument(
        "--json", action="store_true", help="print the rows as a JSON list instead of a table"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the synthetic networks (default 0)")
    parser.add_argument(
        "--propositions", type=int, default=30, help="propositions of the synthetic networks (default 30)"
    )
    parser.add_argument(
        "--repetitions",
        type=int,
        default=DEFAULT_BATCHES,
        help="batches of calls (about 2 ms each) per measurement, the reference a quarter (%(default)s)",
    )
    parser.add_argument(
        "--budget",
        type=float,
        default=DEFAULT_BUDGET_S,
        help="seconds at most per engine measurement before stopping early (%(default)s; the reference's "
        f"at most {REFERENCE_BUDGET_S:g})",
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
        trivial_sizes = [int(size) for size in args.trivial.split(",") if size.strip()]
    except ValueError:
        print(
            f"ebn bench engine: --sizes and --trivial must be integers separated by commas, not "
            f"{args.sizes!r} / {args.trivial!r}"
        )
        return 2
    if not sizes or any(size < 1 for size in sizes + trivial_sizes):
        print("ebn bench engine: --sizes needs at least one positive module count (--trivial positive ones)")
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
    for size in trivial_sizes:
        rows.append(
            measure(
                size,
                seed=args.seed,
                repetitions=max(1, args.repetitions),
                budget_s=args.budget,
                reference_max_links=args.trivial_reference_max_links,
                clock=args.clock,
                shape="trivial",
            )
        )
    if args.json:
        payload: list[dict[str, Any]] = [asdict(row) for row in rows]
        print(json.dumps(payload, indent=2))
    else:
        print(table(rows))
        print(f"({args.clock} clock; {time.perf_counter() - start:.1f} s in all)")
    return 0
