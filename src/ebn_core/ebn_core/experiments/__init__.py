"""The experiments of every registered world: the plan and each world's suite (the paper's
experiments 1-4 in ``paper``, the striker's 5-7 in ``striker``), behaviours, failures, the trials
and the parallel runner, and the scripted teacher's reference success.

Layer 6 (uses ``analysis`` and everything below; ``report`` reads what it writes).
"""

from __future__ import annotations

from ebn_core.experiments.failures import FAILURE_CLASSES, classify_failure
from ebn_core.experiments.plan import Job, Settings, Variant, experiment_names, jobs
from ebn_core.experiments.reference import ReferenceRow, teacher_reference
from ebn_core.experiments.runner import run_experiments, run_jobs

__all__ = [
    "FAILURE_CLASSES",
    "Job",
    "ReferenceRow",
    "Settings",
    "Variant",
    "classify_failure",
    "experiment_names",
    "jobs",
    "run_experiments",
    "run_jobs",
    "teacher_reference",
]
