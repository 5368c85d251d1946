"""Compiled (numba) time loop of the delayed closed loop (1), (2), (6): the same algorithm as
the numpy loop :mod:`attsync_verify.sim.numpy_loop` (built on :mod:`attsync_verify.sim.rkmk4`),
written out on scalars for speed and differential-tested against it (tests/test_fast.py).

What is identical
-----------------
RKMK4 in exponential coordinates (``du/dt = w + u x w / 2 + u x (u x w) / 12``), the ring
buffer of half-step delayed values (grid values stored exactly, midpoints from the cubic
Hermite interpolant on ``w`` and, on SO(3), in the exponential coordinates of the interval),
the left limit at ``t = 0`` (extra derivative at ``k == m``, stage 4 of step ``m - 1``), the
running Simpson integral of ``|w_j|^2`` (:func:`attsync_verify.sim.quadrature.simpson_panel`,
compiled), sampling, and divergence freezing. Rodrigues' formula and the two-branch logarithm
are written out with the same formulas as :mod:`attsync_verify.core.so3` (numpy's ``sinc``
rounding for angles >= 0.1; below, the Taylor series of ``sin t / t`` and ``(1 - cos t)/t^2``
to t^8, whose truncation is < 3e-18), so the two paths agree to rounding (about 3e-14 over
80 s on the paper system).

What differs (exactly equivalent in exact arithmetic)
------------------------------------------------------
* Neighbour sums ``sum_{j in N_i} R_j(t-T)`` and ``sum_{j in N_i} (R_j w_j)(t-T)`` (the
  factorisation of eq. (6) used by :mod:`attsync_verify.core.control`) are computed once per
  half-step slot from the network's CSR rows (``indptr``, ``dst``), in the order of
  :meth:`Network.pair_sum <attsync_verify.core.network.Network.pair_sum>`, instead of at every
  stage that reads the slot. Cost per step is O(n + |E|); memory per run O((n + |E|) + n T/dt).
* Loop order: the law at time t reads the current state of body i and only delayed values of
  the others, so each step is a pass over the bodies (pass A: derivative at t_k, Hermite
  midpoint of the last interval, sampling; pass B: the RK stages and the update) with the
  neighbour sums of the written slots in between, on per-body scalar state.
* Storage order: from :data:`~attsync_verify.sim.ordering.REORDER_MIN` bodies on, the bodies are
  stored in reverse Cuthill-McKee order (:func:`~attsync_verify.sim.ordering.locality_order`:
  neighbours close in memory), each CSR row keeping
  its terms in the network's order, and written back in the caller's order when sampled.

Threads (results never depend on them)
--------------------------------------
Each body's floating-point operations are the same whoever runs them, and the only
reductions over bodies (divergence flag, orthogonality error) are ``and``/``max``, which are
exact; so every schedule below gives bitwise identical results (tests/test_scale.py):

* runs of a batch shared among threads (run ``b`` on thread ``b mod n_threads``), each run on one
  thread with its own ring buffer; a run stops at its own divergence;
* a single large run (``n >= BODY_PARALLEL_MIN``, fewer runs than threads) split into blocks
  of bodies, one per thread, with a barrier every C steps. The law reads other bodies only
  through slots at least ``T - dt`` old, so threads may run C steps apart: at the start of a
  chunk each thread takes the neighbour sums, for its own rows, of the slots written in the
  previous chunk (complete on every thread). With ``m = T/dt`` a slot written in a chunk is
  first read ``m - 1`` steps later, and the ring of ``2m + 4`` half-step slots is overwritten
  ``m + 2`` steps later, so ``C = min(m - 1, (m + 2) // 2)`` keeps every read after its write
  and before its overwrite (:func:`chunk_steps`; 51 steps at ``T/dt = 100``). At ``T/dt = 1``
  a step is split in two halves with a barrier between.

Threads are plain Python threads calling GIL-free kernels, not numba's ``parallel=True``: numba's
OpenMP threading layer (the default here) kills any child forked after a parallel region
("fork() called from a process already using GNU OpenMP"), which would break process-pool
executors, and its workqueue layer aborts on concurrent callers (threaded executors).

Compilation is cached on disk (``cache=True``): in ``attsync_verify/sim/__pycache__`` next to
this file, or in ``$NUMBA_CACHE_DIR`` when that is set.
"""

from __future__ import annotations

import threading
from collections import namedtuple
from collections.abc import Callable

import numba
import numpy as np
from numba import njit

from ..errors import IntegrationError
from .ordering import locality_order
from .problem import LoopResult, Problem, Progress
from .scalar_ops import dexpinv3, law_acceleration, log_rel, panel, right_exp_from

__all__ = ["integrate", "BODY_PARALLEL_MIN", "default_threads", "on_threads", "chunk_steps"]

#: A single run is split into blocks of bodies among threads from this many bodies on (below,
#: the per-step barrier costs more than the second core gains).
BODY_PARALLEL_MIN = 512

# read-only parameters of a batch (U distinct systems; `which` maps runs to them)
_Model = namedtuple("_Model", "kv kP KDP H Hi which deg indptr indices m dt N sample_every omega orig")
# initial data: R0 (B, n, 3, 3), w0 (B, n, 3); history tables of the non-rest runs (hidx >= 0)
_Init = namedtuple("_Init", "R0 w0 hidx HR Hw")
# one run's state: the ring of half-step slots, their neighbour sums, the left limit at t = 0,
# the running integral Q, the state and the previous state
_Ring = namedtuple("_Ring", "bufR bufw bufv sumR sumv sumRl svl Q R w Rp wp ap a0 tau")
# sampled outputs (B, S, n, ...)
_Out = namedtuple("_Out", "R w tau Rd wd I")


@njit(cache=True, error_model="numpy", nogil=True)
def _new_ring(n, m):
    L = 2 * m + 4
    return _Ring(np.empty((L, n, 3, 3)), np.empty((L, n, 3)), np.empty((L, n, 3)), np.empty((L, n, 3, 3)),
                 np.empty((L, n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)), np.zeros((m + 2, n)),
                 np.empty((n, 3, 3)), np.empty((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3)),
                 np.empty((n, 3)), np.empty((n, 3)))


@njit(cache=True, error_model="numpy", inline="always")
def _put(bR, bw, bv, i, R, w):
    """Slot values of body ``i``: ``R``, ``w`` and ``v = R w``."""
    for r in range(3):
        bw[i, r] = w[r]
        for c in range(3):
            bR[i, r, c] = R[r, c]
    for r in range(3):
        bv[i, r] = R[r, 0] * w[0] + R[r, 1] * w[1] + R[r, 2] * w[2]


@njit(cache=True, error_model="numpy", inline="always")
def _sums_of(bR, bv, indptr, indices, lo, hi, outR, outv):
    """Rows ``lo..hi-1`` of the neighbour sums of one slot (CSR rows, in ``dst`` order, from 0)."""
    for i in range(lo, hi):
        for r in range(3):
            outv[i, r] = 0.0
            for c in range(3):
                outR[i, r, c] = 0.0
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            for r in range(3):
                outv[i, r] += bv[j, r]
                for c in range(3):
                    outR[i, r, c] += bR[j, r, c]


@njit(cache=True, error_model="numpy", nogil=True)
def _init_run(b, model, init, ring):
    """Run ``b``'s history half-steps into the ring (right limit at 0 in slot 0), their sums,
    the left-limit sums, the history integral and the initial state."""
    m = model.m
    L = ring.bufR.shape[0]
    LQ = ring.Q.shape[0]
    n = init.R0.shape[1]
    h = init.hidx[b]
    zero = np.zeros((n, 3))
    for k in range(2 * m + 1):
        s = (k - 2 * m) % L
        for i in range(n):
            if k == 2 * m:
                _put(ring.bufR[s], ring.bufw[s], ring.bufv[s], i, init.R0[b, i], init.w0[b, i])
            elif h < 0:  # rest history: R(s) = R(0), w(s) = 0
                _put(ring.bufR[s], ring.bufw[s], ring.bufv[s], i, init.R0[b, i], zero[i])
            else:
                _put(ring.bufR[s], ring.bufw[s], ring.bufv[s], i, init.HR[h, k, i], init.Hw[h, k, i])
        _sums_of(ring.bufR[s], ring.bufv[s], model.indptr, model.indices, 0, n, ring.sumR[s], ring.sumv[s])
    # the left limit at t = 0 (the history's end value)
    lR = np.empty((n, 3, 3))
    lw = np.empty((n, 3))
    lv = np.empty((n, 3))
    for i in range(n):
        if h < 0:
            _put(lR, lw, lv, i, init.R0[b, i], zero[i])
        else:
            _put(lR, lw, lv, i, init.HR[h, 2 * m, i], init.Hw[h, 2 * m, i])
    _sums_of(lR, lv, model.indptr, model.indices, 0, n, ring.sumRl, ring.svl)
    # cumulative Simpson integral of |w|^2 of the history, at grid points
    half = 0.5 * model.dt
    for i in range(n):
        q = 0.0
        for k in range(m):
            ring.Q[(k - m) % LQ, i] = q
            if h >= 0:
                x0 = init.Hw[h, 2 * k, i, 0] * init.Hw[h, 2 * k, i, 0] + init.Hw[h, 2 * k, i, 1] \
                    * init.Hw[h, 2 * k, i, 1] + init.Hw[h, 2 * k, i, 2] * init.Hw[h, 2 * k, i, 2]
                x1 = init.Hw[h, 2 * k + 1, i, 0] * init.Hw[h, 2 * k + 1, i, 0] + init.Hw[h, 2 * k + 1, i, 1] \
                    * init.Hw[h, 2 * k + 1, i, 1] + init.Hw[h, 2 * k + 1, i, 2] * init.Hw[h, 2 * k + 1, i, 2]
                x2 = init.Hw[h, 2 * k + 2, i, 0] * init.Hw[h, 2 * k + 2, i, 0] + init.Hw[h, 2 * k + 2, i, 1] \
                    * init.Hw[h, 2 * k + 2, i, 1] + init.Hw[h, 2 * k + 2, i, 2] * init.Hw[h, 2 * k + 2, i, 2]
            else:
                x0 = x1 = x2 = 0.0
            q = q + panel(x0, x1, x2, half)
        ring.Q[0, i] = q  # int_{-T}^{0} |w|^2 of the history (slot 0 = time 0)
    for i in range(n):
        for r in range(3):
            ring.w[i, r] = init.w0[b, i, r]
            ring.wp[i, r] = 0.0
            ring.ap[i, r] = 0.0
            for c in range(3):
                ring.R[i, r, c] = init.R0[b, i, r, c]
                ring.Rp[i, r, c] = 0.0


@njit(cache=True, error_model="numpy", nogil=True)
def _steps(k0, k1, kprev, b, lo, hi, mode, model, ring, out, E):
    """Steps ``k0 <= k < k1`` of run ``b`` for bodies (and neighbour-sum rows) ``lo..hi-1``.

    Each step is pass A (derivative at t_k, Hermite midpoint of interval k-1, the running
    integral, sampling), then pass B (the RKMK4 stages and the update into slot 2(k+1)). The
    neighbour sums of a written slot are taken, by ``mode``: 0, right after the pass that wrote
    it (one thread, any ``T/dt``); 1, at the start of the next chunk, for the slots written in
    steps ``kprev <= k < k0`` (blocks of bodies on threads, chunks of :func:`chunk_steps` steps,
    ``T/dt >= 2``); 2 and 3 run pass A, resp. pass B, of the single step ``k0`` (blocks at
    ``T/dt = 1``, with a barrier between the two).

    Returns ``(k_failed or -1, e)``: the first step at which a body diverged, and the largest
    ``|R^T R - I|`` entry over the completed steps; ``E[k - k0]`` (when ``E`` has room) receives
    each step's value for these bodies. One function (not passes called per step): the
    compiled loop is a third faster that way for small networks.
    """
    m = model.m
    dt = model.dt
    se = model.sample_every
    L = ring.bufR.shape[0]
    LQ = ring.Q.shape[0]
    u = model.which[b]
    kvb = model.kv[u]
    kPb = model.kP[u]
    KDPb = model.KDP[u]
    Hb = model.H[u]
    Hib = model.Hi[u]
    deg = model.deg
    omega = model.omega
    N = model.N
    orig = model.orig
    half = 0.5 * dt
    bR = ring.bufR
    bw = ring.bufw
    R = ring.R
    w = ring.w
    Rp = ring.Rp
    wp = ring.wp
    ap = ring.ap
    Qb = ring.Q
    a0 = ring.a0
    tau = ring.tau
    lv = np.empty(3)
    Rs = np.empty((1, 3, 3))
    indptr = model.indptr
    indices = model.indices
    emax = 0.0
    if mode == 1:
        for k in range(kprev, k0):
            if k < N:
                s = (2 * (k + 1)) % L  # grid k + 1, from pass B of step k
                _sums_of(ring.bufR[s], ring.bufv[s], indptr, indices, lo, hi, ring.sumR[s], ring.sumv[s])
            if k >= 1:
                s = (2 * (k - 1) + 1) % L  # midpoint of interval k - 1, from pass A of step k
                _sums_of(ring.bufR[s], ring.bufv[s], indptr, indices, lo, hi, ring.sumR[s], ring.sumv[s])
    for k in range(k0, k1):
        if mode != 3:
            if k >= 1 and mode != 1:
                s = (2 * k) % L
                _sums_of(ring.bufR[s], ring.bufv[s], indptr, indices, lo, hi, ring.sumR[s], ring.sumv[s])
            # ---- pass A
            d0 = (2 * (k - m)) % L
            s_mid = (2 * (k - 1) + 1) % L
            kq = k % LQ
            kq1 = (k - 1) % LQ
            kqm = (k - m) % LQ
            sample = k % se == 0
            j = k // se
            sRd0 = ring.sumR[d0]
            svd0 = ring.sumv[d0]
            bRmid = bR[s_mid]
            bwmid = bw[s_mid]
            bvmid = ring.bufv[s_mid]
            for i in range(lo, hi):
                w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
                x0, x1, x2, t0, t1, t2 = law_acceleration(R, i, w0, w1, w2, sRd0, svd0, i, kvb, kPb, KDPb, Hb, Hib,
                                                          deg[i])
                a0[i, 0] = x0
                a0[i, 1] = x1
                a0[i, 2] = x2
                if k > 0:
                    if k == m:  # end derivative of the interval [T - dt, T] uses the left limit at 0
                        e0, e1, e2, _, _, _ = law_acceleration(R, i, w0, w1, w2, ring.sumRl, ring.svl, i, kvb, kPb,
                                                               KDPb, Hb, Hib, deg[i])
                    else:
                        e0, e1, e2 = x0, x1, x2
                    log_rel(Rp, R, i, lv)
                    u0, u1, u2 = dexpinv3(lv[0], lv[1], lv[2], w0, w1, w2)
                    p0 = 0.5 * lv[0] + dt * (wp[i, 0] - u0) / 8.0
                    p1 = 0.5 * lv[1] + dt * (wp[i, 1] - u1) / 8.0
                    p2 = 0.5 * lv[2] + dt * (wp[i, 2] - u2) / 8.0
                    right_exp_from(Rp, i, p0, p1, p2, bRmid, i)
                    m0 = 0.5 * (wp[i, 0] + w0) + dt * (ap[i, 0] - e0) / 8.0
                    m1 = 0.5 * (wp[i, 1] + w1) + dt * (ap[i, 1] - e1) / 8.0
                    m2 = 0.5 * (wp[i, 2] + w2) + dt * (ap[i, 2] - e2) / 8.0
                    bwmid[i, 0] = m0
                    bwmid[i, 1] = m1
                    bwmid[i, 2] = m2
                    for r in range(3):
                        bvmid[i, r] = bRmid[i, r, 0] * m0 + bRmid[i, r, 1] * m1 + bRmid[i, r, 2] * m2
                    q0 = wp[i, 0] * wp[i, 0] + wp[i, 1] * wp[i, 1] + wp[i, 2] * wp[i, 2]
                    q1 = m0 * m0 + m1 * m1 + m2 * m2
                    q2 = w0 * w0 + w1 * w1 + w2 * w2
                    Qb[kq, i] = Qb[kq1, i] + panel(q0, q1, q2, half)
                tau[i, 0] = t0
                tau[i, 1] = t1
                tau[i, 2] = t2
            if sample:  # a loop of its own: stores to the outputs would otherwise slow the loop above
                for i in range(lo, hi):
                    oi = orig[i]  # the body's index in the caller's order
                    for r in range(3):
                        out.w[b, j, oi, r] = w[i, r]
                        out.tau[b, j, oi, r] = tau[i, r]
                        out.wd[b, j, oi, r] = bw[d0, i, r]
                        for c in range(3):
                            out.R[b, j, oi, r, c] = R[i, r, c]
                            out.Rd[b, j, oi, r, c] = bR[d0, i, r, c]
                    out.I[b, j, oi] = Qb[kq, i] - Qb[kqm, i]
        if mode == 2 or k >= N:
            continue
        if k >= 1 and (mode == 0 or mode == 3):
            s = (2 * k - 1) % L
            _sums_of(ring.bufR[s], ring.bufv[s], indptr, indices, lo, hi, ring.sumR[s], ring.sumv[s])
        # ---- pass B
        dh = (2 * (k - m) + 1) % L
        if k + 1 - m == 0:  # stage 4 of step m - 1 reads t = 0 from the left
            sR4 = ring.sumRl
            sv4 = ring.svl
        else:
            d1 = (2 * (k + 1 - m)) % L
            sR4 = ring.sumR[d1]
            sv4 = ring.sumv[d1]
        sRh = ring.sumR[dh]
        svh = ring.sumv[dh]
        s_new = (2 * (k + 1)) % L
        Rn = ring.bufR[s_new]
        wn = ring.bufw[s_new]
        vn = ring.bufv[s_new]
        ok = True
        e = 0.0
        for i in range(lo, hi):
            w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
            b0, b1, b2 = a0[i, 0], a0[i, 1], a0[i, 2]
            # stage 2
            u0, u1, u2 = half * w0, half * w1, half * w2
            right_exp_from(R, i, u0, u1, u2, Rs, 0)
            y0, y1, y2 = w0 + half * b0, w1 + half * b1, w2 + half * b2
            o20, o21, o22 = dexpinv3(u0, u1, u2, y0, y1, y2)
            c0, c1, c2, _, _, _ = law_acceleration(Rs, 0, y0, y1, y2, sRh, svh, i, kvb, kPb, KDPb, Hb, Hib,
                                                   deg[i])
            # stage 3
            u0, u1, u2 = half * o20, half * o21, half * o22
            right_exp_from(R, i, u0, u1, u2, Rs, 0)
            y0, y1, y2 = w0 + half * c0, w1 + half * c1, w2 + half * c2
            o30, o31, o32 = dexpinv3(u0, u1, u2, y0, y1, y2)
            f0, f1, f2, _, _, _ = law_acceleration(Rs, 0, y0, y1, y2, sRh, svh, i, kvb, kPb, KDPb, Hb, Hib,
                                                   deg[i])
            # stage 4
            u0, u1, u2 = dt * o30, dt * o31, dt * o32
            right_exp_from(R, i, u0, u1, u2, Rs, 0)
            y0, y1, y2 = w0 + dt * f0, w1 + dt * f1, w2 + dt * f2
            o40, o41, o42 = dexpinv3(u0, u1, u2, y0, y1, y2)
            g0, g1, g2, _, _, _ = law_acceleration(Rs, 0, y0, y1, y2, sR4, sv4, i, kvb, kPb, KDPb, Hb, Hib,
                                                   deg[i])
            # update
            u0 = dt / 6.0 * (w0 + 2 * o20 + 2 * o30 + o40)
            u1 = dt / 6.0 * (w1 + 2 * o21 + 2 * o31 + o41)
            u2 = dt / 6.0 * (w2 + 2 * o22 + 2 * o32 + o42)
            n0 = w0 + dt / 6.0 * (b0 + 2 * c0 + 2 * f0 + g0)
            n1 = w1 + dt / 6.0 * (b1 + 2 * c1 + 2 * f1 + g1)
            n2 = w2 + dt / 6.0 * (b2 + 2 * c2 + 2 * f2 + g2)
            if not (abs(n0) < omega and abs(n1) < omega and abs(n2) < omega):
                ok = False  # also catches NaN
            right_exp_from(R, i, u0, u1, u2, Rn, i)
            for r in range(3):
                for c in range(3):
                    x = Rn[i, r, c]
                    if not np.isfinite(x):
                        ok = False
                    y = Rn[i, 0, r] * Rn[i, 0, c] + Rn[i, 1, r] * Rn[i, 1, c] + Rn[i, 2, r] * Rn[i, 2, c]
                    if r == c:
                        y -= 1.0
                    y = abs(y)
                    if y > e:
                        e = y
            # commit body i (after a divergence nothing of the run is used any more)
            for r in range(3):
                wp[i, r] = w[i, r]
                ap[i, r] = a0[i, r]
                for c in range(3):
                    Rp[i, r, c] = R[i, r, c]
                    R[i, r, c] = Rn[i, r, c]
            w[i, 0] = n0
            w[i, 1] = n1
            w[i, 2] = n2
            wn[i, 0] = n0
            wn[i, 1] = n1
            wn[i, 2] = n2
            for r in range(3):
                vn[i, r] = Rn[i, r, 0] * n0 + Rn[i, r, 1] * n1 + Rn[i, r, 2] * n2
        if k - k0 < E.shape[0]:
            E[k - k0] = e
        if not ok:
            return k, emax
        if e > emax:
            emax = e
    return -1, emax


def chunk_steps(m: int) -> int:
    """Steps between two barriers when the bodies of one run are split among threads: the
    largest chunk that reads no slot written in it (``T/dt - 1``) and overwrites no slot whose
    neighbour sums another thread may still be taking (``(T/dt + 2) // 2``); 0 at ``T/dt = 1``
    (then two barriers per step)."""
    return max(0, min(m - 1, (m + 2) // 2))


@njit(cache=True, error_model="numpy", nogil=True)
def _advance(k0, k1, b, model, ring, out, orth):
    """Steps ``k0 <= k < k1`` of run ``b`` on one thread; returns ``(k_failed or -1, orth)``."""
    zero = np.int64(0)  # not the literal 0: one specialization of _steps serves both schedules (compile time)
    kf, e = _steps(k0, k1, zero, b, zero, ring.R.shape[0], zero, model, ring, out, np.empty(0))
    return kf, max(orth, e)


@njit(cache=True, error_model="numpy", nogil=True)
def _runs_strided(start, stride, model, init, out, failed, orth):
    """Whole runs ``start, start + stride, ...`` of the batch, one ring buffer reused run after run."""
    B, n = init.R0.shape[:2]
    ring = _new_ring(n, model.m)
    for b in range(start, B, stride):
        _init_run(b, model, init, ring)
        failed[b], orth[b] = _advance(np.int64(0), model.N + 1, b, model, ring, out, 0.0)  # not a literal 0


def default_threads() -> int:
    """Threads of the compiled loop: ``numba.config.NUMBA_NUM_THREADS`` (the CPU count, or the
    environment variable ``NUMBA_NUM_THREADS``; the executors set it per worker)."""
    # set at import time by numba's config reloader (mypy does not follow numba: pyproject.toml)
    return max(1, int(numba.config.NUMBA_NUM_THREADS))


def _c(x, dtype=np.float64):
    """A C-contiguous, writable array: read-only inputs (a network's CSR arrays) are copied, so every call
    compiles against ONE signature (numba types a read-only array differently; a second signature would
    compile the whole time loop again, about 20 s)."""
    return np.require(x, dtype=dtype, requirements=("C", "W"))


def _run_blocks(b, model, init, out, n_threads, progress_step):
    """Run ``b`` with its bodies split in ``n_threads`` blocks, one per thread (this one is block 0),
    with a barrier every :func:`chunk_steps` steps."""
    n = init.R0.shape[1]
    ring = _new_ring(n, model.m)
    _init_run(b, model, init, ring)
    edges = np.linspace(0, n, n_threads + 1).round().astype(np.int64)
    C = chunk_steps(model.m)
    fails = np.full((2, n_threads), -1, dtype=np.int64)  # by chunk parity: a thread may be one chunk ahead
    result = {"failed": -1}
    orths = [0.0] * n_threads
    barrier = threading.Barrier(n_threads)
    N = model.N

    def worker(t):
        lo, hi = int(edges[t]), int(edges[t + 1])
        o = 0.0
        E = np.zeros(max(C, 1))
        try:
            kprev = k0 = 0
            c = 0
            while k0 <= N:
                if C == 0:  # T/dt = 1: the two halves of a step with a barrier between
                    k1 = k0 + 1
                    _steps(k0, k1, k0, b, lo, hi, 2, model, ring, out, E)
                    barrier.wait()
                    kf, _ = _steps(k0, k1, k0, b, lo, hi, 3, model, ring, out, E)
                else:
                    k1 = min(N + 1, k0 + C)
                    kf, _ = _steps(k0, k1, kprev, b, lo, hi, 1, model, ring, out, E)
                fails[c % 2, t] = kf
                barrier.wait()
                bad = fails[c % 2][fails[c % 2] >= 0]
                first = int(bad.min()) if bad.size else -1
                upto = min(first if first >= 0 else k1, N)  # steps whose update counts: before the failure
                if upto > k0:
                    o = max(o, float(E[:upto - k0].max()))
                if first >= 0:
                    result["failed"] = first
                    break
                if t == 0 and progress_step is not None:
                    progress_step(k1 - 1)
                kprev, k0, c = k0, k1, c + 1
        except threading.BrokenBarrierError:
            return
        except BaseException:
            barrier.abort()
            raise
        finally:
            orths[t] = o

    on_threads(worker, n_threads)
    return result["failed"], max(orths)


def on_threads(worker: Callable[[int], object], count: int) -> None:
    """``worker(t)`` for ``t = 0 .. count - 1``: ``t = 0`` on this thread, the others on new threads,
    every one joined before returning (also when this thread's part raises)."""
    threads = [threading.Thread(target=worker, args=(t,)) for t in range(1, count)]
    for th in threads:
        th.start()
    try:
        worker(0)
    finally:
        for th in threads:
            th.join()


def integrate(problem: Problem, progress: Progress | None = None, *, threads: int | None = None) -> LoopResult:
    """Compiled twin of :func:`attsync_verify.sim.numpy_loop.integrate`; same problem, same dict.

    Parameters
    ----------
    problem : :class:`attsync_verify.sim.problem.Problem`
        the validated runs (params, R0, w0, hidx, HR, Hw, m, dt, N, sample_every, divergence_omega).
    progress : optional callback with the completed fraction (0..1).
    threads : threads to use (default :func:`default_threads`); results do not depend on it.

    Returns
    -------
    dict with ``R``, ``w``, ``tau``, ``R_delayed``, ``w_delayed``, ``delay_integral`` of shape
    ``(B, S, n, ...)`` and ``diverged``, ``diverged_time``, ``orthogonality_error`` of shape ``(B,)``.
    """
    p = problem.params
    net = p.network
    B, n = problem.R0.shape[:2]
    m, N, se = int(problem.m), int(problem.N), int(problem.sample_every)
    dt = float(problem.dt)
    order, indptr, indices = locality_order(net)
    model = _Model(_c(p.k_v), _c(p.k_P), _c(p.KDP[:, order]), _c(p.H[:, order]), _c(p.H_inv[:, order]),
                   _c(p.which, np.int64), _c(net.degrees[order], np.float64), _c(indptr, np.int64),
                   _c(indices, np.int64), m, dt, N, se,
                   float(problem.divergence_omega), _c(order, np.int64))
    init = _Init(_c(problem.R0[:, order]), _c(problem.w0[:, order]), _c(problem.hidx, np.int64),
                 _c(problem.HR[:, :, order]), _c(problem.Hw[:, :, order]))
    S = N // se + 1
    # every entry is written by the kernel (samples) or NaN-filled below (after a divergence)
    out = _Out(np.empty((B, S, n, 3, 3)), np.empty((B, S, n, 3)), np.empty((B, S, n, 3)), np.empty((B, S, n, 3, 3)),
               np.empty((B, S, n, 3)), np.empty((B, S, n)))
    failed = np.full(B, -1, dtype=np.int64)
    orth = np.zeros(B)
    n_threads = max(1, default_threads() if threads is None else int(threads))
    total = max(1, B * (N + 1))
    every = max(1, N // 100)
    if B and n_threads > 1 and B < n_threads and n >= BODY_PARALLEL_MIN:
        block_threads = min(n_threads, max(1, n // (BODY_PARALLEL_MIN // 2)))
        for b in range(B):
            step_cb = None if progress is None else _block_progress(progress, b, N, total)
            failed[b], orth[b] = _run_blocks(b, model, init, out, block_threads, step_cb)
    elif progress is None:
        run_threads = min(n_threads, max(1, B))
        if run_threads == 1:
            if B:
                _runs_strided(0, 1, model, init, out, failed, orth)
        else:
            on_threads(lambda t: _runs_strided(t, run_threads, model, init, out, failed, orth), run_threads)
    else:
        _runs_with_progress(model, init, out, failed, orth, min(n_threads, max(1, B)), progress, total, every)
    if progress is not None:
        progress(1.0)
    if not np.all(np.isfinite(orth)):
        raise IntegrationError("orthogonality error is not finite")
    diverged = failed >= 0
    for run in np.flatnonzero(diverged):  # frozen: nothing more is sampled for this run
        j = int(failed[run]) // se + 1
        for arr in out:
            arr[run, j:] = np.nan
    return dict(R=out.R, w=out.w, tau=out.tau, R_delayed=out.Rd, w_delayed=out.wd, delay_integral=out.I,
                diverged=diverged, diverged_time=np.where(diverged, (failed + 1) * dt, np.nan),
                orthogonality_error=orth)


def _block_progress(progress: Progress, b: int, N: int, total: int) -> Callable[[int], None]:
    """The step callback of run ``b`` split in blocks: after step ``k``, the completed fraction of the batch."""
    def step(k: int) -> None:
        progress((b * (N + 1) + k + 1) / total)
    return step


def _runs_with_progress(model, init, out, failed, orth, run_threads, progress, total, every):
    """Runs shared among ``run_threads`` threads (this one included), in chunks of steps so that this
    thread can report the completed fraction of all threads' steps after each of its chunks."""
    B, n = init.R0.shape[:2]
    N = model.N
    done = [0] * run_threads

    def worker(t):
        ring = _new_ring(n, model.m)
        for b in range(t, B, run_threads):
            _init_run(b, model, init, ring)
            o = 0.0
            k0 = 0
            while k0 <= N:
                k1 = min(N + 1, k0 + every)
                kf, o = _advance(k0, k1, b, model, ring, out, o)
                done[t] += k1 - k0
                if t == 0 and k1 <= N:
                    progress(min(1.0, sum(done) / total))
                if kf >= 0:
                    failed[b] = kf
                    done[t] += N + 1 - k1
                    break
                k0 = k1
            orth[b] = o

    on_threads(worker, run_threads)
