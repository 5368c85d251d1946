"""The search's replayable cases (kind ``search-case``): written by :func:`make_case`, read by
:meth:`SearchCase.from_json`, re-run by :func:`replay_case` (``attsync-verify replay FILE``) and confirmed by
:func:`persistence_of` (the numerical certificate of an unsynchronized equilibrium: it persists at dt,
dt/2 and dt/4, its distance from synchronization above 10x its step-halving error estimate).

A case is JSON at the boundary (a file, a claim's counterexample); its content is fixed by
:func:`make_case`. Other writers of the same kind (a scenario's runs) give the fields that
:class:`SearchCase` reads.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..analysis.theorem2 import RunAnalysis, SyncCriteria, analyse_run
from ..core import so3
from ..core.network import named_topology, network_from
from ..core.system import System
from ..errors import ConfigError, GraphError
from ..sim.simulate import Trajectory, simulate
from .runs import RunRow
from .space import SearchConfig, build_system

__all__ = ["CASE_KIND", "make_case", "case_label", "case_system", "SearchCase", "replay_case", "Persistence",
           "persistence_of"]

CASE_KIND = "search-case"
#: The fields :meth:`SearchCase.from_json` needs, checked before any work.
CASE_FIELDS = ("system", "graph", "R0", "w0", "history", "dt", "t_end", "sample_dt", "criteria", "expected")


def case_label(row: RunRow) -> str:
    """``counterexample`` for a counterexample to Theorem 2, else ``non-synchronizing``."""
    return "counterexample" if row.classification.counterexample else "non-synchronizing"


def make_case(config: SearchConfig, spec: dict, result: RunRow) -> dict[str, Any]:
    """A replayable JSON case (``attsync-verify replay FILE``) for one run of the search: ``spec`` is its
    sample (:func:`~attsync_verify.search.space.sample_spec`, with the arrays), ``result`` its row."""
    from .._version import __version__

    system = build_system(spec["graph"], spec["delay"], spec["K_D_factor"])
    return {
        "kind": CASE_KIND, "schema_version": 1, "version": __version__, "label": case_label(result),
        "index": spec["index"], "seed": config.seed, "graph": spec["graph"], "family": spec["family"],
        "system": system.describe(), "K_D_factor": spec["K_D_factor"], "meets_rule": result.meets_rule,
        "init": spec["init"], "history": spec["history"], "dt": result.dt, "t_end": config.t_end,
        "sample_dt": config.sample_dt, "confirm_factor": config.confirm_factor, "criteria": config.criteria.as_dict(),
        "R0": spec["R0"], "w0": spec["w0"], "rotation_vectors": so3.log(spec["R0"]),
        "expected": {"classification": result.classification.to_json(), "assumption": result.assumption.to_json(),
                     "sync": result.sync.to_json(),
                     "confirm": None if result.confirm is None else result.confirm.to_json()},
    }


def case_system(case: Mapping[str, Any]) -> System:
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


@dataclass(frozen=True)
class SearchCase:
    """What a ``search-case`` file says about its run: the system, the initial state and history, the step,
    horizon and sampling, the criteria, and the saved verdict (``expected_cell``, ``expected_state``)."""

    system: System
    graph: str
    R0: NDArray[np.float64]
    w0: NDArray[np.float64]
    history: str
    dt: float
    t_end: float
    sample_dt: float
    criteria: SyncCriteria
    expected_cell: str | None
    expected_state: str | None
    label: str | None = None
    index: int | None = None
    seed: int | None = None

    @classmethod
    def from_json(cls, case: dict) -> SearchCase:
        """Read a case (ConfigError naming a missing or malformed field, before any work)."""
        for key in CASE_FIELDS:
            if key not in case:
                raise ConfigError(f"search case: missing field {key!r}")
        exp = case["expected"]
        try:
            cell = exp["classification"].get("cell")
            state = (exp.get("sync") or {}).get("state")
            crit = SyncCriteria(**case["criteria"])
        except (AttributeError, KeyError, TypeError) as exc:
            raise ConfigError(f"search case: missing or malformed field {exc}") from None
        return cls(system=case_system(case), graph=case["graph"],
                   R0=so3.validate_rotations(np.array(case["R0"], dtype=float), "case R0"),
                   w0=so3.validate_vectors(np.array(case["w0"], dtype=float), "case w0"),
                   history=case["history"], dt=float(case["dt"]), t_end=float(case["t_end"]),
                   sample_dt=float(case["sample_dt"]), criteria=crit, expected_cell=cell, expected_state=state,
                   label=case.get("label"), index=case.get("index"), seed=case.get("seed"))

    def trajectory(self, *, dt: float | None = None, t_end: float | None = None,
                   sample_dt: float | None = None) -> Trajectory:
        """Simulate the case, at its own step, horizon and sampling unless given."""
        return simulate(self.system, self.R0, self.w0, history=self.history, dt=self.dt if dt is None else dt,
                        t_end=self.t_end if t_end is None else t_end,
                        sample_dt=self.sample_dt if sample_dt is None else sample_dt)

    def run(self, *, dt: float | None = None, t_end: float | None = None) -> RunAnalysis:
        """Simulate the case (at its own step and horizon unless given) and analyse the run."""
        tr = self.trajectory(dt=dt, t_end=t_end)
        return analyse_run(tr.t, tr.R, tr.w, self.system.network, status=str(tr.status), criteria=self.criteria)


def replay_case(case: dict) -> dict[str, Any]:
    """Re-run a saved ``search-case`` and print the same classification (``matches_saved``)."""
    c = SearchCase.from_json(case)
    a = c.run()
    asm, syn = a.assumption, a.sync
    cell = f"{'held' if asm.held_throughout else 'failed'}/{'sync' if syn.synchronized else 'no-sync'}"
    return {
        "kind": CASE_KIND, "label": c.label, "graph": c.graph, "index": c.index, "seed": c.seed, "dt": case["dt"],
        "t_end": case["t_end"], "cell": cell, "state": syn.state, "synchronized": syn.synchronized,
        "settled_unsynchronized": syn.settled_unsynchronized, "assumption_held_throughout": asm.held_throughout,
        "assumption_min_margin": asm.min_margin, "worst_pair": None if asm.worst_pair is None else list(asm.worst_pair),
        "first_failure_time": asm.first_failure_time, "max_edge_angle_deg": syn.max_edge_angle_deg,
        "edges": [list(e) for e in syn.edges],
        "edge_angles_deg_final": [round(x, 6) for x in syn.edge_angles_deg_final],
        "matches_saved": cell == c.expected_cell and syn.state == c.expected_state,
    }


@dataclass(frozen=True)
class Persistence:
    """A case re-run at dt, dt/2 and dt/4 (:func:`persistence_of`): the states, the largest final edge angle
    of each (None for a diverged run: then nothing else is set), and whether the unsynchronized equilibrium
    persists with its distance from synchronization (``violation_deg``: the largest final edge angle at dt
    minus ``eps_angle``) above 10x the step-halving estimate (``error_estimate_deg``:
    ``|angle(dt) - angle(dt/2)| * 16/15``)."""

    dt: tuple[float, float, float]
    states: tuple[str, ...]
    persists: bool
    exceeds_10x_error: bool
    t_end: float | None = None
    max_edge_angle_deg: tuple[float, ...] | None = None
    edge_angles_deg_final: tuple[float, ...] = ()
    assumption_held_throughout: tuple[bool, ...] = ()
    violation_deg: float | None = None
    error_estimate_deg: float | None = None

    @property
    def confirmed(self) -> bool:
        """Persists at dt, dt/2, dt/4 and exceeds 10x its error estimate: a numerical certificate."""
        return self.persists and self.exceeds_10x_error

    def to_json(self) -> dict[str, Any]:
        """The plain form saved with a counterexample (``persistence``)."""
        if self.max_edge_angle_deg is None:
            return {"dt": list(self.dt), "states": list(self.states), "persists": self.persists,
                    "exceeds_10x_error": self.exceeds_10x_error}
        return {"dt": list(self.dt), "t_end": self.t_end, "states": list(self.states),
                "max_edge_angle_deg": list(self.max_edge_angle_deg),
                "edge_angles_deg_final": list(self.edge_angles_deg_final),
                "assumption_held_throughout": list(self.assumption_held_throughout),
                "violation_deg": self.violation_deg, "error_estimate_deg": self.error_estimate_deg,
                "persists": self.persists, "exceeds_10x_error": self.exceeds_10x_error}


def persistence_of(case: dict, *, t_end: float | None = None) -> Persistence:
    """Re-run a case at dt, dt/2, dt/4 (over its own horizon unless ``t_end``): does the unsynchronized
    equilibrium persist, and does its distance from synchronization exceed 10x the step-halving error
    estimate (:class:`Persistence`)?"""
    c = SearchCase.from_json(case)
    horizon = c.t_end if t_end is None else float(t_end)
    dts = (c.dt, c.dt / 2, c.dt / 4)
    runs = [c.run(dt=d, t_end=horizon) for d in dts]
    ang = [r.sync.max_edge_angle_deg for r in runs]
    states = tuple(r.sync.state for r in runs)
    if any(a is None for a in ang):
        return Persistence(dt=dts, states=states, persists=False, exceeds_10x_error=False)
    a0, a1, a2 = (float(a) for a in ang if a is not None)
    err = abs(a0 - a1) * 16.0 / 15.0
    violation = a0 - c.criteria.eps_angle_deg
    return Persistence(dt=dts, t_end=horizon, states=states, max_edge_angle_deg=(a0, a1, a2),
                       edge_angles_deg_final=runs[0].sync.edge_angles_deg_final,
                       assumption_held_throughout=tuple(r.assumption.held_throughout for r in runs),
                       violation_deg=violation, error_estimate_deg=err,
                       persists=all(s == "equilibrium" for s in states), exceeds_10x_error=bool(violation > 10.0 * err))
