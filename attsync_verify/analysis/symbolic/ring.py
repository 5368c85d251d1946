"""The exact reduction machinery behind the sympy proofs: a sparse polynomial ring over QQ with
quaternion-parametrised rotations, generic matrices and vectors.

A proof forms ``residual = lhs - rhs`` with symbols and reduces it: a quaternion-parametrised
residual is ``num / prod_k N_k^e_k`` with ``N_k = |q_k|^2 > 0``, so it vanishes identically iff the
expanded numerator is the zero polynomial; a plain sympy expression is reduced by ``sympy.cancel``.
:func:`prove` returns ``"proved"`` only when the residual is exactly 0, else ``"inconclusive"``.

- a *rotation* is ``R(q) = Q(q) / |q|^2`` with ``Q`` the quadratic quaternion form of a free
  non-zero quaternion ``q = (a, b, c, d)``: ``R^T R = I`` and ``det R = 1`` hold identically, and
  every rotation arises this way (half turns included: ``a = 0``);
- a *generic matrix* is nine independent symbols (no orthogonality used);
- the kinematics (1), ``dR/dt = R S(w)``, is substituted into the product rule.
"""

from __future__ import annotations

import time
from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information
from sympy.polys.domains import QQ  # type: ignore[import-untyped]  # sympy ships no type information
from sympy.polys.rings import ring  # type: ignore[import-untyped]  # sympy ships no type information

__all__ = ["ROTATION_SUBST", "GENERIC_SUBST", "KINEMATICS_SUBST", "Frac", "Ctx", "SymMatrix", "hat", "vee_skew",
           "vector", "is_zero", "prove"]

ROTATION_SUBST = "R = Q(q)/|q|^2 from a free non-zero quaternion q (so R^T R = I and det R = 1 by construction)"
GENERIC_SUBST = "generic 3x3 matrices (9 independent symbols each; orthogonality not used)"
KINEMATICS_SUBST = "dR/dt = R S(w) (eq. (1)) substituted into the product rule"


class Frac:
    """``num / prod_k N_k^den[k]`` with ``num`` in a sparse polynomial ring over QQ and
    ``N_k = |q_k|^2`` the squared norm of the k-th quaternion (always non-zero)."""

    __slots__ = ("ctx", "num", "den")

    def __init__(self, ctx: Ctx, num: Any, den: tuple[int, ...]) -> None:
        self.ctx, self.num, self.den = ctx, num, den

    def _lift(self, other: Any) -> Frac:
        if isinstance(other, Frac):
            return other
        return Frac(self.ctx, self.ctx.ring(other), (0,) * len(self.den))

    def _common(self, other: Any) -> tuple[Any, Any, tuple[int, ...]]:
        o = self._lift(other)
        den = tuple(max(a, b) for a, b in zip(self.den, o.den, strict=True))
        return self.ctx.raise_to(self, den), self.ctx.raise_to(o, den), den

    def __add__(self, other: Any) -> Frac:
        a, b, den = self._common(other)
        return Frac(self.ctx, a + b, den)

    __radd__ = __add__

    def __sub__(self, other: Any) -> Frac:
        a, b, den = self._common(other)
        return Frac(self.ctx, a - b, den)

    def __rsub__(self, other: Any) -> Frac:
        return self._lift(other) - self

    def __neg__(self) -> Frac:
        return Frac(self.ctx, -self.num, self.den)

    def __mul__(self, other: Any) -> Frac:
        o = self._lift(other)
        return Frac(self.ctx, self.num * o.num, tuple(a + b for a, b in zip(self.den, o.den, strict=True)))

    __rmul__ = __mul__

    def __truediv__(self, k: Any) -> Frac:
        return Frac(self.ctx, self.num * self.ctx.ring.domain.convert(sp.Rational(1, 1) / k), self.den)

    def is_zero(self) -> bool:
        return self.num == 0


class Ctx:
    """A polynomial ring for one proof: quaternion generators per rotation, plus free symbols
    (generic 3x3 matrices, 3-vectors and scalars such as gains)."""

    def __init__(self, rotations: list[str], generics: list[str], vectors: list[str], scalars: tuple = ()) -> None:
        names = [f"{r}_{c}" for r in rotations for c in "abcd"]
        names += [f"{g}_{k}" for g in generics for k in range(9)]
        names += [f"{v}_{k}" for v in vectors for k in range(3)]
        names += list(scalars)
        self.ring, *gens = ring(",".join(names), QQ)
        self.gens = dict(zip(names, gens, strict=True))
        self.rot_index = {r: k for k, r in enumerate(rotations)}
        self.N = [sum(self.gens[f"{r}_{c}"] ** 2 for c in "abcd") for r in rotations]
        self.zero_den = (0,) * len(rotations)

    def raise_to(self, f: Frac, den: tuple[int, ...]) -> Any:
        num = f.num
        for k, (have, want) in enumerate(zip(f.den, den, strict=True)):
            if want > have:
                num = num * self.N[k] ** (want - have)
        return num

    def scalar(self, poly: Any, den: tuple[int, ...] | None = None) -> Frac:
        return Frac(self, poly, self.zero_den if den is None else den)

    def rotation(self, name: str) -> SymMatrix:
        """``R = Q(q)/|q|^2`` (see module docstring)."""
        a, b, c, d = (self.gens[f"{name}_{x}"] for x in "abcd")
        den = tuple(1 if k == self.rot_index[name] else 0 for k in range(len(self.zero_den)))
        Q = [[a**2 + b**2 - c**2 - d**2, 2 * (b * c - a * d), 2 * (b * d + a * c)],
             [2 * (b * c + a * d), a**2 - b**2 + c**2 - d**2, 2 * (c * d - a * b)],
             [2 * (b * d - a * c), 2 * (c * d + a * b), a**2 - b**2 - c**2 + d**2]]
        return SymMatrix([[self.scalar(x, den) for x in row] for row in Q])

    def symbol(self, name: str) -> Frac:
        """A free scalar symbol (declared in ``scalars``)."""
        return self.scalar(self.gens[name])

    def generic(self, name: str) -> SymMatrix:
        return SymMatrix([[self.scalar(self.gens[f"{name}_{3 * r + c}"]) for c in range(3)] for r in range(3)])

    def vector(self, name: str) -> SymMatrix:
        return SymMatrix([[self.scalar(self.gens[f"{name}_{k}"])] for k in range(3)])

    def eye(self) -> SymMatrix:
        one, zero = self.scalar(self.ring(1)), self.scalar(self.ring(0))
        return SymMatrix([[one if r == c else zero for c in range(3)] for r in range(3)])


class SymMatrix:
    """A small matrix of :class:`Frac` (rows of lists) with ``+ - *``, ``.T``, trace."""

    def __init__(self, rows: list[list[Any]]) -> None:
        self.rows = rows

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.rows), len(self.rows[0])

    @property
    def T(self) -> SymMatrix:
        return SymMatrix([list(col) for col in zip(*self.rows, strict=True)])

    def __add__(self, o: SymMatrix) -> SymMatrix:
        return SymMatrix([[a + b for a, b in zip(r, s, strict=True)] for r, s in zip(self.rows, o.rows, strict=True)])

    def __sub__(self, o: SymMatrix) -> SymMatrix:
        return SymMatrix([[a - b for a, b in zip(r, s, strict=True)] for r, s in zip(self.rows, o.rows, strict=True)])

    def __neg__(self) -> SymMatrix:
        return SymMatrix([[-a for a in r] for r in self.rows])

    def __mul__(self, o: Any) -> SymMatrix:
        if isinstance(o, SymMatrix):
            cols = list(zip(*o.rows, strict=True))
            out = []
            for r in self.rows:
                row = []
                for c in cols:
                    acc = r[0] * c[0]
                    for x, y in zip(r[1:], c[1:], strict=True):
                        acc = acc + x * y
                    row.append(acc)
                out.append(row)
            return SymMatrix(out)
        return SymMatrix([[a * o for a in r] for r in self.rows])

    __rmul__ = __mul__

    def __truediv__(self, k: Any) -> SymMatrix:
        return SymMatrix([[a / k for a in r] for r in self.rows])

    def trace(self) -> Any:
        return self.rows[0][0] + self.rows[1][1] + self.rows[2][2]

    def dot(self, o: SymMatrix) -> Any:
        """``self^T o`` for column vectors."""
        return (self.T * o).rows[0][0]


def hat(w: Any) -> Any:
    """The hat map ``S(w)`` of a column vector (sympy Matrix or :class:`SymMatrix`)."""
    if isinstance(w, SymMatrix):
        x, y, z = (w.rows[k][0] for k in range(3))
        zero = x * 0
        return SymMatrix([[zero, -z, y], [z, zero, -x], [-y, x, zero]])
    x, y, z = w
    return sp.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def vee_skew(A: Any) -> Any:
    """``skew_vee(A) = vee((A - A^T)/2)`` (column vector)."""
    if isinstance(A, SymMatrix):
        r = A.rows
        return SymMatrix([[(r[2][1] - r[1][2]) / 2], [(r[0][2] - r[2][0]) / 2], [(r[1][0] - r[0][1]) / 2]])
    return sp.Matrix([(A[2, 1] - A[1, 2]) / 2, (A[0, 2] - A[2, 0]) / 2, (A[1, 0] - A[0, 1]) / 2])


def vector(name: str) -> Any:
    return sp.Matrix(sp.symbols(f"{name}_0:3", real=True))


def is_zero(expr: Any) -> bool:
    if isinstance(expr, SymMatrix):
        return all(x.is_zero() for r in expr.rows for x in r)
    if isinstance(expr, Frac):
        return expr.is_zero()
    if isinstance(expr, sp.MatrixBase):
        return all(is_zero(e) for e in expr)
    return sp.cancel(sp.together(sp.expand(expr))) == 0


def prove(residual: Any, *, statement: str, substitutions: list[str]) -> dict:
    """Reduce ``residual`` (scalar or matrix) and return a plain-data proof record.

    Quaternion-parametrised residuals are reduced in a sparse polynomial ring over QQ
    (``sympy.polys.rings``): the residual is ``num / prod N_k^e_k`` with ``N_k = |q_k|^2 > 0``,
    so it vanishes identically iff the expanded numerator polynomial is the zero polynomial."""
    t0 = time.perf_counter()
    ok = is_zero(residual)
    return {"verdict": "proved" if ok else "inconclusive", "statement": statement,
            "substitutions": substitutions,
            "residual": "0" if ok else "not reduced to 0 (the numerator is a non-zero polynomial)",
            "runtime_s": round(time.perf_counter() - t0, 3)}
