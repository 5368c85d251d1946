"""The delayed PD-like synchronization law, eq. (6) of Wang & Xie (2011), and the
rigid-body dynamics (2), vectorised over batch and bodies in O(B (n + |E|)) memory.

Neighbour sums are taken before the per-body products, which is exact because the
law is linear in the neighbours' terms:

``sum_{j in N_i} R_i^T R_j(t-T) w_j(t-T) = R_i^T sum_{j in N_i} (R_j w_j)(t-T)`` and
``sum_{j in N_i} skew_vee(R_j^T(t-T) R_i) = skew_vee((sum_{j in N_i} R_j(t-T))^T R_i)``.

The sums themselves are :meth:`Network.neighbour_sum <attsync_verify.core.network.Network.neighbour_sum>`
(CSR segments): no (n, n) adjacency is ever formed.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import ConfigError
from . import so3
from .network import Network
from .system import System

__all__ = ["ControlParams", "control_torque", "control_torque_from_sums", "angular_acceleration", "cross"]

FloatArray = NDArray[np.float64]


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross product over the last axis, written out (faster than ``np.cross`` for small arrays).

    Parameters
    ----------
    a, b : ndarray, shape (..., 3)
        broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> cross(np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])).tolist()
    [0.0, 0.0, 1.0]
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


@dataclass(frozen=True, eq=False)
class ControlParams:
    """Parameters of the closed loop for a batch of B runs on one network.

    The U distinct systems of the batch are stored once; ``which[b]`` is the system of run
    ``b`` (``which`` is None when the arrays are already per run, U = B).

    Attributes
    ----------
    network : Network
        the batch's graph.
    k_v, k_P : ndarray, shape (U,)
    KDP : ndarray, shape (U, n, 3, 3)
        ``K_D,i + P_i``.
    H, H_inv : ndarray, shape (U, n, 3, 3)
    which : ndarray of int, shape (B,), or None

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import System
    >>> s = System.build(named_topology("ring:4"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    >>> p = ControlParams.from_systems([s, s])
    >>> p.KDP.shape, p.which.tolist(), p.per_run().KDP.shape
    ((1, 4, 3, 3), [0, 0], (2, 4, 3, 3))
    """

    network: Network
    k_v: FloatArray
    k_P: FloatArray
    KDP: FloatArray
    H: FloatArray
    H_inv: FloatArray
    which: NDArray[np.int64] | None = None

    @property
    def degrees(self) -> FloatArray:
        """``|N_i|`` as floats, shape (n,)."""
        return self.network.degrees.astype(np.float64)

    @classmethod
    def from_systems(cls, systems: Iterable[System]) -> ControlParams:
        """Parameters of the runs ``systems`` (one System per run; the same object may repeat).

        Parameters
        ----------
        systems : sequence of System
            sharing one network (checked by :func:`attsync_verify.sim.simulate.simulate`).

        Returns
        -------
        ControlParams
            with one entry per distinct System object and ``which`` mapping runs to them.
        """
        systems = list(systems)
        if not systems:
            raise ConfigError("ControlParams needs at least one system")
        index: dict[int, int] = {}
        unique: list[System] = []
        which = np.empty(len(systems), dtype=np.int64)
        for b, s in enumerate(systems):
            k = index.setdefault(id(s), len(unique))
            if k == len(unique):
                unique.append(s)
            which[b] = k
        return cls(
            network=unique[0].network,
            k_v=np.array([s.gains.k_v for s in unique]),
            k_P=np.array([s.gains.k_P for s in unique]),
            KDP=np.stack([s.gains.K_D + s.gains.P for s in unique]),
            H=np.stack([s.inertia for s in unique]),
            H_inv=np.stack([s.H_inv for s in unique]),
            which=which,
        )

    def per_run(self) -> ControlParams:
        """The same parameters with one entry per run (``which`` None), as :func:`control_torque` uses.

        Returns
        -------
        ControlParams
        """
        if self.which is None:
            return self
        w = self.which
        return ControlParams(network=self.network, k_v=self.k_v[w], k_P=self.k_P[w], KDP=self.KDP[w], H=self.H[w],
                             H_inv=self.H_inv[w], which=None)


def _runs(params: ControlParams) -> ControlParams:
    return params if params.which is None else params.per_run()


def control_torque(params: ControlParams, R: FloatArray, w: FloatArray, Rd: FloatArray, vd: FloatArray) -> FloatArray:
    """Implements eq. (6) of Wang & Xie (2011).

    Parameters
    ----------
    params : ControlParams
        per-run parameters (:meth:`ControlParams.per_run`; per-system ones are expanded here).
    R : ndarray, shape (B, n, 3, 3)
        attitudes at t.
    w : ndarray, shape (B, n, 3)
        body-frame velocities at t.
    Rd : ndarray, shape (B, n, 3, 3)
        attitudes at t - T.
    vd : ndarray, shape (B, n, 3)
        ``R_j(t-T) w_j(t-T)`` (inertial frame).

    Returns
    -------
    tau : ndarray, shape (B, n, 3)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import System
    >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    >>> p = ControlParams.from_systems([s])
    >>> R = np.broadcast_to(np.eye(3), (1, 2, 3, 3))
    >>> w = np.array([[[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]])  # body 1 spins, everything else at rest
    >>> control_torque(p, R, w, R, np.zeros((1, 2, 3)))[0, 0].tolist()  # -(k_v |N_1| + P) w_1
    [-10.0, -0.0, -0.0]
    """
    params = _runs(params)
    net = params.network
    sum_R = net.neighbour_sum(Rd, axis=-3)  # sum_j R_j(t-T)
    sum_v = net.neighbour_sum(vd, axis=-2)  # sum_j R_j(t-T) w_j(t-T)
    return control_torque_from_sums(params, R, w, sum_R, sum_v)


def control_torque_from_sums(params: ControlParams, R: FloatArray, w: FloatArray, sum_R: FloatArray,
                             sum_v: FloatArray) -> FloatArray:
    """Eq. (6) from the neighbour sums of the delayed values, which is how per-link delays enter:
    ``sum_R[i] = sum_{j in N_i} R_j(t - T_ij)``, ``sum_v[i] = sum_{j in N_i} (R_j w_j)(t - T_ij)``.

    Parameters
    ----------
    params : ControlParams
        per-run parameters.
    R, w : ndarray, shapes (B, n, 3, 3), (B, n, 3)
        state at t.
    sum_R, sum_v : ndarray, shapes (B, n, 3, 3), (B, n, 3)
        the neighbour sums of the delayed attitudes and inertial-frame velocities.

    Returns
    -------
    tau : ndarray, shape (B, n, 3)
    """
    params = _runs(params)
    RT = np.swapaxes(R, -1, -2)
    coupling_v = params.degrees[None, :, None] * w - np.einsum("bnij,bnj->bni", RT, sum_v)
    M = np.einsum("bnki,bnkj->bnij", sum_R, R)  # (sum_j R_j(t-T))^T R_i
    sv = so3.skew_vee(M)
    damping = np.einsum("bnij,bnj->bni", params.KDP, w)
    return -params.k_v[:, None, None] * coupling_v - params.k_P[:, None, None] * sv - damping


def angular_acceleration(params: ControlParams, w: FloatArray, tau: FloatArray) -> FloatArray:
    """Eq. (2): ``dw/dt = H^{-1} (S(H w) w + tau)``.

    Parameters
    ----------
    params : ControlParams
    w, tau : ndarray, shape (B, n, 3)
        body-frame velocities and torques.

    Returns
    -------
    ndarray, shape (B, n, 3)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import System
    >>> s = System.build(named_topology("path:2"), inertia=2.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    >>> p = ControlParams.from_systems([s])
    >>> angular_acceleration(p, np.zeros((1, 2, 3)), np.ones((1, 2, 3)))[0, 0].tolist()  # H^-1 tau
    [0.5, 0.5, 0.5]
    """
    params = _runs(params)
    Hw = np.einsum("bnij,bnj->bni", params.H, w)
    return np.einsum("bnij,bnj->bni", params.H_inv, cross(Hw, w) + tau)
