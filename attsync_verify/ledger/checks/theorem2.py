"""Theorem 2 checked by the counterexample search (:mod:`attsync_verify.search.space`); Theorem 1 is in
:mod:`.theorem1`.

Claims
------
``theorem2``  connected graphs, Theorem 1's gains AND the positive-definiteness assumption
              held at every sample: every such run synchronizes?
``theorem2.without_assumption``  (a finding) the same gains WITHOUT the assumption: the
              search finds settled unsynchronized equilibria on rings (twisted states), and the
              twisted state of ring:4 (rotations by multiples of 90 deg, integer matrices) is an exact
              equilibrium (every torque exactly 0), recorded in the details.

A ``violated`` verdict is given only for a confirmed equilibrium that persists at dt, dt/2
and dt/4 with its distance from synchronization above 10x its step-halving error estimate
(DESIGN.md); the counterexample is a ``search-case`` that ``attsync-verify replay`` re-runs.
"""

from __future__ import annotations

import numpy as np

from ...analysis.theorem2 import SyncCriteria, analyse_arrays
from ...core import so3
from ...core.system import System
from ...errors import ConfigError
from ...search import CASE_KIND, make_case, sample_spec
from ...sim.simulate import simulate
from ..budget import Budget
from ..claims import PAPER_CLAIMS, Claim, ClaimResult
from ..evidence.searches import BoundedSearch, case_system
from .exact_cases import EQ_KIND, paper_gains_exact, replay_exact_equilibrium

__all__ = ["CLAIMS", "REPLAYERS", "replay_case", "persistence", "THEOREM2", "WITHOUT", "twisted_ring4_case"]

_STUBS = {c.id: c for c in PAPER_CLAIMS}


# ----------------------------------------------------------------------------- replay

def _run_case(case: dict, system: System, dt: float, t_end: float) -> dict:
    R0 = so3.validate_rotations(np.array(case["R0"], dtype=float), "case R0")
    w0 = so3.validate_vectors(np.array(case["w0"], dtype=float), "case w0")
    tr = simulate(system, R0, w0, history=case["history"], dt=dt, t_end=t_end, sample_dt=case["sample_dt"])
    crit = SyncCriteria(**case["criteria"])
    return analyse_arrays(tr.t, tr.R, tr.w, system.network, status=tr.status, criteria=crit)


def replay_case(case: dict) -> dict:
    """Re-run a saved ``search-case`` and print the same classification (``matches_saved``)."""
    for key in ("system", "graph", "R0", "w0", "history", "dt", "t_end", "sample_dt", "criteria", "expected"):
        if key not in case:
            raise ConfigError(f"search case: missing field {key!r}")
    system = case_system(case)
    a = _run_case(case, system, float(case["dt"]), float(case["t_end"]))
    exp = case["expected"]
    out = {
        "kind": CASE_KIND, "label": case.get("label"), "graph": case["graph"], "index": case.get("index"),
        "seed": case.get("seed"), "dt": case["dt"], "t_end": case["t_end"],
        "cell": f"{'held' if a['assumption']['held_throughout'] else 'failed'}/"
                f"{'sync' if a['sync']['synchronized'] else 'no-sync'}",
        "state": a["sync"]["state"], "synchronized": a["sync"]["synchronized"],
        "settled_unsynchronized": a["sync"]["settled_unsynchronized"],
        "assumption_held_throughout": a["assumption"]["held_throughout"],
        "assumption_min_margin": a["assumption"]["min_margin"], "worst_pair": a["assumption"]["worst_pair"],
        "first_failure_time": a["assumption"]["first_failure_time"],
        "max_edge_angle_deg": a["sync"]["max_edge_angle_deg"], "edges": a["sync"]["edges"],
        "edge_angles_deg_final": [round(x, 6) for x in a["sync"]["edge_angles_deg_final"]],
    }
    out["matches_saved"] = (out["cell"] == exp["classification"]["cell"] and out["state"] == exp["sync"]["state"])
    return out


def persistence(case: dict, *, t_end: float | None = None) -> dict:
    """Re-run a case at dt, dt/2, dt/4: does the unsynchronized equilibrium persist, and does its
    distance from synchronization (largest final edge angle minus ``eps_angle``) exceed 10x the
    step-halving error estimate ``|angle(dt) - angle(dt/2)| * 16/15``?"""
    system = case_system(case)
    dt = float(case["dt"])
    horizon = float(case["t_end"] if t_end is None else t_end)
    runs = [_run_case(case, system, dt / f, horizon) for f in (1, 2, 4)]
    eps = float(case["criteria"]["eps_angle_deg"])
    ang = [r["sync"]["max_edge_angle_deg"] for r in runs]
    states = [r["sync"]["state"] for r in runs]
    if any(a is None for a in ang):
        return {"dt": [dt, dt / 2, dt / 4], "states": states, "persists": False, "exceeds_10x_error": False}
    err = abs(ang[0] - ang[1]) * 16.0 / 15.0
    violation = ang[0] - eps
    return {"dt": [dt, dt / 2, dt / 4], "t_end": horizon, "states": states, "max_edge_angle_deg": ang,
            "edge_angles_deg_final": runs[0]["sync"]["edge_angles_deg_final"],
            "assumption_held_throughout": [r["assumption"]["held_throughout"] for r in runs],
            "violation_deg": violation, "error_estimate_deg": err,
            "persists": all(s == "equilibrium" for s in states),
            "exceeds_10x_error": bool(violation > 10.0 * err)}


# ----------------------------------------------------------------------------- claims

def _cases_from(outcome, pred) -> list[tuple[dict, dict]]:
    cfg = outcome.config
    return [(r, make_case(cfg, sample_spec(cfg, r["index"]), r)) for r in outcome.results
            if r.get("status") != "error" and pred(r)]


def _sync_late(r: dict) -> bool:
    return r["classification"]["synchronized"] or bool(r["confirm"] and r["confirm"]["synchronized"])


def _violation(claim: Claim, outcome, found: list, what: str, budget: Budget, extra: dict) -> ClaimResult | None:
    """Confirm the first confirmed equilibrium at dt/2 and dt/4; a ``violated`` result if it persists."""
    for r, case in found[:2]:
        p = persistence(case)
        if p["persists"] and p["exceeds_10x_error"]:
            cx = {**case, "persistence": p}
            a = r["assumption"]
            return claim.result(
                "violated", samples=len(outcome.results), seed=budget.seed, counterexample=cx, certificate="numerical",
                worst_margin=a["min_margin"], tolerance=case["criteria"]["eps_angle_deg"],
                details={**extra, "found": len(found), "persistence": p},
                message=(f"{what}: {r['graph']} (sample {r['index']}, init {r['init']['kind']}) settles at edge "
                         f"angles {', '.join(f'{x:.1f}' for x in p['edge_angles_deg_final'])} deg at dt, dt/2, dt/4 "
                         f"(distance {p['violation_deg']:.3g} deg vs error {p['error_estimate_deg']:.1e}); "
                         f"assumption failed at pair {a['worst_pair']} (margin {a['min_margin']:.3f})"))
    return None


def check_theorem2(budget: Budget, *, search_assumption: BoundedSearch) -> ClaimResult:
    claim = THEOREM2
    outs = [search_assumption]
    rs = [r for o in outs for r in o.results if r.get("status") != "error" and r["meets_rule"]
          and r["family"] != "tree"]
    held = [r for r in rs if r["classification"]["assumption_held_throughout"]]
    eventually = [r for r in rs if r["assumption"]["holds"] == "eventually"]
    extra = {"strategy": "random sampling: cones of half-angle 10-85 deg (assumption holds at t = 0 below 45 deg) "
                         "and perturbed cones, random initial velocities and histories",
             "graphs": sorted({r["graph"] for r in rs}), "runs_with_rule_gains": len(rs),
             "held_throughout": len(held), "held_at_t0_then_failed": sum(
                 1 for r in rs if r["assumption"]["first_failure_time"] not in (None, 0.0)),
             "failed_then_held_eventually": len(eventually),
             "eventually_synchronized": sum(r["classification"]["synchronized"] for r in eventually),
             "reading": "the assumption is required at every sample (the paper does not say: all t or the limit)"}
    found = [x for o in outs for x in _cases_from(o, lambda r: r["classification"]["counterexample"])]
    v = _violation(claim, outs[0], found, "Theorem 2 counterexample", budget, extra)
    if v is not None:
        return v
    cand = [r["index"] for r in held if not _sync_late(r)]
    if not held:
        return claim.result("inconclusive", samples=0, seed=budget.seed, details=extra,
                            message="no run kept the assumption throughout")
    if found or cand:
        return claim.result("inconclusive", samples=len(held), seed=budget.seed, details={**extra, "candidates": cand},
                            message=f"{len(cand)} runs with the assumption held did not synchronize, not confirmed")
    worst = min(r["assumption"]["min_margin"] for r in held)
    return claim.result(
        "holds-on-samples", samples=len(held), seed=budget.seed, worst_margin=float(worst), tolerance=0.0,
        details=extra,
        message=(f"{len(held)} runs on {', '.join(extra['graphs'])} kept every lambda_min(R_l^T R_i + R_i^T R_l) > 0 "
                 f"and all synchronized; worst margin = smallest lambda_min met ({worst:.3g}); "
                 f"{len(eventually)} runs where it failed early and held later also synchronized "
                 f"({extra['eventually_synchronized']})"))


def check_without_assumption(budget: Budget, *, search_rings: BoundedSearch, twisted_proof) -> ClaimResult:
    """Violated exactly by the ring:4 twisted state (an exact constant solution that never synchronizes,
    with the assumption failing), and, beyond that measure-zero state, by an attracting twisted
    equilibrium that the ring search settles at (numerical, confirmed at dt, dt/2, dt/4)."""
    claim = WITHOUT
    out = search_rings
    found = _cases_from(out, lambda r: r["meets_rule"] and r["classification"]["attracting_equilibrium"]
                        and not r["classification"]["assumption_held_throughout"])
    exact_case = twisted_ring4_case()
    rep = replay_exact_equilibrium(exact_case, numeric=False)
    extra = {"strategy": "random sampling on rings: Haar and perturbed twisted initial attitudes, rule gains",
             "graphs": list(out.config.graphs), "summary": out.summary, "t_end": out.config.t_end,
             # the exact objects behind the search's twisted states (claim cyclic.twisted_equilibrium)
             "exact_equilibrium": {"claim": "cyclic.twisted_equilibrium", "verdict": twisted_proof.record["verdict"],
                                   "certificate": "exact" if twisted_proof.record["verdict"] == "proved" else None,
                                   "statement": twisted_proof.record["statement"]},
             "exact_equilibrium_ring4": {"exact": rep, "assumption_pair_1_3": _ring4_assumption(exact_case)}}
    v = _violation(claim, out, found, "no synchronization without the assumption", budget, extra)
    exact_ok = bool(rep.get("violated")) and extra["exact_equilibrium_ring4"]["assumption_pair_1_3"]["fails"]
    if exact_ok:
        details = {**extra}
        attracting = ""
        if v is not None:
            details.update(attracting_counterexample=v.counterexample, found=v.details.get("found"),
                           persistence=v.details.get("persistence"))
            attracting = (f"; nor only from that measure-zero state: {v.message} (numerical; an attracting "
                          "equilibrium, its stability certified by cyclic.smallest_stable_twisted)")
        return claim.result(
            "violated", samples=len(out.results) + 1, seed=budget.seed, certificate="exact", worst_margin=-1.0,
            tolerance=0.0, counterexample={**exact_case, "claim": claim.id}, details=details,
            message=("exact: on ring:4 with R_k = R_z((k - 1) pi / 2), w = 0 and the rest history, every torque (6) "
                     "is exactly 0 at the rule gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I, T = 1), "
                     f"so the state is constant; every edge is at 90 deg (|skew_vee(R_2^T R_1)|^2 = "
                     f"{rep['pair_skew_vee_norm_squared']}), never synchronized, and the assumption fails "
                     "(R_3^T R_1 + R_1^T R_3 = diag(-2, -2, 2))" + attracting))
    if v is not None:
        return v
    return claim.result("inconclusive", samples=len(out.results), seed=budget.seed, details=extra,
                        message=f"the bounded search found {len(found)} confirmed unsynchronized equilibria")


def twisted_ring4_case() -> dict:
    """The twisted state of ring:4 as an ``exact-equilibrium`` case: ``R_k = R_z((k - 1) pi / 2)``
    (integer matrices), w = 0, the rest history and the paper's gains at the rule; the named pair (1, 2)
    is an edge at 90 deg. Each node's two neighbour terms of (6) cancel exactly."""
    from ...analysis import exact as X

    Rz = X.axis_turn((0, 0, 1), 0, 1)
    R = [X.identity()]
    for _ in range(3):
        R.append(X.matmul(R[-1], Rz))
    return {"kind": EQ_KIND, "network": {"n": 4, "edges": [[1, 2], [2, 3], [3, 4], [1, 4]], "name": "ring:4",
                                         "tree": False},
            "R": [X.as_strings(r) for r in R], "w": [["0", "0", "0"]] * 4, "history": "rest",
            "gains": paper_gains_exact([2, 2, 2, 2]), "pair": [1, 2], "refutes": "skew_vee_to_zero",
            "construction": "R_k = R_z((k - 1) pi / 2), k = 1..4: the twisted state of winding 1 (integer matrices)"}


def _ring4_assumption(case: dict) -> dict:
    """Theorem 2's assumption on the pair (1, 3) of the ring:4 case, exactly: Sylvester's criterion
    (:func:`~attsync_verify.analysis.exact.spd_by_minors`) on R_3^T R_1 + R_1^T R_3."""
    from ...analysis import exact as X

    R1, R3 = X.matrix(case["R"][0]), X.matrix(case["R"][2])
    M = X.matmul(X.transpose(R3), R1)
    S = X.add(M, X.transpose(M))
    pd = X.spd_by_minors(S)
    return {"matrix": X.as_strings(S), "leading_minors": pd["minors"], "fails": not pd["positive_definite"]}


THEOREM2 = Claim(id="theorem2", group="theorems", equation="Thm 2", statement=_STUBS["theorem2"].statement,
                 method="bounded search over cyclic graphs; runs with the assumption at every sample must synchronize",
                 check=check_theorem2, requires=("search_assumption",), source="paper")
WITHOUT = Claim(id="theorem2.without_assumption", group="theorems", equation="Thm 2",
                statement="on a connected graph with K_D,i >= T k_P |N_i| I, synchronization is achieved even "
                          "without the positive-definiteness assumption",
                method="exact rational arithmetic: the ring:4 twisted state (torques exactly 0); search on rings for "
                       "attracting unsynchronized equilibria, confirmed at dt, dt/2, dt/4",
                check=check_without_assumption, requires=("search_rings", "twisted_proof"), source="finding")

CLAIMS = (THEOREM2, WITHOUT)
REPLAYERS = {CASE_KIND: replay_case}
