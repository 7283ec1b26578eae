"""``ebn experiment --cluster``: the same tasks on a Dask cluster give the local pool's rows."""

from __future__ import annotations

import csv
from pathlib import Path

import distributed
import pytest

from ebn_core.experiments.cluster import ClusterError, connect
from ebn_core.experiments.plan import Job, Settings
from ebn_core.experiments.runner import RESULTS_FILE, run_experiments, run_jobs

SETTINGS = Settings(seeds=1, tests=2, quick=True)
# a paper world's learned behaviour and teacher, and the striker's teacher among obstacles
JOBS = [Job("exp1", "knn", 30, 1), Job("exp2", "teacher", 0, 1), Job("exp6", "teacher", 0, 1)]


@pytest.fixture(scope="module")
def cluster() -> object:
    # two worker processes of one thread each, as `dask scheduler` + `dask worker` would give
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as local:
        yield local.scheduler_address


def test_cluster_rows_equal_the_local_pools_row_for_row(cluster: str) -> None:
    local = run_jobs(JOBS, SETTINGS, processes=2)
    remote = run_jobs(JOBS, SETTINGS, cluster=cluster)
    assert [r.job for r in remote] == [r.job for r in local] == sorted(JOBS)
    assert [r.rows for r in remote] == [r.rows for r in local]
    assert {r.job.experiment for r in remote} == {"exp1", "exp2", "exp6"}
    assert all(len(r.rows) > 0 for r in remote)


def test_cluster_run_writes_the_same_results_csv(cluster: str, tmp_path: Path) -> None:
    run_experiments(["exp2"], SETTINGS, tmp_path / "local", processes=2, progress=False)
    summaries = run_experiments(["exp2"], SETTINGS, tmp_path / "cluster", progress=False, cluster=cluster)
    assert summaries["exp2"]["metadata"]["cluster"] == cluster

    def rows(folder: Path) -> list[list[str]]:
        with (folder / "exp2" / RESULTS_FILE).open() as stream:
            return list(csv.reader(stream))

    assert rows(tmp_path / "cluster") == rows(tmp_path / "local")
    assert len(rows(tmp_path / "local")) > 1


def test_no_scheduler_at_the_address_is_one_clear_error() -> None:
    with pytest.raises(ClusterError, match="no Dask scheduler answered"):
        connect("tcp://127.0.0.1:9", timeout_s=1.0)
