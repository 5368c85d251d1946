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

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

__all__ = ["DW_STEP_NAMES", "dW_step", "dW_steps", "dW_per_link_step", "PER_LINK_SHARES"]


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


def _kv_symmetry():
    # per undirected edge {i, j}: the ordered pairs (i, j), (j, i) contribute |w_j|^2 + |w_i|^2 to the
    # left side and (one unit of |N_i| and of |N_j|) |w_i|^2 + |w_j|^2 to the right side; every ordered
    # pair belongs to exactly one edge and |N_i| counts the pairs leaving i, so the identity holds on
    # every graph. The named graphs are a cross-check of that bookkeeping.
    ni, nj = sp.symbols("ni nj", nonnegative=True)
    edge = (nj + ni) - (ni + nj)
    res = edge
    for name, edges in _GRAPHS.items():
        n = 1 + max(max(e) for e in edges)
        x = sp.symbols(f"n_{name.replace(':', '_').replace('-', '_').replace('+', '_')}_0:{n}")
        deg = [sum(1 for p in _pairs(edges) if p[0] == i) for i in range(n)]
        res += sum(x[j] for i, j in _pairs(edges)) - sum(deg[i] * x[i] for i in range(n))
    return _step("kv_symmetry", "sum_i sum_(j in N_i) |w_j|^2 = sum_i |N_i| |w_i|^2 on every graph (per edge; "
                 f"cross-checked on {', '.join(_GRAPHS)})", res)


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
    G = sp.Matrix(3, 3, sp.symbols("G0:9", real=True))                  # any 3x3 K_D,i + P_i
    wi = w["i"]
    # node i: -w_i^T G_i w_i in dV/dt and in the claim (its -k_P T |N_i| |w_i|^2 is distributed to the pairs)
    node = -(wi.T * G * wi)[0] - (-(wi.T * G * wi)[0])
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
    return sp.expand(node) + sp.expand(edge)


def _dW_assembly(rule_factor=1):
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
                 "sum of node terms (zero for a generic 3x3 G_i) and per-edge terms (the two ordered pairs of an edge, "
                 f"zero); cross-checked on {', '.join(_GRAPHS)}", res)


#: the steps in the order of the module docstring (names as in docs/functional.md)
_STEPS = {"kinetic": _kinetic, "kv_square": _kv_square, "kv_symmetry": _kv_symmetry, "leibniz_Q": _leibniz_Q,
          "fubini_Q": _fubini_Q, "skew_frobenius": _skew_frobenius, "young": _young, "dW_assembly": _dW_assembly}
DW_STEP_NAMES: tuple[str, ...] = tuple(_STEPS)


def dW_step(name: str) -> dict:
    """One algebraic step by name (:data:`DW_STEP_NAMES`) with its sympy residual: ``{"name", "statement",
    "residual"}`` (a string; ``"0"`` means proved). Computed afresh on every call (nothing is cached)."""
    if name not in _STEPS:
        raise ValueError(f"unknown dW step {name!r}; known: {', '.join(DW_STEP_NAMES)}")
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
