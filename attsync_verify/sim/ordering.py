"""The storage order of the bodies in the compiled loop: from :data:`REORDER_MIN` bodies on, the
reverse Cuthill-McKee order of the graph (neighbours close in memory), with each CSR row keeping its
terms in the network's order so that every result is bitwise that of the given order.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..core.network import Network

__all__ = ["REORDER_MIN", "locality_order"]

#: From this many bodies on the compiled loop stores them in a locality order (:func:`locality_order`).
REORDER_MIN = 2048


def locality_order(network: Network) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """The order in which the compiled loop (:mod:`attsync_verify.sim.kernel`) stores the bodies, and the CSR
    rows in that order.

    From :data:`REORDER_MIN` bodies on, the reverse Cuthill-McKee order (neighbours close in
    memory: random graphs of 10000 bodies run ~15% faster); below, the given order. Each row
    keeps its terms in the network's ``dst`` order, so the neighbour sums, and with them every
    result, are bitwise those of the given order; outputs are written back in the caller's order.

    Parameters
    ----------
    network : Network

    Returns
    -------
    order, indptr, indices : ndarray of int64
        ``order[i]`` is the caller's index of stored body ``i``; the CSR rows of the stored bodies
        with stored indices.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> order, indptr, indices = locality_order(named_topology("path:3"))
    >>> order.tolist(), indices.tolist()
    ([0, 1, 2], [1, 0, 2, 1])
    """
    n = network.n
    if n < REORDER_MIN:
        return (np.arange(n, dtype=np.int64), np.ascontiguousarray(network.indptr, dtype=np.int64),
                np.ascontiguousarray(network.dst, dtype=np.int64))
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    order = np.asarray(reverse_cuthill_mckee(network.adjacency, symmetric_mode=True), dtype=np.int64)
    inv = np.empty(n, dtype=np.int64)
    inv[order] = np.arange(n)
    lens = network.degrees[order]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(lens, out=indptr[1:])
    pos = np.repeat(network.indptr[order] - indptr[:-1], lens) + np.arange(indptr[-1])
    return order, indptr, np.ascontiguousarray(inv[network.dst[pos]], dtype=np.int64)
