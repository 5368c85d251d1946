"""Benchmark of scale (issue 15): cost per body-step, memory and threads on large networks.

Run as ``python benchmarks/bench_scale.py [--quick]``. Measured in one run (the machine may be
shared: the load average is printed at the start and the end; single-thread costs are CPU
seconds, which other jobs on the machine barely change):

1. cost table: ``simulate`` on ``ring:n`` and ``random:n:n//4`` for n = 6, 60, 600, 6000, 10000
   over 10 s at dt 0.01 (1000 steps; paper gains, K_D by Theorem 1's rule, T = 1 s, Haar-random
   attitudes, w0 = 0, rest history), one kernel thread: CPU time per body-step relative to
   n = 60 (target: within 1.5x), and the fitted exponent of time against n + |E| (target
   <= 1.1). Next to it, the analysis that ``attsync-verify simulate`` adds (the record and
   Theorem 2's all-pairs margin, O(n) memory).
2. peak memory at n = 10000: ``attsync-verify simulate`` (run + record + Theorem 2) in a fresh
   process, peak RSS (VmHWM; target <= 1.5 GB), with the pre-flight estimate.
3. threads: one run of ring:n / random:n:n//4, n = 1000, 4000, 10000, on 1 and 2 threads
   (target >= 1.6x at n >= 1000), results compared bit for bit.
4. the baseline of the issue (ring:1000 5.9 s and 1.4 GB; ring:4000 72 s and 19.7 GB; ring:200000
   a MemoryError; t_end = 1e12 a MemoryError): the same commands now.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from _common import load_average  # this folder (run as a script)

from attsync_verify.analysis.theorem2 import simulate_json_object
from attsync_verify.core import so3
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import PAPER_INERTIA, System
from attsync_verify.sim.simulate import simulate

DT, T_END = 0.01, 10.0
STEPS = int(round(T_END / DT))
FIELDS = ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral", "orthogonality_error", "diverged",
          "diverged_time")



def _spec(kind: str, n: int) -> str:
    return f"ring:{n}" if kind == "ring" else f"random:{n}:{n // 4}:1"


def _problem(spec: str):
    net = named_topology(spec)
    system = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
    R0 = so3.random_rotations(np.random.default_rng(net.n), (net.n,))
    return net, system, R0, np.zeros((net.n, 3))


def _cpu_wall(fn, *a, **kw):
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn(*a, **kw)
    return out, time.process_time() - c0, time.perf_counter() - t0


def cost_table(sizes, quick: bool) -> dict:
    print(f"\n1. cost per body-step: simulate over {T_END:g} s at dt {DT:g} ({STEPS} steps), 1 kernel thread; "
          f"CPU time (best of {2 if quick else 3})")
    print(f"  {'graph':22s} {'n':>6s} {'|E|':>6s} {'CPU [s]':>9s} {'wall [s]':>9s} {'ns/body-step':>13s} "
          f"{'vs n=60':>8s}   {'analysis CPU [s]':>16s}")
    fits = {}
    for kind in ("ring", "random"):
        xs, ys, per = [], [], {}
        for n in sizes:
            spec = _spec(kind, n)
            net, system, R0, w0 = _problem(spec)
            simulate(system, R0, w0, dt=DT, t_end=0.1, threads=1)  # compile / load the kernels
            best = None
            for _ in range(2 if quick or n >= 6000 else 3):
                tr, cpu, wall = _cpu_wall(simulate, system, R0, w0, dt=DT, t_end=T_END, threads=1)
                if best is None or cpu < best[0]:
                    best = (cpu, wall)
            _, acpu, _ = _cpu_wall(simulate_json_object, tr)
            per[n] = best[0] / (n * STEPS)
            xs.append(n + net.n_edges)
            ys.append(best[0])
            rel = per[n] / per[60] if 60 in per else float("nan")
            print(f"  {spec:22s} {n:6d} {net.n_edges:6d} {best[0]:9.3f} {best[1]:9.3f} {per[n] * 1e9:13.0f} "
                  f"{rel:8.2f}   {acpu:16.3f}", flush=True)
        slope = float(np.polyfit(np.log(xs), np.log(ys), 1)[0])
        big = [i for i, n in enumerate(sizes) if n >= 60]
        slope60 = float(np.polyfit(np.log(np.array(xs)[big]), np.log(np.array(ys)[big]), 1)[0])
        worst = max(per[n] / per[60] for n in sizes if n >= 60) if 60 in per else float("nan")
        fits[kind] = (slope, slope60, worst)
        print(f"  {kind}: fitted exponent of CPU time vs n + |E|: {slope:.2f} over all sizes, {slope60:.2f} over "
              f"n >= 60; largest cost per body-step vs n = 60 (n >= 60): {worst:.2f}x")
    return fits


_PEAK = r"""
import json, resource, sys, time
def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
from attsync_verify.cli import main
from attsync_verify.cli.simulate import preflight
from attsync_verify.sim.scenario import resolve_scenario
cfg, t_end = sys.argv[1], sys.argv[2]
main(["simulate", "--preset", "paper-sim2", "--t-end", "0.1"])  # imports and kernels first
base = hwm()
sc = resolve_scenario(preset_name=None, config=cfg, overrides={"t_end": float(t_end)} if t_end != "-" else None)
est = preflight(sc, error_estimate=False, functional=False, json=False, memory_limit=None) if t_end != "-" else 0.0
t0 = time.perf_counter(); c0 = time.process_time()
code = main(["simulate", "--config", cfg] + (["--t-end", t_end] if t_end != "-" else []))
print(json.dumps(dict(code=code, base=base, peak=hwm(), wall=time.perf_counter() - t0, cpu=time.process_time() - c0,
                      estimate=est)))
"""


def _cli_run(spec: str, t_end: str):
    with tempfile.TemporaryDirectory() as tmp:
        cfg = os.path.join(tmp, "net.toml")
        with open(cfg, "w") as fh:
            fh.write(f'name = "{spec}"\n[network]\ntopology = "{spec}"\n')
        out = subprocess.run([sys.executable, "-c", _PEAK, cfg, t_end], capture_output=True, text=True)
    lines = [x for x in out.stdout.splitlines() if x.startswith("{")]
    if not lines:
        return {"code": out.returncode, "error": out.stderr.strip().splitlines()[-1:] or [""]}
    r = json.loads(lines[-1])
    r["stderr"] = out.stderr.strip().splitlines()[-1] if out.stderr.strip() else ""
    return r


def memory_at_10000() -> dict:
    print(f"\n2. peak memory at n = 10000: `attsync-verify simulate --config ring/random:10000 --t-end {T_END:g}` "
          f"(run + record + Theorem 2), fresh process, peak RSS (VmHWM)")
    res = {}
    for kind in ("ring", "random"):
        spec = _spec(kind, 10000)
        r = _cli_run(spec, f"{T_END:g}")
        res[kind] = r
        if "peak" in r:
            print(f"  {spec:22s} exit {r['code']}, {r['wall']:.1f} s wall ({r['cpu']:.1f} s CPU), peak RSS "
                  f"{r['peak'] / 1e9:.2f} GB (after imports {r['base'] / 1e9:.2f} GB; grew "
                  f"{(r['peak'] - r['base']) / 1e9:.2f} GB; pre-flight estimate {r['estimate'] / 1e9:.2f} GB) "
                  f"-> target <= 1.5 GB: {'MET' if r['peak'] <= 1.5e9 else 'NOT MET'}", flush=True)
        else:
            print(f"  {spec}: failed {r}")
    return res


def _thread_cpu():
    """Per-thread CPU seconds spent in the kernel's steps (wraps kernel._steps; load-robust)."""
    import threading

    from attsync_verify.sim import kernel

    spent: dict[int, float] = {}
    inner = kernel._steps

    def steps(*a):
        c = time.thread_time()
        try:
            return inner(*a)
        finally:
            k = threading.get_ident()
            spent[k] = spent.get(k, 0.0) + time.thread_time() - c

    return kernel, inner, steps, spent


def threads_table(sizes) -> dict:
    print("\n3. one run on 1 and 2 threads (bodies split in blocks; wall time, best of 3), bitwise comparison; "
          "'est.' = the 1-thread CPU time over the busier thread's CPU time in the kernel (what two idle cores "
          "would give, barriers aside; robust to other jobs on the machine)")
    print(f"  {'graph':22s} {'n':>6s} {'1 thread [s]':>12s} {'2 threads [s]':>13s} {'speedup':>8s} {'est.':>6s}"
          "  identical")
    out = {}
    kernel, inner, steps, spent = _thread_cpu()
    for kind in ("ring", "random"):
        for n in sizes:
            spec = _spec(kind, n)
            net, system, R0, w0 = _problem(spec)
            simulate(system, R0, w0, dt=DT, t_end=0.1, threads=2)
            runs = {}
            for th in (1, 2, 1, 2):  # interleaved: the machine's load drifts
                c0, t0 = time.process_time(), time.perf_counter()
                tr = simulate(system, R0, w0, dt=DT, t_end=T_END, threads=th)
                sec, cpu = time.perf_counter() - t0, time.process_time() - c0
                best = runs.get(th, (np.inf, np.inf, None))
                runs[th] = (min(best[0], sec), min(best[1], cpu), tr)
            kernel._steps = steps
            try:
                spent.clear()
                simulate(system, R0, w0, dt=DT, t_end=T_END, threads=2)
                busiest = max(spent.values())
            finally:
                kernel._steps = inner
            same = all(np.array_equal(getattr(runs[1][2], k), getattr(runs[2][2], k), equal_nan=True) for k in FIELDS)
            sp, est = runs[1][0] / runs[2][0], runs[1][1] / busiest
            out[spec] = (sp, est, same)
            print(f"  {spec:22s} {n:6d} {runs[1][0]:12.3f} {runs[2][0]:13.3f} {sp:8.2f} {est:6.2f}  {same}", flush=True)
    return out


def baseline() -> None:
    print("\n4. the issue's baseline, now (fresh processes)")
    for spec, t_end, was in (("ring:1000", "10", "5.9 s, 1.4 GB"), ("ring:4000", "10", "72 s, 19.7 GB")):
        r = _cli_run(spec, t_end)
        if "peak" in r:
            print(f"  simulate {spec} over {t_end} s: {r['wall']:.2f} s wall ({r['cpu']:.2f} s CPU), peak RSS "
                  f"{r['peak'] / 1e9:.2f} GB   (issue: {was})", flush=True)
    r = _cli_run("ring:200000", "-")
    print(f"  simulate ring:200000 (80 s): exit {r['code']}: {r.get('error', r.get('stderr'))}   (issue: MemoryError)")
    r = subprocess.run([sys.executable, "-m", "attsync_verify.cli", "simulate", "--preset", "paper-sim2", "--t-end",
                        "1e12"], capture_output=True, text=True)
    print(f"  simulate paper-sim2 --t-end 1e12: exit {r.returncode}: {r.stderr.strip()}   (issue: MemoryError)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sizes up to 600 and no subprocess runs at n = 10000")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    sizes = [6, 60, 600] if args.quick else [6, 60, 600, 6000, 10000]
    print(f"scale benchmark; numpy {np.__version__}; at start: {load_average()}")
    fits = cost_table(sizes, args.quick)
    mem = {} if args.quick else memory_at_10000()
    thr = threads_table([1000] if args.quick else [1000, 4000, 10000])
    if not args.quick:
        baseline()
    print(f"\ntargets (issue 15), measured above; at end: {load_average()}")
    for kind, (slope, _slope60, worst) in fits.items():
        print(f"  {kind}: cost per body-step within 1.5x of n = 60: {worst:.2f}x "
              f"({'MET' if worst <= 1.5 else 'NOT MET'}); exponent of time vs n + |E| <= 1.1: {slope:.2f} "
              f"({'MET' if slope <= 1.1 else 'NOT MET'})")
    for kind, r in mem.items():
        if "peak" in r:
            print(f"  {kind}:10000 peak memory <= 1.5 GB: {r['peak'] / 1e9:.2f} GB "
                  f"({'MET' if r['peak'] <= 1.5e9 else 'NOT MET'})")
    ok = [sp >= 1.6 for sp, _, _ in thr.values()]
    print("  one run on 2 threads >= 1.6x at n >= 1000 (wall): " + ", ".join(f"{k} {sp:.2f}x (est. {e:.2f}x)"
                                                                        for k, (sp, e, _) in thr.items())
          + f" ({'MET' if all(ok) else 'NOT MET'}); bitwise identical: {all(s for _, _, s in thr.values())}")
    print(f"total wall time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
