"""The convergence half of Theorem 1's proof along simulated trajectories: the quantities of the
argument after (20) (the Barbalat chain) and of (21)-(24), per run.

For a batched :class:`~attsync_verify.sim.simulate.Trajectory` whose gains meet Theorem 1's rule,
:func:`chain_quantities` measures, per run, what each link of the proof asserts and the bound the
proof's own argument gives for it. With ``E(0) = W(0)`` (the corrected functional of
docs/functional.md; ``W(0) = V(0)`` for a rest history), ``W`` is non-increasing under the rule, so:

- ``w bounded``: ``1/2 lambda_min(H_i) |w_i|^2 <= V <= W <= E(0)``, i.e. ``|w_i| <= B_w,i = (2 E(0) /
  lambda_min(H_i))^(1/2)``;
- ``tau bounded``: ``|tau_i| <= B_tau,i = k_v (|N_i| B_w,i + sum_{j in N_i} B_w,j) + k_P |N_i| + |K_D,i + P_i|_2 B_w,i``
  (``|skew_vee(R)| <= 1``, rotations preserve norms);
- ``dw/dt bounded``: ``|dw_i/dt| <= B_dw,i = |H_i^-1|_2 (|H_i|_2 B_w,i^2 + B_tau,i)`` from (2);
- ``uniform continuity``: on the samples, ``|w_i(t') - w_i(t)| <= B_dw,i |t' - t|`` (mean value theorem) and,
  for ``e_ij = w_i - R_i^T R_j(t-T) w_j(t-T)``, ``|de_ij/dt| <= B_dw,i + B_w,i B_w,j + B_dw,j``
  away from ``t = T``, where ``e_ij`` jumps by ``R_i^T R_j(0) (w_j(0) - w_j(0-))``;
- ``L2``: ``int_0^t sum_i w_i^T P_i w_i <= E(0)`` and ``(k_v/2) int_0^t sum_ij |e_ij|^2 <= E(0)``;
- the limits: ``w -> 0``, ``e -> 0``, ``dw/dt -> 0``, (22) ``sum_j skew_vee(R_j^T(t-T) R_i) -> 0``,
  (23) ``R_j^T(t-T) R_j(t) -> I``, (24) ``sum_j skew_vee(R_j^T R_i) -> 0``, and synchronization itself
  (every pair's relative angle), measured over a final window.

Integrals are composite Simpson sums on the sample grid, split at ``t = T`` (where a rest history
with ``w(0) != 0`` makes ``e_ij`` jump), with the difference to the trapezoid rule as their error
estimate. Only rest and constant-velocity histories are supported (``E(0)`` in closed form:
``J_j(0) = T |w_j(0)|^2``, ``Q_j(0) = T^2 |w_j(0)|^2 / 2`` for constant velocity, 0 for rest).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from ..core import so3
from ..core.control import ControlParams, angular_acceleration
from ..errors import ConfigError
from ..sim.quadrature import simpson
from ..sim.simulate import Trajectory

__all__ = ["chain_quantities", "accelerations", "eq21_rhs", "eq21_residuals", "CHAIN_HISTORIES", "simpson_piecewise",
           "settle_time"]

FloatArray = NDArray[np.float64]
CHAIN_HISTORIES = ("rest", "constant-velocity")


def settle_time(abscissa: float, gap: float, tol: float) -> float:
    """Time [s] for a mode decaying like ``exp(abscissa * t)`` to shrink a gap from ``gap`` to ``tol``.

    Parameters
    ----------
    abscissa : float
        The spectral abscissa [1/s] of the linearization at the equilibrium (max real part of its
        non-zero characteristic roots, e.g. :func:`attsync_verify.analysis.stability.spectral_abscissa`).
    gap : float
        The current distance from the equilibrium [rad] (e.g. the largest relative angle).
    tol : float
        The distance [rad] that counts as settled.

    Returns
    -------
    float
        ``log(gap / tol) / (-abscissa)`` [s] for ``abscissa < 0`` (0 when ``gap <= tol``: settled
        already); ``math.inf`` otherwise (the linearization gives no decay).

    Notes
    -----
    A linear estimate: it holds once the run is near the equilibrium, where the linearization
    describes it; it is a time scale for extending a run, not a bound.

    Examples
    --------
    >>> round(settle_time(-0.5, 1.0, math.exp(-2.0)), 12)
    4.0
    >>> settle_time(0.0, 1.0, 0.1)
    inf
    """
    if not abscissa < 0.0:
        return math.inf
    return max(0.0, math.log(gap / tol)) / (-abscissa)


def simpson_piecewise(f: FloatArray, t: FloatArray, breaks: Sequence[float] = ()) -> tuple[FloatArray, FloatArray]:
    """``int f dt`` over the sample grid ``t`` (last axis of ``f``), split at the sample times
    ``breaks``: composite Simpson (trapezoid on a piece with an odd number of intervals' last one)
    and, as an error estimate, |Simpson - trapezoid|. Returns ``(integral, estimate)``."""
    idx = [0] + [int(np.argmin(np.abs(t - b))) for b in breaks if t[0] < b < t[-1]] + [t.size - 1]
    total = np.zeros(f.shape[:-1])
    est = np.zeros(f.shape[:-1])
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        seg, ts = f[..., a:b + 1], t[a:b + 1]
        if seg.shape[-1] < 2:
            continue
        h = ts[1] - ts[0]
        trap = h * (0.5 * seg[..., 0] + seg[..., 1:-1].sum(-1) + 0.5 * seg[..., -1])
        L = seg.shape[-1] - 1
        ne = L - (L % 2)
        simp = simpson(np.moveaxis(seg[..., :ne + 1], -1, 0), h) if ne else 0.0
        if L % 2:
            simp = simp + 0.5 * h * (seg[..., -2] + seg[..., -1])
        total += simp
        est += np.abs(simp - trap)
    return total, est


def _norm(x: FloatArray, axis: int = -1) -> FloatArray:
    return np.linalg.norm(x, axis=axis)


def chain_quantities(traj: Trajectory, histories: Sequence[str], *, window: float) -> list[dict]:
    """Per run of the batched ``traj``: the measured values and the proof's bounds (see the module
    docstring). ``histories``: "rest" or "constant-velocity" per run. ``window``: length [s] of the
    final window of the limits. Returns one dict of plain floats / lists per run."""
    if len(traj.batch_shape) != 1:
        raise ConfigError("chain_quantities needs a batched trajectory")
    hist = list(histories)
    if any(h not in CHAIN_HISTORIES for h in hist):
        raise ConfigError(f"chain_quantities supports histories {CHAIN_HISTORIES}, got {sorted(set(hist))}")
    t = np.asarray(traj.t, dtype=float)
    net = traj.network
    src, dst = net.src, net.dst
    deg = net.degrees.astype(float)
    T = traj.delay
    params = ControlParams.from_systems(traj.systems)
    R, w, Rd, wd, tau = traj.R, traj.w, traj.R_delayed, traj.w_delayed, traj.tau
    B, S, n = w.shape[:3]
    dw = accelerations(params, w, tau)
    RiT = np.swapaxes(R[:, :, src], -1, -2)
    e = w[:, :, src] - np.einsum("bsnij,bsnj->bsni", RiT @ Rd[:, :, dst], wd[:, :, dst])
    tail = t >= t[-1] - window - 1e-9
    out = []
    for b in range(B):
        sysm = traj.systems[b]
        g = sysm.gains
        H = sysm.inertia
        lam_min = np.linalg.eigvalsh(H)[:, 0]
        w0 = w[b, 0]
        kinetic0 = 0.5 * float(np.einsum("ni,nij,nj->", w0, H, w0))
        Rrel0 = np.swapaxes(R[b, 0, dst], -1, -2) @ R[b, 0, src]
        potential0 = 0.5 * g.k_P * float(np.sum(so3.phi(Rrel0)))
        n2 = np.sum(w0 * w0, -1)
        if hist[b] == "rest":
            J0, Q0 = np.zeros(n), np.zeros(n)
        else:
            J0, Q0 = T * n2, 0.5 * T * T * n2
        V0 = kinetic0 + potential0 + 0.5 * g.k_v * float(np.sum(deg * J0))
        E0 = V0 + 0.5 * g.k_P * float(np.sum(deg * Q0))
        Bw = np.sqrt(2.0 * E0 / lam_min)
        G = g.K_D + g.P
        G2 = np.linalg.norm(G, 2, axis=(-2, -1))
        nb = np.zeros(n)
        np.add.at(nb, src, Bw[dst])
        Btau = g.k_v * (deg * Bw + nb) + g.k_P * deg + G2 * Bw
        Hn = np.linalg.norm(H, 2, axis=(-2, -1))
        Hinv = np.linalg.norm(np.linalg.inv(H), 2, axis=(-2, -1))
        Bdw = Hinv * (Hn * Bw ** 2 + Btau)
        Bde = Bdw[src] + Bw[src] * Bw[dst] + Bdw[dst]
        sup_w = _norm(w[b]).max(0)
        sup_tau = _norm(tau[b]).max(0)
        sup_dw = _norm(dw[b]).max(0)
        dt_s = np.diff(t)
        lip_w = (_norm(np.diff(w[b], axis=0)) / dt_s[:, None]).max(0)
        de = _norm(np.diff(e[b], axis=0)) / dt_s[:, None]
        crosses_T = (t[:-1] < T - 1e-9) & (t[1:] > T - 1e-9)     # the interval ending at or containing t = T
        lip_e = np.where(crosses_T[:, None], 0.0, de).max(0)
        jump_e = np.zeros(len(src)) if hist[b] != "rest" else _norm(w0[dst])   # |R_i^T R_j(0) w_j(0)|
        fP = np.einsum("sni,nij,snj->s", w[b], g.P, w[b])
        fE = 0.5 * g.k_v * np.sum(e[b] * e[b], axis=(-1, -2))
        IP, IP_est = simpson_piecewise(fP, t, breaks=(T,))
        IE, IE_est = simpson_piecewise(fE, t, breaks=(T,))
        sv_del = so3.skew_vee(np.swapaxes(Rd[b][:, dst], -1, -2) @ R[b][:, src])
        sv_now = so3.skew_vee(np.swapaxes(R[b][:, dst], -1, -2) @ R[b][:, src])
        sums22 = np.zeros((S, n, 3))
        sums24 = np.zeros((S, n, 3))
        # numpy's stubs type ufunc.at's indices as an integer array only; a (slice, array) tuple is valid numpy
        np.add.at(sums22, (slice(None), src), sv_del)  # type: ignore[arg-type]
        np.add.at(sums24, (slice(None), src), sv_now)  # type: ignore[arg-type]
        lag = np.linalg.norm(np.swapaxes(Rd[b], -1, -2) @ R[b] - np.eye(3), axis=(-2, -1))   # |R_j^T(t-T) R_j - I|_F
        iu = np.triu_indices(n, 1)
        Rp = np.swapaxes(R[b][:, iu[1]], -1, -2) @ R[b][:, iu[0]]                            # every pair, i < j
        pair_angle = np.degrees(so3.angle(Rp))
        pair_sv = _norm(so3.skew_vee(Rp))
        out.append({
            "history": hist[b], "w0_norm_max": float(np.sqrt(n2.max())), "V0": V0, "E0": E0,
            "w_bounded": {"sup": sup_w.tolist(), "bound": Bw.tolist(), "ratio": float(np.max(sup_w / Bw))},
            "tau_bounded": {"sup": sup_tau.tolist(), "bound": Btau.tolist(), "ratio": float(np.max(sup_tau / Btau)),
                            "sup_e": float(_norm(e[b]).max()), "bound_e": float(np.max(Bw[src] + Bw[dst]))},
            "dw_bounded": {"sup": sup_dw.tolist(), "bound": Bdw.tolist(), "ratio": float(np.max(sup_dw / Bdw))},
            "uniform_continuity": {"lipschitz_w": lip_w.tolist(), "bound_w": Bdw.tolist(),
                                   "ratio_w": float(np.max(lip_w / Bdw)), "lipschitz_e_off_T": lip_e.tolist(),
                                   "bound_e": Bde.tolist(), "ratio_e": float(np.max(lip_e / Bde)),
                                   "jump_e_at_T": jump_e.tolist(),
                                   "max_jump_e_at_T": float(np.max(jump_e, initial=0.0))},
            "L2": {"int_wPw": float(IP), "int_wPw_estimate": float(IP_est), "int_kv_e2": float(IE),
                   "int_kv_e2_estimate": float(IE_est), "bound": E0,
                   "ratio": float(max(IP, IE) / E0) if E0 > 0 else 0.0},
            "tail": {"window": window, "max_w": float(_norm(w[b][tail]).max()), "max_e": float(_norm(e[b][tail]).max()),
                     "max_dw": float(_norm(dw[b][tail]).max()), "max_eq22": float(_norm(sums22[tail]).max()),
                     "max_eq24": float(_norm(sums24[tail]).max()), "max_eq23_lag": float(lag[tail].max()),
                     "max_pair_angle_deg": float(pair_angle[tail].max()),
                     "max_pair_skew_vee": float(pair_sv[tail].max()),
                     "final_pair_angle_deg": float(pair_angle[-1].max())},
            "initial_pair_angle_deg": float(pair_angle[0].max()),
        })
    return out


def accelerations(params: ControlParams, w: FloatArray, tau: FloatArray) -> FloatArray:
    """``dw/dt`` of (2) at every sample (``w``, ``tau``: (B, S, n, 3)), by
    :func:`attsync_verify.core.control.angular_acceleration` with the samples of each run as its batch."""
    out = np.empty_like(w)
    S = w.shape[1]
    params = params.per_run()  # one entry per run (the distinct systems expanded)
    for b in range(w.shape[0]):
        per = replace(params, H=np.broadcast_to(params.H[b], (S,) + params.H.shape[1:]),
                      H_inv=np.broadcast_to(params.H_inv[b], (S,) + params.H_inv.shape[1:]), which=None)
        out[b] = angular_acceleration(per, w[b], tau[b])
    return out


def eq21_rhs(traj: Trajectory) -> FloatArray:
    """The right side of (21) per run, sample and body, written pair by pair from the paper:
    ``-k_v sum_j (w_i - R_i^T R_j(t-T) w_j(t-T)) - k_P sum_j skew_vee(R_j^T(t-T) R_i) - (K_D,i + P_i) w_i``.

    A reference for the check of (21): the simulator evaluates (6) with neighbour sums
    (:func:`attsync_verify.core.control.control_torque`); this is the printed per-pair form."""
    if len(traj.batch_shape) != 1:
        raise ConfigError("eq21_rhs needs a batched trajectory")
    net = traj.network
    src, dst = net.src, net.dst
    R, w, Rd, wd = traj.R, traj.w, traj.R_delayed, traj.w_delayed
    k_v = np.array([s.gains.k_v for s in traj.systems])[:, None, None, None]
    k_P = np.array([s.gains.k_P for s in traj.systems])[:, None, None, None]
    G = np.stack([s.gains.K_D + s.gains.P for s in traj.systems])
    RiT = np.swapaxes(R[:, :, src], -1, -2)
    e = w[:, :, src] - np.einsum("bsnij,bsnj->bsni", RiT @ Rd[:, :, dst], wd[:, :, dst])
    sv = so3.skew_vee(np.swapaxes(Rd[:, :, dst], -1, -2) @ R[:, :, src])
    per_pair = -k_v * e - k_P * sv
    out = -np.einsum("bnij,bsnj->bsni", G, w)
    np.add.at(out, (slice(None), slice(None), src), per_pair)  # type: ignore[arg-type]  # (slices, array): valid numpy
    return out


def eq21_residuals(traj: Trajectory, *, gyro_sign: float = 1.0) -> dict:
    """Two residuals of (21) along a densely sampled batched ``traj`` (``sample_dt = dt``):

    - ``torque``: ``max |tau(simulator) - rhs(21)|`` per run (rounding level: the same law);
    - ``motion``: ``|dw/dt - H^-1 [S(H w) w + rhs(21)]|`` per run and sample, with dw/dt the
      4th-order central difference of the samples; NaN where the stencil crosses a multiple of T
      (where dw/dt may jump), so it shrinks like ``dt^4`` where (21) describes the motion.

    ``gyro_sign=-1`` models ``H dw/dt + S(H w) w = rhs`` instead (a MUTANT of (21)).
    """
    rhs = eq21_rhs(traj)
    torque = np.max(np.abs(traj.tau - rhs), axis=(1, 2, 3))
    t = np.asarray(traj.t, dtype=float)
    h = float(t[1] - t[0])
    m = int(round(traj.delay / h))
    w = traj.w
    params = ControlParams.from_systems(traj.systems).per_run()
    extra: FloatArray | float = 0.0
    if gyro_sign != 1.0:
        Hw = np.einsum("bnij,bsnj->bsni", params.H, w)
        extra = (gyro_sign - 1.0) * np.cross(Hw, w)
    model = accelerations(params, w, rhs + extra)
    fd = (w[:, :-4] - 8 * w[:, 1:-3] + 8 * w[:, 3:-1] - w[:, 4:]) / (12 * h)
    motion = np.full(w.shape[:2], np.nan)
    motion[:, 2:-2] = np.max(np.abs(fd - model[:, 2:-2]), axis=(-1, -2))
    pos = np.arange(w.shape[1]) % m
    motion[:, (pos < 2) | (pos > m - 2)] = np.nan
    return {"torque": torque, "motion": motion, "h": h}
