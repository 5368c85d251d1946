"""The one quadrature of the package: Simpson's rule, as panels, sums and cumulative integrals.

Every time integral of the toolkit is built from :func:`simpson_panel`: the simulator's
running ``int_{t-T}^t |w_j|^2`` (one panel per step, the midpoint from the half-step grid;
the compiled loop uses the same function, compiled), Lemma 1's integrals (:func:`simpson`)
and the functional's cumulative integrals (:func:`cumulative_integral`).
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ShapeError

__all__ = ["simpson_panel", "simpson", "cumulative_simpson", "cumulative_integral"]

FloatArray = NDArray[np.float64]
#: A number or an array of float64 (numba compiles :func:`simpson_panel` for numbers).
Values = TypeVar("Values", float, FloatArray)


def simpson_panel(f0: Values, fm: Values, f1: Values, h: float) -> Values:
    """Simpson's rule on one panel ``[x, x + 2h]``: ``h/3 (f(x) + 4 f(x + h) + f(x + 2h))``.

    Works on numbers and on arrays (elementwise); :mod:`attsync_verify.sim.kernel` compiles
    this very function for its scalar loop.

    Parameters
    ----------
    f0, fm, f1 : float or ndarray
        the integrand at the panel's start, midpoint and end.
    h : float
        half the panel width.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> simpson_panel(0.0, 1.0, 4.0, 1.0)  # int_0^2 x^2 dx, exact for cubics
    2.6666666666666665
    """
    return h / 3.0 * (f0 + 4.0 * fm + f1)


def simpson(y: ArrayLike, h: float, *, cumulative: bool = False) -> FloatArray:
    """Composite Simpson rule over axis 0 of ``y`` sampled with spacing ``h`` (odd length).

    Parameters
    ----------
    y : array_like, shape (2K + 1, ...)
    h : float
        the sample spacing.
    cumulative : bool
        return the running integral at the even grid points, shape ``(K + 1, ...)``, instead
        of the total.

    Returns
    -------
    ndarray, shape (...) or (K + 1, ...)

    Examples
    --------
    >>> float(simpson(np.linspace(0.0, 1.0, 5) ** 3, 0.25))
    0.25
    """
    y = np.asarray(y, dtype=np.float64)
    if y.shape[0] < 3 or y.shape[0] % 2 == 0:
        raise ShapeError(f"simpson needs an odd number >= 3 of samples, got {y.shape[0]}")
    pieces = simpson_panel(y[0:-2:2], y[1:-1:2], y[2::2], h)
    if cumulative:
        return np.concatenate([np.zeros((1,) + y.shape[1:]), np.cumsum(pieces, axis=0)])
    return np.sum(pieces, axis=0)


def cumulative_simpson(f: ArrayLike, h: float) -> FloatArray:
    """Cumulative integral from the first sample of a smooth segment (axis 0), order 4:
    Simpson panels at even points, the one-interval quadratic rule
    ``h/12 (5 f_{k-1} + 8 f_k - f_{k+1})`` at odd points.

    Parameters
    ----------
    f : array_like, shape (L + 1, ...)
    h : float
        the sample spacing.

    Returns
    -------
    ndarray, shape (L + 1, ...)
        ``F[k] = int_{x_0}^{x_k} f``.

    Examples
    --------
    >>> cumulative_simpson(np.array([0.0, 1.0, 4.0, 9.0]), 1.0).tolist()  # x^2: exact
    [0.0, 0.3333333333333333, 2.6666666666666665, 9.0]
    """
    f = np.asarray(f, dtype=np.float64)
    L = f.shape[0] - 1
    F = np.zeros_like(f)
    if L == 0:
        return F
    if L == 1:
        F[1] = 0.5 * h * (f[0] + f[1])
        return F
    ne = L // 2
    F[2:2 * ne + 1:2] = np.cumsum(simpson_panel(f[0:2 * ne - 1:2], f[1:2 * ne:2], f[2:2 * ne + 1:2], h), axis=0)
    for k in range(1, L + 1, 2):
        if k + 1 <= L:
            F[k] = F[k - 1] + h / 12.0 * (5.0 * f[k - 1] + 8.0 * f[k] - f[k + 1])
        else:
            F[k] = F[k - 1] + h / 12.0 * (-f[k - 2] + 8.0 * f[k - 1] + 5.0 * f[k])
    return F


def cumulative_integral(f: ArrayLike, h: float, m: int, *, axis: int = 0, left_at: dict | None = None) -> FloatArray:
    """``F[k] = int_{t_0}^{t_k} f`` on a uniform grid of step ``h``, split into smooth
    segments of ``m`` intervals (breaks at multiples of the delay, ``T = m h``).

    Parameters
    ----------
    f : array_like
        the integrand, time along ``axis``.
    h : float
        the grid step.
    m : int
        intervals per smooth segment.
    axis : int
        the time axis.
    left_at : dict, optional
        maps a grid index (a segment end) to the left-limit value of ``f`` there, used by the
        segment that ends at it (e.g. the jump of ``w_j(t - T)`` at ``t = T``).

    Returns
    -------
    ndarray, the shape of ``f``
        order 4 for integrands smooth inside each segment.

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0, 9)
    >>> float(cumulative_integral(t ** 3, 0.25, 4)[-1])
    4.0
    """
    f = np.moveaxis(np.asarray(f, dtype=float), axis, 0)
    S = f.shape[0]
    F = np.zeros_like(f)
    base = np.zeros(f.shape[1:])
    start = 0
    while start < S - 1:
        end = min(start + m, S - 1)
        seg = f[start:end + 1].copy()
        if left_at and end in left_at:
            seg[-1] = left_at[end]
        Fs = cumulative_simpson(seg, h)
        F[start:end + 1] = base + Fs
        base = F[end].copy()
        start = end
    return np.moveaxis(F, 0, axis)
