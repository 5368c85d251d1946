"""Compiled candidate scan of :mod:`attsync_verify.analysis.margins` (numba, ``cache=True``).

The scan only SELECTS candidate pairs; their values are recomputed afterwards with the one
formula :func:`attsync_verify.analysis.margins.pair_dots`. So it may compute its dot products in
any order (``fastmath``: vectorised across partners, min-reductions reassociated), as long as
every value is within ``delta`` of the exact one, which holds for any summation order of 9
products (``|error| <= 9 * 2^-53 * sum |terms|``, far below ``delta``).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["scan_pairs"]

# The annotations are for readers and mypy: numba compiles each function for the types it is called with.
FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy", nogil=True, fastmath=True)
def _row_min(Ft, p, qmax):
    """``min_{q < qmax} <F_p, F_q>`` with ``Ft`` of shape (9, n) (structure of arrays)."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = (Ft[0, p], Ft[1, p], Ft[2, p], Ft[3, p], Ft[4, p], Ft[5, p], Ft[6, p],
                                          Ft[7, p], Ft[8, p])
    best = np.inf
    for q in range(qmax):
        d = (a0 * Ft[0, q] + a1 * Ft[1, q] + a2 * Ft[2, q] + a3 * Ft[3, q] + a4 * Ft[4, q] + a5 * Ft[5, q]
             + a6 * Ft[6, q] + a7 * Ft[7, q] + a8 * Ft[8, q])
        best = min(best, d)
    return best


@njit(cache=True, error_model="numpy", nogil=True)
def _partners(us, p, t):
    """Number of positions ``q < p`` with ``us[q] + us[p] >= t`` (``us`` descending: a prefix)."""
    lo, hi = 0, p
    while lo < hi:
        mid = (lo + hi) // 2
        if us[mid] + us[p] >= t:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy", nogil=True)
def scan_pairs(Ft: FloatArray, us: FloatArray, nu_min: float, eps: float, delta: float, best: float, start: int,
               stride: int, P: NDArray[np.int64], Q: NDArray[np.int64], V: FloatArray) -> tuple[float, int, bool]:
    """Pairs ``(p, q)``, ``q < p``, of bodies sorted by ``us`` (descending), rows ``p = start,
    start + stride, ...``, whose dot product minus 1 may be within ``delta`` of the minimum.

    ``Ft`` is (9, n), the sorted flattened attitudes transposed. ``best`` is an upper bound of
    the exact minimum (an actual pair's value); a pair is skipped when the chordal bound
    ``nu_min - (us[p] + us[q])^2 / 2 - 1 - eps`` is above it. Candidates (computed value
    ``<= best + 2 delta``) go to ``P, Q, V``. Returns ``(best, count, overflow)`` with ``best``
    lowered to ``min(computed value + delta)``.
    """
    n = us.shape[0]
    cap = P.shape[0]
    k = 0
    t2 = 2.0 * (nu_min - 1.0 - eps - best)
    t = np.sqrt(t2) if t2 > 0.0 else 0.0
    p = start if start > 0 else stride  # row 0 has no partner q < 0
    while p < n:
        if us[0] + us[p] < t:
            break
        qmax = _partners(us, p, t)
        if qmax > 0 and _row_min(Ft, p, qmax) - 1.0 <= best + 2.0 * delta:
            for q in range(qmax):
                d = (Ft[0, p] * Ft[0, q] + Ft[1, p] * Ft[1, q] + Ft[2, p] * Ft[2, q] + Ft[3, p] * Ft[3, q]
                     + Ft[4, p] * Ft[4, q] + Ft[5, p] * Ft[5, q] + Ft[6, p] * Ft[6, q] + Ft[7, p] * Ft[7, q]
                     + Ft[8, p] * Ft[8, q]) - 1.0
                if d <= best + 2.0 * delta:
                    if k == cap:
                        return best, k, True
                    P[k] = p
                    Q[k] = q
                    V[k] = d
                    k += 1
                    if d + delta < best:
                        best = d + delta
            t2 = 2.0 * (nu_min - 1.0 - eps - best)
            t = np.sqrt(t2) if t2 > 0.0 else 0.0
        p += stride
    return best, k, False
