"""Ensembles of passages: seeds, executors, the on-disk store and resumption.

Every passage ``n`` of an ensemble with root seed ``s`` draws its roughness from the n-th child
of ``numpy.random.SeedSequence(s).spawn(...)`` (spawn key ``(n,)``), so a passage's result does
not depend on the number of passages, on the order in which workers finish, or on the
executor. Passages are run through any :class:`concurrent.futures.Executor`: a process pool
(default, ``spawn`` start method, BLAS limited to one thread per worker), a Dask
``LocalCluster`` or a remote scheduler through ``distributed.Client.get_executor()`` (the same
code path on a laptop and on a cluster). Each finished passage is written at once by the parent
process (atomic npz, :func:`validation.records.save_record`); a run interrupted at any point
resumes with the passages found on disk, nothing recomputed.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import sys
import time
import zipfile
from collections.abc import Iterable, Iterator, Mapping
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, ParamSpec, TypeVar

import numpy as np

from frequency import outputs
from frequency.formatting import plural
from frequency.status import status, tqdm_disable
from validation.records import PassageRecord, load_record, save_record

_P = ParamSpec("_P")
_T = TypeVar("_T")
#: ``task(index, seed) -> PassageRecord``, picklable
Task = Callable[[int, int], PassageRecord]

__all__ = ["passage_seed", "passage_seeds", "EnsembleStore", "EnsembleRun", "make_executor",
           "run_ensemble", "run_ensembles", "fingerprint", "BLAS_ENV",
           "SCHEDULER_CONNECT_TIMEOUT", "SchedulerUnreachable"]

#: seconds to wait for a Dask scheduler at ``--scheduler`` before failing (Dask's default: 30)
SCHEDULER_CONNECT_TIMEOUT = 5.0


class SchedulerUnreachable(ValueError):
    """No Dask scheduler answered at the ``--scheduler`` address."""


#: environment variables limiting BLAS/OpenMP pools to one thread in each worker
BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "VECLIB_MAXIMUM_THREADS": "1", "NUMEXPR_NUM_THREADS": "1"}


def passage_seed(root: int, index: int) -> int:
    """Integer seed of passage ``index``: 64 bits of ``SeedSequence(root).spawn(...)[index]``."""
    child = np.random.SeedSequence(int(root), spawn_key=(int(index),))
    return int(child.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def passage_seeds(root: int, n: int) -> list[int]:
    """Seeds of passages 0..n-1, equal to those of ``SeedSequence(root).spawn(n)``."""
    kids = np.random.SeedSequence(int(root)).spawn(int(n))
    return [int(k.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)) for k in kids]


def fingerprint(obj: object) -> str:
    """Short stable hash of a JSON-able description of an ensemble [-]."""
    text = json.dumps(obj, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _intact(path: Path) -> bool:
    """True if ``path`` is a complete zip archive whose members pass their CRC check."""
    try:
        with zipfile.ZipFile(path) as zf:
            return zf.testzip() is None and bool(zf.namelist())
    except (zipfile.BadZipFile, OSError, EOFError):
        return False


class EnsembleStore:
    """Directory of passage files ``p00000.npz`` with a ``manifest.json``.

    Parameters
    ----------
    root : path
        Directory of this ensemble.
    description : dict
        JSON-able description (scenario, contact, defects, engine); its fingerprint is stored and
        checked, so that passages of different configurations are never mixed.
    """

    def __init__(self, root: str | Path, description: dict) -> None:
        self.root = Path(root)
        self.description = description
        self.key = fingerprint(description)
        self.root.mkdir(parents=True, exist_ok=True)
        man = self.root / "manifest.json"
        if man.exists():
            old = json.loads(man.read_text())
            if old.get("fingerprint") != self.key:
                raise ValueError(
                    f"{self.root} holds passages of another configuration (fingerprint "
                    f"{old.get('fingerprint')} != {self.key}); use another output directory or "
                    "--fresh")
        else:
            tmp = man.with_suffix(".tmp")
            tmp.write_text(outputs.dumps({"schema_version": outputs.SCHEMA_VERSION,
                                          "fingerprint": self.key,
                                          "description": description}))
            os.replace(tmp, man)

    def path(self, index: int) -> Path:
        """File of passage ``index``."""
        return self.root / f"p{int(index):05d}.npz"

    def done(self) -> set[int]:
        """Indices of the intact passages on disk.

        A passage file that is not a complete archive (a disk filled up, a copy cut short: every
        member's CRC is checked) is removed with a warning, so that it is computed again; temporary
        files left by an interrupted writer are removed.
        """
        for stray in self.root.glob(".p[0-9]*.tmp.npz"):
            stray.unlink(missing_ok=True)
        out = set()
        for p in self.root.glob("p[0-9]*.npz"):
            if _intact(p):
                out.add(int(p.stem[1:]))
            else:
                print(f"warning: passage file {p} is corrupt or truncated; it is computed again",
                      file=sys.stderr)
                p.unlink(missing_ok=True)
        return out

    def save(self, rec: PassageRecord) -> Path:
        """Write one passage (atomically)."""
        return save_record(rec, self.path(rec.index))

    def load(self, indices: Iterable[int]) -> list[PassageRecord]:
        """Read passages ``indices`` (sorted)."""
        return [load_record(self.path(i)) for i in sorted(indices)]


@dataclass
class EnsembleRun:
    """Outcome of :func:`run_ensemble`.

    Attributes
    ----------
    records : list of PassageRecord
        Passages 0..n-1 that exist, in index order.
    computed, reused : list of int
        Indices computed by this call and found on disk.
    failed : dict
        index -> error message.
    wall : float
        Wall time of this call [s].
    executor : str
        Kind of executor used.
    """

    records: list[PassageRecord]
    computed: list[int]
    reused: list[int]
    failed: dict[int, str] = field(default_factory=dict)
    wall: float = 0.0
    executor: str = "process"


@contextlib.contextmanager
def _blas_single_thread() -> Iterator[None]:
    old = {k: os.environ.get(k) for k in BLAS_ENV}
    os.environ.update(BLAS_ENV)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def make_executor(kind: str = "process", workers: int | None = None,
                  scheduler: str | None = None) -> Iterator[tuple[Executor, str]]:
    """Context manager yielding ``(executor, label)``.

    Parameters
    ----------
    kind : {"process", "dask", "serial"}
        Process pool (spawn, one BLAS thread per worker), Dask ``LocalCluster`` (processes,
        one thread each), or in-process serial execution.
    workers : int, optional
        Number of workers (default: the number of CPUs).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); implies ``kind="dask"``.

    Raises
    ------
    SchedulerUnreachable
        No scheduler answered at ``scheduler`` within :data:`SCHEDULER_CONNECT_TIMEOUT`.
    """
    import multiprocessing as mp

    n = workers or os.cpu_count() or 1
    if scheduler:
        from distributed import Client

        try:
            client = Client(scheduler, timeout=SCHEDULER_CONNECT_TIMEOUT)
        except OSError:  # refused, no route, no such host: after the timeout, not Dask's 30 s
            raise SchedulerUnreachable(
                f"--scheduler {scheduler}: no Dask scheduler answered within "
                f"{SCHEDULER_CONNECT_TIMEOUT:g} s (is `dask scheduler` running there, the port "
                "open?)") from None
        try:
            yield client.get_executor(), f"dask:{scheduler}"
        finally:
            client.close()
    elif kind == "dask":
        from distributed import Client, LocalCluster

        with _blas_single_thread():
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
        client = Client(cluster)
        try:
            yield client.get_executor(), f"dask-local:{n}"
        finally:
            client.close()
            cluster.close()
    elif kind == "serial":
        yield _SerialExecutor(), "serial"
    elif kind == "process":
        with _blas_single_thread():
            ex = ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn"),
                                     initializer=_worker_init)
            try:
                yield ex, f"process:{n}"
            except BaseException:  # Ctrl-C, SIGTERM, an error: no worker outlives the run
                _terminate_workers(ex)
                raise
            finally:
                ex.shutdown(wait=True, cancel_futures=True)
    else:
        raise ValueError(f"unknown executor kind {kind!r} (process, dask or serial)")


def _terminate_workers(ex: ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes (running passages are abandoned, not waited for).

    ``ProcessPoolExecutor.shutdown`` waits for running tasks; Python 3.14 adds
    ``terminate_workers()`` for this, on 3.11-3.13 the pool's process table is the only handle.
    """
    for proc in list((getattr(ex, "_processes", None) or {}).values()):
        proc.terminate()


def _worker_init() -> None:
    os.environ.update(BLAS_ENV)
    # Ctrl-C reaches the whole process group: only the parent acts on it (it terminates the
    # workers), so that no worker prints a KeyboardInterrupt traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _SerialExecutor(Executor):
    """Runs each task at submission (debugging, tiny ensembles)."""

    def submit(self, fn: Callable[_P, _T], /, *args: _P.args, **kwargs: _P.kwargs
               ) -> Future[_T]:
        fut: Future[_T] = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            fut.set_exception(exc)
        return fut


def _run_task(task: Task, index: int, seed: int) -> PassageRecord:
    t0 = time.perf_counter()
    rec = task(index, seed)
    rec.info["wall_passage"] = time.perf_counter() - t0
    return rec


def run_ensemble(task: Task, n: int, seed: int,
                 store: EnsembleStore, executor: Executor | None = None,
                 kind: str = "process", workers: int | None = None, scheduler: str | None = None,
                 progress: bool = True, desc: str = "passages") -> EnsembleRun:
    """Run (or resume) passages 0..n-1 and return all of them.

    Parameters
    ----------
    task : callable
        Picklable ``task(index, seed) -> PassageRecord`` (e.g. a ``functools.partial`` of
        :func:`validation.passages.td_passage`).
    n : int
        Number of passages [-].
    seed : int
        Root seed of the ``SeedSequence`` [-].
    store : EnsembleStore
        Where passages are written as they finish and found again on resumption.
    executor : Executor, optional
        A ready executor; otherwise one is made from ``kind``, ``workers``, ``scheduler``.
    progress : bool
        tqdm progress bar.
    desc : str
        Progress-bar label.
    """
    return run_ensembles({"_": (task, n, seed, store)}, executor, kind, workers, scheduler,
                         progress, desc)["_"]


def run_ensembles(specs: Mapping[str, tuple[Task, int, int, EnsembleStore]],
                  executor: Executor | None = None, kind: str = "process",
                  workers: int | None = None, scheduler: str | None = None,
                  progress: bool = True, desc: str = "passages") -> dict[str, EnsembleRun]:
    """Run several ensembles through one executor at once (no idle workers between them).

    Parameters
    ----------
    specs : dict
        key -> ``(task, n, seed, store)`` as for :func:`run_ensemble`.
    executor, kind, workers, scheduler, progress, desc
        As for :func:`run_ensemble`.

    Returns
    -------
    dict
        key -> :class:`EnsembleRun`.
    """
    t0 = time.perf_counter()
    plan = {}
    total = todo_count = 0
    for key, (task, n, seed, store) in specs.items():
        seeds = passage_seeds(seed, n)
        have = store.done()
        todo = [i for i in range(n) if i not in have]
        plan[key] = (task, n, seeds, store, have, todo)
        total += n
        todo_count += len(todo)
    computed: dict[str, list[int]] = {k: [] for k in specs}
    failed: dict[str, dict[int, str]] = {k: {} for k in specs}
    label = "none"
    if todo_count:
        ctx = contextlib.nullcontext((executor, "given")) if executor is not None else \
            make_executor(kind, workers, scheduler)
        bar = None
        if progress:
            from tqdm import tqdm

            status(f"{desc}: {plural(todo_count, 'passage')} to run"
                   + (f", {total - todo_count} stored ones reused" if total > todo_count else ""))
            # a bar on a terminal; in a log (no terminal) a status line per tenth instead
            bar = tqdm(total=total, initial=total - todo_count, desc=desc, unit="passage",
                       disable=tqdm_disable(progress))
        step, done = max(1, todo_count // 10), 0
        with ctx as (ex, label):
            futs = {}
            for key, (task, n, seeds, store, have, todo) in plan.items():
                for i in todo:
                    futs[ex.submit(_run_task, task, i, seeds[i])] = (key, i)
            for fut in as_completed(futs):
                key, i = futs[fut]
                try:
                    rec = fut.result()
                except Exception as exc:  # noqa: BLE001 - reported, other passages go on
                    failed[key][i] = f"{type(exc).__name__}: {exc}"
                else:
                    plan[key][3].save(rec)
                    computed[key].append(i)
                done += 1
                if bar is not None:
                    bar.update(1)
                    if bar.disable and (done % step == 0 or done == todo_count):
                        status(f"{desc}: {done} of {todo_count} run")
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    out = {}
    for key, (task, n, seeds, store, have, todo) in plan.items():
        reused = sorted(have & set(range(n)))
        ok = sorted(set(reused) | set(computed[key]))
        out[key] = EnsembleRun(records=store.load(ok), computed=sorted(computed[key]),
                               reused=reused, failed=failed[key], wall=wall, executor=label)
    return out
