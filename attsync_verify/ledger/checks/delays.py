"""Findings about per-link delays (issue 22): what the paper's proof gives when every link has its own
constant delay ``T_ij`` (body i receives body j's data ``T_ij`` late; symmetric or not).

* ``delays.W_per_link`` -- the corrected functional with one window per ordered pair,
  ``W = V + sum_ij (k_P/(2 alpha_ij)) int_{t-T_ij}^t (s - t + T_ij) |w_j|^2 ds`` (``V`` with
  ``(k_v/2) sum_ij int_{t-T_ij}^t |w_j|^2``), satisfies
  ``dW/dt <= -(k_v/2) sum|e_ij|^2 - sum_i w_i^T (K_D,i + P_i - c_i I) w_i`` with
  ``c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + T_ji / alpha_ji)``, for every Young weight
  ``alpha_ij > 0`` and every history: the algebraic assembly is reduced to exactly 0 by sympy on every
  graph (node terms and per-edge pairs with their own delays and weights), and the one analytic step,
  ``|X_ij| <= |w_i| (T_ij int_{t-T_ij}^t |w_j|^2)^(1/2)``, is the one-delay step with ``T_ij`` (its algebraic
  part, ``skew_frobenius``, is the same sympy step). So each body's rule sums the delays it receives with
  AND the ones it sends with; the split between the two is a free choice (``alpha``) at a fixed product
  ``T_ij^2``; with ``alpha = 1`` it is the average ``(k_P/2) sum_j (T_ij + T_ji)``
  (:func:`attsync_verify.core.system.per_link_rule`).

* ``delays.uniform_rule_tmax`` -- Theorem 1's rule at ``T_max`` suffices: it dominates ``c_i`` (exact
  rational arithmetic on every sampled system), W is non-increasing along runs at it, and it is locally
  stable; the K_D the per-link rule saves against it is measured.
* ``delays.per_link_rule`` -- ``K_D,i + P_i >= c_i I`` makes the per-link W non-increasing along per-link runs
  (rest and constant-velocity histories; W measured from the states, dW/dt from the closed loop, and the bound
  of ``delays.W_per_link``), and ``K_D,i = c_i I`` is locally stable.
* ``delays.asymmetric`` -- with ``T_ij != T_ji`` the derived rule counts both directions: a receiver-only or
  sender-only rule does not follow from W (its sympy residual is not 0); locally neither wrong choice fails on
  the sampled systems (no counterexample to it there).
* ``delays.average_not_enough`` -- Theorem 1's rule at the mean delay falls below ``c_i`` (exactly) on some body
  of most sampled systems, so W's certificate does not cover it; yet on every sampled system, including ones
  with one slow link aimed at it, it is locally stable: no certified root to report.

The local rows and runs are evidence (:mod:`attsync_verify.ledger.evidence.delays`); a failing local row is a
``delays.linear`` case, a failing run a ``delays.run`` case, both replayable.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np

from ...analysis import stability as st
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.delays import (
    DW_ONE_DIRECTION,
    DW_PER_LINK,
    PER_LINK_LOCAL,
    PER_LINK_RUNS,
    PerLinkCase,
    PerLinkLocal,
    PerLinkRuns,
    RunSet,
    case_system,
    run_set,
)
from ..evidence.symbolic import StepRecord, dW_kind
from ..notation import SUM_IJ

_SKEW = dW_kind("skew_frobenius")


def check_W_per_link(_budget: Budget, *, symbolic_dW_per_link: StepRecord, symbolic_dW_skew_frobenius: StepRecord,
                     share: str = "young") -> ClaimResult:
    """``proved`` when the per-link assembly and the algebraic part of the analytic step reduce to exactly 0.

    ``share`` (a mutant's variant) splits ``c_i`` otherwise than the derivation does; the assembly is then
    recomputed here with that split (on one edge: the named-graph cross-check is the evidence's)."""
    step = symbolic_dW_per_link
    if share != "young":
        from ...analysis.symbolic.functional import dW_per_link_step  # sympy, only for a mutant

        step = StepRecord.from_record(dW_per_link_step(share, graphs=False))
    done = (step, symbolic_dW_skew_frobenius)
    ok = all(s.proved for s in done)
    message = "; ".join(f"{s.name}: residual {s.residual if len(s.residual) < 80 else s.residual[:77] + '...'}"
                        for s in done)
    return W_PER_LINK.result("proved" if ok else "inconclusive", details={"steps": [s.as_json() for s in done],
                                                                           "share": share}, message=message)


W_PER_LINK = Claim(
    id="delays.W_per_link", source="finding", group="functional", equation="W (per-link delays)",
    statement="with per-link delays T_ij (symmetric or not), W = V + sum_ij (k_P/(2 alpha_ij)) int_{t-T_ij}^t "
              "(s - t + T_ij)|w_j|^2 ds satisfies dW/dt <= -(k_v/2) sum|e_ij|^2 "
              "- sum_i w_i^T (K_D,i + P_i - c_i I) w_i, "
              "c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + T_ji/alpha_ji), for any weights alpha_ij > 0 and every "
              "history: each body's rule sums the delays it receives with and those it sends with",
    latex=(r"\dot W\le-\frac{k_v}{2}" + SUM_IJ + r"\lVert e_{ij}\rVert^2-\sum_i\omega_i^\top\left(K_{D,i}+P_i"
           r"-c_i I\right)\omega_i,\quad c_i=\frac{k_P}{2}\sum_{j\in\mathcal{N}_i}\left(\alpha_{ij}T_{ij}"
           r"+\frac{T_{ji}}{\alpha_{ji}}\right)"),
    method="sympy: the per-link assembly of dW/dt reduced to exactly 0 on every graph (per edge, own delays and "
           "weights; cross-checked on named graphs), with the skew/Frobenius step behind the Cauchy-Schwarz bound",
    check=check_W_per_link, requires=(DW_PER_LINK, _SKEW),
    mutants=(Mutant("the receiver carries the whole delay", {"share": "receiver"}, expect=("inconclusive",),
                    why="c_i = k_P sum_j T_ij (receive delays only) is not what the assembly gives: the residual "
                        "is not 0"),
             Mutant("the weight ignored", {"share": "mean"}, expect=("inconclusive",),
                    why="splitting T_ij half and half whatever alpha_ij is leaves a residual unless alpha_ij = 1"),))



# --------------------------------------------------------------------------- cases and their replay
LINEAR_CASE = "delays.linear"
RUN_CASE = "delays.run"

#: relative tolerance of the run margins (dW/dt, dW/dt - B and W's increase, over the run's scale W(0) + max
#: kinetic + 1): rounding of the closed-loop formula; the measured margins are below -1e-6 or exactly 0
RUN_TOL = 1e-9
#: the closed-loop dW/dt against central differences of the measured W (O(dt^2); measured <= 1.3e-2 of the
#: scale at dt = 0.05): a larger mismatch means W or its formula is wrong, and nothing is shown
FD_TOL = 5e-2


def _case_of(case: dict) -> PerLinkCase:
    c = case["case"]
    return PerLinkCase(str(c["label"]), str(c["family"]), str(c["topology"]), tuple(map(float, c["pair_delays"])))


def linear_case(case: PerLinkCase, K_D: tuple[float, ...], *, claim: str, rule: str) -> dict:
    """A replayable local case: the system, its damping per body, the rule's name."""
    return {"kind": LINEAR_CASE, "claim": claim, "rule": rule, "case": case.as_json(), "K_D": list(K_D)}


def replay_linear(case: dict) -> dict:
    """Rightmost roots of a saved local case at the collocation orders N and N + 8."""
    s = case_system(_case_of(case), np.asarray(case["K_D"], dtype=float))
    a = st.rightmost_roots(s, count=2)
    b = st.rightmost_roots(s, order=a.order + 8, count=2)
    return {"spectral_abscissa": a.abscissa, "abscissa_order_plus_8": b.abscissa,
            "rightmost_root": [a.roots[0].real, a.roots[0].imag], "locally_stable": bool(a.abscissa < 0)}


def run_case(rs: RunSet, b: int, *, claim: str, c: tuple[float, ...]) -> dict:
    """A replayable run: the system, the rule of the runs, the history, the initial state, the bound's c."""
    return {"kind": RUN_CASE, "claim": claim, "case": rs.case.as_json(), "rule": rs.rule, "history": rs.history,
            "t_end": rs.t_end, "R0": np.asarray(rs.R0[b]).tolist(), "w0": np.asarray(rs.w0[b]).tolist(),
            "bound_c": list(c)}


def replay_run(case: dict) -> dict:
    """Re-simulate a saved run and recompute its margins (relative to its scale)."""
    rs = run_set(_case_of(case), str(case["rule"]), str(case["history"]), np.asarray([case["R0"]], dtype=float),
                 np.asarray([case["w0"]], dtype=float), float(case["t_end"]))
    m = _run_margins(rs, np.asarray(case["bound_c"], dtype=float))
    return {k: float(v[0]) for k, v in m.items()}


_REPLAY = {LINEAR_CASE: replay_linear, RUN_CASE: replay_run}


def _run_margins(rs: RunSet, c: np.ndarray) -> dict[str, np.ndarray]:
    bound = rs.base + np.einsum("bsn,n->bs", rs.wsq, c)
    return {"dWdt": rs.dWdt.max(-1) / rs.scale, "bound_gap": (rs.dWdt - bound).max(-1) / rs.scale,
            "increase": rs.increase / rs.scale, "fd": rs.fd / rs.scale}


# --------------------------------------------------------------------------- shared parts of the checks
def _exact_pairs(case: PerLinkCase) -> list[Fraction]:
    return [Fraction(x).limit_denominator(10 ** 6) for x in case.pair_delays]


def exact_rule(case: PerLinkCase, rule: str, k_P: Fraction = Fraction(20)) -> list[Fraction]:
    """A rule's damping per body in exact rationals (the delays are multiples of 0.25 s): ``per_link`` is
    ``(k_P/2) sum_j (T_ij + T_ji)``, the others as :func:`~attsync_verify.ledger.evidence.delays.rule_K_D`."""
    s = case_system(case)
    net = s.network
    T = _exact_pairs(case)
    n = net.n
    recv = [Fraction(0)] * n
    send = [Fraction(0)] * n
    for p, (i, j) in enumerate(zip(net.src, net.dst, strict=True)):
        recv[int(i)] += T[p]
        send[int(j)] += T[p]
    deg = [int(d) for d in net.degrees]
    if rule == "per_link":
        return [k_P * (recv[i] + send[i]) / 2 for i in range(n)]
    if rule == "tmax":
        return [k_P * max(T) * deg[i] for i in range(n)]
    if rule == "mean":
        return [k_P * sum(T, Fraction(0)) / len(T) * deg[i] for i in range(n)]
    if rule == "receiver":
        return [k_P * recv[i] for i in range(n)]
    if rule == "sender":
        return [k_P * send[i] for i in range(n)]
    if rule == "zero":
        return [Fraction(0)] * n
    raise ValueError(f"unknown rule {rule!r}")


def _local_families(local: PerLinkLocal) -> list[dict[str, Any]]:
    fixed = sum(1 for r in local.rows if r.case.family != "random")
    return [{"family": "named and one-slow-link systems (local roots)", "kind": "grid", "N": fixed},
            {"family": "random per-pair delays 0.25-2 s (local roots)", "kind": "random",
             "N": len(local.rows) - fixed}]


def _local_verdict(claim: Claim, budget: Budget, local: PerLinkLocal, rule: str, *, rows: Any = None) -> \
        tuple[ClaimResult | None, list[dict[str, Any]]]:
    """The local part: the abscissa at ``rule`` on each row; a violated result (with its case) if one is
    positive beyond its error estimate, and the table."""
    table = []
    worst = None
    for r in (local.rows if rows is None else rows):
        a, err = float(r.abscissa[rule]), float(r.error[rule])
        table.append({"system": r.case.label, "family": r.case.family, "rule": rule, "abscissa": a})
        if a >= 0 and (worst is None or a > worst[1]):
            worst = (r, a, err)
    if worst is not None and not (worst[2] == worst[2] and worst[1] > worst[2]):
        return claim.result("inconclusive", samples=len(table), seed=budget.seed, details={"local": table},
                            message=f"{worst[0].case.label}: abscissa {worst[1]:.3g} within its error "
                                    f"{worst[2]:.1e} at the rule {rule!r}"), table
    if worst is not None:
        r, a, err = worst
        return claim.result("violated", samples=len(table), seed=budget.seed, worst_margin=-a, tolerance=err,
                            certificate="numerical", details={"local": table},
                            counterexample=linear_case(r.case, r.rules[rule], claim=claim.id, rule=rule),
                            message=f"{r.case.label}: with K_D,i at the rule {rule!r} the spectral abscissa is "
                                    f"{a:.4g} > 0 (error estimate {err:.1e}): a root in the right half plane"), table
    return None, table


def _runs_part(claim: Claim, budget: Budget, runs: PerLinkRuns, rule: str, *, bound_share: float = 1.0) -> \
        tuple[ClaimResult | None, dict[str, Any]]:
    """The W part along the runs at ``rule``: dW/dt <= 0, dW/dt <= B(c) (``bound_share`` c for a mutant), W
    non-increasing; the formula must agree with W's central differences."""
    worst: dict[str, float] = {"dWdt": -np.inf, "bound_gap": -np.inf, "increase": -np.inf, "fd": 0.0}
    N = 0
    bad = None
    for rs in runs.sets:
        if rs.rule != rule:
            continue
        m = _run_margins(rs, bound_share * np.asarray(rs.c))
        N += rs.dWdt.shape[0]
        for k in worst:
            worst[k] = max(worst[k], float(m[k].max()))
        for key in ("dWdt", "bound_gap", "increase"):
            b = int(np.argmax(m[key]))
            if m[key][b] > RUN_TOL and (bad is None or m[key][b] > bad[2]):
                bad = (rs, b, float(m[key][b]), key)
    info = {"runs": N, "worst": worst, "tolerance": RUN_TOL}
    if worst["fd"] > FD_TOL:
        return claim.result("inconclusive", samples=N, seed=budget.seed, details={"W_runs": info},
                            message=f"the dW/dt formula and W's central differences differ by {worst['fd']:.2e} of "
                                    "the scale: W or its formula is off"), info
    if bad is not None:
        rs, b, v, key = bad
        what = {"dWdt": "dW/dt > 0", "bound_gap": "dW/dt above the per-link bound", "increase": "W increases"}[key]
        return claim.result("violated", samples=N, seed=budget.seed, worst_margin=-v, tolerance=RUN_TOL,
                            certificate="numerical", details={"W_runs": info},
                            counterexample=run_case(rs, b, claim=claim.id,
                                                    c=tuple(bound_share * np.asarray(rs.c))),
                            message=f"{rs.case.label}, {rs.history} history, run {b}: {what} by {v:.3e} of the "
                                    f"scale"), info
    return None, info


def _saved(local: PerLinkLocal) -> dict[str, Any]:
    fr = [1.0 - sum(r.rules["per_link"]) / sum(r.rules["tmax"]) for r in local.rows]
    return {"per_system": {r.case.label: f for r, f in zip(local.rows, fr, strict=True)},
            "min": min(fr), "max": max(fr)}


# --------------------------------------------------------------------------- delays.uniform_rule_tmax
def check_uniform_rule_tmax(budget: Budget, *, per_link_local: PerLinkLocal, per_link_runs: PerLinkRuns,
                            rule: str = "tmax") -> ClaimResult:
    """``rule`` (Theorem 1's at T_max; a mutant's other rule) against c_i exactly, W along the runs at
    Theorem 1's rule at T_max, and the local roots at ``rule``."""
    claim = UNIFORM_TMAX
    short = []
    for r in per_link_local.rows:
        mine, need = exact_rule(r.case, rule), exact_rule(r.case, "per_link")
        short += [(r.case.label, i, float(need[i] - mine[i])) for i in range(len(need)) if mine[i] < need[i]]
    res, table = _local_verdict(claim, budget, per_link_local, rule)
    if res is not None:
        return res
    W, info = _runs_part(claim, budget, per_link_runs, "tmax")
    if W is not None:
        return W
    saved = _saved(per_link_local)
    details = {"local": table, "W_runs": info, "saved_fraction": saved, "rule": rule,
               "sampling_kind": "mixed",
               "families": _local_families(per_link_local) + [{"family": "runs at the rule, random initial states "
                                                                "(W)", "kind": "random", "N": info["runs"]}]}
    N = len(table) + info["runs"]
    if short:
        lab, i, gap = short[0]
        return claim.result("inconclusive", samples=N, seed=budget.seed, details={**details, "below_c": short},
                            message=f"the rule {rule!r} is below c_i on {len(short)} bodies (first: {lab}, body "
                                    f"{i + 1}, by {gap:g}): W's condition is not met, so W does not cover it")
    worst = max(t["abscissa"] for t in table)
    return claim.result("holds-on-samples", samples=N, seed=budget.seed, worst_margin=-worst, details=details,
                        message=f"k_P T_max |N_i| >= c_i exactly on all {len(table)} systems (so W's rule holds); "
                                f"W non-increasing on {info['runs']} runs at it; locally stable (largest abscissa "
                                f"{worst:.3g}); the per-link rule saves {saved['min']:.0%}-{saved['max']:.0%} of "
                                "the total K_D against T_max")


UNIFORM_TMAX = Claim(
    id="delays.uniform_rule_tmax", source="finding", group="functional", equation="Thm 1 (per-link delays)",
    statement="with per-link delays, Theorem 1's rule at the largest delay, K_D,i >= k_P T_max |N_i| I, suffices "
              "(it dominates c_i, W is non-increasing along runs, synchronization is locally stable) but is "
              "conservative: the per-link rule c_i saves part of the total K_D",
    latex=(r"K_{D,i}\succeq k_P T_{\max}\left|\mathcal{N}_i\right| I\succeq c_i I\ \Rightarrow\ \dot W\le 0,\ "
           r"\operatorname{Re}s<0"),
    method="exact rationals (T_max |N_i| against (1/2) sum_j (T_ij + T_ji)); W, dW/dt and the per-link bound "
           "along numpy runs (dt = 0.05, rest and constant-velocity histories); rightmost roots by Chebyshev "
           "collocation with every delay on its own node",
    check=check_uniform_rule_tmax, requires=(PER_LINK_LOCAL, PER_LINK_RUNS), replayers=_REPLAY, sampling="mixed",
    mutants=(Mutant("Theorem 1's rule at the mean delay", {"rule": "mean"}, expect=("inconclusive",),
                    why="k_P T_mean |N_i| is below c_i on a slow link's body: W's condition fails, nothing is shown"),
             Mutant("no damping", {"rule": "zero"}, expect=("violated",),
                    why="K_D = 0: roots with Re s > 0 (+0.12 on the asymmetric ring:5, +2.3e-3 on the example tree)")))


# --------------------------------------------------------------------------- delays.per_link_rule
def check_per_link_rule(budget: Budget, *, per_link_local: PerLinkLocal, per_link_runs: PerLinkRuns,
                        bound_share: float = 1.0, rule: str = "per_link") -> ClaimResult:
    """W along the runs at K_D,i + P_i >= c_i I (dW/dt <= 0, dW/dt <= B, W non-increasing), the local roots at
    K_D,i = c_i I (``rule`` for a mutant), and the K_D saved against T_max."""
    claim = PER_LINK_RULE
    W, info = _runs_part(claim, budget, per_link_runs, "per_link", bound_share=bound_share)
    if W is not None:
        return W
    res, table = _local_verdict(claim, budget, per_link_local, rule)
    if res is not None:
        return res
    saved = _saved(per_link_local)
    worst = max(t["abscissa"] for t in table)
    details = {"W_runs": info, "local": table, "saved_fraction": saved, "sampling_kind": "mixed",
               "families": [{"family": "runs at K_D,i + P_i = c_i I, random initial states (W)", "kind": "random",
                             "N": info["runs"]}] + _local_families(per_link_local)}
    return claim.result("holds-on-samples", samples=info["runs"] + len(table), seed=budget.seed,
                        worst_margin=-max(info["worst"]["dWdt"], info["worst"]["increase"]), tolerance=RUN_TOL,
                        details=details,
                        message=f"on {info['runs']} runs max dW/dt = {info['worst']['dWdt']:.2e}, max (dW/dt - B) = "
                                f"{info['worst']['bound_gap']:.2e}, max W step = {info['worst']['increase']:.2e} "
                                f"(of the scale); K_D,i = c_i I locally stable on {len(table)} systems (largest "
                                f"abscissa {worst:.3g}); it saves {saved['min']:.0%}-{saved['max']:.0%} of the total "
                                "K_D against Theorem 1's rule at T_max")


PER_LINK_RULE = Claim(
    id="delays.per_link_rule", source="finding", group="functional", equation="W (per-link delays)",
    statement="with per-link delays, K_D,i + P_i >= c_i I with c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + "
              "T_ji/alpha_ji) (alpha = 1) makes W non-increasing along runs (rest and non-rest histories), "
              "K_D,i = c_i I is locally stable, and it needs less K_D than Theorem 1's rule at T_max",
    latex=(r"K_{D,i}+P_i\succeq c_i I,\ c_i=\frac{k_P}{2}\sum_{j\in\mathcal{N}_i}\left(\alpha_{ij}T_{ij}"
           r"+\frac{T_{ji}}{\alpha_{ji}}\right)\ \Rightarrow\ \dot W\le 0"),
    method="W measured from the states and its per-pair window integrals, dW/dt from the closed loop and the "
           "bound of delays.W_per_link, along numpy runs (dt = 0.05); rightmost roots by Chebyshev collocation",
    check=check_per_link_rule, requires=(PER_LINK_LOCAL, PER_LINK_RUNS), replayers=_REPLAY, sampling="mixed",
    mutants=(Mutant("Young's terms dropped from the bound", {"bound_share": 0.0}, expect=("violated",),
                    why="dW/dt <= -(k_v/2) sum|e|^2 - sum w_i^T (K_D,i + P_i) w_i is false: the delay terms push "
                        "dW/dt above it on every run"),
             Mutant("no damping", {"rule": "zero"}, expect=("violated",),
                    why="K_D = 0: roots with Re s > 0 (+0.12 on the asymmetric ring:5, +2.3e-3 on the example tree)")))


# --------------------------------------------------------------------------- delays.asymmetric
def check_asymmetric(budget: Budget, *, per_link_local: PerLinkLocal,
                     symbolic_dW_per_link_one_direction: tuple[StepRecord, ...],
                     wrong: tuple[str, ...] = ("receiver", "sender")) -> ClaimResult:
    """On the asymmetric systems: the one-direction rules' sympy residuals (not 0: they do not follow from W)
    and the local roots at each wrong choice (``wrong``)."""
    claim = ASYMMETRIC
    steps = symbolic_dW_per_link_one_direction
    derived = [s.name for s in steps if s.proved]
    rows = [r for r in per_link_local.rows
            if any(a != b for a, b in zip(exact_rule(r.case, "receiver"), exact_rule(r.case, "sender"), strict=True))]
    table = []
    for choice in wrong:
        res, t = _local_verdict(claim, budget, per_link_local, choice, rows=rows)
        if res is not None:
            return res
        table += t
    # the derived rule is the mean of the two one-direction rules, body by body (exactly)
    mean_ok = all(p == (a + b) / 2 for r in rows for p, a, b in
                  zip(exact_rule(r.case, "per_link"), exact_rule(r.case, "receiver"), exact_rule(r.case, "sender"),
                      strict=True))
    details = {"one_direction_steps": [s.as_json() for s in steps], "local": table, "asymmetric_systems": len(rows),
               "per_link_is_the_mean_of_the_two": mean_ok, "sampling_kind": "mixed",
               "families": [{"family": "named and one-slow-link systems with T_ij != T_ji", "kind": "grid",
                             "N": sum(1 for r in rows if r.case.family != "random") * len(wrong)},
                            {"family": "random per-pair delays with T_ij != T_ji", "kind": "random",
                             "N": sum(1 for r in rows if r.case.family == "random") * len(wrong)}]}
    if derived or not mean_ok or not rows:
        return claim.result("inconclusive", samples=len(table), seed=budget.seed, details=details,
                            message=("a one-direction rule reduces to 0: " + ", ".join(derived)) if derived else
                            "no asymmetric system sampled" if not rows else "c_i is not the mean of the two rules")
    worst = max(t["abscissa"] for t in table)
    return claim.result("holds-on-samples", samples=len(table), seed=budget.seed, worst_margin=-worst,
                        details=details,
                        message=f"W needs both directions (the receiver-only and sender-only assemblies leave a "
                                f"residual; c_i is exactly their mean), but neither wrong choice loses local "
                                f"stability on {len(rows)} asymmetric systems (largest abscissa {worst:.3g}): no "
                                "counterexample to it")


ASYMMETRIC = Claim(
    id="delays.asymmetric", source="finding", group="functional", equation="W (per-link delays)",
    statement="with T_ij != T_ji, W makes each body's rule count both directions (c_i is the mean of the "
              "receiver-only rule k_P sum_j T_ij and the sender-only rule k_P sum_j T_ji; neither one alone follows "
              "from W), yet locally neither one-direction rule fails on the sampled asymmetric systems: there is no "
              "counterexample to the wrong choice there",
    latex=(r"c_i=\frac{1}{2}\left(k_P\sum_{j\in\mathcal{N}_i}T_{ij}+k_P\sum_{j\in\mathcal{N}_i}T_{ji}\right),\quad "
           r"K_{D,i}=k_P\sum_{j\in\mathcal{N}_i}T_{ij}\,I\ \text{or}\ k_P\sum_{j\in\mathcal{N}_i}T_{ji}\,I:\ "
           r"\operatorname{Re}s<0"),
    method="sympy residuals of the one-direction assemblies; exact rationals; rightmost roots by Chebyshev "
           "collocation at each one-direction rule",
    check=check_asymmetric, requires=(PER_LINK_LOCAL, DW_ONE_DIRECTION), replayers=_REPLAY, sampling="mixed",
    mutants=(Mutant("no damping as the wrong choice", {"wrong": ("zero",)}, expect=("violated",),
                    why="K_D = 0 on the asymmetric ring:5: a root with Re s = +0.12"),))


# --------------------------------------------------------------------------- delays.average_not_enough
def check_average_not_enough(budget: Budget, *, per_link_local: PerLinkLocal, rule: str = "mean") -> ClaimResult:
    """Theorem 1's rule at the mean delay (``rule`` for a mutant): exactly below c_i on some body of how many
    systems, and its local roots on every system."""
    claim = AVERAGE
    below = {}
    for r in per_link_local.rows:
        mine, need = exact_rule(r.case, rule), exact_rule(r.case, "per_link")
        gaps = [float(need[i] - mine[i]) for i in range(len(need)) if mine[i] < need[i]]
        if gaps:
            below[r.case.label] = max(gaps)
    res, table = _local_verdict(claim, budget, per_link_local, rule)
    if res is not None:
        return res
    details = {"local": table, "below_c": below, "sampling_kind": "mixed", "families": _local_families(per_link_local)}
    if not below:
        return claim.result("inconclusive", samples=len(table), seed=budget.seed, details=details,
                            message="the mean-delay rule meets c_i on every sampled system: nothing to compare")
    worst = max(t["abscissa"] for t in table)
    return claim.result("holds-on-samples", samples=len(table), seed=budget.seed, worst_margin=-worst,
                        details=details,
                        message=f"k_P T_mean |N_i| < c_i (exactly) on some body of {len(below)} of {len(table)} "
                                f"systems (largest shortfall {max(below.values()):g}), so W does not cover it; yet "
                                f"every system is locally stable at it (largest abscissa {worst:.3g}): no root "
                                "with Re s >= 0 to certify")


AVERAGE = Claim(
    id="delays.average_not_enough", source="finding", group="functional", equation="Thm 1 (per-link delays)",
    statement="Theorem 1's rule at the mean delay, K_D,i = k_P T_mean |N_i| I, is not enough for W (below c_i on "
              "some body) but, on every sampled system (one slow link included), it keeps synchronization "
              "locally stable: no failing root was found",
    latex=(r"K_{D,i}=k_P\bar T\left|\mathcal{N}_i\right| I\not\succeq c_i I\ \text{(some }i\text{)},\quad "
           r"\operatorname{Re}s<0\ \text{for every non-zero root}"),
    method="exact rationals against c_i; rightmost roots by Chebyshev collocation (named, one-slow-link and "
           "random systems)",
    check=check_average_not_enough, requires=(PER_LINK_LOCAL,), replayers=_REPLAY, sampling="mixed",
    mutants=(Mutant("no damping", {"rule": "zero"}, expect=("violated",),
                    why="K_D = 0: roots with Re s > 0 (+0.12 on the asymmetric ring:5, +2.3e-3 on the example tree)"),
             Mutant("Theorem 1's rule at T_max", {"rule": "tmax"}, expect=("inconclusive",),
                    why="T_max dominates c_i everywhere: there is no shortfall to report")))

CLAIMS: tuple[Claim, ...] = (W_PER_LINK, UNIFORM_TMAX, PER_LINK_RULE, ASYMMETRIC, AVERAGE)
