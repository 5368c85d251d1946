"""sympy checks of the algebraic steps of dV/dt (16) and of the corrected functional W.

Each step returns a residual that sympy must reduce to exactly 0 (then it is *proved*, for
the stated assumptions); the analytic steps (Cauchy-Schwarz in time, Lemma 1) are named in
docs/functional.md and are not claimed here.

Steps (names as in docs/functional.md):

1. ``kinetic``: ``w^T S(H w) w = 0`` for every w and symmetric H (the gyroscopic term does no work).
2. ``kv_square``: per ordered pair, with ``u = Q w_jd`` and Q ANY rotation (a free quaternion
   ``Q = R(q)``, so half turns are included and orthogonality is exact):
   ``-k_v w_i^T (w_i - u) + (k_v/2)(|w_i|^2 - |w_jd|^2) = -(k_v/2) |w_i - u|^2``; together with
   ``kv_symmetry`` this is the k_v part of (16).
3. ``kv_symmetry``: ``sum_i sum_{j in N_i} |w_j|^2 = sum_i |N_i| |w_i|^2`` on every graph (per edge),
   cross-checked on named graphs.
4. ``leibniz_Q``: ``d/dt int_{t-T}^t (s - t + T) g(s) ds = T g(t) - int_{t-T}^t g`` for an
   undefined g (Leibniz rule).
5. ``fubini_Q``: ``int_{-T}^0 int_{t+theta}^t g ds dtheta = int_{t-T}^t (s - t + T) g(s) ds``,
   via an antiderivative G of g: both sides equal ``T G(t) - int_{t-T}^t G``.
6. ``skew_frobenius``: ``|M|_F^2 = |sym M|_F^2 + 2 |skew_vee(M)|^2`` for a generic 3x3 M, so
   ``|skew_vee(M)| <= |M|_F / sqrt(2)`` (used in ``|X_ij| <= |w_i| (T int_{t-T}^t |w_j|^2)^(1/2)``).
7. ``young``: ``a b - a^2/2 - b^2/2 = -(a - b)^2/2``.
8. ``dW_assembly``: with ``a_ij = sqrt(T |w_i|^2)``, ``b_j = sqrt(J_j)`` and scalars ``J_j``, ``X_ij``,
   ``|e_ij|^2``: dW/dt as defined equals
   ``-(k_v/2) sum|e|^2 - sum w_i^T (G_i - k_P T |N_i| I) w_i - k_P sum_ij [(a_ij - b_j)^2/2 + (a_ij b_j - X_ij)]``
   on EVERY graph, for matrix-valued ``G_i = K_D,i + P_i``: both sides are sums of node terms
   (``-w_i^T G_i w_i``, identical for a generic 3x3 ``G_i``) and ordered-pair terms (``k_P T |N_i| |w_i|^2``
   is one unit ``k_P T |w_i|^2`` per pair leaving i); each edge's two pair terms sum to exactly 0.
   The named test graphs (isotropic damping) are a cross-check.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

__all__ = ["DW_STEP_NAMES", "MUTATIONS", "dW_step", "dW_steps", "dW_per_link_step", "PER_LINK_SHARES"]


def _hat(v):
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _vec(name):
    return sp.Matrix(sp.symbols(f"{name}0:3", real=True))


def _step(name, statement, residual):
    r = sp.expand(residual)            # polynomial identities reduce here
    if r != 0:
        r = sp.cancel(r)               # rational ones (Cayley-parametrised rotations) here
    if r != 0:
        r = sp.simplify(r)             # integrals and functions of t
    return {"name": name, "statement": statement, "residual": str(r)}


def _kinetic():
    w = _vec("w")
    a, b, c, d, e, f = sp.symbols("h0:6", real=True)
    H = sp.Matrix([[a, b, c], [b, d, e], [c, e, f]])
    return _step("kinetic", "w^T S(H w) w = 0 (H symmetric)", (w.T * _hat(H * w) * w)[0])


def _kv_square():
    from .ring import Ctx

    c = Ctx(["Q"], [], ["wi", "wjd"], scalars=("k_v",))
    Q, wi, wjd, k_v = c.rotation("Q"), c.vector("wi"), c.vector("wjd"), c.symbol("k_v")
    u = Q * wjd                                   # R_i^T R_j(t-T) w_j(t-T), Q any rotation (a free quaternion)
    lhs = (wi.dot(wi - u) * (-1) + (wi.dot(wi) - wjd.dot(wjd)) / 2) * k_v
    rhs = (wi - u).dot(wi - u) * k_v * (-1) / 2
    ok = (lhs - rhs).is_zero()
    return {"name": "kv_square", "statement": "-k_v w_i^T(w_i - Q w_jd) + (k_v/2)(|w_i|^2 - |w_jd|^2) = "
            "-(k_v/2)|w_i - Q w_jd|^2 for EVERY rotation Q = R(q) (free quaternion; 180 deg turns included)",
            "residual": "0" if ok else "not reduced to 0"}


_GRAPHS = {"path:2": [(0, 1)], "ring:3": [(0, 1), (1, 2), (0, 2)],
           "paper-tree": [(0, 1), (0, 4), (4, 5), (1, 2), (1, 3)], "triangle+pendant": [(0, 1), (1, 2), (0, 2), (2, 3)]}


def _pairs(edges):
    return [(i, j) for i, j in edges] + [(j, i) for i, j in edges]


def _kv_symmetry(mutated: bool = False):
    symmetric = not mutated
    # sum_i sum_(j in N_i) |w_j|^2 = sum_i sum_j A_ij x_j with x_j = |w_j|^2 and A the adjacency matrix over a
    # symbolic number n of nodes; swapping the finite sums, renaming the bound indices and A_ji = A_ij give
    # sum_i sum_j A_ij x_i = sum_i |N_i| x_i (|N_i| = sum_j A_ij). ``symmetric=False`` (a MUTANT: a directed
    # graph) drops A_ji = A_ij, and the residual does not vanish. The named graphs are a cross-check.
    n = sp.Symbol("n", integer=True, positive=True)
    i, j, k = sp.symbols("i j k", integer=True)
    A, x = sp.IndexedBase("A"), sp.IndexedBase("x")
    lhs = sp.Sum(A[i, j] * x[j], (j, 1, n), (i, 1, n))
    rhs = sp.Sum(x[i] * sp.Sum(A[i, j], (j, 1, n)), (i, 1, n))        # sum_i |N_i| x_i
    out = lhs.reorder((0, 1)).xreplace({i: k}).xreplace({j: i}).xreplace({k: j})   # swap, rename i <-> j
    if symmetric:
        out = out.xreplace({A[j, i]: A[i, j]})                           # undirected: A_ji = A_ij
    (inner, (jj, lo, hi)), outer = (out.function, out.limits[0]), out.limits[1]
    out = sp.Sum(sp.factor_terms(sp.Sum(inner, (jj, lo, hi))), outer)   # x_i does not depend on j: factor it out
    res = sp.sympify(0) if out == rhs else sp.Symbol("not_reindexed")
    for name, edges in _GRAPHS.items():
        m = 1 + max(max(e) for e in edges)
        y = sp.symbols(f"n_{name.replace(':', '_').replace('-', '_').replace('+', '_')}_0:{m}")
        deg = [sum(1 for p in _pairs(edges) if p[0] == v) for v in range(m)]
        res += sum(y[b] for a, b in _pairs(edges)) - sum(deg[v] * y[v] for v in range(m))
    return _step("kv_symmetry", "sum_i sum_(j in N_i) |w_j|^2 = sum_i |N_i| |w_i|^2 on every undirected graph: the "
                 "double sum over a symbolic number n of nodes re-indexed (swap the sums, rename i <-> j, A_ji = A_ij, "
                 f"|N_i| = sum_j A_ij); cross-checked on {', '.join(_GRAPHS)}", res)


def _leibniz_Q():
    t, s, T = sp.symbols("t s T", real=True)
    g = sp.Function("g")
    Q = sp.Integral((s - t + T) * g(s), (s, t - T, t))
    dQ = sp.diff(Q, t).doit()
    target = T * g(t) - sp.Integral(g(s), (s, t - T, t))
    residual = sp.simplify(dQ - target)
    return _step("leibniz_Q", "d/dt int_(t-T)^t (s-t+T) g(s) ds = T g(t) - int_(t-T)^t g(s) ds", residual)


def _fubini_Q():
    t, s, T, th, u = sp.symbols("t s T theta u", real=True)
    G = sp.Function("G")                      # an antiderivative of g: g = G'
    inner = sp.integrate(sp.diff(G(s), s), (s, t + th, t))          # G(t) - G(t + theta)
    # change of variables u = t + theta (sympy's Integral.transform), then linearity
    lhs_u = sp.Integral(inner, (th, -T, 0)).transform(t + th, u)
    (var, lo, hi), = lhs_u.limits
    lhs = sp.integrate(lhs_u.function, (var, lo, hi))
    # right side by parts: d/ds[(s - t + T) G(s)] = G(s) + (s - t + T) G'(s), so
    # int (s-t+T) G' = [(s-t+T) G]_(t-T)^t - int G
    by_parts_rule = sp.diff((s - t + T) * G(s), s) - (G(s) + (s - t + T) * sp.diff(G(s), s))
    rhs = ((s - t + T) * G(s)).subs(s, t) - ((s - t + T) * G(s)).subs(s, t - T) - sp.Integral(G(u), (u, t - T, t))
    residual = sp.simplify(lhs - rhs) + sp.simplify(by_parts_rule)
    return _step("fubini_Q", "int_(-T)^0 int_(t+theta)^t g ds dtheta = int_(t-T)^t (s-t+T) g(s) ds "
                 "(both = T G(t) - int_(t-T)^t G, G' = g)", residual)


def _skew_frobenius():
    M = sp.Matrix(3, 3, sp.symbols("m0:9", real=True))
    sym = (M + M.T) / 2
    skw = (M - M.T) / 2
    sv = sp.Matrix([skw[2, 1], skw[0, 2], skw[1, 0]])
    fro = lambda A: sum(x ** 2 for x in A)  # noqa: E731
    return _step("skew_frobenius", "|M|_F^2 = |sym M|_F^2 + 2 |skew_vee(M)|^2", fro(M) - fro(sym) - 2 * fro(sv))


def _young():
    a, b = sp.symbols("a b", nonnegative=True)
    return _step("young", "a b - a^2/2 - b^2/2 = -(a - b)^2/2", a * b - a ** 2 / 2 - b ** 2 / 2 + (a - b) ** 2 / 2)


def _dW_edge(rule_factor=1):
    """dW/dt minus the claimed form, split into node terms and per-edge terms (see the module notes):
    zero per node for a generic (matrix-valued) ``G_i = K_D,i + P_i`` and per undirected edge."""
    T, k_v, k_P = sp.symbols("T k_v k_P", positive=True)
    w = {k: _vec(f"w{k}_") for k in "ij"}
    nsq = {k: (w[k].T * w[k])[0] for k in "ij"}
    J = {k: sp.Symbol(f"J_{k}", nonnegative=True) for k in "ij"}
    X = {p: sp.Symbol(f"X_{p}", real=True) for p in ("ij", "ji")}
    E = {p: sp.Symbol(f"E_{p}", nonnegative=True) for p in ("ij", "ji")}
    # node i: -w_i^T G_i w_i is (16)'s damping term (derived in proof.eq16.edge) and appears unchanged in the claim,
    # whose -k_P T |N_i| |w_i|^2 is distributed to the pairs leaving i (one unit each); the two node terms are the
    # same expression, so their difference is zero by construction and is NOT part of the residual (it proves
    # nothing). What is checked is the pair bookkeeping: per undirected edge, zero.
    edge = 0
    for p in ("ij", "ji"):
        a_, b_ = p[0], p[1]                                           # ordered pair (a, b in N_a)
        dV = -k_v / 2 * E[p] + k_P * X[p]                              # its share of (16)
        dW = dV + k_P / 2 * (T * nsq[b_] - J[b_])                      # plus its share of d/dt (k_P/2) sum Q_j
        a = sp.sqrt(T * nsq[a_])
        b = sp.sqrt(J[b_])
        claimed = (-k_v / 2 * E[p] + rule_factor * k_P * T * nsq[a_]   # the pair's unit of k_P T |N_a| |w_a|^2
                   - k_P * ((a - b) ** 2 / 2 + (a * b - X[p])))
        edge += dW - claimed
    return sp.expand(edge)


def _dW_assembly(mutated=False):
    rule_factor = sp.Rational(1, 2) if mutated else 1
    res = _dW_edge(rule_factor)
    T, k_v, k_P = sp.symbols("T k_v k_P", positive=True)
    for name, edges in _GRAPHS.items():                                # cross-check on named graphs
        tag = name.replace(":", "_").replace("-", "_").replace("+", "_")
        n = 1 + max(max(e) for e in edges)
        nn = sp.symbols(f"nsq_{tag}_0:{n}", nonnegative=True)       # |w_i|^2
        J = sp.symbols(f"J_{tag}_0:{n}", nonnegative=True)          # int_{t-T}^t |w_j|^2
        g = sp.symbols(f"g_{tag}_0:{n}", positive=True)             # isotropic K_D,i + P_i
        pairs = _pairs(edges)
        X = {p: sp.Symbol(f"X_{tag}_{p[0]}{p[1]}", real=True) for p in pairs}
        E = {p: sp.Symbol(f"E_{tag}_{p[0]}{p[1]}", nonnegative=True) for p in pairs}   # |e_ij|^2
        deg = [sum(1 for p in pairs if p[0] == i) for i in range(n)]
        dV = -k_v / 2 * sum(E.values()) - sum(g[i] * nn[i] for i in range(n)) + k_P * sum(X.values())
        dW = dV + k_P / 2 * sum(T * nn[j] - J[j] for i, j in pairs)
        a = {p: sp.sqrt(T * nn[p[0]]) for p in pairs}
        b = {p: sp.sqrt(J[p[1]]) for p in pairs}
        claimed = (-k_v / 2 * sum(E.values()) - sum((g[i] - rule_factor * k_P * T * deg[i]) * nn[i] for i in range(n))
                   - k_P * sum((a[p] - b[p]) ** 2 / 2 + (a[p] * b[p] - X[p]) for p in pairs))
        res += dW - claimed
    return _step("dW_assembly", "dW/dt = -(k_v/2) sum|e|^2 - sum w_i^T (G_i - k_P T |N_i| I) w_i - k_P sum_ij "
                 "[(a-b)^2/2 + (a b - X_ij)] on EVERY graph with matrix-valued G_i = K_D,i + P_i: dW/dt - claim is a "
                 "sum of per-edge terms (the two ordered pairs of an edge, zero; the node term -w_i^T G_i w_i is "
                 "(16)'s, identical on both sides, so it is not counted as a step); cross-checked on "
                 f"{', '.join(_GRAPHS)}", res)


# ----------------------------------------------------------------------------- the inequality dW/dt <= 0
def _cauchy_schwarz_vec(mutated: bool = False):
    w, v = _vec("w"), _vec("v")
    cross = w.cross(v)
    lhs = (w.T * w)[0] * (v.T * v)[0] - (w.T * v)[0] ** 2
    rhs = (cross.T * cross)[0] * (sp.Rational(1, 2) if mutated else 1)
    return _step("cauchy_schwarz_vec", "|w|^2 |v|^2 - (w^T v)^2 = |w x v|^2 >= 0 (Lagrange's identity), so "
                 "(w^T v)^2 <= |w|^2 |v|^2" + (" [MUTANT: half the square]" if mutated else ""), lhs - rhs)


def _frobenius_invariance(mutated: bool = False):
    from .ring import Ctx, is_zero, vee_skew

    c = Ctx(["R"], ["D", "Rj", "Rd"], [])
    R, D, Rj, Rd = c.rotation("R"), c.generic("D"), c.generic("Rj"), c.generic("Rd")
    N = D.T * R
    inv = (N.T * N).trace() - (D.T * D).trace() * (2 if mutated else 1)
    lin = vee_skew(Rj.T * R) - vee_skew(Rd.T * R) - vee_skew((Rj - Rd).T * R)
    ok = is_zero(inv) and is_zero(lin)
    return {"name": "frobenius_invariance",
            "statement": "|D^T R|_F^2 = |D|_F^2 for every rotation R = R(q) (free quaternion) and generic D; and "
                         "skew_vee(R_j^T R_i) - skew_vee(R_j^T(t-T) R_i) = skew_vee((R_j - R_j(t-T))^T R_i) (linear), "
                         "so X_ij = w_i^T skew_vee(N), |N|_F = |R_j - R_j(t-T)|_F" + (" [MUTANT]" if mutated else ""),
            "residual": "0" if ok else "not reduced to 0"}


def _separated(expr, s, u, lo, hi):
    """``int_lo^hi int_lo^hi expr ds du`` for a polynomial in functions of s and of u: each product term separates
    (Fubini for a product), and the u-integrals are renamed to s (a bound variable)."""
    out = 0
    for term in sp.Add.make_args(sp.expand(expr)):
        fs: list[Any] = []
        fu: list[Any] = []
        const: list[Any] = []
        for fac in sp.Mul.make_args(term):
            (fs if fac.has(s) else fu if fac.has(u) else const).append(fac)
        Is = sp.Integral(sp.Mul(*fs), (s, lo, hi)).doit()
        Iu = sp.Integral(sp.Mul(*fu), (u, lo, hi)).doit().xreplace({u: s})
        out += sp.Mul(*const) * Is * Iu
    return out


def _cauchy_schwarz_time(mutated: bool = False):
    s, u, a = sp.symbols("s u a", real=True)
    T = sp.Symbol("T", positive=True)
    f = sp.Function("f")
    lo, hi = a, a + T
    width = T / 2 if mutated else T
    lhs = width * sp.Integral(f(s) ** 2, (s, lo, hi)) - sp.Integral(f(s), (s, lo, hi)) ** 2
    rhs = _separated((f(s) - f(u)) ** 2 / 2, s, u, lo, hi)
    return _step("cauchy_schwarz_time", "T int_a^(a+T) f^2 - (int_a^(a+T) f)^2 = (1/2) int int (f(s) - f(u))^2 ds du "
                 ">= 0 for any f (entrywise for dR_j/ds: |R_j(t) - R_j(t-T)|_F^2 = |int_(t-T)^t dR_j/ds|_F^2 <= T "
                 "int_(t-T)^t |dR_j/ds|_F^2, the history consistent with (1))" + (" [MUTANT: T/2]" if mutated else ""),
                 lhs - rhs)


def _X_bound(mutated: bool = False):
    T, nw2, s2, N2, K, J = sp.symbols("T w2 s2 N2 K J", nonnegative=True)
    X = sp.Symbol("X", real=True)
    B1 = nw2 * s2 - X ** 2            # >= 0: cauchy_schwarz_vec, s = skew_vee(N)
    B2 = N2 / 2 - s2                  # >= 0: skew_frobenius, |skew_vee(N)|^2 <= |N|_F^2 / 2
    B3 = T * K - N2                   # >= 0: cauchy_schwarz_time with frobenius_invariance, K = int |dR_j/ds|_F^2
    kin = 2 * J - K                   # = 0: model.trace_kinetic, |dR/ds|_F^2 = 2 |w_j|^2, J = int |w_j|^2
    weight = nw2 if mutated else nw2 / 2
    res = (T * nw2 * J - X ** 2) - (B1 + nw2 * B2 + weight * B3 + T * nw2 / 2 * kin)
    return _step("X_bound", "T |w_i|^2 J_j - X_ij^2 = B1 + |w_i|^2 B2 + (|w_i|^2/2) B3 + (T |w_i|^2/2)(2 J_j - "
                 "K_j) with B1 = |w_i|^2 |s|^2 - X^2, B2 = |N|_F^2/2 - |s|^2, B3 = T K_j - |N|_F^2 (each >= 0 by the "
                 "steps "
                 "cauchy_schwarz_vec, skew_frobenius, cauchy_schwarz_time) and 2 J_j = K_j (model.trace_kinetic): so "
                 "X_ij <= |X_ij| <= a_ij b_j, and with young and dW_assembly every term of dW/dt is <= 0 under "
                 "K_D,i + P_i >= k_P T |N_i| I" + (" [MUTANT: weight |w_i|^2 on B3]" if mutated else ""), res)


def _eq18_rest(mutated: bool = False):
    r, t, sv = sp.symbols("r t s", real=True)
    T, c = sp.symbols("T c", positive=True)
    g, Q = sp.Function("g"), sp.Function("Q")
    # int_0^t J(r) dr with J = T g - Q' (leibniz_Q), by the fundamental theorem of calculus
    int_J = sp.integrate(T * g(r) - sp.diff(Q(r), r), (r, 0, t))
    ftc = sp.simplify(int_J - (T * sp.Integral(g(r), (r, 0, t)) + Q(0) - Q(t)))
    # Q_j(0) = int_(-T)^0 (s + T) |w_j(s)|^2 ds: the rest history has w_j = 0 there; the MUTANT a constant c
    hist = c ** 2 if mutated else sp.Integer(0)
    Q0 = sp.integrate((sv + T) * hist, (sv, -T, 0))
    return _step("eq18_rest", "int_0^t X_ij <= (1/2)(T int_0^t |w_i|^2 + int_0^t J_j) (X_bound, young) and "
                 "int_0^t J_j = T int_0^t |w_j|^2 + Q_j(0) - Q_j(t) (leibniz_Q and the fundamental theorem of "
                 "calculus); Q_j(t) >= 0 "
                 "and, for the rest history, Q_j(0) = 0, so (18): int_0^t X_ij <= (T/2) int_0^t (|w_i|^2 + |w_j|^2)"
                 + (" [MUTANT: constant-velocity history]" if mutated else ""), ftc + Q0)


def _eq20_rest(mutated: bool = False):
    k_v, k_P, T = sp.symbols("k_v k_P T", positive=True)
    E, G, Y, NI = sp.symbols("E G Y NI", real=True)
    # V(t) - V(0) = int (16) = -(k_v/2) E - G + k_P Y, E = int sum|e|^2, G = sum int w^T (K_D + P) w, Y = sum int X;
    # (18) per pair and kv_symmetry: sum_ij (T/2) int (|w_i|^2 + |w_j|^2) = T sum_i |N_i| int |w_i|^2 = T NI
    dV = -k_v / 2 * E - G + k_P * Y
    P_plus_D = G - (0 if mutated else k_P * T * NI)            # sum int w^T (P_i + D_i) w, D_i = K_D,i - k_P T |N_i| I
    lhs20 = dV + k_v / 2 * E + P_plus_D                        # V(t) + dissipation - V(0)
    return _step("eq20_rest", "V(t) + (k_v/2) sum int |e|^2 + sum int w^T (P_i + D_i) w - V(0) = k_P (sum_ij "
                 "int X_ij - T sum_i |N_i| int |w_i|^2) <= 0 by (16) integrated, (18) (eq18_rest) and kv_symmetry"
                 + (" [MUTANT: D_i = K_D,i]" if mutated else ""), lhs20 - k_P * (Y - T * NI))


#: the steps in the order of the module docstring (names as in docs/functional.md)
_STEPS: dict[str, Callable[..., dict]] = {
    "kinetic": _kinetic, "kv_square": _kv_square, "kv_symmetry": _kv_symmetry, "leibniz_Q": _leibniz_Q,
    "fubini_Q": _fubini_Q, "skew_frobenius": _skew_frobenius, "young": _young, "dW_assembly": _dW_assembly,
    "cauchy_schwarz_vec": _cauchy_schwarz_vec, "frobenius_invariance": _frobenius_invariance,
    "cauchy_schwarz_time": _cauchy_schwarz_time, "X_bound": _X_bound, "eq18_rest": _eq18_rest,
    "eq20_rest": _eq20_rest}
#: the steps that take ``mutated=True`` (a deliberately wrong statement, for the mutants) and what it alters
MUTATIONS = {"kv_symmetry": "a directed graph (A_ji = A_ij dropped)", "dW_assembly": "k_P T |N_i| / 2 in the rule",
             "cauchy_schwarz_vec": "half the square", "frobenius_invariance": "2 |D|_F^2",
             "cauchy_schwarz_time": "T/2 in place of T", "X_bound": "weight |w_i|^2 on B3",
             "eq18_rest": "a constant-velocity history", "eq20_rest": "D_i = K_D,i"}
DW_STEP_NAMES: tuple[str, ...] = tuple(_STEPS)


def dW_step(name: str, *, mutated: bool = False) -> dict:
    """One algebraic step by name (:data:`DW_STEP_NAMES`) with its sympy residual: ``{"name", "statement",
    "residual"}`` (a string; ``"0"`` means proved). ``mutated`` (a MUTANT, for the steps of :data:`MUTATIONS`)
    alters the statement so that the step fails. Computed afresh on every call (nothing is cached)."""
    if name not in _STEPS:
        raise ValueError(f"unknown dW step {name!r}; known: {', '.join(DW_STEP_NAMES)}")
    if mutated:
        if name not in MUTATIONS:
            raise ValueError(f"dW step {name!r} has no mutation; known: {', '.join(MUTATIONS)}")
        return _STEPS[name](True)
    return _STEPS[name]()


def dW_steps() -> list[dict]:
    """Every algebraic step with its sympy residual (a string; ``"0"`` means proved), in the order of
    :data:`DW_STEP_NAMES`; computed afresh on every call (the report computes each step once, as evidence)."""
    return [dW_step(name) for name in DW_STEP_NAMES]


#: how the per-link rule's c_i is split over an ordered pair (a, b), b in N_a, delay T_ab, Young weight alpha:
#: ``"young"`` is the derived split (receiver ``alpha T/2``, sender ``T/(2 alpha)``); the others are mutants
PER_LINK_SHARES = ("young", "receiver", "sender", "mean")


def _per_link_shares(share, T, al):
    if share == "young":
        return al * T / 2, T / (2 * al)
    if share == "receiver":          # the whole delay on the receiving body
        return T, 0
    if share == "sender":            # the whole delay on the sending body
        return 0, T
    if share == "mean":              # half and half, ignoring the weight
        return T / 2, T / 2
    raise ValueError(f"unknown share {share!r}; known: {', '.join(PER_LINK_SHARES)}")


def dW_per_link_step(share: str = "young", *, graphs: bool = True) -> dict:
    """Per-link delays: the assembly of dW/dt for ``W = V + sum_ij (k_P/(2 alpha_ij)) Q_ij``, with
    ``V``'s delay term ``(k_v/2) sum_ij J_ij``, ``J_ij = int_{t-T_ij}^t |w_j|^2``,
    ``Q_ij = int_{t-T_ij}^t (s - t + T_ij) |w_j|^2 ds`` (so ``dQ_ij/dt = T_ij |w_j|^2 - J_ij``, ``leibniz_Q``
    with ``T_ij``), against the claim

    ``dW/dt = -(k_v/2) sum|e|^2 - sum_i w_i^T (G_i - c_i I) w_i - k_P sum_ij [(a_ij - b_ij)^2/2 + (a_ij b_ij - X_ij)]``

    with ``a_ij = sqrt(alpha_ij T_ij |w_i|^2)``, ``b_ij = sqrt(J_ij / alpha_ij)`` and
    ``c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + T_ji / alpha_ji)``. Since
    ``|X_ij| <= |w_i| (T_ij J_ij)^(1/2) = a_ij b_ij`` (Cauchy-Schwarz, as for one delay), the identity gives
    ``dW/dt <= -(k_v/2) sum|e|^2 - sum_i w_i^T (G_i - c_i I) w_i`` for every history.

    The residual is a sum of node terms (``-w_i^T G_i w_i`` on both sides, a generic 3x3 ``G_i``) and, per
    undirected edge, the two ordered pairs with their own delays ``T_ij``, ``T_ji`` and weights: every graph
    is covered. A cross-check on named graphs assembles ``c_i`` per body from its neighbours exactly as
    :func:`attsync_verify.core.system.per_link_rule` does. ``share`` other than ``"young"`` splits ``c_i``
    otherwise (a mutant: the residual is not 0); ``graphs=False`` skips the named-graph cross-check.

    Returns
    -------
    dict ``{"name", "statement", "residual"}`` (``"0"``: proved)
    """
    k_v, k_P = sp.symbols("k_v k_P", positive=True)
    w = {k: _vec(f"w{k}_") for k in "ij"}
    nsq = {k: (w[k].T * w[k])[0] for k in "ij"}
    G = sp.Matrix(3, 3, sp.symbols("G0:9", real=True))
    wi = w["i"]
    res = -(wi.T * G * wi)[0] - (-(wi.T * G * wi)[0])
    for p in ("ij", "ji"):                                              # the two ordered pairs of one edge
        a_, b_ = p[0], p[1]
        T, al = sp.Symbol(f"T_{p}", positive=True), sp.Symbol(f"alpha_{p}", positive=True)
        J, X, E = sp.Symbol(f"J_{p}", nonnegative=True), sp.Symbol(f"X_{p}", real=True), \
            sp.Symbol(f"E_{p}", nonnegative=True)
        dW = -k_v / 2 * E + k_P * X + k_P / (2 * al) * (T * nsq[b_] - J)
        a, b = sp.sqrt(al * T * nsq[a_]), sp.sqrt(J / al)
        recv, send = _per_link_shares(share, T, al)
        claimed = -k_v / 2 * E + k_P * (recv * nsq[a_] + send * nsq[b_]) - k_P * ((a - b) ** 2 / 2 + (a * b - X))
        res += dW - claimed
    for name, edges in (_GRAPHS if graphs else {}).items():             # c_i assembled per body, on named graphs
        tag = name.replace(":", "_").replace("-", "_").replace("+", "_")
        n = 1 + max(max(e) for e in edges)
        nn = sp.symbols(f"pl_nsq_{tag}_0:{n}", nonnegative=True)
        g = sp.symbols(f"pl_g_{tag}_0:{n}", positive=True)
        pairs = _pairs(edges)
        T = {p: sp.Symbol(f"pl_T_{tag}_{p[0]}_{p[1]}", positive=True) for p in pairs}
        al = {p: sp.Symbol(f"pl_alpha_{tag}_{p[0]}_{p[1]}", positive=True) for p in pairs}
        J = {p: sp.Symbol(f"pl_J_{tag}_{p[0]}_{p[1]}", nonnegative=True) for p in pairs}
        X = {p: sp.Symbol(f"pl_X_{tag}_{p[0]}_{p[1]}", real=True) for p in pairs}
        E = {p: sp.Symbol(f"pl_E_{tag}_{p[0]}_{p[1]}", nonnegative=True) for p in pairs}
        dW = (-k_v / 2 * sum(E.values()) - sum(g[i] * nn[i] for i in range(n)) + k_P * sum(X.values())
              + sum(k_P / (2 * al[p]) * (T[p] * nn[p[1]] - J[p]) for p in pairs))
        c = [0] * n
        for (i, j) in pairs:   # body i receives with T_ij (its share) and sends with T_ji (the share of pair (j, i))
            recv, _ = _per_link_shares(share, T[(i, j)], al[(i, j)])
            _, send = _per_link_shares(share, T[(j, i)], al[(j, i)])
            c[i] += k_P * (recv + send)
        a = {p: sp.sqrt(al[p] * T[p] * nn[p[0]]) for p in pairs}
        b = {p: sp.sqrt(J[p] / al[p]) for p in pairs}
        claimed = (-k_v / 2 * sum(E.values()) - sum((g[i] - c[i]) * nn[i] for i in range(n))
                   - k_P * sum((a[p] - b[p]) ** 2 / 2 + (a[p] * b[p] - X[p]) for p in pairs))
        res += dW - claimed
    return _step("dW_assembly_per_link", "per-link delays: dW/dt = -(k_v/2) sum|e|^2 - sum w_i^T (G_i - c_i I) w_i - "
                 "k_P sum_ij [(a_ij - b_ij)^2/2 + (a_ij b_ij - X_ij)], "
                 "c_i = (k_P/2) sum_j (alpha_ij T_ij + T_ji/alpha_ji), "
                 f"on every graph (node terms and per-edge pairs with their own delays; cross-checked on "
                 f"{', '.join(_GRAPHS)}); split: {share}", res)
