"""Evidence for the convergence half of Theorem 1's proof and for its generic statement: batched runs
on trees with gains meeting the rule, far beyond the paper's own gains, inertia and delay.

``convergence_runs`` (:class:`ConvergenceRuns`): one batched ``simulate`` call per (tree, delay)
group. The sampled slice of Theorem 1's hypothesis space:

- trees: ``path:2``, ``star:4``, the paper's tree (quick); plus ``path:4`` and a random 5-node tree
  ``random:5:0:3`` (default and thorough); delays 0.5, 1, 2 s (quick), plus 4 s (default), plus
  0.25 and 8 s (thorough);
- per run: a random SPD inertia per body (eigenvalues uniform in [3, 40]), ``k_v`` log-uniform in
  [0.5, 10], ``k_P`` uniform in [2, 30], ``P_i`` random SPD (scale log-uniform in [0.5, 8]) and
  ``K_D,i = f T k_P |N_i| I + extra`` with ``f = 1`` (at the rule's boundary) for half the runs, else
  ``f`` uniform in [1, 2] plus a random PSD part; bodies are made heavier where ``dt`` times the
  loop's fastest rate would exceed 0.5 (the explicit integrator's accuracy; the same rule as the
  functional evidence);
- initial attitudes: Haar, a cone of half-angle up to 60 deg, and the hard family "antipodal
  perturbed": an antipodal tree equilibrium (every edge a half turn about a random axis, an exact
  equilibrium that is NOT synchronized) times random rotations of angle 0.05 rad; histories: rest
  with ``w(0) = 0``, rest with ``w(0) ~ N(0, 0.5^2)``, constant velocity with the same ``w(0)``;
- step ``dt = T/20``, samples every ``T/4``, horizon ``100 + 75 T`` seconds (long delays make the
  rule's damping large and convergence slow), limits measured over the final ``max(10, 2T)`` s.

Each run is summarised by :func:`~attsync_verify.analysis.convergence.chain_quantities` (the
bounds and limits of the argument after (20)) and stored with a replayable description.
:func:`below_rule_runs` builds the same evidence for a deliberately wrong closed loop (the paper's
first simulation, ``K_D,i = 0``, from near synchronization): the mutant the checks must reject.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis.convergence import chain_quantities
from ...analysis.lemmas import antipodal_tree_equilibrium
from ...core import so3
from ...core.network import named_topology
from ...core.system import PAPER_INERTIA, System
from ...sim.simulate import simulate
from ...errors import ConfigError
from ..budget import Budget
from .base import EvidenceKind, freeze
from .functional import random_spd, stiffness_rates
from .searches import case_system

__all__ = ["ConvergenceRuns", "LEVELS", "INITS", "HISTORIES", "SPACE", "convergence_runs", "below_rule_runs",
           "run_case", "horizon", "KINDS"]

LEVELS = {
    "quick": dict(graphs=("path:2", "star:4", "paper-tree"), delays=(0.5, 1.0, 2.0), B=4),
    "default": dict(graphs=("path:2", "path:4", "star:4", "random:5:0:3", "paper-tree"), delays=(0.5, 1.0, 2.0, 4.0),
                    B=4),
    "thorough": dict(graphs=("path:2", "path:4", "star:4", "star:6", "random:5:0:3", "random:6:0:5", "paper-tree"),
                     delays=(0.25, 0.5, 1.0, 2.0, 4.0, 8.0), B=12),
}
INITS = ("haar", "cone", "antipodal-perturbed")
HISTORIES = ("rest0", "rest", "constant-velocity")
M_STEPS = 20           # dt = T / 20
SAMPLE_EVERY = 5       # samples every T / 4
SPACE = ("trees {graphs}; delays {delays} s; random SPD inertias (eigenvalues 3-40); k_v in [0.5, 10], k_P in "
         "[2, 30], P_i SPD (scale 0.5-8), K_D,i = f T k_P |N_i| I (+ PSD), f = 1 or in [1, 2]; initial attitudes "
         "Haar / cone / perturbed antipodal equilibria; rest (w(0) = 0 or not) and constant-velocity histories; "
         "horizon 100 + 75 T s")


def horizon(delay: float) -> float:
    """The run length for a delay: ``100 + 75 T`` seconds, rounded up to a multiple of the sampling interval."""
    sample_dt = SAMPLE_EVERY * delay / M_STEPS
    return float(np.ceil((100.0 + 75.0 * delay) / sample_dt) * sample_dt)


def window(delay: float) -> float:
    return max(10.0, 2.0 * delay)


def _system(rng: np.random.Generator, net, delay: float, dt: float) -> System:
    k_v = float(np.exp(rng.uniform(np.log(0.5), np.log(10.0))))
    k_P = float(rng.uniform(2.0, 30.0))
    p = float(np.exp(rng.uniform(np.log(0.5), np.log(8.0))))
    P = [random_spd(rng, 0.2 * p, p) for _ in range(net.n)]
    c = delay * k_P * net.degrees.astype(float)
    if rng.uniform() < 0.5:
        K_D = [ci * np.eye(3) for ci in c]                     # at the rule's boundary
    else:
        f = rng.uniform(1.0, 2.0)
        K_D = [f * ci * np.eye(3) + rng.uniform(0.0, 0.5) * random_spd(rng, 0.0, ci) for ci in c]
    H = np.stack([random_spd(rng, 3.0, 40.0) for _ in range(net.n)])
    sysm = System.build(net, inertia=H, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    lam_d, lam_s = stiffness_rates(sysm)
    limit = 0.5 / dt
    scale = max(1.0, lam_d / limit, (lam_s / limit) ** 2)
    if scale > 1.0:
        sysm = System.build(net, inertia=scale * H, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    return sysm


def _initial(rng: np.random.Generator, net, init: str) -> np.ndarray:
    if init == "haar":
        return so3.random_rotations(rng, (net.n,))
    if init == "cone":
        v = rng.normal(size=(net.n, 3))
        v *= (rng.uniform(0.0, np.radians(60.0), size=(net.n, 1)) / np.linalg.norm(v, axis=-1, keepdims=True))
        return so3.random_rotations(rng, ()) @ so3.exp(v)
    axes = rng.normal(size=(net.n_edges, 3))
    R = antipodal_tree_equilibrium(net, so3.random_rotations(rng, ()), [True] * net.n_edges, axes)
    v = rng.normal(size=(net.n, 3))
    return R @ so3.exp(0.05 * v / np.linalg.norm(v, axis=-1, keepdims=True))


@dataclass(frozen=True, eq=False)
class ConvergenceRuns:
    """Runs on trees with their chain quantities.

    ``rule``: "meets" (gains meeting Theorem 1's rule) or "below" (the mutant); ``runs``: one plain
    dict per run with ``case`` (a replayable description), ``status`` and ``q`` (the output of
    :func:`~attsync_verify.analysis.convergence.chain_quantities`); ``space``: the sampled slice.
    """

    rule: str
    level: str
    seed: int
    space: str
    runs: tuple

    def meets(self) -> list:
        return [r for r in self.runs if r["status"] == "ok"]


def _case(graph: str, sysm: System, R0, w0, history: str, init: str, dt: float, t_end: float, sample_dt: float) -> dict:
    return {"kind": "convergence-run", "graph": graph, "system": sysm.describe(), "R0": np.asarray(R0).tolist(),
            "w0": np.asarray(w0).tolist(), "history": history, "init": init, "dt": dt, "t_end": t_end,
            "sample_dt": sample_dt}


def _summaries(graph, systems, R0, w0, kinds, inits, delay, dt, t_end, sample_dt, *, dt_factor: int = 1):
    hist = ["rest" if k.startswith("rest") else k for k in kinds]
    traj = simulate(list(systems), np.asarray(R0), np.asarray(w0), history=hist, dt=dt / dt_factor, t_end=t_end,
                    sample_dt=sample_dt)
    q = chain_quantities(traj, hist, window=window(delay))
    out = []
    for b in range(len(systems)):
        out.append({"case": _case(graph, systems[b], R0[b], w0[b], hist[b], inits[b], dt, t_end, sample_dt),
                    "history_kind": kinds[b], "status": traj.status[b], "q": q[b], "graph": graph, "delay": delay})
    return out


def convergence_runs(budget: Budget, progress=None) -> ConvergenceRuns:
    """The evidence ``convergence_runs`` (see the module docstring)."""
    cfg = LEVELS[budget.level]
    rng = np.random.default_rng([budget.seed, 12, 1])
    runs = []
    groups = [(g, d) for g in cfg["graphs"] for d in cfg["delays"]]
    for k, (graph, delay) in enumerate(groups):
        net = named_topology(graph)
        dt = delay / M_STEPS
        sample_dt = SAMPLE_EVERY * dt
        t_end = horizon(delay)
        systems, R0, w0, kinds, inits = [], [], [], [], []
        for b in range(cfg["B"]):
            kind = HISTORIES[b % len(HISTORIES)]
            init = INITS[(b + k) % len(INITS)]
            systems.append(_system(rng, net, delay, dt))
            R0.append(_initial(rng, net, init))
            w0.append(np.zeros((net.n, 3)) if kind == "rest0" else 0.5 * rng.normal(size=(net.n, 3)))
            kinds.append(kind)
            inits.append(init)
        runs += _summaries(graph, systems, np.stack(R0), np.stack(w0), kinds, inits, delay, dt, t_end, sample_dt)
        if progress is not None:
            progress((k + 1) / len(groups))
    space = SPACE.format(graphs=", ".join(cfg["graphs"]), delays=", ".join(f"{d:g}" for d in cfg["delays"]))
    return ConvergenceRuns(rule="meets", level=budget.level, seed=budget.seed, space=space, runs=freeze(runs))


def below_rule_runs(budget: Budget) -> ConvergenceRuns:
    """A MUTANT of the evidence: the paper's first simulation (tree, H, k_v = 5, k_P = 20, P_i = 5 I,
    K_D,i = 0, T = 1) from near synchronization (attitudes within 0.05 rad), rest history, w(0) = 0:
    the gains miss Theorem 1's rule and synchronization is unstable."""
    rng = np.random.default_rng([budget.seed, 12, 2])
    net = named_topology("paper-tree")
    sysm = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    B = 2
    v = rng.normal(size=(B, net.n, 3))
    R0 = so3.exp(0.05 * v / np.linalg.norm(v, axis=-1, keepdims=True))
    runs = _summaries("paper-tree", [sysm] * B, R0, np.zeros((B, net.n, 3)), ["rest0"] * B, ["near-sync"] * B, 1.0,
                      0.05, 80.0, 0.25)
    return ConvergenceRuns(rule="below", level=budget.level, seed=budget.seed,
                           space="paper-sim1 gains (K_D,i = 0, below the rule), T = 1, near synchronization",
                           runs=freeze(runs))


def run_case(case: dict, *, dt_factor: int = 1) -> dict:
    """Re-run a saved ``convergence-run`` case at ``dt / dt_factor`` (same samples) and return its chain
    quantities (:func:`~attsync_verify.analysis.convergence.chain_quantities`) and status."""
    try:
        sysm = case_system(case)
        R0 = so3.validate_rotations(np.asarray(case["R0"], dtype=float), "case R0")
        w0 = so3.validate_vectors(np.asarray(case["w0"], dtype=float), "case w0")
        hist, dt, t_end, sample_dt = case["history"], float(case["dt"]), float(case["t_end"]), float(case["sample_dt"])
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"convergence-run case: missing or malformed field {exc}") from None
    traj = simulate([sysm], R0[None], w0[None], history=[hist], dt=dt / dt_factor, t_end=t_end, sample_dt=sample_dt)
    return {"status": traj.status[0], "q": chain_quantities(traj, [hist], window=window(sysm.delay))[0]}


def compute_convergence_runs(budget: Budget, progress) -> ConvergenceRuns:
    return convergence_runs(budget, progress)


KINDS = (
    EvidenceKind("convergence_runs", compute_convergence_runs,
                 title="runs on trees with rule gains (random inertias, gains, delays): the convergence argument", cost=1.0),
)
