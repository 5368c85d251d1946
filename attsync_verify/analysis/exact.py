"""Exact rational arithmetic for the ledger's exact counterexamples (certificate ``"exact"``).

Everything here is :class:`fractions.Fraction` arithmetic on small matrices (tuples of tuples),
so a value computed here carries no rounding error at all:

- a *rotation* comes from a rational quaternion ``q = (a, b, c, d)`` (any non-zero rational
  4-vector) as ``R(q) = Q(q) / |q|^2`` with ``Q`` the quadratic quaternion form: ``R^T R = I`` and
  ``det R = 1`` hold exactly (:func:`is_rotation` re-checks it). Every rotation with a rational
  quaternion direction arises this way, including half turns (``a = 0``) about rational axes,
  which a Cayley map misses;
- a turn about a rational unit axis ``n`` by an angle with rational ``(cos, sin)`` (``0``,
  ``pi/2``, ``pi``, or a Pythagorean angle such as ``atan2(4, 3)``) is rational too
  (:func:`axis_turn`, Rodrigues' formula);
- the closed loop's right-hand side (1), (2), (6), V's derivative at ``t = 0+`` from a history's
  end values, and the proof steps (18), (20), (25), (27) are evaluated with these exact matrices.

Why ``t = 0+`` suffices for an exact certificate: for a history that is continuous on
``[-T, 0]`` and consistent with ``w(0)``, the solution is C^1 on ``[0, T)`` and the quantities
below are continuous there; if ``f(0) = 0`` and the right derivative ``f'(0+) > 0`` then
``f(t) > 0`` on some interval ``(0, eps)`` (``f(t) / t -> f'(0+)``), and a quantity that is
itself ``> 0`` at ``0+`` is ``> 0`` on some ``(0, eps)`` by continuity. Every value needed is a
rational function of the state at 0 and of the history's end values ``R(-T)``, ``w(-T)``.

No sympy (the symbolic proofs live in :mod:`attsync_verify.analysis.symbolic`) and no floats:
inputs are ints, Fractions or strings such as ``"3/5"`` (a float is refused, since it would
carry a rounding error into an exact certificate).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ConfigError

__all__ = ["frac", "vector", "matrix", "det", "Mat", "Vec", "rotation_from_quaternion", "axis_turn", "half_turn",
           "is_rotation", "matmul", "transpose", "matvec", "skew_vee", "dot", "norm2", "trace", "sub", "add", "scale",
           "identity", "zero_vector", "hat", "as_float", "as_strings", "closed_loop_torques", "is_exact_equilibrium",
           "derivatives_at_0plus", "eq25_terms", "eq27_sum", "spd_by_minors"]

Mat = tuple  # tuple of 3 tuples of 3 Fractions
Vec = tuple  # tuple of 3 Fractions
#: What :func:`frac` accepts: an int, a Fraction or a string such as ``"3/5"`` (never a float).
Rational = int | Fraction | str
#: A 3x3 matrix of rationals, as rows (a :data:`Mat`, or nested lists from JSON).
MatrixLike = Sequence[Sequence[Rational]]


def frac(x: Rational) -> Fraction:
    """An exact rational from an int, a Fraction or a string (``"3/5"``, ``"0.25"``); floats are refused.

    >>> frac("3/5") + frac(2)
    Fraction(13, 5)
    """
    if isinstance(x, bool):
        raise ConfigError(f"expected a rational number, got {x!r}")
    if isinstance(x, (int, Fraction)):
        return Fraction(x)
    if isinstance(x, str):
        try:
            return Fraction(x.strip())
        except (ValueError, ZeroDivisionError):
            raise ConfigError(f"expected a rational number such as '3/5', got {x!r}") from None
    raise ConfigError(f"expected an exact rational (int, Fraction or string), got {type(x).__name__} {x!r}")


def vector(v: Iterable[Rational]) -> Vec:
    """An exact 3-vector from rational entries (see :func:`frac`)."""
    v = tuple(frac(x) for x in v)
    if len(v) != 3:
        raise ConfigError(f"expected a 3-vector, got {len(v)} entries")
    return v


def matrix(M: Iterable[Iterable[Rational]]) -> Mat:
    """An exact 3x3 matrix from rational entries (see :func:`frac`)."""
    rows = tuple(tuple(frac(x) for x in r) for r in M)
    if len(rows) != 3 or any(len(r) != 3 for r in rows):
        raise ConfigError("expected a 3x3 matrix")
    return rows


def identity() -> Mat:
    o, z = Fraction(1), Fraction(0)
    return ((o, z, z), (z, o, z), (z, z, o))


def zero_vector() -> Vec:
    return (Fraction(0),) * 3


def matmul(A: Mat, B: Mat) -> Mat:
    return tuple(tuple(sum((A[i][k] * B[k][j] for k in range(3)), Fraction(0)) for j in range(3)) for i in range(3))


def transpose(A: Mat) -> Mat:
    return tuple(tuple(A[j][i] for j in range(3)) for i in range(3))


def matvec(A: Mat, v: Vec) -> Vec:
    return tuple(sum((A[i][k] * v[k] for k in range(3)), Fraction(0)) for i in range(3))


def add(a: Mat | Vec, b: Mat | Vec) -> Mat | Vec:
    """``a + b`` entrywise, for two matrices or two vectors of the same size."""
    if isinstance(a[0], tuple):
        return tuple(tuple(x + y for x, y in zip(r, s, strict=True)) for r, s in zip(a, b, strict=True))
    return tuple(x + y for x, y in zip(a, b, strict=True))


def sub(a: Mat | Vec, b: Mat | Vec) -> Mat | Vec:
    """``a - b`` entrywise, for two matrices or two vectors of the same size."""
    if isinstance(a[0], tuple):
        return tuple(tuple(x - y for x, y in zip(r, s, strict=True)) for r, s in zip(a, b, strict=True))
    return tuple(x - y for x, y in zip(a, b, strict=True))


def scale(c: Rational, a: Mat | Vec) -> Mat | Vec:
    """``c a`` for a rational ``c`` and a matrix or vector ``a``."""
    c = frac(c)
    if isinstance(a[0], tuple):
        return tuple(tuple(c * x for x in r) for r in a)
    return tuple(c * x for x in a)


def dot(a: Vec, b: Vec) -> Fraction:
    return sum((x * y for x, y in zip(a, b, strict=True)), Fraction(0))


def norm2(a: Vec) -> Fraction:
    return dot(a, a)


def trace(A: Mat) -> Fraction:
    return A[0][0] + A[1][1] + A[2][2]


def hat(w: Vec) -> Mat:
    z = Fraction(0)
    return ((z, -w[2], w[1]), (w[2], z, -w[0]), (-w[1], w[0], z))


def skew_vee(A: Mat) -> Vec:
    """``vee((A - A^T)/2)``, exactly."""
    h = Fraction(1, 2)
    return (h * (A[2][1] - A[1][2]), h * (A[0][2] - A[2][0]), h * (A[1][0] - A[0][1]))


def det(A: Mat) -> Fraction:
    """The determinant, exactly."""
    return (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
            + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))


def is_rotation(R: Mat) -> bool:
    """``R^T R = I`` and ``det R = 1``, exactly."""
    return matmul(transpose(R), R) == identity() and det(R) == 1


def rotation_from_quaternion(q: Sequence[Rational]) -> Mat:
    """``R(q) = Q(q) / |q|^2`` for a non-zero rational quaternion ``q = (a, b, c, d)`` (scalar first).

    >>> rotation_from_quaternion([0, 1, 0, 0])      # a half turn about e_x
    ((Fraction(1, 1), Fraction(0, 1), Fraction(0, 1)), (Fraction(0, 1), Fraction(-1, 1), Fraction(0, 1)),
     (Fraction(0, 1), Fraction(0, 1), Fraction(-1, 1)))
    """
    a, b, c, d = (frac(x) for x in q)
    N = a * a + b * b + c * c + d * d
    if N == 0:
        raise ConfigError("a quaternion for a rotation must be non-zero")
    Q = ((a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)),
         (2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)),
         (2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d))
    return tuple(tuple(x / N for x in r) for r in Q)


def axis_turn(axis: Sequence[Rational], cos: Rational, sin: Rational) -> Mat:
    """``exp(theta S(n)) = I + sin(theta) S(n) + (1 - cos(theta)) S(n)^2`` for a rational UNIT axis
    ``n`` and rational ``cos(theta)``, ``sin(theta)`` with ``cos^2 + sin^2 = 1`` (both checked exactly).

    Parameters
    ----------
    axis : 3 rationals with ``|axis|^2 = 1``
    cos, sin : rationals

    Returns
    -------
    tuple of tuples of Fraction, the rotation matrix

    >>> axis_turn((0, 0, 1), 0, 1)[0]          # a quarter turn about e_z, first row
    (Fraction(0, 1), Fraction(-1, 1), Fraction(0, 1))
    """
    n = vector(axis)
    c, s = frac(cos), frac(sin)
    if norm2(n) != 1:
        raise ConfigError(f"axis {[str(x) for x in n]} is not a unit vector (|n|^2 = {norm2(n)})")
    if c * c + s * s != 1:
        raise ConfigError(f"cos = {c}, sin = {s} do not satisfy cos^2 + sin^2 = 1")
    S = hat(n)
    return add(add(identity(), scale(s, S)), scale(1 - c, matmul(S, S)))


def half_turn(axis: Sequence[Rational]) -> Mat:
    """The half turn ``2 n n^T / |n|^2 - I`` about any non-zero rational axis (exactly a rotation).

    >>> H = half_turn((1, 1, 0))
    >>> is_rotation(H), trace(H), skew_vee(H) == zero_vector()
    (True, Fraction(-1, 1), True)
    """
    n = vector(axis)
    N = norm2(n)
    if N == 0:
        raise ConfigError("a half-turn axis must be non-zero")
    return tuple(tuple(2 * n[i] * n[j] / N - (1 if i == j else 0) for j in range(3)) for i in range(3))


def as_float(x: Mat | Vec) -> NDArray[np.float64]:
    """A float array of an exact vector / matrix (for a numerical replay of the same object)."""
    return np.array([[float(v) for v in r] for r in x] if isinstance(x[0], tuple) else [float(v) for v in x])


def as_strings(x: Fraction | Sequence[Any]) -> Any:
    """The exact entries as strings (JSON), nested like ``x``."""
    if isinstance(x, Fraction):
        return str(x)
    return [as_strings(v) for v in x]


def spd_by_minors(M: MatrixLike) -> dict:
    """Sylvester's criterion, exactly: a symmetric rational 3x3 ``M`` is positive definite iff its
    leading principal minors are all > 0. Returns ``{"symmetric", "minors", "positive_definite"}``
    (minors as strings).

    >>> spd_by_minors([[0, 0, 0], [0, 0, 0], [0, 0, 0]])      # simulation 1's K_D,i = 0
    {'symmetric': True, 'minors': ['0', '0', '0'], 'positive_definite': False}
    """
    A = matrix(M)
    sym = transpose(A) == A
    m1 = A[0][0]
    m2 = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    m3 = det(A)
    return {"symmetric": sym, "minors": [str(m1), str(m2), str(m3)],
            "positive_definite": bool(sym and m1 > 0 and m2 > 0 and m3 > 0)}


# --------------------------------------------------------------------------- the closed loop, exactly
def _pairs(edges: Iterable[Sequence[int]], n: int) -> list[tuple[int, int]]:
    """Ordered pairs ``(i, j in N_i)`` of 0-based undirected ``edges`` (each edge in both directions)."""
    out = []
    for a, b in edges:
        a, b = int(a), int(b)
        if not (0 <= a < n and 0 <= b < n) or a == b:
            raise ConfigError(f"edge {(a, b)} is not an edge between two of {n} bodies")
        out += [(a, b), (b, a)]
    return out


def closed_loop_torques(edges: Sequence[Sequence[int]], R: Sequence[Mat], w: Sequence[Vec], R_delayed: Sequence[Mat],
                        w_delayed: Sequence[Vec], *, k_v: Rational, k_P: Rational, K_D: Sequence[MatrixLike],
                        P: Sequence[MatrixLike]) -> list[Vec]:
    """The torques of the law (6), exactly, per body:

    ``tau_i = -k_v sum_j (w_i - R_i^T R_j(t-T) w_j(t-T)) - k_P sum_j skew_vee(R_j^T(t-T) R_i)
    - (K_D,i + P_i) w_i``.

    ``edges``: 0-based pairs; ``R``, ``R_delayed``: exact rotations per body; ``w``, ``w_delayed``:
    exact vectors; ``K_D``, ``P``: exact 3x3 matrices per body.
    """
    n = len(R)
    kv, kp = frac(k_v), frac(k_P)
    tau = []
    for i in range(n):
        t = matvec(add(matrix(K_D[i]), matrix(P[i])), w[i])
        t = scale(-1, t)
        for a, j in _pairs(edges, n):
            if a != i:
                continue
            e = sub(w[i], matvec(matmul(transpose(R[i]), R_delayed[j]), w_delayed[j]))
            t = sub(t, scale(kv, e))
            t = sub(t, scale(kp, skew_vee(matmul(transpose(R_delayed[j]), R[i]))))
        tau.append(t)
    return tau


def is_exact_equilibrium(edges: Sequence[Sequence[int]], R: Sequence[Mat], *, k_v: Rational, k_P: Rational,
                         K_D: Sequence[MatrixLike], P: Sequence[MatrixLike]) -> dict:
    """Is the constant state ``R_i(t) = R_i``, ``w_i(t) = 0`` (with the rest history) an exact
    equilibrium of (1), (2), (6)? With ``w = 0`` the kinematics (1) give ``dR/dt = 0`` and (2) gives
    ``H dw/dt = tau`` (the gyroscopic term vanishes), so it is one iff every torque (6), evaluated
    with ``R(t - T) = R`` and ``w(t - T) = 0``, is exactly 0. Returns the torques (strings) and, per
    edge, ``skew_vee(R_j^T R_i)`` (each zero makes every term of (6) zero for ANY gains and delay).

    >>> I = identity()
    >>> R = [I, half_turn((1, 0, 0)), matmul(half_turn((1, 0, 0)), half_turn((1, 1, 0)))]
    >>> eq = is_exact_equilibrium([(0, 1), (1, 2)], R, k_v=5, k_P=20, K_D=[scale(20, I)] * 3, P=[scale(5, I)] * 3)
    >>> eq["all_torques_zero"], norm2(skew_vee(matmul(transpose(R[2]), R[0])))
    (True, Fraction(1, 1))
    """
    n = len(R)
    for k, Rk in enumerate(R):
        if not is_rotation(Rk):
            raise ConfigError(f"R[{k}] is not exactly a rotation")
    z = [zero_vector() for _ in range(n)]
    tau = closed_loop_torques(edges, R, z, R, z, k_v=k_v, k_P=k_P, K_D=K_D, P=P)
    per_edge = {f"{a + 1}-{b + 1}": as_strings(skew_vee(matmul(transpose(R[b]), R[a]))) for a, b in edges}
    return {"torques": as_strings(tau), "all_torques_zero": all(t == zero_vector() for t in tau),
            "edge_skew_vee": per_edge,
            "edge_terms_zero": all(skew_vee(matmul(transpose(R[b]), R[a])) == zero_vector() for a, b in edges)}


def derivatives_at_0plus(edges: Sequence[Sequence[int]], R0: Sequence[Mat], w0: Sequence[Vec], R_hist: Sequence[Mat],
                         w_hist: Sequence[Vec], *, H: Sequence[MatrixLike], k_v: Rational, k_P: Rational,
                         K_D: Sequence[MatrixLike], P: Sequence[MatrixLike], delay: Rational) -> dict:
    """Right derivatives at ``t = 0+`` of the functional quantities, exactly, from the state at 0
    (``R0``, ``w0``) and the history's end values ``R_hist = R(-T)``, ``w_hist = w(-T)``.

    Returns (all Fractions):

    - ``dVdt``: dV/dt of (13) from its definition: ``sum_i w_i^T tau_i`` (the gyroscopic term does
      no work) ``+ (k_P/2) sum_ij w_ij^T skew_vee(R_j^T R_i)`` (Lemma 1's integrand) ``+ (k_v/2) sum_ij
      (|w_j(0)|^2 - |w_j(-T)|^2)`` (the delay term), with tau from (6);
    - ``dVdt16``: the same from (16) (``-(k_v/2) sum|e_ij|^2 - sum w^T (K_D + P) w + k_P sum X_ij``),
      which must agree exactly;
    - ``balance20``: the right derivative of (20)'s ``V(t) + dissipation integrals - V(0)``;
    - ``eq18``: per ordered pair, that of ``int_0^t X_ij - (T/2) int_0^t (|w_i|^2 + |w_j|^2)``;
    - ``X``: ``X_ij(0+)`` per ordered pair; ``pairs``: the 1-based ordered pairs.

    Example: two bodies at the identity with the paper's gains at the rule; body 1 moves with
    ``w_1(0) = w_1(-T) = (0, 0, -1/3)``, body 2 turned by pi/2 about e_z before t = 0 and is at rest.

    >>> I, T = identity(), 1
    >>> w0 = [(0, 0, Fraction(-1, 3)), zero_vector()]
    >>> Rh = [I, axis_turn((0, 0, 1), 0, -1)]                     # R_2(-T) = R_2(0) exp(-(pi/2) S(e_z))
    >>> H = [[[30, 8, 9], [8, 21, 6], [9, 6, 25]]] * 2
    >>> d = derivatives_at_0plus([(0, 1)], [I, I], w0, Rh, w0[:1] + [zero_vector()], H=H, k_v=5, k_P=20,
    ...                          K_D=[scale(20, I)] * 2, P=[scale(5, I)] * 2, delay=T)
    >>> d["dVdt"], d["dVdt16"], d["balance20"]
    (Fraction(10, 3), Fraction(10, 3), Fraction(40, 9))
    """
    n = len(R0)
    kv, kp, T = frac(k_v), frac(k_P), frac(delay)
    pairs = _pairs(edges, n)
    deg = [sum(1 for a, _ in pairs if a == i) for i in range(n)]
    tau = closed_loop_torques(edges, R0, w0, R_hist, w_hist, k_v=k_v, k_P=k_P, K_D=K_D, P=P)
    kinetic = sum((dot(w0[i], tau[i]) for i in range(n)), Fraction(0))
    gyro = sum((dot(w0[i], _cross(matvec(matrix(H[i]), w0[i]), w0[i])) for i in range(n)), Fraction(0))
    potential = Fraction(0)
    delay_term = Fraction(0)
    e2, X = {}, {}
    for i, j in pairs:
        wij = sub(w0[i], matvec(matmul(transpose(R0[i]), R0[j]), w0[j]))
        potential += kp / 2 * dot(wij, skew_vee(matmul(transpose(R0[j]), R0[i])))
        delay_term += kv / 2 * (norm2(w0[j]) - norm2(w_hist[j]))
        e = sub(w0[i], matvec(matmul(transpose(R0[i]), R_hist[j]), w_hist[j]))
        e2[(i, j)] = norm2(e)
        X[(i, j)] = dot(w0[i], sub(skew_vee(matmul(transpose(R0[j]), R0[i])),
                                   skew_vee(matmul(transpose(R_hist[j]), R0[i]))))
    dVdt = kinetic + gyro + potential + delay_term
    G = [add(matrix(K_D[i]), matrix(P[i])) for i in range(n)]
    damping = sum((dot(w0[i], matvec(G[i], w0[i])) for i in range(n)), Fraction(0))
    dVdt16 = -kv / 2 * sum(e2.values(), Fraction(0)) - damping + kp * sum(X.values(), Fraction(0))
    D = [sub(matrix(K_D[i]), scale(kp * T * deg[i], identity())) for i in range(n)]
    diss = (kv / 2 * sum(e2.values(), Fraction(0)) + sum((dot(w0[i], matvec(matrix(P[i]), w0[i])) for i in range(n)),
                                                          Fraction(0))
            + sum((dot(w0[i], matvec(D[i], w0[i])) for i in range(n)), Fraction(0)))
    eq18 = {(i, j): X[(i, j)] - T / 2 * (norm2(w0[i]) + norm2(w0[j])) for i, j in pairs}
    return {"dVdt": dVdt, "dVdt16": dVdt16, "balance20": dVdt + diss, "eq18": eq18, "X": X,
            "pairs": [[i + 1, j + 1] for i, j in pairs], "gyroscopic_work": gyro}


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


# --------------------------------------------------------------------------- (25), (27)
def eq25_terms(R: Sequence[Mat], edges: Sequence[Sequence[int]]) -> dict:
    """(25) term by term, exactly: for every node ``l`` and ordered pair ``(i, j)``,
    ``lhs = skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i)`` and the printed last form
    ``printed = 1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i]``; keys ``(l, i, j)`` (0-based)."""
    n = len(R)
    out = {}
    for i, j in _pairs(edges, n):
        J = matmul(transpose(R[j]), R[i])
        b = skew_vee(J)
        for l in range(n):  # noqa: E741  (the paper's index l of (25))
            LtI = matmul(transpose(R[l]), R[i])
            out[(l, i, j)] = (dot(skew_vee(LtI), b), Fraction(1, 4) * (trace(LtI) - trace(matmul(LtI, J))))
    return out


def eq27_sum(R: Sequence[Mat], edges: Sequence[Sequence[int]], reading: str) -> Fraction:
    """``1/4 sum_i sum_l sum_{j in N_i}`` of the bracket of (27) under ``reading`` (``"a"``-``"d"``, as
    :data:`attsync_verify.analysis.lemmas.EQ27_READINGS`), exactly."""
    n = len(R)
    total = Fraction(0)
    for i, j in _pairs(edges, n):
        J = matmul(transpose(R[j]), R[i])
        for l in range(n):  # noqa: E741  (the paper's index l of (27))
            LtI, ItL = matmul(transpose(R[l]), R[i]), matmul(transpose(R[i]), R[l])
            S = add(LtI, ItL)
            if reading == "a":
                term = trace(S) - trace(matmul(S, J))
            elif reading == "b":
                term = trace(S) - trace(matmul(J, S))
            elif reading == "c":
                term = trace(S) - trace(LtI) + trace(matmul(ItL, J))
            elif reading == "d":
                term = trace(S) - trace(LtI) - trace(matmul(ItL, J))
            else:
                raise ConfigError(f"unknown reading {reading!r} of (27)")
            total += term
    return total / 4
