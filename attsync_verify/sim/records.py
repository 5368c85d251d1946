"""Plain-data records of simulation results (the JSON seam between computing and rendering)."""

from __future__ import annotations

import numpy as np

from .._version import __version__
from ..core import so3
from ..core.metrics import max_edge_angle, max_omega, sync_error
from .presets import Scenario
from .simulate import Trajectory

__all__ = ["SCHEMA_VERSION", "simulation_record", "record_bytes"]

SCHEMA_VERSION = 1


def simulation_record(scenario: Scenario, traj: Trajectory) -> dict:
    """The ``simulate --json`` document for a single-run trajectory.

    Keys: ``schema_version``, ``version``, ``scenario`` (the resolved inputs), ``status``,
    ``diverged_time``, ``t``, ``sync_error`` (max over edges of |skew_vee(R_j^T R_i)|),
    ``max_edge_angle_deg``, ``max_omega``, ``sk`` (skew_vee(R_i) per sample, shape (S, n, 3)),
    ``orthogonality_error``, ``step_ratio`` (dt times the fastest rate; RK4 is stable below 2.785), ``final``
    (last-sample summary) and ``error_estimate`` (or null).
    """
    net = scenario.system.network
    se = sync_error(traj.R, net)
    ang = np.rad2deg(max_edge_angle(traj.R, net))
    om = max_omega(traj.w)
    last = int(np.flatnonzero(np.isfinite(se))[-1]) if np.any(np.isfinite(se)) else 0
    rec = {
        "schema_version": SCHEMA_VERSION,
        "version": __version__,
        "scenario": scenario.describe(),
        "status": str(traj.status),
        "diverged_time": None if not np.isfinite(traj.diverged_time) else float(traj.diverged_time),
        "t": traj.t,
        "sync_error": se,
        "max_edge_angle_deg": ang,
        "max_omega": om,
        "sk": so3.skew_vee(traj.R),
        "orthogonality_error": float(traj.orthogonality_error),
        "step_ratio": float(traj.step_ratio),
        "final": {"t": float(traj.t[last]), "sync_error": float(se[last]), "max_edge_angle_deg": float(ang[last]),
                  "max_omega": float(om[last])},
        "error_estimate": None if traj.error_estimate is None else
        {k: float(v) for k, v in traj.error_estimate.items()},
    }
    return rec


def record_bytes(*, n: int, edges: int, samples: int, json: bool = False) -> float:
    """Estimated peak bytes of :func:`simulation_record` and the Theorem 2 object of ``simulate``
    for a trajectory with ``samples`` samples (on top of the trajectory itself).

    Per sample: the relative rotations of the edges and their angles (about 13 floats per
    edge), ``skew_vee`` of every attitude and the margin's per-body bounds (about 20 floats
    per body); with ``json``, the text of ``sk`` (3 floats per body, as Python floats in lists
    and as text: about 56 bytes each).

    Parameters
    ----------
    n, edges, samples : int
    json : bool
        whether the record is written as JSON.

    Returns
    -------
    float

    Examples
    --------
    >>> record_bytes(n=6, edges=5, samples=801) < 2e6
    True
    """
    return float(samples) * (edges * 13 * 8 + n * 20 * 8 + (n * 3 * 56 if json else 0))

