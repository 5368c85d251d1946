"""What both time loops take: the validated runs of a batch (:class:`Problem`), and the progress callback.

Its own module so that :mod:`attsync_verify.sim.numpy_loop` and :mod:`attsync_verify.sim.kernel` can
name their argument's type: :mod:`attsync_verify.sim.simulate` builds the problem and imports both loops.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..core.control import ControlParams

__all__ = ["Problem", "Progress", "LoopResult"]

FloatArray = NDArray[np.float64]
#: A progress callback: receives the completed fraction (0..1).
Progress = Callable[[float], object]
#: What a time loop returns: ``R``, ``w``, ``tau``, ``R_delayed``, ``w_delayed``, ``delay_integral`` of shape
#: ``(B, S, n, ...)``; ``diverged``, ``diverged_time``, ``orthogonality_error`` of shape ``(B,)``.
LoopResult = dict[str, NDArray[Any]]


class Problem(NamedTuple):
    """The validated runs, flattened to B = prod(batch_shape): what both time loops take
    (:func:`attsync_verify.sim.numpy_loop.integrate`, ``attsync_verify.sim.kernel.integrate``)."""

    params: ControlParams
    R0: FloatArray          # (B, n, 3, 3)
    w0: FloatArray          # (B, n, 3)
    hidx: NDArray[np.int64]  # (B,): -1 rest history, else the row of HR/Hw
    HR: FloatArray          # (H, K, n, 3, 3) tabulated histories on the half-step grid of [-T, 0]
    Hw: FloatArray          # (H, K, n, 3)
    m: int
    dt: float
    N: int
    sample_every: int
    divergence_omega: float
    # per-link delays: steps T_ij / dt per ordered pair (network src/dst order), None for one delay m on every
    # link; with per-link delays m is the largest of them (it sizes the history, the ring and the outputs'
    # delayed values R_delayed, w_delayed, delay_integral, which refer to t - T_max)
    pair_m: NDArray[np.int64] | None = None
