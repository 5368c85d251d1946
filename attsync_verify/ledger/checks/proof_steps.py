"""Model identities and proof steps (3), (4), (15)-(28): the algebraic checks behind
:mod:`attsync_verify.ledger.checks.lemmas` (split out of it to keep modules short; the ledger,
mutants and replayers stay there). Cases, shrinking and the ``algebraic-identity`` replay
live here because every algebraic check shares them.
"""

from __future__ import annotations

from typing import Callable
import numpy as np
from ...analysis import lemmas as L
from ...core import so3
from ...analysis import sampling as S
from ..claims import Budget, Claim, ClaimResult
from ...analysis import exact as X
from ...errors import ConfigError
from ._lemma_meta import claim_meta
from ...core.network import Network, network_from

EPS = float(np.finfo(np.float64).eps)
W_REL = {"paper": L.relative_velocity,
         "flipped_w_ij": lambda Ri, Rj, wi, wj: np.asarray(wi) - L.relative_velocity(Ri, Rj, 0.0 * np.asarray(wi), wj)}
ROUND = 64.0 * EPS          # rounding level per unit of scale for the algebraic identities
LEVEL = {"quick": 0, "default": 1, "thorough": 2}


def _claim(cid: str) -> Claim:
    """The ledger's claim ``cid`` (its metadata; the results carry the claim's fields)."""
    return claim_meta(cid)


def case_rng(budget: Budget, salt: int) -> np.random.Generator:
    return np.random.default_rng([budget.seed, salt])


def symbolic_proof(name: str) -> dict:
    from ...analysis.symbolic import run_proof  # sympy only on demand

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
    if which in ("proof.eq24.tree", "proof.eq24"):   # "proof.eq24": cases saved before the split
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


def shrink_case(case: dict, fails: Callable[[dict], bool], keys: tuple[str, ...], budget_tries: int = 200) -> dict:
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
        small = shrink_case(bad, _violated_algebraic, tuple(k for k in shrink_keys if k in bad))
        rep = replay_algebraic(small)
        ce = {"kind": "algebraic-identity", **small, "residual": rep["residual"], "rounding_level": rep["rounding_level"]}
        return claim.result("violated", samples=len(cases), seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            counterexample=ce, details=details, certificate="numerical",
                            message=f"residual {rep['residual']:.3g} = {rep['ratio']:.3g}x the rounding level "
                                    "(algebraic, in floats: certificate numerical; no step refinement applies)")
    paper = all(c.get("variant", "paper") == "paper" and c.get("pairs", "undirected") == "undirected" for c in cases)
    proofs = {name: symbolic_proof(name) for name in (proof or [])} if paper else {}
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
    rng = case_rng(budget, 3)
    cases = [{"claim": "model.eq3", "variant": w_rel, "R": _rv(S.draw_rotations(rng, (2,))),
              "w": rng.uniform(-3, 3, (2, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.eq3"), budget, cases, proof=["model.eq3"], strategy="Haar+edge rotations, |w_k| <= 3")


def check_eq4(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = case_rng(budget, 4)
    cases = [{"claim": "model.eq4", "variant": variant, "R": (S.draw_unit_vectors(rng, (1,)) * rng.uniform(0, np.pi)).tolist()}
             for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.eq4"), budget, cases, proof=["model.eq4"], shrink_keys=("R",),
                             strategy="axis uniform, angle uniform in [0, pi]")


def check_trace_kinetic(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = case_rng(budget, 5)
    cases = [{"claim": "model.trace_kinetic", "variant": variant, "R": _rv(S.draw_rotations(rng, (1,))),
              "w": rng.uniform(-3, 3, (1, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.trace_kinetic"), budget, cases, proof=["model.trace_kinetic"], strategy="Haar+edge rotations")


def check_trace_hat(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = case_rng(budget, 6)
    cases = [{"claim": "model.trace_hat", "variant": variant, "R": [[0.0, 0.0, 0.0]], "A": rng.uniform(-2, 2, (3, 3)).tolist(),
              "w": rng.uniform(-3, 3, (1, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("model.trace_hat"), budget, cases, proof=["model.trace_hat"], shrink_keys=("A", "w"),
                             strategy="A uniform in [-2, 2]^9 (any 3x3)")


def check_eq17(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    rng = case_rng(budget, 17)
    cases = [{"claim": "proof.eq17", "variant": variant, "R": _rv(S.draw_rotations(rng, (3,))),
              "w": rng.uniform(-3, 3, (1, 3)).tolist()} for _ in range(budget.samples)]
    return _algebraic_result(_claim("proof.eq17"), budget, cases, proof=["proof.eq17"],
                             strategy="R_i, R_j, R_j(t-T) Haar+edge rotations")


# ============================================================================ graph configurations
def _configs(budget: Budget, salt: int, *, trees_only: bool = False, kinds=("haar", "cone", "equilibrium")):
    """Random connected graphs (trees and cyclic) with configurations: Haar+edge rotations
    (Theorem 2's assumption mostly fails), a cone of half-angle < pi/4 (it holds), and
    equilibria of (24) (antipodal trees, twisted rings, synchronized)."""
    rng = case_rng(budget, salt)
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
    return _algebraic_result(_claim("proof.eq26"), budget, cases, proof=["proof.eq26.reindex"],
                             strategy="random connected graphs; Haar, cone and equilibrium configurations",
                             note="sympy re-indexes the double sum over a symbolic number of nodes with a symmetric "
                                  "adjacency matrix: every undirected graph, any matrices.")


def check_eq25(budget: Budget, *, pairs: str = "undirected") -> ClaimResult:
    cases = [{"claim": "proof.eq25", "pairs": pairs, **c} for c in _configs(budget, 25)]
    res = _algebraic_result(_claim("proof.eq25"), budget, cases,
                            proof=["proof.eq25.middle", "proof.eq25.term_corrected", "proof.eq26.reindex"],
                            strategy="random connected graphs; Haar, cone and (24)-equilibria",
                            note="The last equality holds only after summing over the graph (it uses (26), which the "
                                 "paper states after (25)); '= 0' is (24) substituted.")
    if res.verdict == "violated":
        return res
    eq = [c for c in cases if c["config"] in ("antipodal-tree", "twisted-ring", "synchronized")]
    zero = max((abs(float(L.eq25_parts(_R(c), L.ordered_pairs(_net(c)))["lhs"])) for c in eq), default=0.0)
    res.details["max_abs_lhs_on_equilibria"] = zero
    return res


#: rational rotations (quaternions) of the exact configurations below
EXACT_QUATERNIONS = ((1, 0, 0, 0), (1, 1, 0, 0), (1, 0, 1, 1))


def exact_eq25_term_case(quaternions=EXACT_QUATERNIONS, edges=((1, 2), (2, 3))) -> dict:
    """(25) reading b term by term, exactly: rotations from rational quaternions on a path; the term
    ``(l, i, j)`` with the largest exact difference between the two sides."""
    Rs = [X.rotation_from_quaternion(q) for q in quaternions]
    e0 = [(a - 1, b - 1) for a, b in edges]
    terms = X.eq25_terms(Rs, e0)
    (l, i, j), (lhs, printed) = max(terms.items(), key=lambda kv: abs(kv[1][0] - kv[1][1]))
    return {"kind": "exact-eq25-term", "claim": "proof.eq25.reading_b", "quaternions": [list(map(str, q)) for q in quaternions],
            "edges": [list(e) for e in edges], "term": {"l": l + 1, "i": i + 1, "j": j + 1},
            "lhs": str(lhs), "printed": str(printed), "difference": str(lhs - printed)}


def replay_exact_eq25_term(case: dict) -> dict:
    try:
        Rs = [X.rotation_from_quaternion(q) for q in case["quaternions"]]
        e0 = [(int(a) - 1, int(b) - 1) for a, b in case["edges"]]
        key = (int(case["term"]["l"]) - 1, int(case["term"]["i"]) - 1, int(case["term"]["j"]) - 1)
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"exact-eq25-term case: missing or malformed field {exc}") from None
    terms = X.eq25_terms(Rs, e0)
    if key not in terms:
        raise ConfigError(f"exact-eq25-term case: term {case['term']} is not (node, ordered pair) of the graph")
    lhs, printed = terms[key]
    return {"claim": case.get("claim"), "lhs": str(lhs), "printed": str(printed), "difference": str(lhs - printed),
            "violated": lhs != printed, "certificate": "exact"}


def check_eq25_termwise(budget: Budget) -> ClaimResult:
    """Reading b of (25): the last equality term by term. Exact: rational rotations on a path."""
    claim = _claim("proof.eq25.reading_b")
    ce = exact_eq25_term_case()
    rep = replay_exact_eq25_term(ce)
    details = {"symbolic": symbolic_proof("proof.eq25.term_printed"),
               "corrected_termwise": symbolic_proof("proof.eq25.term_corrected")}
    if not rep["violated"]:
        return claim.result("inconclusive", samples=1, seed=budget.seed, details=details, message="no failing term")
    t = ce["term"]
    return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", worst_margin=-abs(float(X.frac(rep["difference"]))),
                        tolerance=0.0, counterexample=ce, details=details,
                        message=f"exact: rotations from the rational quaternions {ce['quaternions']} on the path 1-2-3, term "
                                f"(l, i, j) = ({t['l']}, {t['i']}, {t['j']}): skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = "
                                f"{rep['lhs']} but 1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i] = {rep['printed']}. Term by term "
                                "the identity needs R_l^T R_j (proved), not R_l^T R_i.")


def exact_equilibria() -> list[dict]:
    """Exact (24)-equilibria: antipodal trees (half turns about rational axes) and the twisted ring:4."""
    I = X.identity()
    Hx, Hu, Hz = X.half_turn((1, 0, 0)), X.half_turn((1, 1, 0)), X.half_turn((0, 0, 1))
    Rz = X.axis_turn((0, 0, 1), 0, 1)
    ring = [I, Rz, X.matmul(Rz, Rz), X.matmul(X.matmul(Rz, Rz), Rz)]
    return [{"name": "antipodal path 1-2-3", "R": [I, Hx, X.matmul(Hx, Hu)], "edges": [(0, 1), (1, 2)]},
            {"name": "antipodal star 1-(2,3,4)", "R": [I, Hx, Hu, Hz], "edges": [(0, 1), (0, 2), (0, 3)]},
            {"name": "twisted ring:4", "R": ring, "edges": [(0, 1), (1, 2), (2, 3), (0, 3)]}]


def _exact_eq27(reading: str) -> dict | None:
    """The first exact (24)-equilibrium on which (27) under ``reading`` does not vanish (None if none)."""
    for cfg in exact_equilibria():
        val = X.eq27_sum(cfg["R"], cfg["edges"], reading)
        if val != 0:
            return {"kind": "exact-eq27", "claim": "proof.eq27" if reading == "a" else f"proof.eq27.reading_{reading}",
                    "reading": reading, "configuration": cfg["name"], "R": [X.as_strings(r) for r in cfg["R"]],
                    "edges": [[a + 1, b + 1] for a, b in cfg["edges"]], "value": str(val)}
    return None


def replay_exact_eq27(case: dict) -> dict:
    try:
        R = [X.matrix(r) for r in case["R"]]
        e0 = [(int(a) - 1, int(b) - 1) for a, b in case["edges"]]
        reading = case["reading"]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"exact-eq27 case: missing or malformed field {exc}") from None
    if not all(X.is_rotation(r) for r in R):
        raise ConfigError("exact-eq27 case: an attitude is not exactly a rotation")
    sums = [X.zero_vector() for _ in R]
    for a, b in e0:
        sums[a] = X.add(sums[a], X.skew_vee(X.matmul(X.transpose(R[b]), R[a])))
        sums[b] = X.add(sums[b], X.skew_vee(X.matmul(X.transpose(R[a]), R[b])))
    val = X.eq27_sum(R, e0, reading)
    return {"claim": case.get("claim"), "reading": reading, "is_eq24_equilibrium": all(v == X.zero_vector() for v in sums),
            "value": str(val), "violated": val != 0, "certificate": "exact"}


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
    exact = _exact_eq27(reading)
    zero_ok, equal_ok = r0.verdict != "violated" and exact is None, r1.verdict != "violated"
    details = {"vanishes_on_equilibria": zero_ok, "equals_lhs_of_25": equal_ok, "reading": L.EQ27_READINGS[reading],
               "exact_equilibria_checked": [c["name"] for c in exact_equilibria()]}
    if exact is not None:
        return claim.result("violated", samples=len(on_eq) + len(exact_equilibria()), seed=budget.seed,
                            worst_margin=-abs(float(X.frac(exact["value"]))), tolerance=0.0, counterexample=exact,
                            certificate="exact", details={**details, "sampled_equilibria": r0.message},
                            message=f"exact: on the {exact['configuration']} (an exact equilibrium of (24): every node sum "
                                    f"is 0) reading {reading} sums to {exact['value']}, not 0")
    if not zero_ok:
        return claim.result("violated", samples=len(on_eq), seed=budget.seed, worst_margin=r0.worst_margin,
                            tolerance=r0.tolerance, counterexample=r0.counterexample, details=details,
                            certificate="numerical",
                            message=f"does not vanish on a (24)-equilibrium ({r0.counterexample['config']}): {r0.message}")
    proofs = {"a": ["proof.eq27.a_term", "proof.eq26.reindex"],
              "b": ["proof.eq27.b_equals_a", "proof.eq27.a_term", "proof.eq26.reindex"],
              "d": ["proof.eq27.d_term", "proof.eq26.reindex"]}.get(reading, [])
    sym = {p: symbolic_proof(p) for p in proofs}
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
                            certificate="numerical",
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
    claim = _claim("proof.eq24.tree")
    cfgs = _configs(budget, 24, trees_only=graphs == "trees")
    cases, sig = [], []
    for c in cfgs:
        net = _net(c)
        s = np.linalg.svd(L.incidence(net), compute_uv=False)
        smin = float(s[-1]) if net.n_edges <= net.n else 0.0
        sig.append(smin)
        bound = 1.0 / smin if smin > 1e-12 else 0.0   # cyclic: no bound, so the implication is tested at equality
        cases.append({"claim": "proof.eq24.tree", "bound": bound, **c})
    res = _algebraic_result(claim, budget, cases, proof=None, strategy=f"{graphs}: Haar, cone and (24)-equilibria")
    res.details["min_sigma_incidence"] = min(sig)
    if res.verdict == "violated":
        return res
    return claim.result("holds-on-samples", samples=res.samples, seed=budget.seed, worst_margin=res.worst_margin,
                        tolerance=res.tolerance, details=res.details,
                        message="on trees |skew_vee| <= |node sums| / sigma_min(incidence) on every sample, so (24) "
                                "forces skew_vee(R_j^T R_i) = 0; note antipodal trees (angle pi) satisfy it unsynchronized. "
                                "The limit (22)->(24) is analysis, checked by the simulation claims, not here")
