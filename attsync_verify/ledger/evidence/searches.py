"""Evidence for Theorems 1 and 2: the bounded counterexample searches (:mod:`attsync_verify.search`).

Four named searches, each ONE in-process search (one batched simulate call per graph and batch),
shared by the claims ``theorem1``, ``theorem2``, ``theorem2.without_assumption`` and the report's
Theorem 2 section:

- ``search_trees``: trees with Theorem 1's gains (the control group of Theorem 1);
- ``search_cyclic``: rings, a wheel, a complete graph, a random cyclic graph (with a 15% control
  group below the rule);
- ``search_assumption``: cyclic graphs from cones (the assumption holds at t = 0 below 45 deg);
- ``search_rings``: rings from Haar and perturbed twisted states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.network import named_topology, network_from
from ...core.system import System
from ...errors import ConfigError, GraphError
from ...search import SearchConfig, run_search
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze

__all__ = ["SEARCHES", "BoundedSearch", "search_config", "bounded_search", "case_system", "KINDS"]

#: name -> (fixed fields, per-level (samples, t_end)).
SEARCHES = {
    "trees": ({"graphs": ("paper-tree", "path:6", "star:6", "random:7:0"), "below_rule_fraction": 0.0},
              {"quick": (8, 100.0), "default": (48, 150.0), "thorough": (400, 200.0)}),
    "cyclic": ({"graphs": ("ring:5", "ring:8", "wheel:6", "complete:5", "random:8:2")},
               {"quick": (10, 60.0), "default": (150, 150.0), "thorough": (1000, 200.0)}),
    "assumption": ({"graphs": ("ring:6", "wheel:6", "complete:5", "random:8:2"), "below_rule_fraction": 0.0,
                    "inits": ("cone", "cone-perturbed")},
                   {"quick": (8, 60.0), "default": (96, 150.0), "thorough": (800, 200.0)}),
    "rings": ({"graphs": ("ring:5", "ring:6", "ring:7"), "below_rule_fraction": 0.0,
               "inits": ("haar", "twisted-perturbed")},
              {"quick": (6, 40.0), "default": (24, 80.0), "thorough": (240, 200.0)}),
}


def search_config(name: str, level: str, seed: int) -> SearchConfig:
    """The :class:`SearchConfig` of the named bounded search at ``level`` with ``seed``."""
    fixed, levels = SEARCHES[name]
    samples, t_end = levels[level]
    return SearchConfig(samples=samples, seed=seed, t_end=t_end, dt=0.05, sample_dt=0.25, delays=(1.0,),
                        batch_size=max(1, -(-samples // len(fixed["graphs"]))), confirm="non-sync", **fixed)


@dataclass(frozen=True)
class BoundedSearch:
    """One bounded search: its configuration, every result line (frozen) and the four-cell summary."""

    name: str
    config: SearchConfig
    results: tuple
    summary: FrozenDict


def bounded_search(name: str, budget: Budget) -> BoundedSearch:
    """Run the named bounded search (in-process) under ``budget``."""
    out = run_search(search_config(name, budget.level, budget.seed))
    return BoundedSearch(name=name, config=out.config, results=freeze(out.results), summary=freeze(out.summary))


def case_system(case) -> System:
    """Rebuild a search case's System (network from its name, checked against the stored edges)."""
    try:
        desc = case["system"]
        edges = [list(e) for e in desc["network"]["edges"]]
        try:
            net = named_topology(case["graph"])
        except GraphError:  # a network given by its edges (a scenario file's [network] edges)
            net = network_from(edges, n=int(desc["network"]["n"]))
        if net.edge_labels() != edges:
            net = network_from(edges, n=int(desc["network"]["n"]))
        g = desc["gains"]
        return System.build(net, inertia=np.array(desc["inertia"], dtype=float), k_v=g["k_v"], k_P=g["k_P"],
                            P=np.array(g["P"], dtype=float), K_D=np.array(g["K_D"], dtype=float),
                            delay=desc["delay"])
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"search case: missing or malformed field {exc}") from None


def _kind(name: str, title: str, cost: float) -> EvidenceKind:
    def compute(budget: Budget, progress) -> BoundedSearch:
        return bounded_search(name, budget)

    compute.__name__ = f"compute_search_{name}"
    return EvidenceKind(f"search_{name}", compute, title=title, cost=cost)


KINDS = (
    _kind("trees", "bounded search over trees (Theorem 1's gains)", 1.0),
    _kind("cyclic", "bounded search over cyclic graphs (rule gains and a control group below the rule)", 2.0),
    _kind("assumption", "bounded search over cyclic graphs from cones (the assumption at t = 0)", 1.5),
    _kind("rings", "bounded search on rings from Haar and perturbed twisted states", 0.5),
)
