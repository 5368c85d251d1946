"""Benchmark of the counterexample search: runs per second on each executor, against the raw
batched kernel on the same batches (issue 15).

Run as ``python benchmarks/bench_search.py [--samples N] [--quick]``. Measured in one run, on the
same search (seed 0; ring:6 and paper-tree; 100 s horizon; dt = 0.05; delay 1 s; the paper's
gains k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I; batches of 32 runs; only candidate
counterexamples get a confirmation run):

* ``raw kernel``: the search's own batched ``simulate`` calls (same systems, initial data,
  histories, dt, horizon and sampling) and nothing else, in this process on every core: the
  throughput the search is measured against (target: search >= 50% of it);
* ``inline``: batches in this process (simulate + analysis + classification, one at a time);
* ``local`` with 1 and 2 worker processes;
* ``dask``: a ``distributed.LocalCluster`` on loopback with 1 worker (1 kernel thread) and with 2
  workers (1 kernel thread each) on the 2 cores (target: 2 workers >= 1.6x 1 worker), and with 1
  worker using 2 kernel threads (for comparison).

Each executor is opened and warmed up first (worker start-up, imports and the numba cache load
are timed separately as "start-up"); the timed part is one ``run_search`` on the open executor.
Results must be identical on every executor (checked, timing fields aside). The machine may be
shared: the load average is printed at the start and the end, and CPU seconds next to wall time.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import numpy as np  # noqa: E402
from _common import load_average  # noqa: E402  (this folder: run as a script)

from attsync_verify.analysis.theorem2 import SyncCriteria  # noqa: E402
from attsync_verify.search import SearchConfig, build_system, plan_batches, run_search  # noqa: E402
from attsync_verify.search.executors import open_executor  # noqa: E402
from attsync_verify.search.space import build_payload  # noqa: E402
from attsync_verify.sim.simulate import simulate  # noqa: E402


def _config(samples: int, t_end: float) -> SearchConfig:
    return SearchConfig(graphs=("ring:6", "paper-tree"), samples=samples, seed=0, t_end=t_end, dt=0.05,
                        sample_dt=0.25, delays=(1.0,), rule_factors=(1.0,), below_rule_fraction=0.0, batch_size=32,
                        confirm="candidates", criteria=SyncCriteria(window=10.0))


def _strip(results):
    return [{k: v for k, v in r.to_json().items() if k != "timing"} for r in results]



def raw_kernel(cfg: SearchConfig, reps: int = 3) -> tuple[float, float]:
    """Seconds (best of ``reps``) and CPU seconds of the search's batched simulate calls alone."""
    payloads = [build_payload(cfg, b) for b in plan_batches(cfg)]
    calls = []
    for p in payloads:
        specs = p["specs"]
        systems = [build_system(s["graph"], s["delay"], s["K_D_factor"]) for s in specs]
        calls.append((systems, np.stack([s["R0"] for s in specs]), np.stack([s["w0"] for s in specs]),
                      [s["history"] for s in specs], p["dt"]))
    best, cpu = np.inf, 0.0
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        for systems, R0, w0, hist, dt in calls:
            simulate(systems, R0, w0, history=hist, dt=dt, t_end=cfg.t_end, sample_dt=cfg.sample_dt)
        sec = time.perf_counter() - t0
        if sec < best:
            best, cpu = sec, time.process_time() - c0
    return best, cpu


def _timed_search(kind: str, workers: int, cfg: SearchConfig, warm: SearchConfig, kernel_threads: int | None):
    saved = os.environ.get("NUMBA_NUM_THREADS")
    if kernel_threads is not None:  # inherited by the worker processes (the executors respect it)
        os.environ["NUMBA_NUM_THREADS"] = str(kernel_threads)
    try:
        t0 = time.perf_counter()
        ex = open_executor(kind, workers=workers)
    finally:
        if kernel_threads is not None:
            if saved is None:
                os.environ.pop("NUMBA_NUM_THREADS", None)
            else:
                os.environ["NUMBA_NUM_THREADS"] = saved
    try:
        run_search(warm, executor=ex)
        start = time.perf_counter() - t0
        t1, c1 = time.perf_counter(), time.process_time()
        out = run_search(cfg, executor=ex)
        sec, cpu = time.perf_counter() - t1, time.process_time() - c1
    finally:
        ex.close()
    return start, sec, cpu, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=256, help="runs per executor (default 256)")
    ap.add_argument("--quick", action="store_true", help="64 runs over 20 s (a smoke test)")
    args = ap.parse_args(argv)
    samples, t_end = (64, 20.0) if args.quick else (args.samples, 100.0)
    cfg = _config(samples, t_end)
    warm = _config(4, 10.0)
    print(f"search benchmark: {samples} runs of {t_end:g} s (dt 0.05, paper gains) on ring:6 and paper-tree, "
          f"batches of {cfg.batch_size}; at start: {load_average()}")
    run_search(warm)  # compile / load the kernels in this process
    raw_sec, raw_cpu = raw_kernel(cfg)
    raw_rate = samples / raw_sec
    print(f"  raw batched kernel (the search's simulate calls only, this process, all cores): {raw_sec:.2f} s "
          f"({raw_cpu:.2f} s CPU) -> {raw_rate:.1f} runs/s", flush=True)
    rows, ref = [], None
    plan = (("inline", 1, None), ("local", 1, None), ("local", 2, None), ("dask", 1, 1), ("dask", 2, 1),
            ("dask", 1, 2))
    for kind, workers, threads in plan:
        start, sec, cpu, out = _timed_search(kind, workers, cfg, warm, threads)
        same = ref is None or _strip(out.results) == ref
        ref = ref if ref is not None else _strip(out.results)
        label = f"{kind} x{workers}" + (f" ({threads} thr)" if threads else "")
        rows.append((label, start, sec, cpu, samples / sec, same))
        print(f"  {label:>18}: start-up {start:6.2f} s, {sec:7.2f} s -> {samples / sec:8.1f} runs/s"
              f"{'' if same else '  RESULTS DIFFER'}", flush=True)
    by = {r[0]: r for r in rows}
    print("\nexecutor             start-up [s]   search [s]  CPU here [s]   runs/s   vs raw kernel   identical")
    for name, start, sec, cpu, rate, same in rows:
        print(f"{name:<20} {start:>12.2f} {sec:>12.2f} {cpu:>13.2f} {rate:>8.1f} {rate / raw_rate:>14.2f}   {same}")
    best = max(rows, key=lambda r: r[4])
    d1, d2 = by["dask x1 (1 thr)"], by["dask x2 (1 thr)"]
    print(f"\ntargets (issue 15), measured above; {load_average()}")
    print(f"  search runs/s vs raw batched kernel on the same batches: best executor ({best[0]}) "
          f"{best[4]:.1f} / {raw_rate:.1f} = {best[4] / raw_rate:.2f} (target >= 0.5: "
          f"{'MET' if best[4] / raw_rate >= 0.5 else 'NOT MET'}); inline {by['inline x1'][4] / raw_rate:.2f}")
    print(f"  dask LocalCluster, 2 workers vs 1 worker (1 kernel thread each, 2 cores): {d1[2]:.2f} s / {d2[2]:.2f} s "
          f"= {d1[2] / d2[2]:.2f}x (target >= 1.6x: {'MET' if d1[2] / d2[2] >= 1.6 else 'NOT MET'}); 1 worker with "
          f"2 kernel threads: {by['dask x1 (2 thr)'][2]:.2f} s")
    return 0 if all(r[5] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
