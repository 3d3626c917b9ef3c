"""Sweeps on a Dask cluster: the sweep's runs as Dask tasks, one batch of runs per task.

>>> from dask.distributed import Client, LocalCluster
>>> from oosim.distributed import run_sweep
>>> with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
...     df = run_sweep("scenarios/sweeps/robustness_mc.toml", client)

The client ships the texts of the sweep file and its base scenarios with every task
(``SweepPlan.sources``), so workers need the ``oosim`` package but no shared file system. Run
``k`` depends on the sweep file and ``k`` only, so the gathered rows are the rows of
``oosim sweep`` on the same file: :func:`run_sweep_csv` returns the same runs.csv bytes.
"""

from __future__ import annotations

import math
import threading
from typing import Any, Dict, List, Optional, Tuple

from ._oosim import SweepPlan
from ._sweep import SweepLike, plan, read_runs

Sources = Tuple[str, str, Dict[str, Tuple[str, str]]]

# Plans rebuilt on a worker, by fingerprint: a worker loads each sweep once.
_PLANS: Dict[Tuple[str, str], SweepPlan] = {}
_LOCK = threading.Lock()


def _worker_plan(sources: Sources) -> SweepPlan:
    key = (sources[0], sources[1])
    with _LOCK:
        p = _PLANS.get(key)
        if p is None:
            p = SweepPlan.from_sources(*sources)
            _PLANS[key] = p
        return p


def run_batch(sources: Sources, runs: List[int], jobs: int = 1) -> List[List[str]]:
    """One Dask task: the runs.csv rows of runs ``runs`` of the sweep made of ``sources``, on
    ``jobs`` threads of the worker (the GIL is released while they run)."""
    return _worker_plan(sources).run_rows(list(runs), jobs)


def _batches(n: int, size: int) -> List[List[int]]:
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def run_sweep_csv(
    path_or_spec: SweepLike,
    client: Any,
    batch_size: Optional[int] = None,
    jobs_per_task: int = 1,
) -> str:
    """runs.csv of the sweep run on the Dask ``client``'s cluster, byte-identical to
    ``oosim sweep``'s. ``batch_size`` runs per task (default: about four tasks per worker
    thread, so that slow runs even out); ``jobs_per_task`` threads per task."""
    p = plan(path_or_spec)
    n = p.runs
    if batch_size is None:
        threads = sum(client.nthreads().values()) or 1
        batch_size = max(1, math.ceil(n / (4 * threads)))
    [sources] = client.scatter([p.sources()], broadcast=True)
    batches = _batches(n, batch_size)
    futures = client.map(
        run_batch,
        [sources] * len(batches),
        batches,
        [jobs_per_task] * len(batches),
        pure=False,
    )
    try:
        results = client.gather(futures)
    except BaseException:
        client.cancel(futures)
        raise
    rows = [r for batch in results for r in batch]
    return p.csv(rows)


def run_sweep(
    path_or_spec: SweepLike,
    client: Any,
    batch_size: Optional[int] = None,
    jobs_per_task: int = 1,
):
    """The sweep's runs as Dask tasks on ``client``, gathered into the DataFrame of
    :func:`oosim.sweep` (the rows of ``oosim sweep``'s runs.csv)."""
    return read_runs(run_sweep_csv(path_or_spec, client, batch_size, jobs_per_task))
