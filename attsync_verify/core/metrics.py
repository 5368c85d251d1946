"""Synchronization measures on attitude arrays ``R`` of shape ``(..., n, 3, 3)``."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import so3
from .network import Network

__all__ = ["relative_rotations", "sync_error", "edge_angles", "max_edge_angle", "max_omega"]


def relative_rotations(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """``R_j^T R_i`` for every undirected edge ``(i, j)``: shape ``(..., E, 3, 3)``."""
    i, j = network.edges[:, 0], network.edges[:, 1]
    return np.swapaxes(R[..., j, :, :], -1, -2) @ R[..., i, :, :]


def sync_error(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """``max over edges of |skew_vee(R_j^T R_i)|`` (= sin of the edge angle). ``(..., n, 3, 3) -> (...)``.

    Note that this vanishes at relative angles 0 *and* pi; see :func:`max_edge_angle`.
    """
    return np.linalg.norm(so3.skew_vee(relative_rotations(R, network)), axis=-1).max(axis=-1)


def edge_angles(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """Relative rotation angle (radians, in [0, pi]) on every edge: ``(..., E)``."""
    return so3.angle(relative_rotations(R, network))


def max_edge_angle(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """Largest relative angle over edges (radians): ``(...)``."""
    return edge_angles(R, network).max(axis=-1)


def max_omega(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``max_i |w_i|`` for ``w`` of shape ``(..., n, 3)``: ``(...)``."""
    return np.linalg.norm(w, axis=-1).max(axis=-1)
