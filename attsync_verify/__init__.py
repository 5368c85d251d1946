"""attsync-verify: verification toolkit for Wang & Xie (2011), "On Attitude
Synchronization of Multiple Rigid Bodies with Time Delays" (IFAC World Congress).

Nothing runs at import time; submodules are imported explicitly below. ``verify(scenario)``
(:mod:`attsync_verify.api`) verifies a user's own system and returns a :class:`Report`; it imports
the report machinery only when called. ``stability``, ``margins``, ``certify`` and ``simulate``
(:mod:`attsync_verify.api`) take the same scenarios and return typed results.
"""

from __future__ import annotations

from ._version import __version__
from .api import (
    CertifyResult,
    MarginsResult,
    Report,
    StabilityResult,
    certify,
    margins,
    simulate,
    stability,
    verify,
)
from .core.metrics import edge_angles, max_edge_angle, max_omega, sync_error
from .core.network import Network, named_topology, network_from
from .core.system import PAPER_INERTIA, Gains, System, meets_theorem1, theorem1_K_D, theorem1_margin
from .errors import AttsyncError, ConfigError, GraphError, IntegrationError, NotSO3Error, NotSPDError, ShapeError
from .sim.presets import PRESETS, Scenario, preset
from .sim.simulate import Trajectory

__all__ = [
    "__version__",
    "AttsyncError",
    "ConfigError",
    "GraphError",
    "IntegrationError",
    "NotSO3Error",
    "NotSPDError",
    "ShapeError",
    "Network",
    "named_topology",
    "network_from",
    "System",
    "Gains",
    "PAPER_INERTIA",
    "theorem1_K_D",
    "theorem1_margin",
    "meets_theorem1",
    "simulate",
    "stability",
    "margins",
    "certify",
    "StabilityResult",
    "MarginsResult",
    "CertifyResult",
    "Trajectory",
    "Scenario",
    "PRESETS",
    "preset",
    "sync_error",
    "edge_angles",
    "max_edge_angle",
    "max_omega",
    "verify",
    "Report",
]
