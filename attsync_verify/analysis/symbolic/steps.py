"""sympy proofs of the steps of Theorem 1's proof that hold for every graph, and of the exact
counterexamples to the steps that do not.

General statements, each by an argument that covers every graph (not a list of test graphs):

- ``proof.eq14.edge`` / ``proof.eq16.edge``: dV/dt of (13) equals the right side of (14) (and of (16)).
  Both sides are sums of *node terms* (one per body i) and *ordered-pair terms* (one per
  ``(i, j in N_i)``); every ordered pair belongs to exactly one undirected edge, so
  ``dV/dt - rhs = sum_i node_i + sum_{edges {i, j}} (pair_ij + pair_ji)``. A node term is the kinetic-energy
  rate from (2) with the node's damping torque minus the right side's damping term: what is left is the
  gyroscopic work ``w^T S(H w) w`` (generic symmetric H, generic 3x3 ``K_D,i + P_i``), which reduces to 0;
  each edge's two pair terms sum to exactly
  0 with free quaternions for the relative rotations ``R_j^T R_i``, ``R_i^T R_j(t-T)``,
  ``R_j^T R_i(t-T)`` and free vectors for the four velocities. Hence the identity holds on every graph, for
  matrix-valued gains.
- ``proof.eq26.reindex``: ``sum_i sum_{j in N_i} f(j) = sum_i sum_{j in N_i} f(i)`` for ANY f (here
  ``f(j) = tr(M^T R_j)``, ``M = sum_l R_l``, by linearity of the trace) and any symmetric adjacency
  ``A`` (an undirected graph), by re-indexing sympy ``Sum`` objects over a symbolic number of nodes
  ``n``: swap the finite sums, rename the bound indices, use ``A_ji = A_ij``.
- ``definition.skew_vee_zero_set``: ``|q|^2 skew_vee(R(q)) = 2 a (b, c, d)`` for a free quaternion
  ``q = (a, b, c, d)``: ``skew_vee(R) = 0`` iff ``R = I`` or ``R`` is a half turn.
- ``lemma2.eq8_constant``: (8) is an equality for every constant ``A`` of any shape ``p x q``
  (sympy ``MatrixSymbol`` with symbolic ``p``, ``q``).

Counterexamples (the residual is exactly NOT zero):

- ``proof.eq23.counterexample``: ``w_j = 2 pi e_z``, ``T = 1``: ``R_j^T(t-T) R_j(t) - I = 0`` for every
  t while ``|R_j^T(t-T) dR_j/dt(xi) T|_F^2 = 8 pi^2`` for every xi; ``proof.eq23.integral_form``: the
  correct (integral) form holds identically for the same motion.
"""

from __future__ import annotations

from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

from .ring import KINEMATICS_SUBST, ROTATION_SUBST, Ctx, SymMatrix, hat, prove, vee_skew
from .trees import tree_induction

__all__ = ["STEP_PROOFS", "eq26_reindex", "eq28_term"]


def _pair_terms(c: Ctx, i: str, j: str, form: str):
    """The ordered-pair term ``pair_ij`` of ``dV/dt - rhs`` (see the module docstring) for
    ``form`` = "14" or "16". Rotations enter only through the relative rotations
    ``Q_ji = R_j^T R_i`` (with ``Q_ij = Q_ji^T``) and ``D_ij = R_i^T R_j(t-T)``, each a free-quaternion
    rotation."""
    Q = c.rotation("Q") if i == "i" else c.rotation("Q").T             # R_j^T R_i
    D = c.rotation(f"D{i}{j}")                                          # R_i^T R_j(t-T)
    wi, wj, wjd = (c.vector(x) for x in (f"w{i}", f"w{j}", f"w{j}d"))
    kv, kp = c.symbol("k_v"), c.symbol("k_P")
    e = wi - D * wjd                                                    # w_i - R_i^T R_j(t-T) w_j(t-T)
    s_now, s_del = vee_skew(Q), vee_skew(D.T)                           # skew_vee(R_j^T R_i), skew_vee(R_j^T(t-T) R_i)
    wij = wi - Q.T * wj                                                 # w_i - R_i^T R_j w_j
    # dV/dt from (13), the pair's share: w_i^T (its torque term of (6)), (k_P/2) d/dt phi(R_j^T R_i)
    # with the kinematics (1) substituted, and (k_v/2) d/dt int_{t-T}^t |w_j|^2 (Leibniz)
    torque = e * (kv * -1) - s_del * kp
    Qdot = hat(wj) * Q * (-1) + Q * hat(wi)                             # d/dt(R_j^T R_i) = -S(w_j) Q + Q S(w_i)
    dphi = Qdot.trace() * (-1) / 2
    dV = wi.dot(torque) + dphi * kp / 2 + (wj.dot(wj) - wjd.dot(wjd)) * kv / 2
    if form == "14":
        rhs = e.dot(e) * kv * (-1) / 2 - wi.dot(s_del) * kp + wij.dot(s_now) * kp / 2
    else:  # (16): k_P sum X_ij, X_ij = w_i^T [skew_vee(R_j^T R_i) - skew_vee(R_j^T(t-T) R_i)]
        rhs = e.dot(e) * kv * (-1) / 2 + wi.dot(s_now - s_del) * kp
    return dV - rhs


def _node_term(c: Ctx, i: str):
    """Node i's share of ``dV/dt - rhs``, derived from the dynamics (2): ``d/dt (1/2 w^T H w) = w^T H dw/dt`` with
    ``H dw/dt = S(H w) w + tau`` and, of (6), the node's own torque ``-(K_D,i + P_i) w_i`` (the pair torques are in
    the pair terms, which use ``w_i^T tau``); minus the right side's ``-w_i^T (K_D,i + P_i) w_i``. What is left is
    the gyroscopic work ``w^T S(H w) w``, which vanishes for every symmetric H (step ``kinetic``): a derivation,
    not the same expression written twice (the damping term itself is copied by (14)/(16) and proves nothing)."""
    wi, G = c.vector(f"w{i}"), c.generic(f"G{i}")
    Hg = c.generic(f"H{i}")
    H = (Hg + Hg.T) / 2                                               # a generic symmetric inertia
    H_wdot = hat(H * wi) * wi - G * wi                                # (2): H dw/dt = S(H w) w + tau_node
    return wi.dot(H_wdot) - wi.dot(G * wi) * (-1)


def _dV_edge(form: str) -> dict:
    c = Ctx(["Q", "Dij", "Dji"], ["Gi", "Hi"], ["wi", "wj", "wid", "wjd"], scalars=("k_v", "k_P"))
    if form == "14":
        # (15) applied to the printed (14) gives (16); here (14) itself (Lemma 1's term unexpanded)
        statement = ("(14): dV/dt of (13) = -(k_v/2) sum|e_ij|^2 - sum w_i^T (K_D,i + P_i) w_i - k_P sum w_i^T "
                     "skew_vee(R_j^T(t-T) R_i) + (k_P/2) sum (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i), on EVERY "
                     "graph")
    else:
        statement = ("(16): dV/dt of (13) = -(k_v/2) sum|e_ij|^2 - sum w_i^T (K_D,i + P_i) w_i + k_P sum X_ij, on "
                     "EVERY graph")
    res = _pair_terms(c, "i", "j", form) + _pair_terms(c, "j", "i", form)
    node = _node_term(c, "i")
    rec = prove(res + node, statement=statement + ": per undirected edge the two ordered-pair terms sum to 0 and "
                "per node the kinetic-energy rate from (2) with the damping torque leaves the gyroscopic work "
                "w^T S(H w) w = 0; dV/dt - rhs is a sum of such edge and node terms on any graph",
                substitutions=[ROTATION_SUBST + " for R_j^T R_i, R_i^T R_j(t-T), R_j^T R_i(t-T) (independent: every "
                               "product of rotations is a rotation; no relation among them is used)",
                               KINEMATICS_SUBST + ": d/dt(R_j^T R_i) = -S(w_j) R_j^T R_i + R_j^T R_i S(w_i)",
                               "K_D,i + P_i = G_i a generic 3x3 matrix (matrix-valued gains)",
                               "d/dt (1/2 w^T H w) = w^T H dw/dt with (2), H a generic symmetric matrix (the "
                               "gyroscopic term's work w^T S(H w) w is part of the node residual)",
                               "d/dt int_(t-T)^t |w_j|^2 = |w_j(t)|^2 - |w_j(t-T)|^2 (Leibniz; step `leibniz`)"])
    single = prove(_pair_terms(c, "i", "j", form), statement="one ordered pair alone", substitutions=[])
    rec["single_pair_is_not_zero"] = single["verdict"] == "inconclusive"   # the edge pairing is needed
    leib = _leibniz_delay()
    rec["leibniz"] = leib["verdict"]
    if leib["verdict"] != "proved":
        rec["verdict"] = "inconclusive"
    return rec


def _leibniz_delay() -> dict:
    t, s, T = sp.symbols("t s T", real=True)
    g = sp.Function("g")
    dJ = sp.diff(sp.Integral(g(s), (s, t - T, t)), t).doit()
    return prove(sp.simplify(dJ - (g(t) - g(t - T))), statement="d/dt int_(t-T)^t g = g(t) - g(t-T)",
                 substitutions=["g continuous (piecewise: away from the multiples of T)"])


def eq26_reindex(*, symmetric: bool = True) -> dict:
    """(26) by re-indexing: ``sum_i sum_j A_ij f(j) = sum_i sum_j A_ij f(i)`` with ``A`` the adjacency
    matrix over a symbolic number of nodes ``n``. ``symmetric=False`` (a MUTANT: a directed graph)
    drops the step ``A_ji = A_ij``, and the residual does not vanish."""
    n = sp.Symbol("n", integer=True, positive=True)
    i, j, k = sp.symbols("i j k", integer=True)
    A, f = sp.IndexedBase("A"), sp.IndexedBase("f")
    lhs = sp.Sum(A[i, j] * f[j], (j, 1, n), (i, 1, n))
    rhs = sp.Sum(A[i, j] * f[i], (j, 1, n), (i, 1, n))
    swapped = lhs.reorder((0, 1))                                        # finite sums commute
    renamed = swapped.xreplace({i: k}).xreplace({j: i}).xreplace({k: j})   # rename the bound indices i <-> j
    steps = ["swap the two finite sums (Sum.reorder)", "rename the bound indices i <-> j"]
    out = renamed
    if symmetric:
        out = renamed.xreplace({A[j, i]: A[i, j]})
        steps.append("A_ji = A_ij (the graph is undirected)")
    ok = out == rhs
    residual = "0" if ok else str(sp.simplify(out - rhs))
    return {"verdict": "proved" if ok else "inconclusive",
            "statement": "(26): sum_i sum_l sum_(j in N_i) tr(R_l^T R_j) = sum_i sum_l sum_(j in N_i) tr(R_l^T R_i) "
                         "for every undirected graph on any number n of nodes and ANY matrices R_l (no rotation "
                         "property used)",
            "substitutions": ["sum_l tr(R_l^T R_j) = tr(M^T R_j) = f(j), M = sum_l R_l (linearity of the trace)",
                              "sum_(j in N_i) = sum_(j=1)^n A_ij with A the adjacency matrix, n symbolic"] + steps,
            "residual": residual}


def _skew_vee_zero_set() -> dict:
    a, b, c, d = sp.symbols("a b c d", real=True)
    N = a ** 2 + b ** 2 + c ** 2 + d ** 2
    Q = sp.Matrix([[a**2 + b**2 - c**2 - d**2, 2 * (b * c - a * d), 2 * (b * d + a * c)],
                   [2 * (b * c + a * d), a**2 - b**2 + c**2 - d**2, 2 * (c * d - a * b)],
                   [2 * (b * d - a * c), 2 * (c * d + a * b), a**2 - b**2 - c**2 + d**2]])
    R = Q / N
    res = (vee_skew(R) * N - 2 * a * sp.Matrix([b, c, d])).applyfunc(sp.cancel)
    rec = prove(res, statement="|q|^2 skew_vee(R(q)) = 2 a (b, c, d): skew_vee(R) = 0 iff a = 0 (a half turn) or "
                "(b, c, d) = 0 (R = I); so skew_vee(R_j^T R_i) = 0 does not force R_j^T R_i = I",
                substitutions=[ROTATION_SUBST])
    return rec


def _rot_z(c, s):
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _eq23(variant: str) -> dict:
    """(23) for the constant velocity ``w_j = 2 pi e_z``, ``T = 1``: ``R_j(x) = R_z(2 pi x)``. The rotations
    at the angles ``2 pi (t - 1)`` and ``2 pi xi`` are written with free cosines and sines
    ``(c1, s1)``, ``(c2, s2)``, reduced modulo ``c^2 + s^2 = 1`` (a polynomial reduction, exact); the
    flow property ``R_j(t) = R_j(t - 1) R_z(2 pi)`` with ``R_z(2 pi) = I`` (sympy evaluates it) gives
    the left side."""
    c1, s1, c2, s2 = sp.symbols("c1 s1 c2 s2", real=True)
    rel = [c1 ** 2 + s1 ** 2 - 1, c2 ** 2 + s2 ** 2 - 1]
    T = sp.Integer(1)
    w = sp.Matrix([0, 0, 2 * sp.pi])
    R_tm = _rot_z(c1, s1)                                        # R_j(t - T)
    full_turn = _rot_z(sp.cos(2 * sp.pi * T), sp.sin(2 * sp.pi * T))   # exp(T S(w_j)) = R_z(2 pi) (= I, by sympy)
    R_t = R_tm * full_turn                                       # R_j(t) = R_j(t - T) exp(T S(w_j))

    def red(e: Any) -> Any:
        return sp.reduced(sp.expand(e), rel, c1, s1, c2, s2)[1]

    lhs = (R_tm.T * R_t - sp.eye(3)).applyfunc(red)
    if variant == "printed":
        rhs = R_tm.T * _rot_z(c2, s2) * hat(w) * T               # R_j^T(t-T) dR_j/dt(xi) T, dR/dt = R S(w)
        fro = red((rhs.T * rhs).trace())
        ok = bool(lhs == sp.zeros(3, 3) and fro.is_positive)
        return {"verdict": "violated" if ok else "inconclusive",
                "statement": "(23) as printed: R_j^T(t-T) R_j - I = R_j^T(t-T) dR_j/dt(xi) T for some xi in [t-T, t]; "
                             "for w_j = 2 pi e_z, T = 1 the left side is 0 for every t and the right side has squared "
                             "Frobenius norm 8 pi^2 for EVERY xi, so no xi exists",
                "substitutions": ["R_j(x) = exp(x S(w_j)) = R_z(2 pi x) (constant w_j = 2 pi e_z solves (1))", "T = 1",
                                  "cos, sin of 2 pi (t - 1) and 2 pi xi as free symbols with c^2 + s^2 = 1"],
                "lhs": str(lhs.tolist()), "rhs_frobenius_squared": str(fro), "residual": str(fro)}
    t, s = sp.symbols("t s", real=True)
    Rs = _rot_z(sp.cos(w[2] * s), sp.sin(w[2] * s))
    integral = (Rs * hat(w)).applyfunc(lambda e: sp.integrate(e, (s, t - T, t)))    # int dR_j/ds ds
    Rt = _rot_z(sp.cos(w[2] * t), sp.sin(w[2] * t))
    Rtm = _rot_z(sp.cos(w[2] * (t - T)), sp.sin(w[2] * (t - T)))
    res = (Rtm.T * Rt - sp.eye(3) - Rtm.T * integral).applyfunc(lambda e: sp.expand_trig(sp.expand(e)))
    res = res.applyfunc(sp.simplify)
    return prove(res, statement="(23) in integral form: R_j^T(t-T) R_j(t) - I = R_j^T(t-T) int_(t-T)^t dR_j/ds ds "
                 "(for the same motion; in general it is the fundamental theorem of calculus)",
                 substitutions=["R_j(t) = exp(t S(w_j)), w_j = 2 pi e_z", "T = 1"])


def _eq8_constant_any_shape() -> dict:
    p, q = sp.symbols("p q", integer=True, positive=True)
    t = sp.Symbol("t", positive=True)
    A = sp.MatrixSymbol("A", p, q)
    intA = t * A                                                 # int_0^t A dr for constant A
    res = sp.Trace(intA.T * intA) - t * (t * sp.Trace(A.T * A))  # t * int_0^t tr(A^T A) dr = t * t tr(A^T A)
    rec = prove(sp.simplify(res), statement="(8) is an equality for every constant A of any shape p x q: so for any "
                "c < 1, c*t in place of t fails for every constant A != 0 (the factor t is sharp)",
                substitutions=["constant A (sympy MatrixSymbol, symbolic p x q), int_0^t A dr = t A"])
    return rec


def eq28_term(*, eigenvalue: str = "min") -> dict:
    """(28) term by term: with ``S = R_l^T R_i + R_i^T R_l``, ``J = R_j^T R_i``,
    ``tr(S (I - J)) - lambda_min(S) tr(I - J) = 8 |u x v|^2 / (|q|^2 |p|^2) >= 0``, where ``R_l^T R_i = R(q)``,
    ``J = R(p)`` are free-quaternion rotations with vector parts u, v (independent: R_l and R_j are free given
    R_i). Two residuals: (i) ``S - lambda I = 4 u u^T / |q|^2`` with ``lambda = 2 (a^2 - |u|^2)/|q|^2 = 2 cos
    theta``: PSD and singular (any x orthogonal to u), so lambda IS lambda_min(S); (ii) the term identity, whose
    right side is a square over a positive denominator. ``eigenvalue="max"`` (a MUTANT: ``lambda = 2``, the
    largest eigenvalue) fails both."""
    c = Ctx(["Q", "P"], [], [])
    Q, J = c.rotation("Q"), c.rotation("P")
    g = c.gens
    a, u = g["Q_a"], [g["Q_b"], g["Q_c"], g["Q_d"]]
    v = [g["P_b"], g["P_c"], g["P_d"]]
    S = Q + Q.T
    lam = c.scalar(2 * (a ** 2 - sum(x ** 2 for x in u)), (1, 0)) if eigenvalue == "min" else c.scalar(c.ring(2))
    eye = c.eye()
    uu = SymMatrix([[c.scalar(4 * x * y, (1, 0)) for y in u] for x in u])
    psd = (S - eye * lam) - uu
    cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    square = c.scalar(8 * sum(x ** 2 for x in cross), (1, 1))
    term = (S * (eye - J)).trace() - lam * (eye - J).trace() - square
    rec = prove(SymMatrix(psd.rows + [[term, term * 0, term * 0]]),
                statement="(28) term by term: tr(S (I - J)) - lambda_min(S) tr(I - J) = 8 |u x v|^2/(|q|^2 |p|^2) >= 0 "
                          "for S = R_l^T R_i + R_i^T R_l, J = R_j^T R_i (R_l^T R_i = R(q), J = R(p), u, v their vector "
                          "parts); and S - lambda_min(S) I = 4 u u^T/|q|^2 (PSD, singular), lambda_min(S) = 2 cos "
                          "theta(R_l^T R_i)" + ("" if eigenvalue == "min" else " [MUTANT: lambda_max = 2]"),
                substitutions=[ROTATION_SUBST + " for R_l^T R_i and R_j^T R_i (independent)",
                               "tr(S (I - J)) = tr(S - S J): with (27) reading a (proof.eq27.a_term) and (26), "
                               "(1/4) sum tr[S - S J] is the left side of (25), so the sum of the terms gives (28)"])
    return rec


#: name -> proof function (plain-data records). ``proof.eq23.counterexample`` returns
#: ``"violated"`` when the printed (23) fails exactly.
STEP_PROOFS = {
    "proof.eq14.edge": lambda: _dV_edge("14"),
    "proof.eq16.edge": lambda: _dV_edge("16"),
    "proof.eq26.reindex": eq26_reindex,
    "definition.skew_vee_zero_set": _skew_vee_zero_set,
    "proof.eq23.counterexample": lambda: _eq23("printed"),
    "proof.eq23.integral_form": lambda: _eq23("integral"),
    "lemma2.eq8_constant": _eq8_constant_any_shape,
    "proof.eq28.term": eq28_term,
    "proof.eq24.tree_induction": tree_induction,
}
