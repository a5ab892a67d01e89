"""The campaign runner: plans branches, hands points to an executor, and is the single writer.

Branches.  Along axis 1, each branch carries the state from one point to the next
(continuation): ``up`` visits the values in increasing order, ``down`` in decreasing order.  With
``initial_conditions = N > 1`` there are ``N - 1`` more branches whose every point starts from its
own reproducible random state, to reveal coexisting attractors.  With two axes, every value of
axis 2 has its own branches.  Branches are independent: they run in parallel, one point of each
in flight at a time, so the result does not depend on the number of workers.  With
``segments = N`` each branch is cut into N lanes that run in parallel too, their seams checked
afterwards (``seams.py``).

Executors. ``SerialExecutor`` runs points in this process; ``ThreadExecutor``
(``thread_executor.py``) on threads of this process (a sweep's points by default);
``ProcessExecutor`` on a pool of worker processes (limit searches); ``DaskExecutor``
(``dask_executor.py``) on a Dask cluster. The contract: ``submit(fn, *args, key=None) ->
concurrent.futures.Future`` (``key``: the task's deterministic name: campaign digest, branch, point
and start state), ``shutdown()``, optionally ``terminate()`` (an interrupt), ``warm_up(fn, *args)``
(run once on every worker) and ``points_per_task`` (consecutive points of a branch sent as one
task, the state carried along by the worker: a cluster pays its round trip once for several points;
the results are those of one point per task) and ``check()`` (raise ``ExecutorLost`` when the
executor is gone: asked every ``HEALTH_SECONDS`` while the runner waits). A fault of the executor
(``check``, ``ExecutorLost`` from a future, a broken process pool) ends the run as an interrupt
does: what is done is saved, and the error names ``cfdyn campaign resume``. Workers only return
results; this process is the single writer. An executor handed to ``run_campaign`` is shut down by
its owner (so several campaigns can share a cluster)."""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import multiprocessing as mp
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import interrupts
from ..errors import ExecutorLost, Interrupted, ParameterError
from ..interrupts import deferred, sigint_blocked
from ..provenance import provenance
from .journal import append_journal_batch, journal_path, read_journal
from .lock import WriterLock
from .point import (
    STATUS_DONE,
    STATUS_PENDING,
    PointTask,
    compute_point,
    compute_points,
    point_system,
)
from .seams import pieces, point_costs, same_attractor, seam_log, seams_settled
from .spec import (
    CampaignSpec,
    plan_branches,
    previous_point,
    spec_from_toml_text,
    visiting_order,
)
from .store import (
    CampaignData,
    CampaignState,
    check_campaign_file,
    checkpoint,
    create_campaign_file,
    read_header,
    read_point_arrays,
    spec_digest,
)

CHECKPOINT_SECONDS = 20.0
CHECKPOINT_POINTS = 2000  # results held in memory before a checkpoint, whatever the time


class SerialExecutor:
    """Runs each point at once in this process (returns completed futures)."""

    def submit(self, fn, *args, key=None):
        fut = cf.Future()
        try:
            fut.set_result(fn(*args))
        except BaseException as exc:  # surfaced by the runner
            fut.set_exception(exc)
        return fut

    def shutdown(self):
        pass


def _exit_with_parent(parent_pid: int) -> None:
    """Worker initializer: leave as soon as the runner is gone (even after SIGKILL), so that a
    killed campaign leaves no orphaned workers behind; ignore Ctrl-C, which the terminal sends
    to the whole process group: the runner stops the workers itself and reports once."""
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)
            time.sleep(0.5)

    threading.Thread(target=watch, daemon=True).start()


@contextlib.contextmanager
def _callers_script_hidden():
    """While a worker is spawned, the caller's ``__main__`` shows no script file: spawn would
    otherwise run a user's script again in every worker (``python study.py`` without an
    ``if __name__ == "__main__":`` guard re-ran its own sweep there and broke the pool).  The
    workers run cfdyn's functions only, so they need nothing of it; a module run with
    ``python -m`` is left alone (spawn does not run a ``__main__`` module again)."""
    main = sys.modules.get("__main__")
    hide = main is not None and getattr(main, "__spec__", None) is None and \
        hasattr(main, "__file__")
    if not hide:
        yield
        return
    path = main.__file__
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


class _QuietSpawnProcess(mp.context.SpawnProcess):
    """A spawned worker that starts with SIGINT ignored (``cfdyn.interrupts``), so that a
    Ctrl-C while it is still importing prints no traceback of its own, and without running
    the caller's script again (``_callers_script_hidden``)."""

    def start(self):
        with sigint_blocked(), _callers_script_hidden():
            super().start()


class _QuietSpawnContext(mp.context.SpawnContext):
    Process = _QuietSpawnProcess


class ProcessExecutor:
    """A pool of worker processes (spawned: safe with the progress thread of the parent).
    Tasks are chunks of up to ``points_per_task`` consecutive points of a lane: one round trip
    and one wake-up of this process per chunk (1.60 against 1.48 times faster for a
    1,000-point branch in 2 segments on 2 workers; the results are the same bit for bit)."""

    points_per_task = 8

    def __init__(self, workers: int):
        # After a SIGKILL of the runner, multiprocessing's resource tracker (a process of its
        # own, started with the pool's first semaphore) removes the semaphores and then warns
        # that it had to; the cleanup is what it is for, the warning is noise.  The filter is
        # given to the tracker alone: the environment is restored once the pool exists.
        previous = os.environ.get("PYTHONWARNINGS")
        os.environ["PYTHONWARNINGS"] = ",".join(
            w for w in (previous, "ignore:resource_tracker:UserWarning") if w)
        try:
            self.pool = self._make_pool(workers)
        finally:
            if previous is None:
                del os.environ["PYTHONWARNINGS"]
            else:
                os.environ["PYTHONWARNINGS"] = previous

    @staticmethod
    def _make_pool(workers: int):
        return cf.ProcessPoolExecutor(max_workers=workers, mp_context=_QuietSpawnContext(),
                                      initializer=_exit_with_parent,
                                      initargs=(os.getpid(),))

    def submit(self, fn, *args, key=None):
        return self.pool.submit(fn, *args)

    def shutdown(self):
        self.pool.shutdown(wait=True, cancel_futures=True)

    def terminate(self):
        """Stop at once (an interrupt): cancel what has not started, end the workers (their
        points are computed again on resume).  A worker that the pool was still spawning is
        ended too, and one still alive 5 s after SIGTERM is killed: the interpreter's exit
        joins every child process, so one left alive would hang the command after its
        message (seen once in a cold suite: no exit within 30 s of a SIGTERM)."""
        processes = self._workers()
        self.pool.shutdown(wait=False, cancel_futures=True)
        processes += [p for p in self._workers() if p not in processes]
        for proc in processes:
            proc.terminate()
        for proc in processes:
            proc.join(5)
            if proc.is_alive():
                proc.kill()
                proc.join(1)

    def _workers(self) -> list:
        return list((getattr(self.pool, "_processes", None) or {}).values())


def _task(spec, state: CampaignState, path: Path, b: int, i: int,
          fresh: bool = False) -> PointTask:
    """The task of point ``(b, i)``: on a continued branch it starts from the state its
    predecessor ended in, unless ``fresh`` (the first point of a segment, ``seams.py``)."""
    br = state.branches[b]
    values = {spec.axes[0].name: spec.axes[0].values[i]}
    if len(spec.axes) == 2:
        values[spec.axes[1].name] = spec.axes[1].values[br["index2"]]
    y0 = None
    if br["ic"] == 0 and not fresh:
        prev = previous_point(br, i, spec.axes[0].size)
        if prev is not None and state.status[b, prev] == STATUS_DONE:
            y0 = state.final_state(path, b, prev)
    return PointTask(b, i, br["index2"], values, y0, br["ic"])


def _n_states(spec) -> int:
    from ..models import get_model

    return get_model(spec.model).n_states


def new_campaign(path: Path, spec: CampaignSpec, spec_text: str | None = None,
                 command_line: list[str] | None = None) -> CampaignState:
    """A campaign not yet started (its file is created by ``run_campaign``)."""
    text = spec_text if spec_text is not None else spec.to_toml()
    # the transient rule travels as an attribute as well as in the spec: a spec file's own
    # text (a study's TOML) need not name it, and a file written before it has neither
    attrs = {**provenance(command_line), SETTLE_ATTR: int(spec.settle)}
    return CampaignState(text, spec, plan_branches(spec), _n_states(spec), attrs)


SETTLE_ATTR = "settle"  # 1: the points' transients end when settled, 0: fixed


class DamagedCampaign(ParameterError):
    """A campaign file that is not what cfdyn wrote: refused, and left as it is."""


def _check_layout(f, path: Path, spec, branches: list[dict]) -> None:
    """The file's branches and arrays match what its spec plans (a damaged file is refused
    before anything is read from it or written to it)."""
    for key, value in (("model", spec.model), ("name", spec.name)):
        if key in f.attrs and f.attrs[key] != value:
            raise DamagedCampaign(f"campaign file '{path}' was edited or damaged: its '{key}' "
                                  f"attribute is not the {key} of its spec; refused (the file is "
                                  "left as it is)")
    planned = plan_branches(spec)
    if branches != planned:
        raise DamagedCampaign(f"campaign file '{path}' is damaged: its {len(branches)} branches "
                              f"are not the {len(planned)} that its spec plans")
    n1 = spec.axes[0].size
    for axis in spec.axes:
        ds = f.get(f"axes/{axis.name}")
        if ds is None or ds.shape != (axis.size,):
            raise DamagedCampaign(f"campaign file '{path}' is damaged: axis '{axis.name}' does "
                                  f"not hold the {axis.size} values of its spec")
    for name in ("status", "final_state", "label", "reason"):
        ds = f.get(f"points/{name}")
        if ds is None or ds.shape[:2] != (len(planned), n1):
            raise DamagedCampaign(f"campaign file '{path}' is damaged: dataset 'points/{name}' "
                                  f"is missing or not of shape ({len(planned)}, {n1})")


def _read(path: Path, read):
    """``(spec_text, spec, branches, attrs, read(file))`` of a campaign file, with one-line
    errors for a missing, foreign, edited or damaged file; ``attrs`` without those the layout
    writes itself.  The file is only read."""
    import h5py

    path = Path(path)
    if not path.exists():
        raise ParameterError(f"campaign file '{path}': no such file")
    if path.is_dir():
        raise ParameterError(f"campaign file '{path}' is a folder: give an HDF5 file")
    try:
        with h5py.File(path, "r") as f:
            attrs, branches = read_header(f)
            text = attrs.get("spec")
            if not isinstance(text, str):
                raise DamagedCampaign(f"campaign file '{path}' is damaged: its 'spec' attribute "
                                      "is missing or not text")
            digest = attrs.get("spec_sha256")
            if digest is not None and digest != spec_digest(text):
                raise DamagedCampaign(
                    f"campaign file '{path}' was edited or damaged: its spec does not match "
                    "the checksum written with it; refused (the file is left as it is)")
            spec = spec_from_toml_text(text, f"{path} (stored spec)", stored=True)
            if SETTLE_ATTR in attrs:  # else a file before the settled transient: fixed
                spec = dataclasses.replace(spec, settle=bool(attrs[SETTLE_ATTR]))
            check_campaign_file(f, spec, branches)
            _check_layout(f, path, spec, branches)
            extra = read(f)
    except (OSError, KeyError, ValueError, TypeError, IndexError) as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f"campaign file '{path}' is not a readable cfdyn campaign: "
                             f"{' '.join(str(exc).split())[:200]}") from None
    kept = {k: v for k, v in attrs.items() if k not in ("spec", "model", "name",
                                                          "checkpoint_utc", "spec_sha256")}
    return text, spec, branches, kept, extra


def load_campaign(path: Path) -> CampaignState:
    """The state of a campaign file: statuses from the file, the journal's points applied."""

    def essentials(f):
        return (f["points/status"][()], f["points/final_state"].shape[2],
                f["points/reason"].dtype.kind != "S")

    path = Path(path)
    spec_text, spec, branches, attrs, (status, n_states, legacy) = _read(path, essentials)
    state = CampaignState(spec_text, spec, branches, n_states, attrs)
    state.status[...] = status
    for r in read_journal(path):
        state.apply(r)
    if legacy and state.done < state.total:
        raise ParameterError(
            f"campaign file '{path}' was written by an older cfdyn (variable-length strings) "
            "and cannot be continued: remove it and run the campaign again (reading it works)")
    return state


def read_campaign(path: Path) -> CampaignData:
    """Every array of a campaign file, with the journal of an unfinished run applied (for
    readers: figures, summaries; the runner never holds this)."""
    path = Path(path)
    spec_text, spec, branches, attrs, arrays = _read(path, read_point_arrays)
    data = CampaignData(spec_text, spec, branches, arrays, attrs)
    for r in read_journal(path):
        data.apply(r)
    return data


@dataclasses.dataclass
class _Lane:
    """Points of one branch that run one after the other: the whole branch, or one segment
    of it (``seams.py``) whose first point starts from rest (``fresh``)."""

    branch: int
    points: list[int]  # in visiting order
    fresh: bool = False

    def pending(self, state: CampaignState):
        """Its pending points in order, drawn lazily."""
        for i in self.points:
            if state.status[self.branch, i] == STATUS_PENDING:
                yield i


def unfinished(state: CampaignState) -> bool:
    """Points pending, or (a segmented campaign) seams not yet settled: ``run_campaign`` has
    work to do."""
    if state.done < state.total:
        return True
    return _has_seams(state.spec, state.branches) and not seams_settled(state.attrs)


def _has_seams(spec, branches: list[dict]) -> bool:
    """Whether ``plan_lanes`` gives a lane that starts at a seam (``_Lane.fresh``), without
    planning them: a branch that carries its state, cut into two pieces or more (``pieces``
    cuts every axis of two values or more into at least two for ``segments`` > 1)."""
    return spec.segments > 1 and spec.axes[0].size > 1 and any(
        _carries_state(spec, br) for br in branches)


def _carries_state(spec, branch: dict) -> bool:
    """Whether a branch's points start from their predecessors' states (then its segments
    meet at seams that are checked); limit searches and random starts carry nothing."""
    return spec.task == "orbit" and branch["ic"] == 0


def plan_lanes(spec, state: CampaignState) -> list[_Lane]:
    """Every branch cut into ``spec.segments`` pieces of its visiting order, of nearly equal
    work (``seams.point_costs``)."""
    n1 = spec.axes[0].size
    cost = point_costs(spec) if spec.segments > 1 else None
    lanes = []
    for b, br in enumerate(state.branches):
        for k, piece in enumerate(pieces(list(visiting_order(br, n1)), spec.segments, cost)):
            lanes.append(_Lane(b, piece, fresh=k > 0 and _carries_state(spec, br)))
    return lanes


def load_kernels(spec: CampaignSpec) -> None:
    """Compile (or load) the kernels once here, before workers start, so they share the cache."""
    try:
        system = point_system(spec, {a.name: a.values[0] for a in spec.axes})
    except Exception:
        return
    from ..response import advance

    advance(system, system.static_state.copy(), 0, 2, record=True,
            section=("ddelta", 0.0, -1), max_sections=1)
    if spec.lyapunov:
        from ..analysis.lyapunov import lyapunov_spectrum

        lyapunov_spectrum(system, 1, transient=0, periods=1)


def _default_executor(spec, workers, active: int):
    """With several workers and several active lanes: threads of this process for the points
    of a sweep or map (``thread_executor.py``: the kernels release the GIL, and no worker has
    to start, import cfdyn and load the kernels first), a pool of worker processes for limit
    searches (a search is long and much of it Python: it would hold the GIL, and an
    interrupted one would run on in its thread); else the serial executor.  The kernels are
    loaded (or compiled) here first, so that the workers share them (a pool's through the
    cache)."""
    workers = workers or min(2, os.cpu_count() or 1)
    if workers <= 1 or active <= 1:
        return SerialExecutor()
    load_kernels(spec)
    if spec.task == "orbit":
        from .thread_executor import ThreadExecutor

        return ThreadExecutor(min(workers, active))
    return ProcessExecutor(min(workers, active))


class _Writer:
    """The single writer's bookkeeping: each result journaled and taken in, checkpoints."""

    def __init__(self, path, data, progress, checkpoint_seconds):
        self.path, self.data, self.progress = path, data, progress
        self.every = checkpoint_seconds
        self.last = time.monotonic()

    def take(self, results: list[dict]) -> None:
        # an interrupt waits until the points are journaled (and a due checkpoint written):
        # one landing inside the journal's open() left an unclosed file and, with warnings as
        # errors, an "Exception ignored" report before the one line
        with deferred():
            append_journal_batch(self.path, results)  # one fsync for a task's points
            for r in results:
                self.data.apply(r)
            if (time.monotonic() - self.last > self.every
                    or len(self.data.pending) >= CHECKPOINT_POINTS):
                checkpoint(self.path, self.data)
                self.last = time.monotonic()
        if self.progress:
            self.progress(self.data.done, self.data.total)


def _submit(executor, point_spec, tag: str, tasks: list[PointTask]):
    """Hand ``tasks`` (one point, or consecutive points of a lane) to ``executor`` under their
    deterministic key ``cfdyn-<spec digest>-<branch>-<first point>[-<points>]-<start>``:
    ``<start>`` is "rest" or a hash of the first point's start state, so that a point computed
    again from another state (a segment's first point at its seam, a recomputed segment) is
    another task, and the same inputs give the same key (a resubmitted task is the same
    task)."""
    first = tasks[0]
    start = "rest"
    if first.y0 is not None:
        import hashlib

        start = hashlib.sha1(np.ascontiguousarray(first.y0, dtype=float).tobytes()).hexdigest()
    key = (f"cfdyn-{tag}-{first.branch}-{first.index}"
           + (f"-{len(tasks)}" if len(tasks) > 1 else "") + f"-{start[:12]}")
    try:
        if len(tasks) == 1:
            return executor.submit(compute_point, point_spec, first, key=key)
        return executor.submit(compute_points, point_spec, tasks, key=key)
    except cf.BrokenExecutor as exc:  # the pool broke before the future that says so
        raise _broken(exc) from None


def _submission(spec, data):
    """``(point spec, key tag)`` for ``_submit``: a point needs the spec's settings, not the
    axes (its values travel in its task: without them every submission pickles a few bytes
    instead of the whole axis); the tag is the campaign's digest."""
    from .spec import for_points

    # the transient rule is part of what a point computes, and a study's text need not say it
    tag = spec_digest(f"{data.spec_text}\nsettle = {int(spec.settle)}")[:16]
    return dataclasses.replace(for_points(spec), axes=()), tag


def _drive(spec, data, path, executor, lanes: list[_Lane], writer: _Writer):
    """Hand out points (one in flight per lane), journal each result, checkpoint."""
    point_spec, tag = _submission(spec, data)
    # a limit search takes seconds: one a task balances the load and loses least on Ctrl-C
    per_task = 1 if spec.task == "limit" else max(1, int(getattr(executor, "points_per_task",
                                                                 1)))
    n1 = spec.axes[0].size
    queues = [lane.pending(data) for lane in lanes]
    upcoming = [next(q, None) for q in queues]
    in_flight: dict[cf.Future, int] = {}
    while True:
        busy = set(in_flight.values())
        for k, i in enumerate(upcoming):
            if i is None or k in busy:
                continue
            lane = lanes[k]
            b = lane.branch
            tasks = [_task(spec, data, path, b, i, fresh=lane.fresh and i == lane.points[0])]
            nxt = next(queues[k], None)
            # a chunk: the next pending points of the lane that follow on from each other
            # (the worker carries the state along, compute_points)
            while len(tasks) < per_task and nxt is not None and (
                    data.branches[b]["ic"] > 0
                    or previous_point(data.branches[b], nxt, n1) == tasks[-1].index):
                tasks.append(_task(spec, data, path, b, nxt))
                nxt = next(queues[k], None)
            upcoming[k] = nxt
            in_flight[_submit(executor, point_spec, tag, tasks)] = k
        if not in_flight:
            break
        finished = _wait(executor, in_flight)
        for fut in finished:
            in_flight.pop(fut)
            result = _result(fut)
            writer.take(result if isinstance(result, list) else [result])


HEALTH_SECONDS = 5.0  # how often a waiting runner asks the executor whether it is still there


def _wait(executor, futures) -> set:
    """The futures of ``futures`` that are done, waiting for at least one; an executor with a
    ``check()`` (a Dask cluster) is asked every ``HEALTH_SECONDS`` whether it is still there
    (a scheduler without workers would otherwise be waited for forever)."""
    check = getattr(executor, "check", None)
    while True:
        interrupts.check()  # also one that a C callback swallowed (``cfdyn.interrupts``)
        finished, _ = cf.wait(futures, timeout=HEALTH_SECONDS if check else None,
                              return_when=cf.FIRST_COMPLETED)
        if finished:
            return finished
        check()


def _result(fut):
    """A point's result; a pool that broke under it (a worker killed by the system, out of
    memory) is the executor's fault, not the point's: ``ExecutorLost``."""
    try:
        return fut.result()
    except cf.BrokenExecutor as exc:
        raise _broken(exc) from None


def _broken(exc) -> ExecutorLost:
    return ExecutorLost(f"the worker processes stopped unexpectedly ({exc})")


def _check_seams(spec, data, path, executor, lanes: list[_Lane], writer: _Writer) -> None:
    """Check every seam between the segments of a branch (``seams.py``): the first point of
    a segment computed again from the state the previous segment ended in must settle onto
    the same attractor as its fresh start; where it does not, the segment is recomputed from
    the carried state (its first point the check's result).  The checks of a round run in
    parallel, but along a branch only the first failed seam is acted on; the checks after it
    are repeated once that segment is recomputed, so every seam is judged against the final
    state of the segment before it, in branch order.  That makes the outcome deterministic,
    and a resumed run ends as an uninterrupted one: seams already resolved pass at once."""
    by_branch: dict[int, list[_Lane]] = {}
    for lane in lanes:
        by_branch.setdefault(lane.branch, []).append(lane)
    todo = [(b, k) for b, ls in by_branch.items() for k in range(1, len(ls)) if ls[k].fresh]
    point_spec, tag = _submission(spec, data)
    while todo:
        checks = {}
        for b, k in todo:
            before, first = by_branch[b][k - 1].points[-1], by_branch[b][k].points[0]
            if data.status[b, before] != STATUS_DONE:
                continue  # the sequential branch restarts from rest there too: no seam
            task = _task(spec, data, path, b, first)
            checks[_submit(executor, point_spec, tag, [task])] = (b, k)
        carried = {}
        while len(carried) < len(checks):
            for f in _wait(executor, [f for f in checks if checks[f] not in carried]):
                carried[checks[f]] = _result(f)
        redo, again = [], set()
        for b in sorted({b for b, _ in carried}):
            ks = sorted(k for bb, k in carried if bb == b)
            for n, k in enumerate(ks):
                lane = by_branch[b][k]
                r = carried[(b, k)]
                ok, why = same_attractor(data.point_result(path, b, lane.points[0]), r,
                                         spec.tol)
                seam = {"kind": "seam", "branch": b, "index": lane.points[0], "passed": ok,
                        "why": why}
                if ok:
                    writer.take([seam])
                    continue
                # hysteresis: the fresh start settled elsewhere.  The segment as the
                # sequential branch computes it, from the carried state; the failure is
                # journaled, then the segment's other points are made pending, so that a kill
                # in between leaves nothing of the old segment that a resume would keep
                writer.take([seam] + [
                    {"branch": b, "index": i, "index2": data.branches[b]["index2"],
                     "status": STATUS_PENDING, "reason": "", "final_state": None}
                    for i in lane.points[1:]] + [r])
                redo.append((b, k))
                again.update((b, j) for j in ks[n + 1:])
                break
        if redo:
            _drive(spec, data, path, executor,
                   [_Lane(b, by_branch[b][k].points) for b, k in redo], writer)
        todo = sorted(again | {(b, k + 1) for b, k in redo if k + 1 < len(by_branch[b])})


def run_campaign(path: str | Path, data: CampaignData, workers: int | None = None,
                 progress: Callable[[int, int], None] | None = None,
                 executor=None, checkpoint_seconds: float = CHECKPOINT_SECONDS) -> CampaignState:
    """Compute every pending point of ``data``, writing ``path`` as the single writer.

    Finished points go to the journal at once and into the file at checkpoints (every
    ``checkpoint_seconds`` or ``CHECKPOINT_POINTS`` points, and at the end)."""
    path = Path(path)
    spec = data.spec
    with WriterLock(path):
        interrupted, lost, seamed = False, None, False
        owned = executor is None  # an executor handed in is the caller's to shut down
        try:  # an interrupt saves what is done and names `campaign resume`
            with deferred():  # one while the file is made waits until it is complete
                for stale in path.parent.glob(path.name + ".tmp*"):
                    stale.unlink()  # left by a run killed while it was writing a checkpoint
                if not path.exists():
                    path.parent.mkdir(parents=True, exist_ok=True)
                    create_campaign_file(path, data)
                lanes = plan_lanes(spec, data)
                active = [next(lane.pending(data), None) is not None for lane in lanes]
                seamed = any(lane.fresh for lane in lanes) and not seams_settled(data.attrs)
                if seamed:  # not finished before the seam phase is (a kill before: a resume)
                    data.attrs["seams"] = seam_log(data.attrs.get("seams"), spec,
                                                   data.branches, settled=False)
            if executor is None:
                # the seam phase checks one seam of every fresh lane at a time
                executor = _default_executor(spec, workers, sum(active) + (
                    sum(lane.fresh for lane in lanes) if seamed else 0))
            elif hasattr(executor, "warm_up") and (any(active) or seamed):
                executor.warm_up(load_kernels, spec)  # once per worker, not once per task
            if progress:
                progress(data.done, data.total)
            writer = _Writer(path, data, progress, checkpoint_seconds)
            _drive(spec, data, path, executor, lanes, writer)
            if seamed:
                _check_seams(spec, data, path, executor, lanes, writer)
                data.attrs["seams"] = seam_log(data.attrs.get("seams"), spec, data.branches,
                                               settled=True)
        except KeyboardInterrupt:  # Ctrl-C, or SIGTERM turned into it by the CLI
            interrupted = True
        except ExecutorLost as exc:  # the executor failed, not a point: nothing is lost
            lost = exc
        finally:
            stopped = interrupted or lost is not None
            try:
                with deferred():  # a second Ctrl-C waits until the workers are stopped
                    if executor is not None and (owned or stopped):
                        if stopped and hasattr(executor, "terminate"):
                            executor.terminate()
                        else:
                            executor.shutdown()
            except KeyboardInterrupt:  # ... and then still saves what is done
                interrupted = True
        try:
            with deferred():  # what is done is saved whole, whatever arrives meanwhile
                if data.pending or seamed:
                    checkpoint(path, data)
        except KeyboardInterrupt:
            interrupted = True
        resume = (f"{data.done} of {data.total} points are done and saved in {path}; "
                  f"continue with `cfdyn campaign resume {path}`")
        if interrupted:
            raise Interrupted(f"interrupted: {resume}", kept=True)
        if lost is not None:
            raise ExecutorLost(f"{lost}: {resume}") from None
        if data.done == data.total:
            jp = journal_path(path)
            if jp.exists():
                jp.unlink()
    return data
