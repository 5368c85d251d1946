"""The delayed PD-like synchronization law, eq. (6) of Wang & Xie (2011), and the
rigid-body dynamics (2), vectorised over batch and bodies.

Neighbour sums are taken before the per-body products, which is exact because the
law is linear in the neighbours' terms:

``sum_{j in N_i} R_i^T R_j(t-T) w_j(t-T) = R_i^T sum_{j in N_i} (R_j w_j)(t-T)`` and
``sum_{j in N_i} skew_vee(R_j^T(t-T) R_i) = skew_vee((sum_{j in N_i} R_j(t-T))^T R_i)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .network import Network

__all__ = ["ControlParams", "neighbour_sum", "control_torque", "angular_acceleration", "cross"]

FloatArray = NDArray[np.float64]


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis, written out (faster than np.cross for small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


@dataclass(frozen=True, eq=False)
class ControlParams:
    """Batched parameters of the closed loop.

    Attributes
    ----------
    k_v, k_P : ndarray, shape (B,)
    KDP : ndarray, shape (B, n, 3, 3)
        ``K_D,i + P_i``.
    H, H_inv : ndarray, shape (B, n, 3, 3)
    degrees : ndarray, shape (n,)
    adjacency : scipy.sparse.csr_matrix or ndarray, shape (n, n)
    """

    k_v: FloatArray
    k_P: FloatArray
    KDP: FloatArray
    H: FloatArray
    H_inv: FloatArray
    degrees: FloatArray
    adjacency: object

    @classmethod
    def from_systems(cls, systems) -> "ControlParams":
        net: Network = systems[0].network
        A = np.zeros((net.n, net.n))
        A[net.src, net.dst] = 1.0
        adjacency = sp.csr_matrix(A) if net.n > 32 else A
        return cls(
            k_v=np.array([s.gains.k_v for s in systems]),
            k_P=np.array([s.gains.k_P for s in systems]),
            KDP=np.stack([s.gains.K_D + s.gains.P for s in systems]),
            H=np.stack([s.inertia for s in systems]),
            H_inv=np.stack([s.H_inv for s in systems]),
            degrees=net.degrees.astype(np.float64),
            adjacency=adjacency,
        )


def neighbour_sum(adjacency, x: FloatArray) -> FloatArray:
    """``y[..., i, :] = sum_{j in N_i} x[..., j, :]`` for ``x`` of shape ``(B, n, *rest)``."""
    if isinstance(adjacency, np.ndarray):
        return np.einsum("ij,bj...->bi...", adjacency, x)
    B, n = x.shape[:2]
    xt = np.moveaxis(x, 1, 0).reshape(n, -1)
    y = adjacency @ xt
    return np.moveaxis(y.reshape((n, B) + x.shape[2:]), 0, 1)


def control_torque(params: ControlParams, R: FloatArray, w: FloatArray, Rd: FloatArray, vd: FloatArray) -> FloatArray:
    """Implements eq. (6) of Wang & Xie (2011).

    Parameters
    ----------
    R : (B, n, 3, 3) attitudes at t;  w : (B, n, 3) body-frame velocities at t.
    Rd : (B, n, 3, 3) attitudes at t - T;  vd : (B, n, 3) ``R_j(t-T) w_j(t-T)`` (inertial frame).

    Returns
    -------
    tau : (B, n, 3)
    """
    sum_R = neighbour_sum(params.adjacency, Rd)  # sum_j R_j(t-T)
    sum_v = neighbour_sum(params.adjacency, vd)  # sum_j R_j(t-T) w_j(t-T)
    RT = np.swapaxes(R, -1, -2)
    coupling_v = params.degrees[None, :, None] * w - np.einsum("bnij,bnj->bni", RT, sum_v)
    M = np.einsum("bnki,bnkj->bnij", sum_R, R)  # (sum_j R_j(t-T))^T R_i
    sv = 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]], axis=-1)
    damping = np.einsum("bnij,bnj->bni", params.KDP, w)
    return -params.k_v[:, None, None] * coupling_v - params.k_P[:, None, None] * sv - damping


def angular_acceleration(params: ControlParams, w: FloatArray, tau: FloatArray) -> FloatArray:
    """Eq. (2): ``dw/dt = H^{-1} (S(H w) w + tau)``. Shapes ``(B, n, 3)``."""
    Hw = np.einsum("bnij,bnj->bni", params.H, w)
    return np.einsum("bnij,bnj->bni", params.H_inv, cross(Hw, w) + tau)
