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

Faults of the executor are not faults of a point: a scheduler lost while the campaign runs
(the client no longer running, its futures cancelled, the connection closed) or a cluster
without workers for ``NO_WORKERS_SECONDS`` (``check``, asked by the runner while it waits)
raise ``ExecutorLost``; the runner saves what is done and names ``cfdyn campaign resume``.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import os
import signal

from ..errors import ExecutorLost, ParameterError

SCHEDULER_ENV = "CFDYN_SCHEDULER"
CONNECT_TIMEOUT = 10.0
NO_WORKERS_SECONDS = 120.0  # a cluster without workers this long is lost (it would wait forever)


QUIET_LOGGERS = ("distributed", "distributed.client", "distributed.core", "distributed.comm",
                 "tornado")


def _quiet_logs() -> dict:
    """The client's own log of a lost connection is a multi-line traceback; the runner says
    what happened in one line (``ExecutorLost``).  Returns the levels before, which
    ``shutdown`` restores (an API user's logging is theirs)."""
    before = {}
    for name in QUIET_LOGGERS:
        logger = logging.getLogger(name)
        before[name] = logger.level
        logger.setLevel(logging.CRITICAL + 1)
    return before


def _restore_logs(levels: dict) -> None:
    for name, level in levels.items():
        logging.getLogger(name).setLevel(level)


POINTS_PER_TASK = 8  # consecutive points of a branch per task: one round trip for eight


ADDRESS_PROTOCOLS = ("tcp", "tls")  # those a scheduler handed out by a cluster manager uses


def check_address(address, name: str = "--scheduler") -> str:
    """A Dask scheduler's address, ``tcp://HOST:PORT``, ``tls://HOST:PORT`` (with Dask's
    security configuration) or ``HOST:PORT`` (tcp), parsed as Dask parses it; returned
    stripped."""
    from ..validate import shown

    text = address.strip() if isinstance(address, str) else ""
    ok = False
    if text:
        try:
            from distributed.comm.addressing import parse_address, parse_host_port

            protocol, location = parse_address(text)
            host, port = parse_host_port(location)
            ok = protocol in ADDRESS_PROTOCOLS and bool(host) and 1 <= int(port) <= 65535
        except (ImportError, ValueError, TypeError):
            ok = False
    if not ok:
        raise ParameterError(f"option '{name}' = {shown(address)} is not allowed: allowed is "
                             "a Dask scheduler's address, tcp://HOST:PORT, tls://HOST:PORT or "
                             "HOST:PORT (other protocols such as ucx:// are not supported)")
    return text


class DaskExecutor:
    """Points as Dask tasks (see the module docstring)."""

    def __init__(self, client, cluster=None, retries: int = 3,
                 points_per_task: int = POINTS_PER_TASK):
        self.client, self.cluster, self.retries = client, cluster, retries
        self.points_per_task = points_per_task
        self._dask_futures: dict[str, object] = {}
        self.address = getattr(getattr(client, "scheduler", None), "address", None) or "?"
        self._no_workers_since: float | None = None

    @classmethod
    def connect(cls, scheduler: str | None = None, local_workers: int | None = None,
                timeout: float = CONNECT_TIMEOUT) -> DaskExecutor:
        from .. import validate

        if scheduler is None and local_workers is None and os.environ.get(SCHEDULER_ENV):
            scheduler = check_address(os.environ[SCHEDULER_ENV], f"${SCHEDULER_ENV}")
        elif scheduler is not None:
            scheduler = check_address(scheduler)
        validate.workers("--workers", local_workers)
        timeout = validate.number("timeout", timeout, 0.0, 3600.0, lo_open=True)
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ParameterError("option '--scheduler'/'--cluster' needs Dask: pip install "
                                 "'cfdyn[dask]'") from None
        levels = _quiet_logs()
        try:
            ex = cls._connect(scheduler, local_workers, timeout)
        except BaseException:
            _restore_logs(levels)
            raise
        ex._log_levels = levels
        return ex

    @classmethod
    def _connect(cls, scheduler, local_workers, timeout) -> DaskExecutor:
        """The client of ``scheduler``, or of a LocalCluster of ``local_workers``."""
        from distributed import Client, LocalCluster

        from ..interrupts import deferred, sigint_ignored

        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:  # TypeError: tls://
                # without the certificates of Dask's security configuration
                raise ParameterError(f"option '--scheduler' = {scheduler}: no Dask scheduler "
                                     f"answers there within {timeout:g} s ({type(exc).__name__})"
                                     ) from None
            return cls(client)
        n = local_workers or min(2, os.cpu_count() or 1)
        # the nannies and workers ignore Ctrl-C (the runner's to handle); a SIGTERM while the
        # cluster starts waits until it has started, and then stops it cleanly
        with sigint_ignored(), deferred((signal.SIGTERM,)):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                   silence_logs=logging.CRITICAL)
        return cls(Client(cluster), cluster)

    @property
    def dashboard(self) -> str | None:
        """The dashboard's address, or None when the scheduler runs none."""
        try:
            services = self.client.scheduler_info().get("services", {})
        except Exception:
            return None
        link = getattr(self.client, "dashboard_link", None)
        if "dashboard" not in services or not link:
            return None
        # the scheduler's web server answers without a dashboard (no bokeh, --no-dashboard):
        # name the page only when it is there
        import urllib.request

        opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # no proxy
        try:
            with opener.open(link, timeout=2.0) as page:
                served = page.status == 200 and b"needs bokeh" not in page.read(4096)
                return link if served else None
        except (OSError, ValueError):
            return None

    def _lost(self, exc: BaseException | None = None) -> ExecutorLost | None:
        """``exc`` as the loss of the scheduler when it is one (the client no longer
        running, a cancelled or closed connection), else None (a point's own failure)."""
        import asyncio

        from distributed import KilledWorker
        from distributed.client import FutureCancelledError
        from distributed.comm import CommClosedError

        if isinstance(exc, KilledWorker):  # every worker that took the task died: the cluster
            return ExecutorLost(f"the Dask cluster at {self.address} lost the workers of a "
                                f"task {self.retries + 1} times (out of memory, or nodes "
                                "gone)")
        status = str(getattr(self.client, "status", "running"))
        gone = status not in ("running", "newly-created") or isinstance(
            exc, FutureCancelledError | CommClosedError | asyncio.CancelledError |
            cf.CancelledError)
        if not gone:
            return None
        why = "" if exc is None else f" ({type(exc).__name__})"
        return ExecutorLost(f"lost the Dask scheduler at {self.address}{why}")

    def _transfer(self, dask_future, future: cf.Future) -> None:
        try:
            future.set_result(dask_future.result())
        except BaseException as exc:  # surfaced by the runner like any point's failure
            future.set_exception(self._lost(exc) or exc)

    def check(self) -> None:
        """Raise ``ExecutorLost`` when the scheduler is gone, or has had no worker for
        ``NO_WORKERS_SECONDS`` (the runner calls this while it waits)."""
        import time

        lost = self._lost()
        if lost is not None:
            raise lost
        try:
            workers = len(self.client.scheduler_info().get("workers", {}))
        except Exception as exc:
            raise self._lost(exc) or ExecutorLost(
                f"the Dask scheduler at {self.address} does not answer "
                f"({type(exc).__name__})") from None
        if workers:
            self._no_workers_since = None
            return
        now = time.monotonic()
        self._no_workers_since = self._no_workers_since or now
        if now - self._no_workers_since > NO_WORKERS_SECONDS:
            raise ExecutorLost(f"the Dask cluster at {self.address} has had no worker for "
                               f"{NO_WORKERS_SECONDS:g} s")

    @property
    def workers(self) -> int:
        return len(self.client.scheduler_info().get("workers", {}))

    def warm_up(self, fn, *args) -> None:
        """Run ``fn(*args)`` once on every worker (the kernels: compiled or loaded there)."""
        try:
            self.client.run(fn, *args)
        except Exception as exc:
            lost = self._lost(exc)
            if lost is None:
                raise
            raise lost from None

    def submit(self, fn, *args, key: str | None = None) -> cf.Future:
        try:
            dask_future = self.client.submit(fn, *args, key=key, pure=False,
                                             retries=self.retries)
        except Exception as exc:
            lost = self._lost(exc)
            if lost is None:
                raise
            raise lost from None
        future: cf.Future = cf.Future()
        self._dask_futures[dask_future.key] = dask_future  # held until it is done
        dask_future.add_done_callback(lambda f: (self._transfer(f, future),
                                                 self._dask_futures.pop(f.key, None)))
        return future

    def shutdown(self) -> None:
        """Cancel what is left and close the client and any cluster of ours; a scheduler that
        is already gone is no error here (the runner has said so)."""
        with contextlib.suppress(Exception):
            for f in list(self._dask_futures.values()):
                f.cancel()
        with contextlib.suppress(Exception):
            self.client.close(timeout=5)
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close(timeout=10)
        _restore_logs(getattr(self, "_log_levels", {}))

    terminate = shutdown


__all__ = ["SCHEDULER_ENV", "DaskExecutor"]
