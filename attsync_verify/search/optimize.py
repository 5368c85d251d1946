"""Strategy 2 of the search: an optimizer (scipy's differential evolution) driving an objective."""

from __future__ import annotations

import numpy as np

from ..core import so3
from ..core.network import named_topology
from ..errors import ConfigError
from .runs import run_batch
from .space import SearchConfig, batch_dt, family_of

__all__ = ["OBJECTIVES", "optimize_search"]

OBJECTIVES = ("sync", "margin")


def _cone_attitudes(x: np.ndarray, n: int, alpha: float) -> np.ndarray:
    """Decision vector ``x`` in [-1, 1]^(3n) -> attitudes ``exp(alpha * v_i)`` with ``|v_i| <= 1``."""
    v = x.reshape(n, 3)
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return so3.exp(alpha * v / np.maximum(norm, 1.0))


def optimize_search(config: SearchConfig, graph: str, *, objective: str = "sync", generations: int = 4,
                    population: int = 32, alpha_deg: float = 44.0, w_max: float = 0.5, evaluate=None,
                    on_result=None, first_index: int = 0) -> dict:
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

    Returns ``{"best": result line, "fun", "nfev", "generations", "results": [lines]}``.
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
    evaluate = evaluate or run_batch
    results: list[dict] = []

    def func(X: np.ndarray) -> np.ndarray:  # X: (dims, S), scipy's vectorized layout
        specs = []
        for s in range(X.shape[1]):
            k = first_index + len(results) + s
            specs.append({"index": k, "graph": graph, "family": family_of(graph), "delay": delay,
                          "init": {"kind": "optimized-cone", "alpha_deg": float(alpha_deg), "objective": objective,
                                   "generation": len(results) // max(1, X.shape[1]), "x": X[:, s].tolist()},
                          "w_scale": float(w_max), "history": "rest", "K_D_factor": 1.0, "gain_group": "rule",
                          "R0": _cone_attitudes(X[:3 * n, s], n, alpha),
                          "w0": w_max * X[3 * n:, s].reshape(n, 3) if w_max > 0 else np.zeros((n, 3))})
        out = evaluate({"config": config.as_dict(), "specs": specs, "dt": batch_dt(config, specs)})["results"]
        vals = []
        for r in out:
            r["strategy"] = f"optimize:{objective}"
            results.append(r)
            if on_result is not None:
                on_result(r)
            if r.get("status") != "ok":
                vals.append(1e3)
            elif objective == "sync":
                vals.append(-r["sync"]["max_edge_angle_deg"] + 1e3 * (not r["assumption"]["held_throughout"]))
            else:
                vals.append(r["assumption"]["min_margin"])
        return np.asarray(vals, dtype=float)

    dims = 6 * n if w_max > 0 else 3 * n
    popsize = max(1, int(round(population / dims)))
    res = differential_evolution(func, [(-1.0, 1.0)] * dims, maxiter=generations, popsize=popsize,
                                 seed=np.random.default_rng([config.seed, 7919]), polish=False, vectorized=True,
                                 updating="deferred", init="latinhypercube", tol=0.0)
    key = (lambda r: r["sync"]["max_edge_angle_deg"] if r.get("status") == "ok" and
           r["assumption"]["held_throughout"] else -1.0) if objective == "sync" else \
        (lambda r: -r["assumption"]["min_margin"] if r.get("status") == "ok" else -9.0)
    best = max(results, key=key)
    return {"best": best, "fun": float(res.fun), "nfev": len(results), "generations": int(res.nit),
            "results": results}
