"""Compiled (numba) time loop of the delayed closed loop (1), (2), (6): the same algorithm as
:func:`attsync_verify.sim.simulate._integrate`, step for step.

What is identical
-----------------
RKMK4 in exponential coordinates (``du/dt = w + u x w / 2 + u x (u x w) / 12``), the ring
buffer of half-step delayed values (grid values stored exactly, midpoints from the cubic
Hermite interpolant on ``w`` and, on SO(3), in the exponential coordinates of the interval),
the left limit at ``t = 0`` (extra derivative at ``k == m``, stage 4 of step ``m - 1``), the
cumulative Simpson integral of ``|w_j|^2``, sampling, and divergence freezing. Rodrigues'
formula and the two-branch logarithm are written out with the same formulas as
:mod:`attsync_verify.core.so3` (numpy's ``sinc`` rounding for angles >= 0.1; below, the Taylor
series of ``sin t / t`` and ``(1 - cos t)/t^2`` to t^8, whose truncation is < 3e-18), so the
two paths agree to rounding (about 3e-14 over 80 s on the paper system).

What differs (exactly equivalent in exact arithmetic)
------------------------------------------------------
* Neighbour sums ``sum_{j in N_i} R_j(t-T)`` and ``sum_{j in N_i} (R_j w_j)(t-T)`` (the
  factorisation of eq. (6) used by :mod:`attsync_verify.core.control`) are computed once, when a
  half-step slot is written, from the CSR adjacency built from ``network.src/dst``, instead of
  at every stage that reads the slot. Cost per step is O(n + |E|).
* Loop order: the law at time t reads the current state of body i and only delayed values of
  the others, so each step is two passes over the bodies (see :func:`_advance_run`) with
  per-body scalar state instead of whole-batch arrays per stage.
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

import numba
import numpy as np
from numba import njit

from ..core.control import ControlParams
from ..errors import IntegrationError

__all__ = ["integrate"]

_PI = np.pi


@njit(cache=True, error_model="numpy")
def _sinc_of(theta, scale):
    """``np.sinc(theta / scale)`` with numpy's rounding: ``y = pi * x``, ``x = 0 -> 1e-20``."""
    x = theta / scale
    if x == 0.0:
        x = 1.0e-20
    y = _PI * x
    return np.sin(y) / y


@njit(cache=True, error_model="numpy", inline="always")
def _right_exp_from(A, ia, v0, v1, v2, out, io):
    """``out[io] = A[ia] @ exp(S(v))`` (Rodrigues, as :func:`so3.exp`)."""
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
        x0 = A[ia, r, 0]
        x1 = A[ia, r, 1]
        x2 = A[ia, r, 2]
        out[io, r, 0] = x0 * E00 + x1 * E10 + x2 * E20
        out[io, r, 1] = x0 * E01 + x1 * E11 + x2 * E21
        out[io, r, 2] = x0 * E02 + x1 * E12 + x2 * E22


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


@njit(cache=True, error_model="numpy", inline="always")
def _acc(R, j, w0, w1, w2, sR, sv, i, kv, kP, KDP, H, Hi, degi):
    """Eq. (6) and eq. (2) for body ``i`` at attitude ``R[j]`` and velocity ``w``.

    ``sR[i] = sum_{j in N_i} R_j(t-T)``, ``sv[i] = sum_{j in N_i} (R_j w_j)(t-T)``;
    ``tau_i = -k_v (|N_i| w_i - R_i^T sv_i) - k_P skew_vee(sR_i^T R_i) - (K_D,i + P_i) w_i``,
    ``dw_i/dt = H_i^{-1} (S(H_i w_i) w_i + tau_i)``. Returns ``(dw/dt, tau)`` as six scalars.
    """
    cv0 = degi * w0 - (R[j, 0, 0] * sv[i, 0] + R[j, 1, 0] * sv[i, 1] + R[j, 2, 0] * sv[i, 2])
    cv1 = degi * w1 - (R[j, 0, 1] * sv[i, 0] + R[j, 1, 1] * sv[i, 1] + R[j, 2, 1] * sv[i, 2])
    cv2 = degi * w2 - (R[j, 0, 2] * sv[i, 0] + R[j, 1, 2] * sv[i, 1] + R[j, 2, 2] * sv[i, 2])
    # M = sR^T R, only the off-diagonal entries are needed
    m21 = sR[i, 0, 2] * R[j, 0, 1] + sR[i, 1, 2] * R[j, 1, 1] + sR[i, 2, 2] * R[j, 2, 1]
    m12 = sR[i, 0, 1] * R[j, 0, 2] + sR[i, 1, 1] * R[j, 1, 2] + sR[i, 2, 1] * R[j, 2, 2]
    m02 = sR[i, 0, 0] * R[j, 0, 2] + sR[i, 1, 0] * R[j, 1, 2] + sR[i, 2, 0] * R[j, 2, 2]
    m20 = sR[i, 0, 2] * R[j, 0, 0] + sR[i, 1, 2] * R[j, 1, 0] + sR[i, 2, 2] * R[j, 2, 0]
    m10 = sR[i, 0, 1] * R[j, 0, 0] + sR[i, 1, 1] * R[j, 1, 0] + sR[i, 2, 1] * R[j, 2, 0]
    m01 = sR[i, 0, 0] * R[j, 0, 1] + sR[i, 1, 0] * R[j, 1, 1] + sR[i, 2, 0] * R[j, 2, 1]
    s0 = 0.5 * (m21 - m12)
    s1 = 0.5 * (m02 - m20)
    s2 = 0.5 * (m10 - m01)
    t0 = -kv * cv0 - kP * s0 - (KDP[i, 0, 0] * w0 + KDP[i, 0, 1] * w1 + KDP[i, 0, 2] * w2)
    t1 = -kv * cv1 - kP * s1 - (KDP[i, 1, 0] * w0 + KDP[i, 1, 1] * w1 + KDP[i, 1, 2] * w2)
    t2 = -kv * cv2 - kP * s2 - (KDP[i, 2, 0] * w0 + KDP[i, 2, 1] * w1 + KDP[i, 2, 2] * w2)
    h0 = H[i, 0, 0] * w0 + H[i, 0, 1] * w1 + H[i, 0, 2] * w2
    h1 = H[i, 1, 0] * w0 + H[i, 1, 1] * w1 + H[i, 1, 2] * w2
    h2 = H[i, 2, 0] * w0 + H[i, 2, 1] * w1 + H[i, 2, 2] * w2
    g0 = (h1 * w2 - h2 * w1) + t0
    g1 = (h2 * w0 - h0 * w2) + t1
    g2 = (h0 * w1 - h1 * w0) + t2
    return (Hi[i, 0, 0] * g0 + Hi[i, 0, 1] * g1 + Hi[i, 0, 2] * g2,
            Hi[i, 1, 0] * g0 + Hi[i, 1, 1] * g1 + Hi[i, 1, 2] * g2,
            Hi[i, 2, 0] * g0 + Hi[i, 2, 1] * g1 + Hi[i, 2, 2] * g2, t0, t1, t2)


@njit(cache=True, error_model="numpy", inline="always")
def _dexpinv3(u0, u1, u2, w0, w1, w2):
    """``w + u x w / 2 + u x (u x w) / 12`` on scalars."""
    c0 = u1 * w2 - u2 * w1
    c1 = u2 * w0 - u0 * w2
    c2 = u0 * w1 - u1 * w0
    return (w0 + 0.5 * c0 + (u1 * c2 - u2 * c1) / 12.0, w1 + 0.5 * c1 + (u2 * c0 - u0 * c2) / 12.0,
            w2 + 0.5 * c2 + (u0 * c1 - u1 * c0) / 12.0)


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
def _init_run(b, bs, HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
              bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst):
    """Run ``b``'s history half-steps into the ring (state index ``bs``), right limit at 0 in slot 0,
    left-limit sums, history integral, initial state."""
    L = bufR.shape[1]
    LQ = Q.shape[1]
    n = R0.shape[1]
    vtmp = np.empty((n, 3))
    for k in range(2 * m + 1):
        h = k - 2 * m
        s = h % L
        if h == 0:
            _write_slot(bufR[bs], bufw[bs], sumR[bs], sumv[bs], vtmp, s, R0[b], w0[b], indptr, indices)
        else:
            _write_slot(bufR[bs], bufw[bs], sumR[bs], sumv[bs], vtmp, s, HR[b, k], Hw[b, k], indptr, indices)
    for i in range(n):
        for r in range(3):
            vtmp[i, r] = (R_left0[b, i, r, 0] * w_left0[b, i, 0] + R_left0[b, i, r, 1] * w_left0[b, i, 1]
                          + R_left0[b, i, r, 2] * w_left0[b, i, 2])
    _neighbour_sums(R_left0[b], vtmp, indptr, indices, sumR_l[bs], sumv_l[bs])
    # cumulative Simpson integral of the history
    for i in range(n):
        q = 0.0
        for k in range(m):
            Q[bs, (k - m) % LQ, i] = q
            x0 = Hw[b, 2 * k, i, 0] * Hw[b, 2 * k, i, 0] + Hw[b, 2 * k, i, 1] * Hw[b, 2 * k, i, 1] \
                + Hw[b, 2 * k, i, 2] * Hw[b, 2 * k, i, 2]
            x1 = Hw[b, 2 * k + 1, i, 0] * Hw[b, 2 * k + 1, i, 0] + Hw[b, 2 * k + 1, i, 1] * Hw[b, 2 * k + 1, i, 1] \
                + Hw[b, 2 * k + 1, i, 2] * Hw[b, 2 * k + 1, i, 2]
            x2 = Hw[b, 2 * k + 2, i, 0] * Hw[b, 2 * k + 2, i, 0] + Hw[b, 2 * k + 2, i, 1] * Hw[b, 2 * k + 2, i, 1] \
                + Hw[b, 2 * k + 2, i, 2] * Hw[b, 2 * k + 2, i, 2]
            q = q + dt / 6.0 * (x0 + 4 * x1 + x2)
        Q[bs, 0, i] = q  # Q_left0: int_{-T}^{0} |w|^2 of the history (slot 0 = time 0)
    for i in range(n):
        for r in range(3):
            wst[bs, i, r] = w0[b, i, r]
            for c in range(3):
                Rst[bs, i, r, c] = R0[b, i, r, c]


@njit(cache=True, error_model="numpy")
def _advance_run(b, bs, k0, k1, m, dt, N, sample_every, divergence_omega,
                 kv, kP, KDP, H, Hi, deg, indptr, indices,
                 bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q,
                 Rst, wst, Rprev, wprev, aprev, alive, diverged_time, orth,
                 out_R, out_w, out_tau, out_Rd, out_wd, out_I):
    """Steps ``k0 <= k < k1`` of run ``b``, state at index ``bs`` (the loop body of ``simulate._integrate``).

    The law at time t reads the current state of body i and only DELAYED values of its
    neighbours, so the four RK stages of one body do not need the other bodies' stages: each
    step is two passes over the bodies (A: derivative at t_k, Hermite midpoint of the last
    interval, sampling; B: the RK stages and the update), with the neighbour sums of the
    written half-step slots in between. The floating-point operations per body are those of
    the batched numpy loop; only their order across bodies differs.
    """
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
    bR = bufR[bs]
    bw = bufw[bs]
    sR = sumR[bs]
    sv = sumv[bs]
    sRl = sumR_l[bs]
    svl = sumv_l[bs]
    Qb = Q[bs]
    R = Rst[bs]
    w = wst[bs]
    Rp = Rprev[bs]
    wp = wprev[bs]
    ap = aprev[bs]
    a0 = np.empty((n, 3))
    Rs = np.empty((1, 3, 3))
    vtmp = np.empty((n, 3))
    lv = np.empty(3)
    for k in range(k0, k1):
        d0 = (2 * (k - m)) % L
        s_mid = (2 * (k - 1) + 1) % L
        kq = k % LQ
        kq1 = (k - 1) % LQ
        kqm = (k - m) % LQ
        sample = k % sample_every == 0
        j = k // sample_every
        sRd0 = sR[d0]
        svd0 = sv[d0]
        bRmid = bR[s_mid]
        # ---- pass A: derivative at t_k; Hermite midpoint of interval k-1; integral; sampling
        for i in range(n):
            w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
            x0, x1, x2, t0, t1, t2 = _acc(R, i, w0, w1, w2, sRd0, svd0, i, kvb, kPb, KDPb, Hb, Hib, deg[i])
            a0[i, 0] = x0
            a0[i, 1] = x1
            a0[i, 2] = x2
            if k > 0:
                if k == m:  # end derivative of the interval [T - dt, T] uses the left limit at 0
                    e0, e1, e2, _, _, _ = _acc(R, i, w0, w1, w2, sRl, svl, i, kvb, kPb, KDPb, Hb, Hib, deg[i])
                else:
                    e0, e1, e2 = x0, x1, x2
                _log_rel(Rp, R, i, lv)
                u0, u1, u2 = _dexpinv3(lv[0], lv[1], lv[2], w0, w1, w2)
                p0 = 0.5 * lv[0] + dt * (wp[i, 0] - u0) / 8.0
                p1 = 0.5 * lv[1] + dt * (wp[i, 1] - u1) / 8.0
                p2 = 0.5 * lv[2] + dt * (wp[i, 2] - u2) / 8.0
                _right_exp_from(Rp, i, p0, p1, p2, bRmid, i)
                m0 = 0.5 * (wp[i, 0] + w0) + dt * (ap[i, 0] - e0) / 8.0
                m1 = 0.5 * (wp[i, 1] + w1) + dt * (ap[i, 1] - e1) / 8.0
                m2 = 0.5 * (wp[i, 2] + w2) + dt * (ap[i, 2] - e2) / 8.0
                bw[s_mid, i, 0] = m0
                bw[s_mid, i, 1] = m1
                bw[s_mid, i, 2] = m2
                for r in range(3):
                    vtmp[i, r] = bRmid[i, r, 0] * m0 + bRmid[i, r, 1] * m1 + bRmid[i, r, 2] * m2
                q0 = wp[i, 0] * wp[i, 0] + wp[i, 1] * wp[i, 1] + wp[i, 2] * wp[i, 2]
                q1 = m0 * m0 + m1 * m1 + m2 * m2
                q2 = w0 * w0 + w1 * w1 + w2 * w2
                Qb[kq, i] = Qb[kq1, i] + dt / 6.0 * (q0 + 4 * q1 + q2)
            if sample:
                out_w[b, j, i, 0] = w0
                out_w[b, j, i, 1] = w1
                out_w[b, j, i, 2] = w2
                out_tau[b, j, i, 0] = t0
                out_tau[b, j, i, 1] = t1
                out_tau[b, j, i, 2] = t2
                for r in range(3):
                    out_wd[b, j, i, r] = bw[d0, i, r]
                    for c in range(3):
                        out_R[b, j, i, r, c] = R[i, r, c]
                        out_Rd[b, j, i, r, c] = bR[d0, i, r, c]
                out_I[b, j, i] = Qb[kq, i] - Qb[kqm, i]
        if k > 0:
            _neighbour_sums(bR[s_mid], vtmp, indptr, indices, sR[s_mid], sv[s_mid])
        if k == N:
            break
        # ---- pass B: RKMK4 stages and the update, body by body
        dh = (2 * (k - m) + 1) % L
        if k + 1 - m == 0:  # stage 4 of step m - 1 reads t = 0 from the left
            sR4 = sRl
            sv4 = svl
        else:
            d1 = (2 * (k + 1 - m)) % L
            sR4 = sR[d1]
            sv4 = sv[d1]
        sRh = sR[dh]
        svh = sv[dh]
        s_new = (2 * (k + 1)) % L
        Rn = bR[s_new]
        ok = True
        e = orth[b]
        for i in range(n):
            w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
            b0, b1, b2 = a0[i, 0], a0[i, 1], a0[i, 2]
            # stage 2
            u0, u1, u2 = half * w0, half * w1, half * w2
            _right_exp_from(R, i, u0, u1, u2, Rs, 0)
            y0, y1, y2 = w0 + half * b0, w1 + half * b1, w2 + half * b2
            o20, o21, o22 = _dexpinv3(u0, u1, u2, y0, y1, y2)
            c0, c1, c2, _, _, _ = _acc(Rs, 0, y0, y1, y2, sRh, svh, i, kvb, kPb, KDPb, Hb, Hib, deg[i])
            # stage 3
            u0, u1, u2 = half * o20, half * o21, half * o22
            _right_exp_from(R, i, u0, u1, u2, Rs, 0)
            y0, y1, y2 = w0 + half * c0, w1 + half * c1, w2 + half * c2
            o30, o31, o32 = _dexpinv3(u0, u1, u2, y0, y1, y2)
            f0, f1, f2, _, _, _ = _acc(Rs, 0, y0, y1, y2, sRh, svh, i, kvb, kPb, KDPb, Hb, Hib, deg[i])
            # stage 4
            u0, u1, u2 = dt * o30, dt * o31, dt * o32
            _right_exp_from(R, i, u0, u1, u2, Rs, 0)
            y0, y1, y2 = w0 + dt * f0, w1 + dt * f1, w2 + dt * f2
            o40, o41, o42 = _dexpinv3(u0, u1, u2, y0, y1, y2)
            g0, g1, g2, _, _, _ = _acc(Rs, 0, y0, y1, y2, sR4, sv4, i, kvb, kPb, KDPb, Hb, Hib, deg[i])
            # update
            u0 = dt / 6.0 * (w0 + 2 * o20 + 2 * o30 + o40)
            u1 = dt / 6.0 * (w1 + 2 * o21 + 2 * o31 + o41)
            u2 = dt / 6.0 * (w2 + 2 * o22 + 2 * o32 + o42)
            n0 = w0 + dt / 6.0 * (b0 + 2 * c0 + 2 * f0 + g0)
            n1 = w1 + dt / 6.0 * (b1 + 2 * c1 + 2 * f1 + g1)
            n2 = w2 + dt / 6.0 * (b2 + 2 * c2 + 2 * f2 + g2)
            if not (abs(n0) < divergence_omega and abs(n1) < divergence_omega and abs(n2) < divergence_omega):
                ok = False  # also catches NaN
            _right_exp_from(R, i, u0, u1, u2, Rn, i)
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
            if not ok:
                break
            # commit body i (the run is abandoned on divergence, so in-place is safe)
            for r in range(3):
                wp[i, r] = w[i, r]
                ap[i, r] = a0[i, r]
                for c in range(3):
                    Rp[i, r, c] = R[i, r, c]
                    R[i, r, c] = Rn[i, r, c]
            w[i, 0] = n0
            w[i, 1] = n1
            w[i, 2] = n2
            bw[s_new, i, 0] = n0
            bw[s_new, i, 1] = n1
            bw[s_new, i, 2] = n2
            for r in range(3):
                vtmp[i, r] = Rn[i, r, 0] * n0 + Rn[i, r, 1] * n1 + Rn[i, r, 2] * n2
        if not ok:
            diverged_time[b] = (k + 1) * dt
            alive[b] = False
            # frozen: nothing more is sampled for this run (the output arrays start uninitialised)
            for jj in range(k // sample_every + 1, out_I.shape[1]):
                for i in range(n):
                    out_I[b, jj, i] = np.nan
                    for r in range(3):
                        out_w[b, jj, i, r] = np.nan
                        out_tau[b, jj, i, r] = np.nan
                        out_wd[b, jj, i, r] = np.nan
                        for c in range(3):
                            out_R[b, jj, i, r, c] = np.nan
                            out_Rd[b, jj, i, r, c] = np.nan
            return
        orth[b] = e
        _neighbour_sums(Rn, vtmp, indptr, indices, sR[s_new], sv[s_new])


@njit(cache=True, error_model="numpy", nogil=True)
def _advance_strided(start, stride, k0, k1, local, HR, Hw, R0, w0, R_left0, w_left0,
                     m, dt, N, sample_every, divergence_omega,
                     kv, kP, KDP, H, Hi, deg, indptr, indices,
                     bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q,
                     Rst, wst, Rprev, wprev, aprev, alive, diverged_time, orth,
                     out_R, out_w, out_tau, out_Rd, out_wd, out_I):
    """Runs ``start, start + stride, ...`` of the batch; releases the GIL (one call per thread).

    ``local``: the whole run in one call, with this thread's own ring buffer and state (one
    run's worth, reused run after run) instead of the batch-sized arrays passed in, which are
    then placeholders; each run is initialised here from its history.
    """
    B = R0.shape[0]
    if local:
        n = R0.shape[1]
        L = 2 * m + 4
        bufR = np.empty((1, L, n, 3, 3))
        bufw = np.empty((1, L, n, 3))
        sumR = np.empty((1, L, n, 3, 3))
        sumv = np.empty((1, L, n, 3))
        sumR_l = np.empty((1, n, 3, 3))
        sumv_l = np.empty((1, n, 3))
        Q = np.zeros((1, m + 2, n))
        Rst = np.empty((1, n, 3, 3))
        wst = np.empty((1, n, 3))
        Rprev = np.zeros((1, n, 3, 3))
        wprev = np.zeros((1, n, 3))
        aprev = np.zeros((1, n, 3))
    for b in range(start, B, stride):
        bs = 0 if local else b
        if local:
            _init_run(b, 0, HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
                      bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst)
        _advance_run(b, bs, k0, k1, m, dt, N, sample_every, divergence_omega, kv, kP, KDP, H, Hi, deg, indptr,
                     indices, bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst, Rprev, wprev, aprev, alive,
                     diverged_time, orth, out_R, out_w, out_tau, out_Rd, out_wd, out_I)


@njit(cache=True, error_model="numpy")
def _init_all(HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
              bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst):
    for b in range(R0.shape[0]):
        _init_run(b, b, HR, Hw, R0, w0, R_left0, w_left0, m, dt, indptr, indices,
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
    """Compiled twin of :func:`attsync_verify.sim.simulate._integrate`; same arguments, same dict.

    Parameters
    ----------
    parallel : share the runs of a batch among threads (the kernel releases the GIL); default
        (None): yes when B > 1, with ``numba.config.NUMBA_NUM_THREADS`` threads (the CPU count,
        or the environment variable ``NUMBA_NUM_THREADS``).
    """
    params = ControlParams.from_systems(systems).per_run()
    B, n = R0.shape[:2]
    m, N, sample_every = int(m), int(N), int(sample_every)
    dt = float(dt)
    L = 2 * m + 4
    LQ = m + 2
    indptr, indices = _csr(systems[0].network)
    deg = _c(params.degrees)
    # without progress reports each run is done in one call with a per-thread ring buffer;
    # with them the state must persist between calls: batch-sized arrays
    local = progress is None
    SB = 1 if local else B  # placeholders of the right rank when local
    bufR = np.empty((SB, L, n, 3, 3))
    bufw = np.empty((SB, L, n, 3))
    sumR = np.empty((SB, L, n, 3, 3))
    sumv = np.empty((SB, L, n, 3))
    sumR_l = np.empty((SB, n, 3, 3))
    sumv_l = np.empty((SB, n, 3))
    Q = np.zeros((SB, LQ, n))
    Rst = np.empty((SB, n, 3, 3))
    wst = np.empty((SB, n, 3))
    Rprev = np.zeros((SB, n, 3, 3))
    wprev = np.zeros((SB, n, 3))
    aprev = np.zeros((SB, n, 3))
    hist = (_c(HR), _c(Hw), _c(R0), _c(w0), _c(R_left0), _c(w_left0))
    if not local:
        _init_all(*hist, m, dt, indptr, indices, bufR, bufw, sumR, sumv, sumR_l, sumv_l, Q, Rst, wst)
    n_samples = N // sample_every + 1
    # every entry is written by the kernel (samples, or NaN after a divergence): no prefill
    out_R = np.empty((B, n_samples, n, 3, 3))
    out_w = np.empty((B, n_samples, n, 3))
    out_tau = np.empty((B, n_samples, n, 3))
    out_Rd = np.empty((B, n_samples, n, 3, 3))
    out_wd = np.empty((B, n_samples, n, 3))
    out_I = np.empty((B, n_samples, n))
    alive = np.ones(B, dtype=np.bool_)
    diverged_time = np.full(B, np.nan)
    orth = np.zeros(B)
    n_threads = 1 if parallel is False else min(B, _n_threads())
    args = hist + (m, dt, N, sample_every, float(divergence_omega), _c(params.k_v), _c(params.k_P),
                   _c(params.KDP), _c(params.H), _c(params.H_inv), deg, indptr, indices, bufR, bufw, sumR, sumv,
                   sumR_l, sumv_l, Q, Rst, wst, Rprev, wprev, aprev, alive, diverged_time, orth, out_R, out_w,
                   out_tau, out_Rd, out_wd, out_I)

    def advance(k0, k1):
        if n_threads == 1:
            _advance_strided(0, 1, k0, k1, local, *args)
            return
        # one Python thread per share of the batch, interleaved (b = t, t + n_threads, ...) so that
        # runs that stop early (divergence) do not unbalance the shares; fresh threads per call
        # (no pool): safe across fork() and for concurrent callers
        threads = [threading.Thread(target=_advance_strided, args=(t, n_threads, k0, k1, local) + args)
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
