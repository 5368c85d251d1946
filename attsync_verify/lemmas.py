"""Both sides of Lemma 1, Lemma 2 and the algebraic proof steps of Wang & Xie (2011), as
plain numpy functions.

Every claim is written as a *residual* (left side minus right side, zero when an identity
holds) or a *margin* (``rhs - lhs`` of an inequality ``lhs <= rhs``, non-negative when it
holds). The same functions back the hypothesis suite in ``properties/`` and the budgeted
checks in :mod:`attsync_verify.checks.lemmas`, so a mutant fed to one is fed to the other.

Parts that a mutant may replace (the storage function, the relative velocity, the graph's
ordered pairs, the eigenvalue in (28), the factor in (8)) are keyword arguments.

No sympy here: the exact (rational / symbolic) versions live in :mod:`attsync_verify.symbolic`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import so3
from .errors import ShapeError

__all__ = [
    "TrigSignal",
    "relative_velocity",
    "passivity_integrand",
    "integrate_kinematics",
    "simpson",
    "lemma1_sides",
    "lemma1_constant_sides",
    "gauss_legendre",
]

FloatArray = NDArray[np.float64]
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
            raise ShapeError(f"TrigSignal: c0 (..., 3) and a, b (..., K, 3) expected, got {c0.shape}, {a.shape}, {b.shape}")
        object.__setattr__(self, "c0", c0)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "nu", float(self.nu))

    @property
    def order(self) -> int:
        return int(self.a.shape[-2])

    @classmethod
    def constant(cls, w: ArrayLike) -> "TrigSignal":
        w = np.asarray(w, dtype=np.float64)
        z = np.zeros(w.shape[:-1] + (0, 3))
        return cls(c0=w, a=z, b=z, nu=1.0)

    def __call__(self, t: float) -> FloatArray:
        """Value at the scalar time ``t``; shape ``(..., 3)``."""
        k = np.arange(1, self.order + 1, dtype=np.float64) * self.nu * float(t)
        return self.c0 + np.einsum("k,...kd->...d", np.cos(k), self.a) + np.einsum("k,...kd->...d", np.sin(k), self.b)

    def as_dict(self) -> dict:
        return {"c0": self.c0.tolist(), "a": self.a.tolist(), "b": self.b.tolist(), "nu": self.nu}

    @classmethod
    def from_dict(cls, d: dict) -> "TrigSignal":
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


def passivity_integrand(R_i, R_j, w_i, w_j, *, w_rel: Callable = relative_velocity) -> FloatArray:
    """The integrand of (5), ``w_ij^T skew_vee(R_j^T R_i)``. Shape ``(...)``."""
    Q = np.swapaxes(np.asarray(R_j), -1, -2) @ np.asarray(R_i)
    return np.sum(w_rel(R_i, R_j, w_i, w_j) * so3.skew_vee(Q), axis=-1)


# ----------------------------------------------------------------------------- integrators
def _dexpinv(theta: FloatArray, w: FloatArray) -> FloatArray:
    """``dexp^{-1}_{-theta}(w)`` truncated after the second commutator (enough for order 4)."""
    c = np.cross(theta, w)
    return w + 0.5 * c + np.cross(theta, c) / 12.0


def integrate_kinematics(R0: ArrayLike, signal: Callable[[float], FloatArray], t_end: float, steps: int) -> FloatArray:
    """Integrate eq. (1), ``dR/dt = R S(w(t))`` with a prescribed body-frame ``w(t)``, by RKMK4.

    Runge-Kutta-Munthe-Kaas of order 4 on SO(3): each step solves
    ``theta' = dexp^{-1}_{-theta}(w)`` by classical RK4 and sets ``R <- R exp(theta)``, so
    the iterates stay on SO(3) up to rounding (no re-orthonormalisation).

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
        w0 = np.broadcast_to(signal(t), R.shape[:-1])
        wm = np.broadcast_to(signal(t + 0.5 * h), R.shape[:-1])
        w1 = np.broadcast_to(signal(t + h), R.shape[:-1])
        k1 = w0
        k2 = _dexpinv(0.5 * h * k1, wm)
        k3 = _dexpinv(0.5 * h * k2, wm)
        k4 = _dexpinv(h * k3, w1)
        theta = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        R = R @ so3.exp(theta)
        out[k + 1] = R
    return out


def simpson(y: ArrayLike, h: float, *, cumulative: bool = False) -> FloatArray:
    """Composite Simpson rule over axis 0 of ``y`` sampled with spacing ``h`` (odd length).

    With ``cumulative=True`` returns the running integral at the even grid points,
    shape ``((len - 1)/2 + 1, ...)``.
    """
    y = np.asarray(y, dtype=np.float64)
    if y.shape[0] < 3 or y.shape[0] % 2 == 0:
        raise ShapeError(f"simpson needs an odd number >= 3 of samples, got {y.shape[0]}")
    pieces = (h / 3.0) * (y[0:-2:2] + 4.0 * y[1:-1:2] + y[2::2])
    if cumulative:
        return np.concatenate([np.zeros((1,) + y.shape[1:]), np.cumsum(pieces, axis=0)])
    return np.sum(pieces, axis=0)


def gauss_legendre(f: Callable[[FloatArray], FloatArray], a: float, b: float, n: int) -> FloatArray:
    """``int_a^b f(t) dt`` by n-point Gauss-Legendre; ``f`` maps times (m,) to (m, ...)."""
    x, wts = np.polynomial.legendre.leggauss(int(n))
    t = 0.5 * (b - a) * x + 0.5 * (b + a)
    return 0.5 * (b - a) * np.tensordot(wts, f(t), axes=(0, 0))
