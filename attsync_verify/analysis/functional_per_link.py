"""The per-link functional W along runs with per-link delays (issue 22).

With body i receiving body j's data ``T_ij`` late (one ordered pair ``p = (i, j)`` of the network's
``src``/``dst`` order), the per-link functional with Young weights 1 is

``W = 1/2 sum_i w_i^T H_i w_i + (k_P/2) sum_p phi(R_j^T R_i) + sum_p [(k_v/2) J_p + (k_P/2) Q_p]``,
``J_p = int_{t-T_p}^t |w_j|^2``, ``Q_p = int_{t-T_p}^t (s - t + T_p) |w_j(s)|^2 ds``,

and along the closed loop

``dW/dt = -(k_v/2) sum_p |e_p|^2 - sum_i w_i^T (K_D,i + P_i) w_i + k_P sum_p X_p + (k_P/2) sum_p (T_p |w_j|^2 - J_p)``

with ``e_p = w_i - R_i^T R_j(t - T_p) w_j(t - T_p)`` and
``X_p = w_i^T (skew_vee(R_j^T R_i) - skew_vee(R_j(t - T_p)^T R_i))``. The per-link bound
(``delays.W_per_link``) is ``dW/dt <= B = -(k_v/2) sum_p |e_p|^2 - sum_i w_i^T (K_D,i + P_i - c_i I) w_i``,
``c_i`` from :func:`attsync_verify.core.system.per_link_rule`.

:func:`per_link_series` evaluates W from the sampled states (sampling interval = the step, so every
``t - T_p`` is a sample or a history point), dW/dt from the formula, and the bound, on a batch of runs.
W itself is measured from the states and its integrals, independently of the dW/dt formula; the two are
compared by central differences.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.system import System, per_link_rule
from ..errors import ConfigError
from ..sim.quadrature import cumulative_integral
from ..sim.simulate import simulate
from .functional import history_samples

__all__ = ["PerLinkSeries", "per_link_series", "per_link_series_of", "check_per_link_series",
           "per_link_functional_record"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PerLinkSeries:
    """W, dW/dt and the per-link bound along a batch of runs: arrays of shape ``(B, S)``."""

    t: FloatArray
    kinetic: FloatArray      # 1/2 sum w_i^T H_i w_i
    potential: FloatArray    # (k_P/2) sum_p phi(R_j^T R_i)
    delay_term: FloatArray   # (k_v/2) sum_p J_p
    dV_kv: FloatArray        # -(k_v/2) sum_p |e_p|^2
    dV_damping: FloatArray   # -sum_i w_i^T (K_D,i + P_i) w_i
    dV_X: FloatArray         # k_P sum_p X_p
    balance: FloatArray      # V(t) + int_0^t [(k_v/2) sum|e_p|^2 + sum w^T P w + sum w^T (K_D - c_i I) w] - V(0)
    V: FloatArray            # kinetic + potential + (k_v/2) sum_p J_p (the per-link V)
    dVdt: FloatArray         # -(k_v/2) sum_p |e_p|^2 - sum_i w_i^T (K_D,i + P_i) w_i + k_P sum_p X_p
    W: FloatArray            # measured from the states and the per-pair window integrals
    dWdt: FloatArray         # the closed-loop formula
    bound: FloatArray        # -(k_v/2) sum|e_p|^2 - sum w_i^T (K_D,i + P_i - c_i I) w_i
    wsq: FloatArray          # |w_i|^2 per body, shape (B, S, n): the bound with another c is bound + wsq @ (c' - c)
    rule: FloatArray         # c_i per body, shape (n,)
    scale: FloatArray        # V(0) + max kinetic + 1 per run, shape (B,) (as the uniform series)
    fd_mismatch: FloatArray  # max |central difference of W - dW/dt| per run, shape (B,)

    def margins(self) -> dict[str, FloatArray]:
        """Per run, relative to ``scale``: ``dWdt`` (max dW/dt), ``bound_gap`` (max dW/dt - B),
        ``increase`` (max W(t_{k+1}) - W(t_k)), ``fd`` (the formula against central differences of W).

        Returns
        -------
        dict of str to ndarray, shape (B,)
        """
        return {"dWdt": self.dWdt.max(-1) / self.scale, "bound_gap": (self.dWdt - self.bound).max(-1) / self.scale,
                "increase": np.diff(self.W, axis=-1).max(-1) / self.scale, "fd": self.fd_mismatch / self.scale}


def _quad(x: FloatArray, A: FloatArray, y: FloatArray) -> FloatArray:
    return np.einsum("...i,...ij,...j->...", x, A, y)


def per_link_series(system: System, R0: ArrayLike, w0: ArrayLike, *, history: str = "rest", dt: float,
                    t_end: float, rule: ArrayLike | None = None) -> PerLinkSeries:
    """Simulate a batch of runs of ``system`` (numpy loop, sampled at every step) and evaluate W, dW/dt and
    the per-link bound.

    Parameters
    ----------
    system : System (per-link or one delay)
    R0 : array_like, shape (B, n, 3, 3)
    w0 : array_like, shape (B, n, 3)
    history : "rest" or "constant-velocity" (the same for every run)
    dt : float
        the step; every delay must be at least two steps and a multiple of it.
    t_end : float
    rule : array_like, shape (n,), optional
        the ``c_i`` of the bound (default :func:`~attsync_verify.core.system.per_link_rule`; a mutant passes
        another one).

    Returns
    -------
    PerLinkSeries

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import PAPER_INERTIA
    >>> s = System.build(named_topology("path:3"), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D=35.0,
    ...                  delay=[[0, 0.5, 0], [1.5, 0, 1.0], [0, 1.0, 0]])
    >>> R0 = so3.exp(np.array([[[0.0, 0.0, 0.8], [0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]]))
    >>> fs = per_link_series(s, R0, np.zeros((1, 3, 3)), dt=0.05, t_end=4.0)
    >>> bool(fs.margins()["dWdt"][0] <= 0), bool(fs.margins()["bound_gap"][0] <= 1e-9)
    (True, True)
    """
    R0 = np.asarray(R0, dtype=float)
    w0 = np.broadcast_to(np.asarray(w0, dtype=float), R0.shape[:-1]).copy()
    if R0.ndim != 4:
        raise ConfigError(f"R0 must have shape (B, n, 3, 3), got {R0.shape}")
    _steps(system, float(dt))
    traj = simulate(system, R0, w0, history=history, dt=float(dt), t_end=t_end, sample_dt=float(dt), backend="numpy")
    return per_link_series_of(traj, [history] * R0.shape[0], rule=rule)


def check_per_link_series(system: System, dt: float, history: object) -> None:
    """Raise ConfigError (one line, before any work) unless :func:`per_link_series` can take ``system`` at the
    step ``dt`` with ``history``: every delay at least two steps, their common divisor too, and the history
    "rest" or "constant-velocity"."""
    _steps(system, float(dt))
    if not isinstance(history, str) or history not in ("rest", "constant-velocity"):
        raise ConfigError("the per-link functional takes the history 'rest' or 'constant-velocity' (its windows "
                          "[-T_ij, 0] differ per link)")


def _steps(system: System, h: float) -> tuple[NDArray[np.int64], int]:
    T = system.pair_delays
    steps = np.rint(T / h).astype(np.int64)
    if np.any(steps < 2) or np.any(np.abs(steps * h - T) > 1e-9 * T):
        raise ConfigError(f"the step {h!r} must divide every delay (at least twice)")
    seg = int(np.gcd.reduce(steps))
    if seg < 2:
        raise ConfigError(f"the delays' common divisor must be at least two steps of {h!r} (refine dt)")
    return steps, seg


def per_link_series_of(traj: Any, histories: Sequence[str], *, rule: ArrayLike | None = None) -> PerLinkSeries:
    """:func:`per_link_series` of a batched trajectory ``(B,)`` sampled at every step (one system, its
    per-link or one delay), with one history ("rest" or "constant-velocity") per run.

    Parameters
    ----------
    traj : Trajectory, batch shape (B,)
    histories : sequence of str, one per run
    rule : array_like, shape (n,), optional

    Returns
    -------
    PerLinkSeries
    """
    system = traj.systems.reshape(-1)[0]
    t = np.asarray(traj.t, dtype=float)
    h = float(t[1] - t[0])
    T = system.pair_delays
    steps, seg = _steps(system, h)
    M = int(steps.max())
    R, w = np.asarray(traj.R), np.asarray(traj.w)            # (B, S, n, 3, 3), (B, S, n, 3)
    if R.ndim != 5:
        raise ConfigError("per_link_series_of takes a trajectory with one batch axis")
    B, S = R.shape[:2]
    net = system.network
    src, dst = net.src, net.dst
    g = system.gains
    H, G = system.inertia, g.K_D + g.P
    c = per_link_rule(system) if rule is None else np.asarray(rule, dtype=float)

    Rx = np.empty((B, M + S) + R.shape[2:])
    wx = np.empty((B, M + S) + w.shape[2:])
    for b in range(B):
        hR, hw = history_samples(histories[b], R[b, 0], w[b, 0], system.delay, h)
        Rx[b, :M], wx[b, :M] = hR[:-1], hw[:-1]
    Rx[:, M:], wx[:, M:] = R, w
    k = np.arange(S)
    lag = (k[:, None] + M) - steps[None, :]                     # (S, 2E): the index of t - T_p
    Rd = Rx[:, lag, dst[None, :]]                               # R_j(t - T_p), (B, S, 2E, 3, 3)
    wd = wx[:, lag, dst[None, :]]

    gx = np.sum(wx * wx, -1)                                    # |w_j(s)|^2 on s = -T_max .. t_end
    s_grid = -system.delay + h * np.arange(M + S)
    G0 = cumulative_integral(gx, h, seg, axis=1)
    G1 = cumulative_integral(s_grid[None, :, None] * gx, h, seg, axis=1)
    now = (k + M)[:, None]
    J = G0[:, now, dst[None, :]] - G0[:, lag, dst[None, :]]                                    # (B, S, 2E)
    Q = (G1[:, now, dst[None, :]] - G1[:, lag, dst[None, :]]) - (t[:, None] - T[None, :]) * J

    kinetic = 0.5 * _quad(w, H, w).sum(-1)
    Ri, Rj = R[:, :, src], R[:, :, dst]
    Rrel = np.swapaxes(Rj, -1, -2) @ Ri
    potential = 0.5 * g.k_P * so3.phi(Rrel).sum(-1)
    V = kinetic + potential + 0.5 * g.k_v * J.sum(-1)
    W = V + 0.5 * g.k_P * Q.sum(-1)

    wi = w[:, :, src]
    e = wi - np.einsum("bspij,bspj->bspi", np.swapaxes(Ri, -1, -2) @ Rd, wd)
    ekv = 0.5 * g.k_v * np.sum(e * e, axis=(-1, -2))
    X = np.einsum("...i,...i->...", wi, so3.skew_vee(Rrel) - so3.skew_vee(np.swapaxes(Rd, -1, -2) @ Ri))
    wj2 = np.sum(w[:, :, dst] ** 2, -1)
    damping = -_quad(w, G, w).sum(-1)
    dVdt = -ekv + damping + g.k_P * X.sum(-1)
    dWdt = dVdt + 0.5 * g.k_P * (T * wj2 - J).sum(-1)
    bound = -ekv - _quad(w, G - c[:, None, None] * np.eye(3), w).sum(-1)

    D = g.K_D - c[:, None, None] * np.eye(3)
    f = ekv + _quad(w, g.P, w).sum(-1) + _quad(w, D, w).sum(-1)
    balance = V + cumulative_integral(f, h, seg, axis=1) - V[:, :1]
    scale = V[:, 0] + np.max(np.where(np.isfinite(kinetic), kinetic, -np.inf), axis=-1, initial=0.0) + 1.0
    fd = np.abs((W[:, 2:] - W[:, :-2]) / (2 * h) - dWdt[:, 1:-1]).max(-1) if S > 2 else np.zeros(B)
    return PerLinkSeries(t=t, kinetic=kinetic, potential=potential, delay_term=0.5 * g.k_v * J.sum(-1), dV_kv=-ekv,
                         dV_damping=damping, dV_X=g.k_P * X.sum(-1), balance=balance, V=V, dVdt=dVdt, W=W,
                         dWdt=dWdt, bound=bound, wsq=np.sum(w * w, -1), rule=c, scale=scale, fd_mismatch=fd)


def describe_series(fs: PerLinkSeries) -> dict[str, Any]:
    """The worst margins of a series as plain floats (for evidence and reports).

    Returns
    -------
    dict
    """
    return {k: float(v.max()) for k, v in fs.margins().items()}


def per_link_functional_record(scenario: Any, t_samples: ArrayLike | None = None) -> dict[str, Any]:
    """The ``simulate --functional`` JSON fields of a scenario with per-link delays: those of
    :func:`attsync_verify.analysis.functional.functional_record` (``V``, ``V_terms``, ``dVdt``, ``dV_terms``,
    ``W``, ``dWdt``, ``functional_summary``), each with one window per ordered pair.

    Parameters
    ----------
    scenario : Scenario
        a resolved scenario with per-link delays, a "rest" or "constant-velocity" history.
    t_samples : array_like, optional
        times on the scenario's grid (default: every sample of ``scenario.sample_dt``).

    Returns
    -------
    dict
    """
    from ..errors import ShapeError

    check_per_link_series(scenario.system, scenario.dt, scenario.history)
    traj = simulate(scenario.system, np.asarray(scenario.R0)[None], np.asarray(scenario.w0)[None],
                    history=scenario.history, dt=scenario.dt, t_end=scenario.t_end, sample_dt=scenario.dt)
    fs = per_link_series_of(traj, [str(scenario.history)])
    if t_samples is None:
        idx = np.arange(0, fs.t.size, max(1, int(round(scenario.sample_dt / scenario.dt))))
    else:
        idx = np.rint(np.asarray(t_samples, dtype=float) / scenario.dt).astype(int)
        if idx.min() < 0 or idx.max() >= fs.t.size:
            raise ShapeError("t_samples must lie on the scenario's time grid")
    one = {k: getattr(fs, k)[0] for k in ("kinetic", "potential", "delay_term", "dV_kv", "dV_damping", "dV_X", "V",
                                          "dVdt", "W", "dWdt", "balance")}
    pos = one["dVdt"][1:] > 1e-9 * fs.scale[0]  # NaN (after a divergence) counts as not positive
    return {
        "V": one["V"][idx],
        "V_terms": {"kinetic": one["kinetic"][idx], "potential": one["potential"][idx],
                    "delay": one["delay_term"][idx]},
        "dVdt": one["dVdt"][idx],
        "dV_terms": {"kv_square": one["dV_kv"][idx], "damping": one["dV_damping"][idx], "k_P_X": one["dV_X"][idx]},
        "W": one["W"][idx],
        "dWdt": one["dWdt"][idx],
        "functional_summary": {
            "V0": float(one["V"][0]), "max_V_minus_V0": float(np.nanmax(one["V"] - one["V"][0])),
            "max_dVdt_t_gt_0": float(np.nanmax(one["dVdt"][1:])), "fraction_dVdt_positive": float(np.mean(pos)),
            "max_dWdt_t_gt_0": float(np.nanmax(one["dWdt"][1:])), "max_balance20": float(np.nanmax(one["balance"])),
            "dense_dt": scenario.dt,
            "note": "per-link delays: V = kinetic + potential + (k_v/2) sum_ij int_(t-T_ij)^t |w_j|^2, W = V + "
                    "(k_P/2) sum_ij int_(t-T_ij)^t (s-t+T_ij)|w_j|^2 ds, dV/dt and dW/dt from the closed loop, "
                    "balance20 with K_D,i - c_i I, c_i = (k_P/2) sum_j (T_ij + T_ji); computed from a dense rerun "
                    "(sample_dt = dt)",
        },
    }
