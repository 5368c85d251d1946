"""The paper's simulation presets (PAPER.md, simulation section).

Initial attitudes: the paper gives none. The presets use a fixed set of rotation
vectors, generated once by ``numpy.random.default_rng(2011)``: six Haar-uniform axes
(normalised Gaussian 3-vectors) with angles 20, 40, 60, 80, 100, 120 degrees, rounded to
six decimals and written out below so that they never depend on a numpy version.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core import so3
from ..core.network import named_topology
from ..core.system import System, paper_system
from ..errors import ConfigError

__all__ = ["Scenario", "PRESETS", "preset", "PAPER_ROTATION_VECTORS"]

#: Rotation vectors (radians) of the six bodies at t = 0 in the paper presets.
PAPER_ROTATION_VECTORS = np.array([
    [-0.20063, -0.008967, 0.285507],
    [-0.650807, -0.221335, 0.121856],
    [-0.975351, -0.303072, 0.231215],
    [1.008442, 0.678177, -0.687511],
    [-0.515083, -1.524737, 0.675308],
    [1.244544, 1.058904, 1.310085],
])


@dataclass(frozen=True, eq=False)
class Scenario:
    """One fully resolved simulation scenario; ``allow_long`` is a scenario file's
    ``[integration] allow_long = true``, the file's ``--yes`` (a run estimated above the long-run
    limit goes ahead)."""

    name: str
    system: System
    R0: np.ndarray
    w0: np.ndarray
    history: str
    dt: float
    t_end: float
    sample_dt: float
    allow_long: bool = False

    def describe(self) -> dict:
        d = {"name": self.name, **self.system.describe()}
        d["initial"] = {
            "rotation_vectors": so3.log(self.R0).tolist(),
            "omega": self.w0.tolist(),
            "history": self.history,
        }
        d["integration"] = {"dt": self.dt, "t_end": self.t_end, "sample_dt": self.sample_dt}
        return d


def _paper(name: str, K_D) -> Scenario:
    net = named_topology("paper-tree")
    system = paper_system(net, K_D=K_D)
    return Scenario(name=name, system=system, R0=so3.exp(PAPER_ROTATION_VECTORS), w0=np.zeros((6, 3)),
                    history="rest", dt=0.01, t_end=80.0, sample_dt=0.1)


PRESETS = {
    "paper-sim1": lambda: _paper("paper-sim1", 0.0),
    "paper-sim2": lambda: _paper("paper-sim2", "theorem1"),
}


def preset(name: str) -> Scenario:
    """``paper-sim1`` (K_D,i = 0) or ``paper-sim2`` (K_D,i = T k_P |N_i| I)."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ConfigError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None
