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

Every check takes the linear model as a variant (:class:`LinearModel`: the paper's linearization, or a
mutant with the delayed coupling or the damping of the wrong sign); the specs' mutants use it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any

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
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.stability import CHART_NETWORKS, PAPER_TREE, StabilityCharts, StabilityMarkers, chart_delays, paper_on
from ..notation import RULE

__all__ = ["CLAIMS", "SUFFICIENT_LOCAL", "KD0", "CONSERVATISM", "LINEAR_KIND", "LinearModel", "PAPER_MODEL",
           "linear_case", "replay_linear_case", "check_theorem1_sufficient_local", "check_kd0_destabilizes",
           "check_conservatism"]

LINEAR_KIND = "stability.linear"


# ---------------------------------------------------------------- the linear model and its mutants

@dataclass(frozen=True)
class LinearModel:
    """The linear model the roots come from: the paper's linearization about synchronization
    (``Delta(s) = s^2 M2 + s M1 + M0 - exp(-s T)(s B1 + B0)``,
    :func:`~attsync_verify.analysis.stability.characteristic_blocks`) or a deliberately wrong variant:
    ``delayed_sign = -1`` (``x_j(t - T)`` enters the coupling with the wrong sign) or ``damping_sign = -1``
    (``M1 -> -M1``)."""

    delayed_sign: float = 1.0
    damping_sign: float = 1.0

    @property
    def is_paper(self) -> bool:
        return self == PAPER_MODEL

    def blocks(self, system: System) -> list[st.QuasiPolynomial]:
        return [self._alter(b) for b in st.characteristic_blocks(system)]

    def linearization(self, system: System) -> st.QuasiPolynomial:
        """The unsplit characteristic matrix (for the modal amplitude of a nonlinear run)."""
        return self._alter(st.linearize(system))

    def roots(self, system: System, *, count: int, order: int | None = None) -> st.RootSet:
        return st.rightmost_roots(self.blocks(system), order=order, count=count)

    def _alter(self, b: st.QuasiPolynomial) -> st.QuasiPolynomial:
        if self.delayed_sign != 1.0:
            b = b.with_delayed_sign(self.delayed_sign)
        if self.damping_sign != 1.0:
            b = st.QuasiPolynomial(b.M2, self.damping_sign * b.M1, b.M0, b.B1, b.B0, b.delay, b.multiplicity, b.label,
                                   b.conjugate_pair)
        return b

    def as_json(self) -> dict:
        return asdict(self)


PAPER_MODEL = LinearModel()

_WRONG_DELAYED_SIGN = Mutant(
    "delayed coupling with the wrong sign", {"delayed_sign": -1.0}, expect=("inconclusive",),
    why="x_j(t-T) enters with the wrong sign: on a bipartite graph (trees, ring:6) a similarity (x_i -> -x_i on one "
        "side) leaves the roots, but ring:5 loses its 3 zero roots and the K_D = 0 mode no longer follows the "
        "nonlinear run")


# ---------------------------------------------------------------- counterexample cases

@dataclass(frozen=True)
class LinearCase:
    """The system of a replayable local-stability case (kind ``stability.linear``); a mutant's case also names
    its linear model (``linear_model``, the fields of :class:`LinearModel`)."""

    edges: list
    n: int
    inertia: Any
    k_v: float
    k_P: float
    P: Any
    K_D: Any
    delay: float
    link_delays: Any = None   # per-link delays: [[i, j, T_ij], ...] (1-based, every ordered pair); absent: one delay

    def system(self) -> System:
        delay: Any = self.delay
        if self.link_delays is not None:
            delay = np.zeros((int(self.n), int(self.n)))
            for i, j, T in self.link_delays:
                delay[int(i) - 1, int(j) - 1] = float(T)
        return System.build(network_from(self.edges, n=int(self.n)), inertia=self.inertia, k_v=self.k_v,
                            k_P=self.k_P, P=self.P, K_D=self.K_D, delay=delay)


def linear_case(system: System, *, claim: str, model: LinearModel = PAPER_MODEL) -> dict:
    """A replayable local-stability case: everything :func:`replay_linear_case` needs."""
    out = {"kind": LINEAR_KIND, "claim": claim, **asdict(LinearCase(
        edges=system.network.edge_labels(), n=system.n, inertia=system.inertia.tolist(), k_v=system.gains.k_v,
        k_P=system.gains.k_P, P=system.gains.P.tolist(), K_D=system.gains.K_D.tolist(), delay=system.delay))}
    if system.link_delays is None:
        del out["link_delays"]   # one delay: the case as before per-link delays existed
    else:
        out["link_delays"] = system.describe()["link_delays"]
    if not model.is_paper:
        out["linear_model"] = model.as_json()
    return out


def _case(case: dict) -> tuple[System, LinearModel]:
    try:
        fields_ = {f.name: case[f.name] for f in fields(LinearCase) if f.name != "link_delays"}
        fields_["link_delays"] = case.get("link_delays")
    except KeyError as exc:
        raise ConfigError(f"stability case is missing the field {exc.args[0]!r}") from None
    try:
        model = LinearModel(**case.get("linear_model", {}))
    except TypeError as exc:
        raise ConfigError(f"stability case: malformed linear_model ({exc})") from None
    return LinearCase(**fields_).system(), model


def _abscissa_with_error(system: System, model: LinearModel) -> tuple[float, float, st.RootSet]:
    """Spectral abscissa at the default order, and its error estimate: the change at order N + 8
    plus the last Newton step and the relative smallest singular value of Delta."""
    a = model.roots(system, count=2)
    b = model.roots(system, order=a.order + 8, count=2)
    err = abs(a.abscissa - b.abscissa) + max(a.sigma_min + (0.0,)) + 1e-13
    return a.abscissa, err, a


def replay_linear_case(case: dict) -> dict:
    """Recompute the rightmost roots of a saved case at orders N and N + 8 (and N + 16)."""
    system, model = _case(case)
    a, err, rs = _abscissa_with_error(system, model)
    c = model.roots(system, order=rs.order + 16, count=2)
    return {"spectral_abscissa": a, "error_estimate": err, "abscissa_order_plus_16": c.abscissa,
            "rightmost_root": [rs.roots[0].real, rs.roots[0].imag], "zero_roots": rs.zero_roots["count"],
            "locally_stable": a < 0}


_REPLAY = {LINEAR_KIND: replay_linear_case}


# ---------------------------------------------------------------- stability.theorem1_sufficient_local

@dataclass(frozen=True)
class RulePoints:
    """The abscissae at and above Theorem 1's value c = T k_P at one delay of one network, and the zero roots at
    c = T k_P (count, algebraically simple)."""

    delay: float
    points: tuple[tuple[float, float], ...]    # (c, abscissa)
    zero_roots: int
    zero_roots_simple: bool


def _computed_points(topo: str, delays: tuple[float, ...], model: LinearModel) -> list[RulePoints]:
    """c = T k_P, 1.5 T k_P and 2 T k_P, each computed."""
    base = paper_on(topo)
    out = []
    for T in delays:
        at_delay = st.variant(base, delay=T)
        c1 = T * base.gains.k_P
        rs = model.roots(st.system_with_scale(at_delay, c1, "degree"), count=1)
        pts = [(c1, rs.abscissa)] + [(f * c1, model.roots(st.system_with_scale(at_delay, f * c1, "degree"),
                                                           count=1).abscissa) for f in (1.5, 2.0)]
        z = rs.zero_roots
        out.append(RulePoints(T, tuple(pts), z["count"], bool(z["algebraically_simple"])))
    return out


def _chart_points(charts: StabilityCharts, topo: str) -> list[RulePoints]:
    """c = T k_P and every chart point above it (the chart's evidence)."""
    ch = charts.charts[topo]
    out = []
    for j, row in enumerate(ch.rows):
        pts = [(row.theorem1_c, row.abscissa_theorem1)]
        pts += [(float(c), float(ch.abscissa[i, j])) for i, c in enumerate(ch.c_values) if c >= row.theorem1_c]
        out.append(RulePoints(row.delay, tuple(pts), row.zero_roots_theorem1, row.zero_roots_simple))
    return out


@dataclass(frozen=True)
class RuleStrategy:
    """Which points the check of Theorem 1's rule reads at a budget level."""

    from_chart: bool   # the chart's points at c >= T k_P and the nonlinear markers of the paper's tree
    words: str


_COMPUTED = RuleStrategy(False, "c = T k_P, 1.5 T k_P, 2 T k_P (quick)")
_FROM_CHART = RuleStrategy(True, "every chart point with c >= T k_P (K_D,i = c |N_i| I) and c = T k_P itself")
#: Per budget level: three computed points per delay (quick), or the chart and its markers.
RULE_STRATEGY = {"quick": _COMPUTED, "default": _FROM_CHART, "thorough": _FROM_CHART}


def check_theorem1_sufficient_local(budget: Budget, *, stability_charts: StabilityCharts,
                                    stability_markers: StabilityMarkers, delayed_sign: float = 1.0,
                                    damping_sign: float = 1.0) -> ClaimResult:
    claim = SUFFICIENT_LOCAL
    model = LinearModel(delayed_sign, damping_sign)
    # the chart and its markers describe the paper's model: a variant's points are computed
    strategy = budget.pick(RULE_STRATEGY) if model.is_paper else _COMPUTED
    delays = chart_delays(budget)
    worst = -np.inf
    worst_point: tuple[str, float, float] | None = None
    samples = 0
    problems = []
    per_net = {}
    tree_markers = 0  # the markers checked: only the paper's tree's
    for topo in CHART_NETWORKS:
        # the nonlinear markers checked are the paper's tree's (the rings' are shown by the section)
        marks = stability_markers.markers[topo] if strategy.from_chart and topo == PAPER_TREE else ()
        rule = _chart_points(stability_charts, topo) if strategy.from_chart else _computed_points(topo, delays, model)
        net_worst = -np.inf
        for at in rule:
            for c, a in at.points:
                samples += 1
                if a > worst:
                    worst, worst_point = a, (topo, at.delay, c)
                net_worst = max(net_worst, a)
            if at.zero_roots != 3 or not at.zero_roots_simple:
                problems.append(f"{topo} T={at.delay}: {at.zero_roots} zero roots (expected 3, simple)")
        for m in marks:
            if m.decisive and not m.agrees:
                problems.append(f"{topo} T={m.delay} c={m.c:.4g}: linear abscissa {m.abscissa:.3g} but the "
                                f"nonlinear run {m.verdict} (sync error ratio {m.sync_error_ratio:.3g})")
        checked = sum(m.decisive for m in marks)
        tree_markers += checked
        per_net[topo] = {"worst_abscissa_at_or_above_rule": net_worst, "markers_checked": checked}
    details = {"delays": list(delays), "networks": per_net, "worst_point": worst_point, "strategy": strategy.words,
               "abscissa_meaning": "max real part of the non-zero characteristic roots (3 zero roots excluded)"}
    if not model.is_paper:
        details["linear_model"] = model.as_json()
    if problems:
        return claim.result("inconclusive", samples=samples, seed=budget.seed, worst_margin=-worst,
                            details={**details, "problems": problems},
                            message="the linear model fails a consistency check: " + "; ".join(problems[:3]))
    if worst_point is None:
        return claim.result("inconclusive", samples=0, seed=budget.seed, details=details, message="no chart points")
    topo, T, c = worst_point
    if worst >= 0:
        sysc = st.system_with_scale(paper_on(topo, T), c, "degree")
        a, err, _ = _abscissa_with_error(sysc, model)
        if a > 10 * err:
            return claim.result("violated", samples=samples, seed=budget.seed, worst_margin=-a, tolerance=err,
                                counterexample=linear_case(sysc, claim=claim.id, model=model), details=details,
                                certificate="numerical",
                                message=f"{topo}, T={T}: abscissa {a:.3g} > 0 at c = {c:.4g} >= T k_P")
        return claim.result("inconclusive", samples=samples, seed=budget.seed, worst_margin=-a, tolerance=err,
                            details=details, message="an abscissa at the rule is within its error of 0")
    markers = (f"{tree_markers} nonlinear markers agree" if strategy.from_chart
               else "no nonlinear markers at the quick level")
    return claim.result("holds-on-samples", samples=samples, seed=budget.seed, worst_margin=float(-worst),
                        details=details,
                        message=(f"{samples} chart points on {', '.join(CHART_NETWORKS)} at delays {list(delays)}: "
                                 f"largest abscissa {worst:.4g} (at {topo}, T={T}); {markers}"))


# ---------------------------------------------------------------- stability.kd0_destabilizes

#: Per budget level: the step and horizon of the nonlinear run that confirms the K_D = 0 mode.
KD0_RUN = {"quick": (0.05, 20.0), "default": (0.01, 30.0), "thorough": (0.01, 30.0)}


def check_kd0_destabilizes(budget: Budget, *, delayed_sign: float = 1.0, damping_sign: float = 1.0) -> ClaimResult:
    claim = KD0
    model = LinearModel(delayed_sign, damping_sign)
    system = paper_on(PAPER_TREE, 1.0, K_D=0.0)
    a, err, rs = _abscissa_with_error(system, model)
    root = rs.roots[0]
    # nonlinear confirmation: start 1e-4 from synchronization, read the modal amplitude's growth
    x0 = budget.rng(claim.id).standard_normal((system.n, 3))
    x0 *= 1e-4 / np.abs(x0).max()
    dt, t_end = budget.pick(KD0_RUN)
    traj = simulate(system, so3.exp(x0), np.zeros((system.n, 3)), dt=dt, t_end=t_end, sample_dt=dt)
    t, p = st.modal_amplitude(system, root, traj.t, so3.log(traj.R), traj.w, qp=model.linearization(system))
    rate = st.growth_rate(t, p, (5.0, t_end))
    agree = abs(rate - a) <= 1e-2 * abs(a)  # the nonlinear run must follow the predicted mode
    # ball arithmetic: a Krawczyk box around the refined root, for det Delta(s) of the exact model
    kr = ce.certify_root(ce.ball_blocks(system), root)
    certified = bool(kr["certified"] and kr["re_lower"] > 0)
    details = {"rightmost_root": [root.real, root.imag], "spectral_abscissa": a, "error_estimate": err,
               "zero_roots": rs.zero_roots, "nonlinear_modal_growth_rate": rate, "nonlinear_dt": dt,
               "case": linear_case(system, claim=claim.id, model=model), "nonlinear_rate_agrees": bool(agree),
               "krawczyk": {**kr, "meaning": "K(X) inside X: det Delta has exactly one zero in X, with Re s >= "
                                             "re_lower"}}
    if a > 10 * err and agree and certified:
        enc = kr["enclosure"]
        return claim.result("proved", samples=1, seed=budget.seed, worst_margin=kr["re_lower"], certificate="exact",
                            details=details,
                            message=(f"K_D = 0, T = 1: certified root (Krawczyk, ball arithmetic) in "
                                     f"[{enc[0]:.15g}, {enc[1]:.15g}] + [{enc[2]:.12g}, {enc[3]:.12g}]i, real part "
                                     "> 0; "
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


# ---------------------------------------------------------------- stability.conservatism

@dataclass(frozen=True)
class Conservatism:
    """Theorem 1's value against the smallest locally stabilizing gain scale at one delay of one network."""

    network: str
    delay: float
    theorem1_c: float
    c_min: float
    ratio: float
    crossing_frequency: float
    confirmed: bool

    def as_json(self) -> dict:
        return asdict(self)


def _computed_conservatism(topo: str) -> Conservatism:
    """T = 1 only, on a 5-point grid of multiples of T k_P (the quick level)."""
    ev = Evaluator(paper_on(topo))
    T = 1.0
    t1 = T * ev.system.gains.k_P
    r = ev.c_min(T, "degree", [0.0, 0.25 * t1, 0.5 * t1, t1, 2.0 * t1])
    c_min = r["c_min"]
    return Conservatism(topo, T, t1, c_min, t1 / c_min if c_min > 0 else float("inf"), r["crossing_frequency"],
                        r.get("confirmed", True))


def _chart_conservatism(charts: StabilityCharts, topo: str) -> list[Conservatism]:
    """Every chart delay (the chart's evidence)."""
    return [Conservatism(topo, r.delay, r.theorem1_c, r.c_min_degree_scaled, r.ratio_degree_scaled,
                         r.crossing_frequency, r.c_min_confirmed) for r in charts.charts[topo].rows]


#: Per budget level: whether c_min comes from the chart (every chart delay) or is bisected here at T = 1.
CONSERVATISM_FROM_CHART = {"quick": False, "default": True, "thorough": True}


def check_conservatism(budget: Budget, *, stability_charts: StabilityCharts) -> ClaimResult:
    claim = CONSERVATISM
    from_chart = budget.pick(CONSERVATISM_FROM_CHART)
    table = [r for topo in CHART_NETWORKS
             for r in (_chart_conservatism(stability_charts, topo) if from_chart else [_computed_conservatism(topo)])]
    ratios = [r.ratio for r in table]
    details = {"table": [r.as_json() for r in table], "scaling": "K_D,i = c |N_i| I", "tolerance_c": 1e-6}
    if not all(r.confirmed for r in table):
        return claim.result("inconclusive", samples=len(table), seed=budget.seed, details=details,
                            message="a c_min bracket was not confirmed at a finer collocation order")
    finite = [r for r in ratios if np.isfinite(r)]
    msg = ", ".join(f"{r.network} T={r.delay:g}: {r.ratio:.3g}" for r in table)
    if min(ratios) < 1:
        bad = min(table, key=lambda r: r.ratio)
        sysc = st.system_with_scale(paper_on(bad.network, bad.delay), bad.theorem1_c, "degree")
        return claim.result("violated", samples=len(table), seed=budget.seed, worst_margin=min(ratios) - 1,
                            counterexample=linear_case(sysc, claim=claim.id), details=details, certificate="numerical",
                            message="Theorem 1's value is below c_min: " + msg)
    return claim.result("holds-on-samples", samples=len(table), seed=budget.seed,
                        worst_margin=float(min(finite) - 1) if finite else None, tolerance=1e-6, details=details,
                        message="T k_P / c_min (inf: stable at K_D = 0): " + msg)


# ---------------------------------------------------------------- the specs

_DELTA_ROOT = r"\det\Delta(s)=0"

SUFFICIENT_LOCAL = Claim(
    id="stability.theorem1_sufficient_local", source="finding", group="stability", equation="Thm 1",
    statement="Theorem 1's rule K_D,i >= T k_P |N_i| I makes synchronization locally stable (all non-zero "
              "characteristic roots of the linearization in Re s < 0), over the chart",
    latex=RULE + r"\ \Rightarrow\ \operatorname{Re}s<0\ \text{for every non-zero root of }" + _DELTA_ROOT
          + r"\text{ (over the chart)}",
    method="Chebyshev collocation of the DDE generator + bordered Newton; nonlinear runs at chart points",
    check=check_theorem1_sufficient_local, requires=("stability_charts", "stability_markers"), replayers=_REPLAY,
    sampling="grid",
    mutants=(
        Mutant("damping with the wrong sign", {"damping_sign": -1.0}, expect=("violated",),
               why="M1 -> -M1: the rule no longer stabilizes the (mutant) linear model; the case replays to the same "
                   "positive abscissa"),
        replace(_WRONG_DELAYED_SIGN, why="x_j(t-T) with the wrong sign: ring:5 loses its 3 zero roots, which the "
                                         "check's consistency test notices"),
    ))
KD0 = Claim(
    id="stability.kd0_destabilizes", source="finding", group="stability", equation="Fig. 2",
    statement="with K_D,i = 0 at T = 1 s the paper's network is locally unstable (a root with Re s > 0)",
    latex=r"K_{D,i}=0,\ T=1\,\text{s}:\ \exists s:\ " + _DELTA_ROOT + r",\ \operatorname{Re}s>0",
    method="rightmost roots at two collocation orders; Krawczyk enclosure of the root in ball arithmetic "
           "(python-flint); modal growth rate of a nonlinear run 1e-4 from sync",
    check=check_kd0_destabilizes, replayers=_REPLAY, sampling="grid",
    mutants=(replace(_WRONG_DELAYED_SIGN, why="x_j(t-T) with the wrong sign: the predicted mode's growth rate no "
                                              "longer matches the nonlinear run, so nothing is proved"),))
CONSERVATISM = Claim(
    id="stability.conservatism", source="finding", group="stability", equation="Thm 1",
    statement="finding: Theorem 1's value T k_P against the smallest locally stabilizing c (K_D,i = c |N_i| I), "
              "ratio per delay (>= 1: the rule is conservative)",
    latex=r"\frac{T k_P}{c_{\min}}\ge 1,\quad c_{\min}=\min\{c:\ K_{D,i}=c\,\left|\mathcal{N}_i\right| I"
          r"\text{ locally stabilizes}\}",
    method="bracketing bisection to 1e-6 on the spectral abscissa, confirmed at a finer order",
    check=check_conservatism, requires=("stability_charts",), replayers=_REPLAY, sampling="grid")

CLAIMS = (SUFFICIENT_LOCAL, KD0, CONSERVATISM)
