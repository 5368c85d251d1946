"""The Lyapunov-Krasovskii functional of Theorem 1's proof along simulated trajectories.

Implements, for a :class:`~attsync_verify.sim.simulate.Trajectory` sampled densely
(``sample_dt`` dividing the delay; ``sample_dt = dt`` is the intended use):

- V of eq. (13) with its three terms (kinetic, potential ``(k_P/2) sum_i sum_{j in N_i}
  phi(R_j^T R_i)``, delay ``(k_v/2) sum_i sum_{j in N_i} int_{t-T}^t w_j^T w_j``);
- dV/dt of eq. (16) with its three terms and ``X_ij`` from its definition and from (17), and the
  right side of (14) (the coupling term before (15) is applied);
- the integrated balance (20) with each dissipation integral and ``D_i = K_D,i - k_P T |N_i| I``;
- the integrated bound (18) per ordered pair, and the exact remainder that the printed
  proof drops: ``int_0^t X_ij <= (T/2) int_0^t (|w_i|^2 + |w_j|^2) + (Q_j(0) - Q_j(t))/2``;
- the corrected functional ``W = V + (k_P/2) sum_i sum_{j in N_i} Q_j(t)`` with
  ``Q_j(t) = int_{-T}^0 int_{t+theta}^t |w_j|^2 ds dtheta = int_{t-T}^t (s - t + T) |w_j(s)|^2 ds``
  and its derivative ``dW/dt = dV/dt + (k_P/2) sum_j |N_j| (T |w_j|^2 - int_{t-T}^t |w_j|^2)``;
- (the history's delay integrals at t = 0 in closed form, for W(0) and the certificates, are in
  :mod:`attsync_verify.analysis.history_integrals`).

Integrals over time are 4th-order cumulative Simpson sums on the sample grid, split at
every multiple of the delay (where the delayed signals have kinks or jumps); the left
limit at ``t = T`` is taken from the history's end value. Histories are described by
plain dicts (:func:`history_from_description`) so that a case can be saved and replayed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..errors import ConfigError, ShapeError
from ..sim.quadrature import cumulative_integral
from ..sim.simulate import Trajectory
from .histories import SampledHistory, sampled_history

if TYPE_CHECKING:
    from ..sim.presets import Scenario

__all__ = [
    "FunctionalSeries",
    "functional_series",
    "history_from_description",
    "history_samples",
    "axis_profile_history",
    "cumulative_integral",
    "HISTORY_KINDS",
    "functional_record",
    "functional_bytes",
]

FloatArray = NDArray[np.float64]
HISTORY_KINDS = ("rest", "constant-velocity", "axis-profile", "samples")


# --------------------------------------------------------------------------- histories
def axis_profile_history(R0: ArrayLike, axes: ArrayLike, alpha: ArrayLike, beta: ArrayLike, *, k: int = 1,
                         delay: float, shape: str = "sin2",
                         tau: float = 0.05) -> Callable[[float], tuple[FloatArray, FloatArray]]:
    """A non-rest history consistent with the kinematics (1) on ``[-T, 0]``.

    Body ``j`` turns about the fixed unit axis ``n_j`` with speed
    ``c_j(s) = alpha_j + beta_j sin^2(k pi s / T)``, so ``w_j(s) = c_j(s) n_j`` and
    ``R_j(s) = R_j(0) exp(theta_j(s) S(n_j))`` with
    ``theta_j(s) = int_0^s c_j = alpha_j s + beta_j (s/2 - sin(2 k pi s/T) T/(4 k pi))``
    (exact: ``dR_j/ds = R_j S(w_j)``). ``w_j(0) = alpha_j n_j``.

    ``shape="exp"`` uses ``c_j(s) = alpha_j + beta_j exp(-(s + T)/tau)`` instead (a boundary
    layer of width ``tau`` at ``s = -T``), with ``theta_j(s) = alpha_j s + beta_j tau
    (exp(-T/tau) - exp(-(s+T)/tau))``.

    Parameters
    ----------
    R0 : array_like, shape (n, 3, 3)
        the attitudes at ``s = 0``.
    axes : array_like, shape (n, 3)
        the fixed turning axes ``n_j`` (normalised here; non-zero).
    alpha, beta : array_like, shape (n,) or scalar
        the speed profile's coefficients.
    k : int
        number of ``sin^2`` bumps per delay (``shape="sin2"``).
    delay : float
        the delay ``T``.
    shape : {"sin2", "exp"}
    tau : float
        boundary-layer width for ``shape="exp"``.

    Returns
    -------
    callable
        ``s -> (R (n, 3, 3), w (n, 3))`` on ``[-T, 0]``, the form ``simulate(history=...)`` takes.

    Examples
    --------
    >>> h = axis_profile_history(np.eye(3)[None], [[0.0, 0.0, 1.0]], 0.5, 0.0, delay=1.0)
    >>> R, w = h(-1.0)
    >>> round(float(so3.angle(R[0])), 6), w[0].tolist()
    (0.5, [0.0, 0.0, 0.5])
    """
    R0 = so3.validate_rotations(R0, "R0")
    axes = np.asarray(axes, dtype=float)
    n = R0.shape[0]
    if axes.shape != (n, 3):
        raise ShapeError(f"Expected `axes` to have shape ({n}, 3), got {axes.shape}")
    norms = np.linalg.norm(axes, axis=-1)
    if np.any(norms < 1e-12) or not np.all(np.isfinite(axes)):
        raise ConfigError("every history axis must be a finite non-zero vector")
    axes = axes / norms[:, None]
    alpha = np.broadcast_to(np.asarray(alpha, dtype=float), (n,)).copy()
    beta = np.broadcast_to(np.asarray(beta, dtype=float), (n,)).copy()
    if not (np.all(np.isfinite(alpha)) and np.all(np.isfinite(beta))):
        raise ConfigError("history alpha and beta must be finite")
    if int(k) != k or k < 1:
        raise ConfigError(f"history k must be a positive integer, got {k!r}")
    if shape not in ("sin2", "exp"):
        raise ConfigError(f"history shape must be 'sin2' or 'exp', got {shape!r}")
    if shape == "exp" and not (np.isfinite(tau) and tau > 0):
        raise ConfigError(f"history tau must be positive, got {tau!r}")
    a = k * np.pi / delay

    def history(s: float) -> tuple[FloatArray, FloatArray]:
        if shape == "exp":
            e = np.exp(-(s + delay) / tau)
            c = alpha + beta * e
            theta = alpha * s + beta * tau * (np.exp(-delay / tau) - e)
        else:
            c = alpha + beta * np.sin(a * s) ** 2
            theta = alpha * s + beta * (0.5 * s - np.sin(2.0 * a * s) / (4.0 * a))
        return R0 @ so3.exp(theta[:, None] * axes), c[:, None] * axes

    return history


def history_from_description(desc: dict, R0: ArrayLike,
                             w0: ArrayLike,  # noqa: ARG001 (public signature: a description is read with the whole state at 0)
                             delay: float) -> str | Callable[[float], tuple[FloatArray, FloatArray]] | SampledHistory:
    """The ``simulate`` history argument for a plain description.

    ``{"type": "rest"}``, ``{"type": "constant-velocity"}`` or ``{"type": "axis-profile",
    "axes": (n, 3), "alpha": (n,), "beta": (n,), "k": int, optional "shape": "sin2" | "exp",
    "tau"}`` (see :func:`axis_profile_history`;
    for a consistent history ``w0`` should equal ``alpha_j n_j``), or ``{"type": "samples", "w": (K, n, 3)}``
    (velocities held between samples: :class:`~attsync_verify.analysis.histories.SampledHistory`).

    Parameters
    ----------
    desc : dict
        the description (plain data, as saved in a replayable case).
    R0 : array_like, shape (n, 3, 3)
    w0 : array_like, shape (n, 3)
    delay : float

    Returns
    -------
    str or callable
        ``"rest"``, ``"constant-velocity"``, the callable of :func:`axis_profile_history` or a
        :class:`~attsync_verify.analysis.histories.SampledHistory`.

    Raises
    ------
    ConfigError
        an unknown type or a missing field.

    Examples
    --------
    >>> history_from_description({"type": "rest"}, np.eye(3)[None], np.zeros((1, 3)), 1.0)
    'rest'
    """
    if not isinstance(desc, dict) or desc.get("type") not in HISTORY_KINDS:
        raise ConfigError(f"history description must be a dict with type in {HISTORY_KINDS}, got {desc!r}")
    if desc["type"] in ("rest", "constant-velocity"):
        return desc["type"]
    if desc["type"] == "samples":
        return sampled_history(desc, R0, delay)
    try:
        return axis_profile_history(R0, desc["axes"], desc["alpha"], desc["beta"], k=desc.get("k", 1),
                                    delay=delay, shape=desc.get("shape", "sin2"), tau=desc.get("tau", 0.05))
    except KeyError as exc:
        raise ConfigError(f"axis-profile history needs field {exc.args[0]!r}") from None


def history_samples(history: str | Callable[[float], tuple[ArrayLike, ArrayLike]], R0: ArrayLike, w0: ArrayLike,
                    delay: float, h: float) -> tuple[FloatArray, FloatArray]:
    """History values on the grid ``s = -T, -T + h, ..., 0`` (the last one is the left limit
    ``(R(0-), w(0-))``).

    Parameters
    ----------
    history : str or callable
        ``"rest"``, ``"constant-velocity"`` or ``s -> (R, w)``.
    R0 : array_like, shape (n, 3, 3)
    w0 : array_like, shape (n, 3)
    delay : float
    h : float
        the grid spacing (``delay / h`` is rounded to an integer).

    Returns
    -------
    R : ndarray, shape (K, n, 3, 3)
    w : ndarray, shape (K, n, 3)
        with ``K = T/h + 1``.

    Examples
    --------
    >>> R, w = history_samples("constant-velocity", np.eye(3)[None], [[0.0, 0.0, 1.0]], 1.0, 0.5)
    >>> R.shape, round(float(so3.angle(R[0, 0])), 6)
    ((3, 1, 3, 3), 1.0)
    """
    R0 = np.asarray(R0, dtype=float)
    w0 = np.asarray(w0, dtype=float)
    m = int(round(delay / h))
    s = -delay + h * np.arange(m + 1)
    s[-1] = 0.0
    if isinstance(history, str):
        if history == "rest":
            return np.broadcast_to(R0, (m + 1,) + R0.shape).copy(), np.zeros((m + 1,) + w0.shape)
        if history == "constant-velocity":
            return R0[None] @ so3.exp(s[:, None, None] * w0[None]), np.broadcast_to(w0, (m + 1,) + w0.shape).copy()
        raise ConfigError(f"unknown history {history!r}")
    if not callable(history):
        raise ConfigError(f"history must be 'rest', 'constant-velocity' or a callable, got {history!r}")
    Rs, ws = zip(*(history(float(x)) for x in s), strict=True)
    n = R0.shape[-3]
    return (np.stack([np.broadcast_to(np.asarray(r, dtype=float), (n, 3, 3)) for r in Rs]),
            np.stack([np.broadcast_to(np.asarray(v, dtype=float), (n, 3)) for v in ws]))


# --------------------------------------------------------------------------- the series
@dataclass(frozen=True, eq=False)
class FunctionalSeries:
    """V, dV/dt, W and the proof's integrated quantities along one or a batch of runs.

    Shapes: ``(*batch, S)`` for scalars per sample (the trajectory's batch shape first), ``(*batch, S, 2E)``
    per ordered pair (the network's ``src``/``dst`` order), ``(..., S, n)`` per body.
    All time integrals run from 0 to the sample time.
    """

    t: FloatArray
    kinetic: FloatArray          # 1/2 sum w_i^T H_i w_i
    potential: FloatArray        # (k_P/2) sum_i sum_j phi(R_j^T R_i)
    delay_term: FloatArray       # (k_v/2) sum_i sum_j int_{t-T}^t |w_j|^2
    V: FloatArray                # eq. (13)
    dV_kv: FloatArray            # -(k_v/2) sum sum |w_i - R_i^T R_j(t-T) w_j(t-T)|^2
    dV_damping: FloatArray       # -sum w_i^T (K_D,i + P_i) w_i
    dV_X: FloatArray             # k_P sum sum X_ij
    dVdt: FloatArray             # eq. (16)
    dV14: FloatArray             # the right side of (14) (Lemma 1's term unexpanded)
    X: FloatArray                # X_ij from its definition
    X17: FloatArray              # X_ij from eq. (17)
    J: FloatArray                # int_{t-T}^t |w_j|^2 per body (simulator's value)
    Q: FloatArray                # int_{t-T}^t (s - t + T)|w_j(s)|^2 ds per body
    W: FloatArray                # V + (k_P/2) sum_j |N_j| Q_j
    dWdt: FloatArray             # dV/dt + (k_P/2) sum_j |N_j| (T |w_j|^2 - J_j)
    int_kv: FloatArray           # (k_v/2) sum sum int_0^t |...|^2   (>= 0)
    int_P: FloatArray            # sum int_0^t w_i^T P_i w_i
    int_D: FloatArray            # sum int_0^t w_i^T D_i w_i
    balance: FloatArray          # (20): V(t) + int_kv + int_P + int_D - V(0)   (claimed <= 0)
    W_balance: FloatArray        # W(t) + int_kv + int_P + int_D - W(0)     (<= 0 for every history)
    int_X: FloatArray            # int_0^t X_ij per ordered pair
    eq18_margin: FloatArray      # int_0^t X_ij - (T/2) int_0^t (|w_i|^2 + |w_j|^2)   (claimed <= 0)
    eq18_remainder: FloatArray   # (Q_j(0) - Q_j(t))/2: what the printed (18) drops
    scale: FloatArray            # V(0) + max kinetic + 1, a magnitude for tolerances
    k_v: FloatArray              # the gains, per run (for mutants and reports)
    k_P: FloatArray
    delay: float
    m: int                       # samples per delay

    def replace(self, **changes: Any) -> FunctionalSeries:
        """A copy with some fields replaced (used by mutant tests).

        Parameters
        ----------
        **changes
            field name -> new value.

        Returns
        -------
        FunctionalSeries

        Examples
        --------
        >>> from attsync_verify.core.network import network_from
        >>> from attsync_verify.core.system import System
        >>> from attsync_verify.sim.simulate import simulate
        >>> s2 = System.build(network_from("path:2"), inertia=1.0, k_v=1.0, k_P=1.0, P=1.0, K_D="theorem1", delay=0.5)
        >>> fs = functional_series(simulate(s2, np.stack([np.eye(3)] * 2), np.zeros((2, 3)), dt=0.1, t_end=0.5,
        ...                                 sample_dt=0.1, backend="numpy"))
        >>> float(fs.replace(W=fs.W + 1.0).W[0] - fs.W[0])
        1.0
        """
        return replace(self, **changes)

    def as_lists(self) -> dict[str, Any]:
        """Every field by name (arrays as they are).

        Returns
        -------
        dict

        Examples
        --------
        >>> from attsync_verify.core.network import network_from
        >>> from attsync_verify.core.system import System
        >>> from attsync_verify.sim.simulate import simulate
        >>> s2 = System.build(network_from("path:2"), inertia=1.0, k_v=1.0, k_P=1.0, P=1.0, K_D="theorem1", delay=0.5)
        >>> fs = functional_series(simulate(s2, np.stack([np.eye(3)] * 2), np.zeros((2, 3)), dt=0.1, t_end=0.5,
        ...                                 sample_dt=0.1, backend="numpy"))
        >>> "W" in fs.as_lists() and fs.as_lists()["m"]
        5
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _gains_arrays(systems):
    k_v = np.array([s.gains.k_v for s in systems])
    k_P = np.array([s.gains.k_P for s in systems])
    H = np.stack([s.inertia for s in systems])
    P = np.stack([s.gains.P for s in systems])
    KD = np.stack([s.gains.K_D for s in systems])
    return k_v, k_P, H, P, KD


def _quad(x, A, y):
    return np.einsum("...i,...ij,...j->...", x, A, y)


def functional_series(traj: Trajectory, history: Any = None) -> FunctionalSeries:
    """Evaluate (13), (16), (17), (18), (20) and W along ``traj``.

    Parameters
    ----------
    traj : Trajectory, single or batched; its sampling interval must divide the delay
        (``sample_dt = dt`` for the integrator's accuracy in the time integrals).
    history : the history argument given to ``simulate`` (a str, a callable, or a list per
        run). Needed for callable histories (the trajectory stores only ``"callable"``);
        defaults to ``traj.history``.

    Returns
    -------
    FunctionalSeries

    Examples
    --------
    >>> from attsync_verify.core.network import network_from
    >>> from attsync_verify.core.system import System
    >>> from attsync_verify.sim.simulate import simulate
    >>> sys2 = System.build(network_from("path:2"), inertia=1.0, k_v=1.0, k_P=1.0, P=1.0, K_D="theorem1",
    ...                     delay=0.5)
    >>> traj = simulate(sys2, so3.exp([[0.0, 0.0, 0.3], [0.0, 0.0, 0.0]]), np.zeros((2, 3)), dt=0.05,
    ...                 t_end=1.0, sample_dt=0.05, backend="numpy")
    >>> fs = functional_series(traj)
    >>> bool(np.all(np.diff(fs.W) <= 1e-12)), round(float(fs.W[0]), 6) == round(1 - float(np.cos(0.3)), 6)
    (True, True)
    """
    t = np.asarray(traj.t, dtype=float)
    if t.size < 3:
        raise ShapeError(f"need at least 3 samples, got {t.size}")
    h = float(t[1] - t[0])
    if traj.link_delays is not None:
        raise ConfigError("the functional V, W takes one delay on every link; this trajectory has per-link delays, "
                          "which it does not support yet")
    delay = traj.delay
    m = int(round(delay / h))
    if m < 2 or abs(m * h - delay) > 1e-9 * delay:
        raise ConfigError(f"the sampling interval {h!r} must divide the delay {delay!r} (at least twice)")
    batch = traj.batch_shape
    B = int(np.prod(batch, dtype=np.int64))
    flat = lambda x: x.reshape((B,) + x.shape[len(batch):])  # noqa: E731  runs first, one batch axis
    R, w, Rd, wd, Jb = (flat(getattr(traj, k)) for k in ("R", "w", "R_delayed", "w_delayed", "delay_integral"))
    if history is None:
        history = traj.history
    hist = list(np.broadcast_to(np.asarray(_history_objects(history), dtype=object), batch).reshape(B))
    if any(isinstance(hh, str) and hh == "callable" for hh in hist):
        raise ConfigError("pass the history callable(s) used in simulate to functional_series(history=...)")
    systems = list(traj.systems.reshape(B))
    net = traj.network
    src, dst = net.src, net.dst
    deg = net.degrees.astype(float)
    k_v, k_P, H, P, KD = _gains_arrays(systems)
    kv_ = k_v[:, None]
    kP_ = k_P[:, None]

    # V (13)
    kinetic = 0.5 * _quad(w, H[:, None], w).sum(-1)
    Rrel = np.swapaxes(R[..., dst, :, :], -1, -2) @ R[..., src, :, :]      # R_j^T R_i per ordered pair
    potential = 0.5 * kP_ * so3.phi(Rrel).sum(-1)
    delay_term = 0.5 * kv_ * (Jb * deg).sum(-1)
    V = kinetic + potential + delay_term

    # dV/dt (16)
    wi = w[..., src, :]
    RiT = np.swapaxes(R[..., src, :, :], -1, -2)
    e = wi - np.einsum("bsnij,bsnj->bsni", RiT @ Rd[..., dst, :, :], wd[..., dst, :])
    dV_kv = -0.5 * kv_ * np.sum(e * e, axis=(-1, -2))
    G = KD + P
    dV_damping = -_quad(w, G[:, None], w).sum(-1)
    Rdrel = np.swapaxes(Rd[..., dst, :, :], -1, -2) @ R[..., src, :, :]
    X = np.einsum("...i,...i->...", wi, so3.skew_vee(Rrel) - so3.skew_vee(Rdrel))
    dR = R[..., dst, :, :] - Rd[..., dst, :, :]
    X17 = -0.5 * np.trace(np.swapaxes(dR, -1, -2) @ R[..., src, :, :] @ so3.hat(wi), axis1=-2, axis2=-1)
    dV_X = kP_ * X.sum(-1)
    dVdt = dV_kv + dV_damping + dV_X
    # (14): -k_P sum w_i^T skew_vee(R_j^T(t-T) R_i) + (k_P/2) sum (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i)
    wij = wi - np.einsum("bsnij,bsnj->bsni", RiT @ R[..., dst, :, :], w[..., dst, :])
    dV14 = dV_kv + dV_damping + kP_ * (-np.einsum("...i,...i->...", wi, so3.skew_vee(Rdrel)).sum(-1)
                                       + 0.5 * np.einsum("...i,...i->...", wij, so3.skew_vee(Rrel)).sum(-1))

    # histories on [-T, 0] at the sample spacing
    Hw = np.empty((B, m + 1) + w.shape[-2:])
    HRleft = np.empty((B,) + R.shape[-3:])
    for b in range(B):
        hR, hw = history_samples(hist[b], R[b, 0], w[b, 0], delay, h)
        Hw[b], HRleft[b] = hw, hR[-1]
    wleft = Hw[:, -1]

    # Q_j(t) = int_{t-T}^t (s - t + T) |w_j(s)|^2 ds on the extended grid [-T, t_end]
    g_hist = np.sum(Hw * Hw, -1)                          # (B, m+1, n)
    g_traj = np.sum(w * w, -1)                            # (B, S, n)
    s_hist = -delay + h * np.arange(m + 1)
    G0h = cumulative_integral(g_hist, h, m, axis=1)
    G1h = cumulative_integral(s_hist[None, :, None] * g_hist, h, m, axis=1)
    G0t = G0h[:, -1:] + cumulative_integral(g_traj, h, m, axis=1)
    G1t = G1h[:, -1:] + cumulative_integral(t[None, :, None] * g_traj, h, m, axis=1)
    G0 = np.concatenate([G0h[:, :-1], G0t], axis=1)       # grid s = -T .. t_end, index k + m <-> t_k
    G1 = np.concatenate([G1h[:, :-1], G1t], axis=1)
    S = t.size
    idx = np.arange(S)
    J_mine = G0[:, idx + m] - G0[:, idx]
    Q = (G1[:, idx + m] - G1[:, idx]) - (t - delay)[None, :, None] * J_mine
    W = V + 0.5 * kP_ * (Q * deg).sum(-1)
    dWdt = dVdt + 0.5 * kP_ * ((delay * g_traj - Jb) * deg).sum(-1)

    # the balance (20): integrands, with the left limit at t = T for the delayed values
    left = {}
    if S > m:
        wd_l = wleft[:, dst]                                   # w_j(0-) per ordered pair, (B, 2E, 3)
        Rd_l = HRleft[:, dst]                                  # R_j(0-)
        e_l = wi[:, m] - np.einsum("bnij,bnj->bni", RiT[:, m] @ Rd_l, wd_l)
        Rdrel_l = np.swapaxes(Rd_l, -1, -2) @ R[:, m][:, src]
        X_l = np.einsum("bni,bni->bn", wi[:, m], so3.skew_vee(Rrel[:, m]) - so3.skew_vee(Rdrel_l))
        left = {m: {"kv": 0.5 * kv_[:, 0] * np.sum(e_l * e_l, axis=(-1, -2)), "X": X_l}}
    f_kv = -dV_kv
    D = KD - (delay * k_P)[:, None, None, None] * deg[None, :, None, None] * np.eye(3)
    f_P = _quad(w, P[:, None], w).sum(-1)
    f_D = _quad(w, D[:, None], w).sum(-1)
    int_kv = cumulative_integral(f_kv, h, m, axis=1, left_at={k: v["kv"] for k, v in left.items()})
    int_P = cumulative_integral(f_P, h, m, axis=1)
    int_D = cumulative_integral(f_D, h, m, axis=1)
    balance = V + int_kv + int_P + int_D - V[:, :1]
    W_balance = W + int_kv + int_P + int_D - W[:, :1]
    int_X = cumulative_integral(X, h, m, axis=1, left_at={k: v["X"] for k, v in left.items()})
    int_w2 = cumulative_integral(g_traj, h, m, axis=1)
    eq18_margin = int_X - 0.5 * delay * (int_w2[..., src] + int_w2[..., dst])
    eq18_remainder = 0.5 * (Q[:, :1, dst] - Q[..., dst])
    scale = V[:, 0] + np.max(np.where(np.isfinite(kinetic), kinetic, -np.inf), axis=1, initial=0.0) + 1.0

    out = dict(t=t, kinetic=kinetic, potential=potential, delay_term=delay_term, V=V, dV_kv=dV_kv,
               dV_damping=dV_damping, dV_X=dV_X, dVdt=dVdt, dV14=dV14, X=X, X17=X17, J=Jb, Q=Q, W=W, dWdt=dWdt,
               int_kv=int_kv, int_P=int_P, int_D=int_D, balance=balance, W_balance=W_balance, int_X=int_X,
               eq18_margin=eq18_margin, eq18_remainder=eq18_remainder, scale=scale, k_v=k_v, k_P=k_P)
    out = {k: (v if k == "t" else v.reshape(batch + v.shape[1:])) for k, v in out.items()}
    return FunctionalSeries(delay=delay, m=m, **out)


def _history_objects(history):
    """A history argument as an object array (a str or callable is one item; sequences nest)."""
    if isinstance(history, str) or callable(history):
        one = np.empty((), dtype=object)
        one[()] = history
        return one
    if isinstance(history, np.ndarray) and history.dtype != object:
        return history.astype(object)
    items = list(history)
    arr = np.empty(len(items), dtype=object)
    for i, h in enumerate(items):
        arr[i] = h
    return arr


def functional_record(scenario: Scenario, t_samples: ArrayLike | None = None) -> dict[str, Any]:
    """The ``simulate --functional`` JSON fields for a scenario (see :mod:`attsync_verify.sim.presets`).

    Simulates the scenario once more with dense samples (``sample_dt = dt``, needed for the
    time integrals in W) and returns, at the times ``t_samples`` (default: every sample of
    ``scenario.sample_dt``): ``V``, ``V_terms`` (kinetic, potential, delay), ``dVdt``,
    ``dV_terms`` (kv_square, damping, k_P_X), ``W``, ``dWdt`` and a ``functional_summary``.

    Parameters
    ----------
    scenario : Scenario
        a resolved scenario (:mod:`attsync_verify.sim.presets`).
    t_samples : array_like, optional
        times on the scenario's grid.

    Returns
    -------
    dict

    Examples
    --------
    >>> from dataclasses import replace as _replace
    >>> from attsync_verify.sim.presets import preset
    >>> sc = _replace(preset("paper-sim2"), dt=0.05, t_end=0.5, sample_dt=0.25)
    >>> rec = functional_record(sc)
    >>> round(rec["functional_summary"]["V0"], 2), len(rec["V"])
    (93.26, 3)
    """
    from ..sim.simulate import simulate

    traj = simulate(scenario.system, scenario.R0, scenario.w0, history=scenario.history, dt=scenario.dt,
                    t_end=scenario.t_end, sample_dt=scenario.dt)
    fs = functional_series(traj, scenario.history)
    if t_samples is None:
        every = max(1, int(round(scenario.sample_dt / scenario.dt)))
        idx = np.arange(0, fs.t.size, every)
    else:
        idx = np.rint(np.asarray(t_samples, dtype=float) / scenario.dt).astype(int)
        if idx.min() < 0 or idx.max() >= fs.t.size:
            raise ShapeError("t_samples must lie on the scenario's time grid")
    pos = fs.dVdt[1:] > 1e-9 * fs.scale  # NaN (after a divergence) counts as not positive
    return {
        "V": fs.V[idx],
        "V_terms": {"kinetic": fs.kinetic[idx], "potential": fs.potential[idx], "delay": fs.delay_term[idx]},
        "dVdt": fs.dVdt[idx],
        "dV_terms": {"kv_square": fs.dV_kv[idx], "damping": fs.dV_damping[idx], "k_P_X": fs.dV_X[idx]},
        "W": fs.W[idx],
        "dWdt": fs.dWdt[idx],
        "functional_summary": {
            "V0": float(fs.V[0]), "max_V_minus_V0": float(np.nanmax(fs.V - fs.V[0])),
            "max_dVdt_t_gt_0": float(np.nanmax(fs.dVdt[1:])), "fraction_dVdt_positive": float(np.mean(pos)),
            "max_dWdt_t_gt_0": float(np.nanmax(fs.dWdt[1:])), "max_balance20": float(np.nanmax(fs.balance)),
            "dense_dt": scenario.dt,
            "note": "V of (13), dV/dt of (16), W = V + (k_P/2) sum_i sum_(j in N_i) int_(t-T)^t (s-t+T)|w_j|^2 ds; "
                    "computed from a dense rerun (sample_dt = dt)",
        },
    }


def functional_bytes(*, n: int, edges: int, samples: int) -> float:
    """Estimated peak bytes of :func:`functional_series` of a single run with ``samples`` samples
    (on top of the trajectory): about 100 floats per ordered pair and 30 per body per sample
    (relative rotations, delayed products, the per-pair series and their integrals).

    Parameters
    ----------
    n, edges, samples : int

    Returns
    -------
    float

    Examples
    --------
    >>> functional_bytes(n=6, edges=5, samples=8001) < 1e8
    True
    """
    return float(samples) * 8 * (2 * edges * 100 + n * 30)

