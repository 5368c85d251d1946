"""Algebraic identities and inequalities evaluated in floats (cases of kind ``algebraic-identity``): the
stored case, its residual against the rounding level, the greedy shrinker, the replay and the verdict of a
sweep of cases. Shared by the model identities and the proof steps (:mod:`.proof_steps`) and, for the
shrinker, the relative velocities and the case records, by Lemmas 1 and 2 (:mod:`.lemmas`).

A case is stored in parameter form (rotation vectors, velocities, 1-based edges), so a failing case can be
shrunk (zeroing and rounding entries while it still fails) and replayed exactly. No step refinement applies
to an identity of the algebra: a case violates its identity when the residual exceeds 10x the rounding level
``64 eps * scale`` (scale = sum of |terms|): :meth:`Residual.violated`, the one decision, used by the checks
and by the replay alike. The case's ``claim`` field names the identity to evaluate (:data:`EVALUATORS`, the
table that reads a case file; cases saved under older ids are listed too).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping, Sequence
from dataclasses import MISSING, dataclass, fields, replace
from types import MappingProxyType
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ...analysis import lemmas as L
from ...core import so3
from ...core.network import Network, network_from
from ...errors import AttsyncError, ConfigError
from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.symbolic import ProofRecord

__all__ = ["KIND", "EPS", "ROUND", "W_REL", "PAIRS", "Residual", "AlgebraicCase", "Eq25Parts", "EVALUATORS",
           "evaluate", "replay_algebraic", "Sweep", "sweep", "algebraic_result", "shrink_case", "guarded", "case_json",
           "case_from_json", "option"]

KIND = "algebraic-identity"
EPS = float(np.finfo(np.float64).eps)
#: rounding level per unit of scale for the algebraic identities
ROUND = 64.0 * EPS
FloatArray = NDArray[np.float64]
T = TypeVar("T")


def _flipped_w_ij(R_i: FloatArray, R_j: FloatArray, w_i: FloatArray, w_j: FloatArray) -> FloatArray:
    """``w_i + R_i^T R_j w_j``: the relative velocity with its sign flipped (a MUTANT)."""
    return np.asarray(w_i) - L.relative_velocity(R_i, R_j, 0.0 * np.asarray(w_i), w_j)


#: the relative velocity ``w_ij`` of Lemma 1 and (3), and its mutant (a case's ``w_rel`` / ``variant``)
W_REL: Mapping[str, Callable[..., FloatArray]] = MappingProxyType({"paper": L.relative_velocity,
                                                                   "flipped_w_ij": _flipped_w_ij})


def option(table: Mapping[str, T], name: str, what: str) -> T:
    """``table[name]``, or a ValueError naming the known entries (a case's variant, a check's part)."""
    try:
        return table[name]
    except KeyError:
        raise ValueError(f"unknown {what} {name!r}; known: {', '.join(table)}") from None


# ============================================================================ case records <-> JSON
def case_json(record: Any) -> dict[str, Any]:
    """A case record (a dataclass) as its JSON object: every field, ``None`` fields left out."""
    return {f.name: getattr(record, f.name) for f in fields(record) if getattr(record, f.name) is not None}


def case_from_json(cls: type[T], data: Mapping[str, Any]) -> T:
    """The case record ``cls`` from a case's JSON object: the known fields (others, such as ``kind``, are
    ignored); a missing required field is a KeyError naming it (:func:`guarded` makes it a ConfigError)."""
    spec = fields(cls)  # type: ignore[arg-type]  # cls is a dataclass (every case record is)
    missing = [f.name for f in spec if f.default is MISSING and f.default_factory is MISSING and f.name not in data]
    if missing:
        raise KeyError(missing[0])
    return cls(**{f.name: data[f.name] for f in spec if f.name in data})


def guarded(kind: str, fn: Callable[[dict], dict]) -> Callable[[dict], dict]:
    """A replayer that turns a malformed case into a ConfigError naming the field (exit 2)."""
    def run(case: dict) -> dict:
        try:
            return fn(case)
        except KeyError as exc:
            raise ConfigError(f"{kind} case: missing field {exc}") from None
        except (ValueError, TypeError, IndexError, ZeroDivisionError, AttsyncError) as exc:
            raise ConfigError(f"{kind} case: bad value ({type(exc).__name__}: {exc})") from None
    return run


# ============================================================================ the case
@dataclass(frozen=True)
class Residual:
    """An identity's residual on one case and the scale of its terms (an inequality: ``min(0, margin)``)."""

    value: float
    scale: float

    @property
    def rounding_level(self) -> float:
        return ROUND * self.scale

    @property
    def violated(self) -> bool:
        """The residual exceeds 10x the rounding level: the one decision for an algebraic case."""
        return abs(self.value) > 10 * self.rounding_level


@dataclass(frozen=True)
class AlgebraicCase:
    """A case of an algebraic identity or inequality (kind ``algebraic-identity``), in parameter form.

    ``claim`` names the identity (:data:`EVALUATORS`); ``R`` holds rotation vectors ``(k, 3)`` (``exp`` gives
    the attitudes), ``w`` velocities, ``A`` a 3x3 matrix; a graph case has ``n``, 1-based ``edges`` and the
    name of its sampled family (``config``). The other fields choose a part of the identity (a mutant or a
    reading): ``variant``, ``pairs`` (``undirected``: the paper's ordered pairs), ``reading`` of (27),
    ``requires_eq24`` / ``compare`` (what (27) is tested against), ``eigenvalue`` / ``coefficient`` of (28),
    ``bound`` (1 / sigma_min of the incidence matrix, a tree) and ``term`` (one (l, pair) term of (25)).
    ``None`` fields are not stored.
    """

    claim: str
    R: list
    variant: str | None = None
    pairs: str | None = None
    reading: str | None = None
    requires_eq24: bool | None = None
    compare: str | None = None
    eigenvalue: str | None = None
    coefficient: float | None = None
    bound: float | None = None
    n: int | None = None
    edges: list | None = None
    config: str | None = None
    w: list | None = None
    A: list | None = None
    term: list | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> AlgebraicCase:
        return case_from_json(cls, data)

    def to_json(self) -> dict[str, Any]:
        return case_json(self)

    @property
    def is_paper(self) -> bool:
        """The paper's identity (no mutant part): the only one a sympy proof speaks for."""
        return (self.variant or "paper") == "paper" and (self.pairs or "undirected") == "undirected"

    def rotations(self) -> FloatArray:
        return so3.exp(np.asarray(self.R, dtype=np.float64))

    def velocities(self) -> FloatArray:
        return np.asarray([[0.0, 0.0, 0.0]] if self.w is None else self.w, dtype=np.float64)

    def network(self) -> Network:
        if self.edges is None or self.n is None:
            raise KeyError("edges" if self.edges is None else "n")
        return network_from(self.edges, n=self.n)

    def graph(self) -> tuple[Network, FloatArray, tuple[np.ndarray, np.ndarray]]:
        """The network, the attitudes and the ordered pairs ``(src, dst)`` of the case's sums."""
        net = self.network()
        pairs = option(PAIRS, self.pairs or "undirected", "pairs")(net)
        return net, self.rotations(), pairs


#: the ordered pairs of the double sums: the paper's (every edge in both directions) and a MUTANT (one each)
PAIRS: Mapping[str, Callable[[Network], tuple[np.ndarray, np.ndarray]]] = MappingProxyType(
    {"undirected": L.ordered_pairs, "directed": L.directed_pairs})


@dataclass(frozen=True)
class Eq25Parts:
    """:func:`attsync_verify.analysis.lemmas.eq25_parts` as fields (the sides of (25), its terms, the scale)."""

    lhs: FloatArray
    middle: FloatArray
    final: FloatArray
    term_lhs: FloatArray
    term_middle: FloatArray
    term_final: FloatArray
    term_final_corrected: FloatArray
    scale: FloatArray

    @classmethod
    def of(cls, R: FloatArray, pairs: tuple[np.ndarray, np.ndarray]) -> Eq25Parts:
        return cls(**L.eq25_parts(R, pairs))


# ============================================================================ the identities
def _identity(x: FloatArray) -> FloatArray:
    return x


#: the parts a model identity's mutant replaces (the case field ``variant``; ``paper`` is the paper's)
TRACE_KINETIC_FACTOR = MappingProxyType({"paper": 2.0, "factor1": 1.0})
TRACE_HAT_FACTOR = MappingProxyType({"paper": -2.0, "sign": 2.0})
EQ4_SINE: Mapping[str, Callable[[FloatArray], FloatArray]] = MappingProxyType({"paper": np.sin,
                                                                               "angle_for_sine": _identity})
EQ17_SIGN = MappingProxyType({"paper": 1.0, "sign": -1.0})


def _variant(case: AlgebraicCase, table: Mapping[str, T]) -> T:
    return option(table, case.variant or "paper", f"variant of {case.claim}")


def _eq3(c: AlgebraicCase) -> Residual:
    R, w = c.rotations(), c.velocities()
    r = L.eq3_residual(R[0], R[1], w[0], w[1], w_rel=_variant(c, W_REL))
    return Residual(float(r), 1.0 + float(np.sum(np.abs(w))))


def _eq4(c: AlgebraicCase) -> Residual:
    v = np.asarray(c.R, dtype=np.float64)[0]
    th = float(np.linalg.norm(v))
    axis = v / th if th > 0 else np.array([0.0, 0.0, 1.0])
    return Residual(float(L.eq4_residual(axis, np.float64(th), sine=_variant(c, EQ4_SINE))), 1.0)


def _trace_kinetic(c: AlgebraicCase) -> Residual:
    w = c.velocities()
    r = L.trace_kinetic_residual(c.rotations()[0], w[0], factor=_variant(c, TRACE_KINETIC_FACTOR))
    return Residual(float(r), 1.0 + float(np.sum(w[0] ** 2)))


def _trace_hat(c: AlgebraicCase) -> Residual:
    if c.A is None:
        raise KeyError("A")
    A, w = np.asarray(c.A, dtype=np.float64), c.velocities()
    r = L.trace_hat_residual(A, w[0], factor=_variant(c, TRACE_HAT_FACTOR))
    return Residual(float(r), 1.0 + float(np.sum(np.abs(A)) * np.sum(np.abs(w[0]))))


def _eq17(c: AlgebraicCase) -> Residual:
    R, w = c.rotations(), c.velocities()
    lhs, rhs = L.eq17_sides(R[0], R[1], R[2], w[0])
    return Residual(float(lhs - _variant(c, EQ17_SIGN) * rhs), 1.0 + 4.0 * float(np.sum(np.abs(w[0]))))


def _eq15(c: AlgebraicCase) -> Residual:
    _, R, pairs = c.graph()
    w = c.velocities()
    lhs, rhs = L.eq15_sides(R, w, pairs)
    return Residual(float(lhs - rhs), 1.0 + 2.0 * len(pairs[0]) * float(np.max(np.abs(w))))


def _eq26(c: AlgebraicCase) -> Residual:
    _, R, pairs = c.graph()
    lhs, rhs, scale = L.eq26_sides(R, pairs)
    return Residual(float(lhs - rhs), float(scale))


def _eq25(c: AlgebraicCase) -> Residual:
    _, R, pairs = c.graph()
    p = Eq25Parts.of(R, pairs)
    return Residual(max(abs(float(p.lhs - p.middle)), abs(float(p.lhs - p.final))), float(p.scale))


def _eq25_term(c: AlgebraicCase) -> Residual:
    """Reading b of (25), one ``(l, pair)`` term (cases of that form saved by earlier versions)."""
    if c.term is None:
        raise KeyError("term")
    _, R, pairs = c.graph()
    p = Eq25Parts.of(R, pairs)
    k = tuple(c.term)
    return Residual(float(p.term_lhs[k] - p.term_final[k]), 2.0)


def _eq27(c: AlgebraicCase) -> Residual:
    net, R, pairs = c.graph()
    val, scale = L.eq27_value(R, pairs, c.reading or "a")
    if c.requires_eq24 and float(L.eq24_residual(R, pairs, net.n)) > ROUND * scale:
        return Residual(0.0, float(scale))      # not (or no longer, after shrinking) an equilibrium of (24)
    if c.compare == "eq25":
        return Residual(float(val - Eq25Parts.of(R, pairs).lhs), float(scale))
    return Residual(float(val), float(scale))


def _eq28(c: AlgebraicCase) -> Residual:
    _, R, pairs = c.graph()
    lhs, rhs, scale = L.eq28_sides(R, pairs, eigenvalue=c.eigenvalue or "min",
                                   coefficient=0.25 if c.coefficient is None else float(c.coefficient))
    # rounding of both sides: the rhs terms and the (25) terms of the lhs
    return Residual(min(0.0, float(lhs - rhs)), float(scale + Eq25Parts.of(R, pairs).scale))


def _eq28_conclusion(c: AlgebraicCase) -> Residual:
    """The conclusion fails on a case where (24) holds but some edge has tr(I - R_j^T R_i) > 0."""
    net, R, (src, dst) = c.graph()
    gap = float(np.max(3.0 - np.trace(np.swapaxes(R[dst], -1, -2) @ R[src], axis1=-2, axis2=-1)))
    scale = 1.0 + 3.0 * len(src)
    return Residual(gap if float(L.eq24_residual(R, (src, dst), net.n)) <= ROUND * scale else 0.0, scale)


def _eq24(c: AlgebraicCase) -> Residual:
    net, R, pairs = c.graph()
    src, dst = pairs
    e = src < dst
    x = float(np.linalg.norm(so3.skew_vee(np.swapaxes(R[dst[e]], -1, -2) @ R[src[e]])))
    sums = float(np.linalg.norm(L.node_sums(R, pairs, net.n)))
    scale = 1.0 + 3.0 * len(src)
    bound = float(c.bound or 0.0)
    if bound > 0:   # tree: |x| <= |sums| / sigma_min(B)
        return Residual(max(0.0, x - sums * bound), scale)
    # no bound (cycles): the implication can only be tested where the sums vanish
    return Residual(x if sums <= ROUND * scale else 0.0, scale)


#: the identity a case evaluates, by its ``claim`` field (``proof.eq24`` and ``proof.eq28.reading``: cases saved
#: before those claims were renamed; every reading of (27) is stored as ``proof.eq27`` with its ``reading``)
EVALUATORS: Mapping[str, Callable[[AlgebraicCase], Residual]] = MappingProxyType({
    "model.eq3": _eq3, "model.eq4": _eq4, "model.trace_kinetic": _trace_kinetic, "model.trace_hat": _trace_hat,
    "proof.eq17": _eq17, "proof.eq15": _eq15, "proof.eq26": _eq26, "proof.eq25": _eq25,
    "proof.eq25.reading_b": _eq25_term, "proof.eq27": _eq27, "proof.eq28": _eq28, "proof.eq28.reading": _eq28,
    "proof.eq28.conclusion": _eq28_conclusion, "proof.eq24.tree": _eq24, "proof.eq24": _eq24,
})


def evaluate(case: AlgebraicCase) -> Residual:
    """The residual of a case's identity (:data:`EVALUATORS`)."""
    fn = EVALUATORS.get(case.claim)
    if fn is None:
        raise KeyError(f"no evaluator for claim {case.claim!r}")
    return fn(case)


def replay_algebraic(data: dict) -> dict:
    """Re-run a saved ``algebraic-identity`` case: its residual against the rounding level (plain data)."""
    case = AlgebraicCase.from_json(data)
    res = evaluate(case)
    extra = {}
    if case.edges is not None:
        R, net = case.rotations(), case.network()
        extra = {"theorem2_margin": float(L.theorem2_margin(R)),
                 "eq24_residual": float(L.eq24_residual(R, L.ordered_pairs(net), net.n))}
    return {**extra, "claim": case.claim, "variant": case.variant or "paper", "reading": case.reading,
            "residual": res.value, "rounding_level": res.rounding_level, "ratio": abs(res.value) / res.rounding_level,
            "violated": res.violated,
            "note": "algebraic: no step refinement applies; the residual is compared with the rounding level"}


# ============================================================================ shrinking
def shrink_case(case: dict, fails: Callable[[dict], bool], keys: tuple[str, ...], budget_tries: int = 200) -> dict:
    """Greedy shrink of a case's JSON while ``fails`` stays true: zero whole arrays, then single entries, then
    round entries to 2, 1, 0 decimals (an entry that would round to 0 tries the smallest such number of its sign,
    0.01, 0.1, 1, instead). ``keys`` name float arrays, nested with dots (``"signal_i.a"``)."""
    best = copy.deepcopy(case)

    def ref(path: str) -> tuple[dict, str]:
        *head, last = path.split(".")
        d = best
        for h in head:
            d = d[h]
        return d, last

    arrays = {}
    for path in keys:
        d, last = ref(path)
        arrays[path] = np.array(d[last], dtype=np.float64)

    def trial() -> dict:
        for path, arr in arrays.items():
            d, last = ref(path)
            d[last] = arr.tolist()
        return copy.deepcopy(best)

    tries = 0
    for arr in arrays.values():          # whole arrays first (e.g. a signal's harmonics -> constant)
        if arr.size and np.any(arr) and tries < budget_tries:
            old = arr.copy()
            arr[...] = 0.0
            tries += 1
            if not fails(trial()):
                arr[...] = old
    for op in ("zero", 2, 1, 0):
        for arr in arrays.values():
            flat = arr.reshape(-1)
            for idx in range(flat.size):
                if tries >= budget_tries:
                    break
                before = flat[idx]
                new = 0.0 if op == "zero" else round(float(before), int(op))
                if new == 0.0 and op != "zero":
                    new = float(np.copysign(10.0 ** -int(op), before))
                if new == before or before == 0.0:
                    continue
                flat[idx] = new
                tries += 1
                if not fails(trial()):
                    flat[idx] = before
    return trial()


def _shrunk(case: AlgebraicCase, keys: tuple[str, ...]) -> AlgebraicCase:
    """The case shrunk while it still violates its identity; a shrunk graph configuration says so."""
    small = AlgebraicCase.from_json(shrink_case(case.to_json(),
                                                lambda d: evaluate(AlgebraicCase.from_json(d)).violated, keys))
    if case.config is not None and "R" in keys and small.R != np.asarray(case.R, dtype=np.float64).tolist():
        small = replace(small, config=f"shrunk from {case.config}")
    return small


# ============================================================================ the verdict of a sweep
@dataclass(frozen=True)
class Sweep:
    """A sweep of cases through their identities: the worst margin (rounding level minus |residual|) and its
    tolerance, the largest relative residual, and the first violating case, shrunk (None: no case violates)."""

    cases: tuple[AlgebraicCase, ...]
    worst_margin: float
    tolerance: float | None
    max_relative_residual: float
    counterexample: AlgebraicCase | None


def sweep(cases: list[AlgebraicCase], *, shrink_keys: tuple[str, ...] = ("R", "w")) -> Sweep:
    """Evaluate every case; the first that violates its identity (:attr:`Residual.violated`) is shrunk over the
    arrays ``shrink_keys`` while it still does."""
    worst, worst_tol, maxres = np.inf, None, 0.0
    bad = None
    for c in cases:
        res = evaluate(c)
        tol = res.rounding_level
        maxres = max(maxres, abs(res.value) / res.scale)
        if tol - abs(res.value) < worst:
            worst, worst_tol = tol - abs(res.value), tol
        if res.violated and bad is None:
            bad = c
    small = None if bad is None else _shrunk(bad, tuple(k for k in shrink_keys if getattr(bad, k) is not None))
    return Sweep(tuple(cases), float(worst), worst_tol, maxres, small)


def cases_sampling(cases: Sequence[AlgebraicCase], space: str = "") -> dict[str, Any]:
    """How a sweep's cases were sampled: each case is an independent draw of its family (``config``: Haar, cone,
    an equilibrium of (24), ...; the families in turn), so a sweep over one family is ``random`` and one over
    several is ``mixed`` with a random family per ``config`` (cases without one: the family ``space``)."""
    counts: dict[str, int] = {}
    for c in cases:
        name = c.config or space or "the sampled space"
        counts[name] = counts.get(name, 0) + 1
    if len(counts) <= 1:
        return {"sampling_kind": "random"}
    return {"sampling_kind": "mixed", "families": [{"family": k, "kind": "random", "N": n} for k, n in counts.items()]}


def algebraic_result(claim: Claim, budget: Budget, swept: Sweep, *, proofs: Sequence[ProofRecord] = (),
                     note: str = "", strategy: str = "", details: Mapping[str, Any] | None = None,
                     holds_message: str | None = None) -> ClaimResult:
    """The verdict of a sweep: a violating case makes it ``violated`` (certificate numerical; the shrunk case,
    replayable, is the counterexample); else ``proved`` when every sympy proof of ``proofs`` (the evidence
    records the claim declares) proves the paper's identity (the cases carry no mutant part), else
    ``holds-on-samples`` (with ``holds_message``, if given). ``details`` are added to the result's."""
    n = len(swept.cases)
    worst, worst_tol = swept.worst_margin, swept.tolerance
    info = {"strategy": strategy, "max_relative_residual": swept.max_relative_residual, "rounding_per_scale": ROUND,
            "margin": "rounding level minus |residual| (>= 0: holds)", **(details or {})}
    if swept.counterexample is not None:
        rep = evaluate(swept.counterexample)
        ce = {"kind": KIND, **swept.counterexample.to_json(), "residual": rep.value,
              "rounding_level": rep.rounding_level}
        return claim.result("violated", samples=n, seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            counterexample=ce, details=info, certificate="numerical",
                            message=f"residual {rep.value:.3g} = {abs(rep.value) / rep.rounding_level:.3g}x the "
                                    "rounding level (algebraic, in floats: certificate numerical; no step refinement "
                                    "applies)")
    used = tuple(proofs) if all(c.is_paper for c in swept.cases) else ()
    info = {**info, "symbolic": {p.name: p.as_json() for p in used}}
    if used and all(p.proved for p in used):
        subs = sorted({s for p in used for s in p.substitutions})
        return claim.result("proved", samples=n, seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            details=info, message=f"sympy: residual exactly 0 ({'; '.join(subs)}); "
                                                  f"numerically {n} samples within rounding. {note}".strip())
    info = {**cases_sampling(swept.cases, strategy), **info}
    return claim.result("holds-on-samples", samples=n, seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                        details=info,
                        message=holds_message or f"{n} samples within rounding ({strategy}). {note}".strip())
