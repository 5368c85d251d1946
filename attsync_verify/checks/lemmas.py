"""Checks of the model identities, Lemma 1, Lemma 2 and the proof steps (15)-(28).

Every check is ``check_*(budget, *, <replaceable part>=<paper's>)``: the claims of
:data:`CLAIMS` call them with the paper's parts; ``tests/test_lemma_mutants.py`` calls the
same functions with a mutant part (:data:`MUTANTS`) and sees them return ``violated``.

Sampled predicates use :mod:`attsync_verify.lemmas` (shared with ``properties/``); cases are
stored in parameter form (rotation vectors, velocities, signal coefficients, 1-based edges)
so a failing case can be shrunk (zeroing and rounding entries while it still fails) and
replayed exactly by :data:`REPLAYERS`:

- ``algebraic-identity``: an identity / inequality of the algebra (no integration, so no step
  refinement applies); the verdict compares the residual with the rounding level
  ``64 eps * scale`` (scale = sum of |terms|) and needs 10x that.
- ``lemma1-kinematics``: (5) along RKMK4-integrated kinematics at N, 2N, 4N steps.
- ``lemma2-exact``: (7)/(8) for polynomial matrices in exact rational arithmetic.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Callable

import numpy as np

from .. import lemmas as L
from .. import so3
from .. import strategies as S
from ..claims import Budget, Claim, ClaimResult
from ..errors import AttsyncError, ConfigError
from ..network import Network, network_from

EPS = float(np.finfo(np.float64).eps)
ROUND = 64.0 * EPS          # rounding level per unit of scale for the algebraic identities
LEVEL = {"quick": 0, "default": 1, "thorough": 2}


def _rng(budget: Budget, salt: int) -> np.random.Generator:
    return np.random.default_rng([budget.seed, salt])


def _symbolic(name: str) -> dict:
    from ..symbolic import run_proof   # sympy only on demand

    return run_proof(name)


# ============================================================================ cases
def _net(case: dict) -> Network:
    return network_from(case["edges"], n=case["n"])


def _R(case: dict, key: str = "R") -> np.ndarray:
    return so3.exp(np.asarray(case[key], dtype=np.float64))


def _pairs_of(name: str) -> Callable:
    return {"undirected": L.ordered_pairs, "directed": L.directed_pairs}[name]


def _eval_algebraic(case: dict) -> tuple[float, float]:
    """(residual, scale) of a stored algebraic case; identities: residual = lhs - rhs;
    inequalities: residual = min(0, margin) (negative when violated)."""
    which, v = case["claim"], case.get("variant", "paper")
    if which in ("model.eq3", "model.trace_kinetic", "model.trace_hat", "model.eq4", "proof.eq17"):
        R = _R(case)
        w = np.asarray(case.get("w", [[0.0, 0.0, 0.0]]), dtype=np.float64)
        if which == "model.eq3":
            wrel = W_REL[v]
            r = L.eq3_residual(R[0], R[1], w[0], w[1], w_rel=wrel)
            return float(r), 1.0 + float(np.sum(np.abs(w)))
        if which == "model.trace_kinetic":
            r = L.trace_kinetic_residual(R[0], w[0], factor=1.0 if v == "factor1" else 2.0)
            return float(r), 1.0 + float(np.sum(w[0] ** 2))
        if which == "model.trace_hat":
            A = np.asarray(case["A"], dtype=np.float64)
            r = L.trace_hat_residual(A, w[0], factor=2.0 if v == "sign" else -2.0)
            return float(r), 1.0 + float(np.sum(np.abs(A)) * np.sum(np.abs(w[0])))
        if which == "model.eq4":
            v_ = np.asarray(case["R"], dtype=np.float64)[0]
            th = float(np.linalg.norm(v_))
            axis = v_ / th if th > 0 else np.array([0.0, 0.0, 1.0])
            sine = (lambda x: x) if v == "angle_for_sine" else np.sin
            return float(L.eq4_residual(axis, np.float64(th), sine=sine)), 1.0
        lhs, rhs = L.eq17_sides(R[0], R[1], R[2], w[0])
        rhs = -rhs if v == "sign" else rhs
        return float(lhs - rhs), 1.0 + 4.0 * float(np.sum(np.abs(w[0])))
    net = _net(case)
    R = _R(case)
    pairs = _pairs_of(case.get("pairs", "undirected"))(net)
    if which == "proof.eq15":
        lhs, rhs = L.eq15_sides(R, np.asarray(case["w"], dtype=np.float64), pairs)
        return float(lhs - rhs), 1.0 + 2.0 * len(pairs[0]) * float(np.max(np.abs(case["w"])))
    if which == "proof.eq26":
        lhs, rhs, scale = L.eq26_sides(R, pairs)
        return float(lhs - rhs), float(scale)
    if which.startswith("proof.eq25"):
        p = L.eq25_parts(R, pairs)
        if which == "proof.eq25":
            r = max(abs(p["lhs"] - p["middle"]), abs(p["lhs"] - p["final"]))
            return float(r), float(p["scale"])
        k = tuple(case["term"])           # reading b: one (l, pair) term
        return float(p["term_lhs"][k] - p["term_final"][k]), 1.0 + 1.0
    if which.startswith("proof.eq27"):
        reading = case.get("reading", "a")
        val, scale = L.eq27_value(R, pairs, reading)
        if case.get("requires_eq24") and float(L.eq24_residual(R, pairs, net.n)) > ROUND * scale:
            return 0.0, float(scale)      # not (or no longer, after shrinking) an equilibrium of (24)
        if case.get("compare") == "eq25":
            return float(val - L.eq25_parts(R, pairs)["lhs"]), float(scale)
        return float(val), float(scale)
    if which in ("proof.eq28", "proof.eq28.reading"):
        lhs, rhs, scale = L.eq28_sides(R, pairs, eigenvalue=case.get("eigenvalue", "min"),
                                       coefficient=float(case.get("coefficient", 0.25)))
        # rounding of both sides: the rhs terms and the (25) terms of the lhs
        return float(min(0.0, lhs - rhs)), float(scale + L.eq25_parts(R, pairs)["scale"])
    if which == "proof.eq28.conclusion":
        # the conclusion fails on a case where (24) holds but some edge has tr(I - R_j^T R_i) > 0
        src, dst = pairs
        gap = float(np.max(3.0 - np.trace(np.swapaxes(R[dst], -1, -2) @ R[src], axis1=-2, axis2=-1)))
        scale = 1.0 + 3.0 * len(src)
        return (gap if float(L.eq24_residual(R, pairs, net.n)) <= ROUND * scale else 0.0), scale
    if which == "proof.eq24":
        src, dst = pairs
        e = src < dst
        x = so3.skew_vee(np.swapaxes(R[dst[e]], -1, -2) @ R[src[e]])
        sums = float(np.linalg.norm(L.node_sums(R, pairs, net.n)))
        xn = float(np.linalg.norm(x))
        scale = 1.0 + 3.0 * len(src)
        bound = float(case.get("bound", 0.0))
        if bound > 0:   # tree: |x| <= |sums| / sigma_min(B)
            return max(0.0, xn - sums * bound), scale
        # no bound (cycles): the implication can only be tested where the sums vanish
        return (xn if sums <= ROUND * scale else 0.0), scale
    raise KeyError(f"no evaluator for claim {which!r}")


def replay_algebraic(case: dict) -> dict:
    r, scale = _eval_algebraic(case)
    level = ROUND * scale
    extra = {}
    if "edges" in case:
        extra["theorem2_margin"] = float(L.theorem2_margin(_R(case)))
        extra["eq24_residual"] = float(L.eq24_residual(_R(case), L.ordered_pairs(_net(case)), case["n"]))
    return {**extra, "claim": case["claim"], "variant": case.get("variant", "paper"), "reading": case.get("reading"),
            "residual": r, "rounding_level": level, "ratio": abs(r) / level,
            "violated": bool(abs(r) > 10 * level),
            "note": "algebraic: no step refinement applies; the residual is compared with the rounding level"}


def _shrink(case: dict, fails: Callable[[dict], bool], keys: tuple[str, ...], budget_tries: int = 200) -> dict:
    """Greedy shrink while ``fails`` stays true: zero whole arrays, then single entries, then
    round entries to 2, 1, 0 decimals. ``keys`` name float arrays, nested with dots
    (``"signal_i.a"``)."""
    import copy

    best = copy.deepcopy(case)

    def ref(path):
        *head, last = path.split(".")
        d = best
        for h in head:
            d = d[h]
        return d, last

    arrays = {}
    for path in keys:
        d, last = ref(path)
        arrays[path] = np.array(d[last], dtype=np.float64)

    def trial():
        for path, arr in arrays.items():
            d, last = ref(path)
            d[last] = arr.tolist()
        return copy.deepcopy(best)

    tries = 0
    for path, arr in arrays.items():          # whole arrays first (e.g. a signal's harmonics -> constant)
        if arr.size and np.any(arr) and tries < budget_tries:
            old = arr.copy()
            arr[...] = 0.0
            tries += 1
            if not fails(trial()):
                arr[...] = old
    for op in ("zero", 2, 1, 0):
        for path, arr in arrays.items():
            flat = arr.reshape(-1)
            for idx in range(flat.size):
                if tries >= budget_tries:
                    break
                old = flat[idx]
                new = 0.0 if op == "zero" else round(float(old), op)
                if new == old:
                    continue
                flat[idx] = new
                tries += 1
                if not fails(trial()):
                    flat[idx] = old
    out = trial()
    if "config" in out and "R" in keys and out["R"] != np.asarray(case["R"], dtype=np.float64).tolist():
        out["config"] = f"shrunk from {case['config']}"
    return out


def _violated_algebraic(case: dict) -> bool:
    r, scale = _eval_algebraic(case)
    return abs(r) > 10 * ROUND * scale


# ============================================================================ algebraic sampling core
def _algebraic_result(claim: Claim, budget: Budget, cases: list[dict], *, proof: list[str] | None,
                      shrink_keys=("R", "w"), note: str = "", strategy: str = "") -> ClaimResult:
    """Evaluate cases; any case with |residual| > 10x rounding -> violated (shrunk, replayable).
    Otherwise ``proved`` if every named sympy proof returned proved, else holds-on-samples."""
    worst, worst_tol, maxres = np.inf, None, 0.0
    bad = None
    for c in cases:
        r, scale = _eval_algebraic(c)
        tol = ROUND * scale
        maxres = max(maxres, abs(r) / scale)
        if tol - abs(r) < worst:
            worst, worst_tol = tol - abs(r), tol
        if abs(r) > 10 * tol and bad is None:
            bad = c
    details = {"strategy": strategy, "max_relative_residual": maxres, "rounding_per_scale": ROUND,
               "margin": "rounding level minus |residual| (>= 0: holds)"}
    if bad is not None:
        small = _shrink(bad, _violated_algebraic, tuple(k for k in shrink_keys if k in bad))
        rep = replay_algebraic(small)
        ce = {"kind": "algebraic-identity", **small, "residual": rep["residual"], "rounding_level": rep["rounding_level"]}
        return claim.result("violated", samples=len(cases), seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            counterexample=ce, details=details,
                            message=f"residual {rep['residual']:.3g} = {rep['ratio']:.3g}x the rounding level "
                                    "(algebraic: no step refinement applies)")
    paper = all(c.get("variant", "paper") == "paper" and c.get("pairs", "undirected") == "undirected" for c in cases)
    proofs = {name: _symbolic(name) for name in (proof or [])} if paper else {}
    details["symbolic"] = proofs
    if proofs and all(p["verdict"] == "proved" for p in proofs.values()):
        subs = sorted({s for p in proofs.values() for s in p["substitutions"]})
        return claim.result("proved", samples=len(cases), seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            details=details, message=f"sympy: residual exactly 0 ({'; '.join(subs)}); "
                                                     f"numerically {len(cases)} samples within rounding. {note}".strip())
    return claim.result("holds-on-samples", samples=len(cases), seed=budget.seed, worst_margin=worst,
                        tolerance=worst_tol, details=details,
                        message=f"{len(cases)} samples within rounding ({strategy}). {note}".strip())


def _rv(R: np.ndarray) -> list:
    return so3.log(R).tolist()


# ============================================================================ model identities
def check_eq3(budget: Budget, *, w_rel: str = "paper") -> ClaimResult:
    rng = _rng(budget, 3)
    cases = [{"claim": "model.eq3", "variant": w_rel, "R": _rv(S.draw_rotations(rng, (2,))),
              "w": rng.uniform(-3, 3, (2, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.eq3"), budget, cases, proof=["model.eq3"], strategy="Haar+edge rotations, |w_k| <= 3")


def check_eq4(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = _rng(budget, 4)
    cases = [{"claim": "model.eq4", "variant": variant, "R": (S.draw_unit_vectors(rng, (1,)) * rng.uniform(0, np.pi)).tolist()}
             for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.eq4"), budget, cases, proof=["model.eq4"], shrink_keys=("R",),
                             strategy="axis uniform, angle uniform in [0, pi]")


def check_trace_kinetic(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = _rng(budget, 5)
    cases = [{"claim": "model.trace_kinetic", "variant": variant, "R": _rv(S.draw_rotations(rng, (1,))),
              "w": rng.uniform(-3, 3, (1, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.trace_kinetic"), budget, cases, proof=["model.trace_kinetic"], strategy="Haar+edge rotations")


def check_trace_hat(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = _rng(budget, 6)
    cases = [{"claim": "model.trace_hat", "variant": variant, "R": [[0.0, 0.0, 0.0]], "A": rng.uniform(-2, 2, (3, 3)).tolist(),
              "w": rng.uniform(-3, 3, (1, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.trace_hat"), budget, cases, proof=["model.trace_hat"], shrink_keys=("A", "w"),
                             strategy="A uniform in [-2, 2]^9 (any 3x3)")


def check_eq17(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = _rng(budget, 17)
    cases = [{"claim": "proof.eq17", "variant": variant, "R": _rv(S.draw_rotations(rng, (3,))),
              "w": rng.uniform(-3, 3, (1, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("proof.eq17"), budget, cases, proof=["proof.eq17"],
                             strategy="R_i, R_j, R_j(t-T) Haar+edge rotations")


# ============================================================================ graph configurations
def _configs(budget: Budget, salt: int, *, trees_only: bool = False, kinds=("haar", "cone", "equilibrium")):
    """Random connected graphs (trees and cyclic) with configurations: Haar+edge rotations
    (Theorem 2's assumption mostly fails), a cone of half-angle < pi/4 (it holds), and
    equilibria of (24) (antipodal trees, twisted rings, synchronized)."""
    rng = _rng(budget, salt)
    out = []
    for k in range(budget.samples):
        net, R, name = S.draw_configuration(rng, kinds[k % len(kinds)], trees_only=trees_only, variant=k // len(kinds))
        out.append({"n": net.n, "edges": net.edge_labels(), "R": _rv(R), "config": name,
                    "w": rng.uniform(-3, 3, (net.n, 3)).tolist()})
    return out


def check_eq15(budget: Budget, *, pairs: str = "undirected") -> ClaimResult:
    cases = [{"claim": "proof.eq15", "pairs": pairs, **c} for c in _configs(budget, 15, kinds=("haar", "cone"))]
    return _algebraic_result(_claim("proof.eq15"), budget, cases, proof=["proof.eq15.edge"],
                             strategy="random trees and graphs with 0-3 independent cycles; Haar+edge and cone rotations")


def check_eq26(budget: Budget, *, pairs: str = "undirected") -> ClaimResult:
    cases = [{"claim": "proof.eq26", "pairs": pairs, **c} for c in _configs(budget, 26)]
    return _algebraic_result(_claim("proof.eq26"), budget, cases, proof=["proof.eq26.edge", "proof.eq26.graphs"],
                             strategy="random connected graphs; Haar, cone and equilibrium configurations")


def check_eq25(budget: Budget, *, pairs: str = "undirected") -> ClaimResult:
    cases = [{"claim": "proof.eq25", "pairs": pairs, **c} for c in _configs(budget, 25)]
    res = _algebraic_result(_claim("proof.eq25"), budget, cases,
                            proof=["proof.eq25.middle", "proof.eq25.term_corrected", "proof.eq26.edge"],
                            strategy="random connected graphs; Haar, cone and (24)-equilibria",
                            note="The last equality holds only after summing over the graph (it uses (26), which the "
                                 "paper states after (25)); '= 0' is (24) substituted.")
    if res.verdict == "violated":
        return res
    eq = [c for c in cases if c["config"] in ("antipodal-tree", "twisted-ring", "synchronized")]
    zero = max((abs(float(L.eq25_parts(_R(c), L.ordered_pairs(_net(c)))["lhs"])) for c in eq), default=0.0)
    res.details["max_abs_lhs_on_equilibria"] = zero
    return res


def check_eq25_termwise(budget: Budget) -> ClaimResult:
    """Reading b of (25): the last equality term by term. Expected to fail; find a case."""
    claim = _claim("proof.eq25.reading_b")
    rng = _rng(budget, 251)
    for k in range(budget.samples):
        net = S.draw_network(rng, min_n=3, max_n=5)
        R = S.draw_rotations(rng, (net.n,))
        p = L.eq25_parts(R, L.ordered_pairs(net))
        d = np.abs(p["term_lhs"] - p["term_final"])
        term = np.unravel_index(int(np.argmax(d)), d.shape)
        case = {"claim": "proof.eq25.reading_b", "n": net.n, "edges": net.edge_labels(), "R": _rv(R),
                "term": [int(x) for x in term]}
        if _violated_algebraic(case):
            small = _shrink(case, _violated_algebraic, ("R",))
            rep = replay_algebraic(small)
            return claim.result("violated", samples=k + 1, seed=budget.seed, worst_margin=-abs(rep["residual"]),
                                tolerance=rep["rounding_level"],
                                counterexample={"kind": "algebraic-identity", **small, "residual": rep["residual"],
                                                "rounding_level": rep["rounding_level"]},
                                details={"symbolic": _symbolic("proof.eq25.term_printed"),
                                         "corrected_termwise": _symbolic("proof.eq25.term_corrected")},
                                message=f"term (l, pair) = {small['term']}: residual {rep['residual']:.3g} "
                                        f"({rep['ratio']:.3g}x rounding; algebraic, no step refinement applies). "
                                        "Term by term the identity needs R_l^T R_j (proved), not R_l^T R_i.")
    return claim.result("inconclusive", samples=budget.samples, seed=budget.seed, message="no failing term found")


def check_eq27(budget: Budget, *, reading: str = "a") -> ClaimResult:
    """(27) under ``reading``: (i) equals the left side of (25) on every configuration,
    (ii) vanishes on the equilibria of (24)."""
    claim = _claim("proof.eq27" if reading == "a" else f"proof.eq27.reading_{reading}")
    cfgs = _configs(budget, 27)
    on_eq = [{"claim": "proof.eq27", "reading": reading, "requires_eq24": True, **c} for c in cfgs
             if c["config"] in ("antipodal-tree", "twisted-ring", "synchronized")]
    general = [{"claim": "proof.eq27", "reading": reading, "compare": "eq25", **c} for c in cfgs]
    r0 = _algebraic_result(claim, budget, on_eq, proof=None, strategy="(24)-equilibria: antipodal trees, twisted rings, synchronized")
    r1 = _algebraic_result(claim, budget, general, proof=None, strategy="Haar, cone and equilibrium configurations")
    zero_ok, equal_ok = r0.verdict != "violated", r1.verdict != "violated"
    details = {"vanishes_on_equilibria": zero_ok, "equals_lhs_of_25": equal_ok, "reading": L.EQ27_READINGS[reading]}
    if not zero_ok:
        return claim.result("violated", samples=len(on_eq), seed=budget.seed, worst_margin=r0.worst_margin,
                            tolerance=r0.tolerance, counterexample=r0.counterexample, details=details,
                            message=f"does not vanish on a (24)-equilibrium ({r0.counterexample['config']}): {r0.message}")
    proofs = {"a": ["proof.eq27.a_term", "proof.eq26.edge"], "b": ["proof.eq27.b_equals_a", "proof.eq27.a_term"],
              "d": ["proof.eq27.d_term", "proof.eq26.edge"]}.get(reading, [])
    sym = {p: _symbolic(p) for p in proofs}
    details["symbolic"] = sym
    proved = bool(sym) and all(s["verdict"] == "proved" for s in sym.values())
    if equal_ok:
        return claim.result("proved" if proved else "holds-on-samples", samples=len(general), seed=budget.seed,
                            worst_margin=min(r0.worst_margin, r1.worst_margin), tolerance=r1.tolerance, details=details,
                            message="equals the left side of (25) on every configuration (sympy term identity + (26)), "
                                    "hence = 0 wherever (24) holds")
    msg = ("vanishes identically (sympy: the bracket is tr(R_l^T R_i) - tr(R_l^T R_j), zero after (26)) but is NOT the "
           "left side of (25) (counterexample attached): vacuous, (28) cannot follow from it")
    return claim.result("proved" if proved else "holds-on-samples", samples=len(general), seed=budget.seed,
                        worst_margin=r0.worst_margin, tolerance=r0.tolerance, details={**details, "not_eq25": r1.counterexample},
                        message=msg)


def check_eq28(budget: Budget, *, eigenvalue: str = "min", coefficient: float = 0.25) -> ClaimResult:
    claim = _claim("proof.eq28")
    cfgs = _configs(budget, 28)
    cases = [{"claim": "proof.eq28", "eigenvalue": eigenvalue, "coefficient": coefficient, **c} for c in cfgs]
    res = _algebraic_result(claim, budget, cases, proof=None, strategy="random connected graphs; Haar, cone, equilibria")
    margins = {"assumption holds": [], "assumption fails": []}
    for c in cfgs:
        R = _R(c)
        lhs, rhs, scale = L.eq28_sides(R, L.ordered_pairs(_net(c)), eigenvalue=eigenvalue, coefficient=coefficient)
        key = "assumption holds" if L.theorem2_margin(R) > 0 else "assumption fails"
        margins[key].append(float(lhs - rhs))
    res.details["lhs_minus_rhs_min"] = {k: (min(v) if v else None) for k, v in margins.items()}
    res.details["counts"] = {k: len(v) for k, v in margins.items()}
    if res.verdict == "violated":
        return res
    return claim.result("holds-on-samples", samples=res.samples, seed=budget.seed, worst_margin=res.worst_margin,
                        tolerance=res.tolerance, details=res.details,
                        message=f"holds on {len(cfgs)} configurations, including {len(margins['assumption fails'])} that "
                                "violate Theorem 2's assumption: tr(S (I - J)) >= lambda_min(S) tr(I - J) for any symmetric "
                                "S because sym(I - R_j^T R_i) is PSD; the assumption is needed only for the conclusion")


def check_eq28_conclusion(budget: Budget) -> ClaimResult:
    """(24) + (28) => tr(I - R_j^T R_i) = 0 on every edge: under Theorem 2's assumption."""
    claim = _claim("proof.eq28.conclusion")
    cfgs = [c for c in _configs(budget, 281, kinds=("equilibrium",))]
    holds, breaks = [], []
    for c in cfgs:
        R, net = _R(c), _net(c)
        pr = L.ordered_pairs(net)
        gap = float(np.max(3.0 - np.trace(np.swapaxes(R[pr[1]], -1, -2) @ R[pr[0]], axis1=-2, axis2=-1)))
        (holds if L.theorem2_margin(R) > 1e-9 else breaks).append((gap, c))
    worst = max((g for g, _ in holds), default=0.0)
    ce = max(breaks, key=lambda x: x[0], default=None)
    if worst > 1e-9:
        c = max(holds, key=lambda x: x[0])[1]
        return claim.result("violated", samples=len(cfgs), seed=budget.seed, worst_margin=1e-9 - worst, tolerance=1e-9,
                            counterexample={"kind": "algebraic-identity", **c, "claim": "proof.eq28.conclusion"},
                            message="an equilibrium satisfying the assumption is not synchronized")
    return claim.result("conditional", samples=len(cfgs), seed=budget.seed, worst_margin=1e-9 - worst, tolerance=1e-9,
                        counterexample=None if ce is None else {"kind": "algebraic-identity", **ce[1], "claim": "proof.eq28.conclusion"},
                        details={"assumption_holds": len(holds), "assumption_fails": len(breaks),
                                 "twisted_ring_example": next(({**c, "claim": "proof.eq28.conclusion", "kind": "algebraic-identity"}
                                                               for _, c in breaks if c["config"] == "twisted-ring"), None),
                                 "max_edge_trace_gap_without_assumption": None if ce is None else ce[0]},
                        message=f"on {len(holds)} equilibria of (24) meeting Theorem 2's assumption every "
                                f"tr(I - R_j^T R_i) = 0; without it (antipodal trees, twisted rings: {len(breaks)} cases) "
                                "equilibria of (24) are not synchronized (attached: the worst)")


def check_eq24(budget: Budget, *, graphs: str = "trees") -> ClaimResult:
    """On a tree, (24) forces every skew_vee(R_j^T R_i) = 0: node sums are (B kron I) x with B
    the incidence matrix (full column rank on trees), so |x| <= |sums| / sigma_min(B)."""
    claim = _claim("proof.eq24")
    cfgs = _configs(budget, 24, trees_only=graphs == "trees")
    cases, sig = [], []
    for c in cfgs:
        net = _net(c)
        s = np.linalg.svd(L.incidence(net), compute_uv=False)
        smin = float(s[-1]) if net.n_edges <= net.n else 0.0
        sig.append(smin)
        bound = 1.0 / smin if smin > 1e-12 else 0.0   # cyclic: no bound, so the implication is tested at equality
        cases.append({"claim": "proof.eq24", "bound": bound, **c})
    res = _algebraic_result(claim, budget, cases, proof=None, strategy=f"{graphs}: Haar, cone and (24)-equilibria")
    res.details["min_sigma_incidence"] = min(sig)
    if res.verdict == "violated":
        return res
    return claim.result("holds-on-samples", samples=res.samples, seed=budget.seed, worst_margin=res.worst_margin,
                        tolerance=res.tolerance, details=res.details,
                        message="on trees |skew_vee| <= |node sums| / sigma_min(incidence) on every sample, so (24) "
                                "forces skew_vee(R_j^T R_i) = 0; note antipodal trees (angle pi) satisfy it unsynchronized. "
                                "The limit (22)->(24) is analysis, checked by the simulation claims, not here")


# ============================================================================ Lemma 1
STORAGE = {"paper": so3.phi, "phi_without_half": lambda R: 2.0 * so3.phi(R), "half_phi": lambda R: 0.5 * so3.phi(R)}
W_REL = {"paper": L.relative_velocity,
         "flipped_w_ij": lambda Ri, Rj, wi, wj: np.asarray(wi) - L.relative_velocity(Ri, Rj, 0.0 * np.asarray(wi), wj)}


def _lemma1_levels(Ri0, Rj0, sig_i, sig_j, t_end, N, storage, w_rel) -> dict:
    return L.lemma1_levels(Ri0, Rj0, sig_i, sig_j, t_end, N, storage=STORAGE[storage], w_rel=W_REL[w_rel])


def _lemma1_case(case: dict) -> dict:
    sig_i, sig_j = L.TrigSignal.from_dict(case["signal_i"]), L.TrigSignal.from_dict(case["signal_j"])
    lv = _lemma1_levels(so3.exp(np.asarray(case["R_i0"])), so3.exp(np.asarray(case["R_j0"])), sig_i, sig_j,
                        float(case["t_end"]), int(case["steps"]), case.get("storage", "paper"), case.get("w_rel", "paper"))
    key, tol = ("r", "tol_r") if case["property"] == "eq5" else ("p", "tol_p")
    vals = [float(x) for x in lv[key]]
    tol_v, floor = float(lv[tol]), float(lv["floor"])
    if case["property"] == "eq5":
        violated = abs(vals[2]) > 10 * tol_v and all(abs(v) > 10 * floor for v in vals) and len({np.sign(v) for v in vals}) == 1
    else:
        violated = vals[2] < -10 * tol_v and all(v < -10 * floor for v in vals)
    return {"claim": case["claim"], "values_N_2N_4N": vals, "error_estimate": tol_v, "rounding_floor": floor,
            "violated": bool(violated), "note": "RKMK4 kinematics and Simpson at N, 2N, 4N steps; estimate |x_2N - x_4N|"}


def _lemma1_check(claim_id: str, prop: str, budget: Budget, storage: str, w_rel: str) -> ClaimResult:
    claim = _claim(claim_id)
    rng = _rng(budget, 5 if prop == "eq5" else 55)
    N = {"quick": 16, "default": 32, "thorough": 64}[budget.level]
    chunk = 8
    worst, worst_tol, n_done, bad = np.inf, None, 0, None
    while n_done < budget.samples:
        b = min(chunk, budget.samples - n_done)
        t_end = float(rng.uniform(0.5, 3.0))
        Ri0 = so3.random_rotations(rng, (b,))
        Rj0 = Ri0 @ S.draw_rotations(rng, (b,), edge_weight=0.5)        # relative attitude near 0 / pi often
        sig_i = S.draw_trig_signal(rng, (b,), order=int(rng.integers(0, 4)), max_frequency=2.0)
        sig_j = S.draw_trig_signal(rng, (b,), order=int(rng.integers(0, 4)), max_frequency=2.0)
        lv = _lemma1_levels(Ri0, Rj0, sig_i, sig_j, t_end, N, storage, w_rel)
        val, tol = (lv["r"][2], lv["tol_r"]) if prop == "eq5" else (lv["p"][2], lv["tol_p"])
        m = tol - np.abs(val) if prop == "eq5" else val + tol
        k = int(np.argmin(m))
        if m[k] < worst:
            worst, worst_tol = float(m[k]), float(tol[k])
        if bad is None:
            for k in np.argsort(m):
                if m[k] >= 0:
                    break
                sl = lambda sig: {"c0": sig.c0[k].tolist(), "a": sig.a[k].tolist(), "b": sig.b[k].tolist(), "nu": sig.nu}
                case = {"claim": claim_id, "property": prop, "storage": storage, "w_rel": w_rel, "t_end": t_end, "steps": N,
                        "R_i0": so3.log(Ri0[k]).tolist(), "R_j0": so3.log(Rj0[k]).tolist(),
                        "signal_i": sl(sig_i), "signal_j": sl(sig_j)}
                if _lemma1_case(case)["violated"]:
                    bad = case
                    break
        n_done += b
    details = {"strategy": "R_i(0) Haar, R_j(0) = R_i(0) E with E Haar / near 0 / near pi; trigonometric signals of "
                           "order 0-3, |coef| <= 2, base frequency <= 2 rad/s; t in [0.5, 3] s",
               "steps": [N, 2 * N, 4 * N], "margin": "error estimate minus |residual|" if prop == "eq5" else
               "min_t [int_0^t + phi(0)] plus its error estimate"}
    if prop == "eq5":
        cw = _lemma1_constant(budget, storage, w_rel)
        details["constant_velocity"] = cw
    if bad is not None or (prop == "eq5" and cw["bad"] is not None):
        if bad is not None:
            keys = ("signal_i.a", "signal_i.b", "signal_j.a", "signal_j.b", "R_i0", "R_j0", "signal_i.c0", "signal_j.c0")
            small = _shrink(bad, lambda c: _lemma1_case(c)["violated"], keys, budget_tries=60)
            rep = _lemma1_case(small)
            ce = {"kind": "lemma1-kinematics", **small, **{k: rep[k] for k in ("values_N_2N_4N", "error_estimate")}}
            msg = (f"value at 4N steps {rep['values_N_2N_4N'][2]:.3g} vs error estimate {rep['error_estimate']:.2g} "
                   "(persists at N, 2N, 4N)")
        else:
            ce, msg = cw["bad"], f"constant velocities: residual {cw['bad']['residual']:.3g} > 1e-12"
        return claim.result("violated", samples=budget.samples, seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            counterexample=ce, details=details, message=msg)
    if prop == "eq5":
        details["symbolic_differential_form"] = _symbolic("lemma1.differential") if storage == w_rel == "paper" else None
    msg = (f"{budget.samples} smooth-signal cases within the integrator's own error estimate"
           + (f"; {cw['samples']} constant-velocity cases max |residual| {cw['max_residual']:.2g} <= 1e-12" if prop == "eq5" else "")
           + ("; the integrand is an exact derivative (sympy)" if prop == "eq5" and storage == w_rel == "paper" else ""))
    return claim.result("holds-on-samples", samples=budget.samples, seed=budget.seed, worst_margin=worst,
                        tolerance=worst_tol, details=details, message=msg)


def _lemma1_constant(budget: Budget, storage: str, w_rel: str) -> dict:
    rng = _rng(budget, 50)
    b = budget.samples
    Ri0 = so3.random_rotations(rng, (b,))
    Rj0 = Ri0 @ S.draw_rotations(rng, (b,), edge_weight=0.5)
    wi, wj = rng.uniform(-2, 2, (b, 3)), rng.uniform(-2, 2, (b, 3))
    t_end = float(rng.uniform(0.5, 3.0))
    d = L.lemma1_constant_sides(Ri0, Rj0, wi, wj, t_end, storage=STORAGE[storage], w_rel=W_REL[w_rel])
    r = np.abs(d["residual"])
    k = int(np.argmax(r))
    bad = None
    if r[k] > 1e-12:
        bad = {"kind": "lemma1-constant", "claim": "lemma1.eq5", "storage": storage, "w_rel": w_rel, "t_end": t_end,
               "R_i0": so3.log(Ri0[k]).tolist(), "R_j0": so3.log(Rj0[k]).tolist(), "w_i": wi[k].tolist(),
               "w_j": wj[k].tolist(), "residual": float(d["residual"][k])}
    return {"samples": b, "max_residual": float(r[k]), "tolerance": 1e-12, "bad": bad,
            "method": "closed form R(t) = R(0) exp(t w); composite Gauss-Legendre"}


def replay_lemma1_constant(case: dict) -> dict:
    d = L.lemma1_constant_sides(so3.exp(np.asarray(case["R_i0"])), so3.exp(np.asarray(case["R_j0"])),
                                np.asarray(case["w_i"]), np.asarray(case["w_j"]), float(case["t_end"]),
                                storage=STORAGE[case.get("storage", "paper")], w_rel=W_REL[case.get("w_rel", "paper")])
    return {"claim": "lemma1.eq5", "residual": float(d["residual"]), "violated": bool(abs(d["residual"]) > 1e-12)}


def check_lemma1_eq5(budget: Budget, *, storage: str = "paper", w_rel: str = "paper") -> ClaimResult:
    return _lemma1_check("lemma1.eq5", "eq5", budget, storage, w_rel)


def check_lemma1_passivity(budget: Budget, *, storage: str = "paper", w_rel: str = "paper") -> ClaimResult:
    return _lemma1_check("lemma1.passivity", "passivity", budget, storage, w_rel)


# ============================================================================ Lemma 2
def _poly_cases(rng: np.random.Generator, n: int) -> list[dict]:
    out = []
    for k in range(n):
        p, q, deg = int(rng.integers(1, 4)), int(rng.integers(1, 4)), int(rng.integers(0, 4))
        kind = ("general", "B=cA", "constant A", "small")[k % 4]
        if kind == "constant A":
            deg = 0
        rat = lambda: str(Fraction(int(rng.integers(-5, 6)), int(rng.integers(1, 5))) / (10 if kind == "small" else 1))
        A = [[[rat() for _ in range(q)] for _ in range(p)] for _ in range(deg + 1)]
        if kind == "B=cA":
            c = Fraction(int(rng.integers(0, 5)), 2)
            B = [[[str(c * Fraction(x)) for x in row] for row in M] for M in A]
        else:
            B = [[[rat() for _ in range(q)] for _ in range(p)] for _ in range(int(rng.integers(0, 4)) + 1)]
        t_end = str(Fraction(int(rng.integers(1, 7)), 2))
        out.append({"kind": "lemma2-exact", "A": A, "B": B, "t_end": t_end, "case": kind})
    return out


def replay_lemma2(case: dict) -> dict:
    from ..symbolic import lemma2_exact_fractions

    r = lemma2_exact_fractions(case["A"], case["B"], Fraction(case["t_end"]), factor8=Fraction(case.get("factor8", "1")),
                               no_sqrt7=case.get("variant") == "no_sqrt")
    prop = case.get("property", "eq8")
    return {"property": prop, "holds": r[f"{prop}_holds"], "exact": r, "note": "exact rational arithmetic: no rounding"}


def _smooth(rng: np.random.Generator, b: int, p: int, q: int) -> L.SmoothMatrixFunction:
    return L.SmoothMatrixFunction(C=rng.uniform(-2, 2, (4, b, p, q)), nu=float(rng.uniform(0.2, 4)),
                                  p=float(rng.uniform(0, 6.3)), lam=float(rng.uniform(0, 2)), mu=float(rng.uniform(0.2, 4)))


def _lemma2_check(claim_id: str, prop: str, budget: Budget, *, factor8: Fraction = Fraction(1), variant: str = "paper") -> ClaimResult:
    from ..symbolic import lemma2_exact_fractions

    claim = _claim(claim_id)
    rng = _rng(budget, 7 if prop == "eq7" else 8)
    n_exact = min(budget.samples, {"quick": 20, "default": 100, "thorough": 1000}[budget.level])
    cases = _poly_cases(rng, n_exact)
    worst, bad = np.inf, None
    eq_cases = []
    for c in cases:
        r = lemma2_exact_fractions(c["A"], c["B"], Fraction(c["t_end"]), factor8=factor8, no_sqrt7=variant == "no_sqrt")
        m = r[f"{prop}_margin"]
        worst = min(worst, m)
        if c["case"] == ("B=cA" if prop == "eq7" else "constant A"):
            eq_cases.append((c["case"], m))
        if not r[f"{prop}_holds"] and bad is None:
            bad = {**c, "property": prop, "factor8": str(factor8), "variant": variant, "exact": r}
    # (b) smooth, non-polynomial, by quadrature with an error estimate (8, 16, 32 nodes per panel)
    smooth_worst, smooth_bad, eq_smooth = np.inf, None, []
    n_smooth = budget.samples
    for start in range(0, n_smooth, 10):
        b = min(10, n_smooth - start)
        p, q = int(rng.integers(1, 4)), int(rng.integers(1, 4))
        A = _smooth(rng, b, p, q)
        Bf = _smooth(rng, b, p, q)
        cfac = rng.uniform(0, 2, b)
        Bfn = (lambda t, A=A, cfac=cfac: cfac[:, None, None] * A(t)) if start % 20 == 0 else Bf
        t_end = float(rng.uniform(0.5, 4))
        panels = int(np.ceil(t_end * max(A.nu, A.mu, Bf.nu, Bf.mu, 1.0))) + 1
        ms = []
        for nodes in (8, 16, 32):
            I = L.lemma2_integrals(A, Bfn, t_end, nodes, panels=panels)
            ms.append(L.eq7_margin(I["IAB"], I["IAA"], I["IBB"]) if prop == "eq7"
                      else L.eq8_margin(I["intA"], I["IAA"], t_end, factor=float(factor8)))
        scale = 1.0 + I["IAA"] + I["IBB"] + np.abs(I["IAB"])
        est = np.abs(ms[1] - ms[2]) + ROUND * scale
        smooth_worst = min(smooth_worst, float(np.min(ms[2] + est)))
        if start % 20 == 0 and prop == "eq7":
            eq_smooth.extend((np.abs(ms[2]) / scale).tolist())
        viol = (ms[2] < -10 * est) & (ms[1] < -10 * est) & (ms[0] < -10 * est)
        if viol.any() and smooth_bad is None:
            smooth_bad = {"t_end": t_end, "index": int(np.argmax(viol)), "margins_8_16_32": [float(m[np.argmax(viol)]) for m in ms]}
    # constant A in (8): equality to rounding (smooth part, C1..C3 = 0)
    if prop == "eq8":
        C = rng.uniform(-2, 2, (8, 2, 3))
        I = L.lemma2_integrals(lambda t: np.broadcast_to(C, (len(t),) + C.shape), lambda t: np.broadcast_to(C, (len(t),) + C.shape), 2.0, 4)
        eq_smooth = (np.abs(L.eq8_margin(I["intA"], I["IAA"], 2.0)) / (1 + 2.0 * I["IAA"])).tolist()
    details = {"exact_samples": n_exact, "smooth_samples": n_smooth, "exact_worst_margin": worst,
               "smooth_worst_margin_plus_estimate": smooth_worst,
               "equality_cases_exact": {k: max(abs(m) for kk, m in eq_cases if kk == k) for k in {kk for kk, _ in eq_cases}},
               "equality_cases_float_max_rel": max(eq_smooth) if eq_smooth else None,
               "strategy": "exact: random rational polynomial matrices, shapes 1-3 x 1-3, degree 0-3, t in {1/2..3}, "
                           "with B = cA / constant A / small-norm cases; smooth: C0 + C1 sin + C2 exp + C3 t cos, "
                           "Gauss-Legendre 8/16/32 nodes per panel"}
    if bad is not None:
        return claim.result("violated", samples=n_exact + n_smooth, seed=budget.seed, worst_margin=worst, tolerance=0.0,
                            counterexample=bad, details=details,
                            message=f"exact rational counterexample ({bad['case']}): margin {bad['exact'][prop + '_margin']:.3g} < 0 "
                                    "(exact arithmetic, no rounding or quadrature error)")
    if smooth_bad is not None:
        return claim.result("inconclusive", samples=n_exact + n_smooth, seed=budget.seed, worst_margin=smooth_worst,
                            details={**details, "smooth_failure": smooth_bad},
                            message="a smooth case fails beyond its quadrature estimate while every exact case holds")
    return claim.result("holds-on-samples", samples=n_exact + n_smooth, seed=budget.seed, worst_margin=min(worst, smooth_worst),
                        tolerance=0.0, details=details,
                        message=f"{n_exact} exact rational cases (no quadrature error) and {n_smooth} smooth cases within "
                                "their quadrature estimates; equality cases reach equality "
                                + ("(B = cA: exactly 0)" if prop == "eq7" else "(constant A: exactly 0)"))


def check_lemma2_eq7(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    return _lemma2_check("lemma2.eq7", "eq7", budget, variant=variant)


def check_lemma2_eq8(budget: Budget, *, factor: Fraction | str = Fraction(1)) -> ClaimResult:
    return _lemma2_check("lemma2.eq8", "eq8", budget, factor8=Fraction(factor))


def check_lemma2_eq8_sharp(budget: Budget) -> ClaimResult:
    claim = _claim("lemma2.eq8_sharp")
    found = {}
    for c in ("1/2", "9/10", "99/100", "999/1000", "999999/1000000"):
        r = check_lemma2_eq8(Budget(samples=min(budget.samples, 8), seed=budget.seed, level="quick"), factor=c)
        found[c] = r.counterexample if r.verdict == "violated" else None
    sym = _symbolic("lemma2.eq8_constant")
    ok = sym["verdict"] == "proved" and all(v is not None for v in found.values())
    return claim.result("proved" if ok else "inconclusive", samples=len(found), seed=budget.seed,
                        details={"symbolic": sym, "counterexamples_for_c": found},
                        message="sympy: (8) is an equality for every constant A, so c*t fails for every c < 1; the check "
                                f"found an exact counterexample for c = {', '.join(found)}")


# ============================================================================ ledger
def _eq27_reading(r: str):
    return lambda budget: check_eq27(budget, reading=r)


_METHOD_SYM = "sympy (quaternion-parametrised rotations, exact polynomial reduction) + numeric samples"
_SPECS = [
    ("model.eq3", check_eq3, _METHOD_SYM, None),
    ("model.eq4", check_eq4, "sympy (generic matrices; Rodrigues) + numeric samples", None),
    ("model.trace_kinetic", check_trace_kinetic, _METHOD_SYM, None),
    ("model.trace_hat", check_trace_hat, "sympy (generic A) + numeric samples", None),
    ("lemma1.eq5", check_lemma1_eq5, "RKMK4 kinematics with trigonometric-polynomial signals, Simpson, N/2N/4N step "
     "error estimate; constant velocities in closed form (exp) to 1e-12; sympy: integrand = d/dt phi", None),
    ("lemma1.passivity", check_lemma1_passivity, "as lemma1.eq5, running integral + phi(0) >= 0 over the grid", None),
    ("lemma2.eq7", check_lemma2_eq7, "exact rational arithmetic on polynomial matrices + Gauss-Legendre on smooth ones", None),
    ("lemma2.eq8", check_lemma2_eq8, "exact rational arithmetic on polynomial matrices + Gauss-Legendre on smooth ones", None),
    ("lemma2.eq8_sharp", check_lemma2_eq8_sharp, "sympy (constant A gives equality) + exact counterexamples for c < 1",
     ("lemma2", "(8)", "the factor t in (8) is sharp: for every c < 1, c*t in place of t fails on some A")),
    ("proof.eq15", check_eq15, "sympy per edge (both orientations) + random trees and cyclic graphs", None),
    ("proof.eq17", check_eq17, "sympy (generic matrices) + numeric samples", None),
    ("proof.eq24", check_eq24, "incidence-matrix bound |skew_vee| <= |node sums| / sigma_min(B) on random trees and "
     "on (24)-equilibria (antipodal trees)", None),
    ("proof.eq25", check_eq25, "sympy: middle step and corrected term identity; (26) relabelling; numeric samples", None),
    ("proof.eq25.reading_b", check_eq25_termwise, "numeric search for a failing term; sympy finds a non-zero residual",
     ("proof-steps", "(25)", "reading b: the last equality of (25) term by term, skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = "
      "1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i] for each i, l, j")),
    ("proof.eq26", check_eq26, "sympy per edge and on four graphs + numeric samples", None),
    ("proof.eq27", _eq27_reading("a"), "sympy term identity + (26); numeric on general configurations and (24)-equilibria", None),
    ("proof.eq27.reading_b", _eq27_reading("b"), "sympy (cyclic trace) + numeric",
     ("proof-steps", "(27)", "reading b: " + L.EQ27_READINGS["b"] + " sums to 0")),
    ("proof.eq27.reading_c", _eq27_reading("c"), "numeric on (24)-equilibria",
     ("proof-steps", "(27)", "reading c: " + L.EQ27_READINGS["c"] + " sums to 0")),
    ("proof.eq27.reading_d", _eq27_reading("d"), "sympy term identity + (26); numeric",
     ("proof-steps", "(27)", "reading d: " + L.EQ27_READINGS["d"] + " sums to 0")),
    ("proof.eq28", check_eq28, "numeric on random connected graphs: Haar (assumption mostly fails), cone (holds), "
     "(24)-equilibria", None),
    ("proof.eq28.conclusion", check_eq28_conclusion, "(24)-equilibria with and without Theorem 2's assumption",
     ("proof-steps", "(28)", "from (25) = 0 and (28): tr(I - R_j^T R_i) = 0 on every edge (needs R_l^T R_i + R_i^T R_l > 0)")),
]


def _build_claims() -> tuple[Claim, ...]:
    from ..claims import PAPER_CLAIMS

    stubs = {c.id: c for c in PAPER_CLAIMS}
    out = []
    for cid, fn, method, new in _SPECS:
        if new is None:
            st = stubs[cid]
            out.append(Claim(id=cid, group=st.group, equation=st.equation, statement=st.statement, method=method, check=fn))
        else:
            group, eq, statement = new
            out.append(Claim(id=cid, group=group, equation=eq, statement=statement, method=method, check=fn))
    return tuple(out)


CLAIMS = _build_claims()
_BY_ID = {c.id: c for c in CLAIMS}


def _claim(cid: str) -> Claim:
    return _BY_ID[cid]


def replay_lemma1(case: dict) -> dict:
    return _lemma1_case(case)


#: Mutants (deliberately wrong variants) each check accepts; see tests/test_lemma_mutants.py.
MUTANTS = {
    "lemma1.eq5": {"storage": "phi_without_half"},
    "lemma1.eq5/flip": {"w_rel": "flipped_w_ij"},
    "lemma1.passivity": {"w_rel": "flipped_w_ij"},
    "lemma1.passivity/half": {"storage": "half_phi"},
    "model.eq3": {"w_rel": "flipped_w_ij"},
    "model.eq4": {"variant": "angle_for_sine"},
    "model.trace_kinetic": {"variant": "factor1"},
    "model.trace_hat": {"variant": "sign"},
    "proof.eq17": {"variant": "sign"},
    "lemma2.eq7": {"variant": "no_sqrt"},
    "lemma2.eq8": {"factor": "1/2"},
    "proof.eq15": {"pairs": "directed"},
    "proof.eq26": {"pairs": "directed"},
    "proof.eq25": {"pairs": "directed"},
    "proof.eq24": {"graphs": "any"},
    "proof.eq28": {"eigenvalue": "max"},
}

def _guarded(kind: str, fn: Callable[[dict], dict]) -> Callable[[dict], dict]:
    """A replayer that turns a malformed case into a ConfigError naming the field (exit 2)."""
    def run(case: dict) -> dict:
        try:
            return fn(case)
        except KeyError as exc:
            raise ConfigError(f"{kind} case: missing field {exc}") from None
        except (ValueError, TypeError, IndexError, ZeroDivisionError, AttsyncError) as exc:
            raise ConfigError(f"{kind} case: bad value ({type(exc).__name__}: {exc})") from None
    return run


REPLAYERS = {kind: _guarded(kind, fn) for kind, fn in {
    "algebraic-identity": replay_algebraic,
    "lemma1-kinematics": replay_lemma1,
    "lemma1-constant": replay_lemma1_constant,
    "lemma2-exact": replay_lemma2,
}.items()}
