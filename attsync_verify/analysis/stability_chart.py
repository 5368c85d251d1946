"""The stability chart over (delay, gain scale): spectral abscissae, c_min per delay for both
scalings, Theorem 1's value, and nonlinear-simulation markers at chart points.

Built on :mod:`attsync_verify.analysis.stability` (the roots); shared by the ledger's stability
evidence, the report and ``attsync-verify stability``. ``K_D,i = c |N_i| I`` ("degree" scaling,
Theorem 1's shape) or ``K_D,i = c I`` ("uniform").
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..core import so3
from ..core.metrics import sync_error
from ..core.system import System
from ..sim.simulate import simulate
from . import stability as st

__all__ = ["DEFAULT_DELAYS", "QUICK_DELAYS", "chart_c_values", "uniform_grid", "Evaluator", "nonlinear_markers",
           "pick_markers", "stability_chart", "decisive", "stability_summary", "common_step"]

DEFAULT_DELAYS = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)
QUICK_DELAYS = (0.5, 1.0, 2.0)
CHART_NETWORKS = ("paper-tree", "ring:5", "ring:6")


def chart_c_values(k_P: float, count: int = 16, max_delay: float = max(DEFAULT_DELAYS)) -> list[float]:
    """The chart's gain scales: 0 and ``count - 1`` log-spaced values from 0.1 to ``2 T_max k_P``."""
    return [0.0] + np.geomspace(0.1, 2.0 * max_delay * k_P, count - 1).tolist()


def uniform_grid(c_values: Sequence[float]) -> list[float]:
    """Every other chart value and the last: the scan for ``K_D,i = c I`` (it has no heatmap of its own)."""
    c_values = list(c_values)
    return c_values[::2] if len(c_values) % 2 else c_values[::2] + c_values[-1:]


class Evaluator:
    """Spectral abscissae of one system family ``(delay, c, scaling)``, memoised."""

    def __init__(self, system: System) -> None:
        self.system = system
        self._alpha: dict = {}
        self._cmin: dict = {}

    def at(self, delay: float, c: float, scaling: str = "degree") -> float:
        key = (float(delay), float(c), scaling)
        if key not in self._alpha:
            s = st.system_with_scale(st.variant(self.system, delay=delay), c, scaling)
            self._alpha[key] = st.rightmost_roots(s, count=1).abscissa
        return self._alpha[key]

    def c_min(self, delay: float, scaling: str, c_values: Sequence[float]) -> dict:
        key = (float(delay), scaling, tuple(c_values))
        if key not in self._cmin:
            al = [self.at(delay, c, scaling) for c in c_values]
            self._cmin[key] = st.c_min(st.variant(self.system, delay=delay), scaling, known=(list(c_values), al),
                                       evaluate=lambda c: self.at(delay, c, scaling))
        return self._cmin[key]


def common_step(system: System) -> float:
    """The largest step dividing every link's delay (the delay itself for one delay): per-link delays
    are read as fractions (denominators up to 10^6) and their greatest common divisor taken.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:3"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0,
    ...                  delay=[[0, 0.5, 0], [0.5, 0, 0.75], [0, 0.75, 0]])
    >>> common_step(s)
    0.25
    """
    if system.link_delays is None:
        return float(system.delay)
    from fractions import Fraction
    from math import gcd

    fr = [Fraction(float(t)).limit_denominator(10 ** 6) for t in set(system.link_delays.tolist())]
    den = 1
    for f in fr:
        den = den * f.denominator // gcd(den, f.denominator)
    num = 0
    for f in fr:
        num = gcd(num, f.numerator * (den // f.denominator))
    return num / den


def decisive(alpha: float, t_span: float) -> bool:
    """Whether the linear prediction ``exp(alpha * t_span)`` differs from 1 by more than ``e^1.5``."""
    return abs(alpha) * t_span >= 1.5


def nonlinear_markers(system: System, delay: float, c_values: Sequence[float], alphas: Sequence[float], *,
                      scaling: str = "degree",
                      amplitude: float = 1e-3, seed: int = 0, t_max: float = 120.0) -> list[dict]:
    """Nonlinear simulation verdicts at chart points sharing one delay (ONE batched simulate call).

    Every run starts at the same attitudes ``exp(S(x_i))``, ``|x_i| ~ amplitude`` (seeded), at rest,
    with rest history. The verdict compares the largest sync error in the first and the last
    window (``W = max(2T, 5)`` s each): ``decays`` / ``grows``, or ``diverged``; it is
    ``decisive`` when the linear prediction ``exp(alpha * span)`` differs from 1 by more than
    ``e^{1.5}`` over the run. ``agrees`` compares the verdict with the sign of the abscissa.
    """
    if len(c_values) == 0:
        return []
    base = st.variant(system, delay=delay)
    systems = [st.system_with_scale(base, float(c), scaling) for c in c_values]
    rng = np.random.default_rng(seed)
    x0 = rng.standard_normal((system.n, 3))
    x0 *= amplitude / np.abs(x0).max()
    step = common_step(base)
    dt = step / int(np.ceil(step / 0.05))
    W = max(2.0 * delay, 5.0)
    slow = min(abs(a) for a in alphas)
    t_end = float(np.clip(2.0 * W + delay + 3.0 / max(slow, 1e-9), 30.0, t_max))
    t_end = dt * int(np.ceil(t_end / dt))
    traj = simulate(systems, np.broadcast_to(so3.exp(x0), (len(systems), system.n, 3, 3)), np.zeros((system.n, 3)),
                    history="rest", dt=dt, t_end=t_end, sample_dt=dt)
    se = sync_error(traj.R, base.network)  # (B, S)
    t = traj.t
    first = (t >= delay) & (t <= delay + W)
    last = t >= t_end - W
    out = []
    for b, (c, a) in enumerate(zip(c_values, alphas, strict=False)):
        e0 = float(np.nanmax(se[b, first]))
        if traj.status[b] == "diverged":
            verdict, ratio = "diverged", float("inf")
        else:
            ratio = float(np.nanmax(se[b, last]) / e0)
            verdict = "decays" if ratio < 1 else "grows"
        span = t_end - W - delay
        is_decisive = decisive(a, span)
        predicted = "decays" if a < 0 else "grows"
        agrees = (verdict == predicted) or (verdict == "diverged" and predicted == "grows")
        out.append({"delay": delay, "c": float(c), "abscissa": float(a), "verdict": verdict,
                    "sync_error_ratio": ratio, "predicted_ratio": float(np.exp(a * span)), "t_end": t_end,
                    "dt": dt, "decisive": bool(is_decisive), "agrees": bool(agrees)})
    return out


def pick_markers(cs: Sequence[float], alphas: Sequence[float] | NDArray[np.float64], c_min: float, theorem1_c: float,
                 span: float) -> list[int]:
    """Up to 4 chart points per delay: c = 0, the decisive points nearest below and above c_min,
    and the one nearest Theorem 1's value."""
    idx = []
    dec = [k for k in range(len(cs)) if decisive(alphas[k], span) and cs[k] <= 1.5 * theorem1_c]
    below = [k for k in dec if cs[k] < c_min]
    above = [k for k in dec if cs[k] > c_min]
    for k in ([0] if 0 in dec else []) + below[-1:] + above[:1]:
        if k not in idx:
            idx.append(k)
    if dec:
        k = min(dec, key=lambda k: abs(cs[k] - theorem1_c))
        if k not in idx:
            idx.append(k)
    return sorted(idx)[:4]


def stability_chart(system: System, delays: Sequence[float], *, c_values: Sequence[float] | None = None,
                    markers: bool = False, seed: int = 0, uniform: bool = True, evaluator: Evaluator | None = None,
                    progress: Callable[[float], None] | None = None) -> dict:
    """The stability chart over delay and gain scale ``c`` (``K_D,i = c |N_i| I``) with, per delay,
    ``c_min`` for both scalings, the crossing frequency, Theorem 1's value and the ratio.

    Returns a plain-JSON dict: ``delays``, ``c_values``, ``abscissa`` (``len(c) x len(delays)``,
    the spectral abscissa), ``rows`` (one per delay), ``markers`` (nonlinear verdicts, when
    ``markers``; one batched simulation per delay).
    """
    ev = Evaluator(system) if evaluator is None else evaluator
    delays = [float(d) for d in delays]
    k_P = system.gains.k_P
    cs = chart_c_values(k_P, max_delay=max(max(delays), max(DEFAULT_DELAYS))) if c_values is None \
        else [float(c) for c in c_values]
    dmax = float(system.network.degrees.max())
    Z = np.empty((len(cs), len(delays)))
    rows, marks = [], []
    for j, T in enumerate(delays):
        Z[:, j] = [ev.at(T, c, "degree") for c in cs]
        deg = ev.c_min(T, "degree", cs)
        uni = ev.c_min(T, "uniform", uniform_grid(cs)) if uniform else None
        sysT = st.variant(system, delay=T)
        thm1 = st.rightmost_roots(st.system_with_scale(sysT, T * k_P, "degree"), count=3)
        row = {
            "delay": T, "theorem1_c": T * k_P, "theorem1_c_uniform": T * k_P * dmax,
            "c_min_degree_scaled": deg["c_min"], "crossing_frequency": deg["crossing_frequency"],
            "c_min_uniform": None if uni is None else uni["c_min"],
            "crossing_frequency_uniform": None if uni is None else uni["crossing_frequency"],
            "ratio_degree_scaled": (T * k_P / deg["c_min"]) if deg["c_min"] > 0 else float("inf"),
            "ratio_uniform": None if uni is None else
            ((T * k_P * dmax / uni["c_min"]) if uni["c_min"] > 0 else float("inf")),
            "stable_set_is_interval": bool(deg["interval"] and (uni is None or uni["interval"])),
            "abscissa_theorem1": thm1.abscissa, "abscissa_kd0": ev.at(T, 0.0, "degree"),
            "zero_roots_theorem1": thm1.zero_roots["count"],
            "zero_roots_simple": thm1.zero_roots["algebraically_simple"],
            "c_min_confirmed": bool(deg.get("confirmed", True) and (uni is None or uni.get("confirmed", True))),
        }
        rows.append(row)
        if markers:
            pick = pick_markers(cs, Z[:, j], deg["c_min"], T * k_P, 100.0)
            if pick:
                marks += nonlinear_markers(system, T, [cs[k] for k in pick], [Z[k, j] for k in pick], seed=seed)
        if progress is not None:
            progress((j + 1) / len(delays))
    return {"network": system.network.name, "n": system.n, "edges": system.network.edge_labels(),
            "k_P": k_P, "k_v": system.gains.k_v, "delays": delays, "c_values": cs, "abscissa": Z.tolist(),
            "rows": rows, "markers": marks,
            "collocation_order": "ceil(6 + 2 T), clipped to [8, 48]; c_min confirmed at +8"}


def stability_summary(system: System, delays: Sequence[float], *,
                      progress: Callable[[float], None] | None = None) -> dict:
    """Everything ``attsync-verify stability`` reports about one system (plain JSON data): the
    rightmost roots at its delay (collocation order N, re-checked at N + 8), ``c_min`` for both
    scalings at its delay, Theorem 1's value, and the chart over ``delays`` with nonlinear markers.

    The one composition behind ``stability --json`` and the scenario report, so their numbers agree.

    Returns
    -------
    dict
        :meth:`~attsync_verify.analysis.stability.RootSet.as_dict` fields, ``convergence``,
        ``c_min_degree_scaled``, ``crossing_frequency``, ``c_min_uniform``,
        ``crossing_frequency_uniform``, ``theorem1_c``, ``locally_stable``, ``chart`` (rows),
        ``chart_grid`` and ``markers``.
    """
    rs = st.rightmost_roots(system, count=6)
    fine = st.rightmost_roots(system, order=rs.order + 8, count=6)
    ev = Evaluator(system)
    T = system.delay
    cs = chart_c_values(system.gains.k_P, max_delay=max(max(delays), max(DEFAULT_DELAYS), T))
    deg = ev.c_min(T, "degree", cs)
    uni = ev.c_min(T, "uniform", uniform_grid(cs))
    chart = stability_chart(system, delays, markers=True, evaluator=ev, progress=progress)
    k = min(len(rs.roots), len(fine.roots))
    return {
        **rs.as_dict(),
        "convergence": {"order": rs.order, "order_check": fine.order,
                        "max_root_change": max((abs(a - b) for a, b in zip(rs.roots[:k], fine.roots[:k], strict=True)),
                                               default=None)},
        "c_min_degree_scaled": deg["c_min"], "crossing_frequency": deg["crossing_frequency"],
        "c_min_uniform": uni["c_min"], "crossing_frequency_uniform": uni["crossing_frequency"],
        "theorem1_c": T * system.gains.k_P,
        "locally_stable": rs.abscissa < 0,
        "chart": chart["rows"],
        "chart_grid": {"delays": chart["delays"], "c_values": chart["c_values"], "abscissa": chart["abscissa"]},
        "markers": chart["markers"],
    }
