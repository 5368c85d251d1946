"""Histories an a-priori bound can speak of exactly: sampled histories with a stated interpolant, and the
bounds a user declares for a callable one (docs/certificates.md, section 6).

A delay system starts from a function on ``[-T, 0]``. W(0) needs the history's delay integrals
``J_j = int_{-T}^0 |w_j|^2`` and ``Q_j = int_{-T}^0 (s + T) |w_j|^2``, and a guarantee needs them as
enclosures: a quadrature of a callable only sees the callable at its nodes (a body may make whole turns
between two nodes, and Simpson then reports J = 0). So a guarantee takes one of:

- a closed form (rest, constant velocity, the axis profiles);
- a :class:`SampledHistory`: velocity samples held constant on equal intervals (zero-order hold), the
  attitudes following (1) exactly (``R_j(s) = R_j(s_(k+1)) exp(-(s_(k+1) - s) S(w_jk))`` backwards from
  ``R0``): consistent with (1) by construction, and its integrals are exact finite sums. ``simulate``
  runs the same function, so the guarantee and the run speak of the same history;
- a callable with a :class:`HistoryBound` the user declares (``sup |w_j|``, or a Lipschitz constant of
  ``w_j``), from which J and Q get rigorous upper bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.validation import positive_number
from ..errors import ConfigError, ShapeError

__all__ = ["HistoryBound", "SampledHistory", "sampled_history"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class HistoryBound:
    """A bound the user declares for a callable history ``s -> (R(s), w(s))`` on ``[-T, 0]``.

    Parameters
    ----------
    sup : float or array_like of shape (n,), optional
        ``|w_j(s)| <= sup_j`` for every ``s`` in ``[-T, 0]`` [rad/s].
    lipschitz : float or array_like of shape (n,), optional
        ``|w_j(s) - w_j(r)| <= L_j |s - r|`` on ``[-T, 0]`` [rad/s^2].

    Either gives rigorous upper bounds on the delay integrals (the quadrature's nodes plus the bound:
    ``sup |w_j|`` on an interval of width h between nodes a, b is at most ``(|w_j(a)| + |w_j(b)| + L_j h)/2``).
    What is declared is checked wherever the toolkit evaluates the history (a node above ``sup``, or two
    nodes further apart than ``L h``, is an error); between nodes it is the user's statement, as is the
    history's consistency with (1) there.

    Examples
    --------
    >>> HistoryBound(sup=2.0).sup_of(3).tolist()
    [2.0, 2.0, 2.0]
    """

    sup: float | tuple | None = None
    lipschitz: float | tuple | None = None

    def __post_init__(self) -> None:
        if self.sup is None and self.lipschitz is None:
            raise ConfigError("a HistoryBound declares sup |w| or a Lipschitz constant of w (or both)")
        for name in ("sup", "lipschitz"):
            v = getattr(self, name)
            if v is None:
                continue
            arr = np.asarray(v, dtype=float)
            if arr.ndim > 1 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise ConfigError(f"HistoryBound {name} must be a finite non-negative number or one per body, "
                                  f"got {v!r}")

    @staticmethod
    def _per_body(v: Any, n: int, name: str) -> FloatArray:
        arr = np.asarray(v, dtype=float)
        if arr.ndim == 0:
            return np.full(n, float(arr))
        if arr.shape != (n,):
            raise ShapeError(f"HistoryBound {name} has {arr.size} values for {n} bodies")
        return arr.copy()

    def sup_of(self, n: int) -> FloatArray | None:
        """``sup |w_j|`` per body, or None when not declared."""
        return None if self.sup is None else self._per_body(self.sup, n, "sup")

    def lipschitz_of(self, n: int) -> FloatArray | None:
        """The Lipschitz constant per body, or None when not declared."""
        return None if self.lipschitz is None else self._per_body(self.lipschitz, n, "lipschitz")


class SampledHistory:
    """A history given by velocity samples, held constant on ``K`` equal intervals of ``[-T, 0]``.

    ``w_j(s) = w[k, j]`` for ``s`` in ``[s_k, s_(k+1))``, ``s_k = -T + k T / K``; the attitudes follow (1)
    exactly backwards from ``R0``. Calling it gives ``(R(s), w(s))`` (the form ``simulate(history=...)``
    takes); at a sample time the velocity of the interval that starts there is returned (right limit),
    and at ``s = 0`` the last interval's.

    Parameters
    ----------
    R0 : array_like, shape (n, 3, 3)
        the attitudes at ``s = 0``.
    w : array_like, shape (K, n, 3)
        the held velocities, oldest first [rad/s].
    delay : float
        the delay ``T``.

    Examples
    --------
    >>> h = SampledHistory(np.eye(3)[None], [[[0.0, 0.0, 1.0]], [[0.0, 0.0, 2.0]]], 1.0)
    >>> h.integrals()
    (array([2.5]), array([1.625]))
    >>> R, w = h(-1.0)
    >>> round(float(so3.angle(R[0])), 6), w[0].tolist()
    (1.5, [0.0, 0.0, 1.0])
    """

    def __init__(self, R0: ArrayLike, w: ArrayLike, delay: float) -> None:
        R0 = so3.validate_rotations(R0, "R0")
        if R0.ndim != 3:
            raise ShapeError(f"Expected `R0` to have shape (n, 3, 3), got {R0.shape}")
        w = np.asarray(w, dtype=float)
        n = R0.shape[0]
        if w.ndim != 3 or w.shape[1:] != (n, 3) or w.shape[0] < 1:
            raise ShapeError(f"Expected the history samples `w` to have shape (K, {n}, 3), got {w.shape}")
        if not np.all(np.isfinite(w)):
            raise ConfigError("the history samples `w` must be finite")
        self.delay = positive_number(delay, "delay")
        self.R0 = R0.copy()
        self.w = w.copy()
        self.w.flags.writeable = False
        self.K = w.shape[0]
        self.h = self.delay / self.K
        # R at the sample times s_k (k = 0..K), backwards from R0: R(s_k) = R(s_(k+1)) exp(-h S(w_k))
        Rk = np.empty((self.K + 1, n, 3, 3))
        Rk[-1] = R0
        steps = so3.exp(-self.h * self.w)
        for k in range(self.K - 1, -1, -1):
            Rk[k] = Rk[k + 1] @ steps[k]
        self.R_nodes = Rk

    @property
    def n(self) -> int:
        return self.R0.shape[0]

    def __call__(self, s: float) -> tuple[FloatArray, FloatArray]:
        s = float(s)
        if not (-self.delay - 1e-12 * self.delay <= s <= 1e-12 * self.delay):
            raise ConfigError(f"a history is defined on [-T, 0] = [{-self.delay:g}, 0], got s = {s:g}")
        k = min(self.K - 1, max(0, int(np.floor((s + self.delay) / self.h))))
        dt = (s + self.delay) - k * self.h
        return self.R_nodes[k] @ so3.exp(dt * self.w[k]), self.w[k].copy()

    def integrals(self) -> tuple[FloatArray, FloatArray]:
        """``(J, Q)`` per body, exactly (finite sums): ``J_j = h sum_k |w_jk|^2`` and
        ``Q_j = sum_k |w_jk|^2 int_(s_k)^(s_(k+1)) (s + T) ds = (h^2/2) sum_k (2k + 1) |w_jk|^2``."""
        g = np.sum(self.w * self.w, axis=-1)                    # (K, n)
        k = np.arange(self.K, dtype=float)[:, None]
        return self.h * g.sum(axis=0), 0.5 * self.h * self.h * np.sum((2.0 * k + 1.0) * g, axis=0)

    def description(self) -> dict:
        """The plain description (``{"type": "samples", "w": ...}``) a case saves and replays."""
        return {"type": "samples", "w": self.w.tolist()}


def sampled_history(desc: dict, R0: ArrayLike, delay: float) -> SampledHistory:
    """The :class:`SampledHistory` of a description ``{"type": "samples", "w": (K, n, 3)}``."""
    if "w" not in desc:
        raise ConfigError("a samples history needs field 'w' (K velocity samples per body, oldest first)")
    extra = set(desc) - {"type", "w"}
    if extra:
        raise ConfigError(f"unknown field(s) {sorted(extra)} in a samples history (expected 'type' and 'w')")
    return SampledHistory(R0, desc["w"], delay)
