"""Benchmark of per-link delays (issue 22): the cost of the per-pair gather in the numpy loop.

Run as ``python benchmarks/bench_per_link.py [--t-end 20]``. Measured in one run, on the paper tree
(preset ``paper-sim2``'s bodies and gains, rest history, dt = 0.01), best of 3:

* ``simulate`` with one delay (T = 1 s) on the numpy loop, and on the compiled loop (the paper run's path,
  unchanged by per-link delays: a system whose links all have the same delay IS the one-delay system);
* the same system forced through the per-link path (every ``T_ij = 1``: the same trajectory), numpy loop;
* per-link delays 0.5 / 1.5 (1-2 asymmetric), 1, 2, 0.25, 1.5 s (numpy loop; the compiled loop takes
  one delay only).

Printed: seconds per simulated second and the ratios against the one-delay numpy run of the same process.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from attsync_verify.core.system import System
from attsync_verify.sim.presets import preset
from attsync_verify.sim.scenario import scenario_from_dict
from attsync_verify.sim.simulate import numba_available, simulate


def best_of(fn, k=3) -> float:
    out = []
    for _ in range(k):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--t-end", type=float, default=20.0)
    args = ap.parse_args()
    sc = preset("paper-sim2")
    s = sc.system
    forced = System(network=s.network, inertia=s.inertia, gains=s.gains, delay=s.delay,
                    link_delays=np.full(s.network.src.size, s.delay))
    per = scenario_from_dict({"network": {"topology": "paper-tree"},
                              "delay": {"T": 1.0, "links": [[1, 2, 0.5], [1, 5, 1.0], [5, 6, 2.0], [2, 3, 0.25],
                                                            [2, 4, 1.5]], "directed": [[2, 1, 1.5]]}}).system
    kw = dict(dt=0.01, t_end=args.t_end, sample_dt=0.1)
    rows = [("one delay, numpy", lambda: simulate(s, sc.R0, sc.w0, backend="numpy", **kw))]
    if numba_available():
        simulate(s, sc.R0, sc.w0, backend="numba", **kw)  # compile / load the cache first
        rows.append(("one delay, numba (the paper run)", lambda: simulate(s, sc.R0, sc.w0, backend="numba", **kw)))
    rows += [("per-link path, equal delays, numpy", lambda: simulate(forced, sc.R0, sc.w0, backend="numpy", **kw)),
             ("per-link delays 0.25..2 s, numpy", lambda: simulate(per, sc.R0, sc.w0, backend="numpy", **kw))]
    base = None
    for name, fn in rows:
        t = best_of(fn) / args.t_end
        base = t if base is None else base
        print(f"{name:<40} {t * 1e3:8.2f} ms per simulated s   ratio {t / base:6.2f}")


if __name__ == "__main__":
    main()
