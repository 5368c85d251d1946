"""sympy checks of the algebraic steps of dV/dt (16) and of the corrected functional W.

Each step returns a residual that sympy must reduce to exactly 0 (then it is *proved*, for
the stated assumptions); the analytic steps (Cauchy-Schwarz in time, Lemma 1) are named in
docs/functional.md and are not claimed here.

Steps (names as in docs/functional.md):

1. ``kinetic``: ``w^T S(H w) w = 0`` for every w and symmetric H (the gyroscopic term does no work).
2. ``kv_square``: per ordered pair, with ``u = Q w_jd`` and Q orthogonal (Cayley-parametrised,
   so orthogonality is substituted exactly): ``-k_v w_i^T (w_i - u) + (k_v/2)(|w_i|^2 - |w_jd|^2)
   = -(k_v/2) |w_i - u|^2``; together with ``kv_symmetry`` this is the k_v part of (16).
3. ``kv_symmetry``: ``sum_i sum_{j in N_i} |w_j|^2 = sum_i |N_i| |w_i|^2`` on test graphs.
4. ``leibniz_Q``: ``d/dt int_{t-T}^t (s - t + T) g(s) ds = T g(t) - int_{t-T}^t g`` for an
   undefined g (Leibniz rule).
5. ``fubini_Q``: ``int_{-T}^0 int_{t+theta}^t g ds dtheta = int_{t-T}^t (s - t + T) g(s) ds``,
   via an antiderivative G of g: both sides equal ``T G(t) - int_{t-T}^t G``.
6. ``skew_frobenius``: ``|M|_F^2 = |sym M|_F^2 + 2 |skew_vee(M)|^2`` for a generic 3x3 M, so
   ``|skew_vee(M)| <= |M|_F / sqrt(2)`` (used in ``|X_ij| <= |w_i| (T int_{t-T}^t |w_j|^2)^(1/2)``).
7. ``young``: ``a b - a^2/2 - b^2/2 = -(a - b)^2/2``.
8. ``dW_assembly``: on test graphs, with scalars ``n_i = |w_i|^2``, ``J_j``, ``X_ij``,
   ``a_ij = sqrt(T n_i)``, ``b_j = sqrt(J_j)``: dW/dt as defined equals
   ``-(k_v/2) sum|e|^2 - sum (g_i - k_P T |N_i|) n_i - k_P sum_ij [(a_ij - b_j)^2/2 + (a_ij b_j - X_ij)]``
   (isotropic damping ``w^T G_i w = g_i n_i`` for the bookkeeping; the matrix case is the same
   identity with ``w_i^T (G_i - k_P T |N_i| I) w_i``).
"""

from __future__ import annotations

import functools

import sympy as sp

__all__ = ["dW_steps"]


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
    wi, wjd, c = _vec("wi"), _vec("wjd"), _vec("c")
    k_v = sp.Symbol("k_v", positive=True)
    I3 = sp.eye(3)
    Q = (I3 - _hat(c)).inv() * (I3 + _hat(c))      # Cayley: exactly orthogonal for every c
    u = Q * wjd
    lhs = -k_v * (wi.T * (wi - u))[0] + k_v / 2 * ((wi.T * wi)[0] - (wjd.T * wjd)[0])
    rhs = -k_v / 2 * ((wi - u).T * (wi - u))[0]
    return _step("kv_square", "-k_v w_i^T(w_i - Q w_jd) + (k_v/2)(|w_i|^2 - |w_jd|^2) = -(k_v/2)|w_i - Q w_jd|^2, "
                 "Q = Cayley(c) orthogonal", lhs - rhs)


_GRAPHS = {"path:2": [(0, 1)], "ring:3": [(0, 1), (1, 2), (0, 2)],
           "paper-tree": [(0, 1), (0, 4), (4, 5), (1, 2), (1, 3)], "triangle+pendant": [(0, 1), (1, 2), (0, 2), (2, 3)]}


def _pairs(edges):
    return [(i, j) for i, j in edges] + [(j, i) for i, j in edges]


def _kv_symmetry():
    res = 0
    for name, edges in _GRAPHS.items():
        n = 1 + max(max(e) for e in edges)
        x = sp.symbols(f"n_{name.replace(':', '_').replace('-', '_').replace('+', '_')}_0:{n}")
        deg = [sum(1 for p in _pairs(edges) if p[0] == i) for i in range(n)]
        res += sum(x[j] for i, j in _pairs(edges)) - sum(deg[i] * x[i] for i in range(n))
    return _step("kv_symmetry", f"sum_i sum_(j in N_i) |w_j|^2 = sum_i |N_i| |w_i|^2 on {', '.join(_GRAPHS)}", res)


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


def _dW_assembly(rule_factor=1):
    T, k_v, k_P = sp.symbols("T k_v k_P", positive=True)
    res = 0
    for name, edges in _GRAPHS.items():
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
    return _step("dW_assembly", "dW/dt = -(k_v/2) sum|e|^2 - sum (g_i - k_P T |N_i|)|w_i|^2 - k_P sum_ij [(a-b)^2/2 + "
                 f"(a b - X_ij)] on {', '.join(_GRAPHS)}", res)


@functools.lru_cache(maxsize=1)
def _cached() -> tuple:
    return tuple(f() for f in (_kinetic, _kv_square, _kv_symmetry, _leibniz_Q, _fubini_Q, _skew_frobenius, _young,
                               _dW_assembly))


def dW_steps() -> list[dict]:
    """Every algebraic step with its sympy residual (a string; ``"0"`` means proved)."""
    return [dict(s) for s in _cached()]
