"""Scalar building blocks of the compiled time loop (numba, ``cache=True``): the formulas of
:mod:`attsync_verify.core.so3`, :mod:`attsync_verify.core.control` and :mod:`attsync_verify.sim.rkmk4`
written out on the components of 3-vectors and 3x3 matrices, for :mod:`attsync_verify.sim.kernel`.

Each is differential-tested against its numpy original (tests/test_fast.py): Rodrigues and
the two-branch logarithm near 0 and pi, and whole trajectories of the two time loops.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .quadrature import simpson_panel

__all__ = ["sinc_of", "right_exp_from", "log_rel", "law_acceleration", "dexpinv3", "panel"]

_PI = np.pi
# The annotations are for readers and mypy: numba compiles each function for the types it is called with.
FloatArray = NDArray[np.float64]

#: :func:`attsync_verify.sim.quadrature.simpson_panel`, compiled (the same function).
panel = njit(cache=True, error_model="numpy", inline="always")(simpson_panel)


@njit(cache=True, error_model="numpy")
def sinc_of(theta: float, scale: float) -> float:
    """``np.sinc(theta / scale)`` with numpy's rounding: ``y = pi * x``, ``x = 0 -> 1e-20``."""
    x = theta / scale
    if x == 0.0:
        x = 1.0e-20
    y = _PI * x
    return np.sin(y) / y


@njit(cache=True, error_model="numpy", inline="always")
def right_exp_from(A: FloatArray, ia: int, v0: float, v1: float, v2: float, out: FloatArray, io: int) -> None:
    """``out[io] = A[ia] @ exp(S(v))`` (Rodrigues, as :func:`so3.exp`)."""
    t2 = v0 * v0 + v1 * v1 + v2 * v2
    if t2 < 1e-2:
        # |v| < 0.1 (every RK stage at practical steps): Taylor series of sin(t)/t and
        # (1 - cos t)/t^2 in t^2; the first omitted terms are below 3e-18 (relative)
        a = 1.0 - t2 * (1.0 / 6.0) * (1.0 - t2 * (1.0 / 20.0) * (1.0 - t2 * (1.0 / 42.0) * (1.0 - t2 * (1.0 / 72.0))))
        b = 0.5 - t2 * (1.0 / 24.0) * (1.0 - t2 * (1.0 / 30.0) * (1.0 - t2 * (1.0 / 56.0) * (1.0 - t2 * (1.0 / 90.0))))
    else:
        theta = np.sqrt(t2)
        a = sinc_of(theta, _PI)
        s2 = sinc_of(theta, 2.0 * _PI)
        b = 0.5 * s2 * s2
    # K = hat(v); K2 = K @ K
    k01 = -v2
    k02 = v1
    k10 = v2
    k12 = -v0
    k20 = -v1
    k21 = v0
    E00 = 1.0 + b * (k01 * k10 + k02 * k20)
    E01 = a * k01 + b * (k02 * k21)
    E02 = a * k02 + b * (k01 * k12)
    E10 = a * k10 + b * (k12 * k20)
    E11 = 1.0 + b * (k10 * k01 + k12 * k21)
    E12 = a * k12 + b * (k10 * k02)
    E20 = a * k20 + b * (k21 * k10)
    E21 = a * k21 + b * (k20 * k01)
    E22 = 1.0 + b * (k20 * k02 + k21 * k12)
    for r in range(3):
        x0 = A[ia, r, 0]
        x1 = A[ia, r, 1]
        x2 = A[ia, r, 2]
        out[io, r, 0] = x0 * E00 + x1 * E10 + x2 * E20
        out[io, r, 1] = x0 * E01 + x1 * E11 + x2 * E21
        out[io, r, 2] = x0 * E02 + x1 * E12 + x2 * E22


@njit(cache=True, error_model="numpy")
def log_rel(Rp: FloatArray, R: FloatArray, i: int, out: FloatArray) -> None:
    """``out[:] = log(Rp[i]^T R[i])`` with the two branches of :func:`so3.log`."""
    m00 = Rp[i, 0, 0] * R[i, 0, 0] + Rp[i, 1, 0] * R[i, 1, 0] + Rp[i, 2, 0] * R[i, 2, 0]
    m01 = Rp[i, 0, 0] * R[i, 0, 1] + Rp[i, 1, 0] * R[i, 1, 1] + Rp[i, 2, 0] * R[i, 2, 1]
    m02 = Rp[i, 0, 0] * R[i, 0, 2] + Rp[i, 1, 0] * R[i, 1, 2] + Rp[i, 2, 0] * R[i, 2, 2]
    m10 = Rp[i, 0, 1] * R[i, 0, 0] + Rp[i, 1, 1] * R[i, 1, 0] + Rp[i, 2, 1] * R[i, 2, 0]
    m11 = Rp[i, 0, 1] * R[i, 0, 1] + Rp[i, 1, 1] * R[i, 1, 1] + Rp[i, 2, 1] * R[i, 2, 1]
    m12 = Rp[i, 0, 1] * R[i, 0, 2] + Rp[i, 1, 1] * R[i, 1, 2] + Rp[i, 2, 1] * R[i, 2, 2]
    m20 = Rp[i, 0, 2] * R[i, 0, 0] + Rp[i, 1, 2] * R[i, 1, 0] + Rp[i, 2, 2] * R[i, 2, 0]
    m21 = Rp[i, 0, 2] * R[i, 0, 1] + Rp[i, 1, 2] * R[i, 1, 1] + Rp[i, 2, 2] * R[i, 2, 1]
    m22 = Rp[i, 0, 2] * R[i, 0, 2] + Rp[i, 1, 2] * R[i, 1, 2] + Rp[i, 2, 2] * R[i, 2, 2]
    sv0 = 0.5 * (m21 - m12)
    sv1 = 0.5 * (m02 - m20)
    sv2 = 0.5 * (m10 - m01)
    s = np.sqrt(sv0 * sv0 + sv1 * sv1 + sv2 * sv2)
    c = 0.5 * ((m00 + m11 + m22) - 1.0)
    theta = np.arctan2(s, c)
    if c >= 0.0:
        if theta < 1e-4:
            f = 1.0 + theta**2 / 6.0 + 7.0 * theta**4 / 360.0
        else:
            f = theta / s
        out[0] = f * sv0
        out[1] = f * sv1
        out[2] = f * sv2
        return
    # near pi: the axis from the symmetric part (column of the largest diagonal entry)
    den = max(1.0 - c, 0.5)
    d0 = (m00 - c) / den
    d1 = (m11 - c) / den
    d2 = (m22 - c) / den
    if d0 >= d1 and d0 >= d2:  # first maximum, as np.argmax
        col0, col1, col2 = d0, 0.5 * (m10 + m01) / den, 0.5 * (m20 + m02) / den
    elif d1 >= d2:
        col0, col1, col2 = 0.5 * (m01 + m10) / den, d1, 0.5 * (m21 + m12) / den
    else:
        col0, col1, col2 = 0.5 * (m02 + m20) / den, 0.5 * (m12 + m21) / den, d2
    nrm = np.sqrt(col0 * col0 + col1 * col1 + col2 * col2)
    if not nrm > 0:
        nrm = 1.0
    n0 = col0 / nrm
    n1 = col1 / nrm
    n2 = col2 / nrm
    sign = -1.0 if (n0 * sv0 + n1 * sv1 + n2 * sv2) < 0 else 1.0
    out[0] = sign * theta * n0
    out[1] = sign * theta * n1
    out[2] = sign * theta * n2


@njit(cache=True, error_model="numpy", inline="always")
def law_acceleration(R: FloatArray, j: int, w0: float, w1: float, w2: float, sR: FloatArray, sv: FloatArray, i: int,
                     kv: float, kP: float, KDP: FloatArray, H: FloatArray, Hi: FloatArray,
                     degi: float) -> tuple[float, float, float, float, float, float]:
    """Eq. (6) and eq. (2) for body ``i`` at attitude ``R[j]`` and velocity ``w``.

    ``sR[i] = sum_{j in N_i} R_j(t-T)``, ``sv[i] = sum_{j in N_i} (R_j w_j)(t-T)``;
    ``tau_i = -k_v (|N_i| w_i - R_i^T sv_i) - k_P skew_vee(sR_i^T R_i) - (K_D,i + P_i) w_i``,
    ``dw_i/dt = H_i^{-1} (S(H_i w_i) w_i + tau_i)``. Returns ``(dw/dt, tau)`` as six scalars.
    """
    cv0 = degi * w0 - (R[j, 0, 0] * sv[i, 0] + R[j, 1, 0] * sv[i, 1] + R[j, 2, 0] * sv[i, 2])
    cv1 = degi * w1 - (R[j, 0, 1] * sv[i, 0] + R[j, 1, 1] * sv[i, 1] + R[j, 2, 1] * sv[i, 2])
    cv2 = degi * w2 - (R[j, 0, 2] * sv[i, 0] + R[j, 1, 2] * sv[i, 1] + R[j, 2, 2] * sv[i, 2])
    # M = sR^T R, only the off-diagonal entries are needed
    m21 = sR[i, 0, 2] * R[j, 0, 1] + sR[i, 1, 2] * R[j, 1, 1] + sR[i, 2, 2] * R[j, 2, 1]
    m12 = sR[i, 0, 1] * R[j, 0, 2] + sR[i, 1, 1] * R[j, 1, 2] + sR[i, 2, 1] * R[j, 2, 2]
    m02 = sR[i, 0, 0] * R[j, 0, 2] + sR[i, 1, 0] * R[j, 1, 2] + sR[i, 2, 0] * R[j, 2, 2]
    m20 = sR[i, 0, 2] * R[j, 0, 0] + sR[i, 1, 2] * R[j, 1, 0] + sR[i, 2, 2] * R[j, 2, 0]
    m10 = sR[i, 0, 1] * R[j, 0, 0] + sR[i, 1, 1] * R[j, 1, 0] + sR[i, 2, 1] * R[j, 2, 0]
    m01 = sR[i, 0, 0] * R[j, 0, 1] + sR[i, 1, 0] * R[j, 1, 1] + sR[i, 2, 0] * R[j, 2, 1]
    s0 = 0.5 * (m21 - m12)
    s1 = 0.5 * (m02 - m20)
    s2 = 0.5 * (m10 - m01)
    t0 = -kv * cv0 - kP * s0 - (KDP[i, 0, 0] * w0 + KDP[i, 0, 1] * w1 + KDP[i, 0, 2] * w2)
    t1 = -kv * cv1 - kP * s1 - (KDP[i, 1, 0] * w0 + KDP[i, 1, 1] * w1 + KDP[i, 1, 2] * w2)
    t2 = -kv * cv2 - kP * s2 - (KDP[i, 2, 0] * w0 + KDP[i, 2, 1] * w1 + KDP[i, 2, 2] * w2)
    h0 = H[i, 0, 0] * w0 + H[i, 0, 1] * w1 + H[i, 0, 2] * w2
    h1 = H[i, 1, 0] * w0 + H[i, 1, 1] * w1 + H[i, 1, 2] * w2
    h2 = H[i, 2, 0] * w0 + H[i, 2, 1] * w1 + H[i, 2, 2] * w2
    g0 = (h1 * w2 - h2 * w1) + t0
    g1 = (h2 * w0 - h0 * w2) + t1
    g2 = (h0 * w1 - h1 * w0) + t2
    return (Hi[i, 0, 0] * g0 + Hi[i, 0, 1] * g1 + Hi[i, 0, 2] * g2,
            Hi[i, 1, 0] * g0 + Hi[i, 1, 1] * g1 + Hi[i, 1, 2] * g2,
            Hi[i, 2, 0] * g0 + Hi[i, 2, 1] * g1 + Hi[i, 2, 2] * g2, t0, t1, t2)


@njit(cache=True, error_model="numpy", inline="always")
def dexpinv3(u0: float, u1: float, u2: float, w0: float, w1: float,
             w2: float) -> tuple[float, float, float]:
    """``w + u x w / 2 + u x (u x w) / 12`` on scalars."""
    c0 = u1 * w2 - u2 * w1
    c1 = u2 * w0 - u0 * w2
    c2 = u0 * w1 - u1 * w0
    return (w0 + 0.5 * c0 + (u1 * c2 - u2 * c1) / 12.0, w1 + 0.5 * c1 + (u2 * c0 - u0 * c2) / 12.0,
            w2 + 0.5 * c2 + (u0 * c1 - u1 * c0) / 12.0)
