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
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Final, TextIO

import numpy as np

from ebn_core.experiments.behaviours import Behaviour, build_behaviour
from ebn_core.experiments.failures import FAILURE_CLASSES, classify_failure
from ebn_core.experiments.plan import (
    EXPERIMENTS,
    PERSON_PLAN,
    STRIKER_EXPERIMENTS,
    VARIANTS,
    Job,
    Settings,
    conditions,
    jobs,
    test_count,
    variant,
)
from ebn_core.experiments.points import ResultPoint
from ebn_core.worlds.demonstration import Demonstration, Pose, Situation
from ebn_core.worlds.protocol import PERCEPT_NAMES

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
# The noise of an episode is seeded by the training seed and the situation, so every behaviour of
# one training seed meets the same noisy percepts in the same situation (a paired comparison).
NOISE_SEED_STRIDE: Final = 100_000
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
_WARM_UP_PERCEPTS: Final = np.array([1000.0, 30.0, 5000.0, 0.0])


class ExperimentError(RuntimeError):
    """An experiment could not be run (e.g. a behaviour failed to learn)."""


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


@dataclass(frozen=True)
class Row:
    """One test episode."""

    experiment: str
    variant: str
    training_size: int
    training_seed: int
    condition: str
    situation: str
    success: bool
    steps: int
    outcome: str
    failure: str


@dataclass
class JobResult:
    """What a job produced: its episodes, facts about its behaviour, one example per failure class."""

    job: Job
    rows: list[Row]
    info: dict[str, float]
    examples: dict[str, Demonstration] = field(default_factory=dict)


class TimedPolicy:
    """A policy wrapper that measures the decision time of every call.

    ``clock``: nanoseconds of wall time by default (the reports' decision times); a cost
    estimate passes ``time.process_time_ns`` for CPU time, which the machine's load inflates less.
    """

    def __init__(self, policy: Any, clock: Callable[[], int] = time.perf_counter_ns) -> None:
        self.policy = policy
        self.clock = clock
        self.uses_exact_percepts = bool(getattr(policy, "uses_exact_percepts", False))
        self.uses_pose = bool(getattr(policy, "uses_pose", False))  # the striker's teacher reads odometry
        # the striker's teacher and learned behaviours take the world's percept tuple (no array)
        self.takes_tuples = bool(getattr(policy, "takes_tuples", False))
        self.nanoseconds = 0
        self.calls = 0

    def reset(self, situation: Situation | None = None) -> None:
        reset = getattr(self.policy, "reset", None)
        if reset is not None:
            reset(situation)

    def settled_state(self) -> bytes | None:
        """The wrapped policy's state (see ``run_striker_episode``'s ``stop_when_settled``)."""
        state = getattr(self.policy, "settled_state", None)
        return state() if state is not None else None

    def __call__(self, percepts: np.ndarray, **context: Any) -> Any:
        start = self.clock()
        command = self.policy(percepts, **context)
        self.nanoseconds += self.clock() - start
        self.calls += 1
        return command


def test_situations(experiment: str, settings: Settings, obstacles: int) -> list[Situation]:
    """The test situations of an experiment (experiment 4's are experiment 1's, noise apart)."""
    from ebn_core.worlds.scenarios import situations

    count = test_count(experiment, settings)
    if experiment == "exp3":
        return list(situations(experiment, "test", count=count, obstacles=obstacles))
    return list(situations(experiment, "test", count=count))


def run_job(job: Job, settings: Settings, shared: dict[Any, Any] | None = None) -> JobResult:
    """Learn a job's behaviour and execute it on all its test situations.

    ``shared``: episodes the jobs of one task have in common (a striker job of exp. 7 finds the
    noise-free episodes its exp. 5 partner ran: :func:`ebn_core.experiments.striker.shared_key`).
    """
    if job.experiment in STRIKER_EXPERIMENTS:
        from ebn_core.experiments.striker import run_striker_job

        return run_striker_job(job, settings, shared)
    from ebn_core.worlds.episode import run_episode

    behaviour: Behaviour = build_behaviour(job, settings)
    all_conditions = conditions(job.experiment, settings)
    test_sets = [test_situations(job.experiment, settings, obstacles) for _, _, obstacles in all_conditions]
    # One decision before timing: the first call in a process pays the engine's JIT (or cache load).
    behaviour.make_policy(test_sets[0][0])(_WARM_UP_PERCEPTS)
    trials = [
        TestSet(label, noise_ratio, situations, behaviour)
        for (label, noise_ratio, _), situations in zip(all_conditions, test_sets, strict=True)
    ]
    return evaluate(job, trials, run_episode)


@dataclass(frozen=True)
class TestSet:
    """One test condition of a job: its label, noise ratio, situations and the behaviour run on them."""

    label: str
    noise_ratio: float
    situations: Sequence[Situation]
    behaviour: Behaviour


def evaluate(job: Job, trials: Sequence[TestSet], episode: Callable[..., Demonstration]) -> JobResult:
    """Run each test set's behaviour on its situations (the one evaluation loop of every world).

    ``episode(situation, policy, *, seed, noise_ratio, resources)`` runs one episode of the world;
    the noise seed is the training seed's stride plus the situation's index, so every behaviour of
    one training seed meets the same noisy percepts in the same situation. The job's facts are
    those of its last test set's behaviour, with the decisions timed over all of them.
    """
    rows: list[Row] = []
    examples: dict[str, Demonstration] = {}
    timed_calls = 0
    timed_ns = 0
    for trial in trials:
        for situation in trial.situations:
            policy = TimedPolicy(trial.behaviour.make_policy(situation))
            record = episode(
                situation,
                policy,
                seed=job.training_seed * NOISE_SEED_STRIDE + situation.index,
                noise_ratio=trial.noise_ratio,
                resources=trial.behaviour.resources,
            )
            timed_calls += policy.calls
            timed_ns += policy.nanoseconds
            failure = classify_failure(record)
            if failure and failure not in examples:
                examples[failure] = record
            rows.append(
                Row(
                    job.experiment,
                    job.variant,
                    job.training_size,
                    job.training_seed,
                    trial.label,
                    situation.name,
                    record.succeeded,
                    record.steps,
                    record.outcome,
                    failure,
                )
            )
    info = dict(trials[-1].behaviour.info) if trials else {}
    info["decisions"] = float(timed_calls)
    info["decision_time_us"] = timed_ns / 1000.0 / timed_calls if timed_calls else float("nan")
    return JobResult(job, rows, info, examples)


def _run_bundle_task(task: tuple[tuple[Job, ...], Settings]) -> list[JobResult]:
    bundle, settings = task
    results = []
    shared: dict[Any, Any] = {}  # the episodes the task's jobs have in common (dropped after it)
    for job in bundle:
        try:
            results.append(run_job(job, settings, shared))
        except Exception as error:  # report which job failed, in the parent process
            raise ExperimentError(
                f"{job.experiment} {job.variant} n={job.training_size} seed={job.training_seed}: "
                f"{type(error).__name__}: {error}"
            ) from error
    return results


def _bundle_key(job: Job, settings: Settings) -> tuple[object, ...]:
    """Jobs that share a training set run in one task, so they share its recording and learning.

    (The network and its decision tree come from one fit; the cloning baselines reuse the
    recording.) Experiment 3's jobs are the longest and run alone, to spread them over the cores;
    so do the striker's (experiments 5-7), whose training sets and fits are prepared before the
    jobs run (:func:`_prepare_striker`), so a job alone shares them all the same; but exp. 5's
    headline job and exp. 7's of the same behaviour run together, so that exp. 7's noise-free
    condition reuses exp. 5's episodes (:func:`ebn_core.experiments.striker.shared_key`).
    """
    if job.experiment in STRIKER_EXPERIMENTS:
        from ebn_core.experiments.striker import shared_key

        return shared_key(job, settings) or (job,)
    if job.experiment == "exp3":
        return (job,)
    return (job.experiment, job.training_size, job.training_seed)


def bundles(planned: Sequence[Job], settings: Settings) -> list[tuple[Job, ...]]:
    """The tasks of a run: jobs grouped by training set, the costliest task first.

    The grouping and the order decide only where and when a job runs, never its result.
    """
    grouped: dict[tuple[object, ...], list[Job]] = defaultdict(list)
    for job in sorted(planned):
        grouped[_bundle_key(job, settings)].append(job)
    tasks = [tuple(jobs_) for jobs_ in grouped.values()]
    return sorted(tasks, key=lambda bundle: (-sum(_cost(job, settings) for job in bundle), bundle))


def _cost(job: Job, settings: Settings) -> float:
    """A rough relative cost, used only to start the longest jobs first (never affects results)."""
    # a striker episode: ~350 steps of 20 physics steps each, ~30 paper episodes' worth of time
    costs = {"exp1": 1.0, "exp2": 0.3, "exp3": 12.0, "exp4": 1.0, "exp5": 30.0, "exp6": 60.0, "exp7": 30.0}
    per_condition = costs[job.experiment]
    if job.experiment in STRIKER_EXPERIMENTS:  # 100 or 300 test situations per condition
        from ebn_core.experiments.striker import test_count as striker_tests

        per_condition *= striker_tests(job.experiment, job.training_size, settings) / 100.0
    return per_condition * len(conditions(job.experiment, settings)) + job.training_size / 200.0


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


def _quiet_worker() -> None:
    """Pool initializer: Ctrl-C reaches the whole process group, but only the parent stops the run.

    A worker ignores SIGINT and dies silently on SIGTERM (what ``Pool.terminate`` sends), so a
    stopped run prints no worker tracebacks.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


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

    if any(job.experiment in STRIKER_EXPERIMENTS for job in planned):
        from ebn_core.experiments.striker import use_teaching

        use_teaching(settings)  # the preparation's workers fork from here
    if not cluster and processes > 1:
        _prepare_striker(planned, processes, on_phase)
    if cluster:
        from ebn_core.experiments.cluster import run_on_cluster

        run_on_cluster(tasks, cluster, collect)
    elif processes <= 1:
        for task in tasks:
            collect(_run_bundle_task(task))
    else:
        context = multiprocessing.get_context("fork")
        with context.Pool(min(processes, len(tasks)), initializer=_quiet_worker) as pool:
            for finished in pool.imap_unordered(_run_bundle_task, tasks, chunksize=1):
                collect(finished)
    return sorted(results, key=lambda result: result.job)


def _prepared(function: Callable[[Any], Any], task: Any) -> Any:
    try:
        return function(task)
    except Exception as error:  # name the task in the parent process
        raise ExperimentError(f"preparing {task}: {type(error).__name__}: {error}") from error


def _prepare_striker(planned: Sequence[Job], processes: int, on_phase: Callable[[str], None] | None) -> None:
    """Record the striker's training sets, then learn its fits, each once and in parallel, into this
    process's caches, before the job pool forks from it (and inherits them).

    Without this every task records and learns what it needs in its own process, so a training set
    or a fit that several tasks share would be made once per process that runs one. Either way the
    demonstrations and networks are the same (seeded); only the time differs.
    """
    from functools import partial

    from ebn_core.experiments import striker

    recordings = striker.recording_tasks(planned)
    if not recordings:
        return
    context = multiprocessing.get_context("fork")
    if on_phase is not None:
        on_phase(f"recording the striker's training sets ({len(recordings)} tasks)")
    with context.Pool(min(processes, len(recordings)), initializer=_quiet_worker) as pool:
        chunks = list(pool.imap_unordered(partial(_prepared, striker.record_task), recordings, chunksize=1))
    striker.install_recordings(chunks)
    # the largest training sets first: they take longest
    fits = sorted(striker.fit_tasks(planned), key=lambda key: (-key[4], key))
    if on_phase is not None:
        on_phase(f"learning the striker's networks ({len(fits)} fits)")
    if fits:
        with context.Pool(min(processes, len(fits)), initializer=_quiet_worker) as pool:
            striker.install_fits(
                list(pool.imap_unordered(partial(_prepared, striker.fit_task), fits, chunksize=1))
            )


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

    def order(point: ResultPoint) -> tuple[int, int, int, int]:
        names = [v.name for v in VARIANTS[point.experiment]]
        return (
            EXPERIMENTS.index(point.experiment),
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


def _demonstration_to_json(demonstration: Demonstration) -> dict[str, Any]:
    situation = demonstration.situation
    return {
        "situation": {**asdict(situation), "robot": asdict(situation.robot)},
        "skill": demonstration.skill,
        "seed": demonstration.seed,
        "percepts": demonstration.percepts.tolist(),
        "poses": demonstration.poses.tolist(),
        "commands": [command.label for command in demonstration.commands],
        "outcome": demonstration.outcome,
        "resources": demonstration.resources,
        "metadata": dict(demonstration.metadata),
        "percept_names": list(demonstration.percept_names),
        "balls": None if demonstration.balls is None else demonstration.balls.tolist(),
    }


def demonstration_from_json(data: dict[str, Any]) -> Demonstration:
    """Inverse of the example files' encoding (used by the report to render the examples)."""
    from ebn_core.worlds.actions import Command

    fields = dict(data["situation"])
    fields["robot"] = Pose(**fields["robot"])
    fields["ball"] = tuple(fields["ball"])
    fields["obstacles"] = tuple(tuple(obstacle) for obstacle in fields["obstacles"])
    return Demonstration(
        situation=Situation(**fields),
        skill=data["skill"],
        seed=int(data["seed"]),
        percepts=np.asarray(data["percepts"], dtype=np.float64),
        commands=tuple(Command.from_label(label) for label in data["commands"]),
        poses=np.asarray(data["poses"], dtype=np.float64),
        outcome=data["outcome"],
        resources=int(data["resources"]),
        metadata=dict(data["metadata"]),
        percept_names=tuple(data.get("percept_names", PERCEPT_NAMES)),
        balls=None if data.get("balls") is None else np.asarray(data["balls"], dtype=np.float64),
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
    with (out / JOBS_FILE).open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(("experiment", "variant", "training_size", "training_seed", *INFO_FIELDS))
        for result in results:
            job = result.job
            writer.writerow(
                [
                    job.experiment,
                    job.variant,
                    job.training_size,
                    job.training_seed,
                    *(result.info.get(key, float("nan")) for key in INFO_FIELDS),
                ]
            )
    estimated = [result for result in results if "reaction_demonstrations" in result.info]
    if estimated:
        with (out / REACTIONS_FILE).open("w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(("experiment", "variant", "training_size", "training_seed", *REACTION_FIELDS))
            for result in estimated:
                job = result.job
                writer.writerow(
                    [
                        job.experiment,
                        job.variant,
                        job.training_size,
                        job.training_seed,
                        *(int(result.info.get(key, -1)) for key in REACTION_FIELDS),
                    ]
                )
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
        data = _demonstration_to_json(episode)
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
    selected = list(EXPERIMENTS) if "all" in names else list(dict.fromkeys(names))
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
