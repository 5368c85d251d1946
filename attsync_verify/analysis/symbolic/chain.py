"""sympy checks of the analytic steps of the certificate derivation (docs/certificates.md, sections 2-4), one
proof record each (``{"verdict", "statement", "substitutions", "residual"}``): ``proved`` only when every
residual reduces to exactly 0 and every sign condition checks. Each takes ``mutated=True`` (a deliberately wrong
statement, for the ledger's mutants), which fails.

- ``certificates.kP_U_le_W``: ``k_P U(R) <= W`` for every state and history: per edge
  ``(k_P/2)(phi(A) + phi(A^T)) = k_P (1 - cos theta(A))`` for a free-quaternion rotation A (each edge counted
  twice by the ordered pairs, ``phi = 1 - cos theta``), and the remaining terms of W are >= 0: the kinetic
  energy ``(1/2) w^T H w = (1/2) |L^T w|^2`` for ``H = L L^T`` (Cholesky: H SPD), the delay terms integrals of
  ``|w|^2`` with weights ``1`` and ``s - t + T`` in ``[0, T]``. ``mutated``: ``2 k_P U <= W``.
- ``certificates.jensen``: for ``x_1..x_L`` in ``[0, pi/2]`` with ``sum x_e >= pi/2``:
  ``sum (1 - cos x_e) >= h(L) = L (1 - cos(pi/(2L)))``. With ``f = 1 - cos``, the tangent inequality
  ``f(x) - f(m) - f'(m)(x - m) = int_m^x (x - s) f''(s) ds`` (sympy) is >= 0 because ``f'' = cos >= 0`` on
  ``[0, pi/2]`` (sympy's solveset finds no point where it is negative); summed over the L terms with
  ``m = mean(x)`` the linear part vanishes (a sympy Sum over symbolic L); and ``f(m) >= f(pi/(2L))`` as
  ``f(m) - f(a) = int_a^m sin >= 0`` for ``pi/(2L) <= m <= pi/2``. ``mutated``: ``f = sin`` (concave there).
- ``certificates.limit_23``: the repaired (23): ``|skew_vee(R_j^T(t-T) R_i) - skew_vee(R_j^T R_i)|^2 <= (1/2)
  |R_j(t) - R_j(t-T)|_F^2 <= (T/2) int_(t-T)^t |dR_j/ds|_F^2 = T int_(t-T)^t |w_j|^2 <= T^2 sup |w_j|^2``: the
  linearity of skew_vee and the Frobenius invariance (one residual with a free-quaternion R_i), the
  Frobenius bound of skew_vee (``|M|_F^2 = |sym M|_F^2 + 2 |skew_vee M|^2``), Cauchy-Schwarz in time
  (``T int f^2 - (int f)^2 = (1/2) int int (f(s) - f(u))^2``, entrywise), ``tr(dR^T dR) = 2 |w|^2`` and
  ``int_(t-T)^t g <= T sup g`` (``T sup g - int g = int (sup g - g) >= 0``). So ``w_j -> 0`` gives
  ``R_j^T(t-T) R_j(t) -> I`` and (22) gives (24). ``mutated``: ``T^2/4`` in place of ``T^2``.
"""

from __future__ import annotations

import time
from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

from .ring import ROTATION_SUBST, Ctx, SymMatrix, hat, is_zero, vee_skew

__all__ = ["CHAIN_PROOFS", "kP_U_le_W", "jensen", "clipping", "ball_lemma", "limit_23"]


def _record(checks: dict[str, bool], statement: str, substitutions: list[str], t0: float) -> dict:
    failed = [k for k, ok in checks.items() if not ok]
    return {"verdict": "proved" if not failed else "inconclusive", "statement": statement,
            "substitutions": substitutions + [f"{k}: {'ok' if ok else 'FAILS'}" for k, ok in checks.items()],
            "residual": "0" if not failed else f"steps that fail: {', '.join(failed)}",
            "runtime_s": round(time.perf_counter() - t0, 3)}


def kP_U_le_W(*, mutated: bool = False) -> dict:
    """``k_P U <= W`` (module docstring)."""
    t0 = time.perf_counter()
    c = Ctx(["A"], [], [], scalars=("k_P",))
    A, k_P = c.rotation("A"), c.symbol("k_P")
    a = c.gens["A_a"]
    N = sum(c.gens[f"A_{x}"] ** 2 for x in "abcd")
    cos_theta = c.scalar(2 * a ** 2 - N, (1,))                        # cos theta(R(q)) = 2 a^2/|q|^2 - 1
    phi = lambda M: (c.eye() - M).trace() / 2                         # noqa: E731
    factor = 2 if mutated else 1
    edge = (phi(A) + phi(A.T)) * k_P / 2 - (c.scalar(c.ring(1)) - cos_theta) * k_P * factor
    # kinetic energy >= 0: (1/2) w^T (L L^T) w = (1/2) |L^T w|^2 for a generic lower-triangular L (H SPD)
    w = sp.Matrix(sp.symbols("w0:3", real=True))
    Lm = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"l{i}{j}", real=True) if j <= i else 0)
    kin = sp.expand((w.T * Lm * Lm.T * w)[0] / 2 - ((Lm.T * w).T * (Lm.T * w))[0] / 2)
    s, t = sp.symbols("s t", real=True)
    T = sp.Symbol("T", positive=True)
    sigma = sp.Symbol("sigma", nonnegative=True)                       # s = t - T + sigma, sigma in [0, T]
    weight_ok = sp.simplify((s - t + T).subs(s, t - T + sigma) - sigma) == 0 and sigma.is_nonnegative
    checks = {"edge double count and phi = 1 - cos theta": bool(edge.is_zero()), "kinetic = (1/2)|L^T w|^2": kin == 0,
              "delay weight s - t + T >= 0 on [t - T, t]": bool(weight_ok)}
    return _record(checks, "k_P sum_edges (1 - cos theta_e) <= W for every state and every history: W - k_P U = "
                   "(1/2) sum w_i^T H_i w_i + (k_v/2) sum_j |N_j| int_(t-T)^t |w_j|^2 + (k_P/2) sum_j |N_j| "
                   "int_(t-T)^t (s - t + T) |w_j|^2 >= 0" + (" [MUTANT: 2 k_P U <= W]" if mutated else ""),
                   [ROTATION_SUBST + " for R_j^T R_i", "H_i = L L^T (H_i SPD: Cholesky)"], t0)


def _convex_on_quarter(f: Any, x: Any, m: Any, s: Any) -> tuple[bool, bool]:
    taylor = f(x) - f(m) - sp.diff(f(m), m) * (x - m) - sp.integrate((x - s) * sp.diff(f(s), s, 2), (s, m, x))
    identity = sp.simplify(taylor) == 0
    sign = sp.solveset(sp.diff(f(s), s, 2) < 0, s, sp.Interval(0, sp.pi / 2)) == sp.S.EmptySet
    return identity, bool(sign)


def jensen(*, mutated: bool = False) -> dict:
    """Jensen's step on ``[0, pi/2]`` (module docstring)."""
    t0 = time.perf_counter()
    x, m, s, a = sp.symbols("x m s a", real=True)
    f = (lambda y: sp.sin(y)) if mutated else (lambda y: 1 - sp.cos(y))
    identity, sign = _convex_on_quarter(f, x, m, s)
    L = sp.Symbol("L", integer=True, positive=True)
    e, k = sp.symbols("e k", integer=True)
    xs = sp.IndexedBase("x")
    mean = sp.Sum(xs[k], (k, 1, L)) / L                              # m, its own bound index
    # sum_e (x_e - m) = sum_e x_e - sum_e m (linearity), sum_(e=1)^L m = L m (m does not depend on e)
    linear = sp.simplify(sp.Sum(xs[e], (e, 1, L)).xreplace({e: k}) - sp.Sum(mean, (e, 1, L)).doit())   # rename e -> k
    mono = sp.simplify(f(m) - f(a) - sp.integrate(sp.diff(f(s), s), (s, a, m))) == 0
    increasing = sp.solveset(sp.diff(f(s), s) < 0, s, sp.Interval(0, sp.pi / 2)) == sp.S.EmptySet
    h = L * (1 - sp.cos(sp.pi / (2 * L)))
    checks = {"tangent inequality f(x) - f(m) - f'(m)(x - m) = int_m^x (x - s) f''(s) ds": identity,
              "f'' >= 0 on [0, pi/2] (convex)": sign, "sum_e (x_e - mean) = 0 (symbolic L)": linear == 0,
              "f(m) - f(a) = int_a^m f'": mono, "f' >= 0 on [0, pi/2] (increasing)": bool(increasing),
              "h(L) = L f(pi/(2L))": sp.simplify(h - L * f(sp.pi / (2 * L))) == 0}
    return _record(checks, "for x_1..x_L in [0, pi/2] with sum x_e >= pi/2: sum_e (1 - cos x_e) >= L (1 - cos(mean)) "
                   ">= L (1 - cos(pi/(2L))) = h(L) (Jensen for the convex 1 - cos on [0, pi/2], then monotonicity)"
                   + (" [MUTANT: sin in place of 1 - cos]" if mutated else ""),
                   ["x_e the clipped edge angles of an i-l path (certificates.level_set's clipping argument)"], t0)


def limit_23(*, mutated: bool = False) -> dict:
    """The repaired (23) (module docstring)."""
    t0 = time.perf_counter()
    c = Ctx(["Ri"], ["Rj", "Rd"], [])
    Ri, Rj, Rd = c.rotation("Ri"), c.generic("Rj"), c.generic("Rd")
    D = Rj - Rd
    lin = vee_skew(Rd.T * Ri) - vee_skew(Rj.T * Ri) + vee_skew(D.T * Ri)
    N = D.T * Ri
    inv = (N.T * N).trace() - (D.T * D).trace()
    M = sp.Matrix(3, 3, sp.symbols("m0:9", real=True))
    sym, sv = (M + M.T) / 2, sp.Matrix([(M[2, 1] - M[1, 2]) / 2, (M[0, 2] - M[2, 0]) / 2, (M[1, 0] - M[0, 1]) / 2])
    fro = sp.expand(sum(v ** 2 for v in M) - sum(v ** 2 for v in sym) - 2 * sum(v ** 2 for v in sv))
    # Cauchy-Schwarz in time, entrywise: T int f^2 - (int f)^2 = (1/2) int int (f(s) - f(u))^2 ds du
    s, u, lo = sp.symbols("s u lo", real=True)
    T = sp.Symbol("T", positive=True)
    f = sp.Function("f")
    hi = lo + T
    cs = T * sp.Integral(f(s) ** 2, (s, lo, hi)) - sp.Integral(f(s), (s, lo, hi)) ** 2
    double = 0
    for term in sp.Add.make_args(sp.expand((f(s) - f(u)) ** 2 / 2)):
        fs = sp.Mul(*[x for x in sp.Mul.make_args(term) if x.has(s)])
        fu = sp.Mul(*[x for x in sp.Mul.make_args(term) if x.has(u)])
        k = sp.Mul(*[x for x in sp.Mul.make_args(term) if not x.has(s) and not x.has(u)])
        double += k * sp.Integral(fs, (s, lo, hi)).doit() * sp.Integral(fu, (u, lo, hi)).doit().xreplace({u: s})
    cs_ok = sp.simplify(cs - double) == 0
    # tr(dR^T dR) = 2 |w|^2 for dR = R S(w)
    c2 = Ctx(["R"], [], ["w"])
    R, w = c2.rotation("R"), c2.vector("w")
    dR = R * hat(w)
    kin = (dR.T * dR).trace() - w.dot(w) * 2
    # int_lo^hi g <= T sup g: T sup g - int g = int (sup g - g) >= 0
    g, G = sp.Function("g"), sp.Symbol("G", nonnegative=True)
    sup_ok = sp.simplify(T * G - sp.Integral(g(s), (s, lo, hi)) - sp.Integral(G - g(s), (s, lo, hi)).doit()) == 0
    # the chain of constants: |dskew|^2 <= |D|_F^2/2 <= (T/2) int |dR|_F^2 = T int |w|^2 <= T^2 G
    constant = sp.Rational(1, 4) if mutated else 1
    J = sp.Symbol("J", nonnegative=True)
    # |D|_F^2 / 2 <= (T/2) K (Cauchy-Schwarz), K = 2 J (tr(dR^T dR) = 2|w|^2), J <= T G (sup): the product of the
    # constants is the claimed bound's
    chain = sp.expand((sp.Rational(1, 2) * T * (2 * J)).subs(J, T * G) - constant * T ** 2 * G)
    checks = {"skew_vee linear, |D^T R_i|_F = |D|_F": bool(is_zero(SymMatrix(lin.rows + [[inv]]))),
              "|M|_F^2 = |sym M|_F^2 + 2 |skew_vee M|^2": fro == 0, "Cauchy-Schwarz in time": cs_ok,
              "tr(dR^T dR) = 2 |w|^2": bool(is_zero(kin)), "int g <= T sup g": sup_ok,
              "constants of the chain": chain == 0}
    return _record(checks, "repaired (23): |skew_vee(R_j^T(t-T) R_i) - skew_vee(R_j^T R_i)| <= T sup_[t-T, t] |w_j| "
                   "(for a history consistent with (1) where t < T), so w_j -> 0 gives R_j^T(t-T) R_j -> I and (22) "
                   "gives (24)" + (" [MUTANT: T/2 in place of T]" if mutated else ""),
                   [ROTATION_SUBST + " for R_i; generic R_j, R_j(t-T)",
                    "R_j(t) - R_j(t-T) = int_(t-T)^t dR_j/ds ds (the fundamental theorem of calculus)"], t0)


def clipping(*, mutated: bool = False) -> dict:
    """The clipping argument of the exact level set (docs/certificates.md, section 3): for attitudes with
    ``theta(R_i, R_l) >= pi/2``, ``U(R) >= sum_e (1 - cos theta'_e) >= sum_e (1 - cos(p_a - p_b)) >= u(i, l)`` with
    ``theta'_e = min(theta_e, c)``, ``c = pi/2``, and ``p_v = min(dist_theta'(i, v), pi/2)``. Checked: 1 - cos is
    increasing on [0, pi] (so clipping lowers each term), even (so the sign of p_a - p_b does not matter); an
    i-l path with a clipped edge has ``sum theta' >= c >= pi/2`` and one without adds up to ``>= theta_il >=
    pi/2`` (the triangle inequality of the angle metric: standard, the great-circle metric on S^3 modulo sign,
    via ``angle_quaternion``), so ``p_l = pi/2``: p is feasible; ``min(., pi/2)`` and a shortest-path distance
    are 1-Lipschitz (elementary, not machine-checked), so ``|p_a - p_b| <= theta'_e <= pi/2``, where 1 - cos increases.
    ``mutated``: clipping at ``c = pi/4`` (a path with a clipped edge may then add up to less than pi/2)."""
    t0 = time.perf_counter()
    x = sp.Symbol("x", real=True)
    clip = sp.pi / 4 if mutated else sp.pi / 2
    increasing = sp.solveset(sp.sin(x) < 0, x, sp.Interval(0, sp.pi)) == sp.S.EmptySet
    even = sp.simplify((1 - sp.cos(-x)) - (1 - sp.cos(x))) == 0
    checks = {"1 - cos increasing on [0, pi]": bool(increasing), "1 - cos even": even,
              "a clipped edge alone reaches pi/2 (c >= pi/2)": bool(sp.simplify(clip - sp.pi / 2) >= 0),
              "clipped angles stay where 1 - cos increases (c <= pi/2)": bool(sp.simplify(sp.pi / 2 - clip) >= 0)}
    return _record(checks, "clipping: U(R) >= u(i, l) for every R with theta(R_i, R_l) >= 90 deg (clip at "
                   f"{'pi/4 [MUTANT]' if mutated else 'pi/2'}; given the triangle inequality of the angle metric)",
                   ["theta(A, B) = 2 arccos |p.q| (certificates.symbolic, angle_quaternion): the great-circle metric "
                    "on S^3 modulo sign, whose triangle inequality is standard (not machine-checked)",
                    "min(., pi/2) and shortest-path distances are 1-Lipschitz (elementary, not machine-checked)"],
                   t0)


def ball_lemma(*, mutated: bool = False) -> dict:
    """The ball lemma (docs/certificates.md, section 5): critical points of U (every node sum of (24) zero) with every
    attitude within 90 deg of one body r are synchronized. With ``c_ij = q_i . q_j`` (unit quaternions, signs
    with ``q_r . q_i > 0``), (24) says ``sum_j c_ij q_j = lambda_i q_i``, ``lambda_i = sum_j c_ij^2``
    (critical_quaternion); at the i* minimising ``m = q_r . q_i``, ``lambda m = sum_j c (q_r . q_j) >= (sum_j c) m``
    gives ``sum_j c (c - 1) >= 0``. Checked: within a ball of rotation radius rho < pi/2 every ``c_ij >= cos rho > 0``
    (the pair is within rho on S^3: the half angles add up); on (0, 1], ``c (c - 1) <= 0`` with equality only at
    ``c = 1``; so every neighbour of i* has ``q_j = q_i*`` and is a minimiser again (connectedness).
    ``mutated``: a ball of 120 deg (c_ij may be negative)."""
    t0 = time.perf_counter()
    rho, cc = sp.symbols("rho c", real=True)
    radius = 2 * sp.pi / 3 if mutated else sp.pi / 2
    positive = sp.solveset(sp.cos(rho) <= 0, rho, sp.Interval.Ropen(0, radius)) == sp.S.EmptySet
    unit = sp.Interval.Lopen(0, 1)
    nonpos = sp.solveset(cc * (cc - 1) > 0, cc, unit) == sp.S.EmptySet
    only_one = sp.solveset(cc * (cc - 1), cc, unit) == sp.FiniteSet(1)
    m = sp.Symbol("m", positive=True)
    # lambda m >= (sum c) m with lambda = sum c^2 and m > 0 is sum c (c - 1) >= 0: dividing by m > 0
    c1, c2 = sp.symbols("c1 c2", positive=True)
    divide = sp.expand(((c1 ** 2 + c2 ** 2) * m - (c1 + c2) * m) / m - (c1 * (c1 - 1) + c2 * (c2 - 1))) == 0
    checks = {"c_ij > 0 inside the ball (cos rho > 0 for rho < radius)": bool(positive),
              "c (c - 1) <= 0 on (0, 1]": bool(nonpos), "c (c - 1) = 0 on (0, 1] only at c = 1": bool(only_one),
              "lambda m - (sum c) m = m sum c (c - 1)": divide}
    subs = ["the quaternion identities relative_quaternion, skew_vee_quaternion, critical_quaternion "
            "(certificates.symbolic)", "angles on S^3 add (triangle inequality of the sphere: standard, not "
            "machine-checked)"]
    return _record(checks, "ball lemma: if sum_(j in N_i) skew_vee(R_j^T R_i) = 0 for every i on a connected graph and "
                   f"every attitude is within {'120 deg [MUTANT]' if mutated else '90 deg'} of one body's, all R_i "
                   "are equal", subs, t0)


#: name -> proof function (plain-data records), the ``certificates.*`` entries of ``PROOFS``
CHAIN_PROOFS = {"certificates.kP_U_le_W": kP_U_le_W, "certificates.jensen": jensen,
                "certificates.clipping": clipping, "certificates.ball_lemma": ball_lemma,
                "certificates.limit_23": limit_23}
