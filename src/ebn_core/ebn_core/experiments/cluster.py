"""Run the experiments' tasks on an existing Dask cluster instead of the local process pool.

``ebn experiment ... --cluster ADDRESS`` hands the same tasks (:func:`ebn_core.experiments.runner.bundles`)
to a Dask ``distributed`` scheduler at ``ADDRESS`` (``tcp://host:8786``). Each task is self-contained
and seeded from its jobs' fields, so the rows are the same, row for row, as the local pool's; only
where and when a task runs differs. The workers must run the same ``ebn_core`` (same source, same
pinned packages): a task is the module-level function :func:`ebn_core.experiments.trials.run_task` and
its arguments, pickled.

Why Dask rather than Ray: ``distributed`` is pure Python (a few MB, wheels for every platform, no
daemon to install), its scheduler and workers start from one command each (``dask scheduler``,
``dask worker ADDRESS``) or in process (``distributed.LocalCluster``, which the test uses), and a
task is a plain function call with pickled arguments, which is all the runner needs. Ray brings a
~100 MB wheel with its own C++ runtime (raylet, object store) to run the same function calls.

This module is imported only when ``--cluster`` is given: the local pool needs nothing of Dask.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ebn_core.experiments.plan import Job, Settings
    from ebn_core.experiments.trials import JobResult


class ClusterError(RuntimeError):
    """The cluster could not be reached or used (Dask missing, no scheduler at the address)."""


def connect(address: str, timeout_s: float = 30.0) -> Any:
    """A Dask client connected to the scheduler at ``address`` (one clear error if it cannot)."""
    try:
        from distributed import Client
    except ImportError as error:
        raise ClusterError(
            f"--cluster needs Dask's distributed package ({error}); pip install -r requirements.txt"
        ) from None
    try:
        return Client(address, timeout=timeout_s)
    except (OSError, TimeoutError, ValueError) as error:
        raise ClusterError(f"--cluster {address}: no Dask scheduler answered ({error})") from None


def run_on_cluster(
    tasks: Sequence[tuple[tuple[Job, ...], Settings]],
    address: str,
    collect: Callable[[list[JobResult]], None],
) -> None:
    """Submit every task to the cluster at ``address``, costliest first; collect each as it ends.

    A task that fails raises its :class:`~ebn_core.experiments.trials.ExperimentError` here; an
    interrupt (Ctrl-C, SIGTERM) cancels the tasks still queued before it propagates.
    """
    from ebn_core.experiments.trials import run_task

    client = connect(address)
    futures: list[Any] = []
    try:
        from distributed import as_completed

        # priority keeps the submission order (costliest first) on the scheduler as well
        futures = [
            client.submit(run_task, task, pure=False, priority=len(tasks) - rank)
            for rank, task in enumerate(tasks)
        ]
        for future in as_completed(futures):
            collect(future.result())
    except BaseException:
        if futures:
            client.cancel(futures)
        raise
    finally:
        client.close()
