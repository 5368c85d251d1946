"""Where search batches run: in-process, local processes, or a Dask cluster.

Every executor offers the same three operations (the concurrent.futures shape): ``submit(fn,
arg) -> future``, ``as_completed(futures)`` and ``close(cancel=...)``. Work is split by seed
upstream (:mod:`attsync_verify.search` fixes every batch before anything runs), so the
executor and the number of workers decide only *where* a batch runs, never *what* it computes.

``dask.distributed`` is optional (``pip install attsync-verify[dask]``); it is imported only
when a Dask executor is opened.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import signal
import sys
from typing import Any, Callable, Iterable

from .errors import ConfigError

__all__ = ["EXECUTORS", "open_executor", "InlineExecutor", "LocalExecutor", "DaskExecutor"]

EXECUTORS = ("inline", "local", "dask")


def _local_threads(workers: int) -> int:
    return max(1, (os.cpu_count() or 1) // workers)


def _worker_init(threads: int) -> None:
    """Worker initializer: Ctrl-C is handled by the parent only, and the compiled time loop
    (which shares a batch among ``NUMBA_NUM_THREADS`` threads) gets ``cpu_count // workers``
    threads so that workers do not oversubscribe the cores. Results do not depend on it: each
    run of a batch is integrated by one thread."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if "numba" not in sys.modules and "NUMBA_NUM_THREADS" not in os.environ:
        os.environ["NUMBA_NUM_THREADS"] = str(threads)


class _Deferred:
    """A future that runs its call when its result is first asked for (so results stream)."""

    def __init__(self, fn: Callable, arg: Any) -> None:
        self._call = (fn, arg)
        self._done = False
        self._value: Any = None

    def result(self) -> Any:
        if not self._done:
            fn, arg = self._call
            self._value, self._done = fn(arg), True
        return self._value


class InlineExecutor:
    """Runs each batch in the calling process, one at a time as results are consumed
    (sections, claims, debugging)."""

    kind = "inline"
    workers = 1
    threads_per_worker = None

    def submit(self, fn: Callable, arg: Any) -> _Deferred:
        return _Deferred(fn, arg)

    def as_completed(self, futures: Iterable) -> Iterable:
        return iter(list(futures))

    def close(self, *, cancel: bool = False) -> None:
        pass


class LocalExecutor:
    """A ``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes.

    Workers are started with ``spawn``: forking a parent whose compiled time loop already
    runs an OpenMP thread pool (numba's threading layer) is unsafe and aborts the child.
    """

    kind = "local"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.threads_per_worker = _local_threads(workers)
        self._pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                                            initargs=(self.threads_per_worker,), mp_context=mp.get_context("spawn"))

    def submit(self, fn: Callable, arg: Any) -> cf.Future:
        return self._pool.submit(fn, arg)

    def as_completed(self, futures: Iterable) -> Iterable:
        return cf.as_completed(list(futures))

    def close(self, *, cancel: bool = False) -> None:
        if cancel:
            procs = list(getattr(self._pool, "_processes", {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:  # our own worker processes, by handle: stop the batches they are running
                if p.is_alive():
                    p.terminate()
            for p in procs:
                p.join(timeout=5)
        else:
            self._pool.shutdown(wait=True)


class DaskExecutor:
    """A ``dask.distributed.Client``: on ``scheduler`` if given, else on a LocalCluster that it
    starts on loopback (``workers`` single-threaded worker processes) and stops on close."""

    kind = "dask"

    def __init__(self, workers: int, scheduler: str | None = None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - depends on the environment
            raise ConfigError("--executor dask needs dask.distributed: pip install 'attsync-verify[dask]'") from None
        self.workers = workers
        self._cluster = None
        self.threads_per_worker = _local_threads(workers) if scheduler is None else None
        if scheduler is None:
            env = {} if "NUMBA_NUM_THREADS" in os.environ else {"NUMBA_NUM_THREADS": str(self.threads_per_worker)}
            self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                         dashboard_address=None, env=env)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise ConfigError(f"cannot connect to the Dask scheduler {scheduler!r}: {exc}") from None

    def submit(self, fn: Callable, arg: Any):
        return self._client.submit(fn, arg, pure=False)

    def as_completed(self, futures: Iterable) -> Iterable:
        from distributed import as_completed

        return as_completed(list(futures))

    def close(self, *, cancel: bool = False) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def open_executor(kind: str, *, workers: int = 1, scheduler: str | None = None):
    """Open an executor by name: ``inline``, ``local`` (processes) or ``dask``.

    Raises
    ------
    ConfigError
        for an unknown kind, ``workers < 1``, a scheduler without ``dask``, or an unreachable scheduler.
    """
    if kind not in EXECUTORS:
        raise ConfigError(f"executor must be one of {', '.join(EXECUTORS)}, got {kind!r}")
    if not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be a positive integer, got {workers!r}")
    if scheduler is not None and kind != "dask":
        raise ConfigError(f"--scheduler {scheduler!r} needs --executor dask (got {kind!r})")
    if kind == "inline":
        return InlineExecutor()
    if kind == "local":
        return LocalExecutor(workers)
    return DaskExecutor(workers, scheduler)
