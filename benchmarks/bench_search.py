"""Benchmark of the counterexample search: simulated runs per second on each executor.

Run as ``python benchmarks/bench_search.py [--samples N] [--quick]``. Measured in one run,
on the same search (seed 0; ring:6 and paper-tree; 100 s horizon; dt = 0.05; delay 1 s; the
paper's gains k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I; batches of 32 runs; only
candidate counterexamples get a confirmation run, so nearly every simulated run is a search
run):

* ``inline``: batches in this process (the baseline);
* ``local`` with 1 and with 2 worker processes;
* ``dask``: a ``distributed.LocalCluster`` with 2 single-threaded worker processes on loopback.

Each executor is opened and warmed up first (worker start-up, imports and the numba cache
load are timed separately as "start-up"); the timed part is one ``run_search`` on the open
executor. Results must be identical on every executor (checked, timing fields aside).
Note: the compiled time loop itself runs a batch on several threads (numba ``prange``), so a
single worker can already use every core; on a 2-core machine shared with other jobs the
gain from a second worker is bounded accordingly.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from attsync_verify.search.executors import open_executor
from attsync_verify.search import SearchConfig, run_search
from attsync_verify.analysis.theorem2 import SyncCriteria


def _config(samples: int, t_end: float) -> SearchConfig:
    return SearchConfig(graphs=("ring:6", "paper-tree"), samples=samples, seed=0, t_end=t_end, dt=0.05,
                        sample_dt=0.25, delays=(1.0,), rule_factors=(1.0,), below_rule_fraction=0.0, batch_size=32,
                        confirm="candidates", criteria=SyncCriteria(window=10.0))


def _strip(results):
    return [{k: v for k, v in r.items() if k != "timing"} for r in results]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=256, help="runs per executor (default 256)")
    ap.add_argument("--quick", action="store_true", help="64 runs over 20 s (a smoke test)")
    args = ap.parse_args(argv)
    samples, t_end = (64, 20.0) if args.quick else (args.samples, 100.0)
    cfg = _config(samples, t_end)
    warm = _config(4, 10.0)
    print(f"search benchmark: {samples} runs of {t_end:g} s (dt 0.05, paper gains) on ring:6 and paper-tree, "
          f"batches of {cfg.batch_size}; cpu count {os.cpu_count()}")
    rows, ref = [], None
    for kind, workers in (("inline", 1), ("local", 1), ("local", 2), ("dask", 2)):
        t0 = time.perf_counter()
        ex = open_executor(kind, workers=workers)
        try:
            run_search(warm, executor=ex)
            start = time.perf_counter() - t0
            t1 = time.perf_counter()
            out = run_search(cfg, executor=ex)
            sec = time.perf_counter() - t1
        finally:
            ex.close()
        same = ref is None or _strip(out.results) == ref
        ref = ref if ref is not None else _strip(out.results)
        rows.append((f"{kind} x{workers}", start, sec, samples / sec, same))
        print(f"  {kind:>6} x{workers}: start-up {start:6.2f} s, {sec:7.2f} s -> {samples / sec:8.1f} runs/s"
              f"{'' if same else '  RESULTS DIFFER'}", flush=True)
    base = rows[0][3]
    print("\nexecutor      start-up [s]   search [s]   runs/s   vs inline   identical results")
    for name, start, sec, rate, same in rows:
        print(f"{name:<12} {start:>12.2f} {sec:>12.2f} {rate:>8.1f} {rate / base:>10.2f}x   {same}")
    return 0 if all(r[4] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
