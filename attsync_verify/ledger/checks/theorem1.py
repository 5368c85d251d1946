"""Theorem 1 as worded, its generic version, the proof's edge-to-all-pairs step and the paper's
definition of synchronization.

* ``theorem1`` (paper): *violated, exactly*. On the path 1-2-3 take ``R_1 = I``, ``R_2 = R_x(pi)``,
  ``R_3 = R_x(pi) R_u(pi)`` with ``u = (1, 1, 0)/sqrt 2``, ``w = 0`` and the rest history. Both edges
  are half turns, so ``skew_vee(R_j^T R_i) = 0`` on each edge and every term of the law (6) is 0 for
  ANY gains and delay: the state is an equilibrium for all t. Yet ``|skew_vee(R_3^T R_1)| = 1``
  (a 90 deg pair). All matrices are rational (half turns about rational axes), so the torques and
  the norm are computed exactly (:mod:`attsync_verify.analysis.exact`).
* ``theorem1.generic`` (finding): synchronization from almost every initial condition, on the
  sampled slice of the evidence ``convergence_runs`` (random SPD inertias, random gains meeting the
  rule, delays 0.5-4 s, Haar / cone / perturbed antipodal starts, rest and constant-velocity
  histories) and ``search_trees`` (the paper's gains and inertia at T = 1).
* ``proof.tree.all_pairs`` (paper): "skew_vee = 0 on every edge, hence for all i, j by connectedness":
  violated exactly by the same configuration.
* ``definition.synchronization`` (finding): the paper's definition ``skew_vee(R_j^T R_i) -> 0`` does not
  mean ``R_j^T R_i -> I``: two bodies at a half turn have ``skew_vee = 0`` exactly (and are an exact
  equilibrium); sympy: ``skew_vee(R) = 0`` iff ``R = I`` or ``R`` is a half turn.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...analysis import exact as X
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.convergence import ConvergenceRuns
from ..evidence.searches import BoundedSearch, RunRow
from ..evidence.symbolic import ProofRecord
from ..notation import RULE, skew_vee
from .exact_cases import (
    EQ_KIND,
    exact_violation,
    paper_gains_exact,
    recompute,
    replay_exact_equilibrium,
)
from .exact_cases import REPLAYERS as EXACT_REPLAYERS
from .theorem2 import first_confirmed

__all__ = ["CLAIMS", "THEOREM1", "GENERIC", "ALL_PAIRS", "DEFINITION", "antipodal_path3", "two_body_half_turn",
           "check_theorem1", "check_generic", "check_all_pairs", "check_definition", "replay_exact_equilibrium"]


def antipodal_path3(flips: tuple[bool, bool] = (True, True)) -> dict:
    """The configuration of the issue on path 1-2-3 (``flips`` False replaces a half turn by the identity)."""
    I = X.identity()  # noqa: E741  (I: the paper's identity matrix)
    Hx = X.half_turn((1, 0, 0)) if flips[0] else I
    Hu = X.half_turn((1, 1, 0)) if flips[1] else I
    R = [I, Hx, X.matmul(Hx, Hu)]
    return {"network": {"n": 3, "edges": [[1, 2], [2, 3]], "name": "path:3", "tree": True},
            "R": [X.as_strings(r) for r in R], "w": [["0", "0", "0"]] * 3, "history": "rest",
            "gains": paper_gains_exact([1, 2, 1]),
            "construction": "R_1 = I, R_2 = R_x(pi), R_3 = R_x(pi) R_u(pi), u = (1, 1, 0)/sqrt 2 (half turns: "
                            "2 n n^T / |n|^2 - I, rational)"}


def two_body_half_turn() -> dict:
    I = X.identity()  # noqa: E741  (I: the paper's identity matrix)
    return {"network": {"n": 2, "edges": [[1, 2]], "name": "path:2", "tree": True},
            "R": [X.as_strings(I), X.as_strings(X.half_turn((1, 0, 0)))], "w": [["0", "0", "0"]] * 2, "history": "rest",
            "gains": paper_gains_exact([1, 1]), "construction": "R_1 = I, R_2 = R_x(pi)"}


def _exact_result(claim: Claim, budget: Budget, case: dict, *, message: str, extra: dict | None = None) -> ClaimResult:
    """The verdict of an exact equilibrium case: violated/exact when :func:`exact_violation` (the one
    decision, shared with the replay) says the recomputed case refutes what it ``refutes``."""
    rep = recompute(case)
    details = {"exact": replay_exact_equilibrium(case, numeric=False), **(extra or {})}
    if exact_violation(rep, case["refutes"]):
        margin = -float(rep.pair_skew_vee_norm_squared or rep.pair_trace_gap)
        return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", worst_margin=margin,
                            tolerance=0.0, counterexample={"kind": EQ_KIND, "claim": claim.id, **case}, details=details,
                            message=message.format(**details["exact"]))
    return claim.result("holds-on-samples", samples=1, seed=budget.seed, worst_margin=0.0,
                        details={**details, "sampling_kind": "grid", "space": case["construction"]},
                        message="the configuration checked satisfies the statement (no counterexample in it)")


def check_theorem1(budget: Budget, *, symbolic_definition_skew_vee_zero_set: ProofRecord,
                   flips: tuple[bool, bool] = (True, True)) -> ClaimResult:
    case = {**antipodal_path3(flips), "pair": [1, 3], "refutes": "skew_vee_to_zero"}
    return _exact_result(THEOREM1, budget, case, message=(
        "exact: on the path 1-2-3 with R_1 = I, R_2 = R_x(pi), R_3 = R_x(pi) R_u(pi) (u = (1,1,0)/sqrt 2), w = 0 and "
        "the rest history, both edges are half turns, so every torque (6) is exactly 0 for ANY gains and delay (here "
        "the paper's, meeting the rule): the state never moves, yet |skew_vee(R_3^T R_1)|^2 = "
        "{pair_skew_vee_norm_squared} (a 90 deg pair). Theorem 1 holds only for almost every initial condition "
        "(theorem1.generic)"), extra={"symbolic_zero_set": symbolic_definition_skew_vee_zero_set.as_json()})


def check_all_pairs(budget: Budget, *, flips: tuple[bool, bool] = (True, True)) -> ClaimResult:
    case = {**antipodal_path3(flips), "pair": [1, 3], "refutes": "skew_vee_to_zero"}
    return _exact_result(ALL_PAIRS, budget, case, message=(
        "exact: skew_vee(R_j^T R_i) = 0 on both edges of the path 1-2-3 (half turns) but |skew_vee(R_3^T R_1)|^2 = "
        "{pair_skew_vee_norm_squared}: zero on every edge does not give zero on every pair, because skew_vee(R) = 0 "
        "also for half turns and two half turns compose to a 90 deg rotation"))


def check_definition(budget: Budget, *, symbolic_definition_skew_vee_zero_set: ProofRecord,
                     half_turn: bool = True) -> ClaimResult:
    case = {**(two_body_half_turn() if half_turn else {**two_body_half_turn(), "R": [X.as_strings(X.identity())] * 2}),
            "pair": [2, 1], "refutes": "skew_vee_zero_means_aligned"}
    return _exact_result(DEFINITION, budget, case, message=(
        "exact: two bodies with R_2^T R_1 = R_x(pi) have skew_vee(R_2^T R_1) = 0 while tr(I - R_2^T R_1) = "
        "{pair_trace_gap} (180 deg apart); they are even an exact equilibrium of the closed loop (every torque 0), so "
        "skew_vee -> 0 holds along a motion that never synchronizes. sympy: skew_vee(R) = 0 iff R = I or R is a half "
        "turn, so the definition admits 180 deg pairs"),
        extra={"symbolic_zero_set": symbolic_definition_skew_vee_zero_set.as_json()})


# --------------------------------------------------------------------------- the generic claim
@dataclass(frozen=True)
class _SearchPart:
    """What the generic claim reads of the tree search: its runs with rule gains, the settled unsynchronized
    ones, the indices of those still moving at the horizon, its graphs and initial-state kinds."""

    runs: list[RunRow]
    equilibria: list[RunRow]
    unsettled: list[int]
    graphs: list[str]
    inits: list[str]


def _search_part(out: BoundedSearch) -> _SearchPart:
    rs = [r for r in out.runs if r.meets_rule]
    eq = [r for r in rs if r.classification.confirmed_equilibrium]
    unsettled = [r.index for r in rs if not r.synchronized_late() and not r.classification.confirmed_equilibrium]
    return _SearchPart(runs=rs, equilibria=eq, unsettled=unsettled, graphs=list(out.config.graphs),
                       inits=sorted({r.init.kind for r in rs}))


def check_generic(budget: Budget, *, convergence_runs: ConvergenceRuns, search_trees: BoundedSearch) -> ClaimResult:
    claim = GENERIC
    ev = convergence_runs
    runs = ev.meets()
    s = _search_part(search_trees)
    eps = 1.0  # deg: largest relative angle of ANY pair over the final window still called synchronized
    angles = [r.q.tail.max_pair_angle_deg for r in runs]
    late = [{"graph": r.graph, "delay": r.delay, "init": r.init, "angle_deg": a}
            for r, a in zip(runs, angles, strict=True) if a >= eps]
    worst_angle = max(angles, default=0.0)
    details = {"space": f"{ev.space}; plus the bounded tree search (paper gains and inertia, T = 1, graphs "
                        f"{', '.join(s.graphs)}, inits {', '.join(s.inits)})",
               "criterion": f"every pair's relative angle below {eps:g} deg over the final window (stronger than "
                            "skew_vee -> 0, which also admits 180 deg pairs)",
               "convergence_runs": len(runs), "search_runs": len(s.runs), "worst_pair_angle_deg": worst_angle,
               "worst_pair_skew_vee": max((r.q.tail.max_pair_skew_vee for r in runs), default=0.0),
               "slowest": late[:10], "search_unsettled": s.unsettled,
               "hard_family": "perturbed antipodal equilibria (exact non-synchronized equilibria times 0.05 rad)"}
    n = len(runs) + len(s.runs)
    confirmed = first_confirmed(s.equilibria, search_trees.case_of)  # a settled unsynchronized run: confirm it
    if confirmed is not None:
        p = confirmed.persistence
        return claim.result("violated", samples=n, seed=budget.seed, certificate="numerical",
                            counterexample=confirmed.counterexample, details=details,
                            message=f"{confirmed.row.graph} settles unsynchronized at dt, dt/2, dt/4 (edge angles "
                                    f"{', '.join(f'{x:.1f}' for x in p.edge_angles_deg_final)} deg)")
    if late or s.unsettled or s.equilibria:
        return claim.result("inconclusive", samples=n, seed=budget.seed, details=details,
                            message=f"{len(late)} runs not synchronized at the horizon, {len(s.unsettled)} search "
                                    f"runs unsettled, {len(s.equilibria)} unconfirmed equilibria")
    return claim.result("holds-on-samples", samples=n, seed=budget.seed, worst_margin=eps - worst_angle,
                        tolerance=eps, details=details,
                        message=f"all {len(runs)} runs of the widened slice and all {len(s.runs)} search runs "
                                f"synchronize (every pair below {eps:g} deg at the end; worst {worst_angle:.3g} deg), "
                                "including starts 0.05 rad from exact antipodal equilibria")


# --------------------------------------------------------------------------- the ledger
_REPLAY = EXACT_REPLAYERS
#: the sympy zero set of skew_vee (evidence: :mod:`attsync_verify.ledger.evidence.symbolic`)
_ZERO_SET = "symbolic_definition_skew_vee_zero_set"
_NO_FLIP = Mutant("one half turn replaced by the identity", {"flips": (True, False)}, expect=("holds-on-samples",),
                  why="R_3 = R_x(pi): the pair 1-3 is a half turn too, skew_vee = 0 on it: no counterexample")

THEOREM1 = Claim(
    id="theorem1", source="paper", group="theorems", equation="Thm 1",
    statement="on a tree with K_D,i >= T k_P |N_i| I, skew_vee(R_j^T R_i) -> 0 for all i, j",
    latex=r"\text{tree},\ " + RULE + r"\ \Rightarrow\ " + skew_vee(r"R_j^\top R_i") + r"\to 0\ \ \forall i,j",
    method="exact rational arithmetic: an antipodal tree equilibrium (torques exactly 0, a pair with |skew_vee| = 1)",
    check=check_theorem1, requires=(_ZERO_SET,), replayers=_REPLAY, mutants=(_NO_FLIP,))
GENERIC = Claim(
    id="theorem1.generic", source="finding", group="theorems", equation="Thm 1",
    statement="on a tree with K_D,i >= T k_P |N_i| I, R_j^T R_i -> I (so skew_vee(R_j^T R_i) -> 0) for all i, j from "
              "almost every initial condition (the exact equilibria of theorem1 excluded)",
    latex=r"\text{tree},\ " + RULE + r"\ \Rightarrow\ R_j^\top R_i\to I\ \ \forall i,j\ "
          r"\text{(a.e. initial condition)}",
    method="simulation: widened slice (random inertias, gains, delays; hard antipodal starts) + the bounded tree "
           "search",
    check=check_generic, requires=("convergence_runs", "search_trees"), sampling="grid")
ALL_PAIRS = Claim(
    id="proof.tree.all_pairs", source="paper", group="proof-steps", equation="Thm 1",
    statement="skew_vee(R_j^T R_i) = 0 on every edge of a tree and the connectedness of the tree give "
              "skew_vee(R_j^T R_i) = 0 for all i, j",
    latex=skew_vee(r"R_j^\top R_i") + r"=0\ \forall (i,j)\in E\ \Rightarrow\ " + skew_vee(r"R_j^\top R_i")
          + r"=0\ \forall i,j",
    method="exact rational arithmetic on the antipodal path 1-2-3",
    check=check_all_pairs, replayers=_REPLAY, mutants=(_NO_FLIP,))
DEFINITION = Claim(
    id="definition.synchronization", source="finding", group="theorems", equation="Sec. 3",
    statement="the paper's definition of synchronization, skew_vee(R_j^T R_i) -> 0 for all i, j, means R_j^T R_i -> I "
              "(the attitudes agree)",
    latex=skew_vee(r"R_j^\top R_i") + r"\to 0\ \Rightarrow\ R_j^\top R_i\to I",
    method="exact rational arithmetic (a half turn) + sympy zero set of skew_vee",
    check=check_definition, requires=(_ZERO_SET,), replayers=_REPLAY,
    mutants=(Mutant("the two bodies aligned", {"half_turn": False}, expect=("holds-on-samples",),
                    why="R_2 = I: skew_vee = 0 and the pair is aligned, so nothing is refuted"),))

CLAIMS = (THEOREM1, GENERIC, ALL_PAIRS, DEFINITION)
