"""The history's delay integrals at t = 0, for W(0) (docs/certificates.md, section 6).

``J_j(0) = int_{-T}^0 |w_j|^2`` (the delay term of V (13) at t = 0) and ``Q_j(0) = int_{-T}^0 (s + T)
|w_j(s)|^2 ds`` (W's extra term at t = 0). Enclosures, which a guarantee may rest on: closed forms for
the histories of :mod:`attsync_verify.analysis.functional` (rest, constant velocity, the axis profiles),
exact finite sums for a :class:`~attsync_verify.analysis.histories.SampledHistory`, and rigorous upper
bounds for a callable with a declared :class:`~attsync_verify.analysis.histories.HistoryBound`. A callable
without a declaration gets composite Simpson with an a-posteriori estimate: an ESTIMATE (the callable is
seen only at the nodes), which never certifies a start.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..errors import ConfigError, ShapeError
from ..sim.quadrature import simpson, simpson_panel
from .functional import history_from_description
from .histories import HistoryBound, SampledHistory, sampled_history

__all__ = ["HistoryIntegrals", "history_integrals", "ESTIMATE_ONLY", "HistoryBound", "SampledHistory"]

FloatArray = NDArray[np.float64]

@dataclass(frozen=True, eq=False)
class HistoryIntegrals:
    """The history's delay integrals at ``t = 0``, per body.

    ``J[j] = int_{-T}^0 |w_j(s)|^2 ds`` (the delay term of V (13) at t = 0) and
    ``Q[j] = int_{-T}^0 (s + T) |w_j(s)|^2 ds = int_{-T}^0 int_theta^0 |w_j|^2 ds dtheta`` (W's extra
    term at t = 0): the values (exact for a closed form or samples; a quadrature's value otherwise).

    ``J_upper``/``Q_upper`` are rigorous upper bounds when ``enclosure`` is True (the value plus its
    rounding for a closed form or samples; the bound from a declared :class:`HistoryBound`), else
    ``inf``: a quadrature of an undeclared callable is an estimate, and ``missing`` says so.
    ``J_error``/``Q_error`` are 0 for a closed form or samples; for a quadrature they are the a-posteriori
    estimate ``|S_2N - S_N|`` (the change from N to 2N Simpson intervals), which is not an enclosure.
    ``kinematic_defect`` [rad] is ``sum_k |log(R_k^T R_(k+2)) - Omega_k|`` over pairs of intervals of the
    finest grid, with ``Omega_k`` the 4th-order Magnus step ``(h/3)(w_k + 4 w_(k+1) + w_(k+2)) + (2h)^2/12
    w_k x w_(k+2)`` of (1): about 0 (O(h^4)) for a history that satisfies the kinematics (1) at the nodes,
    O(1) for one that does not; ``start_mismatch`` [rad] is the largest angle between the history's
    ``R_j(0)`` and ``R0_j``.
    """

    J: FloatArray
    Q: FloatArray
    J_error: FloatArray
    Q_error: FloatArray
    method: str
    kinematic_defect: float = 0.0
    start_mismatch: float = 0.0
    intervals: int | None = None
    J_upper: FloatArray | None = None
    Q_upper: FloatArray | None = None
    enclosure: bool = True
    missing: str = ""

    @property
    def upper(self) -> tuple[FloatArray, FloatArray]:
        """``(J_upper, Q_upper)``: rigorous upper bounds (``inf`` for an estimate)."""
        inf = np.full_like(self.J, np.inf)
        return (self.J_upper if self.J_upper is not None else (self.J if self.enclosure else inf),
                self.Q_upper if self.Q_upper is not None else (self.Q if self.enclosure else inf))


#: what a quadrature of an undeclared callable lacks, and the remedy (``certify`` prints it)
ESTIMATE_ONLY = ("the history's delay integrals are a quadrature estimate of a callable, not an enclosure (the "
                 "callable is seen only at the quadrature's nodes; a body can turn between them unseen); to "
                 "certify, declare a bound (history_bound=HistoryBound(sup=...) or HistoryBound(lipschitz=...)) "
                 "or give the history as samples ({'type': 'samples', 'w': ...}, held between samples)")


def _closed_form(kind: str, desc: dict | None, w0: FloatArray, delay: float) -> tuple[FloatArray, FloatArray]:
    T = delay
    n = w0.shape[0]
    if kind == "rest":
        return np.zeros(n), np.zeros(n)
    if kind == "constant-velocity":
        g = np.sum(w0 * w0, axis=-1)
        return T * g, 0.5 * T * T * g
    if desc is None:
        raise ConfigError(f"the {kind!r} history needs its description (axes, alpha, beta)")
    alpha: FloatArray = np.broadcast_to(np.asarray(desc["alpha"], dtype=np.float64), (n,))
    beta: FloatArray = np.broadcast_to(np.asarray(desc["beta"], dtype=np.float64), (n,))
    if desc.get("shape", "sin2") == "sin2":
        # |w_j|^2 = (alpha + beta sin^2(k pi s/T))^2; the cosines of 2 k pi s/T and 4 k pi s/T integrate to 0
        # over a whole number of periods, also against (s + T) (symbolic/certificates.py, axis_profile_sin2)
        mean = alpha ** 2 + alpha * beta + 0.375 * beta ** 2
        return T * mean, 0.5 * T * T * mean
    tau = float(desc.get("tau", 0.05))
    x = T / tau
    e1, e2 = -np.expm1(-x), -np.expm1(-2.0 * x)           # 1 - exp(-T/tau), 1 - exp(-2T/tau)
    m1 = 1.0 - np.exp(-x) * (1.0 + x)                      # int_0^T u exp(-u/tau) du / tau^2
    m2 = 1.0 - np.exp(-2.0 * x) * (1.0 + 2.0 * x)
    J = alpha ** 2 * T + 2.0 * alpha * beta * tau * e1 + beta ** 2 * 0.5 * tau * e2
    Q = alpha ** 2 * 0.5 * T * T + 2.0 * alpha * beta * tau * tau * m1 + beta ** 2 * 0.25 * tau * tau * m2
    return J, Q


def _eval_history(history: Callable[[float], Any], s: FloatArray, n: int) -> tuple[FloatArray, FloatArray]:
    Rs, ws = np.empty((s.size, n, 3, 3)), np.empty((s.size, n, 3))
    for k, x in enumerate(s):
        out = history(float(x))
        if not (isinstance(out, tuple) and len(out) == 2):
            raise ConfigError("a history function must return a tuple (R, w)")
        Rs[k] = so3.validate_rotations(np.broadcast_to(np.asarray(out[0], dtype=float), (n, 3, 3)),
                                       f"history R({x:g})", atol=1e-9)
        ws[k] = so3.validate_vectors(np.broadcast_to(np.asarray(out[1], dtype=float), (n, 3)), f"history w({x:g})")
    return Rs, ws


def _declared_nodes(bound: HistoryBound, s: FloatArray, ws: FloatArray) -> None:
    """A declared bound must hold wherever the history was evaluated (one-line error naming the node)."""
    n = ws.shape[1]
    sup, lip = bound.sup_of(n), bound.lipschitz_of(n)
    speed = np.linalg.norm(ws, axis=-1)                                   # (K, n)
    if sup is not None:
        k, j = np.unravel_index(int(np.argmax(speed - sup)), speed.shape)
        if speed[k, j] > sup[j] * (1.0 + 1e-12):
            raise ConfigError(f"the declared bound sup |w_{j + 1}| <= {sup[j]:g} is violated by the history at "
                              f"s = {s[k]:g} (|w| = {speed[k, j]:.6g})")
    if lip is not None and s.size > 1:
        jump = np.linalg.norm(np.diff(ws, axis=0), axis=-1) / np.diff(s)[:, None]
        k, j = np.unravel_index(int(np.argmax(jump - lip)), jump.shape)
        if jump[k, j] > lip[j] * (1.0 + 1e-12) + 1e-300:
            raise ConfigError(f"the declared Lipschitz constant {lip[j]:g} of w_{j + 1} is violated by the history "
                              f"between s = {s[k]:g} and s = {s[k + 1]:g} ({jump[k, j]:.6g} rad/s^2)")


def _declared_upper(bound: HistoryBound, s: FloatArray, ws: FloatArray, delay: float
                    ) -> tuple[FloatArray, FloatArray]:
    """Rigorous upper bounds on J and Q from the nodes ``s`` (uniform) and the declared bound.

    On an interval ``[a, b]`` of width h, ``|w_j| <= m_j`` with ``m_j = (|w_j(a)| + |w_j(b)| + L_j h)/2``
    (Lipschitz: the two cones from the ends meet there), and ``m_j <= sup_j``; then
    ``J_j <= sum h m_j^2`` and ``Q_j <= sum m_j^2 int_a^b (s + T) ds``. Rounding is covered by a relative
    1e-12 on top."""
    n = ws.shape[1]
    sup, lip = bound.sup_of(n), bound.lipschitz_of(n)
    h = np.diff(s)[:, None]                                                # (K-1, 1)
    m = np.full((s.size - 1, n), np.inf)
    if lip is not None:
        speed = np.linalg.norm(ws, axis=-1)
        m = 0.5 * (speed[:-1] + speed[1:] + lip[None, :] * h)
    if sup is not None:
        m = np.minimum(m, sup[None, :])
    g = m * m
    weight = 0.5 * ((s[1:] + delay) ** 2 - (s[:-1] + delay) ** 2)[:, None]   # int_a^b (s + T) ds
    pad = 1.0 + 1e-12
    return pad * np.sum(h * g, axis=0), pad * np.sum(weight * g, axis=0)


def history_integrals(history: Any, R0: ArrayLike, w0: ArrayLike, delay: float, *, rtol: float = 1e-10,
                      min_intervals: int = 64, max_intervals: int = 4096,
                      defect_tol: float = 1e-7, assume_valid: bool = False,
                      bound: HistoryBound | None = None) -> HistoryIntegrals:
    """``J_j(0) = int_{-T}^0 |w_j|^2`` and ``Q_j(0) = int_{-T}^0 (s + T)|w_j|^2`` of a history.

    Closed forms (exact up to rounding) for ``"rest"`` (both 0), ``"constant-velocity"``
    (``T |w0_j|^2`` and ``T^2 |w0_j|^2 / 2``) and the axis-profile descriptions of
    :func:`history_from_description` (``sin2``: ``T m_j`` and ``T^2 m_j / 2`` with
    ``m_j = alpha_j^2 + alpha_j beta_j + 3 beta_j^2 / 8``; ``exp``: see the code; both proved by sympy in
    :mod:`attsync_verify.analysis.symbolic.certificates`). A samples history (a
    :class:`~attsync_verify.analysis.histories.SampledHistory`, or its description ``{"type": "samples",
    "w": ...}``) has exact finite sums. These are enclosures.

    A callable ``s -> (R, w)`` is integrated by composite Simpson on ``N = min_intervals, 2 N, ...``
    intervals of ``[-T, 0]`` until the change is below ``rtol`` (relative) and the kinematic defect below
    ``defect_tol``, or ``N = max_intervals``. Without ``bound`` that is an estimate (``enclosure`` False:
    Simpson cannot see between its nodes); with a declared :class:`HistoryBound` the result carries
    rigorous upper bounds ``J_upper``, ``Q_upper`` (and the declaration is checked at every node).

    Parameters
    ----------
    history : str, dict or callable
        ``"rest"``, ``"constant-velocity"``, a description (``{"type": ...}``), a ``SampledHistory`` or
        ``s -> (R, w)``.
    R0 : array_like, shape (n, 3, 3)
        the initial attitudes.
    w0 : array_like, shape (n, 3)
        the initial velocities (the constant-velocity history uses them on ``[-T, 0]``).
    delay : float
        the delay ``T > 0``.
    rtol, min_intervals, max_intervals, defect_tol
        the quadrature's controls (callables only).
    assume_valid : bool
        skip the checks of ``R0``, ``w0`` and ``delay`` (a caller that validated them already, as
        scipy's ``Rotation.from_matrix(..., assume_valid=True)``); a description is still checked.
    bound : HistoryBound, optional
        a bound the user declares for a callable history (ignored for closed forms and samples).

    Returns
    -------
    HistoryIntegrals

    Raises
    ------
    ConfigError, ShapeError, NotSO3Error
        a malformed history, description or value, or a declared bound the history violates at a node.

    Examples
    --------
    >>> hi = history_integrals("constant-velocity", np.eye(3)[None], [[0.0, 0.0, 2.0]], 0.5)
    >>> hi.J.tolist(), hi.Q.tolist(), hi.method, hi.enclosure
    ([2.0], [0.5], 'closed form', True)
    >>> still = lambda s: (np.eye(3)[None], np.zeros((1, 3)))
    >>> history_integrals(still, np.eye(3)[None], np.zeros((1, 3)), 1.0).enclosure
    False
    """
    if assume_valid:
        R0, w0, delay = np.asarray(R0, dtype=float), np.asarray(w0, dtype=float), float(delay)
    else:
        R0 = so3.validate_rotations(R0, "R0")
        w0 = so3.validate_vectors(w0, "w0")
        if R0.ndim != 3 or w0.shape != (R0.shape[0], 3):
            raise ShapeError(f"Expected `R0` (n, 3, 3) and `w0` (n, 3), got {R0.shape} and {w0.shape}")
        try:
            delay = float(delay)
        except (TypeError, ValueError):
            raise ConfigError(f"delay must be a number, got {delay!r}") from None
        if not (np.isfinite(delay) and delay > 0):
            raise ConfigError(f"delay must be positive and finite, got {delay!r}")
    n = R0.shape[0]
    zero = np.zeros(n)
    if isinstance(history, dict) and history.get("type") == "samples":
        history = sampled_history(history, R0, delay)
    if isinstance(history, SampledHistory):
        if history.n != n or abs(history.delay - delay) > 1e-12 * delay:
            raise ConfigError(f"the samples history is for {history.n} bodies and T = {history.delay:g}, the system "
                              f"has {n} and T = {delay:g}")
        mismatch = float(np.max(so3.angle(np.swapaxes(history.R0, -1, -2) @ R0)))
        J, Q = history.integrals()
        return HistoryIntegrals(J=J, Q=Q, J_error=zero, Q_error=zero.copy(), method="samples (exact sums)",
                                start_mismatch=mismatch, intervals=history.K, J_upper=J * (1 + 1e-12),
                                Q_upper=Q * (1 + 1e-12))
    if isinstance(history, dict):
        kind = history.get("type")
        if kind in ("rest", "constant-velocity"):
            J, Q = _closed_form(kind, None, w0, delay)
            return HistoryIntegrals(J=J, Q=Q, J_error=zero, Q_error=zero.copy(), method="closed form")
        spec = history_from_description(history, R0, w0, delay)      # validates every field
        kind = history["type"]
        if not isinstance(spec, str):
            J, Q = _closed_form(kind, history, w0, delay)
            return HistoryIntegrals(J=J, Q=Q, J_error=zero, Q_error=zero.copy(), method="closed form")
        history = spec
    if isinstance(history, str):
        if history not in ("rest", "constant-velocity"):
            raise ConfigError(f"unknown history {history!r}; expected 'rest', 'constant-velocity', a description "
                              "dict or a callable s -> (R, w)")
        J, Q = _closed_form(history, None, w0, delay)
        return HistoryIntegrals(J=J, Q=Q, J_error=zero, Q_error=zero.copy(), method="closed form")
    if not callable(history):
        raise ConfigError(f"history must be 'rest', 'constant-velocity', a description dict or a callable, "
                          f"got {history!r}")
    if bound is not None and not isinstance(bound, HistoryBound):
        raise ConfigError(f"bound must be a HistoryBound, got {bound!r}")
    N = max(2, int(min_intervals) + int(min_intervals) % 2)
    s: FloatArray = -delay + delay / N * np.arange(N + 1, dtype=np.float64)
    s[-1] = 0.0
    Rs, ws = _eval_history(history, s, n)
    prev = None
    while True:
        h = delay / N
        g = np.sum(ws * ws, axis=-1)                                  # (N+1, n)
        J, Q = simpson(g, h), simpson((s + delay)[:, None] * g, h)
        # kinematic defect over pairs of intervals: log(R_k^T R_(k+2)) against the 4th-order Magnus step
        # (Simpson for int w, plus (2h)^2/12 w_k x w_(k+2)) of dR/ds = R S(w)
        wa, wm, wb = ws[0:-1:2], ws[1::2], ws[2::2]
        magnus = simpson_panel(wa, wm, wb, h) + (2.0 * h) ** 2 / 12.0 * np.cross(wa, wb)
        step = so3.log(np.swapaxes(Rs[0:-1:2], -1, -2) @ Rs[2::2]) - magnus
        defect = float(np.max(np.sum(np.linalg.norm(step, axis=-1), axis=0)))
        if bound is not None:
            _declared_nodes(bound, s, ws)
        if prev is not None:
            dJ, dQ = np.abs(J - prev[0]), np.abs(Q - prev[1])
            done = (np.all(dJ <= rtol * (np.abs(J) + 1e-300)) and np.all(dQ <= rtol * (np.abs(Q) + 1e-300))
                    and defect <= defect_tol)
            upper = _declared_upper(bound, s, ws, delay) if bound is not None else None
            if bound is not None and upper is not None and bound.lipschitz is not None:  # refine until tight
                done = done and bool(np.all(upper[0] - J <= 1e-6 * (np.abs(J) + 1e-12)))
            if done or 2 * N > max_intervals:
                mismatch = float(np.max(so3.angle(np.swapaxes(Rs[-1], -1, -2) @ R0)))
                if upper is None:
                    return HistoryIntegrals(J=J, Q=Q, J_error=dJ, Q_error=dQ, method="quadrature estimate",
                                            kinematic_defect=defect, start_mismatch=mismatch, intervals=N,
                                            enclosure=False, missing=ESTIMATE_ONLY)
                return HistoryIntegrals(J=J, Q=Q, J_error=dJ, Q_error=dQ, method="declared bound",
                                        kinematic_defect=defect, start_mismatch=mismatch, intervals=N,
                                        J_upper=np.maximum(upper[0], J), Q_upper=np.maximum(upper[1], Q))
        prev = (J, Q)
        # refine: evaluate the midpoints only
        mids: FloatArray = s[:-1] + 0.5 * h
        Rm, wm = _eval_history(history, mids, n)
        R2, w2 = np.empty((2 * N + 1, n, 3, 3)), np.empty((2 * N + 1, n, 3))
        R2[0::2], R2[1::2], w2[0::2], w2[1::2] = Rs, Rm, ws, wm
        s2 = np.empty(2 * N + 1)
        s2[0::2], s2[1::2] = s, mids
        Rs, ws, s, N = R2, w2, s2, 2 * N
