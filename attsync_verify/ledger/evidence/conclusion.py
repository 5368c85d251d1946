"""Evidence for the paper's conclusion (Sec. 5): stability under the rule and "any bounded known
constant delay", at delays up to 20 s (``long_delays``).

- *local*: the rightmost characteristic roots of the linearization about synchronization
  (:func:`attsync_verify.analysis.stability.rightmost_roots`: collocation plus Newton refinement, the
  three zero roots of the common rotation excluded), with the paper's gains and
  ``K_D,i = T k_P |N_i| I`` on the paper's tree, ``path:2`` and ``ring:5``, at every delay of the level;
  the error estimate of the rightmost root is the distance between its collocation estimate and its
  Newton-refined value (at least 1e-12 relative), with the refined root's ``sigma_min``;
- *nonlinear*: the paper's tree with the same gains from seeded Haar attitudes (rest history,
  ``w(0) = 0``), horizon ``100 + 80 T`` s, step ``dt <= 0.02`` dividing T; the largest pair angle over
  the final ``max(10, 2 T)`` s and the largest ``|w_i|`` over the run.

Delays (the table :data:`SIZES`): quick 1, 5, 20 s (nonlinear: 1, 20, one run each); default 0.1, 0.5, 1, 2,
5, 10, 20 s (nonlinear: 0.5, 1, 5, 20, two runs each); thorough more. The Haar attitudes come from the
stream ``budget.rng("long_delays")``. ``design_delay`` (a MUTANT): the gains are designed by the rule for
that delay while the actual delay varies, i.e. the delay is not known.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...analysis.stability import rightmost_roots
from ...core import so3
from ...core.metrics import max_omega
from ...core.network import named_topology
from ...core.system import PAPER_K_P, System, paper_system, theorem1_K_D
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, freeze

__all__ = ["LongDelays", "RootRow", "DelayRun", "LongDelaySizes", "SIZES", "TOPOLOGIES", "long_delays", "rule_system",
           "KINDS"]

TOPOLOGIES = ("paper-tree", "path:2", "ring:5")


@dataclass(frozen=True)
class LongDelaySizes:
    """The work of one budget level: the delays [s] of the roots (on every topology), the delays of the
    nonlinear runs (on the paper's tree) and the runs per delay."""

    roots: tuple[float, ...]
    runs: tuple[float, ...]
    batch: int


#: Work per budget level (:meth:`Budget.pick`).
SIZES: Mapping[str, LongDelaySizes] = {
    "quick": LongDelaySizes(roots=(1.0, 5.0, 20.0), runs=(1.0, 20.0), batch=1),
    "default": LongDelaySizes(roots=(0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0), runs=(0.5, 1.0, 5.0, 20.0), batch=2),
    "thorough": LongDelaySizes(roots=(0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0),
                               runs=(0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0), batch=6),
}


def rule_system(topology: str, delay: float, *, design_delay: float | None = None) -> System:
    """The paper's gains (H, k_v = 5, k_P = 20, P_i = 5 I) with ``K_D,i = T_d k_P |N_i| I``, ``T_d`` the
    actual delay (or ``design_delay``: a MUTANT, the delay the gains were designed for)."""
    net = named_topology(topology)
    KD = theorem1_K_D(net, k_P=PAPER_K_P, delay=delay if design_delay is None else design_delay)
    return paper_system(net, K_D=KD, delay=delay)


@dataclass(frozen=True)
class RootRow:
    """The rightmost characteristic roots at one (topology, delay): the spectral ``abscissa`` (zero roots
    excluded), its error estimate (collocation vs Newton-refined root, at least 1e-12 relative) and
    ``sigma_min`` of the refined root, the collocation ``order``, whether Newton ``converged``, the
    ``rightmost`` roots as (re, im), and the count and simplicity of the zero roots."""

    topology: str
    delay: float
    abscissa: float
    error_estimate: float
    sigma_min: float
    order: int
    converged: bool
    rightmost: tuple[tuple[float, float], ...]
    zero_roots: int
    zero_roots_simple: bool

    def as_json(self) -> dict[str, Any]:
        return {"topology": self.topology, "delay": self.delay, "abscissa": self.abscissa,
                "error_estimate": self.error_estimate, "sigma_min": self.sigma_min, "order": self.order,
                "converged": self.converged, "rightmost": [list(r) for r in self.rightmost],
                "zero_roots": self.zero_roots, "zero_roots_simple": self.zero_roots_simple}


@dataclass(frozen=True, eq=False)
class DelayRun:
    """One nonlinear run on the paper's tree: delay, step, horizon, status, the largest pair angle at t = 0
    and over the final ``max(10, 2 T)`` s [deg], the largest ``|w_i|`` over the run, and ``R0``."""

    delay: float
    dt: float
    t_end: float
    status: str
    initial_pair_angle_deg: float
    final_window_max_pair_angle_deg: float
    max_omega: float
    R0: np.ndarray

    def as_json(self, *, with_R0: bool = True) -> dict[str, Any]:
        return {"delay": self.delay, "dt": self.dt, "t_end": self.t_end, "status": self.status,
                "initial_pair_angle_deg": self.initial_pair_angle_deg,
                "final_window_max_pair_angle_deg": self.final_window_max_pair_angle_deg, "max_omega": self.max_omega,
                "R0": self.R0.tolist() if with_R0 else None}


@dataclass(frozen=True, eq=False)
class LongDelays:
    """``roots``: one :class:`RootRow` per (topology, delay); ``runs``: one :class:`DelayRun` per nonlinear
    run; ``design_delay``: None for the paper's rule, a number for the mutant."""

    roots: tuple[RootRow, ...]
    runs: tuple[DelayRun, ...]
    design_delay: float | None
    level: str


def _step(delay: float) -> float:
    m = max(20, int(np.ceil(delay / 0.02 - 1e-9)))
    return delay / m


def _root_row(topology: str, delay: float, design_delay: float | None) -> RootRow:
    rs = rightmost_roots(rule_system(topology, delay, design_delay=design_delay), count=3)
    # the refined root's accuracy: Newton converged with a relative smallest singular value of
    # Delta(s) at rounding level; the collocation estimate it started from is within |s - s_coll|
    k0 = int(np.argmax([r.real for r in rs.roots]))
    err = max(abs(rs.roots[k0] - rs.collocation[k0]), 1e-12 * max(1.0, abs(rs.roots[k0])))
    return RootRow(topology=topology, delay=delay, abscissa=rs.abscissa, error_estimate=float(err),
                   sigma_min=float(rs.sigma_min[k0]), order=rs.order, converged=rs.converged,
                   rightmost=tuple((r.real, r.imag) for r in rs.roots), zero_roots=rs.zero_roots["count"],
                   zero_roots_simple=rs.zero_roots["algebraically_simple"])


def long_delays(budget: Budget, progress: Callable[[float], None] | None = None, *,
                design_delay: float | None = None) -> LongDelays:
    """The evidence ``long_delays`` (see the module docstring); ``design_delay`` builds the MUTANT."""
    cfg = budget.pick(SIZES)
    roots = []
    jobs = [(t, d) for t in TOPOLOGIES for d in cfg.roots]
    for k, (topo, d) in enumerate(jobs):
        roots.append(_root_row(topo, d, design_delay))
        if progress is not None:
            progress(0.3 * (k + 1) / len(jobs))
    runs = []
    rng = budget.rng("long_delays")
    for k, d in enumerate(cfg.runs):
        sysm = rule_system("paper-tree", d, design_delay=design_delay)
        net = sysm.network
        B = cfg.batch
        R0 = so3.random_rotations(rng, (B, net.n))
        dt = _step(d)
        every = max(1, int(round(1.0 / dt)))
        sample_dt = every * dt
        t_end = float(np.ceil((100.0 + 80.0 * d) / sample_dt) * sample_dt)
        tr = simulate([sysm] * B, R0, np.zeros((B, net.n, 3)), dt=dt, t_end=t_end, sample_dt=sample_dt)
        window = max(10.0, 2.0 * d)
        tail = tr.t >= tr.t[-1] - window - 1e-9
        iu = np.triu_indices(net.n, 1)
        for b in range(B):
            Rp = np.swapaxes(tr.R[b][:, iu[1]], -1, -2) @ tr.R[b][:, iu[0]]
            ang = np.degrees(so3.angle(Rp)).max(-1)
            runs.append(DelayRun(delay=d, dt=dt, t_end=t_end, status=str(tr.status[b]),
                                 initial_pair_angle_deg=float(ang[0]),
                                 final_window_max_pair_angle_deg=float(ang[tail].max()),
                                 max_omega=float(np.nanmax(max_omega(tr.w[b]))), R0=freeze(R0[b])))
        if progress is not None:
            progress(0.3 + 0.7 * (k + 1) / len(cfg.runs))
    return LongDelays(roots=tuple(roots), runs=tuple(runs), design_delay=design_delay, level=budget.level)


def compute_long_delays(budget: Budget, progress: Callable[[float], None] | None) -> LongDelays:
    return long_delays(budget, progress)


KINDS = (EvidenceKind("long_delays", compute_long_delays,
                      title="characteristic roots and nonlinear runs under the rule at delays up to 20 s", cost=1.5),)
