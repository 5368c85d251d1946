"""How conservative is Theorem 1? Local stability of synchronization over a (delay, gain) chart.

The chart machinery is :mod:`attsync_verify.analysis.stability_chart`, the roots
:mod:`attsync_verify.analysis.stability`; the charts and markers of the paper's parameters are
evidence (:mod:`attsync_verify.ledger.evidence.stability`) shared with the report's section.

Claims
------
``stability.theorem1_sufficient_local``: Theorem 1's rule ``K_D,i >= T k_P |N_i| I`` makes
synchronization locally stable (every non-zero characteristic root in the open left half
plane) at every chart delay, on the paper's tree and on ``ring:5``, ``ring:6`` (on rings this
is the local content of Theorem 2, whose extra assumption holds near synchronization).
``stability.kd0_destabilizes``: ``K_D = 0`` destabilizes the paper's network at ``T = 1``
(``proved``, ``certificate: exact``: a Krawczyk enclosure in ball arithmetic of a root with
``Re s > 0``, :mod:`attsync_verify.analysis.certified`).
``stability.conservatism`` (a finding): ``T k_P / c_min`` per delay.
"""

from __future__ import annotations

import numpy as np

from ...analysis import certified as ce
from ...analysis import stability as st
from ...analysis.stability_chart import Evaluator
from ...core import so3
from ...core.network import network_from
from ...core.system import System
from ...errors import ConfigError
from ...sim.simulate import simulate
from ..budget import Budget
from ..claims import Claim
from ..evidence.stability import CHART_NETWORKS, StabilityCharts, StabilityMarkers, chart_delays, paper_system

__all__ = ["CLAIMS", "REPLAYERS", "linear_case", "replay_linear_case"]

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

def _rule_points(topo: str, delays, quick: bool, charts: StabilityCharts):
    """Per delay: (delay, [(c, abscissa), ...] at and above Theorem 1's c = T k_P, zero-root record).

    Default: c = T k_P and every chart point above it. Quick: c = T k_P, 1.5 T k_P and 2 T k_P.
    """
    out = []
    if quick:
        ev = Evaluator(paper_system(topo))
        k_P = ev.system.gains.k_P
        for T in delays:
            rs = st.rightmost_roots(st.system_with_scale(st.variant(ev.system, delay=T), T * k_P, "degree"), count=1)
            out.append((T, [(T * k_P, rs.abscissa)] + [(f * T * k_P, ev.at(T, f * T * k_P)) for f in (1.5, 2.0)],
                        rs.zero_roots))
        return out
    ch = charts.charts[topo]
    Z = np.asarray(ch["abscissa"])
    for j, row in enumerate(ch["rows"]):
        pts = [(row["theorem1_c"], row["abscissa_theorem1"])]
        pts += [(float(c), float(Z[i, j])) for i, c in enumerate(ch["c_values"]) if c >= row["theorem1_c"]]
        out.append((row["delay"], pts, {"count": row["zero_roots_theorem1"],
                                        "algebraically_simple": row["zero_roots_simple"]}))
    return out


def _check_theorem1(budget: Budget, *, stability_charts: StabilityCharts, stability_markers: StabilityMarkers):
    claim = _CLAIMS["stability.theorem1_sufficient_local"]
    quick = budget.level == "quick"
    delays = chart_delays(budget)
    worst = -np.inf
    worst_point = None
    samples = 0
    problems = []
    per_net = {}
    for topo in CHART_NETWORKS:
        marks = stability_markers.markers[topo] if topo == "paper-tree" and not quick else ()
        net_worst = -np.inf
        for T, pts, zero in _rule_points(topo, delays, quick, stability_charts):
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
                                counterexample=linear_case(sysc, claim=claim.id), details=details, certificate="numerical",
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
    # ball arithmetic: a Krawczyk box around the refined root, for det Delta(s) of the exact model
    kr = ce.certify_root(ce.ball_blocks(system), root)
    certified = bool(kr["certified"] and kr["re_lower"] > 0)
    details["krawczyk"] = {**kr, "meaning": "K(X) inside X: det Delta has exactly one zero in X, with Re s >= re_lower"}
    if a > 10 * err and agree and certified:
        return claim.result("proved", samples=1, seed=budget.seed, worst_margin=kr["re_lower"], certificate="exact",
                            details=details,
                            message=(f"K_D = 0, T = 1: certified root (Krawczyk, ball arithmetic) in "
                                     f"[{kr['enclosure'][0]:.15g}, {kr['enclosure'][1]:.15g}] + "
                                     f"[{kr['enclosure'][2]:.12g}, {kr['enclosure'][3]:.12g}]i, real part > 0; "
                                     f"a run 1e-4 from synchronization grows at {rate:.6f}/s"))
    if a > 10 * err and agree:
        return claim.result("holds-on-samples", samples=1, seed=budget.seed, worst_margin=a, tolerance=err,
                            details=details,
                            message=(f"K_D = 0, T = 1: rightmost root {root.real:.6f} +/- {root.imag:.6f}i "
                                     f"(error {err:.1e}, not certified); a run 1e-4 from synchronization grows at "
                                     f"{rate:.6f}/s"))
    if a < -10 * err and agree:
        return claim.result("inconclusive", samples=1, seed=budget.seed, worst_margin=a, tolerance=err,
                            details=details, message=("K_D = 0 is locally stable at T = 1; the paper's Fig. 2 "
                                                      "instability (if any) is not local"))
    return claim.result("inconclusive", samples=1, seed=budget.seed, worst_margin=a, tolerance=err, details=details,
                        message=(f"abscissa {a:.6g} (error {err:.1e}) but the nonlinear run's modal growth rate is "
                                 f"{rate:.6g}: the linear model does not describe the simulator"))


def _check_conservatism(budget: Budget, *, stability_charts: StabilityCharts):
    claim = _CLAIMS["stability.conservatism"]
    table = []
    for topo in CHART_NETWORKS:
        if budget.level == "quick":  # T = 1 only, on a 5-point grid of multiples of T k_P
            ev = Evaluator(paper_system(topo))
            T = 1.0
            t1 = T * ev.system.gains.k_P
            r = ev.c_min(T, "degree", [0.0, 0.25 * t1, 0.5 * t1, t1, 2.0 * t1])
            table.append({"network": topo, "delay": T, "theorem1_c": t1, "c_min": r["c_min"],
                          "ratio": t1 / r["c_min"] if r["c_min"] > 0 else float("inf"),
                          "crossing_frequency": r["crossing_frequency"], "confirmed": r.get("confirmed", True)})
            continue
        ch = stability_charts.charts[topo]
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
                            counterexample=linear_case(sysc, claim=claim.id), details=details, certificate="numerical",
                            message="Theorem 1's value is below c_min: " + msg)
    return claim.result(verdict, samples=len(table), seed=budget.seed,
                        worst_margin=float(min(finite) - 1) if finite else None, tolerance=1e-6, details=details,
                        message="T k_P / c_min (inf: stable at K_D = 0): " + msg)


CLAIMS = (
    Claim("stability.theorem1_sufficient_local", "stability", "Thm 1",
          "Theorem 1's rule K_D,i >= T k_P |N_i| I makes synchronization locally stable (all non-zero "
          "characteristic roots of the linearization in Re s < 0), over the chart",
          "Chebyshev collocation of the DDE generator + bordered Newton; nonlinear runs at chart points",
          _check_theorem1, requires=("stability_charts", "stability_markers"), source="finding"),
    Claim("stability.kd0_destabilizes", "stability", "Fig. 2",
          "with K_D,i = 0 at T = 1 s the paper's network is locally unstable (a root with Re s > 0)",
          "rightmost roots at two collocation orders; Krawczyk enclosure of the root in ball arithmetic "
          "(python-flint); modal growth rate of a nonlinear run 1e-4 from sync",
          _check_kd0, source="finding"),
    Claim("stability.conservatism", "stability", "Thm 1",
          "finding: Theorem 1's value T k_P against the smallest locally stabilizing c (K_D,i = c |N_i| I), "
          "ratio per delay (>= 1: the rule is conservative)",
          "bracketing bisection to 1e-6 on the spectral abscissa, confirmed at a finer order",
          _check_conservatism, requires=("stability_charts",), source="finding"),
)
_CLAIMS = {c.id: c for c in CLAIMS}
