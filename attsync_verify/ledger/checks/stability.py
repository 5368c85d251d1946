"""How conservative is Theorem 1? Local stability of synchronization over a (delay, gain) chart.

The chart, the nonlinear-simulation markers and the cached paper-parameter charts live here
(shared by the claims, the report section and ``attsync-verify stability``); the root finding
is :mod:`attsync_verify.analysis.stability`.

Claims
------
``stability.theorem1_sufficient_local``: Theorem 1's rule ``K_D,i >= T k_P |N_i| I`` makes
synchronization locally stable (every non-zero characteristic root in the open left half
plane) at every chart delay, on the paper's tree and on ``ring:5``, ``ring:6`` (on rings this
is the local content of Theorem 2, whose extra assumption holds near synchronization).
``stability.kd0_destabilizes``: ``K_D = 0`` destabilizes the paper's network at ``T = 1``.
``stability.conservatism`` (a finding): ``T k_P / c_min`` per delay.
"""

from __future__ import annotations

import functools

import numpy as np

from ...core import so3
from ...analysis import stability as st
from ..claims import Budget, Claim
from ...errors import ConfigError
from ...core.metrics import sync_error
from ...core.network import network_from
from ...sim.simulate import simulate
from ...core.system import PAPER_INERTIA, System

__all__ = ["CLAIMS", "REPLAYERS", "DEFAULT_DELAYS", "CHART_NETWORKS", "chart_c_values", "uniform_grid", "Evaluator", "stability_chart",
           "nonlinear_markers", "paper_system", "paper_chart", "linear_case", "replay_linear_case"]

DEFAULT_DELAYS = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)
QUICK_DELAYS = (0.5, 1.0, 2.0)
CHART_NETWORKS = ("paper-tree", "ring:5", "ring:6")


def chart_c_values(k_P: float, count: int = 16, max_delay: float = max(DEFAULT_DELAYS)) -> list[float]:
    """The chart's gain scales: 0 and ``count - 1`` log-spaced values from 0.1 to ``2 T_max k_P``."""
    return [0.0] + np.geomspace(0.1, 2.0 * max_delay * k_P, count - 1).tolist()


def uniform_grid(c_values) -> list[float]:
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

    def c_min(self, delay: float, scaling: str, c_values) -> dict:
        key = (float(delay), scaling, tuple(c_values))
        if key not in self._cmin:
            al = [self.at(delay, c, scaling) for c in c_values]
            self._cmin[key] = st.c_min(st.variant(self.system, delay=delay), scaling, known=(list(c_values), al),
                                       evaluate=lambda c: self.at(delay, c, scaling))
        return self._cmin[key]


def _decisive(alpha: float, t_span: float) -> bool:
    return abs(alpha) * t_span >= 1.5


def nonlinear_markers(system: System, delay: float, c_values, alphas, *, scaling: str = "degree",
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
    base = system.with_gains(delay=delay)
    systems = [st.system_with_scale(base, float(c), scaling) for c in c_values]
    rng = np.random.default_rng(seed)
    x0 = rng.standard_normal((system.n, 3))
    x0 *= amplitude / np.abs(x0).max()
    dt = delay / int(np.ceil(delay / 0.05))
    W = max(2.0 * delay, 5.0)
    slow = min(abs(a) for a in alphas)
    t_end = float(np.clip(2.0 * W + delay + 3.0 / max(slow, 1e-9), 30.0, t_max))
    t_end = dt * int(np.ceil(t_end / dt))
    traj = simulate(systems, np.broadcast_to(so3.exp(x0), (len(systems), system.n, 3, 3)), np.zeros((system.n, 3)),
                    history="rest", dt=dt, t_end=t_end,
                    sample_dt=dt)
    se = sync_error(traj.R, base.network)  # (B, S)
    t = traj.t
    first = (t >= delay) & (t <= delay + W)
    last = t >= t_end - W
    out = []
    for b, (c, a) in enumerate(zip(c_values, alphas)):
        e0 = float(np.nanmax(se[b, first]))
        if traj.status[b] == "diverged":
            verdict, ratio = "diverged", float("inf")
        else:
            ratio = float(np.nanmax(se[b, last]) / e0)
            verdict = "decays" if ratio < 1 else "grows"
        span = t_end - W - delay
        decisive = _decisive(a, span)
        predicted = "decays" if a < 0 else "grows"
        agrees = (verdict == predicted) or (verdict == "diverged" and predicted == "grows")
        out.append({"delay": delay, "c": float(c), "abscissa": float(a), "verdict": verdict,
                    "sync_error_ratio": ratio, "predicted_ratio": float(np.exp(a * span)), "t_end": t_end,
                    "dt": dt, "decisive": bool(decisive), "agrees": bool(agrees)})
    return out


def _pick_markers(cs, alphas, c_min: float, theorem1_c: float, span: float) -> list[int]:
    """Up to 4 chart points per delay: c = 0, the decisive points nearest below and above c_min,
    and the one nearest Theorem 1's value."""
    idx = []
    dec = [k for k in range(len(cs)) if _decisive(alphas[k], span) and cs[k] <= 1.5 * theorem1_c]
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


def stability_chart(system: System, delays, *, c_values=None, markers: bool = False, seed: int = 0,
                    uniform: bool = True, evaluator: Evaluator | None = None, progress=None) -> dict:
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
        sysT = system.with_gains(delay=T)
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
            pick = _pick_markers(cs, Z[:, j], deg["c_min"], T * k_P, 100.0)
            if pick:
                marks += nonlinear_markers(system, T, [cs[k] for k in pick], [Z[k, j] for k in pick], seed=seed)
        if progress is not None:
            progress((j + 1) / len(delays))
    return {"network": system.network.name, "n": system.n, "edges": system.network.edge_labels(),
            "k_P": k_P, "k_v": system.gains.k_v, "delays": delays, "c_values": cs, "abscissa": Z.tolist(),
            "rows": rows, "markers": marks, "collocation_order": "ceil(6 + 2 T), clipped to [8, 48]; c_min confirmed at +8"}


def paper_system(topology: str = "paper-tree", delay: float = 1.0, K_D=0.0) -> System:
    """The paper's bodies and gains (H, k_v = 5, k_P = 20, P = 5 I) on a named topology."""
    return System.build(network_from(topology), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D=K_D,
                        delay=delay)


@functools.lru_cache(maxsize=8)
def paper_evaluator(topology: str) -> Evaluator:
    """One memoising :class:`Evaluator` per topology for the paper's parameters (process cache)."""
    return Evaluator(paper_system(topology))


@functools.lru_cache(maxsize=16)
def paper_chart(topology: str, delays: tuple, uniform: bool = True, c_count: int = 16) -> dict:
    """:func:`stability_chart` (no markers) for the paper's parameters, cached per process.
    ``c_count`` chart gain scales (the quick report level uses fewer)."""
    ev = paper_evaluator(topology)
    cs = chart_c_values(ev.system.gains.k_P, count=c_count)
    return stability_chart(ev.system, delays, c_values=cs, uniform=uniform, evaluator=ev)


@functools.lru_cache(maxsize=16)
def paper_markers(topology: str, delays: tuple, seed: int = 0) -> tuple:
    """Nonlinear verdicts at chart points of :func:`paper_chart` (one batched run per delay), cached."""
    ch = paper_chart(topology, delays, False)
    cs, Z = ch["c_values"], np.asarray(ch["abscissa"])
    out = []
    for j, row in enumerate(ch["rows"]):
        pick = _pick_markers(cs, Z[:, j], row["c_min_degree_scaled"], row["theorem1_c"], 100.0)
        if pick:
            out += nonlinear_markers(paper_evaluator(topology).system, row["delay"], [cs[k] for k in pick],
                                     [Z[k, j] for k in pick], seed=seed)
    return tuple(out)


# ---------------------------------------------------------------- counterexample cases

def linear_case(system: System, *, claim: str) -> dict:
    """A replayable local-stability case: everything :func:`replay_linear_case` needs."""
    return {"kind": "stability.linear", "claim": claim, "edges": system.network.edge_labels(), "n": system.n,
            "inertia": system.inertia.tolist(), "k_v": system.gains.k_v, "k_P": system.gains.k_P,
            "P": system.gains.P.tolist(), "K_D": system.gains.K_D.tolist(), "delay": system.delay}


def _case_system(case: dict) -> System:
    try:
        net = network_from(case["edges"], n=int(case["n"]))
        return System.build(net, inertia=case["inertia"], k_v=case["k_v"], k_P=case["k_P"], P=case["P"],
                            K_D=case["K_D"], delay=case["delay"])
    except KeyError as exc:
        raise ConfigError(f"stability case is missing the field {exc.args[0]!r}") from None


def _abscissa_with_error(system: System) -> tuple[float, float, st.RootSet]:
    """Spectral abscissa at the default order, and its error estimate: the change at order N + 8
    plus the last Newton step and the relative smallest singular value of Delta."""
    a = st.rightmost_roots(system, count=2)
    b = st.rightmost_roots(system, order=a.order + 8, count=2)
    err = abs(a.abscissa - b.abscissa) + max(a.sigma_min + (0.0,)) + 1e-13
    return a.abscissa, err, a


def replay_linear_case(case: dict) -> dict:
    """Recompute the rightmost roots of a saved case at orders N and N + 8 (and N + 16)."""
    system = _case_system(case)
    a, err, rs = _abscissa_with_error(system)
    c = st.rightmost_roots(system, order=rs.order + 16, count=2)
    return {"spectral_abscissa": a, "error_estimate": err, "abscissa_order_plus_16": c.abscissa,
            "rightmost_root": [rs.roots[0].real, rs.roots[0].imag], "zero_roots": rs.zero_roots["count"],
            "locally_stable": a < 0}


REPLAYERS = {"stability.linear": replay_linear_case}


# ---------------------------------------------------------------- the claims

def _delays(budget: Budget) -> tuple:
    return QUICK_DELAYS if budget.level == "quick" else DEFAULT_DELAYS


def _rule_points(topo: str, delays, quick: bool):
    """Per delay: (delay, [(c, abscissa), ...] at and above Theorem 1's c = T k_P, zero-root record).

    Default: c = T k_P and every chart point above it. Quick: c = T k_P, 1.5 T k_P and 2 T k_P.
    """
    ev = paper_evaluator(topo)
    k_P = ev.system.gains.k_P
    out = []
    if quick:
        for T in delays:
            rs = st.rightmost_roots(st.system_with_scale(st.variant(ev.system, delay=T), T * k_P, "degree"), count=1)
            out.append((T, [(T * k_P, rs.abscissa)] + [(f * T * k_P, ev.at(T, f * T * k_P)) for f in (1.5, 2.0)],
                        rs.zero_roots))
        return out
    ch = paper_chart(topo, tuple(delays), False)
    Z = np.asarray(ch["abscissa"])
    for j, row in enumerate(ch["rows"]):
        pts = [(row["theorem1_c"], row["abscissa_theorem1"])]
        pts += [(float(c), float(Z[i, j])) for i, c in enumerate(ch["c_values"]) if c >= row["theorem1_c"]]
        out.append((row["delay"], pts, {"count": row["zero_roots_theorem1"],
                                        "algebraically_simple": row["zero_roots_simple"]}))
    return out


def _check_theorem1(budget: Budget):
    claim = _CLAIMS["stability.theorem1_sufficient_local"]
    quick = budget.level == "quick"
    delays = _delays(budget)
    worst = -np.inf
    worst_point = None
    samples = 0
    problems = []
    per_net = {}
    for topo in CHART_NETWORKS:
        marks = paper_markers(topo, delays, budget.seed) if topo == "paper-tree" and not quick else ()
        net_worst = -np.inf
        for T, pts, zero in _rule_points(topo, delays, quick):
            for c, a in pts:
                samples += 1
                if a > worst:
                    worst, worst_point = a, (topo, T, c)
                net_worst = max(net_worst, a)
            if zero["count"] != 3 or not zero["algebraically_simple"]:
                problems.append(f"{topo} T={T}: {zero['count']} zero roots (expected 3, simple)")
        bad = [m for m in marks if m["decisive"] and not m["agrees"]]
        for m in bad:
            problems.append(f"{topo} T={m['delay']} c={m['c']:.4g}: linear abscissa {m['abscissa']:.3g} but the "
                            f"nonlinear run {m['verdict']} (sync error ratio {m['sync_error_ratio']:.3g})")
        per_net[topo] = {"worst_abscissa_at_or_above_rule": net_worst,
                         "markers_checked": sum(m["decisive"] for m in marks)}
    details = {"delays": list(delays), "networks": per_net, "worst_point": worst_point,
               "strategy": ("c = T k_P, 1.5 T k_P, 2 T k_P (quick)" if quick else
                            "every chart point with c >= T k_P (K_D,i = c |N_i| I) and c = T k_P itself"),
               "abscissa_meaning": "max real part of the non-zero characteristic roots (3 zero roots excluded)"}
    if problems:
        return claim.result("inconclusive", samples=samples, seed=budget.seed, worst_margin=-worst,
                            details={**details, "problems": problems},
                            message="the linear model fails a consistency check: " + "; ".join(problems[:3]))
    if worst >= 0:
        topo, T, c = worst_point
        sysc = st.system_with_scale(paper_system(topo, T), c, "degree")
        a, err, _ = _abscissa_with_error(sysc)
        if a > 10 * err:
            return claim.result("violated", samples=samples, seed=budget.seed, worst_margin=-a, tolerance=err,
                                counterexample=linear_case(sysc, claim=claim.id), details=details,
                                message=f"{topo}, T={T}: abscissa {a:.3g} > 0 at c = {c:.4g} >= T k_P")
        return claim.result("inconclusive", samples=samples, seed=budget.seed, worst_margin=-a, tolerance=err,
                            details=details, message="an abscissa at the rule is within its error of 0")
    return claim.result("holds-on-samples", samples=samples, seed=budget.seed, worst_margin=float(-worst),
                        details=details,
                        message=(f"{samples} chart points on {', '.join(CHART_NETWORKS)} at delays {list(delays)}: "
                                 f"largest abscissa {worst:.4g} (at {worst_point[0]}, T={worst_point[1]}); "
                                 + ("no nonlinear markers at the quick level" if quick else
                                    f"{per_net['paper-tree']['markers_checked']} nonlinear markers agree")))


def _check_kd0(budget: Budget):
    claim = _CLAIMS["stability.kd0_destabilizes"]
    system = paper_system("paper-tree", 1.0, K_D=0.0)
    a, err, rs = _abscissa_with_error(system)
    root = rs.roots[0]
    # nonlinear confirmation: start 1e-4 from synchronization, read the modal amplitude's growth
    x0 = np.random.default_rng(budget.seed).standard_normal((system.n, 3))
    x0 *= 1e-4 / np.abs(x0).max()
    dt, t_end = (0.05, 20.0) if budget.level == "quick" else (0.01, 30.0)
    traj = simulate(system, so3.exp(x0), np.zeros((system.n, 3)), dt=dt, t_end=t_end, sample_dt=dt)
    t, p = st.modal_amplitude(system, root, traj.t, so3.log(traj.R), traj.w)
    rate = st.growth_rate(t, p, (5.0, t_end))
    details = {"rightmost_root": [root.real, root.imag], "spectral_abscissa": a, "error_estimate": err,
               "zero_roots": rs.zero_roots, "nonlinear_modal_growth_rate": rate, "nonlinear_dt": dt,
               "case": linear_case(system, claim=claim.id)}
    agree = abs(rate - a) <= 1e-2 * abs(a)  # the nonlinear run must follow the predicted mode
    details["nonlinear_rate_agrees"] = bool(agree)
    if a > 10 * err and agree:
        return claim.result("holds-on-samples", samples=1, seed=budget.seed, worst_margin=a, tolerance=err,
                            details=details,
                            message=(f"K_D = 0, T = 1: rightmost root {root.real:.6f} +/- {root.imag:.6f}i "
                                     f"(error {err:.1e}); a run 1e-4 from synchronization grows at {rate:.6f}/s"))
    if a < -10 * err and agree:
        return claim.result("inconclusive", samples=1, seed=budget.seed, worst_margin=a, tolerance=err,
                            details=details, message=("K_D = 0 is locally stable at T = 1; the paper's Fig. 2 "
                                                      "instability (if any) is not local"))
    return claim.result("inconclusive", samples=1, seed=budget.seed, worst_margin=a, tolerance=err, details=details,
                        message=(f"abscissa {a:.6g} (error {err:.1e}) but the nonlinear run's modal growth rate is "
                                 f"{rate:.6g}: the linear model does not describe the simulator"))


def _check_conservatism(budget: Budget):
    claim = _CLAIMS["stability.conservatism"]
    delays = _delays(budget)
    table = []
    for topo in CHART_NETWORKS:
        if budget.level == "quick":  # T = 1 only, on a 5-point grid of multiples of T k_P
            ev = paper_evaluator(topo)
            T = 1.0
            t1 = T * ev.system.gains.k_P
            r = ev.c_min(T, "degree", [0.0, 0.25 * t1, 0.5 * t1, t1, 2.0 * t1])
            table.append({"network": topo, "delay": T, "theorem1_c": t1, "c_min": r["c_min"],
                          "ratio": t1 / r["c_min"] if r["c_min"] > 0 else float("inf"),
                          "crossing_frequency": r["crossing_frequency"], "confirmed": r.get("confirmed", True)})
            continue
        ch = paper_chart(topo, delays, False)
        for r in ch["rows"]:
            table.append({"network": topo, "delay": r["delay"], "theorem1_c": r["theorem1_c"],
                          "c_min": r["c_min_degree_scaled"], "ratio": r["ratio_degree_scaled"],
                          "crossing_frequency": r["crossing_frequency"], "confirmed": r["c_min_confirmed"]})
    ratios = [r["ratio"] for r in table]
    details = {"table": table, "scaling": "K_D,i = c |N_i| I", "tolerance_c": 1e-6}
    if not all(r["confirmed"] for r in table):
        return claim.result("inconclusive", samples=len(table), seed=budget.seed, details=details,
                            message="a c_min bracket was not confirmed at a finer collocation order")
    finite = [r for r in ratios if np.isfinite(r)]
    msg = ", ".join(f"{r['network']} T={r['delay']:g}: {r['ratio']:.3g}" for r in table)
    verdict = "holds-on-samples" if min(ratios) >= 1 else "violated"
    if verdict == "violated":
        bad = min(table, key=lambda r: r["ratio"])
        sysc = st.system_with_scale(paper_system(bad["network"], bad["delay"]), bad["theorem1_c"], "degree")
        return claim.result("violated", samples=len(table), seed=budget.seed, worst_margin=min(ratios) - 1,
                            counterexample=linear_case(sysc, claim=claim.id), details=details,
                            message="Theorem 1's value is below c_min: " + msg)
    return claim.result(verdict, samples=len(table), seed=budget.seed,
                        worst_margin=float(min(finite) - 1) if finite else None, tolerance=1e-6, details=details,
                        message="T k_P / c_min (inf: stable at K_D = 0): " + msg)


CLAIMS = (
    Claim("stability.theorem1_sufficient_local", "stability", "Thm 1",
          "Theorem 1's rule K_D,i >= T k_P |N_i| I makes synchronization locally stable (all non-zero "
          "characteristic roots of the linearization in Re s < 0), over the chart",
          "Chebyshev collocation of the DDE generator + bordered Newton; nonlinear runs at chart points",
          _check_theorem1),
    Claim("stability.kd0_destabilizes", "stability", "Fig. 2",
          "with K_D,i = 0 at T = 1 s the paper's network is locally unstable (a root with Re s > 0)",
          "rightmost roots at two collocation orders; modal growth rate of a nonlinear run 1e-4 from sync",
          _check_kd0),
    Claim("stability.conservatism", "stability", "Thm 1",
          "finding: Theorem 1's value T k_P against the smallest locally stabilizing c (K_D,i = c |N_i| I), "
          "ratio per delay (>= 1: the rule is conservative)",
          "bracketing bisection to 1e-6 on the spectral abscissa, confirmed at a finer order",
          _check_conservatism),
)
_CLAIMS = {c.id: c for c in CLAIMS}
