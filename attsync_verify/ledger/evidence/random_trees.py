"""Evidence for ``theorem1.generic``: i.i.d. runs on uniformly random labelled trees with gains meeting
Theorem 1's rule, ``theorem1_random_trees`` (:class:`~.convergence.ConvergenceRuns`).

Each run is ONE independent draw from the distribution :data:`SPACE` (stream
``budget.rng("theorem1_random_trees")``, drawn in run order):

- the number of nodes ``n`` uniform in ``3..12``, then a uniformly random labelled tree on ``n`` nodes
  (a uniform Pruefer sequence: :func:`~attsync_verify.search.space.random_tree`);
- the delay ``T`` uniform in ``[0.1, 4]`` s;
- the system of :func:`~.convergence.rule_system`: random SPD inertias (eigenvalues uniform in [3, 40]),
  ``k_v`` log-uniform in [0.5, 10], ``k_P`` uniform in [2, 30], ``P_i`` random SPD, and
  ``K_D,i = f T k_P |N_i| I`` (``f = 1``, at the rule's boundary, with probability 1/2, else ``f`` uniform
  in [1, 2] plus a random PSD part); bodies made heavier where ``dt`` times the loop's fastest rate would
  exceed 0.5 (the integrator's accuracy at ``dt = T/20``);
- the initial family uniform over Haar / cone (half-angle up to 60 deg) / perturbed antipodal equilibria (an
  exact unsynchronized tree equilibrium times rotations of 0.05 rad: the hard family), and the history
  uniform over rest with ``w(0) = 0`` / rest with ``w(0) ~ N(0, 0.5^2)`` / constant velocity.

Each run is simulated and summarised as the runs of ``convergence_runs`` are (horizon ``100 + 75 T`` s,
extended by the decay time of the linearization when not settled: :func:`~.convergence.extend_unsettled`),
so a saved run is a ``convergence-run`` case that ``attsync-verify replay`` re-runs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from ...search.space import random_tree
from ..budget import Budget
from .base import EvidenceKind
from .convergence import (
    HISTORIES,
    INITS,
    M_STEPS,
    SAMPLE_EVERY,
    ConvergenceRun,
    ConvergenceRuns,
    horizon,
    initial_attitudes,
    rule_system,
    run_group,
)

__all__ = ["SIZES", "SPACE", "NODES", "DELAYS", "random_tree_runs", "KINDS"]

#: runs per budget level (:meth:`Budget.pick`)
SIZES: Mapping[str, int] = {"quick": 30, "default": 200, "thorough": 1000}
#: the node counts (inclusive) and the delay range [s]
NODES = (3, 12)
DELAYS = (0.1, 4.0)
SPACE = ("i.i.d. draws: n uniform in 3..12, a uniformly random labelled tree on n nodes (uniform Pruefer "
         "sequence), T uniform in [0.1, 4] s; random SPD inertias (eigenvalues 3-40, scaled up where dt = T/20 "
         "needs it), k_v log-uniform in [0.5, 10], k_P uniform in [2, 30], P_i SPD (scale 0.5-8), "
         "K_D,i = f T k_P |N_i| I (+ PSD), f = 1 (p = 1/2) or uniform in [1, 2]; initial attitudes uniform over "
         "Haar / cone (up to 60 deg) / perturbed antipodal equilibria (0.05 rad); history uniform over rest "
         "(w(0) = 0), rest (w(0) ~ N(0, 0.5^2)), constant velocity; horizon 100 + 75 T s, extended by the "
         "linearization's decay time (at most 10x) when not settled")


def random_tree_runs(budget: Budget, progress: Callable[[float], None] | None = None, *,
                     runs: int | None = None) -> ConvergenceRuns:
    """The evidence ``theorem1_random_trees`` (see the module docstring): ``runs`` draws (default: the level's
    :data:`SIZES`; the first ``k`` draws of a stream are the same for every ``runs >= k``)."""
    N = budget.pick(SIZES) if runs is None else int(runs)
    rng = budget.rng("theorem1_random_trees")
    out: list[ConvergenceRun] = []
    for k in range(N):
        n = int(rng.integers(NODES[0], NODES[1] + 1))
        net = random_tree(rng, n)
        delay = float(rng.uniform(*DELAYS))
        dt = delay / M_STEPS
        sysm = rule_system(rng, net, delay, dt)
        init = INITS[int(rng.integers(len(INITS)))]
        kind = HISTORIES[int(rng.integers(len(HISTORIES)))]
        R0 = initial_attitudes(rng, net, init)
        w0 = np.zeros((n, 3)) if kind == "rest0" else 0.5 * rng.normal(size=(n, 3))
        out += run_group(net.name, [sysm], R0[None], w0[None], [kind], [init], delay, dt, horizon(delay),
                          SAMPLE_EVERY * dt)
        if progress is not None:
            progress((k + 1) / N)
    return ConvergenceRuns(rule="meets", level=budget.level, seed=budget.seed, space=SPACE, runs=tuple(out))


def compute_random_tree_runs(budget: Budget, progress: Callable[[float], None] | None) -> ConvergenceRuns:
    return random_tree_runs(budget, progress)


KINDS = (
    EvidenceKind("theorem1_random_trees", compute_random_tree_runs,
                 title="i.i.d. runs on uniformly random labelled trees (3-12 nodes) with rule gains, delays 0.1-4 s",
                 cost=2.0),
)
