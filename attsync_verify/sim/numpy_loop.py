"""The time loop of :func:`attsync_verify.sim.simulate.simulate` in numpy (backend "numpy"),
vectorised over the batch and the bodies, on the step machinery of :mod:`attsync_verify.sim.rkmk4`
and the quadrature of :mod:`attsync_verify.sim.quadrature`.

The compiled loop (:mod:`attsync_verify.sim.kernel`) is the same algorithm on scalars; the two
agree to rounding (tests/test_fast.py). Memory: the ring of half-step values ``(2 T/dt + 4, B, n)``,
the sampled outputs and O(B (n + |E|)) per stage (neighbour sums through the network's CSR rows).

Per-link delays (``problem.pair_m``): the ring covers the largest delay; each ordered pair (i, j)
reads body j's slot at its own ``t - T_ij`` (a gather over the 2E pairs, then the CSR pair sum),
and takes the left limit at ``t - T_ij = 0`` where the uniform loop takes it at ``t - T = 0``
(the end derivative of the interval ending at ``T_ij``, stage 4 of the step ending there). Only
this loop runs per-link delays; one delay on every link keeps the uniform code path.
"""

from __future__ import annotations

import numpy as np

from ..core import so3
from ..core.control import angular_acceleration, control_torque, control_torque_from_sums
from ..errors import IntegrationError
from .problem import LoopResult, Problem, Progress
from .quadrature import simpson_panel
from .rkmk4 import hermite_midpoint, rk4_combine, rkmk4_step

__all__ = ["integrate"]


def integrate(problem: Problem, progress: Progress | None = None) -> LoopResult:
    """The time loop in numpy, vectorised over the batch and the bodies (one RKMK4 step per k).

    Parameters
    ----------
    problem : :class:`attsync_verify.sim.problem.Problem`
        the validated runs.
    progress : callable, optional
        receives the completed fraction about 100 times.

    Returns
    -------
    dict
        ``R``, ``w``, ``tau``, ``R_delayed``, ``w_delayed``, ``delay_integral`` of shape
        ``(B, S, n, ...)``; ``diverged``, ``diverged_time``, ``orthogonality_error`` of shape ``(B,)``.
    """
    params = problem.params.per_run()
    R0, w0, hidx, HR, Hw = problem.R0, problem.w0, problem.hidx, problem.HR, problem.Hw
    m, dt, N, sample_every = problem.m, problem.dt, problem.N, problem.sample_every
    B, n = R0.shape[:2]
    tab = hidx >= 0

    def history(k):  # the history at half-step k of [-T, 0] (k = 2m is its end, the left limit at 0)
        Rk = R0.copy()
        wk = np.zeros((B, n, 3))
        Rk[tab], wk[tab] = HR[hidx[tab], k], Hw[hidx[tab], k]
        return Rk, wk

    L = 2 * m + 4  # ring buffer of half-step values covering [t - T, t + dt]
    bufR = np.empty((L, B, n, 3, 3))
    bufw = np.empty((L, B, n, 3))
    bufv = np.empty((L, B, n, 3))  # R w (inertial frame), what the law uses
    wsq = []
    for k, h in enumerate(range(-2 * m, 1)):  # history half-steps: index h in [-2m, 0] -> slot h mod L
        Rk, wk = history(k)
        bufR[h % L], bufw[h % L] = Rk, wk
        bufv[h % L] = np.einsum("bnij,bnj->bni", Rk, wk)
        wsq.append(np.sum(wk * wk, axis=-1))
    R_left0, w_left0 = history(2 * m)
    # initial condition (right limit at 0) overrides the history's end value in slot 0
    bufR[0], bufw[0] = R0, w0
    bufv[0] = np.einsum("bnij,bnj->bni", R0, w0)
    v_left0 = np.einsum("bnij,bnj->bni", R_left0, w_left0)
    half = 0.5 * dt
    # cumulative Simpson integral of |w_j|^2 from -T, at grid points (ring of size m + 2)
    LQ = m + 2
    Q = np.zeros((LQ, B, n))
    q = np.zeros((B, n))
    for k in range(m):
        Q[(k - m) % LQ] = q
        q = q + simpson_panel(wsq[2 * k], wsq[2 * k + 1], wsq[2 * k + 2], half)
    Q_left0 = q  # int_{-T}^{0} |w|^2 of the history
    del wsq
    n_samples = N // sample_every + 1
    out_R = np.full((B, n_samples, n, 3, 3), np.nan)
    out_w = np.full((B, n_samples, n, 3), np.nan)
    out_tau = np.full((B, n_samples, n, 3), np.nan)
    out_Rd = np.full((B, n_samples, n, 3, 3), np.nan)
    out_wd = np.full((B, n_samples, n, 3), np.nan)
    out_I = np.full((B, n_samples, n), np.nan)
    alive = np.ones(B, dtype=bool)
    diverged_time = np.full(B, np.nan)
    orth = np.zeros(B)

    pair_m = problem.pair_m
    net = params.network

    def rhs_uniform(R, w, slot, left0=False):
        Rd, vd = (R_left0, v_left0) if left0 else (bufR[slot], bufv[slot])
        tau = control_torque(params, R, w, Rd, vd)
        return angular_acceleration(params, w, tau), tau

    if pair_m is not None:
        two_m = 2 * np.asarray(pair_m, dtype=np.int64)
        dst = net.dst
        left_ends = {int(x) for x in pair_m}

    def rhs(R, w, h, left=False):
        """The law at half-step ``h`` (time ``h dt / 2``); ``left``: delayed times at 0 from the left."""
        if pair_m is None:
            return rhs_uniform(R, w, (h - 2 * m) % L, left and h == 2 * m)
        rel = h - two_m  # each pair's delayed half-step
        slots = rel % L
        Rd = bufR[slots, :, dst]  # (2E, B, 3, 3): body j at t - T_ij, per pair (i, j)
        vd = bufv[slots, :, dst]
        if left:
            at0 = np.flatnonzero(rel == 0)
            if at0.size:
                Rd[at0] = np.moveaxis(R_left0[:, dst[at0]], 0, 1)
                vd[at0] = np.moveaxis(v_left0[:, dst[at0]], 0, 1)
        sum_R = np.moveaxis(net.pair_sum(Rd, axis=0), 0, 1)
        sum_v = np.moveaxis(net.pair_sum(vd, axis=0), 0, 1)
        tau = control_torque_from_sums(params, R, w, sum_R, sum_v)
        return angular_acceleration(params, w, tau), tau

    R, w = R0.copy(), w0.copy()
    prev = None  # (R_k-1, w_k-1, a_k-1) for the Hermite midpoint of interval k-1
    for k in range(N + 1):
        d0 = (2 * (k - m)) % L
        a0, tau0 = rhs(R, w, 2 * k)
        if prev is not None:
            Rp, wp, ap = prev
            ends_here = k == m if pair_m is None else k in left_ends
            a_end = rhs(R, w, 2 * k, left=True)[0] if ends_here else a0
            R_mid, w_mid = hermite_midpoint(Rp, wp, ap, R, w, a_end, dt)
            s = (2 * (k - 1) + 1) % L
            bufR[s], bufw[s] = R_mid, w_mid
            bufv[s] = np.einsum("bnij,bnj->bni", R_mid, w_mid)
            Q[k % LQ] = Q[(k - 1) % LQ] + simpson_panel(np.sum(wp * wp, -1), np.sum(w_mid * w_mid, -1),
                                                        np.sum(w * w, -1), half)
        else:
            Q[0] = Q_left0
        if k % sample_every == 0:
            j = k // sample_every
            out_R[alive, j], out_w[alive, j], out_tau[alive, j] = R[alive], w[alive], tau0[alive]
            out_Rd[alive, j] = bufR[d0][alive]
            out_wd[alive, j] = bufw[d0][alive]
            out_I[alive, j] = (Q[k % LQ] - Q[(k - m) % LQ])[alive]
        if k == N:
            break
        acc = [a0]

        # the closed loop's stage velocity: w + c dt a_(stage-1), then its a_stage. It reads this
        # iteration's w, R, acc and k on purpose, and rkmk4_step calls it within this iteration
        # only (hence the noqa: B023 below: no call outlives the loop variables it reads).
        def velocity(stage, u):
            if stage == 0:
                return w  # noqa: B023
            ws = w + (half if stage < 3 else dt) * acc[-1]  # noqa: B023
            h = 2 * k + 1 if stage < 3 else 2 * k + 2  # noqa: B023  (the midpoint, then t_k+1 from the left)
            acc.append(rhs(R @ so3.exp(u), ws, h, left=stage == 3)[0])  # noqa: B023
            return ws

        R_new = rkmk4_step(R, dt, velocity)
        w_new = w + rk4_combine(dt, *acc)
        ok = np.all(np.isfinite(w_new), axis=(1, 2)) & np.all(np.isfinite(R_new), axis=(1, 2, 3))
        ok &= np.max(np.abs(w_new), axis=(1, 2), initial=0.0) < problem.divergence_omega
        newly = alive & ~ok
        if np.any(newly):
            diverged_time[newly] = (k + 1) * dt
            alive &= ok
        R_new = np.where(alive[:, None, None, None], R_new, R)
        w_new = np.where(alive[:, None, None], w_new, w)
        orth = np.maximum(orth, so3.orthogonality_error(R_new).max(axis=-1))
        prev = (R, w, a0)
        R, w = R_new, w_new
        s = (2 * (k + 1)) % L
        bufR[s], bufw[s] = R, w
        bufv[s] = np.einsum("bnij,bnj->bni", R, w)
        if not np.any(alive):
            break
        if progress is not None and (k + 1) % max(1, N // 100) == 0:
            progress((k + 1) / N)
    if progress is not None:
        progress(1.0)
    if not np.all(np.isfinite(orth)):
        raise IntegrationError("orthogonality error is not finite")
    return dict(R=out_R, w=out_w, tau=out_tau, R_delayed=out_Rd, w_delayed=out_wd, delay_integral=out_I,
                diverged=~alive, diverged_time=diverged_time, orthogonality_error=orth)
