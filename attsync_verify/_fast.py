"""Compiled (numba) time loop of the delayed closed loop (1), (2), (6): the same algorithm as
:func:`attsync_verify.simulate._integrate`, step for step.

What is identical
-----------------
RKMK4 in exponential coordinates (``du/dt = w + u x w / 2 + u x (u x w) / 12``), the ring
buffer of half-step delayed values (grid values stored exactly, midpoints from the cubic
Hermite interpolant on ``w`` and, on SO(3), in the exponential coordinates of the interval),
the left limit at ``t = 0`` (extra derivative at ``k == m``, stage 4 of step ``m - 1``), the
cumulative Simpson integral of ``|w_j|^2``, sampling, and divergence freezing. Rodrigues'
formula and the two-branch logarithm are written out with the same formulas as
:mod:`attsync_verify.so3` (including numpy's ``sinc`` rounding), so the two paths agree to
rounding (about 1e-14 over 80 s on the paper system).

What differs (exactly equivalent in exact arithmetic)
------------------------------------------------------
* Neighbour sums ``sum_{j in N_i} R_j(t-T)`` and ``sum_{j in N_i} (R_j w_j)(t-T)`` (the
  factorisation of eq. (6) used by :mod:`attsync_verify.control`) are computed once, when a
  half-step slot is written, from the CSR adjacency built from ``network.src/dst``, instead of
  at every stage that reads the slot. Cost per step is O(n + |E|).
* Runs of a batch are independent; each run is integrated by one thread and stops at its own
  divergence instead of waiting for the whole batch. Batches are shared among plain Python
  threads calling a GIL-free kernel, not numba's ``parallel=True``: numba's OpenMP threading
  layer (the default here) kills any child forked after a parallel region ("fork() called from
  a process already using GNU OpenMP"), which would break process-pool executors, and its
  workqueue layer aborts on concurrent callers (threaded executors).

Compilation is cached on disk (``cache=True``): in ``attsync_verify/__pycache__`` next to this
file, or in ``$NUMBA_CACHE_DIR`` when that is set.
"""

from __future__ import annotations

import threading

import numpy as np
import numba
from numba import njit

from .control import ControlParams
from .errors import IntegrationError

__all__ = ["integrate", "warm_up"]

_PI = np.pi


@njit(cache=True, error_model="numpy")
def _sinc_of(theta, scale):
    """``np.sinc(theta / scale)`` with numpy's rounding: ``y = pi * x``, ``x = 0 -> 1e-20``."""
    x = theta / scale
    if x == 0.0:
        x = 1.0e-20
    y = _PI * x
    return np.sin(y) / y


@njit(cache=True, error_model="numpy")
def _right_exp(A, v0, v1, v2, out, i):
    """``out[i] = A[i] @ exp(S(v))`` (Rodrigues, as :func:`so3.exp`)."""
    t2 = v0 * v0 + v1 * v1 + v2 * v2
    if t2 < 1e-2:
        # |v| < 0.1 (every RK stage at practical steps): Taylor series of sin(t)/t and
        # (1 - cos t)/t^2 in t^2; the first omitted terms are below 3e-18 (relative)
        a = 1.0 - t2 * (1.0 / 6.0) * (1.0 - t2 * (1.0 / 20.0) * (1.0 - t2 * (1.0 / 42.0) * (1.0 - t2 * (1.0 / 72.0))))
        b = 0.5 - t2 * (1.0 / 24.0) * (1.0 - t2 * (1.0 / 30.0) * (1.0 - t2 * (1.0 / 56.0) * (1.0 - t2 * (1.0 / 90.0))))
    else:
        theta = np.sqrt(t2)
        a = _sinc_of(theta, _PI)
        s2 = _sinc_of(theta, 2.0 * _PI)
        b = 0.5 * s2 * s2
    # K = hat(v); K2 = K @ K
    k01 = -v2
    k02 = v1
    k10 = v2
    k12 = -v0
    k20 = -v1
    k21 = v0
    E00 = 1.0 + b * (k01 * k10 + k02 * k20)
    E01 = a * k01 + b * (k02 * k21)
    E02 = a * k02 + b * (k01 * k12)
    E10 = a * k10 + b * (k12 * k20)
    E11 = 1.0 + b * (k10 * k01 + k12 * k21)
    E12 = a * k12 + b * (k10 * k02)
    E20 = a * k20 + b * (k21 * k10)
    E21 = a * k21 + b * (k20 * k01)
    E22 = 1.0 + b * (k20 * k02 + k21 * k12)
    for r in range(3):
        x0 = A[i, r, 0]
        x1 = A[i, r, 1]
        x2 = A[i, r, 2]
        out[i, r, 0] = x0 * E00 + x1 * E10 + x2 * E20
        out[i, r, 1] = x0 * E01 + x1 * E11 + x2 * E21
        out[i, r, 2] = x0 * E02 + x1 * E12 + x2 * E22


@njit(cache=True, error_model="numpy")
def _log_rel(Rp, R, i, out):
    """``out[:] = log(Rp[i]^T R[i])`` with the two branches of :func:`so3.log`."""
    m00 = Rp[i, 0, 0] * R[i, 0, 0] + Rp[i, 1, 0] * R[i, 1, 0] + Rp[i, 2, 0] * R[i, 2, 0]
    m01 = Rp[i, 0, 0] * R[i, 0, 1] + Rp[i, 1, 0] * R[i, 1, 1] + Rp[i, 2, 0] * R[i, 2, 1]
    m02 = Rp[i, 0, 0] * R[i, 0, 2] + Rp[i, 1, 0] * R[i, 1, 2] + Rp[i, 2, 0] * R[i, 2, 2]
    m10 = Rp[i, 0, 1] * R[i, 0, 0] + Rp[i, 1, 1] * R[i, 1, 0] + Rp[i, 2, 1] * R[i, 2, 0]
    m11 = Rp[i, 0, 1] * R[i, 0, 1] + Rp[i, 1, 1] * R[i, 1, 1] + Rp[i, 2, 1] * R[i, 2, 1]
    m12 = Rp[i, 0, 1] * R[i, 0, 2] + Rp[i, 1, 1] * R[i, 1, 2] + Rp[i, 2, 1] * R[i, 2, 2]
    m20 = Rp[i, 0, 2] * R[i, 0, 0] + Rp[i, 1, 2] * R[i, 1, 0] + Rp[i, 2, 2] * R[i, 2, 0]
    m21 = Rp[i, 0, 2] * R[i, 0, 1] + Rp[i, 1, 2] * R[i, 1, 1] + Rp[i, 2, 2] * R[i, 2, 1]
    m22 = Rp[i, 0, 2] * R[i, 0, 2] + Rp[i, 1, 2] * R[i, 1, 2] + Rp[i, 2, 2] * R[i, 2, 2]
    sv0 = 0.5 * (m21 - m12)
    sv1 = 0.5 * (m02 - m20)
    sv2 = 0.5 * (m10 - m01)
    s = np.sqrt(sv0 * sv0 + sv1 * sv1 + sv2 * sv2)
    c = 0.5 * ((m00 + m11 + m22) - 1.0)
    theta = np.arctan2(s, c)
    if c >= 0.0:
        if theta < 1e-4:
            f = 1.0 + theta**2 / 6.0 + 7.0 * theta**4 / 360.0
        else:
            f = theta / s
        out[0] = f * sv0
        out[1] = f * sv1
        out[2] = f * sv2
        return
    # near pi: the axis from the symmetric part (column of the largest diagonal entry)
    den = max(1.0 - c, 0.5)
    d0 = (m00 - c) / den
    d1 = (m11 - c) / den
    d2 = (m22 - c) / den
    if d0 >= d1 and d0 >= d2:  # first maximum, as np.argmax
        col0, col1, col2 = d0, 0.5 * (m10 + m01) / den, 0.5 * (m20 + m02) / den
    elif d1 >= d2:
        col0, col1, col2 = 0.5 * (m01 + m10) / den, d1, 0.5 * (m21 + m12) / den
    else:
        col0, col1, col2 = 0.5 * (m02 + m20) / den, 0.5 * (m12 + m21) / den, d2
    nrm = np.sqrt(col0 * col0 + col1 * col1 + col2 * col2)
    if not nrm > 0:
        nrm = 1.0
    n0 = col0 / nrm
    n1 = col1 / nrm
    n2 = col2 / nrm
    sign = -1.0 if (n0 * sv0 + n1 * sv1 + n2 * sv2) < 0 else 1.0
    out[0] = sign * theta * n0
    out[1] = sign * theta * n1
    out[2] = sign * theta * n2


@njit(cache=True, error_model="numpy")
def _dexpinv(u, w, out, i):
    """``out[i] = w + u x w / 2 + u x (u x w) / 12`` for 3-vectors ``u[i], w[i]``."""
    u0, u1, u2 = u[i, 0], u[i, 1], u[i, 2]
    w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
    c0 = u1 * w2 - u2 * w1
    c1 = u2 * w0 - u0 * w2
    c2 = u0 * w1 - u1 * w0
    out[i, 0] = w0 + 0.5 * c0 + (u1 * c2 - u2 * c1) / 12.0
    out[i, 1] = w1 + 0.5 * c1 + (u2 * c0 - u0 * c2) / 12.0
    out[i, 2] = w2 + 0.5 * c2 + (u0 * c1 - u1 * c0) / 12.0


@njit(cache=True, error_model="numpy")
def _rhs(R, w, sR, sv, kv, kP, KDP, H, Hi, deg, a_out, tau_out):
    """Eq. (6) and eq. (2) for every body of one run.

    ``sR[i] = sum_{j in N_i} R_j(t-T)``, ``sv[i] = sum_{j in N_i} (R_j w_j)(t-T)``;
    ``tau_i = -k_v (|N_i| w_i - R_i^T sv_i) - k_P skew_vee(sR_i^T R_i) - (K_D,i + P_i) w_i``,
    ``dw_i/dt = H_i^{-1} (S(H_i w_i) w_i + tau_i)``.
    """
    n = R.shape[0]
    for i in range(n):
        w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
        cv0 = deg[i] * w0 - (R[i, 0, 0] * sv[i, 0] + R[i, 1, 0] * sv[i, 1] + R[i, 2, 0] * sv[i, 2])
        cv1 = deg[i] * w1 - (R[i, 0, 1] * sv[i, 0] + R[i, 1, 1] * sv[i, 1] + R[i, 2, 1] * sv[i, 2])
        cv2 = deg[i] * w2 - (R[i, 0, 2] * sv[i, 0] + R[i, 1, 2] * sv[i, 1] + R[i, 2, 2] * sv[i, 2])
        # M = sR^T R, only the off-diagonal entries are needed
        m21 = sR[i, 0, 2] * R[i, 0, 1] + sR[i, 1, 2] * R[i, 1, 1] + sR[i, 2, 2] * R[i, 2, 1]
        m12 = sR[i, 0, 1] * R[i, 0, 2] + sR[i, 1, 1] * R[i, 1, 2] + sR[i, 2, 1] * R[i, 2, 2]
        m02 = sR[i, 0, 0] * R[i, 0, 2] + sR[i, 1, 0] * R[i, 1, 2] + sR[i, 2, 0] * R[i, 2, 2]
        m20 = sR[i, 0, 2] * R[i, 0, 0] + sR[i, 1, 2] * R[i, 1, 0] + sR[i, 2, 2] * R[i, 2, 0]
        m10 = sR[i, 0, 1] * R[i, 0, 0] + sR[i, 1, 1] * R[i, 1, 0] + sR[i, 2, 1] * R[i, 2, 0]
        m01 = sR[i, 0, 0] * R[i, 0, 1] + sR[i, 1, 0] * R[i, 1, 1] + sR[i, 2, 0] * R[i, 2, 1]
        s0 = 0.5 * (m21 - m12)
        s1 = 0.5 * (m02 - m20)
        s2 = 0.5 * (m10 - m01)
        t0 = -kv * cv0 - kP * s0 - (KDP[i, 0, 0] * w0 + KDP[i, 0, 1] * w1 + KDP[i, 0, 2] * w2)
        t1 = -kv * cv1 - kP * s1 - (KDP[i, 1, 0] * w0 + KDP[i, 1, 1] * w1 + KDP[i, 1, 2] * w2)
        t2 = -kv * cv2 - kP * s2 - (KDP[i, 2, 0] * w0 + KDP[i, 2, 1] * w1 + KDP[i, 2, 2] * w2)
        tau_out[i, 0] = t0
        tau_out[i, 1] = t1
        tau_out[i, 2] = t2
        h0 = H[i, 0, 0] * w0 + H[i, 0, 1] * w1 + H[i, 0, 2] * w2
        h1 = H[i, 1, 0] * w0 + H[i, 1, 1] * w1 + H[i, 1, 2] * w2
        h2 = H[i, 2, 0] * w0 + H[i, 2, 1] * w1 + H[i, 2, 2] * w2
        g0 = (h1 * w2 - h2 * w1) + t0
        g1 = (h2 * w0 - h0 * w2) + t1
        g2 = (h0 * w1 - h1 * w0) + t2
        a_out[i, 0] = Hi[i, 0, 0] * g0 + Hi[i, 0, 1] * g1 + Hi[i, 0, 2] * g2
        a_out[i, 1] = Hi[i, 1, 0] * g0 + Hi[i, 1, 1] * g1 + Hi[i, 1, 2] * g2
        a_out[i, 2] = Hi[i, 2, 0] * g0 + Hi[i, 2, 1] * g1 + Hi[i, 2, 2] * g2


@njit(cache=True, error_model="numpy")
def _write_slot(bufR, bufw, sumR, sumv, vtmp, s, R, w, indptr, indices):
    """Store grid/midpoint values in slot ``s`` and their neighbour sums (CSR)."""
    n = R.shape[0]
    for i in range(n):
        for r in range(3):
            bufw[s, i, r] = w[i, r]
            for c in range(3):
                bufR[s, i, r, c] = R[i, r, c]
        for r in range(3):
            vtmp[i, r] = R[i, r, 0] * w[i, 0] + R[i, r, 1] * w[i, 1] + R[i, r, 2] * w[i, 2]
    _neighbour_sums(R, vtmp, indptr, indices, sumR[s], sumv[s])


@njit(cache=True, error_model="numpy")
def _neighbour_sums(R, v, indptr, indices, outR, outv):
    n = R.shape[0]
    for i in range(n):
        for r in range(3):
            outv[i, r] = 0.0
            for c in range(3):
                outR[i, r, c] = 0.0
        for e in range(indptr[i], indptr[i + 1]):
            j = indices[e]
            for r in range(3):
                outv[i, r] += v[j, r]
                for c in range(3):
                    outR[i, r, c] += R[j, r, c]


@njit(cache=True, error_model="numpy")
def _init_run(b, HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
              bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst):
    """History half-steps into the ring, right limit at 0 in slot 0, left-limit sums, history integral."""
    L = bufR.shape[1]
    LQ = Q.shape[1]
    n = R0.shape[1]
    vtmp = np.empty((n, 3))
    for k in range(2 * m + 1):
        h = k - 2 * m
        s = h % L
        if h == 0:
            _write_slot(bufR[b], bufw[b], sumR[b], sumv[b], vtmp, s, R0[b], w0[b], indptr, indices)
        else:
            _write_slot(bufR[b], bufw[b], sumR[b], sumv[b], vtmp, s, HR[b, k], Hw[b, k], indptr, indices)
    for i in range(n):
        for r in range(3):
            vtmp[i, r] = (R_left0[b, i, r, 0] * w_left0[b, i, 0] + R_left0[b, i, r, 1] * w_left0[b, i, 1]
                          + R_left0[b, i, r, 2] * w_left0[b, i, 2])
    _neighbour_sums(R_left0[b], vtmp, indptr, indices, sumR_l[b], sumv_l[b])
    # cumulative Simpson integral of the history
    for i in range(n):
        q = 0.0
        for k in range(m):
            Q[b, (k - m) % LQ, i] = q
            x0 = Hw[b, 2 * k, i, 0] * Hw[b, 2 * k, i, 0] + Hw[b, 2 * k, i, 1] * Hw[b, 2 * k, i, 1] \
                + Hw[b, 2 * k, i, 2] * Hw[b, 2 * k, i, 2]
            x1 = Hw[b, 2 * k + 1, i, 0] * Hw[b, 2 * k + 1, i, 0] + Hw[b, 2 * k + 1, i, 1] * Hw[b, 2 * k + 1, i, 1] \
                + Hw[b, 2 * k + 1, i, 2] * Hw[b, 2 * k + 1, i, 2]
            x2 = Hw[b, 2 * k + 2, i, 0] * Hw[b, 2 * k + 2, i, 0] + Hw[b, 2 * k + 2, i, 1] * Hw[b, 2 * k + 2, i, 1] \
                + Hw[b, 2 * k + 2, i, 2] * Hw[b, 2 * k + 2, i, 2]
            q = q + dt / 6.0 * (x0 + 4 * x1 + x2)
        Q[b, 0, i] = q  # Q_left0: int_{-T}^{0} |w|^2 of the history (slot 0 = time 0)
    for i in range(n):
        for r in range(3):
            wst[b, i, r] = w0[b, i, r]
            for c in range(3):
                Rst[b, i, r, c] = R0[b, i, r, c]


@njit(cache=True, error_model="numpy")
def _advance_run(b, k0, k1, m, dt, N, sample_every, divergence_omega,
                 kv, kP, KDP, H, Hi, deg, indptr, indices,
                 bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q,
                 Rst, wst, Rprev, wprev, aprev, alive, diverged_time, orth,
                 out_R, out_w, out_tau, out_Rd, out_wd, out_I):
    """Steps ``k0 <= k < k1`` of run ``b`` (the loop body of ``simulate._integrate``)."""
    if not alive[b]:
        return
    n = Rst.shape[1]
    L = bufR.shape[1]
    LQ = Q.shape[1]
    half = 0.5 * dt
    kvb = kv[b]
    kPb = kP[b]
    KDPb = KDP[b]
    Hb = H[b]
    Hib = Hi[b]
    bR = bufR[b]
    bw = bufw[b]
    sR = sumR[b]
    sv = sumv[b]
    Qb = Q[b]
    R = Rst[b]
    w = wst[b]
    Rp = Rprev[b]
    wp = wprev[b]
    ap = aprev[b]
    a0 = np.empty((n, 3))
    a2 = np.empty((n, 3))
    a3 = np.empty((n, 3))
    a4 = np.empty((n, 3))
    a_end = np.empty((n, 3))
    tau0 = np.empty((n, 3))
    taus = np.empty((n, 3))
    Rs = np.empty((n, 3, 3))
    Rmid = np.empty((n, 3, 3))
    Rnew = np.empty((n, 3, 3))
    ws = np.empty((n, 3))
    wmid = np.empty((n, 3))
    wnew = np.empty((n, 3))
    O2 = np.empty((n, 3))
    O3 = np.empty((n, 3))
    O4 = np.empty((n, 3))
    u = np.empty((n, 3))
    v1 = np.empty((n, 3))
    lv = np.empty(3)
    vtmp = np.empty((n, 3))
    for k in range(k0, k1):
        d0 = (2 * (k - m)) % L
        _rhs(R, w, sR[d0], sv[d0], kvb, kPb, KDPb, Hb, Hib, deg, a0, tau0)
        if k > 0:
            if k == m:
                _rhs(R, w, sumR_l[b], sumv_l[b], kvb, kPb, KDPb, Hb, Hib, deg, a_end, taus)
            else:
                for i in range(n):
                    for r in range(3):
                        a_end[i, r] = a0[i, r]
            # Hermite midpoint of interval k-1
            for i in range(n):
                _log_rel(Rp, R, i, lv)
                for r in range(3):
                    v1[i, r] = lv[r]
                _dexpinv(v1, w, u, i)
                p0 = 0.5 * v1[i, 0] + dt * (wp[i, 0] - u[i, 0]) / 8.0
                p1 = 0.5 * v1[i, 1] + dt * (wp[i, 1] - u[i, 1]) / 8.0
                p2 = 0.5 * v1[i, 2] + dt * (wp[i, 2] - u[i, 2]) / 8.0
                _right_exp(Rp, p0, p1, p2, Rmid, i)
                for r in range(3):
                    wmid[i, r] = 0.5 * (wp[i, r] + w[i, r]) + dt * (ap[i, r] - a_end[i, r]) / 8.0
            s = (2 * (k - 1) + 1) % L
            _write_slot(bR, bw, sR, sv, vtmp, s, Rmid, wmid, indptr, indices)
            kq = k % LQ
            kq1 = (k - 1) % LQ
            for i in range(n):
                x0 = wp[i, 0] * wp[i, 0] + wp[i, 1] * wp[i, 1] + wp[i, 2] * wp[i, 2]
                x1 = wmid[i, 0] * wmid[i, 0] + wmid[i, 1] * wmid[i, 1] + wmid[i, 2] * wmid[i, 2]
                x2 = w[i, 0] * w[i, 0] + w[i, 1] * w[i, 1] + w[i, 2] * w[i, 2]
                Qb[kq, i] = Qb[kq1, i] + dt / 6.0 * (x0 + 4 * x1 + x2)
        if k % sample_every == 0:
            j = k // sample_every
            kq = k % LQ
            kqm = (k - m) % LQ
            for i in range(n):
                for r in range(3):
                    out_w[b, j, i, r] = w[i, r]
                    out_tau[b, j, i, r] = tau0[i, r]
                    out_wd[b, j, i, r] = bw[d0, i, r]
                    for c in range(3):
                        out_R[b, j, i, r, c] = R[i, r, c]
                        out_Rd[b, j, i, r, c] = bR[d0, i, r, c]
                out_I[b, j, i] = Qb[kq, i] - Qb[kqm, i]
        if k == N:
            break
        dh = (2 * (k - m) + 1) % L
        d1 = (2 * (k + 1 - m)) % L
        # RKMK4 stage 2
        for i in range(n):
            for r in range(3):
                u[i, r] = half * w[i, r]
                ws[i, r] = w[i, r] + half * a0[i, r]
            _right_exp(R, u[i, 0], u[i, 1], u[i, 2], Rs, i)
            _dexpinv(u, ws, O2, i)
        _rhs(Rs, ws, sR[dh], sv[dh], kvb, kPb, KDPb, Hb, Hib, deg, a2, taus)
        # stage 3
        for i in range(n):
            for r in range(3):
                u[i, r] = half * O2[i, r]
                ws[i, r] = w[i, r] + half * a2[i, r]
            _right_exp(R, u[i, 0], u[i, 1], u[i, 2], Rs, i)
            _dexpinv(u, ws, O3, i)
        _rhs(Rs, ws, sR[dh], sv[dh], kvb, kPb, KDPb, Hb, Hib, deg, a3, taus)
        # stage 4
        for i in range(n):
            for r in range(3):
                u[i, r] = dt * O3[i, r]
                ws[i, r] = w[i, r] + dt * a3[i, r]
            _right_exp(R, u[i, 0], u[i, 1], u[i, 2], Rs, i)
            _dexpinv(u, ws, O4, i)
        if k + 1 - m == 0:
            _rhs(Rs, ws, sumR_l[b], sumv_l[b], kvb, kPb, KDPb, Hb, Hib, deg, a4, taus)
        else:
            _rhs(Rs, ws, sR[d1], sv[d1], kvb, kPb, KDPb, Hb, Hib, deg, a4, taus)
        ok = True
        for i in range(n):
            for r in range(3):
                u[i, r] = dt / 6.0 * (w[i, r] + 2 * O2[i, r] + 2 * O3[i, r] + O4[i, r])
                x = w[i, r] + dt / 6.0 * (a0[i, r] + 2 * a2[i, r] + 2 * a3[i, r] + a4[i, r])
                wnew[i, r] = x
                if not (abs(x) < divergence_omega):  # also catches NaN
                    ok = False
            _right_exp(R, u[i, 0], u[i, 1], u[i, 2], Rnew, i)
            for r in range(3):
                for c in range(3):
                    if not np.isfinite(Rnew[i, r, c]):
                        ok = False
        if not ok:
            diverged_time[b] = (k + 1) * dt
            alive[b] = False
            return  # frozen: nothing more is sampled for this run
        # orthogonality error of the new attitudes
        e = orth[b]
        for i in range(n):
            for r in range(3):
                for c in range(3):
                    x = Rnew[i, 0, r] * Rnew[i, 0, c] + Rnew[i, 1, r] * Rnew[i, 1, c] + Rnew[i, 2, r] * Rnew[i, 2, c]
                    if r == c:
                        x -= 1.0
                    x = abs(x)
                    if x > e:
                        e = x
        orth[b] = e
        for i in range(n):
            for r in range(3):
                wp[i, r] = w[i, r]
                ap[i, r] = a0[i, r]
                w[i, r] = wnew[i, r]
                for c in range(3):
                    Rp[i, r, c] = R[i, r, c]
                    R[i, r, c] = Rnew[i, r, c]
        s = (2 * (k + 1)) % L
        _write_slot(bR, bw, sR, sv, vtmp, s, R, w, indptr, indices)


@njit(cache=True, error_model="numpy", nogil=True)
def _advance_strided(start, stride, k0, k1, m, dt, N, sample_every, divergence_omega,
                     kv, kP, KDP, H, Hi, deg, indptr, indices,
                     bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q,
                     Rst, wst, Rprev, wprev, aprev, alive, diverged_time, orth,
                     out_R, out_w, out_tau, out_Rd, out_wd, out_I):
    """Runs ``start, start + stride, ...`` of the batch; releases the GIL (one call per thread)."""
    for b in range(start, Rst.shape[0], stride):
        _advance_run(b, k0, k1, m, dt, N, sample_every, divergence_omega, kv, kP, KDP, H, Hi, deg, indptr,
                     indices, bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst, Rprev, wprev, aprev, alive,
                     diverged_time, orth, out_R, out_w, out_tau, out_Rd, out_wd, out_I)


@njit(cache=True, error_model="numpy")
def _init_all(HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
              bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst):
    for b in range(R0.shape[0]):
        _init_run(b, HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
                  bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst)


def _csr(network) -> tuple[np.ndarray, np.ndarray]:
    """CSR row pointers and column indices of the neighbour lists (``src`` is sorted)."""
    src = np.asarray(network.src, dtype=np.int64)
    dst = np.asarray(network.dst, dtype=np.int64)
    order = np.lexsort((dst, src))
    indptr = np.zeros(network.n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=network.n), out=indptr[1:])
    return indptr, np.ascontiguousarray(dst[order])


def _n_threads() -> int:
    return max(1, int(numba.config.NUMBA_NUM_THREADS))


def _c(x, dtype=np.float64):
    return np.ascontiguousarray(x, dtype=dtype)


def integrate(systems, R0, w0, HR, Hw, R_left0, w_left0, m, dt, N, sample_every, divergence_omega,
              progress=None, *, parallel: bool | None = None) -> dict:
    """Compiled twin of :func:`attsync_verify.simulate._integrate`; same arguments, same dict.

    Parameters
    ----------
    parallel : share the runs of a batch among threads (the kernel releases the GIL); default
        (None): yes when B > 1, with ``numba.config.NUMBA_NUM_THREADS`` threads (the CPU count,
        or the environment variable ``NUMBA_NUM_THREADS``).
    """
    params = ControlParams.from_systems(systems)
    B, n = R0.shape[:2]
    m, N, sample_every = int(m), int(N), int(sample_every)
    dt = float(dt)
    L = 2 * m + 4
    LQ = m + 2
    indptr, indices = _csr(systems[0].network)
    deg = _c(params.degrees)
    bufR = np.empty((B, L, n, 3, 3))
    bufw = np.empty((B, L, n, 3))
    sumR = np.empty((B, L, n, 3, 3))
    sumv = np.empty((B, L, n, 3))
    sumR_l = np.empty((B, n, 3, 3))
    sumv_l = np.empty((B, n, 3))
    Q = np.zeros((B, LQ, n))
    Rst = np.empty((B, n, 3, 3))
    wst = np.empty((B, n, 3))
    Rprev = np.zeros((B, n, 3, 3))
    wprev = np.zeros((B, n, 3))
    aprev = np.zeros((B, n, 3))
    _init_all(_c(HR), _c(Hw), _c(R0), _c(w0), _c(R_left0), _c(w_left0), m, dt, indptr, indices,
              bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst)
    n_samples = N // sample_every + 1
    out_R = np.full((B, n_samples, n, 3, 3), np.nan)
    out_w = np.full((B, n_samples, n, 3), np.nan)
    out_tau = np.full((B, n_samples, n, 3), np.nan)
    out_Rd = np.full((B, n_samples, n, 3, 3), np.nan)
    out_wd = np.full((B, n_samples, n, 3), np.nan)
    out_I = np.full((B, n_samples, n), np.nan)
    alive = np.ones(B, dtype=np.bool_)
    diverged_time = np.full(B, np.nan)
    orth = np.zeros(B)
    n_threads = 1 if parallel is False else min(B, _n_threads())
    args = (m, dt, N, sample_every, float(divergence_omega), _c(params.k_v), _c(params.k_P), _c(params.KDP),
            _c(params.H), _c(params.H_inv), deg, indptr, indices, bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q,
            Rst, wst, Rprev, wprev, aprev, alive, diverged_time, orth, out_R, out_w, out_tau, out_Rd, out_wd, out_I)

    def advance(k0, k1):
        if n_threads == 1:
            _advance_strided(0, 1, k0, k1, *args)
            return
        # one Python thread per share of the batch, interleaved (b = t, t + n_threads, ...) so that
        # runs that stop early (divergence) do not unbalance the shares; fresh threads per call
        # (no pool): safe across fork() and for concurrent callers
        threads = [threading.Thread(target=_advance_strided, args=(t, n_threads, k0, k1) + args)
                   for t in range(n_threads)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()

    if progress is None:
        advance(0, N + 1)
    else:
        chunk = max(1, N // 100)
        k0 = 0
        while k0 <= N:
            k1 = min(N + 1, k0 + chunk)
            advance(k0, k1)
            if k1 <= N:
                progress(k1 / N)
            if not alive.any():
                break
            k0 = k1
        progress(1.0)
    if not np.all(np.isfinite(orth)):
        raise IntegrationError("orthogonality error is not finite")
    status = ["ok" if a else "diverged" for a in alive]
    return dict(t=np.arange(n_samples) * sample_every * dt, R=out_R, w=out_w, tau=out_tau, R_delayed=out_Rd,
                w_delayed=out_wd, delay_integral=out_I, status=status, diverged_time=diverged_time,
                orthogonality_error=orth)


def warm_up() -> None:
    """Compile the kernels (or load them from the on-disk cache) with a tiny two-body run."""
    from .network import network_from
    from .simulate import simulate
    from .system import System

    sys_ = System.build(network_from([[1, 2]]), inertia=np.eye(3), k_v=1.0, k_P=1.0, P=1.0, K_D=0.0, delay=0.1)
    simulate(sys_, np.broadcast_to(np.eye(3), (2, 3, 3)), np.zeros((2, 3)), dt=0.05, t_end=0.1, sample_dt=0.05,
             backend="numba")
