r"""The model identities (3), (4), the trace identities and the algebraic proof steps (15)-(28): one
:class:`Claim` spec per claim, its check and its replayers.

* ``model.eq3``, ``model.eq4``, ``model.trace_kinetic``, ``model.trace_hat``, ``proof.eq15``, ``proof.eq17``,
  ``proof.eq25``, ``proof.eq26`` (paper): proved by sympy (:mod:`attsync_verify.analysis.symbolic`), with
  numeric samples within rounding (cases of kind ``algebraic-identity``, :mod:`.algebraic`).
* ``proof.eq27`` (paper) and its reading d: proved (sympy term identity + (26)); reading c, the print read
  literally, is violated exactly on the twisted ring:4 (kind ``exact-eq27``). A reading stays only where its
  statement says why the print admits it: the extracted (27) is the glyph sequence
  ``tr[R_l^T R_i + R_i^T R_l - R_l^T R_i + R_i^T R_l R_j^T R_i]`` with one parenthesis pair detached from its place,
  so the readings are the places of that pair (around the second ``R_l^T R_i + R_i^T R_l``: the paper's reading a;
  around the whole second group, ``J`` included: d; around the first group or nowhere: c). The factor order is
  printed, so "J S" (the former reading b) is not a reading; the sums of (25) are printed, so reading (25) term by
  term (the former ``proof.eq25.reading_b``) is not one either.
* ``proof.eq24.tree`` (paper): proved for every tree by induction on leaf removal (sympy steps), with the exact
  rank on every non-isomorphic tree up to 10 nodes as the companion ``proof.eq24.tree.enumerated`` (kind
  ``exact-incidence-rank``); ``proof.eq28`` (paper): proved by a sympy term inequality with (27) and (26);
  ``proof.eq28.conclusion``: proved under Theorem 2's hypothesis, which it states (without it the exact
  antipodal trees and twisted ring:4 refute it: kind ``exact-eq28-conclusion``).

Every check is ``check_*(budget, *, <replaceable part>=<paper's>)``; the specs' mutants feed a wrong part (a
flipped sign, a missing factor, one direction per edge, lambda_max, graphs with cycles) and see ``violated``.
Random streams are the claims' own (``budget.rng(claim id)``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from fractions import Fraction
from types import MappingProxyType
from typing import Any

import numpy as np

from ...analysis import exact
from ...analysis import lemmas as L
from ...analysis.sampling import draw_configuration, draw_rotations, draw_unit_vectors
from ...core import so3
from ...core.network import network_from
from ...errors import ConfigError
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.symbolic import ProofRecord
from ..notation import J_JI, S_IL, SUM_IJ, SUM_ILJ, SV, TR, skew_vee
from .algebraic import (
    KIND,
    AlgebraicCase,
    Eq25Parts,
    algebraic_result,
    case_from_json,
    case_json,
    cases_sampling,
    guarded,
    option,
    replay_algebraic,
    sweep,
)

__all__ = ["CLAIMS", "EQ3", "EQ4", "TRACE_KINETIC", "TRACE_HAT", "EQ15", "EQ17", "EQ24_TREE", "EQ24_TREES_EXACT",
           "EQ25", "EQ26", "EQ27", "EQ27_C", "EQ27_D", "EQ28", "EQ28_CONCLUSION", "GraphConfig", "ExactConfiguration",
           "Eq27Case", "exact_equilibria", "replay_exact_eq27", "replay_incidence_rank", "replay_eq28_conclusion",
           "check_eq3", "check_eq4", "check_trace_kinetic", "check_trace_hat", "check_eq15", "check_eq17",
           "check_eq24", "check_tree_ranks", "check_eq25", "check_eq26", "check_eq27", "check_eq27_reading_c",
           "check_eq27_reading_d", "check_eq28", "check_eq28_conclusion"]

EQ27_KIND = "exact-eq27"


def _rv(R: np.ndarray) -> list:
    return so3.log(R).tolist()


# ============================================================================ model identities
def check_eq3(budget: Budget, *, symbolic_model_eq3: ProofRecord, w_rel: str = "paper") -> ClaimResult:
    rng = budget.rng(EQ3.id)
    cases = [AlgebraicCase(claim=EQ3.id, variant=w_rel, R=_rv(draw_rotations(rng, (2,))),
                           w=rng.uniform(-3, 3, (2, 3)).tolist()) for _ in range(budget.samples)]
    return algebraic_result(EQ3, budget, sweep(cases), proofs=(symbolic_model_eq3,),
                            strategy="Haar+edge rotations, |w_k| <= 3")


def check_eq4(budget: Budget, *, symbolic_model_eq4: ProofRecord, variant: str = "paper") -> ClaimResult:
    rng = budget.rng(EQ4.id)
    cases = [AlgebraicCase(claim=EQ4.id, variant=variant,
                           R=(draw_unit_vectors(rng, (1,)) * rng.uniform(0, np.pi)).tolist())
             for _ in range(budget.samples)]
    return algebraic_result(EQ4, budget, sweep(cases, shrink_keys=("R",)), proofs=(symbolic_model_eq4,),
                            strategy="axis uniform, angle uniform in [0, pi]")


def check_trace_kinetic(budget: Budget, *, symbolic_model_trace_kinetic: ProofRecord,
                        variant: str = "paper") -> ClaimResult:
    rng = budget.rng(TRACE_KINETIC.id)
    cases = [AlgebraicCase(claim=TRACE_KINETIC.id, variant=variant, R=_rv(draw_rotations(rng, (1,))),
                           w=rng.uniform(-3, 3, (1, 3)).tolist()) for _ in range(budget.samples)]
    return algebraic_result(TRACE_KINETIC, budget, sweep(cases), proofs=(symbolic_model_trace_kinetic,),
                            strategy="Haar+edge rotations")


def check_trace_hat(budget: Budget, *, symbolic_model_trace_hat: ProofRecord, variant: str = "paper") -> ClaimResult:
    rng = budget.rng(TRACE_HAT.id)
    cases = [AlgebraicCase(claim=TRACE_HAT.id, variant=variant, R=[[0.0, 0.0, 0.0]],
                           A=rng.uniform(-2, 2, (3, 3)).tolist(), w=rng.uniform(-3, 3, (1, 3)).tolist())
             for _ in range(budget.samples)]
    return algebraic_result(TRACE_HAT, budget, sweep(cases, shrink_keys=("A", "w")),
                            proofs=(symbolic_model_trace_hat,),
                            strategy="A uniform in [-2, 2]^9 (any 3x3)")


def check_eq17(budget: Budget, *, symbolic_proof_eq17: ProofRecord, variant: str = "paper") -> ClaimResult:
    rng = budget.rng(EQ17.id)
    cases = [AlgebraicCase(claim=EQ17.id, variant=variant, R=_rv(draw_rotations(rng, (3,))),
                           w=rng.uniform(-3, 3, (1, 3)).tolist()) for _ in range(budget.samples)]
    return algebraic_result(EQ17, budget, sweep(cases), proofs=(symbolic_proof_eq17,),
                            strategy="R_i, R_j, R_j(t-T) Haar+edge rotations")


# ============================================================================ graph configurations
#: the sampled families of configurations: Haar+edge rotations (Theorem 2's assumption mostly fails), a cone of
#: half-angle < pi/4 (it holds), equilibria of (24) (antipodal trees, twisted rings, synchronized)
CONFIG_KINDS = ("haar", "cone", "equilibrium")
#: the names of the equilibria of (24) among the sampled configurations
EQUILIBRIA = ("antipodal-tree", "twisted-ring", "synchronized")


@dataclass(frozen=True)
class GraphConfig:
    """A sampled connected graph (``n`` nodes, 1-based ``edges``) with attitudes (rotation vectors ``R``),
    velocities ``w`` and the name of its family (``config``)."""

    n: int
    edges: list
    R: list
    config: str
    w: list


def _configs(rng: np.random.Generator, samples: int, *, trees_only: bool = False,
             kinds: tuple[str, ...] = CONFIG_KINDS) -> list[GraphConfig]:
    """Random connected graphs (trees and cyclic) with configurations, the families of ``kinds`` in turn
    (:func:`attsync_verify.analysis.sampling.draw_configuration`)."""
    out = []
    for k in range(samples):
        net, R, name = draw_configuration(rng, kinds[k % len(kinds)], trees_only=trees_only, variant=k // len(kinds))
        out.append(GraphConfig(n=net.n, edges=net.edge_labels(), R=_rv(R), config=name,
                               w=rng.uniform(-3, 3, (net.n, 3)).tolist()))
    return out


def _on_graph(claim: Claim, cfg: GraphConfig, **part: Any) -> AlgebraicCase:
    return AlgebraicCase(claim=claim.id, **part, **asdict(cfg))


def check_eq15(budget: Budget, *, symbolic_proof_eq15_edge: ProofRecord, pairs: str = "undirected") -> ClaimResult:
    cfgs = _configs(budget.rng(EQ15.id), budget.samples, kinds=("haar", "cone"))
    return algebraic_result(EQ15, budget, sweep([_on_graph(EQ15, c, pairs=pairs) for c in cfgs]),
                            proofs=(symbolic_proof_eq15_edge,),
                            strategy="random trees and graphs with 0-3 independent cycles; Haar+edge and cone "
                                     "rotations")


def check_eq26(budget: Budget, *, symbolic_proof_eq26_reindex: ProofRecord, pairs: str = "undirected") -> ClaimResult:
    cases = [_on_graph(EQ26, c, pairs=pairs) for c in _configs(budget.rng(EQ26.id), budget.samples)]
    return algebraic_result(EQ26, budget, sweep(cases), proofs=(symbolic_proof_eq26_reindex,),
                            strategy="random connected graphs; Haar, cone and equilibrium configurations",
                            note="sympy re-indexes the double sum over a symbolic number of nodes with a symmetric "
                                 "adjacency matrix: every undirected graph, any matrices.")


def check_eq25(budget: Budget, *, symbolic_proof_eq25_middle: ProofRecord,
               symbolic_proof_eq25_term_corrected: ProofRecord, symbolic_proof_eq26_reindex: ProofRecord,
               pairs: str = "undirected") -> ClaimResult:
    cases = [_on_graph(EQ25, c, pairs=pairs) for c in _configs(budget.rng(EQ25.id), budget.samples)]
    res = algebraic_result(EQ25, budget, sweep(cases),
                           proofs=(symbolic_proof_eq25_middle, symbolic_proof_eq25_term_corrected,
                                   symbolic_proof_eq26_reindex),
                           strategy="random connected graphs; Haar, cone and (24)-equilibria",
                           note="The last equality holds only after summing over the graph (it uses (26), which the "
                                "paper states after (25)); '= 0' is (24) substituted.")
    if res.verdict == "violated":
        return res
    eq = [c for c in cases if c.config in EQUILIBRIA]
    zero = max((abs(float(Eq25Parts.of(c.rotations(), L.ordered_pairs(c.network())).lhs)) for c in eq), default=0.0)
    return replace(res, details={**res.details, "max_abs_lhs_on_equilibria": zero})


# ============================================================================ (27) and its readings
@dataclass(frozen=True)
class ExactConfiguration:
    """An exact configuration: rational rotations ``R`` on 0-based ``edges``."""

    name: str
    R: list
    edges: list


def exact_equilibria() -> list[ExactConfiguration]:
    """Exact (24)-equilibria: antipodal trees (half turns about rational axes) and the twisted ring:4."""
    eye = exact.identity()
    Hx, Hu, Hz = exact.half_turn((1, 0, 0)), exact.half_turn((1, 1, 0)), exact.half_turn((0, 0, 1))
    Rz = exact.axis_turn((0, 0, 1), 0, 1)
    ring = [eye, Rz, exact.matmul(Rz, Rz), exact.matmul(exact.matmul(Rz, Rz), Rz)]
    return [ExactConfiguration("antipodal path 1-2-3", [eye, Hx, exact.matmul(Hx, Hu)], [(0, 1), (1, 2)]),
            ExactConfiguration("antipodal star 1-(2,3,4)", [eye, Hx, Hu, Hz], [(0, 1), (0, 2), (0, 3)]),
            ExactConfiguration("twisted ring:4", ring, [(0, 1), (1, 2), (2, 3), (0, 3)])]


@dataclass(frozen=True)
class Eq27Case:
    """(27) under ``reading`` on an exact configuration: rational rotations ``R`` (strings) on 1-based
    ``edges``, and the exact value of the sum (a string)."""

    R: list
    edges: list
    reading: str
    claim: str | None = None
    configuration: str | None = None
    value: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"kind": EQ27_KIND, **case_json(self)}


def _exact_eq27(claim: Claim, reading: str) -> Eq27Case | None:
    """The first exact (24)-equilibrium on which (27) under ``reading`` does not vanish (None if none)."""
    for cfg in exact_equilibria():
        val = exact.eq27_sum(cfg.R, cfg.edges, reading)
        if val != 0:
            return Eq27Case(claim=claim.id, reading=reading, configuration=cfg.name,
                            R=[exact.as_strings(r) for r in cfg.R], edges=[[a + 1, b + 1] for a, b in cfg.edges],
                            value=str(val))
    return None


def replay_exact_eq27(data: dict) -> dict:
    """Re-run a saved ``exact-eq27`` case: is it an exact equilibrium of (24), and the exact value of (27)."""
    try:
        case = case_from_json(Eq27Case, data)
        R = [exact.matrix(r) for r in case.R]
        e0 = [(int(a) - 1, int(b) - 1) for a, b in case.edges]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{EQ27_KIND} case: missing or malformed field {exc}") from None
    if not all(exact.is_rotation(r) for r in R):
        raise ConfigError(f"{EQ27_KIND} case: an attitude is not exactly a rotation")
    sums = [exact.zero_vector() for _ in R]
    for a, b in e0:
        sums[a] = exact.add(sums[a], exact.skew_vee(exact.matmul(exact.transpose(R[b]), R[a])))
        sums[b] = exact.add(sums[b], exact.skew_vee(exact.matmul(exact.transpose(R[a]), R[b])))
    val = exact.eq27_sum(R, e0, case.reading)
    return {"claim": case.claim, "reading": case.reading,
            "is_eq24_equilibrium": all(v == exact.zero_vector() for v in sums), "value": str(val),
            "violated": val != 0, "certificate": "exact"}


#: the sympy proofs of (27) per reading (reading c has none: it does not vanish)
EQ27_PROOFS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "a": ("proof.eq27.a_term", "proof.eq26.reindex"),
    "d": ("proof.eq27.d_term", "proof.eq26.reindex")})


def _check_eq27(claim: Claim, budget: Budget, reading: str, proofs: tuple[ProofRecord, ...] = ()) -> ClaimResult:
    """(27) under ``reading``: (i) equals the left side of (25) on every configuration, (ii) vanishes on the
    equilibria of (24) (sampled, and the exact ones of :func:`exact_equilibria`). ``proofs``: the sympy records
    the claim declares; the reading's (:data:`EQ27_PROOFS`) must be among them."""
    words = option(L.EQ27_READINGS, reading, "reading of (27)")
    given = {p.name: p for p in proofs}
    missing = [name for name in EQ27_PROOFS.get(reading, ()) if name not in given]
    if missing:
        raise ConfigError(f"reading {reading} of (27) needs the sympy proofs {missing}; {claim.id} declares "
                          f"{sorted(given)}")
    cfgs = _configs(budget.rng(claim.id), budget.samples)
    on_eq = [_on_graph(EQ27, c, reading=reading, requires_eq24=True) for c in cfgs if c.config in EQUILIBRIA]
    general = [_on_graph(EQ27, c, reading=reading, compare="eq25") for c in cfgs]
    s0 = sweep(on_eq)
    r0 = algebraic_result(claim, budget, s0, strategy="(24)-equilibria: antipodal trees, twisted rings, synchronized")
    r1 = algebraic_result(claim, budget, sweep(general), strategy="Haar, cone and equilibrium configurations")
    found = _exact_eq27(claim, reading)
    zero_ok, equal_ok = s0.counterexample is None and found is None, r1.verdict != "violated"
    details: dict[str, Any] = {"vanishes_on_equilibria": zero_ok, "equals_lhs_of_25": equal_ok, "reading": words,
                               "exact_equilibria_checked": [c.name for c in exact_equilibria()]}
    if found is not None:
        return claim.result("violated", samples=len(on_eq) + len(exact_equilibria()), seed=budget.seed,
                            worst_margin=-abs(float(Fraction(str(found.value)))), tolerance=0.0,
                            counterexample=found.to_json(), certificate="exact",
                            details={**details, "sampled_equilibria": r0.message},
                            message=f"exact: on the {found.configuration} (an exact equilibrium of (24): every node "
                                    f"sum is 0) reading {reading} sums to {found.value}, not 0")
    if s0.counterexample is not None:
        return claim.result("violated", samples=len(on_eq), seed=budget.seed, worst_margin=r0.worst_margin,
                            tolerance=r0.tolerance, counterexample=r0.counterexample, details=details,
                            certificate="numerical",
                            message=f"does not vanish on a (24)-equilibrium ({s0.counterexample.config}): {r0.message}")
    sym = {name: given[name] for name in EQ27_PROOFS.get(reading, ())}
    details["symbolic"] = {name: rec.as_json() for name, rec in sym.items()}
    verdict = "proved" if sym and all(s.proved for s in sym.values()) else "holds-on-samples"
    if verdict == "holds-on-samples":
        details.update(cases_sampling(general))
    if equal_ok:
        return claim.result(verdict, samples=len(general), seed=budget.seed,
                            worst_margin=min(r0.worst_margin or 0.0, r1.worst_margin or 0.0), tolerance=r1.tolerance,
                            details=details,
                            message="equals the left side of (25) on every configuration (sympy term identity + (26)), "
                                    "hence = 0 wherever (24) holds")
    return claim.result(verdict, samples=len(general), seed=budget.seed, worst_margin=r0.worst_margin,
                        tolerance=r0.tolerance, details={**details, "not_eq25": r1.counterexample},
                        message="vanishes identically (sympy: the bracket is tr(R_l^T R_i) - tr(R_l^T R_j), zero "
                                "after (26)) but is NOT the left side of (25) (counterexample attached): vacuous, (28) "
                                "cannot follow from it")


def check_eq27(budget: Budget, *, symbolic_proof_eq27_a_term: ProofRecord, symbolic_proof_eq26_reindex: ProofRecord,
               reading: str = "a") -> ClaimResult:
    return _check_eq27(EQ27, budget, reading, (symbolic_proof_eq27_a_term, symbolic_proof_eq26_reindex))


def check_eq27_reading_c(budget: Budget, *, reading: str = "c") -> ClaimResult:
    return _check_eq27(EQ27_C, budget, reading)


def check_eq27_reading_d(budget: Budget, *, symbolic_proof_eq27_d_term: ProofRecord,
                         symbolic_proof_eq26_reindex: ProofRecord, reading: str = "d") -> ClaimResult:
    return _check_eq27(EQ27_D, budget, reading, (symbolic_proof_eq27_d_term, symbolic_proof_eq26_reindex))


# ============================================================================ (24) on trees, (28)
def check_eq24(budget: Budget, *, symbolic_proof_eq24_tree_induction: ProofRecord,
               graphs: str = "trees") -> ClaimResult:
    """On a tree, (24) forces every skew_vee(R_j^T R_i) = 0: node sums are (B kron I) x with B the incidence
    matrix, of full column rank on every tree (the induction by leaf removal of
    :mod:`attsync_verify.analysis.symbolic.trees`, the evidence ``symbolic_proof_eq24_tree_induction``), so
    ``proved``; the samples check |x| <= |sums| / sigma_min(B) in floats beside it. ``graphs="any"`` (a MUTANT:
    graphs with cycles) re-runs the induction with one cycle, whose leaf step fails, and the samples find a
    twisted ring."""
    trees_only = option({"trees": True, "any": False}, graphs, "graphs")
    cases, sig = [], []
    for c in _configs(budget.rng(EQ24_TREE.id), budget.samples, trees_only=trees_only):
        net = network_from(c.edges, n=c.n)
        s = np.linalg.svd(L.incidence(net), compute_uv=False)
        smin = float(s[-1]) if net.n_edges <= net.n else 0.0
        sig.append(smin)
        bound = 1.0 / smin if smin > 1e-12 else 0.0   # cyclic: no bound, so the implication is tested at equality
        cases.append(_on_graph(EQ24_TREE, c, bound=bound))
    proof = symbolic_proof_eq24_tree_induction
    if not trees_only:
        from ...analysis.symbolic.trees import tree_induction  # sympy: only when the mutant runs

        proof = ProofRecord.from_record(proof.name, tree_induction(cycles=1))
    res = algebraic_result(EQ24_TREE, budget, sweep(cases), proofs=(proof,),
                           strategy=f"{graphs}: Haar, cone and (24)-equilibria",
                           details={"min_sigma_incidence": min(sig)},
                           note="Induction by leaf removal on every tree (proof.eq24.tree_induction); the exact "
                                "rank on every tree up to 10 nodes is proof.eq24.tree.enumerated. Antipodal trees "
                                "(angle pi) satisfy the conclusion unsynchronized; the limit (22)->(24) is analysis, "
                                "checked by the simulation claims, not here.",
                           holds_message="on trees |skew_vee| <= |node sums| / sigma_min(incidence) on every sample "
                                         "(the induction did not check: not proved)")
    return res


#: the counterexample kind of the exact incidence-rank companion
RANK_KIND = "exact-incidence-rank"


def replay_incidence_rank(data: dict) -> dict:
    """Re-run a saved ``exact-incidence-rank`` case: the exact rank of the graph's incidence matrix against its
    number of edges (plain data)."""
    from ...analysis.symbolic.trees import incidence_rank

    try:
        n = int(data["n"])
        edges = [(int(a) - 1, int(b) - 1) for a, b in data["edges"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{RANK_KIND} case: missing or malformed field {exc}") from None
    rank = incidence_rank(n, edges)
    return {"claim": data.get("claim"), "n": n, "edges": len(edges), "rank": rank, "violated": rank != len(edges),
            "certificate": "exact"}


def check_tree_ranks(budget: Budget, *, extra_edge: bool = False) -> ClaimResult:
    """The incidence matrix of every non-isomorphic tree on 2..10 nodes has full column rank n - 1, in exact
    rational arithmetic. ``extra_edge`` (a MUTANT) closes a cycle in each tree: the rank falls below the edge
    count (violated, exact)."""
    from ...analysis.symbolic.trees import tree_ranks  # exact elimination; networkx enumerates the trees

    claim = EQ24_TREES_EXACT
    out = tree_ranks(max_nodes=10, extra_edge=extra_edge)
    details = {"trees_per_size": {str(k): v for k, v in out["counts"].items()}, "checked": out["checked"]}
    bad = out["first_failure"]
    if bad is not None:
        return claim.result("violated", samples=out["checked"], seed=budget.seed, certificate="exact",
                            worst_margin=float(bad["rank"] - bad["columns"]), tolerance=0.0, details=details,
                            counterexample={"kind": RANK_KIND, "claim": claim.id, **bad},
                            message=f"exact: the graph on {bad['n']} nodes with edges {bad['edges']} has incidence "
                                    f"rank {bad['rank']} < {bad['columns']} edges")
    return claim.result("proved", samples=out["checked"], seed=budget.seed, worst_margin=0.0, tolerance=0.0,
                        details=details,
                        message=f"exact rank n - 1 on all {out['checked']} non-isomorphic trees with 2..10 nodes "
                                f"(networkx.nonisomorphic_trees: {', '.join(map(str, out['counts'].values()))} per "
                                "size; a relabelling permutes rows and columns, so every labelled tree is covered)")


#: the sympy records behind (28): the term inequality, and (27) reading a with (26) (which make the sum of the
#: terms the left side of (25))
EQ28_PROOFS = ("proof.eq28.term", "proof.eq27.a_term", "proof.eq26.reindex")


def check_eq28(budget: Budget, *, symbolic_proof_eq28_term: ProofRecord, symbolic_proof_eq27_a_term: ProofRecord,
               symbolic_proof_eq26_reindex: ProofRecord, eigenvalue: str = "min",
               coefficient: float = 0.25) -> ClaimResult:
    """(28): ``proved`` by the sympy term inequality ``tr(S (I - J)) - lambda_min(S) tr(I - J) = 8 |u x v|^2/(|q|^2
    |p|^2) >= 0`` summed over (i, l, j), with (27) reading a and (26) making the sum of ``(1/4) tr(S - S J)`` the
    left side; the samples evaluate both sides in floats beside it. ``eigenvalue="max"`` (a MUTANT) re-runs the
    term identity with lambda_max, which fails, and the samples find a violation."""
    cfgs = _configs(budget.rng(EQ28.id), budget.samples)
    cases = [_on_graph(EQ28, c, eigenvalue=eigenvalue, coefficient=coefficient) for c in cfgs]
    holds: list[float] = []      # lhs - rhs where Theorem 2's assumption holds
    fails: list[float] = []      # ... and where it fails
    for c in cases:
        R = c.rotations()
        lhs, rhs, _ = L.eq28_sides(R, L.ordered_pairs(c.network()), eigenvalue=eigenvalue, coefficient=coefficient)
        (holds if L.theorem2_margin(R) > 0 else fails).append(float(lhs - rhs))
    margins = {"assumption holds": holds, "assumption fails": fails}
    term = symbolic_proof_eq28_term
    if eigenvalue != "min":
        from ...analysis.symbolic.steps import eq28_term  # sympy: only when the mutant runs

        term = ProofRecord.from_record(term.name, eq28_term(eigenvalue=eigenvalue))
    proofs = (term, symbolic_proof_eq27_a_term, symbolic_proof_eq26_reindex) if coefficient == 0.25 else ()
    return algebraic_result(EQ28, budget, sweep(cases), proofs=proofs,
                            strategy="random connected graphs; Haar, cone, equilibria",
                            details={"lhs_minus_rhs_min": {k: (min(v) if v else None) for k, v in margins.items()},
                                     "counts": {k: len(v) for k, v in margins.items()}},
                            note=f"Every graph and configuration: each term tr(S (I - J)) >= lambda_min(S) tr(I - J) "
                                 f"(S - lambda_min I = 4 u u^T/|q|^2 is PSD and sym(I - J) too); {len(fails)} of the "
                                 "samples violate Theorem 2's assumption, which (28) does not need",
                            holds_message=f"holds on {len(cfgs)} configurations, including {len(fails)} that "
                                          "violate Theorem 2's assumption (the symbolic term inequality did not check: "
                                          "not proved)")


#: the counterexample kind of (28)'s conclusion without Theorem 2's hypothesis
EQ28C_KIND = "exact-eq28-conclusion"


def _exact_gaps(cfg_R: list, edges: list) -> tuple[bool, list[Fraction], bool]:
    """(every node sum of (24) is exactly 0, the exact tr(I - R_j^T R_i) per edge, Theorem 2's hypothesis holds
    exactly: every pair's relative angle below 90 deg, i.e. tr(R_l^T R_i) > 1)."""
    sums = [exact.zero_vector() for _ in cfg_R]
    for a, b in edges:
        sums[a] = exact.add(sums[a], exact.skew_vee(exact.matmul(exact.transpose(cfg_R[b]), cfg_R[a])))
        sums[b] = exact.add(sums[b], exact.skew_vee(exact.matmul(exact.transpose(cfg_R[a]), cfg_R[b])))
    gaps = [3 - exact.trace(exact.matmul(exact.transpose(cfg_R[b]), cfg_R[a])) for a, b in edges]
    # R + R^T > 0 iff the angle is below 90 deg iff cos theta > 0 iff tr R > 1
    hyp = all(exact.trace(exact.matmul(exact.transpose(Rl), Ri)) > 1 for Ri in cfg_R for Rl in cfg_R)
    return all(v == exact.zero_vector() for v in sums), gaps, hyp


def replay_eq28_conclusion(data: dict) -> dict:
    """Re-run a saved ``exact-eq28-conclusion`` case: is it an exact (24)-equilibrium, does it meet Theorem 2's
    hypothesis, and its exact edge gaps tr(I - R_j^T R_i)."""
    try:
        R = [exact.matrix(r) for r in data["R"]]
        e0 = [(int(a) - 1, int(b) - 1) for a, b in data["edges"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{EQ28C_KIND} case: missing or malformed field {exc}") from None
    if not all(exact.is_rotation(r) for r in R):
        raise ConfigError(f"{EQ28C_KIND} case: an attitude is not exactly a rotation")
    eq, gaps, hyp = _exact_gaps(R, e0)
    return {"claim": data.get("claim"), "is_eq24_equilibrium": eq, "hypothesis_holds": hyp,
            "edge_gaps": [str(g) for g in gaps], "violated": eq and any(g != 0 for g in gaps) and (
                hyp or not data.get("with_hypothesis", True)), "certificate": "exact"}


def check_eq28_conclusion(budget: Budget, *, symbolic_proof_eq28_term: ProofRecord,
                          symbolic_proof_eq27_a_term: ProofRecord, symbolic_proof_eq26_reindex: ProofRecord,
                          hypothesis: bool = True) -> ClaimResult:
    """Under Theorem 2's hypothesis (every R_l^T R_i + R_i^T R_l > 0), (24) and (28) give tr(I - R_j^T R_i) = 0 on
    every edge: at (24) the left side of (28) is 0, each lambda_min > 0 and each tr(I - R_j^T R_i) = 2(1 - cos
    theta) >= 0, so every term vanishes. ``proved`` when (28)'s records are; the sampled equilibria agree (one
    meeting the hypothesis but not synchronized would make it violated). ``hypothesis=False`` (a MUTANT: the
    statement without its hypothesis) is refuted exactly by the antipodal trees and the twisted ring:4."""
    claim = EQ28_CONCLUSION
    cfgs = _configs(budget.rng(claim.id), budget.samples, kinds=("equilibrium",))
    holds: list[tuple[float, GraphConfig]] = []
    breaks: list[tuple[float, GraphConfig]] = []
    for c in cfgs:
        case = _on_graph(claim, c)
        R, (src, dst) = case.rotations(), L.ordered_pairs(case.network())
        gap = float(np.max(3.0 - np.trace(np.swapaxes(R[dst], -1, -2) @ R[src], axis1=-2, axis2=-1)))
        (holds if L.theorem2_margin(R) > 1e-9 else breaks).append((gap, c))
    worst = max((g for g, _ in holds), default=0.0)

    def saved(c: GraphConfig) -> dict:
        return {"kind": KIND, **_on_graph(claim, c).to_json()}

    exact_cases: list[dict[str, Any]] = []
    for cfg in exact_equilibria():
        eq, gaps, hyp = _exact_gaps(cfg.R, cfg.edges)
        exact_cases.append({"kind": EQ28C_KIND, "claim": claim.id, "configuration": cfg.name, "with_hypothesis":
                            hypothesis, "R": [exact.as_strings(r) for r in cfg.R],
                            "edges": [[a + 1, b + 1] for a, b in cfg.edges], "is_eq24_equilibrium": eq,
                            "hypothesis_holds": hyp, "max_edge_gap": str(max(gaps))})
    refuting = [x for x in exact_cases if x["is_eq24_equilibrium"] and x["max_edge_gap"] != "0"
                and (x["hypothesis_holds"] or not hypothesis)]
    details = {"assumption_holds": len(holds), "assumption_fails": len(breaks),
               "exact_equilibria_without_hypothesis": [x["configuration"] for x in exact_cases
                                                       if not x["hypothesis_holds"]],
               "max_edge_trace_gap_without_assumption": max((g for g, _ in breaks), default=None)}
    if refuting:
        ce = refuting[0]
        return claim.result("violated", samples=len(cfgs) + len(exact_cases), seed=budget.seed, certificate="exact",
                            worst_margin=-float(Fraction(str(ce["max_edge_gap"]))), tolerance=0.0, counterexample=ce,
                            details=details,
                            message=f"exact: the {ce['configuration']} is an exact equilibrium of (24) (every node sum "
                                    f"0) with an edge gap tr(I - R_j^T R_i) = {ce['max_edge_gap']}"
                                    + ("" if hypothesis else "; without Theorem 2's hypothesis the conclusion fails"))
    if worst > 1e-9:
        return claim.result("violated", samples=len(cfgs), seed=budget.seed, worst_margin=1e-9 - worst, tolerance=1e-9,
                            certificate="numerical", counterexample=saved(max(holds, key=lambda x: x[0])[1]),
                            details=details, message="an equilibrium satisfying the hypothesis is not synchronized")
    recs = (symbolic_proof_eq28_term, symbolic_proof_eq27_a_term, symbolic_proof_eq26_reindex)
    details["symbolic"] = {r.name: r.as_json() for r in recs}
    ring = next((c for _, c in breaks if c.config == "twisted-ring"), None)
    details["twisted_ring_example"] = None if ring is None else saved(ring)
    verdict = "proved" if all(r.proved for r in recs) else "holds-on-samples"
    if verdict == "holds-on-samples":
        details["sampling_kind"] = "random"      # independent draws of the equilibrium family
    return claim.result(verdict, samples=len(cfgs), seed=budget.seed, worst_margin=1e-9 - worst, tolerance=1e-9,
                        details=details,
                        message=f"under Theorem 2's hypothesis: at (24) the left side of (28) is 0, and (28) "
                                f"(sympy, {'proved' if verdict == 'proved' else 'NOT proved'}) bounds it below by a "
                                "sum of terms lambda_min(R_l^T R_i + R_i^T R_l) tr(I - R_j^T R_i) >= 0 with "
                                "lambda_min > 0, so every tr(I - R_j^T R_i) = 0; on "
                                f"{len(holds)} sampled equilibria meeting it every gap is 0. The hypothesis is "
                                f"needed: {len(breaks)} sampled equilibria without it (antipodal trees, twisted "
                                "rings) and the exact antipodal trees and twisted ring:4 are not synchronized")


# ============================================================================ the claims
_ALGEBRAIC = MappingProxyType({KIND: guarded(KIND, replay_algebraic)})
_EXACT_27 = MappingProxyType({EQ27_KIND: guarded(EQ27_KIND, replay_exact_eq27), KIND: _ALGEBRAIC[KIND]})
_METHOD_SYM = "sympy (quaternion-parametrised rotations, exact polynomial reduction) + numeric samples"
_SV_LI_T = SV + r"(R_l^\top R_i)^{\vee\top}"      # skew_vee(R_l^T R_i)^T
_SV_JI = skew_vee(r"R_j^\top R_i")
_DIRECTED = Mutant("one direction per edge", {"pairs": "directed"}, expect=("violated",),
                   why="the double sums run over each edge once (a directed graph), not over both ordered pairs")
_LITERAL_27 = Mutant("the print read literally (reading c)", {"reading": "c"}, expect=("violated",),
                     why="the bracket without its parentheses (one sign flipped) does not vanish on the exact "
                         "twisted ring:4")
_EQ27_STATEMENT = "(1/4) sum sum sum tr[(R_l^T R_i + R_i^T R_l) - (R_l^T R_i + R_i^T R_l) R_j^T R_i] = 0"

EQ3 = Claim(
    id="model.eq3", source="paper", group="proof-steps", equation="(3)",
    statement="d/dt (R_j^T R_i) = R_j^T R_i S(w_i - R_i^T R_j w_j)",
    latex=r"\frac{\text{d}}{\text{d}t}\left(R_j^\top R_i\right)=R_j^\top R_i\,S\!\left(\omega_i-R_i^\top R_j\,"
          r"\omega_j\right)",
    method=_METHOD_SYM, check=check_eq3, requires=("symbolic_model_eq3",), replayers=_ALGEBRAIC,
    mutants=(Mutant("the sign of w_ij flipped", {"w_rel": "flipped_w_ij"}, expect=("violated",),
                    why="S(w_i + R_i^T R_j w_j) in place of S(w_i - R_i^T R_j w_j)"),))
EQ4 = Claim(
    id="model.eq4", source="paper", group="proof-steps", equation="(4)",
    statement="skew(R_j^T R_i) = (R_j^T R_i - R_i^T R_j)/2, and skew_vee(R) = sin(theta) n",
    latex=SV + r"(R_j^\top R_i)=\tfrac{1}{2}\left(R_j^\top R_i-R_i^\top R_j\right),\quad " + skew_vee("R")
          + r"=\sin\theta\,n",
    method="sympy (generic matrices; Rodrigues) + numeric samples", check=check_eq4, requires=("symbolic_model_eq4",),
    replayers=_ALGEBRAIC,
    mutants=(Mutant("theta for sin(theta)", {"variant": "angle_for_sine"}, expect=("violated",),
                    why="skew_vee(R) = theta n: the angle in place of its sine"),))
TRACE_KINETIC = Claim(
    id="model.trace_kinetic", source="paper", group="proof-steps", equation="(18)",
    statement="tr(dR/dt^T dR/dt) = 2 w^T w for dR/dt = R S(w)",
    latex=TR + r"\left(\dot R^\top \dot R\right)=2\,\omega^\top\omega\quad\text{for }\dot R=R\,S(\omega)",
    method=_METHOD_SYM, check=check_trace_kinetic, requires=("symbolic_model_trace_kinetic",), replayers=_ALGEBRAIC,
    mutants=(Mutant("factor 1 for 2", {"variant": "factor1"}, expect=("violated",), why="w^T w in place of 2 w^T w"),))
TRACE_HAT = Claim(
    id="model.trace_hat", source="paper", group="proof-steps", equation="(17)",
    statement="tr(A S(w)) = -2 skew_vee(A)^T w for any 3x3 A",
    latex=TR + r"\left(A\,S(\omega)\right)=-2\," + SV + r"(A)^{\vee\top}\omega\quad\text{for every }"
          r"A\in\mathbb{R}^{3\times 3}",
    method="sympy (generic A) + numeric samples", check=check_trace_hat, requires=("symbolic_model_trace_hat",),
    replayers=_ALGEBRAIC,
    mutants=(Mutant("the sign flipped", {"variant": "sign"}, expect=("violated",), why="+2 in place of -2"),))
EQ15 = Claim(
    id="proof.eq15", source="paper", group="proof-steps", equation="(15)",
    statement="1/2 sum_i sum_j (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i) = sum_i sum_j w_i^T skew_vee(R_j^T R_i)",
    latex=r"\frac{1}{2}" + SUM_IJ + r"\left(\omega_i-R_i^\top R_j\omega_j\right)^\top" + _SV_JI + "=" + SUM_IJ
          + r"\omega_i^\top" + _SV_JI,
    method="sympy per edge (both orientations) + random trees and cyclic graphs", check=check_eq15,
    requires=("symbolic_proof_eq15_edge",), replayers=_ALGEBRAIC, mutants=(_DIRECTED,))
EQ17 = Claim(
    id="proof.eq17", source="paper", group="proof-steps", equation="(17)",
    statement="X_ij = -(1/2) tr{(R_j - R_j(t-T))^T R_i S(w_i)}",
    latex=r"X_{ij}=-\frac{1}{2}" + TR + r"\left\{\left(R_j-R_j(t-T)\right)^\top R_i\,S(\omega_i)\right\}",
    method="sympy (generic matrices) + numeric samples", check=check_eq17, requires=("symbolic_proof_eq17",),
    replayers=_ALGEBRAIC,
    mutants=(Mutant("the sign of the right side flipped", {"variant": "sign"}, expect=("violated",),
                    why="+(1/2) tr{...} in place of -(1/2) tr{...}"),))
EQ24_TREE = Claim(
    id="proof.eq24.tree", source="paper", group="proof-steps", equation="(24)",
    statement="on a tree, sum_{j in N_i} skew_vee(R_j^T R_i) = 0 for every i forces skew_vee(R_j^T R_i) = 0 on every "
              "edge (the incidence matrix has rank n - 1)",
    latex=r"\text{tree},\ \sum_{j\in\mathcal{N}_i}" + _SV_JI + r"=0\ \forall i\ \Rightarrow\ " + _SV_JI
          + r"=0\ \forall (i,j)\in E",
    method="sympy + exact: induction by leaf removal on every tree (skew_vee odd; a leaf exists by the handshake "
           "count; the leaf's row; base n = 2) + the incidence bound |skew_vee| <= |node sums| / sigma_min(B) on "
           "random trees and (24)-equilibria",
    check=check_eq24, requires=("symbolic_proof_eq24_tree_induction",), replayers=_ALGEBRAIC,
    mutants=(Mutant("graphs with cycles", {"graphs": "any"}, expect=("violated",),
                    why="on a cycle the leaf step of the induction fails (2|E| >= 2n) and the incidence matrix loses "
                        "rank: a twisted ring has zero node sums and non-zero skew_vee on its edges"),))
EQ24_TREES_EXACT = Claim(
    id="proof.eq24.tree.enumerated", source="finding", group="proof-steps", equation="(24)",
    statement="the signed incidence matrix of every tree with 2 to 10 nodes has full column rank n - 1 (all 200 "
              "non-isomorphic trees, exact rank)",
    latex=r"\operatorname{rank}B=n-1\ \text{for every tree with }2\le n\le 10\text{ nodes}",
    method="exact rational elimination on every tree of networkx.nonisomorphic_trees(n), n = 2..10",
    check=check_tree_ranks, replayers=MappingProxyType({RANK_KIND: guarded(RANK_KIND, replay_incidence_rank)}),
    mutants=(Mutant("a cycle closed in each tree", {"extra_edge": True}, expect=("violated",),
                    why="an edge between the ends of a longest path closes a cycle: rank n - 1 < n edges"),))
EQ25 = Claim(
    id="proof.eq25", source="paper", group="proof-steps", equation="(25)",
    statement="sum_i sum_l skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) = (1/4) sum sum sum tr[R_l^T R_i - "
              "R_l^T R_i R_j^T R_i]",
    latex=r"\sum_i\sum_l " + _SV_LI_T + r"\sum_{j\in\mathcal{N}_i}" + _SV_JI + r"=\frac{1}{4}" + SUM_ILJ + TR
          + r"\left[R_l^\top R_i-R_l^\top R_i R_j^\top R_i\right]",
    method="sympy: middle step and corrected term identity; (26) relabelling; numeric samples", check=check_eq25,
    requires=("symbolic_proof_eq25_middle", "symbolic_proof_eq25_term_corrected", "symbolic_proof_eq26_reindex"),
    replayers=_ALGEBRAIC, mutants=(_DIRECTED,))
EQ26 = Claim(
    id="proof.eq26", source="paper", group="proof-steps", equation="(26)",
    statement="sum_i sum_l sum_j tr(R_l^T R_j) = sum_i sum_l sum_j tr(R_l^T R_i) (undirected graph)",
    latex=SUM_ILJ + TR + r"(R_l^\top R_j)=" + SUM_ILJ + TR + r"(R_l^\top R_i)\quad\text{(undirected graph)}",
    method="sympy: re-indexing of the double sum over a symbolic number of nodes (symmetric adjacency) + numeric "
           "samples",
    check=check_eq26, requires=("symbolic_proof_eq26_reindex",), replayers=_ALGEBRAIC, mutants=(_DIRECTED,))
EQ27 = Claim(
    id="proof.eq27", source="paper", group="proof-steps", equation="(27)", statement=_EQ27_STATEMENT,
    latex=r"\frac{1}{4}" + SUM_ILJ + TR + r"\left[S-S\,J\right]=0,\quad " + S_IL + r",\ " + J_JI,
    method="sympy term identity + (26); numeric on general configurations and (24)-equilibria",
    check=check_eq27, requires=("symbolic_proof_eq27_a_term", "symbolic_proof_eq26_reindex"), replayers=_EXACT_27,
    mutants=(_LITERAL_27,))
EQ27_C = Claim(
    id="proof.eq27.reading_c", source="reading", group="proof-steps", equation="(27)",
    statement="reading c: " + L.EQ27_READINGS["c"] + " sums to 0. The print admits it: the extracted (27) is the "
              "glyph sequence tr[R_l^T R_i + R_i^T R_l - R_l^T R_i + R_i^T R_l R_j^T R_i] with its one parenthesis "
              "pair detached from its place; put around the first group (or dropped) the pair changes nothing, and "
              "this is the sequence as printed",
    latex=SUM_ILJ + TR + r"\left[S-R_l^\top R_i+R_i^\top R_l\,J\right]=0,\quad " + S_IL + r",\ " + J_JI,
    method="exact rational arithmetic on exact (24)-equilibria (antipodal trees, twisted ring:4) + numeric on sampled "
           "ones",
    check=check_eq27_reading_c, replayers=_EXACT_27)
EQ27_D = Claim(
    id="proof.eq27.reading_d", source="reading", group="proof-steps", equation="(27)",
    statement="reading d: " + L.EQ27_READINGS["d"] + " sums to 0. The print admits it: the extracted (27) has one "
              "parenthesis pair detached from its place; put around the whole second group, R_j^T R_i included, it "
              "gives this reading (around the second R_l^T R_i + R_i^T R_l alone it gives the paper's, proof.eq27)",
    latex=SUM_ILJ + TR + r"\left[S-\left(R_l^\top R_i+R_i^\top R_l\,J\right)\right]=0,\quad " + S_IL + r",\ " + J_JI,
    method="sympy term identity + (26); numeric", check=check_eq27_reading_d,
    requires=("symbolic_proof_eq27_d_term", "symbolic_proof_eq26_reindex"), replayers=_EXACT_27,
    mutants=(_LITERAL_27,))
_EQ28_REQUIRES = tuple("symbolic_" + n.replace(".", "_") for n in EQ28_PROOFS)
EQ28 = Claim(
    id="proof.eq28", source="paper", group="proof-steps", equation="(28)",
    statement="sum sum skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) >= (1/4) sum sum sum lambda_min(R_l^T R_i + "
              "R_i^T R_l) tr(I - R_j^T R_i)",
    latex=r"\sum_i\sum_l " + _SV_LI_T + r"\sum_{j\in\mathcal{N}_i}" + _SV_JI + r"\ge\frac{1}{4}" + SUM_ILJ
          + r"\lambda_{\min}\!\left(R_l^\top R_i+R_i^\top R_l\right)" + TR + r"\left(I-R_j^\top R_i\right)",
    method="sympy: the term inequality tr(S (I - J)) - lambda_min(S) tr(I - J) = 8 |u x v|^2/(|q|^2 |p|^2) with "
           "free-quaternion rotations, (27) reading a and (26) for the sum; numeric on random connected graphs: "
           "Haar (assumption mostly fails), cone (holds), (24)-equilibria",
    check=check_eq28, requires=_EQ28_REQUIRES, replayers=_ALGEBRAIC,
    mutants=(Mutant("lambda_max for lambda_min", {"eigenvalue": "max"}, expect=("violated",),
                    why="the largest eigenvalue of R_l^T R_i + R_i^T R_l bounds nothing from below: the sympy term "
                        "identity fails and the samples find a violation"),))
EQ28_CONCLUSION = Claim(
    id="proof.eq28.conclusion", source="paper", group="proof-steps", equation="(28)",
    statement="under Theorem 2's hypothesis (R_l^T R_i + R_i^T R_l > 0 for all i, l): from (25) = 0 at (24) and (28), "
              "tr(I - R_j^T R_i) = 0 on every edge",
    latex=r"R_l^\top R_i+R_i^\top R_l\succ 0\ \forall i,l:\quad (25)=0\ \wedge\ (28)\ \Rightarrow\ " + TR
          + r"\left(I-R_j^\top R_i\right)=0\ \ \forall\{i,j\}",
    method="sympy (28) + positivity of each term under the hypothesis; (24)-equilibria sampled, and the exact "
           "antipodal trees and twisted ring:4 for the statement without its hypothesis",
    check=check_eq28_conclusion, requires=_EQ28_REQUIRES,
    replayers=MappingProxyType({KIND: _ALGEBRAIC[KIND], EQ28C_KIND: guarded(EQ28C_KIND, replay_eq28_conclusion)}),
    mutants=(Mutant("without Theorem 2's hypothesis", {"hypothesis": False}, expect=("violated",),
                    why="the exact antipodal path 1-2-3 is an equilibrium of (24) with edge angles of 180 deg"),))

#: the claims of this module, in the paper's order (the ledger orders the paper's by ``PAPER_ORDER``)
CLAIMS = (EQ3, EQ4, TRACE_KINETIC, TRACE_HAT, EQ15, EQ17, EQ24_TREE, EQ24_TREES_EXACT, EQ25, EQ26, EQ27, EQ27_C,
          EQ27_D, EQ28, EQ28_CONCLUSION)
