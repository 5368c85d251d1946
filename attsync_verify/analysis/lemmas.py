"""Both sides of Lemma 1, Lemma 2 and the algebraic proof steps of Wang & Xie (2011), as
plain numpy functions.

Every claim is written as a *residual* (left side minus right side, zero when an identity
holds) or a *margin* (``rhs - lhs`` of an inequality ``lhs <= rhs``, non-negative when it
holds). The same functions back the hypothesis suite in ``properties/`` and the budgeted
checks in :mod:`attsync_verify.ledger.checks.lemmas`, so a mutant fed to one is fed to the other.

Parts that a mutant may replace (the storage function, the relative velocity, the graph's
ordered pairs, the eigenvalue in (28), the factor in (8)) are keyword arguments.

No sympy here: the exact (rational / symbolic) versions live in :mod:`attsync_verify.analysis.symbolic`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.network import Network, sum_by_source
from ..errors import ShapeError
from ..sim.quadrature import simpson
from ..sim.rkmk4 import rkmk4_step

__all__ = [
    "TrigSignal",
    "relative_velocity",
    "passivity_integrand",
    "integrate_kinematics",
    "simpson",
    "lemma1_sides",
    "lemma1_levels",
    "lemma1_constant_sides",
    "gauss_legendre",
]

FloatArray = NDArray[np.float64]
#: ordered pairs ``(src, dst)`` of node indices: ``j in N_i`` for ``i = src[k]``, ``j = dst[k]``
Pairs = tuple[np.ndarray, np.ndarray]
EPS = float(np.finfo(np.float64).eps)


# ----------------------------------------------------------------------------- signals
@dataclass(frozen=True, eq=False)
class TrigSignal:
    """A vector-valued random trigonometric polynomial (a smooth angular velocity signal)

    ``w(t) = c0 + sum_{k=1}^K a_k cos(k nu t) + b_k sin(k nu t)``.

    Attributes
    ----------
    c0 : ndarray, shape (..., 3)
    a, b : ndarray, shape (..., K, 3)
    nu : float
        base angular frequency (rad/s).
    """

    c0: FloatArray
    a: FloatArray
    b: FloatArray
    nu: float = 1.0

    def __post_init__(self) -> None:
        c0 = np.asarray(self.c0, dtype=np.float64)
        a = np.asarray(self.a, dtype=np.float64)
        b = np.asarray(self.b, dtype=np.float64)
        if c0.shape[-1:] != (3,) or a.shape != b.shape or a.shape[-1:] != (3,) or a.shape[:-2] != c0.shape[:-1]:
            raise ShapeError(f"TrigSignal: c0 (..., 3) and a, b (..., K, 3) expected, got {c0.shape}, {a.shape}, "
                             f"{b.shape}")
        object.__setattr__(self, "c0", c0)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "nu", float(self.nu))

    @property
    def order(self) -> int:
        return int(self.a.shape[-2])

    @classmethod
    def constant(cls, w: ArrayLike) -> TrigSignal:
        w = np.asarray(w, dtype=np.float64)
        z = np.zeros(w.shape[:-1] + (0, 3))
        return cls(c0=w, a=z, b=z, nu=1.0)

    def __call__(self, t: float) -> FloatArray:
        """Value at the scalar time ``t``; shape ``(..., 3)``."""
        k = np.arange(1, self.order + 1, dtype=np.float64) * self.nu * float(t)
        return self.c0 + np.einsum("k,...kd->...d", np.cos(k), self.a) + np.einsum("k,...kd->...d", np.sin(k), self.b)

    def as_dict(self) -> dict[str, Any]:
        return {"c0": self.c0.tolist(), "a": self.a.tolist(), "b": self.b.tolist(), "nu": self.nu}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> TrigSignal:
        a = np.asarray(d["a"], dtype=np.float64)
        c0 = np.asarray(d["c0"], dtype=np.float64)
        if a.size == 0:
            a = np.zeros(c0.shape[:-1] + (0, 3))
        return cls(c0=c0, a=a, b=np.asarray(d["b"], dtype=np.float64).reshape(a.shape), nu=float(d["nu"]))


# ----------------------------------------------------------------------------- model pieces
def relative_velocity(R_i: ArrayLike, R_j: ArrayLike, w_i: ArrayLike, w_j: ArrayLike) -> FloatArray:
    """``w_ij = w_i - R_i^T R_j w_j`` (Lemma 1 of Wang & Xie (2011)). Shapes ``(..., 3, 3)``, ``(..., 3)``."""
    R_i = np.asarray(R_i, dtype=np.float64)
    R_j = np.asarray(R_j, dtype=np.float64)
    Q = np.swapaxes(R_i, -1, -2) @ R_j
    return np.asarray(w_i) - np.einsum("...ab,...b->...a", Q, np.asarray(w_j, dtype=np.float64))


def passivity_integrand(R_i: ArrayLike, R_j: ArrayLike, w_i: ArrayLike, w_j: ArrayLike, *,
                        w_rel: Callable = relative_velocity) -> FloatArray:
    """The integrand of (5), ``w_ij^T skew_vee(R_j^T R_i)``. Shape ``(...)``."""
    Q = np.swapaxes(np.asarray(R_j), -1, -2) @ np.asarray(R_i)
    return np.sum(w_rel(R_i, R_j, w_i, w_j) * so3.skew_vee(Q), axis=-1)


# ----------------------------------------------------------------------------- integrators
def integrate_kinematics(R0: ArrayLike, signal: Callable[[float], FloatArray], t_end: float, steps: int) -> FloatArray:
    """Integrate eq. (1), ``dR/dt = R S(w(t))`` with a prescribed body-frame ``w(t)``, by RKMK4.

    Runge-Kutta-Munthe-Kaas of order 4 on SO(3) (:func:`attsync_verify.sim.rkmk4.rkmk4_step`,
    the simulator's step): each step solves ``theta' = dexp^{-1}_{-theta}(w)`` by classical RK4
    and sets ``R <- R exp(theta)``, so the iterates stay on SO(3) up to rounding (no
    re-orthonormalisation).

    Parameters
    ----------
    R0 : array_like, shape (..., 3, 3)
    signal : callable
        ``t -> w(t)`` of shape broadcastable to ``(..., 3)``.
    t_end : float
    steps : int
        number of equal steps.

    Returns
    -------
    ndarray, shape (steps + 1, ..., 3, 3)
        ``R`` on the grid ``t_k = k t_end / steps``.
    """
    R = np.array(R0, dtype=np.float64)
    h = float(t_end) / int(steps)
    out = np.empty((int(steps) + 1,) + R.shape)
    out[0] = R
    for k in range(int(steps)):
        t = k * h
        w = [np.broadcast_to(signal(t), R.shape[:-1]), np.broadcast_to(signal(t + 0.5 * h), R.shape[:-1]),
             np.broadcast_to(signal(t + h), R.shape[:-1])]

        def stage_velocity(s: int, _u: FloatArray | None, w: list = w) -> FloatArray:
            return w[(s + 1) // 2]      # stages at t, t + h/2 (twice), t + h; a prescribed w(t) ignores u

        R = rkmk4_step(R, h, stage_velocity)
        out[k + 1] = R
    return out


def gauss_legendre(f: Callable[[FloatArray], FloatArray], a: float, b: float, n: int) -> FloatArray:
    """``int_a^b f(t) dt`` by n-point Gauss-Legendre; ``f`` maps times (m,) to (m, ...)."""
    x, wts = np.polynomial.legendre.leggauss(int(n))
    t = 0.5 * (b - a) * x + 0.5 * (b + a)
    return 0.5 * (b - a) * np.tensordot(wts, f(t), axes=(0, 0))


# ----------------------------------------------------------------------------- model identities
def eq3_residual(R_i: ArrayLike, R_j: ArrayLike, w_i: ArrayLike, w_j: ArrayLike, *,
                 w_rel: Callable = relative_velocity) -> FloatArray:
    """Eq. (3): ``d/dt (R_j^T R_i) = R_j^T R_i S(w_i - R_i^T R_j w_j)``.

    The left side is the product rule with the kinematics (1) substituted,
    ``(R_j S(w_j))^T R_i + R_j^T R_i S(w_i)``. Returns ``max |lhs - rhs|`` per case, shape ``(...)``.
    """
    R_i, R_j = np.asarray(R_i, dtype=np.float64), np.asarray(R_j, dtype=np.float64)
    RjT = np.swapaxes(R_j, -1, -2)
    Q = RjT @ R_i
    lhs = np.swapaxes(R_j @ so3.hat(w_j), -1, -2) @ R_i + Q @ so3.hat(w_i)
    rhs = Q @ so3.hat(w_rel(R_i, R_j, w_i, w_j))
    return np.max(np.abs(lhs - rhs), axis=(-2, -1))


def eq4_residual(axis: ArrayLike, theta: ArrayLike, *, sine: Callable = np.sin) -> FloatArray:
    """Eq. (4) and ``skew_vee(R) = sin(theta) n`` for ``R = exp(theta n)``, ``|n| = 1``
    (``sine`` is replaceable for mutant tests).

    Both halves compare the package's ``so3.skew`` / ``so3.skew_vee`` of the rotation built by
    ``so3.exp`` with the closed form of Rodrigues' formula, ``R - R^T = 2 sin(theta) S(n)``:
    ``r1 = |skew(R) - sin(theta) S(n)|`` and ``r2 = |skew_vee(R) - sin(theta) n|`` (neither side is the
    other's definition). Returns ``max(r1, r2)``, shape ``(...)``.
    """
    axis = np.asarray(axis, dtype=np.float64)
    theta = np.asarray(theta, dtype=np.float64)
    R = so3.exp(theta[..., None] * axis)
    s = np.asarray(sine(theta))
    r1 = np.max(np.abs(so3.skew(R) - s[..., None, None] * so3.hat(axis)), axis=(-2, -1))
    r2 = np.max(np.abs(so3.skew_vee(R) - s[..., None] * axis), axis=-1)
    return np.maximum(r1, r2)


def trace_kinetic_residual(R: ArrayLike, w: ArrayLike, *, factor: float = 2.0) -> FloatArray:
    """``tr(dR/dt^T dR/dt) - factor w^T w`` with ``dR/dt = R S(w)`` (used in (18)); ``factor=2`` is the paper's."""
    Rd = np.asarray(R) @ so3.hat(w)
    return np.einsum("...ab,...ab->...", Rd, Rd) - factor * np.sum(np.asarray(w) ** 2, axis=-1)


def trace_hat_residual(A: ArrayLike, w: ArrayLike, *, factor: float = -2.0) -> FloatArray:
    """``tr(A S(w)) - factor skew_vee(A)^T w`` for any 3x3 ``A`` (used in (17)); the paper's factor is -2."""
    lhs = np.trace(np.asarray(A) @ so3.hat(w), axis1=-2, axis2=-1)
    return lhs - factor * np.sum(so3.skew_vee(A) * np.asarray(w), axis=-1)


# ----------------------------------------------------------------------------- Lemma 1
def lemma1_sides(R_i0: ArrayLike, R_j0: ArrayLike, signal_i: Callable, signal_j: Callable, t_end: float, steps: int,
                 *, storage: Callable = so3.phi, w_rel: Callable = relative_velocity) -> dict[str, Any]:
    """Both sides of (5) along the kinematics (1) driven by prescribed signals.

    Integrates ``R_i' = R_i S(w_i(t))``, ``R_j' = R_j S(w_j(t))`` by RKMK4 with ``steps``
    (even) steps and the integral ``int_0^t w_ij^T skew_vee(R_j^T R_i) dr`` by composite
    Simpson on the same grid. Batched over leading dimensions of ``R_i0``, ``R_j0``.

    Returns
    -------
    dict with ``t`` (even grid points), ``integral`` (running integral there),
    ``storage`` (``phi(R_j^T R_i)`` there), ``residual`` (integral - [phi(t) - phi(0)]
    at ``t_end``), ``passivity_margin`` (min over t of integral + phi(0)), ``scale``.
    """
    if steps % 2:
        raise ShapeError(f"steps must be even for Simpson's rule, got {steps}")
    R_i0 = np.asarray(R_i0, dtype=np.float64)
    R_j0 = np.asarray(R_j0, dtype=np.float64)
    Ri = integrate_kinematics(R_i0, signal_i, t_end, steps)
    Rj = integrate_kinematics(R_j0, signal_j, t_end, steps)
    h = float(t_end) / steps
    tt = np.arange(steps + 1) * h
    wi = np.stack([np.broadcast_to(signal_i(t), Ri.shape[1:-1]) for t in tt])
    wj = np.stack([np.broadcast_to(signal_j(t), Rj.shape[1:-1]) for t in tt])
    f = passivity_integrand(Ri, Rj, wi, wj, w_rel=w_rel)
    integral = simpson(f, h, cumulative=True)
    Q = np.swapaxes(Rj[::2], -1, -2) @ Ri[::2]
    st = storage(Q)
    residual = integral[-1] - (st[-1] - st[0])
    margin = np.min(integral + st[0], axis=0)
    scale = 1.0 + simpson(np.abs(f), h) + np.abs(st[0]) + np.abs(st[-1])
    return {"t": tt[::2], "integral": integral, "storage": st, "residual": residual,
            "passivity_margin": margin, "scale": scale}


def lemma1_levels(R_i0: ArrayLike, R_j0: ArrayLike, signal_i: Callable, signal_j: Callable, t_end: float,
                  steps: int, *, storage: Callable = so3.phi, w_rel: Callable = relative_velocity) -> dict[str, Any]:
    """(5) and the passivity inequality at ``steps``, ``2 steps`` and ``4 steps`` (step halved twice).

    Returns ``r`` (residuals of (5) at the three levels), ``p`` (passivity margins
    ``min_t [int_0^t + phi(0)]`` on the common coarse grid), ``floor`` (rounding level
    ``64 eps * 4 steps * scale``) and the error estimates of the finest values,
    ``tol_r = |r_2N - r_4N| + floor`` and ``tol_p = |p_2N - p_4N| + floor``.
    (5) holds on a case when ``|r_4N| <= tol_r``; passivity when ``p_4N >= -tol_p``.
    """
    out = {}
    for m in (1, 2, 4):
        d = lemma1_sides(R_i0, R_j0, signal_i, signal_j, t_end, steps * m, storage=storage, w_rel=w_rel)
        out[m] = (d["residual"], np.min(d["integral"][::m] + d["storage"][0], axis=0), d["scale"])
    floor = 64.0 * EPS * 4 * steps * out[4][2]
    r = tuple(out[m][0] for m in (1, 2, 4))
    p = tuple(out[m][1] for m in (1, 2, 4))
    return {"r": r, "p": p, "floor": floor, "tol_r": np.abs(r[1] - r[2]) + floor, "tol_p": np.abs(p[1] - p[2]) + floor}


def lemma1_constant_sides(R_i0: ArrayLike, R_j0: ArrayLike, w_i: ArrayLike, w_j: ArrayLike, t_end: float, *,
                          nodes: int = 24, storage: Callable = so3.phi,
                          w_rel: Callable = relative_velocity) -> dict[str, Any]:
    """(5) for constant velocities, in closed form: ``R_i(t) = R_i(0) exp(t w_i)``.

    The integral is computed by composite Gauss-Legendre (``nodes`` per panel, one panel per
    radian of relative phase), which is exact to rounding for these trigonometric integrands.
    Returns ``residual`` (integral - [phi(t) - phi(0)]) and ``scale``; batched.
    """
    R_i0, R_j0 = np.asarray(R_i0, dtype=np.float64), np.asarray(R_j0, dtype=np.float64)
    w_i, w_j = np.asarray(w_i, dtype=np.float64), np.asarray(w_j, dtype=np.float64)
    speed = float(np.max(np.linalg.norm(w_i, axis=-1) + np.linalg.norm(w_j, axis=-1), initial=0.0))
    panels = int(np.ceil(speed * t_end)) + 1
    x, wts = np.polynomial.legendre.leggauss(nodes)
    edges = np.linspace(0.0, t_end, panels + 1)
    total = 0.0
    absint = 0.0
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        t = 0.5 * (b - a) * x + 0.5 * (b + a)
        Ri = R_i0[None] @ so3.exp(t.reshape((-1,) + (1,) * (w_i.ndim - 1) + (1,)) * w_i[None])
        Rj = R_j0[None] @ so3.exp(t.reshape((-1,) + (1,) * (w_j.ndim - 1) + (1,)) * w_j[None])
        f = passivity_integrand(Ri, Rj, np.broadcast_to(w_i, Ri.shape[:-1]), np.broadcast_to(w_j, Rj.shape[:-1]),
                                w_rel=w_rel)
        total = total + 0.5 * (b - a) * np.tensordot(wts, f, axes=(0, 0))
        absint = absint + 0.5 * (b - a) * np.tensordot(wts, np.abs(f), axes=(0, 0))
    Q0 = np.swapaxes(R_j0, -1, -2) @ R_i0
    Rit = R_i0 @ so3.exp(t_end * w_i)
    Rjt = R_j0 @ so3.exp(t_end * w_j)
    Qt = np.swapaxes(Rjt, -1, -2) @ Rit
    residual = total - (storage(Qt) - storage(Q0))
    return {"residual": residual, "integral": total, "scale": 1.0 + absint + np.abs(storage(Q0)) + np.abs(storage(Qt))}


# ----------------------------------------------------------------------------- Lemma 2
def frobenius(A: ArrayLike, B: ArrayLike) -> FloatArray:
    """``tr(A^T B)`` over the last two axes."""
    return np.einsum("...ab,...ab->...", np.asarray(A), np.asarray(B))


def lemma2_integrals(A_fn: Callable, B_fn: Callable, t_end: float, nodes: int, *, panels: int = 1) -> dict[str, Any]:
    """Quadrature (composite Gauss-Legendre) of the integrals in (7)-(8).

    ``A_fn``, ``B_fn`` map times ``(m,)`` to matrices ``(m, ..., p, q)``. Returns ``IAB``
    (``int tr(A^T B)``), ``IAA``, ``IBB`` and ``intA`` (``int A``).
    """
    x, wts = np.polynomial.legendre.leggauss(int(nodes))
    edges = np.linspace(0.0, float(t_end), int(panels) + 1)
    acc: list[FloatArray] = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        t = 0.5 * (b - a) * x + 0.5 * (b + a)
        A, B = np.asarray(A_fn(t)), np.asarray(B_fn(t))
        vals = [frobenius(A, B), frobenius(A, A), frobenius(B, B), A]
        part = [0.5 * (b - a) * np.tensordot(wts, v, axes=(0, 0)) for v in vals]
        acc = part if not acc else [p + q for p, q in zip(acc, part, strict=True)]
    return dict(zip(("IAB", "IAA", "IBB", "intA"), acc, strict=True))


def eq7_margin(IAB: ArrayLike, IAA: ArrayLike, IBB: ArrayLike) -> FloatArray:
    """(7): ``[int tr(A^T A)]^(1/2) [int tr(B^T B)]^(1/2) - int tr(A^T B)`` (>= 0 when (7) holds)."""
    return np.sqrt(np.asarray(IAA) * np.asarray(IBB)) - np.asarray(IAB)


def eq8_margin(intA: ArrayLike, IAA: ArrayLike, t_end: ArrayLike, *, factor: float = 1.0) -> FloatArray:
    """(8): ``factor * t int tr(A^T A) - tr{[int A]^T [int A]}`` (>= 0 when (8) holds; paper: factor 1)."""
    return factor * np.asarray(t_end) * np.asarray(IAA) - frobenius(intA, intA)


@dataclass(frozen=True, eq=False)
class SmoothMatrixFunction:
    """``A(t) = C0 + C1 sin(nu t + p) + C2 exp(-lam t) + C3 t cos(mu t)`` with ``C_k`` of
    shape ``(..., p, q)``: a smooth, non-polynomial matrix function for (7)-(8)."""

    C: FloatArray  # (4, ..., p, q)
    nu: float
    p: float
    lam: float
    mu: float

    def __call__(self, t: ArrayLike) -> FloatArray:
        tt = np.asarray(t, dtype=np.float64)
        basis = np.stack([np.ones_like(tt), np.sin(self.nu * tt + self.p), np.exp(-self.lam * tt),
                          tt * np.cos(self.mu * tt)])
        return np.tensordot(basis.T, np.asarray(self.C), axes=(1, 0))

    def as_dict(self) -> dict[str, Any]:
        return {"C": np.asarray(self.C).tolist(), "nu": self.nu, "p": self.p, "lam": self.lam, "mu": self.mu}


# ----------------------------------------------------------------------------- (15), (17)
def ordered_pairs(network: Network) -> Pairs:
    """The paper's ordered pairs ``(i, j in N_i)``: every edge in both directions."""
    return np.asarray(network.src), np.asarray(network.dst)


def directed_pairs(network: Network) -> Pairs:
    """One direction of each edge only (``i < j``): a MUTANT of the undirected double sum."""
    e = np.asarray(network.edges)
    return e[:, 0], e[:, 1]


def eq15_sides(R: ArrayLike, w: ArrayLike, pairs: Pairs) -> tuple[FloatArray, FloatArray]:
    """Both sides of (15) over the ordered ``pairs = (src, dst)``.

    ``lhs = 1/2 sum (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i)``,
    ``rhs = sum w_i^T skew_vee(R_j^T R_i)``. ``R (..., n, 3, 3)``, ``w (..., n, 3)``.
    """
    src, dst = pairs
    R, w = np.asarray(R, dtype=np.float64), np.asarray(w, dtype=np.float64)
    Ri, Rj, wi, wj = R[..., src, :, :], R[..., dst, :, :], w[..., src, :], w[..., dst, :]
    sv = so3.skew_vee(np.swapaxes(Rj, -1, -2) @ Ri)
    lhs = 0.5 * np.sum(np.sum(relative_velocity(Ri, Rj, wi, wj) * sv, axis=-1), axis=-1)
    rhs = np.sum(np.sum(wi * sv, axis=-1), axis=-1)
    return lhs, rhs


def eq17_sides(R_i: ArrayLike, R_j: ArrayLike, R_j_delayed: ArrayLike, w_i: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Both sides of (17): ``X_ij = w_i^T [skew_vee(R_j^T R_i) - skew_vee(R_j^T(t-T) R_i)]`` and
    ``-(1/2) tr{(R_j - R_j(t-T))^T R_i S(w_i)}``."""
    R_i, R_j, R_d = (np.asarray(x, dtype=np.float64) for x in (R_i, R_j, R_j_delayed))
    lhs = np.sum(np.asarray(w_i) * (so3.skew_vee(np.swapaxes(R_j, -1, -2) @ R_i)
                                    - so3.skew_vee(np.swapaxes(R_d, -1, -2) @ R_i)), axis=-1)
    rhs = -0.5 * np.trace(np.swapaxes(R_j - R_d, -1, -2) @ R_i @ so3.hat(w_i), axis1=-2, axis2=-1)
    return lhs, rhs


# ----------------------------------------------------------------------------- (24)-(28)
def _T(A: FloatArray) -> FloatArray:
    return np.swapaxes(A, -1, -2)


def _tr(A: FloatArray) -> FloatArray:
    return np.trace(A, axis1=-2, axis2=-1)


def node_sums(R: ArrayLike, pairs: Pairs, n: int) -> FloatArray:
    """``sum_{j in N_i} skew_vee(R_j^T R_i)`` per node (the left side of (24)); ``(..., n, 3)``."""
    src, dst = pairs
    R = np.asarray(R, dtype=np.float64)
    sv = so3.skew_vee(_T(R[..., dst, :, :]) @ R[..., src, :, :])
    return sum_by_source(sv, src, n, axis=-2)


def eq24_residual(R: ArrayLike, pairs: Pairs, n: int) -> FloatArray:
    """``max_i |sum_{j in N_i} skew_vee(R_j^T R_i)|``: zero exactly on the equilibria of (24)."""
    return np.max(np.linalg.norm(node_sums(R, pairs, n), axis=-1), axis=-1)


def incidence(network: Network) -> FloatArray:
    """Signed incidence matrix ``B (n, E)``; the node sums of antisymmetric edge vectors
    ``y_ji = -y_ij`` (as ``skew_vee(R_i^T R_j) = -skew_vee(R_j^T R_i)``) are ``(B kron I3) x``."""
    e = np.asarray(network.edges)
    B = np.zeros((network.n, e.shape[0]))
    B[e[:, 0], np.arange(e.shape[0])] = 1.0
    B[e[:, 1], np.arange(e.shape[0])] = -1.0
    return B


def _pair_arrays(R: ArrayLike, pairs: Pairs) -> tuple[FloatArray, FloatArray, FloatArray]:
    src, dst = pairs
    R = np.asarray(R, dtype=np.float64)
    return R, R[..., src, :, :], R[..., dst, :, :]


def eq25_parts(R: ArrayLike, pairs: Pairs) -> dict[str, Any]:
    """The expressions of (25) over all nodes ``l`` and ordered pairs ``(i, j)``.

    Returns ``lhs`` = ``sum_i sum_l skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i)``,
    ``middle`` = ``1/2 sum tr[((R_i^T R_l - R_l^T R_i)/2)((R_j^T R_i - R_i^T R_j)/2)]``,
    ``final`` = ``1/4 sum tr[R_l^T R_i - R_l^T R_i R_j^T R_i]`` (as printed),
    ``term_lhs`` / ``term_final`` / ``term_final_corrected`` (shape ``(..., n, P)``; the last
    one with ``R_l^T R_j`` in place of ``R_l^T R_i``), and ``scale`` (sum of |terms|).
    """
    R, Ri, Rj = _pair_arrays(R, pairs)
    Rl = R[..., :, None, :, :]          # (..., n, 1, 3, 3)
    Ri_, Rj_ = Ri[..., None, :, :, :], Rj[..., None, :, :, :]  # (..., 1, P, 3, 3)
    LtI = _T(Rl) @ Ri_                  # R_l^T R_i   (..., n, P, 3, 3)
    a = so3.skew_vee(LtI)
    b = so3.skew_vee(_T(Rj) @ Ri)[..., None, :, :]
    term_lhs = np.sum(a * b, axis=-1)
    A = 0.5 * (_T(Ri_) @ Rl - LtI)
    Bm = 0.5 * (_T(Rj_) @ Ri_ - _T(Ri_) @ Rj_)
    term_mid = 0.5 * _tr(A @ Bm)
    JtI = _T(Rj_) @ Ri_
    term_final = 0.25 * (_tr(LtI) - _tr(LtI @ JtI))
    term_corr = 0.25 * (_tr(_T(Rl) @ Rj_) - _tr(LtI @ JtI))

    def s(x: FloatArray) -> FloatArray:
        return np.sum(x, axis=(-2, -1))

    scale = 1.0 + s(np.abs(term_lhs)) + s(np.abs(0.25 * _tr(LtI))) + s(np.abs(0.25 * _tr(LtI @ JtI)))
    return {"lhs": s(term_lhs), "middle": s(term_mid), "final": s(term_final), "term_lhs": term_lhs,
            "term_middle": term_mid, "term_final": term_final, "term_final_corrected": term_corr, "scale": scale}


def eq26_sides(R: ArrayLike, pairs: Pairs) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(26): ``sum_i sum_l sum_j tr(R_l^T R_j)`` and ``sum_i sum_l sum_j tr(R_l^T R_i)`` and a scale."""
    R, Ri, Rj = _pair_arrays(R, pairs)
    M = np.sum(R, axis=-3)[..., None, :, :]
    lhs = np.sum(_tr(_T(M) @ Rj), axis=-1)
    rhs = np.sum(_tr(_T(M) @ Ri), axis=-1)
    return lhs, rhs, 1.0 + 3.0 * R.shape[-3] * len(pairs[0])


#: Readings of the garbled (27). S = R_l^T R_i + R_i^T R_l, J = R_j^T R_i.
EQ27_READINGS = {
    "a": "tr[S - S J]  (PAPER.md: (R_l^T R_i + R_i^T R_l) - (R_l^T R_i + R_i^T R_l) R_j^T R_i)",
    "b": "tr[S - J S]  (the product taken in the other order)",
    "c": "tr[S - R_l^T R_i + R_i^T R_l J]  (no parentheses: the print read literally)",
    "d": "tr[S - (R_l^T R_i + R_i^T R_l J)]  (only the second group parenthesised)",
}


def eq27_value(R: ArrayLike, pairs: Pairs, reading: str = "a") -> tuple[FloatArray, FloatArray]:
    """``1/4 sum_i sum_l sum_{j in N_i}`` of the bracket of (27) under ``reading`` (see
    :data:`EQ27_READINGS`). Returns ``(value, scale)``."""
    R, Ri, Rj = _pair_arrays(R, pairs)
    Rl = R[..., :, None, :, :]
    Ri_, Rj_ = Ri[..., None, :, :, :], Rj[..., None, :, :, :]
    LtI, ItL = _T(Rl) @ Ri_, _T(Ri_) @ Rl
    S = LtI + ItL
    J = _T(Rj_) @ Ri_
    if reading == "a":
        terms = _tr(S) - _tr(S @ J)
    elif reading == "b":
        terms = _tr(S) - _tr(J @ S)
    elif reading == "c":
        terms = _tr(S) - _tr(LtI) + _tr(ItL @ J)
    elif reading == "d":
        terms = _tr(S) - _tr(LtI) - _tr(ItL @ J)
    else:
        raise ValueError(f"unknown reading {reading!r} of (27); known: {sorted(EQ27_READINGS)}")
    return 0.25 * np.sum(terms, axis=(-2, -1)), 1.0 + 0.25 * np.sum(np.abs(_tr(S)) + np.abs(_tr(S @ J)), axis=(-2, -1))


def pair_eigenvalues(R: ArrayLike) -> FloatArray:
    """Eigenvalues (ascending) of ``R_l^T R_i + R_i^T R_l`` for all ``(i, l)``; shape ``(..., n, n, 3)``."""
    R = np.asarray(R, dtype=np.float64)
    X = _T(R[..., None, :, :, :]) @ R[..., :, None, :, :]   # [i, l] -> R_l^T R_i
    return np.linalg.eigvalsh(X + _T(X))


def theorem2_margin(R: ArrayLike) -> FloatArray:
    """``min_{i,l} lambda_min(R_l^T R_i + R_i^T R_l)``: positive iff Theorem 2's assumption holds."""
    return np.min(pair_eigenvalues(R)[..., 0], axis=(-2, -1))


def eq28_sides(R: ArrayLike, pairs: Pairs, *, eigenvalue: str = "min",
               coefficient: float = 0.25) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(28): ``lhs = sum_i sum_l skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i)`` and
    ``rhs = coefficient * sum_i sum_l sum_j lambda(R_l^T R_i + R_i^T R_l) tr(I - R_j^T R_i)``
    with ``lambda`` the smallest (paper) or largest (``eigenvalue="max"``, a MUTANT) eigenvalue.
    Returns ``(lhs, rhs, scale)``; (28) holds when ``lhs - rhs >= 0``."""
    src, dst = pairs
    R = np.asarray(R, dtype=np.float64)
    lam = pair_eigenvalues(R)[..., 0 if eigenvalue == "min" else -1]   # (..., n_i, n_l)
    lam_sum = np.sum(lam, axis=-1)                                       # sum over l, per i
    Ri, Rj = R[..., src, :, :], R[..., dst, :, :]
    c = 3.0 - _tr(_T(Rj) @ Ri)                                          # tr(I - R_j^T R_i) per pair
    rhs = coefficient * np.sum(lam_sum[..., src] * c, axis=-1)
    lhs = eq25_parts(R, pairs)["lhs"]
    scale = 1.0 + np.sum(np.abs(lam_sum[..., src] * c), axis=-1)
    return lhs, rhs, scale


def eq28_conclusion_bounds(R: ArrayLike, pairs: Pairs, n: int, *,
                           coefficient: float = 0.25) -> tuple[float, float, float, float]:
    """The quantitative conclusion of (25) and (28) under Theorem 2's assumption: (28) gives
    ``lhs(25) >= coefficient sum_i lambda_i sum_{j in N_i} tr(I - R_j^T R_i)`` with ``lambda_i = sum_l
    lambda_min(R_l^T R_i + R_i^T R_l)`` (> 0 under the assumption) and every term >= 0, so every edge gap
    ``tr(I - R_j^T R_i) <= lhs(25) / (coefficient min_i lambda_i)``, and ``lhs(25) <= n sum_i |node sum of
    (24) at i|`` as ``|skew_vee| <= 1``. Returns ``(gap, bound_from_lhs25, bound_from_node_sums,
    min_i lambda_i)`` for one configuration ``R (n, 3, 3)`` (``coefficient=1`` is a MUTANT)."""
    R = np.asarray(R, dtype=np.float64)
    src, dst = pairs
    lam = float(pair_eigenvalues(R)[..., 0].sum(-1).min())
    gap = float(np.max(3.0 - _tr(_T(R[dst]) @ R[src])))
    lhs = float(eq25_parts(R, pairs)["lhs"])
    sums = float(np.sum(np.linalg.norm(node_sums(R, pairs, n), axis=-1)))
    return gap, lhs / (coefficient * lam), n * sums / (coefficient * lam), lam


# ----------------------------------------------------------------------------- equilibria of (24)
def antipodal_tree_equilibrium(network: Network, R_root: ArrayLike, flips: Sequence[bool] | NDArray[np.bool_],
                               axes: Sequence[ArrayLike] | FloatArray) -> FloatArray:
    """An equilibrium of (24) on a tree: along each tree edge the relative rotation is the
    identity (``flips[e] = False``) or a half turn about ``axes[e]``, so every
    ``skew_vee(R_j^T R_i) = 0``. Built breadth-first from node 0; shape ``(n, 3, 3)``."""
    if not network.is_tree:
        raise ValueError("antipodal_tree_equilibrium needs a tree")
    R = np.zeros((network.n, 3, 3))
    R[0] = R_root
    done = {0}
    frontier = [0]
    index = {(int(a), int(b)): k for k, (a, b) in enumerate(network.edges)}
    while frontier:
        p = frontier.pop(0)
        for c in network.neighbours(p):
            c = int(c)
            if c in done:
                continue
            k = index[(min(p, c), max(p, c))]
            half = so3.exp(np.pi * np.asarray(axes[k], dtype=np.float64) / np.linalg.norm(axes[k]))
            R[c] = R[p] @ half if flips[k] else R[p]
            done.add(c)
            frontier.append(c)
    return R


def twisted_ring(n: int, q: int, R0: ArrayLike | None = None) -> FloatArray:
    """``R_k = R0 exp(2 pi q k / n e_z)`` on ``ring:n``: an equilibrium of (24) (each node's two
    neighbour terms cancel) that is not synchronized for ``q != 0 mod n``."""
    k = np.arange(n)
    v = np.zeros((n, 3))
    v[:, 2] = 2.0 * np.pi * q * k / n
    E = so3.exp(v)
    return E if R0 is None else np.asarray(R0) @ E
