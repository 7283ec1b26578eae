"""One job's test episodes: the evaluation loop of every world and the task a worker runs.

:func:`evaluate` runs each test set's behaviour on its situations and turns the episodes into
:class:`Row` s (one per test episode) and a :class:`JobResult`; :func:`run_task` runs the jobs of
one task (what the local pool and the Dask cluster both execute), each by its world's suite
(:mod:`ebn_core.experiments.suites`).
"""

from __future__ import annotations

import signal
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from ebn_core.experiments.failures import classify_failure
from ebn_core.experiments.plan import Job, Settings
from ebn_core.worlds.demonstration import Demonstration, Situation

if TYPE_CHECKING:
    from ebn_core.experiments.behaviours import Behaviour

# The noise of an episode is seeded by the training seed and the situation, so every behaviour of
# one training seed meets the same noisy percepts in the same situation (a paired comparison).
NOISE_SEED_STRIDE: Final = 100_000


class ExperimentError(RuntimeError):
    """An experiment could not be run (e.g. a behaviour failed to learn)."""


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


def run_job(job: Job, settings: Settings, shared: dict[Any, Any] | None = None) -> JobResult:
    """Learn a job's behaviour and execute it on all its test situations (by its world's suite).

    ``shared``: episodes the jobs of one task have in common (a striker job of exp. 7 finds the
    noise-free episodes its exp. 5 partner ran: :func:`ebn_core.experiments.striker.shared_key`).
    """
    from ebn_core.experiments.suites import suite_of

    return suite_of(job.experiment).run_job(job, settings, shared)


def run_task(task: tuple[tuple[Job, ...], Settings]) -> list[JobResult]:
    """Run one task's jobs in order (a module-level function: the pool and Dask pickle it)."""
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


def quiet_worker() -> None:
    """Pool initializer: Ctrl-C reaches the whole process group, but only the parent stops the run.

    A worker ignores SIGINT and dies silently on SIGTERM (what ``Pool.terminate`` sends), so a
    stopped run prints no worker tracebacks.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
