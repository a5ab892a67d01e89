"""Campaign points on a Dask distributed cluster (``cfdyn[dask]``).

The executor contract of the runner (``cfdyn.campaign.runner``): ``submit(fn, *args, key=None)``
returns a ``concurrent.futures.Future``, ``shutdown()`` releases everything, ``terminate()``
stops at once.  Here each point is a Dask task:

* a task is a chunk of up to ``POINTS_PER_TASK`` consecutive points of one branch (the worker
  carries the state from one to the next, as the runner would: the results are bit-identical);
* the key is deterministic, ``cfdyn-<spec digest>-<branch>-<first point>-<points>-<start>``
  (``<start>``: "rest" or a hash of the start state): a task
  resubmitted after a lost worker is the same task, never a second copy of a point;
* Dask retries a task whose worker died (``retries``), so a campaign survives a killed worker;
* workers only compute and return the point's result; the client (the runner) is the single
  writer of the HDF5 file, with its journal and checkpoints as with the other executors;
* the kernels are compiled or loaded once per worker at the start (``client.run``), not once
  per task.  Each node compiles into its own numba cache (``NUMBA_CACHE_DIR``, default
  ``__pycache__`` next to the installed package); point it at node-local disk on a cluster.

``connect`` joins an existing scheduler (``tcp://HOST:PORT``, or ``CFDYN_SCHEDULER``) or starts
a ``LocalCluster`` on the loopback interface.  A scheduler that does not answer within the
timeout is a ``ParameterError`` (one line, exit 2), raised before the campaign file is made.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import os

from ..errors import ParameterError

SCHEDULER_ENV = "CFDYN_SCHEDULER"
CONNECT_TIMEOUT = 10.0


def _transfer(dask_future, future: cf.Future) -> None:
    try:
        future.set_result(dask_future.result())
    except BaseException as exc:  # surfaced by the runner like any point's failure
        future.set_exception(exc)


POINTS_PER_TASK = 8  # consecutive points of a branch per task: one round trip for eight


class DaskExecutor:
    """Points as Dask tasks (see the module docstring)."""

    def __init__(self, client, cluster=None, retries: int = 3,
                 points_per_task: int = POINTS_PER_TASK):
        self.client, self.cluster, self.retries = client, cluster, retries
        self.points_per_task = points_per_task
        self._dask_futures: dict[str, object] = {}

    @classmethod
    def connect(cls, scheduler: str | None = None, local_workers: int | None = None,
                timeout: float = CONNECT_TIMEOUT) -> DaskExecutor:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ParameterError("option '--scheduler'/'--cluster' needs Dask: pip install "
                                 "'cfdyn[dask]'") from None
        if scheduler is None and local_workers is None:
            scheduler = os.environ.get(SCHEDULER_ENV) or None
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ParameterError(f"option '--scheduler' = {scheduler}: no Dask scheduler "
                                     f"answers there within {timeout:g} s ({type(exc).__name__})"
                                     ) from None
            return cls(client)
        n = local_workers or min(2, os.cpu_count() or 1)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0",
                               silence_logs=logging.ERROR)
        return cls(Client(cluster), cluster)

    @property
    def dashboard(self) -> str | None:
        return getattr(self.client, "dashboard_link", None)

    @property
    def workers(self) -> int:
        return len(self.client.scheduler_info().get("workers", {}))

    def warm_up(self, fn, *args) -> None:
        """Run ``fn(*args)`` once on every worker (the kernels: compiled or loaded there)."""
        self.client.run(fn, *args)

    def submit(self, fn, *args, key: str | None = None) -> cf.Future:
        dask_future = self.client.submit(fn, *args, key=key, pure=False, retries=self.retries)
        future: cf.Future = cf.Future()
        self._dask_futures[dask_future.key] = dask_future  # held until it is done
        dask_future.add_done_callback(lambda f: (_transfer(f, future),
                                                 self._dask_futures.pop(f.key, None)))
        return future

    def shutdown(self) -> None:
        for f in list(self._dask_futures.values()):
            f.cancel()
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    terminate = shutdown


__all__ = ["SCHEDULER_ENV", "DaskExecutor"]
