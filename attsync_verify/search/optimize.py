"""Strategy 2 of the search: an optimizer (scipy's differential evolution) driving an objective."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from ..core import so3
from ..core.network import named_topology
from ..errors import ConfigError
from .runs import BatchResult, Row, RunRow, run_batch
from .space import SearchConfig, batch_dt, family_of

__all__ = ["OBJECTIVES", "OPTIMIZER_STREAM", "OptimizerResult", "optimize_search"]

OBJECTIVES = ("sync", "margin")
#: The optimizer's random stream of a search seed when no ``rng`` is given: ``default_rng([seed,
#: OPTIMIZER_STREAM])`` (``attsync-verify search --strategy optimize --seed S`` reproduces earlier runs).
OPTIMIZER_STREAM = 7919


@dataclass(frozen=True)
class OptimizerResult:
    """One optimization: the best row (by the objective), the objective's best value, the number of runs, the
    generations scipy ran, every row in order, and every run's sample (``specs`` by index, with the arrays:
    :func:`~attsync_verify.search.make_case` needs it)."""

    best: Row
    fun: float
    nfev: int
    generations: int
    results: tuple[Row, ...]
    specs: Mapping[int, dict]

    @property
    def best_spec(self) -> dict:
        """The best run's sample."""
        return self.specs[self.best.index]


def _cone_attitudes(x: NDArray[np.float64], n: int, alpha: float) -> NDArray[np.float64]:
    """Decision vector ``x`` in [-1, 1]^(3n) -> attitudes ``exp(alpha * v_i)`` with ``|v_i| <= 1``."""
    v = x.reshape(n, 3)
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return so3.exp(alpha * v / np.maximum(norm, 1.0))


def _value(r: Row, objective: str) -> float:
    """The objective of one run (minimised); a failed or diverged run scores 1000."""
    if not isinstance(r, RunRow) or r.status != "ok":
        return 1e3
    if objective == "sync":
        return -float(r.sync.max_edge_angle_deg or 0.0) + 1e3 * (not r.assumption.held_throughout)
    return float(r.assumption.min_margin if r.assumption.min_margin is not None else 1e3)


def _rank(r: Row, objective: str) -> float:
    """The key of the best run (largest wins): the largest final edge angle among runs keeping the
    assumption (``sync``), the smallest margin (``margin``)."""
    if not isinstance(r, RunRow) or r.status != "ok":
        return -1.0 if objective == "sync" else -9.0
    if objective == "sync":
        return float(r.sync.max_edge_angle_deg or 0.0) if r.assumption.held_throughout else -1.0
    return -float(r.assumption.min_margin or 0.0)


def optimize_search(config: SearchConfig, graph: str, *, objective: str = "sync", generations: int = 4,
                    population: int = 32, alpha_deg: float = 44.0, w_max: float = 0.5,
                    evaluate: Callable[[dict], BatchResult] | None = None,
                    on_result: Callable[[Row], None] | None = None, first_index: int = 0,
                    rng: np.random.Generator | int | None = None) -> OptimizerResult:
    """Differential evolution over initial attitudes in a cone of half-angle ``alpha_deg``.

    With ``alpha_deg < 45`` every pairwise angle is below 90 degrees at t = 0, so the
    assumption holds initially; initial velocities ``w_i(0)`` in ``[-w_max, w_max]^3`` are
    decision variables too (rest history). Rule gains (``K_D,i = T k_P |N_i| I``, the first
    delay of the config). Each generation is ONE batch (one batched simulate
    call through ``evaluate``, by default :func:`run_batch` in-process).

    Objectives (minimised): ``"sync"``: ``-`` the final window's largest edge angle [deg], plus
    1000 when the assumption failed at some sample (drives toward a run that keeps the
    assumption and does not synchronize: a Theorem 2 counterexample); ``"margin"``: the
    smallest ``lambda_min(R_l^T R_i + R_i^T R_l)`` along the run (drives toward a run whose
    assumption holds at t = 0 and fails later).

    ``rng`` seeds scipy (a Generator, or a seed); None: ``default_rng([config.seed, OPTIMIZER_STREAM])``.
    """
    from scipy.optimize import differential_evolution

    if objective not in OBJECTIVES:
        raise ConfigError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    if not (0 < alpha_deg < 180):
        raise ConfigError(f"alpha_deg must be in (0, 180), got {alpha_deg!r}")
    if not (w_max >= 0 and np.isfinite(w_max)):
        raise ConfigError(f"w_max must be a non-negative number, got {w_max!r}")
    net = named_topology(graph)
    n, alpha, delay = net.n, float(np.radians(alpha_deg)), float(config.delays[0])
    run = evaluate or run_batch
    results: list[Row] = []
    specs: dict[int, dict] = {}

    def func(X: NDArray[np.float64]) -> NDArray[np.float64]:  # X: (dims, S), scipy's vectorized layout
        batch: list[dict] = []
        for s in range(X.shape[1]):
            k = first_index + len(results) + s
            batch.append({"index": k, "graph": graph, "family": family_of(graph), "delay": delay,
                          "init": {"kind": "optimized-cone", "alpha_deg": float(alpha_deg), "objective": objective,
                                   "generation": len(results) // max(1, X.shape[1]), "x": X[:, s].tolist()},
                          "w_scale": float(w_max), "history": "rest", "K_D_factor": 1.0, "gain_group": "rule",
                          "R0": _cone_attitudes(X[:3 * n, s], n, alpha),
                          "w0": w_max * X[3 * n:, s].reshape(n, 3) if w_max > 0 else np.zeros((n, 3))})
        specs.update((sp["index"], sp) for sp in batch)
        out = run({"config": config.as_dict(), "specs": batch, "dt": batch_dt(config, batch)}).results
        vals = []
        for r in out:
            r = replace(r, strategy=f"optimize:{objective}")
            results.append(r)
            if on_result is not None:
                on_result(r)
            vals.append(_value(r, objective))
        return np.asarray(vals, dtype=float)

    dims = 6 * n if w_max > 0 else 3 * n
    popsize = max(1, int(round(population / dims)))
    seed = np.random.default_rng([config.seed, OPTIMIZER_STREAM]) if rng is None else np.random.default_rng(rng)
    res = differential_evolution(func, [(-1.0, 1.0)] * dims, maxiter=generations, popsize=popsize, seed=seed,
                                 polish=False, vectorized=True, updating="deferred", init="latinhypercube", tol=0.0)
    best = max(results, key=lambda r: _rank(r, objective))
    return OptimizerResult(best=best, fun=float(res.fun), nfev=len(results), generations=int(res.nit),
                           results=tuple(results), specs=MappingProxyType(specs))
