"""One batch of the search: simulate, analyse, classify; the case files and the summary table.

A batch is ONE batched :func:`~attsync_verify.sim.simulate.simulate` call for all its samples
(see :mod:`attsync_verify.search.space` for the samples), then one batched confirmation call at
``dt/2`` over ``confirm_factor * t_end`` for the runs that did not synchronize.
"""

from __future__ import annotations

import time

import numpy as np

from ..core import so3
from ..core.system import meets_theorem1
from ..errors import IntegrationError
from ..sim.simulate import simulate
from ..analysis.theorem2 import analyse_arrays, residual24
from .space import SearchConfig, build_system

__all__ = ["classify", "run_batch", "make_case", "summarize", "format_summary", "SUMMARY_COLUMNS", "RESULTS_FILE",
           "CONFIG_FILE", "CASES_DIR", "CASE_KIND", "TIMING_FIELDS"]


def classify(meets_rule: bool, analysis: dict, confirm: dict | None, started_at_equilibrium: bool = False) -> dict:
    """Four-cell classification and the counterexample decision of one run (module docstring).

    ``attracting_equilibrium``: a confirmed equilibrium reached from a state that was not one
    (an exact twisted state at rest is an equilibrium from t = 0, stable or not)."""
    held = bool(analysis["assumption"]["held_throughout"])
    sync = bool(analysis["sync"]["synchronized"])
    candidate = meets_rule and held and not sync
    confirmed_eq = bool(confirm is not None and confirm["settled_unsynchronized"])
    counter = bool(candidate and confirmed_eq and confirm["assumption_held_throughout"])
    return {"cell": f"{'held' if held else 'failed'}/{'sync' if sync else 'no-sync'}",
            "assumption_held_throughout": held, "synchronized": sync, "non_synchronizing": not sync,
            "candidate_counterexample": candidate, "confirmed_equilibrium": confirmed_eq,
            "started_at_equilibrium": bool(started_at_equilibrium),
            "attracting_equilibrium": bool(confirmed_eq and not started_at_equilibrium), "counterexample": counter}


def _simulate_specs(specs, systems, dt, t_end, sample_dt, backend="auto", memory_limit=None):
    R0 = np.stack([s["R0"] for s in specs])
    w0 = np.stack([s["w0"] for s in specs])
    return simulate(list(systems), R0, w0, history=[s["history"] for s in specs], dt=dt, t_end=t_end,
                    sample_dt=sample_dt, backend=backend, memory_limit=memory_limit)


def _check_finite(traj) -> None:
    """A run the simulator calls ``ok`` must be finite at every sample (else the batch is an error)."""
    for b, bad in enumerate(traj.diverged):
        if not bad and not (np.all(np.isfinite(traj.R[b])) and np.all(np.isfinite(traj.w[b]))):
            raise IntegrationError(f"run {b} of the batch has status ok but non-finite samples")


def _brief(analysis: dict) -> dict:
    a, s = analysis["assumption"], analysis["sync"]
    return {"assumption": {k: a[k] for k in ("min_margin", "worst_pair", "worst_time", "worst_angle_deg",
                                            "held_throughout", "first_failure_time", "last_failure_time",
                                            "failure_duration", "margin_final", "holds")},
            "sync": {k: s[k] for k in ("state", "synchronized", "settled_unsynchronized", "max_edge_angle_deg",
                                       "max_omega", "residual24", "edge_angles_deg_final", "final_time")}}


def run_batch(payload: dict) -> dict:
    """Run one batch: ONE batched simulate call for all its samples, then one batched
    confirmation call (``dt/2``, ``confirm_factor * t_end``) for the runs that need it.

    Returns ``{"results": [result dict per sample, in batch order], "seconds": float}``.
    A batch that fails as a whole returns every sample with ``status = "error"`` and the message.
    """
    t0 = time.perf_counter()
    cfg = SearchConfig.from_dict(payload["config"])
    specs = payload["specs"]
    dt = float(payload["dt"])
    crit = cfg.criteria
    try:
        systems = [build_system(s["graph"], s["delay"], s["K_D_factor"]) for s in specs]
        traj = _simulate_specs(specs, systems, dt, cfg.t_end, cfg.sample_dt, cfg.backend)
        _check_finite(traj)
        analyses = [analyse_arrays(traj.t, traj.R[b], traj.w[b], systems[b].network, status=str(traj.status[b]),
                                   criteria=crit) for b in range(len(specs))]
        rules = [meets_theorem1(s) for s in systems]
        need = [b for b, a in enumerate(analyses) if not a["sync"]["synchronized"]
                and (cfg.confirm == "non-sync" or (rules[b] and a["assumption"]["held_throughout"]))]
        confirms: dict[int, dict] = {}
        if need:
            ct = _simulate_specs([specs[b] for b in need], [systems[b] for b in need], dt / 2,
                                 cfg.t_end * cfg.confirm_factor, cfg.sample_dt, cfg.backend)
            _check_finite(ct)
            for j, b in enumerate(need):
                ca = analyse_arrays(ct.t, ct.R[j], ct.w[j], systems[b].network, status=str(ct.status[j]), criteria=crit)
                k_end = int(round(cfg.t_end / cfg.sample_dt))
                same = analyse_arrays(ct.t[:k_end + 1], ct.R[j, :k_end + 1], ct.w[j, :k_end + 1],
                                      systems[b].network, status=str(ct.status[j]), criteria=crit)
                confirms[b] = {"dt": dt / 2, "t_end": cfg.t_end * cfg.confirm_factor,
                               "state": ca["sync"]["state"], "synchronized": ca["sync"]["synchronized"],
                               "settled_unsynchronized": ca["sync"]["settled_unsynchronized"],
                               "assumption_held_throughout": ca["assumption"]["held_throughout"],
                               "max_edge_angle_deg": ca["sync"]["max_edge_angle_deg"],
                               "residual24": ca["sync"]["residual24"], "max_omega": ca["sync"]["max_omega"],
                               "edge_angles_deg_final": ca["sync"]["edge_angles_deg_final"],
                               "state_at_t_end_half_step": same["sync"]["state"],
                               "agrees_at_t_end": same["sync"]["state"] == analyses[b]["sync"]["state"]}
        R0 = np.stack([s["R0"] for s in specs])
        at_eq = (residual24(R0, systems[0].network) < crit.eps_residual) & \
            (np.abs(np.stack([s["w0"] for s in specs])).max(axis=(1, 2)) < crit.eps_omega)
        results = []
        for b, s in enumerate(specs):
            res = {k: v for k, v in s.items() if k not in ("R0", "w0")}
            res.update(seed=cfg.seed, dt=dt, meets_rule=bool(rules[b]), status=str(traj.status[b]),
                       diverged_time=None if not np.isfinite(traj.diverged_time[b]) else float(traj.diverged_time[b]),
                       **_brief(analyses[b]), confirm=confirms.get(b),
                       classification=classify(rules[b], analyses[b], confirms.get(b), bool(at_eq[b])))
            results.append(res)
    except Exception as exc:  # noqa: BLE001  a failed batch is recorded, the sweep goes on
        results = [{**{k: v for k, v in s.items() if k not in ("R0", "w0")}, "seed": cfg.seed, "status": "error",
                    "message": f"{type(exc).__name__}: {exc}"} for s in specs]
    return {"results": results, "seconds": time.perf_counter() - t0}


# --------------------------------------------------------------------------------------
# The driver: batches -> executor -> results.jsonl (one flushed line per run), cases, summary
# --------------------------------------------------------------------------------------

RESULTS_FILE = "results.jsonl"
CONFIG_FILE = "search.json"
CASES_DIR = "cases"
CASE_KIND = "search-case"
#: Fields of a results line that depend on timing (everything else is a function of the config).
TIMING_FIELDS = ("timing",)


def make_case(config: SearchConfig, spec: dict, result: dict) -> dict:
    """A replayable JSON case (``attsync-verify replay FILE``) for one run of the search."""
    from .._version import __version__

    system = build_system(spec["graph"], spec["delay"], spec["K_D_factor"])
    cls = result["classification"]
    return {
        "kind": CASE_KIND, "schema_version": 1, "version": __version__,
        "label": "counterexample" if cls["counterexample"] else "non-synchronizing",
        "index": spec["index"], "seed": config.seed, "graph": spec["graph"], "family": spec["family"],
        "system": system.describe(), "K_D_factor": spec["K_D_factor"], "meets_rule": result["meets_rule"],
        "init": spec["init"], "history": spec["history"], "dt": result["dt"], "t_end": config.t_end,
        "sample_dt": config.sample_dt, "confirm_factor": config.confirm_factor, "criteria": config.criteria.as_dict(),
        "R0": spec["R0"], "w0": spec["w0"], "rotation_vectors": so3.log(spec["R0"]),
        "expected": {"classification": cls, "assumption": result["assumption"], "sync": result["sync"],
                     "confirm": result["confirm"]},
    }


def summarize(results: list) -> dict:
    """Counts per family (rows ``family`` for rule gains, ``family (below rule)`` for the control group).

    ``equilibria``: settled unsynchronized at t_end, reached from a state that was not an
    equilibrium; ``started_at_eq``: runs that began at an equilibrium at rest (exact twisted
    states: they stay there whether or not the equilibrium is stable)."""
    rows: dict[str, dict] = {}
    for r in sorted(results, key=lambda r: r["index"]):
        key = r["family"] if r.get("gain_group") == "rule" else f"{r['family']} (below rule)"
        row = rows.setdefault(key, {"runs": 0, "synchronized": 0, "held_throughout": 0, "held/sync": 0,
                                    "held/no-sync": 0, "failed/sync": 0, "failed/no-sync": 0, "non_synchronizing": 0,
                                    "unsettled": 0, "equilibria": 0, "started_at_eq": 0, "confirmed_equilibria": 0,
                                    "diverged": 0, "errors": 0,
                                    "counterexamples": 0, "graphs": []})
        row["runs"] += 1
        if r["graph"] not in row["graphs"]:
            row["graphs"].append(r["graph"])
        if r.get("status") == "error":
            row["errors"] += 1
            continue
        c = r["classification"]
        row["synchronized"] += c["synchronized"]
        row["held_throughout"] += c["assumption_held_throughout"]
        row[c["cell"]] += 1
        row["non_synchronizing"] += c["non_synchronizing"]
        row["equilibria"] += bool(r["sync"]["settled_unsynchronized"]) and not c.get("started_at_equilibrium", False)
        row["started_at_eq"] += bool(c.get("started_at_equilibrium", False))
        row["unsettled"] += r["sync"]["state"] == "unsettled"
        row["confirmed_equilibria"] += c["confirmed_equilibrium"]
        row["diverged"] += r["status"] == "diverged"
        row["counterexamples"] += c["counterexample"]
    return rows


SUMMARY_COLUMNS = ("runs", "synchronized", "held_throughout", "held/sync", "held/no-sync", "failed/sync",
                   "failed/no-sync", "non_synchronizing", "equilibria", "started_at_eq", "unsettled", "diverged",
                   "counterexamples")


def format_summary(summary: dict) -> str:
    """The per-family table as text (columns :data:`SUMMARY_COLUMNS`)."""
    wid = [max(len(c), 4) + 2 for c in SUMMARY_COLUMNS]
    fw = max([len("family")] + [len(f) for f in summary]) + 1
    head = f"{'family':<{fw}}" + "".join(f"{c:>{w}}" for c, w in zip(SUMMARY_COLUMNS, wid))
    lines = [head, "-" * len(head)]
    for fam, row in summary.items():
        lines.append(f"{fam:<{fw}}" + "".join(f"{row[c]:>{w}d}" for c, w in zip(SUMMARY_COLUMNS, wid)))
    return "\n".join(lines)
