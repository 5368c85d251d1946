r"""The model identities (3), (4), the trace identities and the algebraic proof steps (15)-(28): one
:class:`Claim` spec per claim, its check and its replayers.

* ``model.eq3``, ``model.eq4``, ``model.trace_kinetic``, ``model.trace_hat``, ``proof.eq15``, ``proof.eq17``,
  ``proof.eq25``, ``proof.eq26`` (paper): proved by sympy (:mod:`attsync_verify.analysis.symbolic`), with
  numeric samples within rounding (cases of kind ``algebraic-identity``, :mod:`.algebraic`).
* ``proof.eq27`` (paper) and its readings b, d: proved (sympy term identity + (26)); reading c, the print read
  literally, is violated exactly on the twisted ring:4 (kind ``exact-eq27``).
* ``proof.eq25.reading_b``: the last equality of (25) term by term, violated exactly (kind ``exact-eq25-term``).
* ``proof.eq24.tree``, ``proof.eq28`` (paper): holds on samples; ``proof.eq28.conclusion``: conditional on
  Theorem 2's assumption (equilibria of (24) without it are not synchronized).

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

__all__ = ["CLAIMS", "EQ3", "EQ4", "TRACE_KINETIC", "TRACE_HAT", "EQ15", "EQ17", "EQ24_TREE", "EQ25", "EQ25_B",
           "EQ26", "EQ27", "EQ27_B", "EQ27_C", "EQ27_D", "EQ28", "EQ28_CONCLUSION", "GraphConfig",
           "ExactConfiguration", "Eq25TermCase", "Eq27Case", "exact_equilibria", "exact_eq25_term_case",
           "replay_exact_eq25_term", "replay_exact_eq27", "check_eq3", "check_eq4", "check_trace_kinetic",
           "check_trace_hat", "check_eq15", "check_eq17", "check_eq24", "check_eq25", "check_eq25_termwise",
           "check_eq26", "check_eq27", "check_eq27_reading_b", "check_eq27_reading_c", "check_eq27_reading_d",
           "check_eq28", "check_eq28_conclusion"]

TERM_KIND, EQ27_KIND = "exact-eq25-term", "exact-eq27"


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


# ============================================================================ (25) term by term, exactly
#: rational rotations (quaternions) of the exact configuration of reading b of (25)
EXACT_QUATERNIONS = ((1, 0, 0, 0), (1, 1, 0, 0), (1, 0, 1, 1))


@dataclass(frozen=True)
class Eq25TermCase:
    """One term ``(l, i, j)`` (1-based, ``term = {"l": .., "i": .., "j": ..}``) of (25) read term by term, on
    rotations from rational ``quaternions`` on a graph (1-based ``edges``), with its exact sides (strings)."""

    quaternions: list
    edges: list
    term: dict
    claim: str | None = None
    lhs: str | None = None
    printed: str | None = None
    difference: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"kind": TERM_KIND, **case_json(self)}

    def sides(self) -> tuple[Fraction, Fraction]:
        """``skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i)`` and the printed ``1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i]``,
        exactly."""
        try:
            Rs = [exact.rotation_from_quaternion(q) for q in self.quaternions]
            e0 = [(int(a) - 1, int(b) - 1) for a, b in self.edges]
            key = tuple(int(self.term[k]) - 1 for k in "lij")
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"{TERM_KIND} case: missing or malformed field {exc}") from None
        terms = exact.eq25_terms(Rs, e0)
        if key not in terms:
            raise ConfigError(f"{TERM_KIND} case: term {self.term} is not (node, ordered pair) of the graph")
        return terms[key]


def exact_eq25_term_case(claim_id: str, quaternions: tuple = EXACT_QUATERNIONS,
                         edges: tuple = ((1, 2), (2, 3))) -> Eq25TermCase:
    """(25) reading b term by term, exactly: rotations from rational quaternions on a path; the term
    ``(l, i, j)`` with the largest exact difference between the two sides."""
    Rs = [exact.rotation_from_quaternion(q) for q in quaternions]
    terms = exact.eq25_terms(Rs, [(a - 1, b - 1) for a, b in edges])
    key, (lhs, printed) = max(terms.items(), key=lambda kv: abs(kv[1][0] - kv[1][1]))
    return Eq25TermCase(claim=claim_id, quaternions=[list(map(str, q)) for q in quaternions],
                        edges=[list(e) for e in edges], term={k: x + 1 for k, x in zip("lij", key, strict=True)},
                        lhs=str(lhs), printed=str(printed), difference=str(lhs - printed))


def replay_exact_eq25_term(data: dict) -> dict:
    """Re-run a saved ``exact-eq25-term`` case: the two sides of its term, exactly (plain data)."""
    try:
        case = case_from_json(Eq25TermCase, data)
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"{TERM_KIND} case: missing or malformed field {exc}") from None
    lhs, printed = case.sides()
    return {"claim": case.claim, "lhs": str(lhs), "printed": str(printed), "difference": str(lhs - printed),
            "violated": lhs != printed, "certificate": "exact"}


def check_eq25_termwise(budget: Budget, *, symbolic_proof_eq25_term_printed: ProofRecord,
                        symbolic_proof_eq25_term_corrected: ProofRecord) -> ClaimResult:
    """Reading b of (25): the last equality term by term. Exact: rational rotations on a path."""
    claim = EQ25_B
    case = exact_eq25_term_case(claim.id)
    lhs, printed = case.sides()
    details = {"symbolic": symbolic_proof_eq25_term_printed.as_json(),
               "corrected_termwise": symbolic_proof_eq25_term_corrected.as_json()}
    if lhs == printed:
        return claim.result("inconclusive", samples=1, seed=budget.seed, details=details, message="no failing term")
    term = ", ".join(str(case.term[k]) for k in "lij")
    return claim.result("violated", samples=1, seed=budget.seed, certificate="exact",
                        worst_margin=-abs(float(lhs - printed)), tolerance=0.0, counterexample=case.to_json(),
                        details=details,
                        message=f"exact: rotations from the rational quaternions {case.quaternions} on the path 1-2-3, "
                                f"term (l, i, j) = ({term}): skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = "
                                f"{lhs} but 1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i] = {printed}. Term by term "
                                "the identity needs R_l^T R_j (proved), not R_l^T R_i.")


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
    "b": ("proof.eq27.b_equals_a", "proof.eq27.a_term", "proof.eq26.reindex"),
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


def check_eq27_reading_b(budget: Budget, *, symbolic_proof_eq27_b_equals_a: ProofRecord,
                         symbolic_proof_eq27_a_term: ProofRecord, symbolic_proof_eq26_reindex: ProofRecord,
                         reading: str = "b") -> ClaimResult:
    return _check_eq27(EQ27_B, budget, reading,
                       (symbolic_proof_eq27_b_equals_a, symbolic_proof_eq27_a_term, symbolic_proof_eq26_reindex))


def check_eq27_reading_c(budget: Budget, *, reading: str = "c") -> ClaimResult:
    return _check_eq27(EQ27_C, budget, reading)


def check_eq27_reading_d(budget: Budget, *, symbolic_proof_eq27_d_term: ProofRecord,
                         symbolic_proof_eq26_reindex: ProofRecord, reading: str = "d") -> ClaimResult:
    return _check_eq27(EQ27_D, budget, reading, (symbolic_proof_eq27_d_term, symbolic_proof_eq26_reindex))


# ============================================================================ (24) on trees, (28)
def check_eq24(budget: Budget, *, graphs: str = "trees") -> ClaimResult:
    """On a tree, (24) forces every skew_vee(R_j^T R_i) = 0: node sums are (B kron I) x with B
    the incidence matrix (full column rank on trees), so |x| <= |sums| / sigma_min(B)."""
    trees_only = option({"trees": True, "any": False}, graphs, "graphs")
    cases, sig = [], []
    for c in _configs(budget.rng(EQ24_TREE.id), budget.samples, trees_only=trees_only):
        net = network_from(c.edges, n=c.n)
        s = np.linalg.svd(L.incidence(net), compute_uv=False)
        smin = float(s[-1]) if net.n_edges <= net.n else 0.0
        sig.append(smin)
        bound = 1.0 / smin if smin > 1e-12 else 0.0   # cyclic: no bound, so the implication is tested at equality
        cases.append(_on_graph(EQ24_TREE, c, bound=bound))
    return algebraic_result(EQ24_TREE, budget, sweep(cases), strategy=f"{graphs}: Haar, cone and (24)-equilibria",
                            details={"min_sigma_incidence": min(sig)},
                            holds_message="on trees |skew_vee| <= |node sums| / sigma_min(incidence) on every sample, "
                                          "so (24) forces skew_vee(R_j^T R_i) = 0; note antipodal trees (angle pi) "
                                          "satisfy it unsynchronized. The limit (22)->(24) is analysis, checked by the "
                                          "simulation claims, not here")


def check_eq28(budget: Budget, *, eigenvalue: str = "min", coefficient: float = 0.25) -> ClaimResult:
    cfgs = _configs(budget.rng(EQ28.id), budget.samples)
    cases = [_on_graph(EQ28, c, eigenvalue=eigenvalue, coefficient=coefficient) for c in cfgs]
    holds: list[float] = []      # lhs - rhs where Theorem 2's assumption holds
    fails: list[float] = []      # ... and where it fails
    for c in cases:
        R = c.rotations()
        lhs, rhs, _ = L.eq28_sides(R, L.ordered_pairs(c.network()), eigenvalue=eigenvalue, coefficient=coefficient)
        (holds if L.theorem2_margin(R) > 0 else fails).append(float(lhs - rhs))
    margins = {"assumption holds": holds, "assumption fails": fails}
    return algebraic_result(EQ28, budget, sweep(cases), strategy="random connected graphs; Haar, cone, equilibria",
                            details={"lhs_minus_rhs_min": {k: (min(v) if v else None) for k, v in margins.items()},
                                     "counts": {k: len(v) for k, v in margins.items()}},
                            holds_message=f"holds on {len(cfgs)} configurations, including {len(fails)} that "
                                          "violate Theorem 2's assumption: tr(S (I - J)) >= lambda_min(S) tr(I - J) "
                                          "for any symmetric S because sym(I - R_j^T R_i) is PSD; the assumption is "
                                          "needed only for the conclusion")


def check_eq28_conclusion(budget: Budget) -> ClaimResult:
    """(24) + (28) => tr(I - R_j^T R_i) = 0 on every edge: under Theorem 2's assumption."""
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

    if worst > 1e-9:
        return claim.result("violated", samples=len(cfgs), seed=budget.seed, worst_margin=1e-9 - worst, tolerance=1e-9,
                            certificate="numerical", counterexample=saved(max(holds, key=lambda x: x[0])[1]),
                            message="an equilibrium satisfying the assumption is not synchronized")
    ce = max(breaks, key=lambda x: x[0], default=None)
    ring = next((c for _, c in breaks if c.config == "twisted-ring"), None)
    return claim.result("conditional", samples=len(cfgs), seed=budget.seed, worst_margin=1e-9 - worst, tolerance=1e-9,
                        counterexample=None if ce is None else saved(ce[1]),
                        details={"assumption_holds": len(holds), "assumption_fails": len(breaks),
                                 "twisted_ring_example": None if ring is None else saved(ring),
                                 "max_edge_trace_gap_without_assumption": None if ce is None else ce[0]},
                        message=f"on {len(holds)} equilibria of (24) meeting Theorem 2's assumption every "
                                f"tr(I - R_j^T R_i) = 0; without it (antipodal trees, twisted rings: {len(breaks)} "
                                "cases) equilibria of (24) are not synchronized (attached: the worst)")


# ============================================================================ the claims
_ALGEBRAIC = MappingProxyType({KIND: guarded(KIND, replay_algebraic)})
_EXACT_TERM = MappingProxyType({TERM_KIND: guarded(TERM_KIND, replay_exact_eq25_term)})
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
    method="incidence-matrix bound |skew_vee| <= |node sums| / sigma_min(B) on random trees and on (24)-equilibria "
           "(antipodal trees)",
    check=check_eq24, replayers=_ALGEBRAIC,
    mutants=(Mutant("graphs with cycles", {"graphs": "any"}, expect=("violated",),
                    why="on a cycle the incidence matrix loses rank: a twisted ring has zero node sums and non-zero "
                        "skew_vee on its edges"),))
EQ25 = Claim(
    id="proof.eq25", source="paper", group="proof-steps", equation="(25)",
    statement="sum_i sum_l skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) = (1/4) sum sum sum tr[R_l^T R_i - "
              "R_l^T R_i R_j^T R_i]",
    latex=r"\sum_i\sum_l " + _SV_LI_T + r"\sum_{j\in\mathcal{N}_i}" + _SV_JI + r"=\frac{1}{4}" + SUM_ILJ + TR
          + r"\left[R_l^\top R_i-R_l^\top R_i R_j^\top R_i\right]",
    method="sympy: middle step and corrected term identity; (26) relabelling; numeric samples", check=check_eq25,
    requires=("symbolic_proof_eq25_middle", "symbolic_proof_eq25_term_corrected", "symbolic_proof_eq26_reindex"),
    replayers=_ALGEBRAIC, mutants=(_DIRECTED,))
EQ25_B = Claim(
    id="proof.eq25.reading_b", source="reading", group="proof-steps", equation="(25)",
    statement="reading b: the last equality of (25) term by term, skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = "
              "1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i] for each i, l, j",
    latex=_SV_LI_T + _SV_JI + r"=\frac{1}{4}" + TR + r"\left[R_l^\top R_i-R_l^\top R_i R_j^\top R_i\right]\quad"
          r"\forall i,l,j",
    method="exact rational arithmetic (rotations from rational quaternions); sympy finds a non-zero residual",
    check=check_eq25_termwise, requires=("symbolic_proof_eq25_term_printed", "symbolic_proof_eq25_term_corrected"),
    replayers=_EXACT_TERM)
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
EQ27_B = Claim(
    id="proof.eq27.reading_b", source="reading", group="proof-steps", equation="(27)",
    statement="reading b: " + L.EQ27_READINGS["b"] + " sums to 0",
    latex=SUM_ILJ + TR + r"\left[S-J\,S\right]=0,\quad " + S_IL + r",\ " + J_JI,
    method="sympy (cyclic trace) + numeric", check=check_eq27_reading_b,
    requires=("symbolic_proof_eq27_b_equals_a", "symbolic_proof_eq27_a_term", "symbolic_proof_eq26_reindex"),
    replayers=_EXACT_27, mutants=(_LITERAL_27,))
EQ27_C = Claim(
    id="proof.eq27.reading_c", source="reading", group="proof-steps", equation="(27)",
    statement="reading c: " + L.EQ27_READINGS["c"] + " sums to 0",
    latex=SUM_ILJ + TR + r"\left[S-R_l^\top R_i+R_i^\top R_l\,J\right]=0,\quad " + S_IL + r",\ " + J_JI,
    method="exact rational arithmetic on exact (24)-equilibria (antipodal trees, twisted ring:4) + numeric on sampled "
           "ones",
    check=check_eq27_reading_c, replayers=_EXACT_27)
EQ27_D = Claim(
    id="proof.eq27.reading_d", source="reading", group="proof-steps", equation="(27)",
    statement="reading d: " + L.EQ27_READINGS["d"] + " sums to 0",
    latex=SUM_ILJ + TR + r"\left[S-\left(R_l^\top R_i+R_i^\top R_l\,J\right)\right]=0,\quad " + S_IL + r",\ " + J_JI,
    method="sympy term identity + (26); numeric", check=check_eq27_reading_d,
    requires=("symbolic_proof_eq27_d_term", "symbolic_proof_eq26_reindex"), replayers=_EXACT_27,
    mutants=(_LITERAL_27,))
EQ28 = Claim(
    id="proof.eq28", source="paper", group="proof-steps", equation="(28)",
    statement="sum sum skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) >= (1/4) sum sum sum lambda_min(R_l^T R_i + "
              "R_i^T R_l) tr(I - R_j^T R_i)",
    latex=r"\sum_i\sum_l " + _SV_LI_T + r"\sum_{j\in\mathcal{N}_i}" + _SV_JI + r"\ge\frac{1}{4}" + SUM_ILJ
          + r"\lambda_{\min}\!\left(R_l^\top R_i+R_i^\top R_l\right)" + TR + r"\left(I-R_j^\top R_i\right)",
    method="numeric on random connected graphs: Haar (assumption mostly fails), cone (holds), (24)-equilibria",
    check=check_eq28, replayers=_ALGEBRAIC,
    mutants=(Mutant("lambda_max for lambda_min", {"eigenvalue": "max"}, expect=("violated",),
                    why="the largest eigenvalue of R_l^T R_i + R_i^T R_l bounds nothing from below"),))
EQ28_CONCLUSION = Claim(
    id="proof.eq28.conclusion", source="paper", group="proof-steps", equation="(28)",
    statement="from (25) = 0 and (28): tr(I - R_j^T R_i) = 0 on every edge (needs R_l^T R_i + R_i^T R_l > 0)",
    latex=r"(25)=0\ \wedge\ (28)\ \Rightarrow\ " + TR + r"\left(I-R_j^\top R_i\right)=0\ \ \forall\{i,j\}\quad"
          r"\text{(needs }R_l^\top R_i+R_i^\top R_l\succ 0)",
    method="(24)-equilibria with and without Theorem 2's assumption", check=check_eq28_conclusion,
    replayers=_ALGEBRAIC)

#: the claims of this module, in the paper's order (the ledger orders the paper's by ``PAPER_ORDER``)
CLAIMS = (EQ3, EQ4, TRACE_KINETIC, TRACE_HAT, EQ15, EQ17, EQ24_TREE, EQ25, EQ25_B, EQ26, EQ27, EQ27_B, EQ27_C,
          EQ27_D, EQ28, EQ28_CONCLUSION)
