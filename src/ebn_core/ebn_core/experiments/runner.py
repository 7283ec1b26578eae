"""Run the experiments' jobs in parallel and write the raw results and their summary.

Each job (see :mod:`ebn_core.experiments.plan`) records or reuses the teacher's demonstrations,
learns its behaviour, and executes it on every test situation of every condition. Jobs run in a
pool of processes, one job per task (a fixed chunking), and every random choice inside a job is
seeded from the job's own fields, so the results are the same for any number of processes. The
rows are sorted before they are written.

Files written to the output folder, one subfolder per experiment: ``results.csv`` (one row per
test episode), ``jobs.csv`` (one row per job: network sizes, learn time, decision time),
``summary.json`` (rates per point with Wilson intervals, mean and range over the training
seeds; run metadata) and ``examples/<failure class>.json`` (one failed episode of each class,
for the report to render).
"""

from __future__ import annotations

import csv
import json
import multiprocessing
import os
import signal
import sys
import time
from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path
from typing import Any, Final, TextIO

import numpy as np

from ebn_core.experiments.failures import FAILURE_CLASSES
from ebn_core.experiments.plan import PERSON_PLAN, Job, Settings, experiment_names, jobs, variant, variants
from ebn_core.experiments.points import ResultPoint
from ebn_core.experiments.suites import suite_of
from ebn_core.experiments.trials import JobResult, quiet_worker, run_task
from ebn_core.worlds.demonstration import Demonstration, demonstration_to_json

RESULTS_FILE: Final = "results.csv"
JOBS_FILE: Final = "jobs.csv"
SUMMARY_FILE: Final = "summary.json"
# Runs whose learner estimates the reaction (issue 21): per job, the per-demonstration estimate
# against the truth (the person teacher's d, 0 for the scripted teacher).
REACTIONS_FILE: Final = "reactions.csv"
REACTION_FIELDS: Final = ("reaction_demonstrations", "reaction_correct", "reaction_folder")
EXAMPLES_FOLDER: Final = "examples"
ROW_FIELDS: Final = (
    "experiment",
    "variant",
    "training_size",
    "training_seed",
    "condition",
    "situation",
    "success",
    "steps",
    "outcome",
    "failure",
)
INFO_FIELDS: Final = (
    "modules",
    "propositions",
    "links",
    "learn_time_s",
    "decision_time_us",
    "decisions",
)
EXAMPLE_PREFERENCE: Final = (
    "combined-tuned",
    "ebn-expert-1",
    "ebn",
    "ebn-1",
    "ebn-expert-2",
    "ebn-2",
    "combined",
    "exp1-network",
)


class Terminated(BaseException):
    """SIGTERM arrived during a run (a BaseException, like KeyboardInterrupt for SIGINT)."""


class InterruptedRunError(RuntimeError):
    """A run stopped by SIGINT or SIGTERM; the jobs that had finished were written.

    Attributes:
        signal_name: ``"SIGINT"`` or ``"SIGTERM"``.
        finished: Jobs finished (and written) before the signal.
        total: Jobs the run had planned.
        summaries: What was written, by experiment (as :func:`write_results` returns it).
    """

    def __init__(self, signal_name: str, finished: int, total: int, summaries: dict[str, dict[str, Any]]):
        self.signal_name = signal_name
        self.finished = finished
        self.total = total
        self.summaries = summaries
        super().__init__(f"{signal_name} after {finished} of {total} jobs")


def bundles(planned: Sequence[Job], settings: Settings) -> list[tuple[Job, ...]]:
    """The tasks of a run: jobs grouped by their suites' bundle keys, the costliest task first.

    The grouping and the order decide only where and when a job runs, never its result.
    """
    grouped: dict[tuple[object, ...], list[Job]] = defaultdict(list)
    for job in sorted(planned):
        grouped[suite_of(job.experiment).bundle_key(job, settings)].append(job)
    tasks = [tuple(jobs_) for jobs_ in grouped.values()]

    def cost(job: Job) -> float:
        return suite_of(job.experiment).cost(job, settings)

    return sorted(tasks, key=lambda bundle: (-sum(cost(job) for job in bundle), bundle))


class Progress:
    """A one-line progress bar on a stream (stderr), redrawn in place."""

    def __init__(self, total: int, *, stream: TextIO | None = None, label: str = "experiment") -> None:
        self.total = total
        self.done = 0
        self.episodes = 0
        self.stream = stream if stream is not None else sys.stderr
        self.label = label
        self.start = time.monotonic()

    def update(self, result: JobResult) -> None:
        """Count one finished job and redraw."""
        self.done += 1
        self.episodes += len(result.rows)
        elapsed = time.monotonic() - self.start
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        left = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        last = f"{result.job.experiment} {result.job.variant} n={result.job.training_size}"
        self.stream.write(
            f"\r[{self.label}] [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} jobs, "
            f"{self.episodes} episodes, {elapsed:5.0f} s, ~{left:4.0f} s left  ({last})\033[K"
        )
        self.stream.flush()

    def note(self, text: str) -> None:
        """Show what the run does before its first job finishes (redrawn in place)."""
        elapsed = time.monotonic() - self.start
        self.stream.write(f"\r[{self.label}] {text}, {elapsed:5.0f} s\033[K")
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        self.stream.write("\n")
        self.stream.flush()


@contextmanager
def _signals_stop_the_run() -> Iterator[None]:
    """While inside: SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated` in this process.

    A worker forked before its initializer ran inherits the handler; there it ignores SIGINT and
    exits on SIGTERM instead of raising (which would print a traceback). Outside the main thread
    signals cannot be handled, so nothing changes there.
    """
    if sys.platform == "win32" or not _in_main_thread():
        yield
        return
    parent = os.getpid()
    stopping: list[int] = []

    def handler(signum: int, _frame: object) -> None:
        if os.getpid() != parent:
            if signum == signal.SIGTERM:
                os._exit(128 + signum)
            return
        if stopping:  # already stopping: a second Ctrl-C must not break the pool's clean-up
            return
        stopping.append(signum)
        raise KeyboardInterrupt if signum == signal.SIGINT else Terminated

    previous = {number: signal.signal(number, handler) for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for number, old in previous.items():
            signal.signal(number, old)


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def run_jobs(
    planned: Sequence[Job],
    settings: Settings,
    *,
    processes: int = 1,
    on_result: Callable[[JobResult], None] | None = None,
    cluster: str | None = None,
    on_phase: Callable[[str], None] | None = None,
) -> list[JobResult]:
    """Run jobs (in a pool when ``processes`` > 1, on the Dask scheduler at ``cluster`` when given)
    and return their results sorted by job."""
    tasks = [(bundle, settings) for bundle in bundles(planned, settings)]
    results: list[JobResult] = []

    def collect(finished: list[JobResult]) -> None:
        for result in finished:
            results.append(result)
            if on_result is not None:
                on_result(result)

    suites = list(dict.fromkeys(suite_of(job.experiment) for job in planned))
    for suite in suites:
        suite.use_settings(settings)  # who teaches, in this process: the workers fork from here
    if not cluster and processes > 1:
        # each world's suite makes what its tasks share once, before the pool forks
        for suite in suites:
            suite.prepare(planned, processes, on_phase)
    if cluster:
        from ebn_core.experiments.cluster import run_on_cluster

        run_on_cluster(tasks, cluster, collect)
    elif processes <= 1:
        for task in tasks:
            collect(run_task(task))
    else:
        context = multiprocessing.get_context("fork")
        with context.Pool(min(processes, len(tasks)), initializer=quiet_worker) as pool:
            for finished in pool.imap_unordered(run_task, tasks, chunksize=1):
                collect(finished)
    return sorted(results, key=lambda result: result.job)


def wilson(successes: int, trials: int) -> tuple[float, float]:
    """The 95 % Wilson score interval (from :mod:`ebn_core.analysis.statistics`)."""
    from ebn_core.analysis.statistics import wilson_interval

    low, high = wilson_interval(successes, trials)
    return float(low), float(high)


def result_points(results: Iterable[JobResult], settings: Settings) -> list[ResultPoint]:
    """One point per (experiment, variant, training size, condition): rates over the seeds."""
    groups: dict[tuple[str, str, int, str], list[JobResult]] = defaultdict(list)
    condition_order: dict[str, int] = {}
    for result in results:
        labels = [row.condition for row in result.rows]
        for label in dict.fromkeys(labels):
            condition_order.setdefault(label, len(condition_order))
            groups[(result.job.experiment, result.job.variant, result.job.training_size, label)].append(
                result
            )
    points = [_point(*key, members) for key, members in groups.items()]
    order_of_experiments = experiment_names()

    def order(point: ResultPoint) -> tuple[int, int, int, int]:
        names = [v.name for v in variants(point.experiment)]
        return (
            order_of_experiments.index(point.experiment),
            names.index(point.variant),
            point.training_size,
            condition_order[point.condition],
        )

    points.sort(key=order)
    return points


def _point(
    experiment: str, variant_name: str, size: int, condition: str, members: list[JobResult]
) -> ResultPoint:
    """The jobs of one point (one per training seed), pooled."""
    per_seed: dict[int, tuple[int, int]] = {}
    steps: list[int] = []
    failures: dict[str, int] = dict.fromkeys(FAILURE_CLASSES, 0)
    for result in members:
        rows = [row for row in result.rows if row.condition == condition]
        per_seed[result.job.training_seed] = (sum(row.success for row in rows), len(rows))
        steps.extend(row.steps for row in rows if row.success)
        for row in rows:
            if row.failure:  # the striker's classes come on top of the paper's
                failures[row.failure] = failures.get(row.failure, 0) + 1
    successes = sum(s for s, _ in per_seed.values())
    trials = sum(n for _, n in per_seed.values())
    rates = [s / n for s, n in per_seed.values() if n]
    low, high = wilson(successes, trials)

    def mean_info(key: str) -> float:
        values = [result.info.get(key, float("nan")) for result in members]
        finite = [value for value in values if np.isfinite(value)]
        return float(np.mean(finite)) if finite else float("nan")

    seeds = sorted(per_seed)
    return ResultPoint(
        experiment=experiment,
        variant=variant_name,
        label=variant(experiment, variant_name).label,
        training_size=size,
        condition=condition,
        seeds=tuple(seeds),
        successes_per_seed=tuple(per_seed[s][0] for s in seeds),
        tests_per_seed=tuple(per_seed[s][1] for s in seeds),
        successes=successes,
        trials=trials,
        rate=successes / trials if trials else float("nan"),
        rate_min=min(rates) if rates else float("nan"),
        rate_max=max(rates) if rates else float("nan"),
        wilson_low=low,
        wilson_high=high,
        mean_steps_success=float(np.mean(steps)) if steps else float("nan"),
        failures=failures,
        **{key: mean_info(key) for key in INFO_FIELDS},
    )


def write_results(
    results: Sequence[JobResult], settings: Settings, out: Path, *, metadata: dict[str, Any]
) -> dict[str, dict[str, Any]]:
    """Write each experiment's results to ``out/<experiment>/``; return the summaries by experiment.

    One folder per experiment, so running one experiment again leaves the others' results alone.
    """
    by_experiment: dict[str, list[JobResult]] = defaultdict(list)
    for result in results:
        by_experiment[result.job.experiment].append(result)
    return {
        name: _write_experiment(name, members, settings, out / name, metadata=metadata)
        for name, members in by_experiment.items()
    }


def _write_job_table(
    path: Path,
    results: Sequence[JobResult],
    fields: Sequence[str],
    convert: Callable[[Any], Any],
    missing: Any,
) -> None:
    """A CSV of one row per job: the job's key, then ``fields`` of its info (``missing`` where absent)."""
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(("experiment", "variant", "training_size", "training_seed", *fields))
        for result in results:
            job = result.job
            values = (convert(result.info.get(key, missing)) for key in fields)
            writer.writerow([job.experiment, job.variant, job.training_size, job.training_seed, *values])


def _write_experiment(
    name: str, results: Sequence[JobResult], settings: Settings, out: Path, *, metadata: dict[str, Any]
) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    with (out / RESULTS_FILE).open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(ROW_FIELDS)
        for result in results:
            for row in result.rows:
                writer.writerow(
                    [
                        getattr(row, field_name) if field_name != "success" else int(row.success)
                        for field_name in ROW_FIELDS
                    ]
                )
    _write_job_table(out / JOBS_FILE, results, INFO_FIELDS, lambda value: value, float("nan"))
    estimated = [result for result in results if "reaction_demonstrations" in result.info]
    if estimated:
        _write_job_table(out / REACTIONS_FILE, estimated, REACTION_FIELDS, int, -1)
    examples_folder = out / EXAMPLES_FOLDER
    examples_folder.mkdir(exist_ok=True)
    for stale in examples_folder.glob("*.json"):
        stale.unlink()
    chosen: dict[str, tuple[JobResult, Demonstration]] = {}

    # The best learned networks' failures make the most telling examples: look at them first.
    def preference(result: JobResult) -> tuple[int, Job]:
        name = result.job.variant
        rank = EXAMPLE_PREFERENCE.index(name) if name in EXAMPLE_PREFERENCE else len(EXAMPLE_PREFERENCE)
        return (rank, result.job)

    ordered = sorted(results, key=preference)
    for result in ordered:
        for failure, episode in result.examples.items():
            chosen.setdefault(failure, (result, episode))
    for failure, (result, episode) in chosen.items():
        data = demonstration_to_json(episode)
        data["job"] = asdict(result.job)
        data["failure"] = failure
        (examples_folder / f"{failure.replace(' ', '_')}.json").write_text(json.dumps(data))
    summary = {
        "experiment": name,
        "metadata": {**metadata, "settings": asdict(settings)},
        "points": [point.to_json() for point in result_points(results, settings)],
    }
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=1, allow_nan=True))
    return summary


def run_experiments(
    names: Sequence[str],
    settings: Settings,
    out: Path,
    *,
    processes: int | None = None,
    progress: bool = True,
    command: str = "",
    cluster: str | None = None,
) -> dict[str, dict[str, Any]]:
    """Run experiments by name (``all`` = every one) and write their results to ``out``.

    ``cluster``: the address of a Dask scheduler to run the tasks on instead of the local pool
    (:mod:`ebn_core.experiments.cluster`); the results are the same.

    Raises:
        InterruptedRunError: SIGINT or SIGTERM stopped the run; the jobs finished before it
            were written (their summaries say ``"interrupted"``).
    """
    selected = list(experiment_names()) if "all" in names else list(dict.fromkeys(names))
    if settings.person_plan and "all" in names:
        selected = [name for name in selected if name in PERSON_PLAN]
    planned = [job for name in selected for job in jobs(name, settings)]
    processes = processes or os.cpu_count() or 1
    bar = Progress(len(planned), label=",".join(selected)) if progress else None
    finished: list[JobResult] = []

    def on_result(result: JobResult) -> None:
        finished.append(result)
        if bar is not None:
            bar.update(result)

    start = time.monotonic()
    stopped_by = ""
    try:
        with _signals_stop_the_run():
            results = run_jobs(
                planned,
                settings,
                processes=processes,
                on_result=on_result,
                cluster=cluster,
                on_phase=bar.note if bar is not None else None,
            )
    except KeyboardInterrupt:
        stopped_by = "SIGINT"
    except Terminated:
        stopped_by = "SIGTERM"
    finally:
        if bar is not None:
            bar.close()
    if stopped_by:
        results = sorted(finished, key=lambda result: result.job)
    elapsed = time.monotonic() - start
    metadata: dict[str, Any] = {
        "experiments": selected,
        "command": command,
        "processes": processes,
        **({"cluster": cluster} if cluster else {}),
        "elapsed_s": elapsed,
        "jobs": len(planned),
        "episodes": sum(len(result.rows) for result in results),
        "finished": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    if not stopped_by:
        return write_results(results, settings, out, metadata=metadata)
    metadata["interrupted"] = f"{stopped_by} after {len(results)} of {len(planned)} jobs"
    summaries = write_results(results, settings, out, metadata=metadata)
    raise InterruptedRunError(stopped_by, len(results), len(planned), summaries)
