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

Delays: quick 1, 5, 20 s (nonlinear: 1, 20, one run each); default 0.1, 0.5, 1, 2, 5, 10, 20 s
(nonlinear: 0.5, 1, 5, 20, two runs each); thorough more. ``design_delay`` (a MUTANT for the tests): the gains are designed
by the rule for that delay while the actual delay varies, i.e. the delay is not known.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis.stability import rightmost_roots
from ...core import so3
from ...core.metrics import max_omega
from ...core.network import named_topology
from ...core.system import PAPER_INERTIA, System, theorem1_K_D
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, freeze

__all__ = ["LongDelays", "LEVELS", "TOPOLOGIES", "long_delays", "rule_system", "KINDS"]

TOPOLOGIES = ("paper-tree", "path:2", "ring:5")
LEVELS = {"quick": dict(roots=(1.0, 5.0, 20.0), runs=(1.0, 20.0), B=1),
          "default": dict(roots=(0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0), runs=(0.5, 1.0, 5.0, 20.0), B=2),
          "thorough": dict(roots=(0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0),
                           runs=(0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0), B=6)}


def rule_system(topology: str, delay: float, *, design_delay: float | None = None) -> System:
    """The paper's gains (H, k_v = 5, k_P = 20, P_i = 5 I) with ``K_D,i = T_d k_P |N_i| I``, ``T_d`` the
    actual delay (or ``design_delay``: a MUTANT, the delay the gains were designed for)."""
    net = named_topology(topology)
    KD = theorem1_K_D(net, k_P=20.0, delay=delay if design_delay is None else design_delay)
    return System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D=KD, delay=delay)


@dataclass(frozen=True)
class LongDelays:
    """``roots``: one dict per (topology, delay) with the abscissa, the rightmost roots, the error
    estimate and the zero-root check; ``runs``: one dict per nonlinear run; ``design_delay``: None for
    the paper's rule, a number for the mutant."""

    roots: tuple
    runs: tuple
    design_delay: float | None
    level: str


def _step(delay: float) -> float:
    m = max(20, int(np.ceil(delay / 0.02 - 1e-9)))
    return delay / m


def long_delays(budget: Budget, progress=None, *, design_delay: float | None = None) -> LongDelays:
    cfg = LEVELS[budget.level]
    roots = []
    jobs = [(t, d) for t in TOPOLOGIES for d in cfg["roots"]]
    for k, (topo, d) in enumerate(jobs):
        sysm = rule_system(topo, d, design_delay=design_delay)
        rs = rightmost_roots(sysm, count=3)
        # the refined root's accuracy: Newton converged with a relative smallest singular value of
        # Delta(s) at rounding level; the collocation estimate it started from is within |s - s_coll|
        k0 = int(np.argmax([r.real for r in rs.roots]))
        err = max(abs(rs.roots[k0] - rs.collocation[k0]), 1e-12 * max(1.0, abs(rs.roots[k0])))
        roots.append({"topology": topo, "delay": d, "abscissa": rs.abscissa, "error_estimate": float(err),
                      "sigma_min": float(rs.sigma_min[k0]),
                      "order": rs.order, "converged": rs.converged,
                      "rightmost": [[r.real, r.imag] for r in rs.roots], "zero_roots": rs.zero_roots["count"],
                      "zero_roots_simple": rs.zero_roots["algebraically_simple"]})
        if progress is not None:
            progress(0.3 * (k + 1) / len(jobs))
    runs = []
    rng = np.random.default_rng([budget.seed, 20, 1])
    for k, d in enumerate(cfg["runs"]):
        sysm = rule_system("paper-tree", d, design_delay=design_delay)
        net = sysm.network
        B = cfg["B"]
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
            runs.append({"delay": d, "dt": dt, "t_end": t_end, "status": tr.status[b],
                         "initial_pair_angle_deg": float(ang[0]), "final_window_max_pair_angle_deg": float(ang[tail].max()),
                         "max_omega": float(np.nanmax(max_omega(tr.w[b]))), "R0": R0[b].tolist()})
        if progress is not None:
            progress(0.3 + 0.7 * (k + 1) / len(cfg["runs"]))
    return LongDelays(roots=freeze(roots), runs=freeze(runs), design_delay=design_delay, level=budget.level)


def compute_long_delays(budget: Budget, progress) -> LongDelays:
    return long_delays(budget, progress)


KINDS = (EvidenceKind("long_delays", compute_long_delays,
                      title="characteristic roots and nonlinear runs under the rule at delays up to 20 s", cost=1.5),)
