"""Symbolic (sympy) proofs of the algebraic identities of Wang & Xie (2011).

A proof forms ``residual = lhs - rhs`` with symbols, reduces it to a canonical rational
function (``sympy.cancel`` entrywise) and returns ``"proved"`` only when that is exactly 0;
otherwise ``"inconclusive"`` (never a false ``proved``). Each result states its substitutions:

- a *rotation* is ``R(q) = Q(q) / |q|^2`` with ``Q`` the quadratic quaternion form of a free
  non-zero quaternion ``q = (a, b, c, d)``: then ``R^T R = I`` and ``det R = 1`` hold
  identically, by construction, and every rotation arises this way;
- a *generic matrix* is nine independent symbols (no orthogonality used);
- the kinematics (1), ``dR/dt = R S(w)``, is substituted into the product rule.

The reduction machinery lives in :mod:`.ring`; the proofs that cover every graph (per node and
per edge, or by re-indexing sums over a symbolic number of nodes) and the exact counterexamples
to (23) are in :mod:`.steps`; the steps of dW/dt in :mod:`.functional`. This package is the only
place the toolkit imports sympy.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

from .chain import CHAIN_PROOFS
from .ring import GENERIC_SUBST, KINEMATICS_SUBST, ROTATION_SUBST, Ctx, SymMatrix, hat, is_zero, prove, vector, vee_skew
from .steps import STEP_PROOFS

__all__ = [
    "hat",
    "vee_skew",
    "prove",
    "is_zero",
    "Ctx",
    "SymMatrix",
    "PROOFS",
    "run_proof",
    "lemma2_exact",
    "lemma2_exact_fractions",
]


# ----------------------------------------------------------------------------- the proofs
def _eq3() -> dict:
    c = Ctx(["Ri", "Rj"], [], ["wi", "wj"])
    Ri, Rj, wi, wj = c.rotation("Ri"), c.rotation("Rj"), c.vector("wi"), c.vector("wj")
    lhs = (Rj * hat(wj)).T * Ri + Rj.T * Ri * hat(wi)
    rhs = Rj.T * Ri * hat(wi - Ri.T * Rj * wj)
    return prove(lhs - rhs, statement="(3) d/dt(R_j^T R_i) = R_j^T R_i S(w_i - R_i^T R_j w_j)",
                 substitutions=[ROTATION_SUBST, KINEMATICS_SUBST])


def _eq4() -> dict:
    A, B = sp.Matrix(3, 3, sp.symbols("A_0:9", real=True)), sp.Matrix(3, 3, sp.symbols("B_0:9", real=True))
    r1 = (B.T * A - (B.T * A).T) / 2 - (B.T * A - A.T * B) / 2
    th = sp.symbols("theta", real=True)
    n = vector("n")
    # Rodrigues: the rotation by theta about the unit axis n (|n| = 1 is not even needed here)
    R = sp.eye(3) + sp.sin(th) * hat(n) + (1 - sp.cos(th)) * hat(n) * hat(n)
    r2 = vee_skew(R) - sp.sin(th) * n
    return prove(sp.Matrix.vstack(r1.reshape(9, 1), r2),
                 statement="(4) skew(R_j^T R_i) = (R_j^T R_i - R_i^T R_j)/2; skew_vee(exp(theta S(n))) = sin(theta) n",
                 substitutions=[GENERIC_SUBST + " for R_i, R_j",
                                "Rodrigues R = I + sin(theta) S(n) + (1 - cos(theta)) S(n)^2"])


def _trace_kinetic() -> dict:
    c = Ctx(["R"], [], ["w"])
    R, w = c.rotation("R"), c.vector("w")
    Rd = R * hat(w)
    return prove((Rd.T * Rd).trace() - w.dot(w) * 2, statement="tr(dR/dt^T dR/dt) = 2 w^T w",
                 substitutions=[ROTATION_SUBST, KINEMATICS_SUBST])


def _trace_hat() -> dict:
    c = Ctx([], ["A"], ["w"])
    A, w = c.generic("A"), c.vector("w")
    return prove((A * hat(w)).trace() + vee_skew(A).dot(w) * 2, statement="tr(A S(w)) = -2 skew_vee(A)^T w",
                 substitutions=[GENERIC_SUBST])


def _lemma1_differential() -> dict:
    c = Ctx(["Ri", "Rj"], [], ["wi", "wj"])
    Ri, Rj, wi, wj = c.rotation("Ri"), c.rotation("Rj"), c.vector("wi"), c.vector("wj")
    Qdot = (Rj * hat(wj)).T * Ri + Rj.T * Ri * hat(wi)
    dphi = -Qdot.trace() / 2          # d/dt phi(Q) = d/dt tr(I - Q)/2
    wij = wi - Ri.T * Rj * wj
    return prove(dphi - wij.dot(vee_skew(Rj.T * Ri)),
                 statement="d/dt phi(R_j^T R_i) = w_ij^T skew_vee(R_j^T R_i) (the integrand of (5) is an exact "
                           "derivative)",
                 substitutions=[ROTATION_SUBST, KINEMATICS_SUBST, "phi(R) = tr(I - R)/2"])


def _eq15_edge() -> dict:
    c = Ctx(["Ri", "Rj"], [], ["wi", "wj"])
    Ri, Rj, wi, wj = c.rotation("Ri"), c.rotation("Rj"), c.vector("wi"), c.vector("wj")
    sij, sji = vee_skew(Rj.T * Ri), vee_skew(Ri.T * Rj)
    lhs = ((wi - Ri.T * Rj * wj).dot(sij) + (wj - Rj.T * Ri * wi).dot(sji)) / 2
    rhs = wi.dot(sij) + wj.dot(sji)
    return prove(lhs - rhs, statement="(15) per undirected edge {i, j}: the ordered pairs (i, j) and (j, i) of "
                 "1/2 (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i) sum to those of w_i^T skew_vee(R_j^T R_i); "
                 "the double sum over an undirected graph is the sum over its edges of both orientations",
                 substitutions=[ROTATION_SUBST])


def _eq17() -> dict:
    c = Ctx([], ["Ri", "Rj", "Rd"], ["wi"])
    Ri, Rj, Rd, wi = c.generic("Ri"), c.generic("Rj"), c.generic("Rd"), c.vector("wi")
    lhs = wi.dot(vee_skew(Rj.T * Ri) - vee_skew(Rd.T * Ri))
    rhs = -((Rj - Rd).T * Ri * hat(wi)).trace() / 2
    return prove(lhs - rhs, statement="(17) X_ij = -(1/2) tr{(R_j - R_j(t-T))^T R_i S(w_i)}",
                 substitutions=[GENERIC_SUBST + " for R_i, R_j, R_j(t-T)"])


def _eq25_middle() -> dict:
    c = Ctx([], ["Ri", "Rj", "Rl"], [])
    Ri, Rj, Rl = c.generic("Ri"), c.generic("Rj"), c.generic("Rl")
    lhs = vee_skew(Rl.T * Ri).dot(vee_skew(Rj.T * Ri))
    mid = (((Ri.T * Rl - Rl.T * Ri) / 2) * ((Rj.T * Ri - Ri.T * Rj) / 2)).trace() / 2
    return prove(lhs - mid, statement="(25), first equality, term by term: skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = "
                 "1/2 tr[((R_i^T R_l - R_l^T R_i)/2)((R_j^T R_i - R_i^T R_j)/2)]", substitutions=[GENERIC_SUBST])


def _three():
    c = Ctx(["Ri", "Rj", "Rl"], [], [])
    return c.rotation("Ri"), c.rotation("Rj"), c.rotation("Rl")


def _eq25_term_corrected() -> dict:
    Ri, Rj, Rl = _three()
    lhs = vee_skew(Rl.T * Ri).dot(vee_skew(Rj.T * Ri))
    rhs = (Rl.T * Rj - Rl.T * Ri * Rj.T * Ri).trace() / 4
    return prove(lhs - rhs, statement="term by term: skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = 1/4 tr[R_l^T R_j - "
                 "R_l^T R_i R_j^T R_i] (R_l^T R_j, not R_l^T R_i: the printed last form of (25) needs the relabelling "
                 "(26))",
                 substitutions=[ROTATION_SUBST])


def _eq27_term() -> dict:
    Ri, Rj, Rl = _three()
    S = Rl.T * Ri + Ri.T * Rl
    J = Rj.T * Ri
    lhs = (S - S * J).trace() / 4
    ab = vee_skew(Rl.T * Ri).dot(vee_skew(J))
    rhs = ab + ((Rl.T * Ri).trace() - (Rl.T * Rj).trace()) / 2
    return prove(lhs - rhs, statement="(27) reading a, term by term: 1/4 tr[S - S R_j^T R_i] = skew_vee^T(R_l^T R_i) "
                 "skew_vee(R_j^T R_i) + 1/2 [tr(R_l^T R_i) - tr(R_l^T R_j)] with S = R_l^T R_i + R_i^T R_l; "
                 "the bracket sums to 0 over the graph by (26), so (27)a equals the left side of (25) on every "
                 "configuration",
                 substitutions=[ROTATION_SUBST])


def _eq27_d_term() -> dict:
    Ri, Rj, Rl = _three()
    S = Rl.T * Ri + Ri.T * Rl
    d = S.trace() - (Rl.T * Ri).trace() - (Ri.T * Rl * Rj.T * Ri).trace()
    return prove(d - ((Rl.T * Ri).trace() - (Rl.T * Rj).trace()),
                 statement="(27) reading d, term by term: the bracket is "
                 "tr(R_l^T R_i) - tr(R_l^T R_j), which sums to 0 over the graph by (26) on EVERY configuration "
                 "(so reading d is vacuous, not a reformulation of (25))", substitutions=[ROTATION_SUBST])


def _eq7_equality() -> dict:
    c = sp.symbols("c", nonnegative=True)
    IAA = sp.symbols("I_AA", nonnegative=True)
    # B = c A: int tr(A^T B) = c I_AA and [I_AA]^(1/2) [c^2 I_AA]^(1/2) = c I_AA
    return prove(c * IAA - sp.sqrt(IAA) * sp.sqrt(c**2 * IAA), statement="(7) is an equality for B = c A, c >= 0",
                 substitutions=["B = c A, c >= 0"])


#: name -> proof function (each returns a plain-data record).
PROOFS = {
    "model.eq3": _eq3,
    "model.eq4": _eq4,
    "model.trace_kinetic": _trace_kinetic,
    "model.trace_hat": _trace_hat,
    "lemma1.differential": _lemma1_differential,
    "proof.eq15.edge": _eq15_edge,
    "proof.eq17": _eq17,
    "proof.eq25.middle": _eq25_middle,
    "proof.eq25.term_corrected": _eq25_term_corrected,
    "proof.eq27.a_term": _eq27_term,
    "proof.eq27.d_term": _eq27_d_term,
    "lemma2.eq7_equality": _eq7_equality,
    **STEP_PROOFS,
    **CHAIN_PROOFS,
}


def run_proof(name: str) -> dict:
    """Run the named proof of :data:`PROOFS` and return its record (keys sorted, lists as lists).

    Every call computes the proof afresh: nothing is cached here. The report computes each proof once, as
    the evidence kind of its name (:mod:`attsync_verify.ledger.evidence.symbolic`), and hands its record
    to the checks that declare it.
    """
    if name not in PROOFS:
        raise KeyError(f"unknown proof {name!r}; known: {sorted(PROOFS)}")
    rec = PROOFS[name]()
    return {k: list(v) if isinstance(v, (list, tuple)) else v for k, v in sorted(rec.items())}


# ----------------------------------------------------------------------------- Lemma 2, exactly
def _poly_matrix(coeffs, t):
    """``sum_k C_k t^k`` from nested lists ``coeffs[k][a][b]`` of ints / Fractions / strings."""
    deg = len(coeffs)
    p, q = len(coeffs[0]), len(coeffs[0][0])
    return sp.Matrix(p, q, lambda a, b: sum(sp.Rational(str(Fraction(coeffs[k][a][b]))) * t**k for k in range(deg)))


def lemma2_exact(A_coeffs: Sequence[Any], B_coeffs: Sequence[Any], t_end: Fraction | int | str, *,
                 factor8: Fraction | int | str = 1) -> dict:
    """(7) and (8) for polynomial matrix functions, integrated exactly in rational arithmetic.

    ``A(t) = sum_k A_coeffs[k] t^k`` (same for B; rational entries), on ``[0, t_end]``
    (rational). Returns exact rationals (as strings) and the exact signs:
    ``eq7_holds`` compares ``int tr(A^T B)`` with the root of the product of the squared
    norms without any rounding (by squaring when the left side is positive);
    ``eq8_holds`` tests ``factor8 * t int tr(A^T A) - tr{[int A]^T [int A]} >= 0``.
    """
    t = sp.symbols("t", nonnegative=True)
    T = sp.Rational(str(Fraction(t_end)))
    A, B = _poly_matrix(A_coeffs, t), _poly_matrix(B_coeffs, t)

    def _tr(X: Any) -> Any:
        return X.trace()

    def integ(e: Any) -> Any:
        return sp.integrate(sp.expand(e), (t, 0, T))

    IAB, IAA, IBB = integ(_tr(A.T * B)), integ(_tr(A.T * A)), integ(_tr(B.T * B))
    intA = A.applyfunc(integ)
    lhs8 = _tr(intA.T * intA)
    m8 = sp.Rational(str(Fraction(factor8))) * T * IAA - lhs8
    eq7 = bool(IAB <= 0 or IAB**2 <= IAA * IBB)
    gap7 = IAA * IBB - IAB**2    # exact; >= 0 is Cauchy-Schwarz
    return {"IAB": str(IAB), "IAA": str(IAA), "IBB": str(IBB), "eq7_holds": eq7, "eq7_gap": str(gap7),
            "eq7_margin": float(sp.sqrt(IAA * IBB) - IAB), "eq8_holds": bool(m8 >= 0), "eq8_margin_exact": str(m8),
            "eq8_margin": float(m8)}


def _polymul(p: list, q: list) -> list:
    out = [Fraction(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        if a:
            for j, b in enumerate(q):
                out[i + j] += a * b
    return out


def _polyint(p: list, T: Fraction) -> Fraction:
    return sum((c * T ** (k + 1) / (k + 1) for k, c in enumerate(p)), Fraction(0))


def lemma2_exact_fractions(A_coeffs: Sequence[Any], B_coeffs: Sequence[Any], t_end: Fraction | int | str, *,
                           factor8: Fraction | int | str = 1, no_sqrt7: bool = False) -> dict:
    """The same quantities as :func:`lemma2_exact` with Python ``Fraction`` polynomial
    arithmetic (exact, and ~50x faster than ``sympy.integrate``); cross-checked against it
    in ``tests/test_symbolic.py``. ``no_sqrt7`` drops the square roots of (7) (a MUTANT)."""
    T = Fraction(t_end)
    A = [[[Fraction(A_coeffs[k][a][b]) for k in range(len(A_coeffs))] for b in range(len(A_coeffs[0][0]))]
         for a in range(len(A_coeffs[0]))]
    B = [[[Fraction(B_coeffs[k][a][b]) for k in range(len(B_coeffs))] for b in range(len(B_coeffs[0][0]))]
         for a in range(len(B_coeffs[0]))]
    ent = [(a, b) for a in range(len(A)) for b in range(len(A[0]))]
    IAB = sum((_polyint(_polymul(A[a][b], B[a][b]), T) for a, b in ent), Fraction(0))
    IAA = sum((_polyint(_polymul(A[a][b], A[a][b]), T) for a, b in ent), Fraction(0))
    IBB = sum((_polyint(_polymul(B[a][b], B[a][b]), T) for a, b in ent), Fraction(0))
    intA2 = sum((_polyint(A[a][b], T) ** 2 for a, b in ent), Fraction(0))
    m8 = Fraction(factor8) * T * IAA - intA2
    if no_sqrt7:
        eq7, m7 = IAB <= IAA * IBB, float(IAA * IBB - IAB)
    else:
        eq7 = IAB <= 0 or IAB * IAB <= IAA * IBB
        # margin sqrt(IAA IBB) - IAB without cancellation: (IAA IBB - IAB^2) / (sqrt(IAA IBB) + IAB) for IAB > 0
        root = float(IAA * IBB) ** 0.5
        m7 = float(IAA * IBB - IAB * IAB) / (root + float(IAB)) if IAB > 0 else root - float(IAB)
    return {"IAB": str(IAB), "IAA": str(IAA), "IBB": str(IBB), "eq7_holds": bool(eq7),
            "eq7_gap": str(IAA * IBB - IAB * IAB), "eq7_margin": m7, "eq8_holds": bool(m8 >= 0),
            "eq8_margin_exact": str(m8), "eq8_margin": float(m8)}
