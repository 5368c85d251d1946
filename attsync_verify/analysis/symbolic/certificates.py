"""sympy checks of the algebraic steps behind the a-priori certificates (docs/certificates.md).

Each step returns a residual that sympy must reduce to exactly 0; the analytic steps (the metric
property of the angle, Jensen's inequality on the range where the integrand is convex, the
convergence chain, the limit argument) are named in docs/certificates.md and not claimed here.

Quaternions are free symbols ``q = (q0, q1, q2, q3)`` (not normalised); a rotation is
``R(q) = Q(q) / |q|^2`` with ``Q`` the quadratic form (so ``R^T R = I`` and ``det R = 1`` identically,
and every rotation arises, 180 deg included).

Steps:

1. ``double_count``: ``phi(A) + phi(A^T) = 2 phi(A)`` for a generic 3x3 A, so
   ``(k_P/2) sum_i sum_{j in N_i} phi(R_j^T R_i) = k_P sum_edges phi(R_j^T R_i)`` (each edge twice).
2. ``angle_quaternion``: ``tr(R(p)^T R(q)) = 4 (p.q)^2 / (|p|^2 |q|^2) - 1``: the relative angle is
   ``theta = 2 arccos(|p.q| / (|p| |q|))``, twice the great-circle distance on S^3 modulo the sign.
3. ``relative_quaternion``: ``R(p)^T R(q) = R(p^* q)`` (so skew_vee(R_j^T R_i) is read from ``p^* q``).
4. ``skew_vee_quaternion``: ``skew_vee(R(x)) = 2 x0 vec(x) / |x|^2``.
5. ``critical_quaternion``: for quaternions a (body i), b (body j):
   ``a^* [(a.b) b - ((a.b)^2/|a|^2) a] = (0, -(a.b) vec(b^* a))``, and with step 4 and 3 this is
   ``(0, -(|a|^2 |b|^2 / 2) skew_vee(R(b)^T R(a)))``: the node sum ``sum_j skew_vee(R_j^T R_i)`` vanishes iff
   the tangential part of ``sum_j (q_i.q_j) q_j`` at ``q_i`` does (unit quaternions).
6. ``convexity``: ``d^2/dx^2 (1 - cos x) = cos x`` (>= 0 on [-pi/2, pi/2], where Jensen is used) and
   the Hessian of one edge term ``1 - cos(p_u - p_v)`` is ``cos(p_u - p_v) [[1, -1], [-1, 1]]`` (PSD there):
   the level-set program is convex.
7. ``h_forms``: ``L (1 - cos(pi/(2L))) = 2 L sin^2(pi/(4L))``, and with ``u = pi/(4L)``,
   ``h = (pi/2) sin^2(u)/u`` with ``d/du (sin^2 u / u) = sin(u) cos(u) (2u - tan u) / u^2``; ``tan'' =
   2 tan (1 + tan^2) >= 0`` on [0, pi/2) (so tan u <= (4/pi) u < 2u on [0, pi/4]: h decreases in L).
8. ``cone_edge``: ``phi(exp(-alpha S(a))^T exp(alpha S(a))) = 1 - cos(2 alpha)`` for a unit axis a (the
   bipartite configuration attaining the cone's bound).
9. ``history_constant``: ``int_{-T}^0 c^2 ds = T c^2``, ``int_{-T}^0 (s + T) c^2 ds = T^2 c^2 / 2``.
10. ``history_sin2``: ``int_{-T}^0 (alpha + beta sin^2(k pi s/T))^2 ds = T m`` and
    ``int_{-T}^0 (s + T)(...)^2 ds = T^2 m / 2`` with ``m = alpha^2 + alpha beta + 3 beta^2/8``, integer k >= 1.
11. ``history_exp``: the same integrals for ``alpha + beta exp(-(s + T)/tau)`` (closed forms of
    :func:`attsync_verify.analysis.history_integrals.history_integrals`).
"""

from __future__ import annotations

from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

__all__ = ["STEP_NAMES", "certificate_steps", "certificate_step"]


def _step(name, statement, residual):
    r = sp.expand(residual)
    if r != 0:
        r = sp.cancel(sp.together(r))
    if r != 0:
        r = sp.simplify(r)
    return {"name": name, "statement": statement, "residual": str(r)}


def _residual_matrix(M):
    return sum(sp.cancel(sp.together(sp.expand(x))) ** 2 for x in M)


def _quat(name):
    return sp.Matrix(sp.symbols(f"{name}0:4", real=True))


def _qmul(p, q):
    """The quaternion product ``p q`` (scalar first)."""
    p0, pv = p[0], sp.Matrix(p[1:])
    q0, qv = q[0], sp.Matrix(q[1:])
    s = p0 * q0 - (pv.T * qv)[0]
    v = p0 * qv + q0 * pv + pv.cross(qv)
    return sp.Matrix([s, v[0], v[1], v[2]])


def _conj(q):
    return sp.Matrix([q[0], -q[1], -q[2], -q[3]])


def _rot(q):
    """``R(q) = Q(q)/|q|^2``: the rotation of a free non-zero quaternion."""
    w, x, y, z = q
    Q = sp.Matrix([[w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
                   [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
                   [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z]])
    return Q / (q.T * q)[0]


def _skew_vee(A):
    return sp.Matrix([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]]) / 2


def _hat(v):
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _double_count(factor=2):
    A = sp.Matrix(3, 3, sp.symbols("a0:9", real=True))
    phi = lambda M: (3 - M.trace()) / 2  # noqa: E731
    return _step("double_count", "phi(A) + phi(A^T) = 2 phi(A) (generic 3x3 A): each edge counts twice in the "
                 "ordered-pair sum", phi(A) + phi(A.T) - factor * phi(A))


def _angle_quaternion():
    p, q = _quat("p"), _quat("q")
    lhs = (_rot(p).T * _rot(q)).trace()
    rhs = 4 * (p.T * q)[0] ** 2 / ((p.T * p)[0] * (q.T * q)[0]) - 1
    return _step("angle_quaternion", "tr(R(p)^T R(q)) = 4 (p.q)^2/(|p|^2 |q|^2) - 1, so theta = 2 arccos(|p.q|) "
                 "for unit quaternions", lhs - rhs)


def _relative_quaternion():
    p, q = _quat("p"), _quat("q")
    res = _residual_matrix(_rot(p).T * _rot(q) - _rot(_qmul(_conj(p), q)))
    return _step("relative_quaternion", "R(p)^T R(q) = R(p^* q)", res)


def _skew_vee_quaternion():
    x = _quat("x")
    res = _residual_matrix(_skew_vee(_rot(x)) - 2 * x[0] * sp.Matrix(x[1:]) / (x.T * x)[0])
    return _step("skew_vee_quaternion", "skew_vee(R(x)) = 2 x0 vec(x)/|x|^2", res)


def _critical_quaternion():
    a, b = _quat("a"), _quat("b")
    c = (a.T * b)[0]
    na, nb = (a.T * a)[0], (b.T * b)[0]
    # times |a|^2, so that every entry is a polynomial: a^* [(a.b) |a|^2 b - (a.b)^2 a]
    lhs = _qmul(_conj(a), c * na * b - c ** 2 * a)
    rel = _qmul(_conj(b), a)
    rhs_vec = -c * na * sp.Matrix(rel[1:])
    res = sp.expand(lhs[0]) ** 2 + sum(sp.expand(x) ** 2 for x in sp.Matrix(lhs[1:]) - rhs_vec)
    # and -(a.b) vec(b^* a) = -(|a|^2 |b|^2 / 2) skew_vee(R(b)^T R(a)), with R(q) = Q(q)/|q|^2:
    # |a|^2 |b|^2 R(b)^T R(a) = Q(b)^T Q(a) (polynomial)
    sv = _skew_vee((_rot(b) * nb).applyfunc(sp.cancel).T * (_rot(a) * na).applyfunc(sp.cancel))
    res += sum(sp.expand(x) ** 2 for x in (-c * sp.Matrix(rel[1:]) + sv / 2))
    return _step("critical_quaternion",
                 "a^* [(a.b) b - ((a.b)^2/|a|^2) a] = (0, -(|a|^2 |b|^2/2) skew_vee(R(b)^T R(a)))", res)


def _convexity():
    x, u, v = sp.symbols("x u v", real=True)
    f = 1 - sp.cos(x)
    r1 = sp.diff(f, x, 2) - sp.cos(x)
    g = 1 - sp.cos(u - v)
    Hs = sp.hessian(g, (u, v))
    r2 = _residual_matrix(Hs - sp.cos(u - v) * sp.Matrix([[1, -1], [-1, 1]]))
    return _step("convexity",
                 "(1 - cos x)'' = cos x; Hessian of 1 - cos(p_u - p_v) = cos(p_u - p_v) [[1, -1], [-1, 1]]",
                 sp.simplify(r1) ** 2 + sp.simplify(r2))


def _h_forms():
    L, u = sp.symbols("L u", positive=True)
    r1 = sp.simplify(L * (1 - sp.cos(sp.pi / (2 * L))) - 2 * L * sp.sin(sp.pi / (4 * L)) ** 2)
    r2 = sp.simplify(2 * L * sp.sin(sp.pi / (4 * L)) ** 2 - (sp.pi / 2) * (sp.sin(u) ** 2 / u).subs(u, sp.pi / (4 * L)))
    r3 = sp.simplify(sp.diff(sp.sin(u) ** 2 / u, u) - sp.sin(u) * sp.cos(u) * (2 * u - sp.tan(u)) / u ** 2)
    r4 = sp.simplify(sp.diff(sp.tan(u), u, 2) - 2 * sp.tan(u) * (1 + sp.tan(u) ** 2))
    return _step("h_forms", "h(L) = L(1 - cos(pi/(2L))) = 2L sin^2(pi/(4L)) = (pi/2) sin^2(u)/u, u = pi/(4L); "
                 "(sin^2 u/u)' = sin u cos u (2u - tan u)/u^2; tan'' = 2 tan (1 + tan^2)",
                 r1 ** 2 + r2 ** 2 + r3 ** 2 + r4 ** 2)


def _cone_edge(angle_factor=2):
    al = sp.Symbol("alpha", real=True)
    a = sp.Matrix(sp.symbols("n0:3", real=True))
    K = _hat(a)
    # Rodrigues for a unit axis: exp(t S(a)) = I + sin t K + (1 - cos t) K^2, with a.a = 1 substituted
    E = lambda t: sp.eye(3) + sp.sin(t) * K + (1 - sp.cos(t)) * K * K  # noqa: E731
    M = E(-al).T * E(al)
    phi = (3 - M.trace()) / 2
    unit = {a[2] ** 2: 1 - a[0] ** 2 - a[1] ** 2}
    r = sp.expand(sp.expand(phi - (1 - sp.cos(angle_factor * al))).subs(unit))
    return _step("cone_edge", "phi(exp(-alpha S(a))^T exp(alpha S(a))) = 1 - cos(2 alpha), |a| = 1",
                 sp.simplify(sp.expand_trig(r)))


def _history_constant():
    s, T, c = sp.symbols("s T c", real=True)
    r1 = sp.integrate(c ** 2, (s, -T, 0)) - T * c ** 2
    r2 = sp.integrate((s + T) * c ** 2, (s, -T, 0)) - T ** 2 * c ** 2 / 2
    return _step("history_constant", "constant speed c: J = T c^2, Q = T^2 c^2/2", r1 ** 2 + r2 ** 2)


_BETA2 = sp.Rational(3, 8)


def _history_sin2(beta2=_BETA2):
    s = sp.Symbol("s", real=True)
    T = sp.Symbol("T", positive=True)
    al, be = sp.symbols("alpha beta", real=True)
    k = sp.Symbol("k", integer=True, positive=True)
    c = al + be * sp.sin(k * sp.pi * s / T) ** 2
    m = al ** 2 + al * be + beta2 * be ** 2
    J = sp.integrate(sp.expand(c ** 2), (s, -T, 0))
    Q = sp.integrate(sp.expand((s + T) * c ** 2), (s, -T, 0))
    r1 = sp.simplify(J - T * m)
    r2 = sp.simplify(Q - T ** 2 * m / 2)
    return _step("history_sin2", "c = alpha + beta sin^2(k pi s/T), k >= 1 integer: J = T m, Q = T^2 m/2, "
                 "m = alpha^2 + alpha beta + 3 beta^2/8", r1 ** 2 + r2 ** 2)


def _history_exp():
    s = sp.Symbol("s", real=True)
    T, tau = sp.symbols("T tau", positive=True)
    al, be = sp.symbols("alpha beta", real=True)
    c = al + be * sp.exp(-(s + T) / tau)
    x = T / tau
    J = al ** 2 * T + 2 * al * be * tau * (1 - sp.exp(-x)) + be ** 2 * tau / 2 * (1 - sp.exp(-2 * x))
    Q = (al ** 2 * T ** 2 / 2 + 2 * al * be * tau ** 2 * (1 - sp.exp(-x) * (1 + x))
         + be ** 2 * tau ** 2 / 4 * (1 - sp.exp(-2 * x) * (1 + 2 * x)))
    r1 = sp.simplify(sp.integrate(sp.expand(c ** 2), (s, -T, 0)) - J)
    r2 = sp.simplify(sp.integrate(sp.expand((s + T) * c ** 2), (s, -T, 0)) - Q)
    return _step("history_exp", "c = alpha + beta exp(-(s+T)/tau): the closed forms of J and Q in "
                 "history_integrals.history_integrals", r1 ** 2 + r2 ** 2)


STEPS = (_double_count, _angle_quaternion, _relative_quaternion, _skew_vee_quaternion, _critical_quaternion,
         _convexity, _h_forms, _cone_edge, _history_constant, _history_sin2, _history_exp)


#: the names of :data:`STEPS`, in order (``_double_count`` is ``double_count``)
STEP_NAMES: tuple[str, ...] = tuple(f.__name__.removeprefix("_") for f in STEPS)


def certificate_steps() -> list[dict]:
    """Every algebraic step of the certificates with its sympy residual (``"0"`` means proved), computed afresh on
    every call (the report computes each step once, as evidence: :mod:`attsync_verify.ledger.evidence.symbolic`).

    Returns
    -------
    list of dict
        ``{"name", "statement", "residual"}`` per step, in the order of :data:`STEP_NAMES` (the module
        docstring's).

    Examples
    --------
    The steps take seconds (tests/test_certificates.py runs them); their names:

    >>> len(STEP_NAMES), STEP_NAMES[0], STEP_NAMES[-1]
    (11, 'double_count', 'history_exp')
    """
    return [f() for f in STEPS]


def certificate_step(name: str, **mutation: Any) -> dict:
    """One step by name, optionally with a deliberately wrong constant (the mutant tests): ``double_count``
    takes ``factor`` (2), ``cone_edge`` ``angle_factor`` (2), ``history_sin2`` ``beta2`` (3/8).

    Parameters
    ----------
    name : str
    **mutation
        the constant to replace.

    Returns
    -------
    dict
        ``{"name", "statement", "residual"}``.

    Examples
    --------
    >>> certificate_step("double_count")["residual"], certificate_step("double_count", factor=1)["residual"] != "0"
    ('0', True)
    """
    for f in STEPS:
        if f.__name__ == f"_{name}":
            return f(**mutation)
    raise ValueError(f"unknown certificate step {name!r}")
