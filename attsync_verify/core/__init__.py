"""The model (left end of the pipeline): SO(3) math (:mod:`.so3`), networks (:mod:`.network`),
systems with their gains and Theorem 1's rule (:mod:`.system`), the control law (6) and the
dynamics (2) (:mod:`.control`), and synchronization metrics (:mod:`.metrics`).

Modules are imported explicitly (``from attsync_verify.core import so3``); nothing runs at import.
"""

__all__ = ["so3", "network", "system", "control", "metrics"]
