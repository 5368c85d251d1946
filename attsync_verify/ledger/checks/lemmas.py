r"""Lemma 1 (5) and its passivity inequality, Lemma 2 (7)-(8) and the sharpness of the factor t in (8): one
:class:`Claim` spec per claim, its check and its replayers.

* ``lemma1.eq5``, ``lemma1.passivity`` (paper): holds on samples. The kinematics (1) driven by smooth
  trigonometric signals, integrated by RKMK4 at N, 2N, 4N steps with Simpson's rule (cases of kind
  ``lemma1-kinematics``; the error estimate is ``|x_2N - x_4N|``); (5) also for constant velocities in closed form
  to 1e-12 (kind ``lemma1-constant``); sympy: the integrand is the derivative of phi.
* ``lemma2.eq7``, ``lemma2.eq8`` (paper): holds on samples. Exact rational arithmetic on polynomial matrices (kind
  ``lemma2-exact``: no quadrature error) and Gauss-Legendre with an error estimate on smooth ones, each with its
  named equality family (B = cA for (7), constant A for (8)).
* ``lemma2.eq8_sharp`` (finding): proved. sympy: (8) is an equality for every constant A, so c t in place of t
  fails for every c < 1; the check of (8) finds an exact counterexample for each c it tries.

Every check is ``check_*(budget, *, <replaceable part>=<paper's>)``; the specs' mutants feed a wrong part (phi
without its 1/2, a flipped w_ij, (7) without its square roots, t/2 in (8)) and see ``violated``. The sampled
predicates are those of :mod:`attsync_verify.analysis.lemmas` (shared with ``properties/``); random streams are
the claims' own (``budget.rng(claim id)``, ``budget.rng(claim id + "/part")``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...analysis import lemmas as L
from ...analysis.sampling import draw_trig_signal, draw_unit_vectors
from ...core import so3
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.symbolic import ProofRecord
from ..notation import SV, TR
from .algebraic import ROUND, W_REL, case_from_json, case_json, guarded, option, shrink_case

__all__ = ["CLAIMS", "EQ5", "PASSIVITY", "EQ7", "EQ8", "EQ8_SHARP", "STORAGE", "Lemma1Case", "Lemma1Replay",
           "Lemma1ConstantCase", "ConstantVelocityRun", "Lemma2Case", "Lemma2Exact", "Integrals", "lemma1_violated",
           "replay_lemma1", "replay_lemma1_constant", "replay_lemma2", "check_lemma1_eq5", "check_lemma1_passivity",
           "check_lemma2_eq7", "check_lemma2_eq8", "check_lemma2_eq8_sharp"]

FloatArray = NDArray[np.float64]
KINEMATICS_KIND, CONSTANT_KIND, EXACT_KIND = "lemma1-kinematics", "lemma1-constant", "lemma2-exact"


# ============================================================================ Lemma 1
def _phi_without_half(R: FloatArray) -> FloatArray:
    return 2.0 * so3.phi(R)


def _half_phi(R: FloatArray) -> FloatArray:
    return 0.5 * so3.phi(R)


#: Lemma 1's storage function phi and its MUTANTS (the case field ``storage``)
STORAGE: Mapping[str, Callable[[FloatArray], FloatArray]] = MappingProxyType(
    {"paper": so3.phi, "phi_without_half": _phi_without_half, "half_phi": _half_phi})
#: the two properties of Lemma 1 (the case field ``property``): (5) and the passivity inequality
PROP_EQ5, PROP_PASSIVITY = "eq5", "passivity"
#: RKMK4 steps of the coarsest level (then 2N and 4N), per budget level
LEMMA1_STEPS = MappingProxyType({"quick": 16, "default": 32, "thorough": 64})
#: cases per batch of the smooth-signal sampling (one t_end and one signal order per batch)
LEMMA1_BATCH = 8
#: closed-form constant-velocity cases: |residual| of (5) allowed
CONSTANT_TOL = 1e-12
#: the families of the relative attitude ``E = R_i(0)^T R_j(0)`` of Lemma 1's cases, in turn within a batch:
#: within 0.3 rad of the identity (log-uniform distance down to 1e-9: phi(0) ~ 0, where the passivity bound is
#: tight), within 0.3 rad of a half turn, and Haar
RELATIVE_FAMILIES = ("near identity", "near a half turn", "haar")


def _relative_attitudes(rng: np.random.Generator, b: int) -> FloatArray:
    """``b`` relative attitudes, the families of :data:`RELATIVE_FAMILIES` in turn."""
    family = np.arange(b) % len(RELATIVE_FAMILIES)
    d = 10.0 ** rng.uniform(-9, np.log10(0.3), b)
    near = so3.exp(np.where(family == 0, d, np.pi - d)[:, None] * draw_unit_vectors(rng, (b,)))
    return np.where((family == 2)[:, None, None], so3.random_rotations(rng, (b,)), near)


@dataclass(frozen=True)
class Levels:
    """:func:`attsync_verify.analysis.lemmas.lemma1_levels` as fields: the residuals ``r`` of (5) and the passivity
    margins ``p`` at N, 2N, 4N steps, the rounding ``floor`` and the error estimates ``tol_r``, ``tol_p`` of the
    finest values (batched)."""

    r: tuple[FloatArray, FloatArray, FloatArray]
    p: tuple[FloatArray, FloatArray, FloatArray]
    floor: FloatArray
    tol_r: FloatArray
    tol_p: FloatArray

    @classmethod
    def of(cls, R_i0: FloatArray, R_j0: FloatArray, sig_i: L.TrigSignal, sig_j: L.TrigSignal, t_end: float,
           steps: int, storage: str, w_rel: str) -> Levels:
        return cls(**L.lemma1_levels(R_i0, R_j0, sig_i, sig_j, t_end, steps,
                                     storage=option(STORAGE, storage, "storage function"),
                                     w_rel=option(W_REL, w_rel, "relative velocity")))

    def values(self, prop: str) -> tuple[tuple[FloatArray, FloatArray, FloatArray], FloatArray]:
        """``prop``'s values at N, 2N, 4N steps and the error estimate of the finest."""
        return (self.r, self.tol_r) if prop == PROP_EQ5 else (self.p, self.tol_p)


def lemma1_margin(prop: str, value: FloatArray, tol: FloatArray) -> FloatArray:
    """``>= 0`` where the 4N value holds within its error estimate: ``tol - |r|`` for (5), ``p + tol`` for passivity."""
    return tol - np.abs(value) if prop == PROP_EQ5 else value + tol


def lemma1_violated(prop: str, values: list[float], tol: float, floor: float) -> bool:
    """The one decision for a Lemma 1 case: the 4N value beyond 10x its error estimate, and every level beyond 10x
    the rounding floor (for (5) with one sign at N, 2N, 4N; for passivity negative)."""
    if prop == PROP_EQ5:
        return (abs(values[2]) > 10 * tol and all(abs(v) > 10 * floor for v in values)
                and len({np.sign(v) for v in values}) == 1)
    return values[2] < -10 * tol and all(v < -10 * floor for v in values)


@dataclass(frozen=True)
class Lemma1Replay:
    """A Lemma 1 case recomputed: the value at N, 2N, 4N steps, its error estimate and rounding floor, the verdict."""

    claim: str
    values: list[float]
    error_estimate: float
    rounding_floor: float
    violated: bool

    def to_json(self) -> dict[str, Any]:
        return {"claim": self.claim, "values_N_2N_4N": self.values, "error_estimate": self.error_estimate,
                "rounding_floor": self.rounding_floor, "violated": self.violated,
                "note": "RKMK4 kinematics and Simpson at N, 2N, 4N steps; estimate |x_2N - x_4N|"}


@dataclass(frozen=True)
class Lemma1Case:
    """A case of kind ``lemma1-kinematics`` in parameter form: ``R_i(0)``, ``R_j(0)`` as rotation vectors, the
    signals' coefficients (``c0``, ``a``, ``b``, ``nu``), the horizon, the coarsest steps and the parts
    (``storage``, ``w_rel``; the paper's or a mutant)."""

    claim: str
    property: str
    t_end: float
    steps: int
    R_i0: list
    R_j0: list
    signal_i: dict
    signal_j: dict
    storage: str = "paper"
    w_rel: str = "paper"

    def replay(self) -> Lemma1Replay:
        lv = Levels.of(so3.exp(np.asarray(self.R_i0)), so3.exp(np.asarray(self.R_j0)),
                       L.TrigSignal.from_dict(self.signal_i), L.TrigSignal.from_dict(self.signal_j),
                       float(self.t_end), int(self.steps), self.storage, self.w_rel)
        values, tol = lv.values(self.property)
        vals = [float(x) for x in values]
        tol_v, floor = float(tol), float(lv.floor)
        return Lemma1Replay(self.claim, vals, tol_v, floor, bool(lemma1_violated(self.property, vals, tol_v, floor)))


def replay_lemma1(data: dict) -> dict:
    """Re-run a saved ``lemma1-kinematics`` case (plain data)."""
    return case_from_json(Lemma1Case, data).replay().to_json()


@dataclass(frozen=True)
class Lemma1ConstantCase:
    """A case of kind ``lemma1-constant``: constant velocities ``w_i``, ``w_j`` from ``R_i(0)``, ``R_j(0)``
    (rotation vectors), (5) in closed form; ``residual`` as found by the check."""

    t_end: float
    R_i0: list
    R_j0: list
    w_i: list
    w_j: list
    claim: str = "lemma1.eq5"
    storage: str = "paper"
    w_rel: str = "paper"
    residual: float | None = None

    def to_json(self) -> dict[str, Any]:
        return {"kind": CONSTANT_KIND, **case_json(self)}

    def recompute(self) -> float:
        d = L.lemma1_constant_sides(so3.exp(np.asarray(self.R_i0)), so3.exp(np.asarray(self.R_j0)),
                                    np.asarray(self.w_i), np.asarray(self.w_j), float(self.t_end),
                                    storage=option(STORAGE, self.storage, "storage function"),
                                    w_rel=option(W_REL, self.w_rel, "relative velocity"))
        return float(d["residual"])


def replay_lemma1_constant(data: dict) -> dict:
    """Re-run a saved ``lemma1-constant`` case (plain data)."""
    case = case_from_json(Lemma1ConstantCase, data)
    r = case.recompute()
    return {"claim": case.claim, "residual": r, "violated": bool(abs(r) > CONSTANT_TOL)}


@dataclass(frozen=True)
class ConstantVelocityRun:
    """(5) for constant velocities in closed form on ``samples`` cases: the largest |residual| and the worst case
    when it exceeds the tolerance."""

    samples: int
    max_residual: float
    bad: Lemma1ConstantCase | None

    def to_json(self) -> dict[str, Any]:
        return {"samples": self.samples, "max_residual": self.max_residual, "tolerance": CONSTANT_TOL,
                "bad": None if self.bad is None else self.bad.to_json(),
                "method": "closed form R(t) = R(0) exp(t w); composite Gauss-Legendre"}


def _lemma1_constant(claim: Claim, budget: Budget, storage: str, w_rel: str) -> ConstantVelocityRun:
    rng = budget.rng(f"{claim.id}/constant")
    b = budget.samples
    Ri0 = so3.random_rotations(rng, (b,))
    Rj0 = Ri0 @ _relative_attitudes(rng, b)
    wi, wj = rng.uniform(-2, 2, (b, 3)), rng.uniform(-2, 2, (b, 3))
    t_end = float(rng.uniform(0.5, 3.0))
    d = L.lemma1_constant_sides(Ri0, Rj0, wi, wj, t_end, storage=option(STORAGE, storage, "storage function"),
                                w_rel=option(W_REL, w_rel, "relative velocity"))
    residual = np.asarray(d["residual"])
    k = int(np.argmax(np.abs(residual)))
    bad = None
    if abs(residual[k]) > CONSTANT_TOL:
        bad = Lemma1ConstantCase(claim=claim.id, storage=storage, w_rel=w_rel, t_end=t_end,
                                 R_i0=so3.log(Ri0[k]).tolist(), R_j0=so3.log(Rj0[k]).tolist(), w_i=wi[k].tolist(),
                                 w_j=wj[k].tolist(), residual=float(residual[k]))
    return ConstantVelocityRun(samples=b, max_residual=float(abs(residual[k])), bad=bad)


def _signal_coefficients(sig: L.TrigSignal, k: int) -> dict[str, Any]:
    return {"c0": sig.c0[k].tolist(), "a": sig.a[k].tolist(), "b": sig.b[k].tolist(), "nu": sig.nu}


#: the arrays of a Lemma 1 case the shrinker may zero and round
_LEMMA1_SHRINK = ("signal_i.a", "signal_i.b", "signal_j.a", "signal_j.b", "R_i0", "R_j0", "signal_i.c0", "signal_j.c0")


def _lemma1_fails(data: dict) -> bool:
    return case_from_json(Lemma1Case, data).replay().violated


def _lemma1_check(claim: Claim, prop: str, budget: Budget, storage: str, w_rel: str, *,
                  differential: ProofRecord | None = None) -> ClaimResult:
    """Lemma 1's ``prop`` on smooth signals; (5) also on constant velocities, with the sympy proof
    ``differential`` (the integrand is an exact derivative) in its details."""
    rng = budget.rng(claim.id)
    N = budget.pick(LEMMA1_STEPS)
    worst, worst_tol, n_done, bad = np.inf, None, 0, None
    batches: list[dict[str, Any]] = []
    while n_done < budget.samples:
        b = min(LEMMA1_BATCH, budget.samples - n_done)
        t_end = float(rng.uniform(0.5, 3.0))
        Ri0 = so3.random_rotations(rng, (b,))
        Rj0 = Ri0 @ _relative_attitudes(rng, b)
        sig_i = draw_trig_signal(rng, (b,), order=int(rng.integers(0, 4)), max_frequency=2.0)
        sig_j = draw_trig_signal(rng, (b,), order=int(rng.integers(0, 4)), max_frequency=2.0)
        batches.append({"family": f"batch {len(batches) + 1} (shared: t = {t_end:.3g} s, signal orders "
                                  f"{sig_i.a.shape[-2]}, {sig_j.a.shape[-2]}, base frequencies {sig_i.nu:.3g}, "
                                  f"{sig_j.nu:.3g} rad/s)", "kind": "random", "N": b})
        values, tol = Levels.of(Ri0, Rj0, sig_i, sig_j, t_end, N, storage, w_rel).values(prop)
        m = lemma1_margin(prop, values[2], tol)
        k = int(np.argmin(m))
        if m[k] < worst:
            worst, worst_tol = float(m[k]), float(tol[k])
        if bad is None:     # the batch's failing cases, worst first: the first that persists at N, 2N, 4N
            for j in np.argsort(m)[: int(np.sum(m < 0))]:
                case = Lemma1Case(claim=claim.id, property=prop, storage=storage, w_rel=w_rel, t_end=t_end, steps=N,
                                  R_i0=so3.log(Ri0[j]).tolist(), R_j0=so3.log(Rj0[j]).tolist(),
                                  signal_i=_signal_coefficients(sig_i, j), signal_j=_signal_coefficients(sig_j, j))
                if case.replay().violated:
                    bad = case
                    break
        n_done += b
    details: dict[str, Any] = {
        "strategy": "R_i(0) Haar, R_j(0) = R_i(0) E with E Haar / near 0 / near pi; trigonometric signals of "
                    "order 0-3, |coef| <= 2, base frequency <= 2 rad/s; t in [0.5, 3] s",
        "steps": [N, 2 * N, 4 * N],
        "margin": "error estimate minus |residual|" if prop == PROP_EQ5 else
                  "min_t [int_0^t + phi(0)] plus its error estimate",
        # the cases of a batch share its t, signal orders and base frequencies and are independent given them
        # (the relative-attitude families in turn): one random family per batch, no bound pooled over batches
        **({"sampling_kind": "mixed", "families": batches} if len(batches) > 1 else {"sampling_kind": "random"})}
    constant = _lemma1_constant(claim, budget, storage, w_rel) if prop == PROP_EQ5 else None
    if constant is not None:
        details["constant_velocity"] = constant.to_json()
    if bad is not None:
        small = case_from_json(Lemma1Case, shrink_case(case_json(bad), _lemma1_fails, _LEMMA1_SHRINK, budget_tries=60))
        rep = small.replay()
        return claim.result("violated", samples=budget.samples, seed=budget.seed, worst_margin=worst,
                            tolerance=worst_tol, details=details, certificate="numerical",
                            counterexample={"kind": KINEMATICS_KIND, **case_json(small), "values_N_2N_4N": rep.values,
                                            "error_estimate": rep.error_estimate},
                            message=f"value at 4N steps {rep.values[2]:.3g} vs error estimate {rep.error_estimate:.2g} "
                                    "(persists at N, 2N, 4N)")
    if constant is not None and constant.bad is not None:
        return claim.result("violated", samples=budget.samples, seed=budget.seed, worst_margin=worst,
                            tolerance=worst_tol, details=details, certificate="numerical",
                            counterexample=constant.bad.to_json(),
                            message=f"constant velocities: residual {constant.bad.residual:.3g} > 1e-12")
    paper = storage == w_rel == "paper"
    if constant is not None:
        details["symbolic_differential_form"] = differential.as_json() if paper and differential is not None else None
    msg = (f"{budget.samples} smooth-signal cases within the integrator's own error estimate"
           + ("" if constant is None else f"; {constant.samples} constant-velocity cases max |residual| "
                                          f"{constant.max_residual:.2g} <= 1e-12")
           + ("; the integrand is an exact derivative (sympy)" if constant is not None and paper else ""))
    return claim.result("holds-on-samples", samples=budget.samples, seed=budget.seed, worst_margin=worst,
                        tolerance=worst_tol, details=details, message=msg)


def check_lemma1_eq5(budget: Budget, *, symbolic_lemma1_differential: ProofRecord, storage: str = "paper",
                     w_rel: str = "paper") -> ClaimResult:
    return _lemma1_check(EQ5, PROP_EQ5, budget, storage, w_rel, differential=symbolic_lemma1_differential)


def check_lemma1_passivity(budget: Budget, *, storage: str = "paper", w_rel: str = "paper") -> ClaimResult:
    return _lemma1_check(PASSIVITY, PROP_PASSIVITY, budget, storage, w_rel)


# ============================================================================ Lemma 2
PROP_EQ7, PROP_EQ8 = "eq7", "eq8"
#: the exact polynomial cases' families, drawn in turn: general A, B; the equality case of (7), B = cA; the
#: equality case of (8), constant A; small norms: constant A with non-zero entries over 100 and B = A entrywise
#: times 1 + f, |f| <= 1/2, so int tr(A^T B) > 0 and int tr(A^T A) < 1 (where (7) without its square roots, a
#: MUTANT, fails on every case)
POLY_FAMILIES = ("general", "B=cA", "constant A", "small")
#: the family in which each inequality is an equality
EQUALITY_FAMILY = MappingProxyType({PROP_EQ7: "B=cA", PROP_EQ8: "constant A"})
#: exact polynomial cases per budget level (at most the budget's samples)
LEMMA2_EXACT = MappingProxyType({"quick": 20, "default": 100, "thorough": 1000})
#: the smooth cases' families: the equality case of (7), B = cA with c in [0, 2) (half of the cases, rounded up),
#: then independent A and B; drawn in batches of at most LEMMA2_BATCH (one shape and one t per batch)
SMOOTH_FAMILIES = ("B=cA", "independent")
LEMMA2_BATCH = 10
#: (7) as printed, and without its square roots (a MUTANT)
EQ7_VARIANTS = ("paper", "no_sqrt")


@dataclass(frozen=True)
class Lemma2Exact:
    """:func:`attsync_verify.analysis.symbolic.lemma2_exact_fractions` as fields: the exact integrals (strings),
    whether (7) and (8) hold, their exact gaps (strings) and their margins (floats)."""

    IAB: str
    IAA: str
    IBB: str
    eq7_holds: bool
    eq7_gap: str
    eq7_margin: float
    eq8_holds: bool
    eq8_margin_exact: str
    eq8_margin: float

    def holds(self, prop: str) -> bool:
        return self.eq7_holds if prop == PROP_EQ7 else self.eq8_holds

    def margin(self, prop: str) -> float:
        return self.eq7_margin if prop == PROP_EQ7 else self.eq8_margin

    def as_json(self) -> dict[str, Any]:
        return case_json(self)


@dataclass(frozen=True)
class Lemma2Case:
    """A case of kind ``lemma2-exact``: polynomial matrices ``A(t) = sum_k A[k] t^k`` and ``B`` (rational entries,
    strings) on ``[0, t_end]``, its family (``case``); a counterexample also names the ``property``, the factor
    of (8), the variant of (7) and the exact numbers."""

    A: list
    B: list
    t_end: str
    case: str | None = None
    property: str | None = None
    factor8: str | None = None
    variant: str | None = None
    exact: dict | None = None

    def to_json(self) -> dict[str, Any]:
        return {"kind": EXACT_KIND, **case_json(self)}

    def numbers(self, *, factor8: Fraction | None = None, variant: str | None = None) -> Lemma2Exact:
        """(7) and (8) in exact rational arithmetic (``factor8``, ``variant``: the check's, else the case's)."""
        from ...analysis.symbolic import lemma2_exact_fractions

        factor = Fraction(self.factor8 or "1") if factor8 is None else factor8
        return Lemma2Exact(**lemma2_exact_fractions(self.A, self.B, Fraction(self.t_end), factor8=factor,
                                                    no_sqrt7=(variant or self.variant) == "no_sqrt"))


def replay_lemma2(data: dict) -> dict:
    """Re-run a saved ``lemma2-exact`` case: exact rational arithmetic, no rounding (plain data)."""
    case = case_from_json(Lemma2Case, data)
    r = case.numbers()
    prop = case.property or PROP_EQ8
    return {"property": prop, "holds": r.holds(prop), "exact": r.as_json(),
            "note": "exact rational arithmetic: no rounding"}


def _poly_case(rng: np.random.Generator, family: str) -> Lemma2Case:
    """One exact case of ``family`` (:data:`POLY_FAMILIES`): coefficients ``n/d``, ``|n| <= 5``, ``1 <= d <= 4``,
    shapes 1-3 x 1-3, degrees 0-3 (constant A: 0), ``t`` in {1/2, 1, ..., 3}."""
    p, q, deg = int(rng.integers(1, 4)), int(rng.integers(1, 4)), int(rng.integers(0, 4))

    def rat() -> Fraction:
        return Fraction(int(rng.integers(-5, 6)), int(rng.integers(1, 5)))

    def poly(degree: int, entry: Callable[[], Fraction]) -> list:
        return [[[str(entry()) for _ in range(q)] for _ in range(p)] for _ in range(degree + 1)]

    if family == "small":
        A0 = [[[rat() or Fraction(1) for _ in range(q)] for _ in range(p)]]
        A = [[[str(a / 100) for a in row] for row in A0[0]]]
        B = [[[str(a / 100 * (1 + Fraction(int(rng.integers(-5, 6)), 10))) for a in row] for row in A0[0]]]
    elif family == "B=cA":
        A = poly(deg, rat)
        c = Fraction(int(rng.integers(0, 5)), 2)
        B = [[[str(c * Fraction(x)) for x in row] for row in M] for M in A]
    else:
        A = poly(0 if family == "constant A" else deg, rat)
        B = poly(int(rng.integers(0, 4)), rat)
    return Lemma2Case(A=A, B=B, t_end=str(Fraction(int(rng.integers(1, 7)), 2)), case=family)


def _poly_cases(rng: np.random.Generator, n: int) -> list[Lemma2Case]:
    """``n`` exact cases, the families of :data:`POLY_FAMILIES` in turn."""
    return [_poly_case(rng, POLY_FAMILIES[k % len(POLY_FAMILIES)]) for k in range(n)]


@dataclass(frozen=True)
class Integrals:
    """:func:`attsync_verify.analysis.lemmas.lemma2_integrals` as fields: ``int tr(A^T B)``, ``int tr(A^T A)``,
    ``int tr(B^T B)`` and ``int A`` (batched)."""

    IAB: FloatArray
    IAA: FloatArray
    IBB: FloatArray
    intA: FloatArray

    @classmethod
    def of(cls, A: Callable, B: Callable, t_end: float, nodes: int, *, panels: int = 1) -> Integrals:
        return cls(**L.lemma2_integrals(A, B, t_end, nodes, panels=panels))


def _smooth(rng: np.random.Generator, b: int, p: int, q: int) -> L.SmoothMatrixFunction:
    return L.SmoothMatrixFunction(C=rng.uniform(-2, 2, (4, b, p, q)), nu=float(rng.uniform(0.2, 4)),
                                  p=float(rng.uniform(0, 6.3)), lam=float(rng.uniform(0, 2)),
                                  mu=float(rng.uniform(0.2, 4)))


def _proportional(A: L.SmoothMatrixFunction, c: FloatArray) -> Callable[[FloatArray], FloatArray]:
    """``t -> c A(t)`` (one factor per case of the batch)."""
    return lambda t: c[:, None, None] * A(t)


def _constant(C: FloatArray) -> Callable[[FloatArray], FloatArray]:
    return lambda t: np.broadcast_to(C, (len(t),) + C.shape)


def _lemma2_check(claim: Claim, prop: str, budget: Budget, *, factor8: Fraction = Fraction(1),
                  variant: str = "paper") -> ClaimResult:
    # (a) exact rational arithmetic on polynomial matrices
    n_exact = min(budget.samples, budget.pick(LEMMA2_EXACT))
    worst = np.inf
    bad: tuple[Lemma2Case, Lemma2Exact] | None = None
    equal: list[float] = []
    families: dict[str, int] = {}
    for c in _poly_cases(budget.rng(f"{claim.id}/exact"), n_exact):
        families[f"exact {c.case}"] = families.get(f"exact {c.case}", 0) + 1
        r = c.numbers(factor8=factor8, variant=variant)
        worst = min(worst, r.margin(prop))
        if c.case == EQUALITY_FAMILY[prop]:
            equal.append(r.margin(prop))
        if not r.holds(prop) and bad is None:
            bad = (Lemma2Case(A=c.A, B=c.B, t_end=c.t_end, case=c.case, property=prop, factor8=str(factor8),
                              variant=variant, exact=r.as_json()), r)
    # (b) smooth, non-polynomial, by quadrature with an error estimate (8, 16, 32 nodes per panel)
    rng = budget.rng(f"{claim.id}/smooth")
    n_smooth = budget.samples
    smooth_worst, smooth_bad, eq_smooth = np.inf, None, []
    half = (n_smooth + 1) // 2
    for family, size in zip(SMOOTH_FAMILIES, (half, n_smooth - half), strict=True):
        for start in range(0, size, LEMMA2_BATCH):
            b = min(LEMMA2_BATCH, size - start)
            p, q = int(rng.integers(1, 4)), int(rng.integers(1, 4))
            A = _smooth(rng, b, p, q)
            B = _smooth(rng, b, p, q) if family == "independent" else A
            Bfn = B if family == "independent" else _proportional(A, rng.uniform(0, 2, b))
            t_end = float(rng.uniform(0.5, 4))
            families[f"smooth {family} batch {start // LEMMA2_BATCH + 1} (shared: {p}x{q}, t = {t_end:.3g} s, "
                     f"frequencies and rates)"] = b
            panels = int(np.ceil(t_end * max(A.nu, A.mu, B.nu, B.mu, 1.0))) + 1
            ms = []
            for nodes in (8, 16, 32):
                ints = Integrals.of(A, Bfn, t_end, nodes, panels=panels)
                ms.append(L.eq7_margin(ints.IAB, ints.IAA, ints.IBB) if prop == PROP_EQ7
                          else L.eq8_margin(ints.intA, ints.IAA, t_end, factor=float(factor8)))
            scale = 1.0 + ints.IAA + ints.IBB + np.abs(ints.IAB)
            est = np.abs(ms[1] - ms[2]) + ROUND * scale
            smooth_worst = min(smooth_worst, float(np.min(ms[2] + est)))
            if family == "B=cA" and prop == PROP_EQ7:
                eq_smooth.extend((np.abs(ms[2]) / scale).tolist())
            viol = (ms[2] < -10 * est) & (ms[1] < -10 * est) & (ms[0] < -10 * est)
            if viol.any() and smooth_bad is None:
                k = int(np.argmax(viol))
                smooth_bad = {"t_end": t_end, "index": k, "margins_8_16_32": [float(m[k]) for m in ms]}
    if prop == PROP_EQ8:   # constant A in (8): equality to rounding (smooth part, C1..C3 = 0)
        C = budget.rng(f"{claim.id}/constant").uniform(-2, 2, (8, 2, 3))
        ints = Integrals.of(_constant(C), _constant(C), 2.0, 4)
        eq_smooth = (np.abs(L.eq8_margin(ints.intA, ints.IAA, 2.0)) / (1 + 2.0 * ints.IAA)).tolist()
    n = n_exact + n_smooth
    details = {"exact_samples": n_exact, "smooth_samples": n_smooth, "exact_worst_margin": worst,
               "smooth_worst_margin_plus_estimate": smooth_worst,
               "equality_cases_exact": {EQUALITY_FAMILY[prop]: max(abs(m) for m in equal)} if equal else {},
               "equality_cases_float_max_rel": max(eq_smooth) if eq_smooth else None,
               "strategy": "exact: random rational polynomial matrices, shapes 1-3 x 1-3, degree 0-3, t in {1/2..3}, "
                           "with B = cA / constant A / small-norm cases; smooth: C0 + C1 sin + C2 exp + C3 t cos, "
                           "Gauss-Legendre 8/16/32 nodes per panel",
               # exact cases: independent draws of their family (the families in turn); smooth cases: independent
               # given their batch's shape, t, frequencies and rates: one random family each, none pooled
               "sampling_kind": "mixed",
               "families": [{"family": k, "kind": "random", "N": v} for k, v in families.items()]}
    if bad is not None:
        case, numbers = bad
        return claim.result("violated", samples=n, seed=budget.seed, worst_margin=worst, tolerance=0.0,
                            counterexample=case.to_json(), details=details, certificate="exact",
                            message=f"exact rational counterexample ({case.case}): margin "
                                    f"{numbers.margin(prop):.3g} < 0 (exact arithmetic, no rounding or quadrature "
                                    "error)")
    if smooth_bad is not None:
        return claim.result("inconclusive", samples=n, seed=budget.seed, worst_margin=smooth_worst,
                            details={**details, "smooth_failure": smooth_bad},
                            message="a smooth case fails beyond its quadrature estimate while every exact case holds")
    return claim.result("holds-on-samples", samples=n, seed=budget.seed, worst_margin=min(worst, smooth_worst),
                        tolerance=0.0, details=details,
                        message=f"{n_exact} exact rational cases (no quadrature error) and {n_smooth} smooth cases "
                                "within their quadrature estimates; equality cases reach equality "
                                + ("(B = cA: exactly 0)" if prop == PROP_EQ7 else "(constant A: exactly 0)"))


def check_lemma2_eq7(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    if variant not in EQ7_VARIANTS:
        raise ValueError(f"unknown variant {variant!r} of (7); known: {', '.join(EQ7_VARIANTS)}")
    return _lemma2_check(EQ7, PROP_EQ7, budget, variant=variant)


def check_lemma2_eq8(budget: Budget, *, factor: Fraction | str = Fraction(1)) -> ClaimResult:
    return _lemma2_check(EQ8, PROP_EQ8, budget, factor8=Fraction(factor))


#: the factors c < 1 for which the sharpness check looks for a counterexample to (8) with c t in place of t
SHARP_FACTORS = ("1/2", "9/10", "99/100", "999/1000", "999999/1000000")


def check_lemma2_eq8_sharp(budget: Budget, *, symbolic_lemma2_eq8_constant: ProofRecord,
                           factors: tuple[str, ...] = SHARP_FACTORS) -> ClaimResult:
    """The factor t of (8) is sharp: sympy (equality for constant A) and, for each c of ``factors``, an exact
    counterexample found by the check of (8) with c t in place of t."""
    claim = EQ8_SHARP
    small = Budget(samples=min(budget.samples, 8), seed=budget.seed, level="quick")
    found = {}
    for c in factors:
        r = check_lemma2_eq8(small, factor=c)
        found[c] = r.counterexample if r.verdict == "violated" else None
    sym = symbolic_lemma2_eq8_constant
    ok = sym.proved and all(v is not None for v in found.values())
    return claim.result("proved" if ok else "inconclusive", samples=len(found), seed=budget.seed,
                        details={"symbolic": sym.as_json(), "counterexamples_for_c": found},
                        message="sympy: (8) is an equality for every constant A, so c*t fails for every c < 1; the "
                                f"check found an exact counterexample for c = {', '.join(found)}")


# ============================================================================ the claims
_KINEMATICS = guarded(KINEMATICS_KIND, replay_lemma1)
_CONSTANT = guarded(CONSTANT_KIND, replay_lemma1_constant)
_EXACT = MappingProxyType({EXACT_KIND: guarded(EXACT_KIND, replay_lemma2)})
_INT = r"\int_0^t \omega_{ij}^\top\," + SV + r"(R_j^\top R_i)^{\vee}\,\text{d}r"
_FLIPPED = Mutant("the sign of w_ij flipped", {"w_rel": "flipped_w_ij"}, expect=("violated",),
                  why="w_i + R_i^T R_j w_j in place of w_ij = w_i - R_i^T R_j w_j")
_LEMMA2_METHOD = "exact rational arithmetic on polynomial matrices + Gauss-Legendre on smooth ones"

EQ5 = Claim(
    id="lemma1.eq5", source="paper", group="lemma1", equation="(5)",
    statement="int_0^t w_ij^T skew_vee(R_j^T R_i) dr = phi(R_j^T(t) R_i(t)) - phi(R_j^T(0) R_i(0))",
    latex=_INT + r"=\phi\!\left(R_j^\top(t)R_i(t)\right)-\phi\!\left(R_j^\top(0)R_i(0)\right)",
    method="RKMK4 kinematics with trigonometric-polynomial signals, Simpson, N/2N/4N step error estimate; constant "
           "velocities in closed form (exp) to 1e-12; sympy: integrand = d/dt phi",
    check=check_lemma1_eq5, requires=("symbolic_lemma1_differential",),
    replayers=MappingProxyType({KINEMATICS_KIND: _KINEMATICS, CONSTANT_KIND: _CONSTANT}),
    mutants=(Mutant("phi without its 1/2", {"storage": "phi_without_half"}, expect=("violated",),
                    why="2 phi in place of phi(R) = tr(I - R)/2"), _FLIPPED))
PASSIVITY = Claim(
    id="lemma1.passivity", source="paper", group="lemma1", equation="(5)",
    statement="int_0^t w_ij^T skew_vee(R_j^T R_i) dr >= -phi(R_j^T(0) R_i(0))",
    latex=_INT + r"\ge-\phi\!\left(R_j^\top(0)R_i(0)\right)",
    method="as lemma1.eq5, running integral + phi(0) >= 0 over the grid",
    check=check_lemma1_passivity, replayers=MappingProxyType({KINEMATICS_KIND: _KINEMATICS}),
    mutants=(_FLIPPED, Mutant("half of phi", {"storage": "half_phi"}, expect=("violated",),
                              why="phi/2 in place of phi: the bound -phi(0)/2 is too tight")))
EQ7 = Claim(
    id="lemma2.eq7", source="paper", group="lemma2", equation="(7)",
    statement="int tr(A^T B) <= [int tr(A^T A)]^(1/2) [int tr(B^T B)]^(1/2)",
    latex=r"\int_0^t " + TR + r"(A^\top B)\,\text{d}r\le\left[\int_0^t " + TR + r"(A^\top A)\,\text{d}r\right]^{1/2}"
          r"\left[\int_0^t " + TR + r"(B^\top B)\,\text{d}r\right]^{1/2}",
    method=_LEMMA2_METHOD, check=check_lemma2_eq7, replayers=_EXACT,
    mutants=(Mutant("(7) without its square roots", {"variant": "no_sqrt"}, expect=("violated",),
                    why="int tr(A^T B) <= int tr(A^T A) int tr(B^T B): fails for small norms"),))
EQ8 = Claim(
    id="lemma2.eq8", source="paper", group="lemma2", equation="(8)",
    statement="tr{[int_0^t A]^T [int_0^t A]} <= t int_0^t tr(A^T A)",
    latex=TR + r"\left\{\left[\int_0^t A\,\text{d}r\right]^\top\left[\int_0^t A\,\text{d}r\right]\right\}"
          r"\le t\int_0^t " + TR + r"(A^\top A)\,\text{d}r",
    method=_LEMMA2_METHOD, check=check_lemma2_eq8, replayers=_EXACT,
    mutants=(Mutant("t/2 for t", {"factor": "1/2"}, expect=("violated",),
                    why="(t/2) int tr(A^T A): fails for every constant A != 0"),))
EQ8_SHARP = Claim(
    id="lemma2.eq8_sharp", source="finding", group="lemma2", equation="(8)",
    statement="the factor t in (8) is sharp: for every c < 1, c*t in place of t fails on some A",
    latex=r"\forall c<1\ \exists A:\ " + TR + r"\left\{\left[\int_0^t A\right]^\top\left[\int_0^t A\right]\right\}>c\,t"
          r"\int_0^t " + TR + r"(A^\top A)",
    method="sympy (constant A gives equality) + exact counterexamples for c < 1",
    check=check_lemma2_eq8_sharp, requires=("symbolic_lemma2_eq8_constant",), replayers=_EXACT,
    mutants=(Mutant("c = 1 among the factors", {"factors": (*SHARP_FACTORS, "1")}, expect=("inconclusive",),
                    why="c = 1 is (8) itself, which holds: no counterexample, so sharpness is not shown"),))

#: the claims of this module, in the paper's order
CLAIMS = (EQ5, PASSIVITY, EQ7, EQ8, EQ8_SHARP)
