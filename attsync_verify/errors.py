"""Package exceptions: each subclasses :class:`AttsyncError` and a builtin."""

from __future__ import annotations

__all__ = [
    "AttsyncError",
    "ShapeError",
    "NotSO3Error",
    "NotSPDError",
    "GraphError",
    "ConfigError",
    "IntegrationError",
    "MemoryLimitError",
    "StiffnessWarning",
]


class AttsyncError(Exception):
    """Base class of every error raised by attsync-verify."""


class ShapeError(AttsyncError, ValueError):
    """An array has the wrong shape, or contains NaN/inf."""


class NotSO3Error(AttsyncError, ValueError):
    """A matrix that should be a rotation is not orthogonal or has det -1."""


class NotSPDError(AttsyncError, ValueError):
    """A matrix that should be symmetric positive (semi)definite is not."""


class GraphError(AttsyncError, ValueError):
    """A graph is disconnected, directed, self-looped or otherwise invalid."""


class ConfigError(AttsyncError, ValueError):
    """A configuration value (TOML, JSON, CLI flag, keyword) is invalid."""


class IntegrationError(AttsyncError, RuntimeError):
    """The integrator could not proceed.

    Likely causes: a step that is too large for the gains (try a smaller ``dt``),
    gains so large that the closed loop is stiff, or a history function that returns
    invalid rotations.
    """


class MemoryLimitError(AttsyncError, MemoryError):
    """Work too large for the memory limit, refused by a pre-flight estimate before anything
    is allocated. The message names the size and the remedy (a larger sample_dt, a shorter
    t_end, a smaller batch)."""


class StiffnessWarning(RuntimeWarning):
    """The step is beyond RK4's stability limit for the gains: results are unreliable."""
