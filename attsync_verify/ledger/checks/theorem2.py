"""Theorem 2 checked by the counterexample search (:mod:`attsync_verify.search.space`) and the optimizer;
Theorem 1 is in :mod:`.theorem1`.

Claims
------
``theorem2``  connected graphs, Theorem 1's gains AND the positive-definiteness assumption
              held at every sample: every such run synchronizes?
``theorem2.without_assumption``  (a finding) the same gains WITHOUT the assumption: the
              search finds settled unsynchronized equilibria on rings (twisted states), and the
              twisted state of ring:4 (rotations by multiples of 90 deg, integer matrices) is an exact
              equilibrium (every torque exactly 0), recorded in the details.
``theorem2.optimizer``  (a finding) differential evolution driving toward a run that keeps the assumption
              and does not synchronize (and toward a failing assumption) finds none.

The verdict of a sampled Theorem 2 claim is decided by :func:`sync_verdict` alone: ``violated`` only for a
confirmed equilibrium that persists at dt, dt/2 and dt/4 with its distance from synchronization above
10x its step-halving error estimate (DESIGN.md; the counterexample is a ``search-case`` that
``attsync-verify replay`` re-runs), ``inconclusive`` when no run kept the assumption or one that kept it
did not synchronize unconfirmed, else ``holds-on-samples``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from ...analysis import exact as X
from ...search import CASE_KIND, Persistence, RunRow, persistence_of, replay_case
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.searches import BoundedSearch
from ..evidence.theorem2 import OPTIMIZER_ALPHA_DEG, OPTIMIZER_GRAPH, OPTIMIZER_W_MAX, Theorem2Optimizer
from ..notation import RULE
from .exact_cases import EQ_KIND, exact_violation, paper_gains_exact, recompute, replay_exact_equilibrium
from .exact_cases import REPLAYERS as EXACT_REPLAYERS

__all__ = ["CLAIMS", "THEOREM2", "WITHOUT", "OPTIMIZER", "sync_verdict", "Confirmed", "first_confirmed",
           "twisted_ring4_case", "ring4_assumption", "Ring4Assumption", "check_theorem2", "check_without_assumption",
           "check_optimizer", "replay_case"]

#: what the ring:4 case refutes (:data:`.exact_cases.REFUTES`)
RING4_REFUTES = "skew_vee_to_zero"
_ASSUMPTION = r"R_l^\top R_i+R_i^\top R_l\succ 0\ \forall i,l"


# ----------------------------------------------------------------------------- confirmation

@dataclass(frozen=True)
class Confirmed:
    """A run confirmed as a numerical counterexample: its row, its case and the persistence behind it."""

    row: RunRow
    case: dict[str, Any]
    persistence: Persistence

    @property
    def counterexample(self) -> dict[str, Any]:
        """The replayable case with its persistence (what a ``violated`` row carries)."""
        return {**self.case, "persistence": self.persistence.to_json()}


def first_confirmed(rows: Iterable[RunRow], case_of: Callable[[RunRow], dict[str, Any]]) -> Confirmed | None:
    """The first of (at most two of) ``rows`` whose unsynchronized equilibrium persists at dt, dt/2 and dt/4
    beyond 10x its error estimate (:attr:`~attsync_verify.search.Persistence.confirmed`)."""
    for r in list(rows)[:2]:
        case = case_of(r)
        p = persistence_of(case)
        if p.confirmed:
            return Confirmed(r, case, p)
    return None


def sync_verdict(*, confirmed: bool, held: int, unresolved: int) -> str:
    """The verdict of a sampled Theorem 2 claim (module docstring): ``violated`` with a confirmed
    counterexample; ``inconclusive`` when no run kept the assumption (``held`` = 0) or ``unresolved`` runs that
    kept it did not synchronize (or await confirmation); else ``holds-on-samples``."""
    if confirmed:
        return "violated"
    if held == 0 or unresolved:
        return "inconclusive"
    return "holds-on-samples"


def _violated(claim: Claim, budget: Budget, c: Confirmed, *, samples: int, found: int, what: str,
              tolerance: float, extra: dict[str, Any]) -> ClaimResult:
    a, p = c.row.assumption, c.persistence
    return claim.result(
        "violated", samples=samples, seed=budget.seed, counterexample=c.counterexample, certificate="numerical",
        worst_margin=a.min_margin, tolerance=tolerance, details={**extra, "found": found, "persistence": p.to_json()},
        message=(f"{what}: {c.row.graph} (sample {c.row.index}, init {c.row.init.kind}) settles at edge "
                 f"angles {', '.join(f'{x:.1f}' for x in p.edge_angles_deg_final)} deg at dt, dt/2, dt/4 "
                 f"(distance {p.violation_deg:.3g} deg vs error {p.error_estimate_deg:.1e}); "
                 f"assumption failed at pair {_pair(a.worst_pair)} (margin {a.min_margin:.3f})"))


def _pair(pair: tuple[int, int] | None) -> str:
    return str(None if pair is None else list(pair))


# ----------------------------------------------------------------------------- theorem2

def check_theorem2(budget: Budget, *, search_assumption: BoundedSearch,
                   sync_tolerance_deg: float | None = None) -> ClaimResult:
    """Every run of ``search_assumption`` (rule gains, cyclic graphs) that kept the assumption at every sample
    synchronized. ``sync_tolerance_deg`` (a mutant): synchronized means a final-window edge angle below it."""
    claim = THEOREM2
    out = search_assumption
    rs = [r for r in out.runs if r.meets_rule and r.family != "tree"]
    held = [r for r in rs if r.classification.assumption_held_throughout]
    eventually = [r for r in rs if r.assumption.holds == "eventually"]
    graphs = sorted({r.graph for r in rs})
    eventually_synchronized = sum(r.classification.synchronized for r in eventually)
    extra = {"strategy": "random sampling: cones of half-angle 10-85 deg (assumption holds at t = 0 below 45 deg) "
                         "and perturbed cones, random initial velocities and histories",
             "graphs": graphs, "runs_with_rule_gains": len(rs),
             "held_throughout": len(held), "held_at_t0_then_failed": sum(
                 1 for r in rs if r.assumption.first_failure_time not in (None, 0.0)),
             "failed_then_held_eventually": len(eventually),
             "eventually_synchronized": eventually_synchronized,
             "reading": "the assumption is required at every sample (the paper does not say: all t or the limit)"}
    found = out.counterexamples()
    confirmed = first_confirmed(found, out.case_of)
    cand = [r.index for r in held if not r.synchronized_late(sync_tolerance_deg)]
    verdict = sync_verdict(confirmed=confirmed is not None, held=len(held), unresolved=len(found) + len(cand))
    if confirmed is not None:
        return _violated(claim, budget, confirmed, samples=len(out.results), found=len(found),
                         what="Theorem 2 counterexample", tolerance=out.config.criteria.eps_angle_deg, extra=extra)
    if verdict == "inconclusive" and not held:
        return claim.result("inconclusive", samples=0, seed=budget.seed, details=extra,
                            message="no run kept the assumption throughout")
    if verdict == "inconclusive":
        return claim.result("inconclusive", samples=len(held), seed=budget.seed, details={**extra, "candidates": cand},
                            message=f"{len(cand)} runs with the assumption held did not synchronize, not confirmed")
    worst = min(float(r.assumption.min_margin or 0.0) for r in held)
    return claim.result(
        verdict, samples=len(held), seed=budget.seed, worst_margin=worst, tolerance=0.0, details=extra,
        message=(f"{len(held)} runs on {', '.join(graphs)} kept every lambda_min(R_l^T R_i + R_i^T R_l) > 0 "
                 f"and all synchronized; worst margin = smallest lambda_min met ({worst:.3g}); "
                 f"{len(eventually)} runs where it failed early and held later also synchronized "
                 f"({eventually_synchronized})"))


# ----------------------------------------------------------------------------- theorem2.optimizer

def check_optimizer(budget: Budget, *, theorem2_optimizer: Theorem2Optimizer,
                    sync_tolerance_deg: float | None = None) -> ClaimResult:
    """Every run of the two optimizations (objectives ``sync`` and ``margin``) that kept the assumption at every
    sample synchronized. ``sync_tolerance_deg`` (a mutant): synchronized means a final-window edge angle below
    it."""
    claim = OPTIMIZER
    ev = theorem2_optimizer
    per = {o.objective: [r for r in o.runs if r.classification.assumption_held_throughout] for o in ev.optimizations}
    held = [r for o in ev.optimizations for r in per[o.objective]]
    found = [(o, r) for o in ev.optimizations for r in o.runs if r.classification.counterexample]
    cand = [(o.objective, r.index) for o in ev.optimizations for r in per[o.objective]
            if not r.synchronized_late(sync_tolerance_deg)]
    space = (f"differential evolution (scipy, Latin-hypercube first generation, seed {ev.seed}) on {ev.graph}, rule "
             f"gains K_D,i = T k_P |N_i| I, T = 1: initial attitudes within {ev.alpha_deg:g} deg of a common one "
             f"(every pairwise angle below 90 deg: the assumption holds at t = 0), initial velocities in "
             f"[-{ev.w_max:g}, {ev.w_max:g}]^3 rad/s, rest history; objective sync (maximize the final edge angle "
             "among runs keeping the assumption, +1000 for a run losing it: toward a Theorem 2 counterexample) and "
             "objective margin (minimize the assumption's margin along the run)")
    objectives = {o.objective: {"runs": o.nfev, "generations": o.generations + 1, "population_asked": o.population,
                                "t_end": o.config.t_end, "held_throughout": len(per[o.objective]),
                                "best_index": o.best.index, "best_value": o.fun} for o in ev.optimizations}
    N = len(held)
    # the optimizer's runs are not independent draws: each objective is a family of optimized runs, no 3/N bound
    families = [{"family": f"objective {o.objective} (a Latin-hypercube generation, then generations bred from the "
                           "best)", "kind": "optimized", "N": len(per[o.objective])} for o in ev.optimizations]
    sampling: dict[str, Any] = ({"sampling_kind": "mixed", "families": families} if len(families) > 1
                                else {"sampling_kind": "optimized"})
    runs = sum(o.nfev for o in ev.optimizations)
    details: dict[str, Any] = {"space": space, "objectives": objectives, "runs": runs, "held_throughout": N,
                               **sampling}
    confirmed = None
    for o in ev.optimizations:
        confirmed = confirmed or first_confirmed([r for oo, r in found if oo is o], o.case_of)
    verdict = sync_verdict(confirmed=confirmed is not None, held=N, unresolved=len(found) + len(cand))
    if confirmed is not None:
        return _violated(claim, budget, confirmed, samples=runs, found=len(found),
                         what="the optimizer's Theorem 2 counterexample",
                         tolerance=ev.sync.config.criteria.eps_angle_deg, extra=details)
    if verdict == "inconclusive":
        return claim.result(verdict, samples=N, seed=budget.seed, details={**details, "candidates": cand},
                            message=(f"{len(cand)} of the {N} optimizer runs that kept the assumption throughout did "
                                     "not synchronize, not confirmed" if N else
                                     "no optimizer run kept the assumption throughout"))
    worst = min(float(r.assumption.min_margin or 0.0) for r in held)
    widest = max(float(r.sync.max_edge_angle_deg or 0.0) for r in held)
    return claim.result(
        verdict, samples=N, seed=budget.seed, worst_margin=worst, tolerance=0.0, details=details,
        message=(f"{N} of the {runs} optimizer runs kept every lambda_min(R_l^T R_i + R_i^T R_l) > 0 at "
                 f"every sample, and all synchronized ({len(per['sync'])} from the sync objective, which drives "
                 f"toward a run that keeps the assumption and does not synchronize; {len(per['margin'])} from the "
                 f"margin objective); the largest final edge angle among them {widest:.3g} deg; worst margin = "
                 f"smallest lambda_min met ({worst:.3g})"))


# ----------------------------------------------------------------------------- theorem2.without_assumption

def _ring4_states() -> list[Any]:
    """``R_k = R_z((k - 1) pi / 2)``, k = 1..4 (integer matrices)."""
    Rz = X.axis_turn((0, 0, 1), 0, 1)
    R = [X.identity()]
    for _ in range(3):
        R.append(X.matmul(R[-1], Rz))
    return R


def twisted_ring4_case() -> dict[str, Any]:
    """The twisted state of ring:4 as an ``exact-equilibrium`` case: ``R_k = R_z((k - 1) pi / 2)``
    (integer matrices), w = 0, the rest history and the paper's gains at the rule; the named pair (1, 2)
    is an edge at 90 deg. Each node's two neighbour terms of (6) cancel exactly."""
    R = _ring4_states()
    return {"kind": EQ_KIND, "network": {"n": 4, "edges": [[1, 2], [2, 3], [3, 4], [1, 4]], "name": "ring:4",
                                         "tree": False},
            "R": [X.as_strings(r) for r in R], "w": [["0", "0", "0"]] * 4, "history": "rest",
            "gains": paper_gains_exact([2, 2, 2, 2]), "pair": [1, 2], "refutes": RING4_REFUTES,
            "construction": "R_k = R_z((k - 1) pi / 2), k = 1..4: the twisted state of winding 1 (integer matrices)"}


@dataclass(frozen=True)
class Ring4Assumption:
    """Theorem 2's assumption on the pair (1, 3) of the ring:4 state, exactly: ``R_3^T R_1 + R_1^T R_3`` and
    its leading minors (Sylvester's criterion)."""

    matrix: list[list[str]]
    leading_minors: list[str]
    fails: bool

    def to_json(self) -> dict[str, Any]:
        return {"matrix": self.matrix, "leading_minors": self.leading_minors, "fails": self.fails}


def ring4_assumption(case: dict[str, Any]) -> Ring4Assumption:
    """Theorem 2's assumption on the pair (1, 3) of a ring:4 case, exactly: Sylvester's criterion
    (:func:`~attsync_verify.analysis.exact.spd_by_minors`) on R_3^T R_1 + R_1^T R_3."""
    R1, R3 = (X.matrix(r) for r in (case["R"][0], case["R"][2]))
    M = X.matmul(X.transpose(R3), R1)
    S = X.add(M, X.transpose(M))
    pd = X.spd_by_minors(S)
    return Ring4Assumption(matrix=X.as_strings(S), leading_minors=pd["minors"], fails=not pd["positive_definite"])


def check_without_assumption(budget: Budget, *, search_rings: BoundedSearch, twisted_proof: Any) -> ClaimResult:
    """Violated exactly by the ring:4 twisted state (an exact constant solution that never synchronizes,
    with the assumption failing), and, beyond that measure-zero state, by an attracting twisted
    equilibrium that the ring search settles at (numerical, confirmed at dt, dt/2, dt/4)."""
    claim = WITHOUT
    out = search_rings
    found = [r for r in out.attracting_equilibria() if not r.classification.assumption_held_throughout]
    exact_case = twisted_ring4_case()
    exact = recompute(exact_case)
    ring4 = ring4_assumption(exact_case)
    proof_verdict = twisted_proof.record["verdict"]
    extra = {"strategy": "random sampling on rings: Haar and perturbed twisted initial attitudes, rule gains",
             "graphs": list(out.config.graphs), "summary": out.summary_json(), "t_end": out.config.t_end,
             # the exact objects behind the search's twisted states (claim cyclic.twisted_equilibrium)
             "exact_equilibrium": {"claim": "cyclic.twisted_equilibrium", "verdict": proof_verdict,
                                   "certificate": "exact" if proof_verdict == "proved" else None,
                                   "statement": twisted_proof.record["statement"]},
             "exact_equilibrium_ring4": {"exact": replay_exact_equilibrium(exact_case, numeric=False),
                                         "assumption_pair_1_3": ring4.to_json()}}
    confirmed = first_confirmed(found, out.case_of)
    numerical = None if confirmed is None else _violated(
        claim, budget, confirmed, samples=len(out.results), found=len(found),
        what="no synchronization without the assumption", tolerance=out.config.criteria.eps_angle_deg, extra=extra)
    if exact_violation(exact, RING4_REFUTES) and ring4.fails:
        details = {**extra}
        attracting = ""
        if confirmed is not None and numerical is not None:
            details.update(attracting_counterexample=confirmed.counterexample, found=len(found),
                           persistence=confirmed.persistence.to_json())
            attracting = (f"; nor only from that measure-zero state: {numerical.message} (numerical; an attracting "
                          "equilibrium, its stability certified by cyclic.smallest_stable_twisted)")
        return claim.result(
            "violated", samples=len(out.results) + 1, seed=budget.seed, certificate="exact", worst_margin=-1.0,
            tolerance=0.0, counterexample={**exact_case, "claim": claim.id}, details=details,
            message=("exact: on ring:4 with R_k = R_z((k - 1) pi / 2), w = 0 and the rest history, every torque (6) "
                     "is exactly 0 at the rule gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I, T = 1), "
                     f"so the state is constant; every edge is at 90 deg (|skew_vee(R_2^T R_1)|^2 = "
                     f"{exact.pair_skew_vee_norm_squared}), never synchronized, and the assumption fails "
                     "(R_3^T R_1 + R_1^T R_3 = diag(-2, -2, 2))" + attracting))
    if numerical is not None:
        return numerical
    return claim.result("inconclusive", samples=len(out.results), seed=budget.seed, details=extra,
                        message=f"the bounded search found {len(found)} confirmed unsynchronized equilibria")


# ----------------------------------------------------------------------------- the ledger
_TIGHT = Mutant("synchronized read as a final edge angle below 0 deg", {"sync_tolerance_deg": 0.0},
                expect=("inconclusive",),
                why="no run meets it: every run that kept the assumption counts as unsynchronized (and unconfirmed), "
                    "so a check that reads the conclusion must stop saying holds")

THEOREM2 = Claim(
    id="theorem2", source="paper", group="theorems", equation="Thm 2",
    statement="on a connected graph with K_D,i >= T k_P |N_i| I and R_l^T R_i + R_i^T R_l > 0 for all i, l, "
              "synchronization is achieved",
    latex=r"\text{connected},\ " + RULE + r",\ " + _ASSUMPTION + r"\ \Rightarrow\ \text{synchronization}",
    method="bounded search over cyclic graphs; runs with the assumption at every sample must synchronize",
    check=check_theorem2, requires=("search_assumption",), replayers={CASE_KIND: replay_case}, mutants=(_TIGHT,),
    sampling="grid")
WITHOUT = Claim(
    id="theorem2.without_assumption", source="finding", group="theorems", equation="Thm 2",
    statement="on a connected graph with K_D,i >= T k_P |N_i| I, synchronization is achieved even "
              "without the positive-definiteness assumption",
    latex=r"\text{connected},\ " + RULE + r"\ \Rightarrow\ \text{synchronization}\quad\text{(without }"
          r"R_l^\top R_i+R_i^\top R_l\succ 0)",
    method="exact rational arithmetic: the ring:4 twisted state (torques exactly 0); search on rings for "
           "attracting unsynchronized equilibria, confirmed at dt, dt/2, dt/4",
    # its exact-equilibrium case replays through theorem1's replayer of that kind (exact_cases)
    check=check_without_assumption, requires=("search_rings", "twisted_proof"),
    replayers={CASE_KIND: replay_case, **EXACT_REPLAYERS})
OPTIMIZER = Claim(
    id="theorem2.optimizer", source="finding", group="theorems", equation="Thm 2",
    statement=f"differential evolution on {OPTIMIZER_GRAPH} over initial attitudes within {OPTIMIZER_ALPHA_DEG:g} deg "
              f"of a common one (the assumption R_l^T R_i + R_i^T R_l > 0 holds at t = 0) and initial velocities up to "
              f"{OPTIMIZER_W_MAX:g} rad/s, at K_D,i = T k_P |N_i| I, T = 1, driving toward a run that keeps the "
              "assumption and does not synchronize, finds none: every optimizer run that kept the assumption at "
              "every sample synchronized",
    latex=r"\max_{R_i(0),\,\omega_i(0)}\ \text{final edge angle}\quad\text{s.t. }" + _ASSUMPTION
          + r"\ \text{along the run}:\ \text{every such run synchronizes}",
    method="differential evolution (scipy), two objectives: the final edge angle among runs keeping the assumption "
           "(sync), the assumption's margin along the run (margin); every run confirmed at dt/2 when it keeps the "
           "assumption and does not synchronize",
    check=check_optimizer, requires=("theorem2_optimizer",), replayers={CASE_KIND: replay_case}, mutants=(_TIGHT,))

CLAIMS = (THEOREM2, WITHOUT, OPTIMIZER)
