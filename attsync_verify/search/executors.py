"""Where search batches run (in-process, local processes, a Dask cluster), and the driver
:func:`run_search` that streams their results to ``results.jsonl``, resumes and writes cases.

Every executor offers the same three operations (the concurrent.futures shape): ``submit(fn,
arg) -> future``, ``as_completed(futures)`` and ``close(cancel=...)``. Work is split by seed
upstream (:mod:`attsync_verify.search.space` fixes every batch before anything runs), so the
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
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from ..errors import ConfigError
from .cases import CASE_KIND, case_label, make_case
from .runs import (
    CASES_DIR,
    CONFIG_FILE,
    RESULTS_FILE,
    BatchResult,
    FamilyCounts,
    Row,
    RunRow,
    row_from_json,
    run_batch,
    summarize,
    with_batch,
)
from .space import SearchConfig, build_payload, check_search_memory, plan_batches

__all__ = ["EXECUTORS", "die_with_parent", "open_executor", "InlineExecutor", "LocalExecutor", "DaskExecutor",
           "Executor", "run_search", "run_optimize", "SearchOutcome", "BestRun"]

EXECUTORS = ("inline", "local", "dask")


def _local_threads(workers: int) -> int:
    return max(1, (os.cpu_count() or 1) // workers)


#: prctl(2) option: the signal the kernel sends this process when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int, *, poll: float = 1.0) -> None:
    """Make the calling worker process end when its parent (process id ``parent``) dies.

    On Linux the kernel is asked (``prctl(PR_SET_PDEATHSIG, SIGKILL)`` through ctypes) to kill this
    process when the parent goes, even a parent killed with SIGKILL and even while this worker runs
    compiled code that holds the GIL. If the parent died before the request took effect, the worker
    exits at once. Everywhere, a daemon thread also checks ``os.getppid()`` every ``poll`` seconds
    and exits when the worker has been re-parented (the fallback off Linux). The kernel signal
    follows the *thread* that started the worker: pools here are created and fed from the caller's
    main thread, which lives as long as the parent.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no usable libc: the thread below still watches
            pass
    if os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(poll)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="attsync-parent-watch", daemon=True).start()


def _worker_init(threads: int, parent: int | None = None) -> None:
    """Worker initializer: the worker dies with its parent (:func:`die_with_parent`), Ctrl-C is
    handled by the parent only, and the compiled time loop
    (which shares a batch among ``NUMBA_NUM_THREADS`` threads) gets ``cpu_count // workers``
    threads so that workers do not oversubscribe the cores. Results do not depend on it: each
    run of a batch is integrated by one thread."""
    if parent is not None:
        die_with_parent(parent)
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
    runs an OpenMP thread pool (numba's threading layer) is unsafe and aborts the child. They
    die with this process (:func:`die_with_parent`), so a parent killed with SIGKILL leaves no
    orphaned worker behind.
    """

    kind = "local"

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.threads_per_worker = _local_threads(workers)
        self._pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                                            initargs=(self.threads_per_worker, os.getpid()),
                                            mp_context=mp.get_context("spawn"))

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

    def submit(self, fn: Callable, arg: Any) -> Any:
        return self._client.submit(fn, arg, pure=False)

    def as_completed(self, futures: Iterable) -> Iterable:
        from distributed import as_completed

        return as_completed(list(futures))

    # ``cancel`` belongs to the executors' one interface; closing the client cancels pending work either way
    def close(self, *, cancel: bool = False) -> None:  # noqa: ARG002  (see the line above)
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


Executor = InlineExecutor | LocalExecutor | DaskExecutor


def open_executor(kind: str, *, workers: int = 1, scheduler: str | None = None) -> Executor:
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


# --------------------------------------------------------------------------------------
# The driver: fixed batches -> executor -> results.jsonl (one flushed line per run), cases
# --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class BestRun:
    """The best run of an optimization on one graph: its index, the objective's value, the runs evaluated."""

    index: int
    fun: float
    evaluations: int


@dataclass(frozen=True)
class SearchOutcome:
    """What :func:`run_search` returns: results (rows) sorted by index, the summary, whether it was
    interrupted, the output directory and the case files written; ``best`` per graph for the optimizer."""

    config: SearchConfig
    results: list[Row]
    summary: dict[str, FamilyCounts]
    interrupted: bool
    out_dir: str | None
    cases: list[str]
    seconds: float
    new_runs: int
    best: Mapping[str, BestRun] | None = None
    #: On resume: lines whose case file was missing or did not match (those runs were re-run), and case
    #: files that no line commits (orphans of a crash, left in place; a re-run rewrites its own).
    redone: tuple[int, ...] = ()
    orphans: tuple[str, ...] = ()


def case_name(line: RunRow) -> str:
    """The case file of a non-synchronizing run, relative to ``cases/``."""
    return f"{case_label(line)}-{line.graph.replace(':', '_')}-{line.index:06d}.json"


def _case_matches(path: Path, line: RunRow) -> bool:
    """The committed case of ``line`` exists, parses and names the same run."""
    import json

    try:
        case = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if not isinstance(case, dict) or case.get("kind") != CASE_KIND or not isinstance(case.get("expected"), dict):
        return False
    return json.dumps(case["expected"].get("classification"), sort_keys=True) == \
        json.dumps(line.classification.to_json(), sort_keys=True)


def _check_cases(d: Path, done: list[Row]) -> tuple[list[Row], tuple[int, ...], tuple[str, ...]]:
    """The line is the commit record: keep a non-synchronizing line only when its case file exists and
    matches (else its run is redone); list case files no line commits (orphans of a crash)."""
    keep, redone, named = [], [], set()
    for row in done:
        if isinstance(row, RunRow) and row.classification.non_synchronizing:
            name = case_name(row)
            if not _case_matches(d / CASES_DIR / name, row):
                redone.append(row.index)
                continue
            named.add(name)
        keep.append(row)
    cases = d / CASES_DIR
    orphans = tuple(sorted(p.name for p in cases.glob("*.json") if p.name not in named)) if cases.is_dir() else ()
    return keep, tuple(redone), orphans


def _read_done(path: Path, config: SearchConfig) -> list[Row]:
    import json

    done: dict[int, Row] = {}
    if not path.exists():
        return []
    for raw in path.read_text(encoding="utf-8").splitlines():
        try:
            row = row_from_json(json.loads(raw))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError):
            continue  # a line cut short by an interruption: that run is redone (so is a failed batch)
        k = row.index
        if isinstance(k, int) and 0 <= k < config.samples and k not in done and isinstance(row, RunRow):
            done[k] = row
    return list(done.values())


def _prepare_dir(out_dir: str | Path, config: SearchConfig,
                 resume: bool) -> tuple[Path, list[Row], tuple[tuple[int, ...], tuple[str, ...]]]:
    """The output directory, the committed rows, and on resume (runs redone, orphan case files)."""
    import json
    from pathlib import Path

    from .._version import __version__
    from ..io import dumps, write_atomic

    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise ConfigError(f"--out {str(d)!r} is not a directory")
    results, cfg_path = d / RESULTS_FILE, d / CONFIG_FILE
    if resume:
        if not cfg_path.exists():
            raise ConfigError(f"--resume: {str(cfg_path)!r} does not exist (nothing to resume)")
        try:
            saved = json.loads(cfg_path.read_text(encoding="utf-8"))["config"]
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ConfigError(f"--resume: cannot read {str(cfg_path)!r}: {exc}") from None
        mine = json.loads(dumps(config.as_dict()))
        diff = sorted(k for k in set(saved) | set(mine) if saved.get(k) != mine.get(k))
        if diff:
            raise ConfigError(f"--resume: {str(cfg_path)!r} was written by a different search "
                              f"(differs in {', '.join(diff)}: saved {[saved.get(k) for k in diff]!r})")
        done, redone, orphans = _check_cases(d, _read_done(results, config))
        write_atomic(results, "".join(dumps(x.to_json()) + "\n" for x in done))  # drops a half-written last line
        return d, done, (redone, orphans)
    if results.exists() and results.stat().st_size > 0:
        raise ConfigError(f"{str(results)!r} already holds results; use --resume or another --out")
    d.mkdir(parents=True, exist_ok=True)
    write_atomic(cfg_path, dumps({"schema_version": 1, "version": __version__, "config": config.as_dict()}, indent=1))
    write_atomic(results, "")
    return d, [], ((), ())


class _Stream:
    """One search's executor and results file. ``write`` streams a line (one flushed JSONL
    line, and a replayable case file for a non-synchronizing run); leaving the ``with`` block
    closes both, and a Ctrl-C inside it cancels pending work of an executor opened here and
    sets ``interrupted`` instead of propagating (the caller returns the summary so far)."""

    def __init__(self, config: SearchConfig, d: Path | None, executor: str | Executor, workers: int,
                 scheduler: str | None) -> None:
        self.config, self.d = config, d
        self.own = isinstance(executor, str)
        self.fh = open(d / RESULTS_FILE, "a", encoding="utf-8") if d is not None else None
        self.ex: Executor = open_executor(executor, workers=workers, scheduler=scheduler) \
            if isinstance(executor, str) else executor
        self.cases: list[str] = []
        self.interrupted = False

    def write(self, line: Row, spec: dict) -> None:
        from ..io import dumps, write_atomic

        if self.fh is None or self.d is None:
            return
        if isinstance(line, RunRow) and line.classification.non_synchronizing:  # the case first (fsynced) ...
            case = make_case(self.config, spec, line)
            self.cases.append(str(write_atomic(self.d / CASES_DIR / case_name(line), dumps(case, indent=1))))
        self.fh.write(dumps(line.to_json()) + "\n")  # ... then the line, which commits the run
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def __enter__(self) -> _Stream:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> bool:
        self.interrupted = exc_type is not None and issubclass(exc_type, KeyboardInterrupt)
        try:
            if self.own:
                self.ex.close(cancel=self.interrupted)
        finally:
            if self.fh is not None:
                self.fh.close()
        return self.interrupted


def run_search(config: SearchConfig, out_dir: str | Path | None = None, *, executor: str | Executor = "inline",
               workers: int = 1, scheduler: str | None = None, resume: bool = False,
               progress: Callable[[float], None] | None = None, on_result: Callable[[Row], None] | None = None,
               memory_limit: int | float | str | None = None) -> SearchOutcome:
    """Run (or resume) a search: fixed batches on an executor, results streamed as they finish.

    Parameters
    ----------
    config : the search (its results depend on nothing else).
    out_dir : directory for ``results.jsonl`` (one flushed line per run), ``search.json`` and
        ``cases/*.json``; ``None`` keeps everything in memory.
    executor, workers, scheduler : see :func:`attsync_verify.search.executors.open_executor`; ``executor``
        may also be an executor already opened by the caller (left open).
    resume : continue from ``out_dir/results.jsonl`` (same config required).
    progress : callback with the completed fraction.  on_result : callback per new results row.
    memory_limit : refuse (before anything is written) a search whose estimated memory
        (:func:`attsync_verify.search.space.search_bytes`) is above it; bytes, "4G", "50%" or None
        (80% of the available memory).

    Batches are submitted as they are needed (at most ``2 * workers`` in flight), so the driver
    holds the payloads of the batches in flight, not of the whole search.

    A ``KeyboardInterrupt`` stops the search cleanly: pending batches are cancelled, every
    finished line is kept, and the outcome (``interrupted=True``) summarizes what was done.
    """

    t0 = time.perf_counter()
    check_search_memory(config, workers=getattr(executor, "workers", workers), memory_limit=memory_limit)
    done: list[Row] = []
    d = None
    redone: tuple[int, ...] = ()
    orphans: tuple[str, ...] = ()
    if out_dir is not None:
        d, done, (redone, orphans) = _prepare_dir(out_dir, config, resume)
    elif resume:
        raise ConfigError("resume needs an output directory")
    done_idx = {r.index for r in done}
    todo = [b for b in plan_batches(config) if not done_idx.issuperset(b)]
    total = config.samples
    results = list(done)
    new = 0
    with _Stream(config, d, executor, workers, scheduler) as stream:
        ex = stream.ex
        payloads: dict[int, dict[str, Any]] = {}
        futures: dict[Any, int] = {}
        queue = iter(enumerate(todo))
        window = 2 * max(1, int(getattr(ex, "workers", 1) or 1))

        def submit_next() -> None:
            for bi, batch in queue:
                payloads[bi] = build_payload(config, batch)
                futures[ex.submit(run_batch, payloads[bi])] = bi
                return

        for _ in range(window):
            submit_next()
        if progress is not None:
            progress(len(results) / total)
        while futures:
            fut = next(iter(ex.as_completed(list(futures))))
            bi = futures.pop(fut)
            submit_next()
            out: BatchResult = fut.result()
            specs = {s["index"]: s for s in payloads[bi]["specs"]}
            for res in sorted(out.results, key=lambda r: r.index):
                if res.index in done_idx:
                    continue
                line = with_batch(res, todo[bi][0], out.seconds)
                stream.write(line, specs[res.index])
                done_idx.add(res.index)
                results.append(line)
                new += 1
                if on_result is not None:
                    on_result(line)
            payloads.pop(bi, None)
            if progress is not None:
                progress(len(results) / total)
    results.sort(key=lambda r: r.index)
    rewritten = {Path(c).name for c in stream.cases}
    return SearchOutcome(config=config, results=results, summary=summarize(results),
                         interrupted=stream.interrupted, out_dir=None if d is None else str(d), cases=stream.cases,
                         seconds=time.perf_counter() - t0, new_runs=new, redone=redone,
                         orphans=tuple(o for o in orphans if o not in rewritten))


def run_optimize(config: SearchConfig, out_dir: str | Path | None, *, objective: str = "sync", generations: int = 4,
                 population: int = 32, alpha_deg: float = 44.0, executor: str | Executor = "inline",
                 workers: int = 1, scheduler: str | None = None, progress: Callable[[float], None] | None = None,
                 memory_limit: int | float | str | None = None) -> SearchOutcome:
    """The optimizer strategy (:func:`attsync_verify.search.optimize.optimize_search`) on every graph of
    ``config``, each generation one batch on the executor; lines streamed like :func:`run_search`
    (no resume: a generation depends on the previous ones, rerun with the same seed instead)."""
    from dataclasses import replace

    from .optimize import optimize_search

    t0 = time.perf_counter()
    runs = len(config.graphs) * population * (generations + 1)
    check_search_memory(replace(config, batch_size=population, samples=runs), workers=1, memory_limit=memory_limit)
    d = None
    if out_dir is not None:
        d, _, _ = _prepare_dir(out_dir, config, resume=False)
    results: list[Row] = []
    specs: dict[int, dict] = {}
    best: dict[str, BestRun] = {}
    with _Stream(config, d, executor, workers, scheduler) as stream:
        def evaluate(payload: dict) -> BatchResult:
            for s in payload["specs"]:
                specs[s["index"]] = s
            return stream.ex.submit(run_batch, payload).result()

        def write(line: Row) -> None:
            stream.write(line, specs[line.index])
            results.append(line)
            if progress is not None:
                progress(len(results) / max(1, len(config.graphs) * population * (generations + 1)))

        for graph in config.graphs:
            out = optimize_search(config, graph, objective=objective, generations=generations, population=population,
                                  alpha_deg=alpha_deg, evaluate=evaluate, on_result=write,
                                  first_index=len(results))
            best[graph] = BestRun(index=out.best.index, fun=out.fun, evaluations=out.nfev)
    return SearchOutcome(config=config, results=results, summary=summarize(results),
                         interrupted=stream.interrupted, out_dir=None if d is None else str(d), cases=stream.cases,
                         seconds=time.perf_counter() - t0, new_runs=len(results), best=best)
