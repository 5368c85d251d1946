"""Synchronization measures on attitude arrays ``R`` of shape ``(..., n, 3, 3)``.

Every measure is a reduction over the edges of each sample. The leading dimensions are
processed in blocks of samples, so the temporaries (one 3x3 matrix per edge) stay at about
:data:`BLOCK_FLOATS` floats whatever the number of samples: memory O(n + |E|) per sample on
top of the input, and results identical to the unblocked computation (each sample is reduced
on its own).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from . import so3
from .network import Network

__all__ = ["relative_rotations", "sync_error", "edge_angles", "max_edge_angle", "max_omega", "blockwise",
           "BLOCK_FLOATS"]

FloatArray = NDArray[np.float64]

#: Temporaries per block of samples (floats): 2^22 floats = 32 MB.
BLOCK_FLOATS = 1 << 22


def relative_rotations(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """``R_j^T R_i`` for every undirected edge ``(i, j)``.

    Parameters
    ----------
    R : ndarray, shape (..., n, 3, 3)
    network : Network

    Returns
    -------
    ndarray, shape (..., E, 3, 3)
        (the full result is as large as ``E / n`` times ``R``; the reductions below never form it).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> R = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]]))
    >>> round(float(so3.angle(relative_rotations(R, named_topology("path:2")))[0]), 12)
    0.5
    """
    i, j = network.edges[:, 0], network.edges[:, 1]
    return np.swapaxes(R[..., j, :, :], -1, -2) @ R[..., i, :, :]


def blockwise(R: FloatArray, fn: Callable[[FloatArray], FloatArray], width: int) -> FloatArray:
    """``fn`` applied to blocks of samples of ``R`` (leading dimensions flattened), results joined.

    Parameters
    ----------
    R : ndarray, shape (..., n, 3, 3)
    fn : callable
        maps ``(b, n, 3, 3)`` to ``(b, *tail)``, each sample on its own.
    width : int
        temporaries of ``fn`` per sample (floats): blocks hold about :data:`BLOCK_FLOATS` of them.

    Returns
    -------
    ndarray, shape (..., *tail)

    Examples
    --------
    >>> blockwise(np.zeros((4, 5, 2, 3, 3)), lambda b: b.sum(axis=(2, 3)), 10 ** 8).shape  # blocks of 1
    (4, 5, 2)
    """
    R = np.asarray(R, dtype=np.float64)
    lead = R.shape[:-3]
    flat = R.reshape((-1,) + R.shape[-3:])
    step = max(1, BLOCK_FLOATS // max(1, width))
    if flat.shape[0] <= step:
        out = fn(flat)
    else:
        out = np.concatenate([fn(flat[a:a + step]) for a in range(0, flat.shape[0], step)])
    return out.reshape(lead + out.shape[1:])


def sync_error(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """``max over edges of |skew_vee(R_j^T R_i)|`` (= sin of the largest edge angle).

    Note that this vanishes at relative angles 0 *and* pi; see :func:`max_edge_angle`.

    Parameters
    ----------
    R : ndarray, shape (..., n, 3, 3)
    network : Network

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> R = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi / 2]]))
    >>> float(sync_error(R, named_topology("path:2")))
    1.0
    """
    def fn(b):
        return np.linalg.norm(so3.skew_vee(relative_rotations(b, network)), axis=-1).max(axis=-1)

    return blockwise(R, fn, 16 * network.n_edges)


def edge_angles(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """Relative rotation angle (radians, in [0, pi]) on every edge.

    Parameters
    ----------
    R : ndarray, shape (..., n, 3, 3)
    network : Network

    Returns
    -------
    ndarray, shape (..., E)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> R = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.3, 0.0]]))
    >>> np.round(edge_angles(R, named_topology("path:3")), 12).tolist()
    [0.3, 0.0]
    """
    return blockwise(R, lambda b: so3.angle(relative_rotations(b, network)), 20 * network.n_edges)


def max_edge_angle(R: NDArray[np.float64], network: Network) -> NDArray[np.float64]:
    """Largest relative angle over the edges (radians).

    Parameters
    ----------
    R : ndarray, shape (..., n, 3, 3)
    network : Network

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> R = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.3, 0.0]]))
    >>> round(float(max_edge_angle(R, named_topology("path:3"))), 12)
    0.3
    """
    return blockwise(R, lambda b: so3.angle(relative_rotations(b, network)).max(axis=-1),
                       20 * network.n_edges)


def max_omega(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``max_i |w_i|``.

    Parameters
    ----------
    w : ndarray, shape (..., n, 3)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> float(max_omega(np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 1.0]])))
    5.0
    """
    return np.linalg.norm(w, axis=-1).max(axis=-1)
