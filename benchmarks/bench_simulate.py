"""Benchmark of ``attsync_verify.sim.simulate`` on the paper system (preset ``paper-sim2``).

Run as ``python benchmarks/bench_simulate.py [--quick]``. Measured in one run:

* ``simulate``: one run (the preset's attitudes, w0 = 0, rest history), and a batch of
  B = 256 runs with Haar-random initial attitudes (w0 = 0, rest history), dt = 0.01; for
  each backend if ``simulate`` has a ``backend`` argument ("numpy", and "numba" when
  importable, whose JIT/cache-load time is printed separately).
* a straightforward per-body Python loop of the SAME method (RKMK4 in exponential
  coordinates, half-step ring buffer of delayed values, cubic Hermite midpoints, left limit of
  the history at t = 0), defined below on the simulator's own step machinery
  (attsync_verify.sim.rkmk4): only the loops over bodies and neighbours are its own.
* JiTCDDE (adaptive Bogacki-Shampine, compiled C) on the same system written in unit
  quaternions, at rtol = 1e-8 and 1e-10 (atol = rtol); code generation + compilation is
  timed separately (``automatic_anchor_helpers``; compiled in a temporary directory).
  Constant (rest) past; the derivative jump at t = 0 is handled with ``adjust_diff``
  over a 1e-7 s window (a negligible change of the history).

Single runs of simulate[numba] and JiTCDDE are timed as the best of 3 (the machine may be shared).

Accuracy: max over the sample times (every 0.1 s) of |sync_error - sync_error_ref|, where
the REFERENCE is ``simulate`` at dt = 0.0025 (= dt/4) on the same initial data. Its own
error is estimated by order-4 Richardson extrapolation, |sim(0.01) - ref| / 255.
For the batch, the Python loop and JiTCDDE are timed on a subset of the runs and the time
is extrapolated linearly to B runs (labelled "extrap."); batch accuracies are over the
subset. simulate[numpy]'s batch is timed on ``--numpy-batch-subset`` runs (default 32) and
extrapolated the same way; simulate[numba]'s batch is always the full B.

Then, for issue 8 (the compiled path), measured in the same run:

* numba's one-time cost: import + first call in a subprocess with a fresh ``NUMBA_CACHE_DIR``
  (the first process compiles), again with the same directory (the second process loads the
  cache), and with the package's own cache; plus the first batched call and an 80 s run there.
* cost vs network size: time per simulated second on ``ring:n`` and ``random:n:n//4:1`` for
  n = 6, 24, 96, 384 (CPU and wall time of single runs), and the fitted exponent vs n + |E|.
* peak memory of the batch of B over the horizon at the default sampling, in a fresh process
  (tracemalloc peak and max-RSS growth), with the share of the sampled output arrays.
* the targets of issue 8 as ratios: single run vs JiTCDDE rtol 1e-10 (>= 2x) and 1e-8 (no
  slower), batch wall time (< 10 s) and vs the JiTCDDE rtol 1e-8 loop (>= 5x, better accuracy).

The machine may be shared: the load average is printed at the start and the end.
"""

from __future__ import annotations

import argparse
import importlib.util
import inspect
import os
import sys
import tempfile
import time
import warnings

import numpy as np
from _common import load_average  # this folder (run as a script)

from attsync_verify.core import so3
from attsync_verify.core.control import cross
from attsync_verify.core.metrics import sync_error
from attsync_verify.sim.presets import preset
from attsync_verify.sim.rkmk4 import hermite_midpoint, rk4_combine, rkmk4_step
from attsync_verify.sim.simulate import simulate

DT = 0.01
SAMPLE_DT = 0.1
REF_DT = DT / 4


# ============================================================================ Python loop
# The per-body loop below shares the step machinery of the simulator (attsync_verify.sim.rkmk4:
# RKMK4 step, Hermite midpoint, RK4 weights); only the loops over bodies and neighbours are its own.


def loop_rkmk4(system, R0, w0, dt, t_end, sample_dt):
    """The method of ``simulate`` (rest history), one run, bodies and neighbours looped in
    Python. Returns attitudes at the sample times, shape (S, n, 3, 3)."""
    net = system.network
    n = net.n
    T = system.delay
    m = int(round(T / dt))
    L = 2 * m + 4
    N = int(round(t_end / dt))
    every = int(round(sample_dt / dt))
    nbrs = [[int(j) for j in net.neighbours(i)] for i in range(n)]
    H, Hinv = system.inertia, system.H_inv
    KDP = system.gains.K_D + system.gains.P
    kv, kP = system.gains.k_v, system.gains.k_P
    # ring buffer of half-step values: attitude R and inertial velocity v = R w
    bufR = np.empty((L, n, 3, 3))
    bufv = np.zeros((L, n, 3))
    for h in range(-2 * m, 1):  # rest history on [-T, 0]
        bufR[h % L] = R0
    bufR[0] = R0
    for i in range(n):
        bufv[0, i] = R0[i] @ w0[i]
    vleft0 = np.zeros((n, 3))  # rest history: v(0-) = 0 (R(0-) = R0)

    def acc(i, R, w, slot, left0=False):
        Rd, vd = (R0, vleft0) if left0 else (bufR[slot], bufv[slot])
        tau = -(KDP[i] @ w)
        for j in nbrs[i]:
            tau -= kv * (w - R.T @ vd[j])
            A = Rd[j].T @ R
            tau -= kP * 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])
        return Hinv[i] @ (cross(H[i] @ w, w) + tau)

    R = [np.array(R0[i]) for i in range(n)]
    w = [np.array(w0[i], dtype=float) for i in range(n)]
    prev = [None] * n
    out = np.empty((N // every + 1, n, 3, 3))
    half = 0.5 * dt
    for k in range(N + 1):
        d0 = (2 * (k - m)) % L
        dh = (2 * (k - m) + 1) % L
        d1 = (2 * (k + 1 - m)) % L
        d1_left0 = (k + 1 - m) == 0
        s_mid = (2 * (k - 1) + 1) % L
        s_new = (2 * (k + 1)) % L
        if k % every == 0:
            for i in range(n):
                out[k // every, i] = R[i]
        for i in range(n):
            Ri, wi = R[i], w[i]
            a0 = acc(i, Ri, wi, d0)
            if prev[i] is not None:  # cubic Hermite midpoint of interval k-1
                Rp, wp, ap = prev[i]
                a_end = acc(i, Ri, wi, d0, left0=True) if k == m else a0
                R_mid, w_mid = hermite_midpoint(Rp, wp, ap, Ri, wi, a_end, dt)
                bufR[s_mid, i] = R_mid
                bufv[s_mid, i] = R_mid @ w_mid
            if k == N:
                continue
            stage_acc = [a0]

            def velocity(s, u, i=i, Ri=Ri, wi=wi, stage_acc=stage_acc, dh=dh, d1=d1, d1_left0=d1_left0):
                if s == 0:
                    return wi
                ws = wi + (half if s < 3 else dt) * stage_acc[-1]
                stage_acc.append(acc(i, Ri @ so3.exp(u), ws, dh if s < 3 else d1, left0=s == 3 and d1_left0))
                return ws

            prev[i] = (Ri, wi, a0)
            R[i] = rkmk4_step(Ri, dt, velocity)
            w[i] = wi + rk4_combine(dt, *stage_acc)
        if k < N:
            for i in range(n):  # written after all bodies stepped (slot is not read this step)
                bufR[s_new, i] = R[i]
                bufv[s_new, i] = R[i] @ w[i]
    if not np.all(np.isfinite(out)):
        raise FloatingPointError("python-loop run diverged")
    return out


# ============================================================================ JiTCDDE
def build_jitcdde(system, anchor_helpers=True):
    """The closed loop in quaternion form, compiled. Returns the jitcdde instance."""
    import symengine
    from jitcdde import jitcdde, t, y

    net = system.network
    n, T = net.n, system.delay
    H, Hinv = system.inertia, system.H_inv
    KDP = system.gains.K_D + system.gains.P
    kv, kP = system.gains.k_v, system.gains.k_P

    def rot(q):
        a, b, c, d = q
        s = 2 / (a * a + b * b + c * c + d * d)
        return [[1 - s * (c * c + d * d), s * (b * c - a * d), s * (b * d + a * c)],
                [s * (b * c + a * d), 1 - s * (b * b + d * d), s * (c * d - a * b)],
                [s * (b * d - a * c), s * (c * d + a * b), 1 - s * (b * b + c * c)]]

    helpers, Rs, Rds, vds = [], [], [], []
    for i in range(n):
        R = rot([y(7 * i + k) for k in range(4)])
        Rd = rot([y(7 * i + k, t - T) for k in range(4)])
        RS = [[symengine.Symbol(f"R_{i}_{a}{b}") for b in range(3)] for a in range(3)]
        RdS = [[symengine.Symbol(f"Rd_{i}_{a}{b}") for b in range(3)] for a in range(3)]
        wdS = [symengine.Symbol(f"wd_{i}_{a}") for a in range(3)]
        vdS = [symengine.Symbol(f"vd_{i}_{a}") for a in range(3)]
        for a in range(3):
            helpers.append((wdS[a], y(7 * i + 4 + a, t - T)))
            for b in range(3):
                helpers += [(RS[a][b], R[a][b]), (RdS[a][b], Rd[a][b])]
        for a in range(3):
            helpers.append((vdS[a], sum(RdS[a][b] * wdS[b] for b in range(3))))
        Rs.append(RS)
        Rds.append(RdS)
        vds.append(vdS)
    f = []
    for i in range(n):
        q = [y(7 * i + k) for k in range(4)]
        w = [y(7 * i + 4 + k) for k in range(3)]
        R = Rs[i]
        tau = [-sum(float(KDP[i, a, b]) * w[b] for b in range(3)) for a in range(3)]
        for j in (int(j) for j in net.neighbours(i)):
            RTv = [sum(R[b][a] * vds[j][b] for b in range(3)) for a in range(3)]
            A = [[sum(Rds[j][c][a] * R[c][b] for c in range(3)) for b in range(3)] for a in range(3)]
            sv = [0.5 * (A[2][1] - A[1][2]), 0.5 * (A[0][2] - A[2][0]), 0.5 * (A[1][0] - A[0][1])]
            tau = [tau[a] - kv * (w[a] - RTv[a]) - kP * sv[a] for a in range(3)]
        Hw = [sum(float(H[i, a, b]) * w[b] for b in range(3)) for a in range(3)]
        rhs = [Hw[1] * w[2] - Hw[2] * w[1] + tau[0], Hw[2] * w[0] - Hw[0] * w[2] + tau[1],
               Hw[0] * w[1] - Hw[1] * w[0] + tau[2]]
        # q' = 1/2 q (x) (0, w)
        f += [-0.5 * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2]),
              0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]),
              0.5 * (q[0] * w[1] - q[1] * w[2] + q[3] * w[0]),
              0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])]
        f += [sum(float(Hinv[i, a, b]) * rhs[b] for b in range(3)) for a in range(3)]
    dde = jitcdde(f, helpers=helpers, n=7 * n, delays=[T], max_delay=T, verbose=False,
                  automatic_anchor_helpers=anchor_helpers)
    # compile from an empty directory: setuptools would otherwise read the project's pyproject.toml
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        os.chdir(tmp)
        try:
            dde.compile_C(simplify=False, chunk_size=0)
        finally:
            os.chdir(cwd)
    return dde


def run_jitcdde(dde, R0, rtol, t_samples):
    """Rest history from R0 (w0 = 0); attitudes at the sample times, (S, n, 3, 3)."""
    n = R0.shape[0]
    state = np.concatenate([so3.as_quaternion(R0), np.zeros((n, 3))], axis=1).ravel()
    dde.set_integration_parameters(rtol=rtol, atol=rtol)
    dde.purge_past()
    dde.constant_past(state, time=0.0)
    dde.adjust_diff(shift_ratio=1e-7)
    out = np.empty((t_samples.size, 7 * n))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "target time smaller than current time": sample < step
        for k, tt in enumerate(t_samples):
            out[k] = dde.integrate(tt)
    return so3.from_quaternion(out.reshape(-1, n, 7)[..., :4])


# ============================================================================ issue 8 parts
_FIRST_CALL = """
import json, time
t0 = time.perf_counter()
import numpy as np
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate
t1 = time.perf_counter()
sc = preset("paper-sim2")
simulate(sc.system, sc.R0, sc.w0, dt=0.01, t_end=0.1, backend="numba")  # imports numba; JIT or cache load
t2 = time.perf_counter()
simulate(sc.system, np.stack([sc.R0] * 2), np.zeros((2, 6, 3)), dt=0.01, t_end=0.1, backend="numba")  # threads
t3 = time.perf_counter()
simulate(sc.system, sc.R0, sc.w0, dt=0.01, t_end=80.0, backend="numba")
t4 = time.perf_counter()
print(json.dumps(dict(imp=t1 - t0, first=t2 - t1, batch_first=t3 - t2, run80=t4 - t3)))
"""

_MEMORY = """
import json, resource, sys, tracemalloc
import numpy as np


def hwm():  # peak RSS in bytes: VmHWM (reset by exec, unlike ru_maxrss on Linux), else ru_maxrss
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


from attsync_verify.core import so3
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate
B, t_end, seed = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
sc = preset("paper-sim2")
R0 = so3.random_rotations(np.random.default_rng(seed), (B, 6))
z = np.zeros((B, 6, 3))
simulate(sc.system, R0[:2], z[:2], dt=0.01, t_end=0.1)  # load the kernels first
rss0 = hwm()
tracemalloc.start()
tr = simulate(sc.system, R0, z, dt=0.01, t_end=t_end)  # default sampling (every 0.1 s)
cur, peak = tracemalloc.get_traced_memory()
rss1 = hwm()
fields = {f: getattr(tr, f).nbytes for f in ("R", "R_delayed", "w", "tau", "w_delayed", "delay_integral")}
print(json.dumps(dict(peak=peak, kept=cur, rss0=rss0, rss1=rss1, fields=fields, S=int(tr.t.size))))
"""


def _python(code, *argv, env=None):
    import json
    import subprocess

    out = subprocess.run([sys.executable, "-c", code, *map(str, argv)], capture_output=True, text=True,
                         env=None if env is None else {**os.environ, **env}, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_first_call(cold: bool) -> None:
    """numba's one-time cost: a fresh cache (first process compiles) vs the second process (loads)."""
    from attsync_verify.sim import kernel as _fast

    where = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(os.path.dirname(_fast.__file__), "__pycache__")
    print(f"\nnumba compile cost and cache (cache=True; the package cache lives in {where}, "
          f"*.nbi/*.nbc; NUMBA_CACHE_DIR overrides; a read-only package falls back to numba's user cache)")
    runs = []
    if cold:
        with tempfile.TemporaryDirectory() as tmp:
            runs.append(("fresh cache (1st process: compiles)", _python(_FIRST_CALL, env={"NUMBA_CACHE_DIR": tmp})))
            runs.append(("same cache (2nd process: loads)", _python(_FIRST_CALL, env={"NUMBA_CACHE_DIR": tmp})))
    runs.append(("package cache (this checkout)", _python(_FIRST_CALL)))
    print(f"  {'process':38s} {'import [s]':>10s} {'1st call [s]':>12s} {'1st batch [s]':>13s} {'80 s run [s]':>12s}")
    for label, r in runs:
        print(f"  {label:38s} {r['imp']:10.2f} {r['first']:12.2f} {r['batch_first']:13.3f} {r['run80']:12.3f}")
    print("  (1st call = numba import + JIT compile or cache load + a 0.1 s run; numpy-only import for comparison "
          "is the 'import' column)")


def _cpu_and_wall(fn, *a, **kw):
    c0, t0 = time.process_time(), time.perf_counter()
    fn(*a, **kw)
    return time.process_time() - c0, time.perf_counter() - t0


def bench_scaling(quick: bool) -> dict:
    """Time per simulated second vs network size, rings and random graphs; fitted exponent vs n + |E|.

    Single runs use one thread, so CPU time (process_time) is the load-robust measure on a shared
    machine; wall time is printed next to it.
    """
    from attsync_verify.core.network import named_topology
    from attsync_verify.core.system import PAPER_INERTIA, System

    horizons = {6: 80.0, 24: 40.0, 96: 10.0, 384: 4.0}  # about equal work per measurement
    shrink = 4.0 if quick else 1.0
    print(f"\ncost vs network size: time per simulated second (dt = {DT:g}, T = 1 s, paper gains, theorem-1 K_D, "
          f"random attitudes, w0 = 0, rest history); numba best of 3 runs of "
          f"{', '.join(f'{h / shrink:g}' for h in horizons.values())} s, numpy one run of 1 s")
    print(f"  {'graph':18s} {'n':>4s} {'|E|':>4s} {'numba CPU [s/s]':>15s} {'numba wall':>10s} {'numpy wall':>10s} "
          f"{'numpy/numba':>11s}")
    fits = {}
    for kind in ("ring", "random"):
        xs, yc, yw, yn = [], [], [], []
        for nn, horizon in horizons.items():
            spec = f"ring:{nn}" if kind == "ring" else f"random:{nn}:{nn // 4}:1"
            net = named_topology(spec)
            sys_ = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
            R0 = so3.random_rotations(np.random.default_rng(nn), (nn,))
            z = np.zeros((nn, 3))
            h = horizon / shrink
            simulate(sys_, R0, z, dt=DT, t_end=0.1, backend="numba")
            meas = [_cpu_and_wall(simulate, sys_, R0, z, dt=DT, t_end=h, backend="numba") for _ in range(3)]
            tc = min(m[0] for m in meas) / h
            tw = min(m[1] for m in meas) / h
            tn = _cpu_and_wall(simulate, sys_, R0, z, dt=DT, t_end=1.0, backend="numpy")[1]
            xs.append(nn + net.n_edges)
            yc.append(tc)
            yw.append(tw)
            yn.append(tn)
            print(f"  {spec:18s} {nn:4d} {net.n_edges:4d} {tc:15.2e} {tw:10.2e} {tn:10.2e} {tn / tw:11.1f}")
        lx = np.log(xs)
        fits[kind] = tuple(float(np.polyfit(lx, np.log(y), 1)[0]) for y in (yc, yw, yn))
        print(f"  fitted exponent of time vs (n + |E|), {kind}: numba CPU {fits[kind][0]:.2f}, numba wall "
              f"{fits[kind][1]:.2f}, numpy wall {fits[kind][2]:.2f} (linear = 1; numpy is overhead-bound, hence < 1)")
    return fits


def bench_memory(B: int, t_end: float, seed: int) -> dict:
    """Peak memory of one batched simulate (fresh process): tracemalloc peak and max-RSS growth."""
    r = _python(_MEMORY, B, t_end, seed)
    m = int(round(1.0 / DT))
    L = 2 * m + 4
    # bufR, bufw and their neighbour sums: one run's worth per thread in the fast path without progress
    # reports (B runs' worth with them, and in the numpy path)
    ring = min(B, os.cpu_count() or 1) * L * 6 * (9 + 3 + 9 + 3) * 8
    hist = B * (2 * m + 1) * 6 * (9 + 3) * 8  # history on the half-step grid, built before integrating
    out = sum(r["fields"].values())
    MB = 1e6
    print(f"\npeak memory, batch of {B} paper runs over {t_end:g} s at the default sampling (S = {r['S']} samples),"
          f" fresh process: tracemalloc peak {r['peak'] / MB:.0f} MB (numpy allocations), peak RSS (VmHWM) grew "
          f"{(r['rss1'] - r['rss0']) / MB:.0f} MB (to {r['rss1'] / MB:.0f} MB)")
    parts = ", ".join(f"{k} {v / MB:.0f}" for k, v in r["fields"].items())
    print(f"  sampled outputs {out / MB:.0f} MB ({parts} MB; R and R_delayed are (B, S, n, 3, 3) float64) = "
          f"{out / r['peak']:.0%} of the peak; ring buffers {ring / MB:.1f} MB (per thread); history arrays "
          f"{hist / MB:.0f} MB (built by simulate before integrating: (B, 2m+1, n, 3, 3) + (B, 2m+1, n, 3))")
    print("  -> dominated by the sampled output arrays, which scale as B * t_end / sample_dt * n; "
          "a coarser sample_dt shrinks them proportionally")
    r["outputs"], r["ring"], r["hist"] = out, ring, hist
    return r


# ============================================================================ driver
def _timed(fn, *a, **kw):
    t0 = time.perf_counter()
    r = fn(*a, **kw)
    return r, time.perf_counter() - t0


def _best(reps, fn, *a, **kw):
    """Result and the best wall time of ``reps`` calls."""
    runs = [_timed(fn, *a, **kw) for _ in range(reps)]
    return runs[-1][0], min(r[1] for r in runs)



def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 s horizon and small subsets (~1 min)")
    ap.add_argument("--t-end", type=float, default=None, help="horizon (default 80 s, 10 s with --quick)")
    ap.add_argument("--batch", type=int, default=256, help="batch size B for simulate (default 256)")
    ap.add_argument("--subset", type=int, default=None,
                    help="runs of the batch timed with JiTCDDE (default 8; 4 quick)")
    ap.add_argument("--loop-subset", type=int, default=None,
                    help="runs of the batch timed with the Python loop (default 4; 2 quick)")
    ap.add_argument("--numpy-batch-subset", type=int, default=32,
                    help="runs of the batch timed with simulate[numpy], extrapolated to B (default 32; 0 = all B)")
    ap.add_argument("--no-cold-compile", action="store_true",
                    help="skip the fresh-cache numba compile in a subprocess (~15 s of CPU)")
    ap.add_argument("--no-scaling", action="store_true", help="skip cost vs network size")
    ap.add_argument("--no-memory", action="store_true", help="skip the peak-memory subprocess")
    ap.add_argument("--seed", type=int, default=2011, help="seed of the Haar-random batch attitudes")
    args = ap.parse_args(argv)
    t_end = args.t_end if args.t_end is not None else (10.0 if args.quick else 80.0)
    B = args.batch
    sub = min(B, args.subset if args.subset is not None else (4 if args.quick else 8))
    lsub = min(B, args.loop_subset if args.loop_subset is not None else (2 if args.quick else 4))
    wall0 = time.perf_counter()

    sc = preset("paper-sim2")
    system, net = sc.system, sc.system.network
    n = system.n
    R0b = so3.random_rotations(np.random.default_rng(args.seed), (B, n))
    zb = np.zeros((B, n, 3))
    print(f"paper-sim2 (n={n}, T={system.delay:g} s, rest history, w0 = 0), horizon {t_end:g} s, dt = {DT:g}, "
          f"samples every {SAMPLE_DT:g} s; batch B = {B} Haar-random attitudes (seed {args.seed})")
    print(f"numpy {np.__version__}, python {sys.version.split()[0]}; at start: {load_average()}")
    sys.stdout.flush()

    # ---- simulate, per available backend (the `backend` argument is optional in simulate's API)
    if "backend" in inspect.signature(simulate).parameters:
        backends = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") is not None else [])
    else:
        backends = [None]
    sims = {}
    jit_times = {}
    cpu_batch = {}  # CPU seconds of each batch (all threads), the load-robust measure
    nsub = max(sub, lsub)  # runs of the batch that the accuracies compare
    for be in backends:
        kw = {} if be is None else {"backend": be}
        if be == "numba":  # JIT compilation (or loading numba's on-disk cache), timed apart
            _, jit_times[be] = _timed(simulate, system, sc.R0, sc.w0, dt=DT, t_end=SAMPLE_DT, sample_dt=SAMPLE_DT, **kw)
        nb = B
        if be in (None, "numpy") and args.numpy_batch_subset:
            nb = min(B, max(args.numpy_batch_subset, nsub))
        reps = 1 if be in (None, "numpy") else 3  # the fast single runs: best of 3 (shared machine)
        sim1, t1 = _best(reps, simulate, system, sc.R0, sc.w0, dt=DT, t_end=t_end, sample_dt=SAMPLE_DT, **kw)
        first = None
        best_tB = float("inf")
        for rep in range(1 if be in (None, "numpy") else 2):  # the fast batch: first call, then a repeat
            c0 = time.process_time()
            simB, tB = _timed(simulate, system, R0b[:nb], zb[:nb], dt=DT, t_end=t_end, sample_dt=SAMPLE_DT, **kw)
            cB = (time.process_time() - c0) * B / nb
            if rep == 0:
                first = tB
            if rep == 0 or tB < best_tB:
                best_tB, cpu_batch[be] = tB, cB
        tB = best_tB * B / nb
        sims[be] = (sim1, t1, simB, tB, nb)
        extra = f" (+ {jit_times[be]:.2f} s JIT/cache load before)" if be in jit_times else ""
        label = f"batch {B} {tB:.2f} s" + (f" (extrap. from {nb})" if nb < B else "")
        if be not in (None, "numpy"):
            nbytes = sum(getattr(simB, f).nbytes for f in ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral"))
            label += (f" (best of 2; the first call, which also maps {nbytes / 1e6:.0f} MB of fresh output pages, "
                      f"took {first:.2f} s)")
        print(f"  simulate[{be or 'default'}]: single {t1:.3f} s, {label} "
              f"({int(np.sum(simB.diverged))} diverged){extra}")
        sys.stdout.flush()
    sim1, t_sim1, simB, t_simB, _ = sims[backends[0]]  # the base of the ratios
    ts = sim1.t
    # ---- reference: simulate at dt/4 (fastest backend) on [preset R0] + the first batch attitudes
    kw_ref = {} if backends[-1] is None else {"backend": backends[-1]}
    R0ref = np.concatenate([sc.R0[None], R0b[:nsub]])
    ref, t_ref = _timed(simulate, system, R0ref, np.zeros(R0ref.shape[:2] + (3,)), dt=REF_DT, t_end=t_end,
                        sample_dt=SAMPLE_DT, **kw_ref)
    print(f"  reference: simulate[{backends[-1] or 'default'}] dt={REF_DT:g}, {1 + nsub} runs, {t_ref:.2f} s")
    se_ref = sync_error(ref.R, net)  # (1 + sub, S)
    se_ref1, se_refB = se_ref[0], se_ref[1:]

    def acc1(R):
        return float(np.abs(sync_error(R, net) - se_ref1).max())

    def accB(Rs):  # Rs: list of (S, n, 3, 3) for the first len(Rs) batch runs
        return float(max(np.abs(sync_error(R, net) - se_refB[b]).max() for b, R in enumerate(Rs)))

    rows = []
    a_sim1 = acc1(sim1.R)
    a_simB = accB([simB.R[b] for b in range(nsub)])
    accs = {}
    for be, (s1, t1, sB, tB, nb) in sims.items():
        label = "simulate (vectorised RKMK4)" if be in (None, "numpy") else f"simulate backend={be}"
        accs[be] = (acc1(s1.R), accB([sB.R[b] for b in range(nsub)]))
        rows.append((label, t1, accs[be][0], tB, f"extrap. from {nb}" if nb < B else False, accs[be][1]))
    if len(sims) > 1:
        d_be = max(float(np.abs(sims[be][2].R[:nsub] - simB.R[:nsub]).max()) for be in backends[1:])
        d_1 = max(float(np.abs(sims[be][0].R - sim1.R).max()) for be in backends[1:])
        print(f"  max |R| difference between backends: single {d_1:.1e}, batch (first {nsub} runs) {d_be:.1e}")
    sys.stdout.flush()
    # ---- Python loop
    Rl1, t_l1 = _timed(loop_rkmk4, system, sc.R0, sc.w0, DT, t_end, SAMPLE_DT)
    t0 = time.perf_counter()
    RlB = [loop_rkmk4(system, R0b[b], zb[b], DT, t_end, SAMPLE_DT) for b in range(lsub)]
    t_lB = (time.perf_counter() - t0) * B / lsub
    d_same = float(np.abs(Rl1 - sim1.R).max())
    rows.append(("Python loop, same method", t_l1, acc1(Rl1), t_lB, f"extrap. from {lsub}", accB(RlB)))
    print(f"  python loop: single {t_l1:.2f} s; max |R_loop - R_simulate| = {d_same:.1e} (same method: roundoff)")
    sys.stdout.flush()

    # ---- JiTCDDE
    jit_note = ""
    jit_runs = {}
    try:
        import jitcdde  # noqa: F401

        dde, t_compile = _timed(build_jitcdde, system)
    except Exception as exc:  # noqa: BLE001 - report and continue
        dde, t_compile = None, float("nan")
        jit_note = f"JiTCDDE unavailable: {type(exc).__name__}: {exc}"
        print("  " + jit_note)
    if dde is not None:
        print(f"  JiTCDDE code generation + C compilation: {t_compile:.2f} s (not included below)")
        for rtol in (1e-8, 1e-10):
            try:
                Rj1, t_j1 = _best(3, run_jitcdde, dde, sc.R0, rtol, ts)
                t0, c0 = time.perf_counter(), time.process_time()
                RjB = [run_jitcdde(dde, R0b[b], rtol, ts) for b in range(sub)]
                t_jB = (time.perf_counter() - t0) * B / sub
                cpu_batch[f"jitcdde {rtol:g}"] = (time.process_time() - c0) * B / sub
                rows.append((f"JiTCDDE rtol={rtol:g} (quaternions)", t_j1, acc1(Rj1), t_jB, f"extrap. from {sub}",
                             accB(RjB)))
                jit_runs[rtol] = (t_j1, acc1(Rj1), t_jB, accB(RjB))
            except Exception as exc:  # noqa: BLE001
                print(f"  JiTCDDE rtol={rtol:g} failed: {type(exc).__name__}: {exc}")

    # ---- table
    ref_err = max(a_sim1, a_simB) / 255.0  # order 4: |y_dt - y_dt/4| ~ 255 |y_dt/4 - y|
    print()
    print(f"Accuracy = max_t |sync_error - sync_error_ref| at the {ts.size} sample times; reference = simulate "
          f"dt={REF_DT:g} (its error <~ {ref_err:.0e} by Richardson, all reference runs). Batch accuracy over the "
          f"first {max(sub, lsub)} (simulate), {lsub} (loop), {sub} (JiTCDDE) runs.")
    hdr = (f"{'method':36s} {'single [s]':>10s} {'x sim':>7s} {'accuracy':>9s} | {'batch ' + str(B) + ' [s]':>14s} "
           f"{'x sim':>7s} {'per run':>8s} {'accuracy':>9s}  note")
    print(hdr)
    print("-" * len(hdr))
    for name, t1, a1, tB, note, aB in rows:
        print(f"{name:36s} {t1:10.3f} {t1 / t_sim1:7.3g} {a1:9.1e} | {tB:14.2f} {tB / t_simB:7.3g} {tB / B:8.2g} "
              f"{aB:9.1e}  {note or 'measured'}")
    for be, tj in jit_times.items():
        print(f"{'simulate ' + be + ' JIT/cache load (once)':36s} {tj:10.3f}")
    if dde is not None:
        print(f"{'JiTCDDE codegen + compile (once)':36s} {t_compile:10.3f}")
    if jit_note:
        print(jit_note)
    print(f"(ratios 'x sim' are against simulate[{backends[0] or 'default'}]; its batch speed-up vs B single runs: "
          f"{B * t_sim1 / t_simB:.1f}x)")
    sys.stdout.flush()

    # ---- issue 8: one-time cost, size scaling, memory; then the targets as ratios
    fast = "numba" in sims
    if fast:
        bench_first_call(cold=not args.no_cold_compile)
    matched = None
    if fast and 1e-8 in jit_runs:
        # the coarsest step (dividing T and the sampling) that is still more accurate than JiTCDDE rtol=1e-8,
        # on the preset run and the accuracy subset; then the full batch at that step
        _, aj1, _, ajB = jit_runs[1e-8]
        R0s = np.concatenate([sc.R0[None], R0b[:nsub]])
        for dt_c in (0.025, 0.02, 1.0 / 60.0, 0.0125):
            tr = simulate(system, R0s, np.zeros(R0s.shape[:2] + (3,)), dt=dt_c, t_end=t_end, sample_dt=SAMPLE_DT,
                          backend="numba")
            a1c, aBc = acc1(tr.R[0]), accB([tr.R[1 + b] for b in range(nsub)])
            if a1c < aj1 and aBc < ajB:
                _, tBc = _timed(simulate, system, R0b, zb, dt=dt_c, t_end=t_end, sample_dt=SAMPLE_DT, backend="numba")
                matched = (dt_c, tBc, a1c, aBc)
                print(f"\naccuracy-matched batch: dt = {dt_c:.6g} is the coarsest of 0.025, 0.02, 1/60, 0.0125 "
                      f"more accurate than JiTCDDE rtol=1e-8 (single {a1c:.1e} < {aj1:.1e}, batch {aBc:.1e} < "
                      f"{ajB:.1e}); batch {B} at that step: {tBc:.2f} s")
                break
    fits = bench_scaling(args.quick) if fast and not args.no_scaling else None
    mem = bench_memory(B, t_end, args.seed) if not args.no_memory else None
    if fast:
        _targets(sims["numba"], accs["numba"], jit_times["numba"], jit_runs, t_compile if dde is not None else None,
                 B, t_end, fits, mem, matched, cpu_batch)
    print(f"\nat end: {load_average()}; total wall time of this benchmark {time.perf_counter() - wall0:.0f} s")
    return 0


def _targets(sim, acc, t_jit, jit_runs, t_compile, B, t_end, fits, mem, matched=None, cpu_batch=None):
    """Print each target of issue 8 as a ratio (all inputs measured in this run)."""
    _, t1, _, tB, _ = sim
    a1, aB = acc

    def verdict(ok):
        return "MET" if ok else "NOT MET"

    print(f"\nTargets of issue 8 (simulate[numba], horizon {t_end:g} s, dt = {DT:g}; measured above in this run)")
    for rtol, want, what in ((1e-10, 2.0, ">= 2x faster"), (1e-8, 1.0, "no slower")):
        if rtol in jit_runs:
            tj1, aj1, _, _ = jit_runs[rtol]
            print(f"  single run vs JiTCDDE rtol={rtol:g} integration: {tj1:.3f} s / {t1:.3f} s = {tj1 / t1:.1f}x "
                  f"(target {what}: {verdict(tj1 / t1 >= want)}); accuracy {a1:.1e} vs JiTCDDE {aj1:.1e}")
    one_time = f"JiTCDDE codegen + compile {t_compile:.2f} s per build" if t_compile is not None else ""
    print(f"  one-time cost: numba JIT/cache load {t_jit:.2f} s in this process (see the cache table above); "
          f"{one_time}")
    print(f"  batch of {B}: wall {tB:.2f} s on {os.cpu_count()} CPUs (target < 10 s: {verdict(tB < 10.0)}); "
          f"accuracy {aB:.1e}")
    if 1e-8 in jit_runs:
        _, _, tjB, ajB = jit_runs[1e-8]
        print(f"  batch vs looping JiTCDDE rtol=1e-8 (compiled once; time extrapolated from its subset): "
              f"{tjB:.1f} s / {tB:.2f} s = {tjB / tB:.1f}x (target >= 5x: {verdict(tjB / tB >= 5.0)}); accuracy "
              f"{aB:.1e} vs {ajB:.1e} ({'better' if aB < ajB else 'NOT better'})")
        cj, cf = (cpu_batch or {}).get("jitcdde 1e-08"), (cpu_batch or {}).get("numba")
        if cj and cf:
            cores = os.cpu_count() or 1
            print(f"  load-robust view (CPU seconds, all threads): JiTCDDE loop {cj:.1f} s CPU, simulate[numba] batch "
                  f"{cf:.1f} s CPU = {cj / cf:.1f}x per core; on {cores} idle cores the batch would take about "
                  f"{cf / cores:.1f} s wall (independent runs, one per thread) -> {cj / (cf / cores):.1f}x vs the "
                  f"single-threaded loop (estimate, not a measurement)")
        if matched:
            dt_c, tBc, _, aBc = matched
            print(f"  same at matched accuracy (dt = {dt_c:.6g}, still more accurate than that loop): {tjB:.1f} s / "
                  f"{tBc:.2f} s = {tjB / tBc:.1f}x (target >= 5x: {verdict(tjB / tBc >= 5.0)}); accuracy {aBc:.1e}")
    if fits:
        print("  cost vs n + |E|: fitted exponent (CPU time) " + ", ".join(f"{k} {v[0]:.2f}" for k, v in fits.items())
              + "; wall " + ", ".join(f"{k} {v[1]:.2f}" for k, v in fits.items())
              + " (target: linear, 1 +- 0.15 on CPU time: "
              + f"{verdict(all(abs(v[0] - 1.0) < 0.15 for v in fits.values()))})")
    if mem:
        print(f"  peak memory of the batch: {mem['peak'] / 1e6:.0f} MB (tracemalloc), of which sampled outputs "
              f"{mem['outputs'] / 1e6:.0f} MB")


if __name__ == "__main__":
    raise SystemExit(main())
