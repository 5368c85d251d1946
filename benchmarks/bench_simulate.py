"""Benchmark of ``attsync_verify.simulate`` on the paper system (preset ``paper-sim2``).

Run as ``python benchmarks/bench_simulate.py [--quick]``. Measured in one run:

* ``simulate``: one run (the preset's attitudes, w0 = 0, rest history), and a batch of
  B = 256 runs with Haar-random initial attitudes (w0 = 0, rest history), dt = 0.01; for
  each backend if ``simulate`` has a ``backend`` argument ("numpy", and "numba" when
  importable, whose JIT/cache-load time is printed separately).
* a straightforward per-body Python-loop implementation of the SAME method (RKMK4 in
  exponential coordinates, half-step ring buffer of delayed values, cubic Hermite
  midpoints, left limit of the history at t = 0), defined below.
* JiTCDDE (adaptive Bogacki-Shampine, compiled C) on the same system written in unit
  quaternions, at rtol = 1e-8 and 1e-10 (atol = rtol); code generation + compilation is
  timed separately (``automatic_anchor_helpers``; compiled in a temporary directory).
  Constant (rest) past; the derivative jump at t = 0 is handled with ``adjust_diff``
  over a 1e-7 s window (a negligible change of the history).

Accuracy: max over the sample times (every 0.1 s) of |sync_error - sync_error_ref|, where
the REFERENCE is ``simulate`` at dt = 0.0025 (= dt/4) on the same initial data. Its own
error is estimated by order-4 Richardson extrapolation, |sim(0.01) - ref| / 255.
For the batch, the Python loop and JiTCDDE are timed on a subset of the runs and the time
is extrapolated linearly to B runs (labelled "extrap."); batch accuracies are over the
subset.
"""

from __future__ import annotations

import argparse
import importlib.util
import inspect
import math
import os
import sys
import tempfile
import time
import warnings

import numpy as np

from attsync_verify import so3
from attsync_verify.metrics import sync_error
from attsync_verify.presets import preset
from attsync_verify.simulate import simulate

DT = 0.01
SAMPLE_DT = 0.1
REF_DT = DT / 4


# ============================================================================ Python loop
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _hat(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _exp(v):
    """Rodrigues: exp(S(v))."""
    th = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if th < 1e-6:
        a, b = 1.0 - th * th / 6.0, 0.5 - th * th / 24.0
    else:
        a, b = math.sin(th) / th, 2.0 * math.sin(0.5 * th) ** 2 / (th * th)
    K = _hat(v)
    return np.eye(3) + a * K + b * (K @ K)


def _log_small(R):
    """Rotation vector of R (angle < pi/2: a one-step increment)."""
    sv = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = math.sqrt(sv @ sv)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    if c < 0:
        return so3.log(R)
    th = math.atan2(s, c)
    f = 1.0 + th * th / 6.0 + 7.0 * th**4 / 360.0 if th < 1e-4 else th / s
    return f * sv


def _dexpinv(u, w):
    uw = _cross(u, w)
    return w + 0.5 * uw + _cross(u, uw) / 12.0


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
        return Hinv[i] @ (_cross(H[i] @ w, w) + tau)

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
                v1 = _log_small(Rp.T @ Ri)
                R_mid = Rp @ _exp(0.5 * v1 + dt * (wp - _dexpinv(v1, wi)) / 8.0)
                w_mid = 0.5 * (wp + wi) + dt * (ap - a_end) / 8.0
                bufR[s_mid, i] = R_mid
                bufv[s_mid, i] = R_mid @ w_mid
            if k == N:
                continue
            u2 = half * wi
            w2 = wi + half * a0
            O2 = _dexpinv(u2, w2)
            a2 = acc(i, Ri @ _exp(u2), w2, dh)
            u3 = half * O2
            w3 = wi + half * a2
            O3 = _dexpinv(u3, w3)
            a3 = acc(i, Ri @ _exp(u3), w3, dh)
            u4 = dt * O3
            w4 = wi + dt * a3
            O4 = _dexpinv(u4, w4)
            a4 = acc(i, Ri @ _exp(u4), w4, d1, left0=d1_left0)
            prev[i] = (Ri, wi, a0)
            R[i] = Ri @ _exp(dt / 6.0 * (wi + 2 * O2 + 2 * O3 + O4))
            w[i] = wi + dt / 6.0 * (a0 + 2 * a2 + 2 * a3 + a4)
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


# ============================================================================ driver
def _timed(fn, *a, **kw):
    t0 = time.perf_counter()
    r = fn(*a, **kw)
    return r, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="10 s horizon and small subsets (~1 min)")
    ap.add_argument("--t-end", type=float, default=None, help="horizon (default 80 s, 10 s with --quick)")
    ap.add_argument("--batch", type=int, default=256, help="batch size B for simulate (default 256)")
    ap.add_argument("--subset", type=int, default=None, help="runs of the batch timed with JiTCDDE (default 8; 4 quick)")
    ap.add_argument("--loop-subset", type=int, default=None,
                    help="runs of the batch timed with the Python loop (default 4; 2 quick)")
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
    print(f"numpy {np.__version__}, python {sys.version.split()[0]}")
    sys.stdout.flush()

    # ---- simulate, per available backend (the `backend` argument is optional in simulate's API)
    if "backend" in inspect.signature(simulate).parameters:
        backends = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") is not None else [])
    else:
        backends = [None]
    sims = {}
    jit_times = {}
    for be in backends:
        kw = {} if be is None else {"backend": be}
        if be == "numba":  # JIT compilation (or loading numba's on-disk cache), timed apart
            _, jit_times[be] = _timed(simulate, system, sc.R0, sc.w0, dt=DT, t_end=SAMPLE_DT, sample_dt=SAMPLE_DT, **kw)
        sim1, t1 = _timed(simulate, system, sc.R0, sc.w0, dt=DT, t_end=t_end, sample_dt=SAMPLE_DT, **kw)
        simB, tB = _timed(simulate, system, R0b, zb, dt=DT, t_end=t_end, sample_dt=SAMPLE_DT, **kw)
        sims[be] = (sim1, t1, simB, tB)
        extra = f" (+ {jit_times[be]:.2f} s JIT/cache load before)" if be in jit_times else ""
        print(f"  simulate[{be or 'default'}]: single {t1:.2f} s, batch {B} {tB:.2f} s "
              f"({sum(st != 'ok' for st in simB.status)} diverged){extra}")
        sys.stdout.flush()
    sim1, t_sim1, simB, t_simB = sims[backends[0]]  # the base of the ratios
    ts = sim1.t
    # ---- reference: simulate at dt/4 (fastest backend) on [preset R0] + the first batch attitudes
    kw_ref = {} if backends[-1] is None else {"backend": backends[-1]}
    R0ref = np.concatenate([sc.R0[None], R0b[:max(sub, lsub)]])
    ref, t_ref = _timed(simulate, system, R0ref, np.zeros(R0ref.shape[:2] + (3,)), dt=REF_DT, t_end=t_end,
                        sample_dt=SAMPLE_DT, **kw_ref)
    print(f"  reference: simulate[{backends[-1] or 'default'}] dt={REF_DT:g}, {1 + max(sub, lsub)} runs, {t_ref:.2f} s")
    se_ref = sync_error(ref.R, net)  # (1 + sub, S)
    se_ref1, se_refB = se_ref[0], se_ref[1:]

    def acc1(R):
        return float(np.abs(sync_error(R, net) - se_ref1).max())

    def accB(Rs):  # Rs: list of (S, n, 3, 3) for the first len(Rs) batch runs
        return float(max(np.abs(sync_error(R, net) - se_refB[b]).max() for b, R in enumerate(Rs)))

    rows = []
    a_sim1 = acc1(sim1.R)
    a_simB = accB([simB.R[b] for b in range(max(sub, lsub))])
    for be, (s1, t1, sB, tB) in sims.items():
        label = "simulate (vectorised RKMK4)" if be in (None, "numpy") else f"simulate backend={be}"
        rows.append((label, t1, acc1(s1.R), tB, False, accB([sB.R[b] for b in range(max(sub, lsub))])))
    if len(sims) > 1:
        d_be = max(float(np.abs(sims[be][2].R - simB.R).max()) for be in backends[1:])
        print(f"  max |R| difference between backends (batch): {d_be:.1e}")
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
                Rj1, t_j1 = _timed(run_jitcdde, dde, sc.R0, rtol, ts)
                t0 = time.perf_counter()
                RjB = [run_jitcdde(dde, R0b[b], rtol, ts) for b in range(sub)]
                t_jB = (time.perf_counter() - t0) * B / sub
                rows.append((f"JiTCDDE rtol={rtol:g} (quaternions)", t_j1, acc1(Rj1), t_jB, f"extrap. from {sub}",
                             accB(RjB)))
            except Exception as exc:  # noqa: BLE001
                print(f"  JiTCDDE rtol={rtol:g} failed: {type(exc).__name__}: {exc}")

    # ---- table
    ref_err = max(a_sim1, a_simB) / 255.0  # order 4: |y_dt - y_dt/4| ~ 255 |y_dt/4 - y|
    print()
    print(f"Accuracy = max_t |sync_error - sync_error_ref| at the {ts.size} sample times; reference = simulate "
          f"dt={REF_DT:g} (its error <~ {ref_err:.0e} by Richardson, all reference runs). Batch accuracy over the first "
          f"{max(sub, lsub)} (simulate), {lsub} (loop), {sub} (JiTCDDE) runs.")
    hdr = f"{'method':36s} {'single [s]':>10s} {'x sim':>7s} {'accuracy':>9s} | {'batch ' + str(B) + ' [s]':>14s} {'x sim':>7s} {'per run':>8s} {'accuracy':>9s}  note"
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
          f"{B * t_sim1 / t_simB:.1f}x; total wall time of this "
          f"benchmark {time.perf_counter() - wall0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
