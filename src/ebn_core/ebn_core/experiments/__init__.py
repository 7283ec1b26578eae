"""The paper's four experiments (``PROTOCOL.md``): plan, behaviours, failures, parallel runner, and
the scripted teacher's reference success.

Layer 6 (uses ``analysis`` and everything below; ``report`` reads what it writes).
"""

from __future__ import annotations

from ebn_core.experiments.failures import FAILURE_CLASSES, classify_failure
from ebn_core.experiments.plan import EXPERIMENTS, Job, Settings, Variant, jobs
from ebn_core.experiments.reference import ReferenceRow, teacher_reference
from ebn_core.experiments.runner import run_experiments, run_jobs

__all__ = [
    "EXPERIMENTS",
    "FAILURE_CLASSES",
    "Job",
    "ReferenceRow",
    "Settings",
    "Variant",
    "classify_failure",
    "jobs",
    "run_experiments",
    "run_jobs",
    "teacher_reference",
]
