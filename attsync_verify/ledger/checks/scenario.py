"""The verdicts of a scenario report: the paper's theorems and the toolkit's findings, applied to
ONE user's system (``attsync-verify report --scenario FILE.toml``, :func:`attsync_verify.verify`).

These claims are built per scenario by :func:`claims_for` (their statements name the system) and
read the evidence of :mod:`attsync_verify.ledger.evidence.scenario`; they are not part of the
paper's ledger, so this module exposes no ``CLAIMS``. Counterexamples use the existing replayable
kinds: ``stability.linear`` (local instability), ``search-case`` (a run that settles away from
synchronization although the theorem's hypotheses held, confirmed at dt, dt/2, dt/4) and
``functional-case`` (dW/dt > 0, confirmed at dt, dt/2, dt/4).

Claims
------
``scenario.local_stability``  synchronization is locally exponentially stable at the system's delay;
``scenario.theorem1``         (trees) Theorem 1's conclusion on this system: every run synchronizes;
``scenario.theorem2``         (cyclic graphs) Theorem 2's conclusion: every run along which its
                              assumption held throughout synchronizes;
``scenario.W_nonincreasing``  the corrected functional W is non-increasing along every run.
"""

from __future__ import annotations

from dataclasses import replace


from ..._version import __version__
from ...search import CASE_KIND
from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.scenario import Conditions, ScenarioInput, ScenarioRuns, ScenarioStability
from .functional import check_nonpositive
from .stability import linear_case, replay_linear_case
from .theorem2 import persistence

__all__ = ["claims_for", "run_case", "CLAIM_IDS"]

CLAIM_IDS = ("scenario.local_stability", "scenario.theorem1", "scenario.theorem2", "scenario.W_nonincreasing")


def _space(inp: ScenarioInput, runs: ScenarioRuns) -> str:
    sc, spec = inp.scenario, inp.spec
    dist = "Haar-uniform attitudes" if runs.distribution == "haar" else \
        f"attitudes within {runs.cone_deg:g} deg of a Haar-uniform centre"
    return (f"the scenario's initial condition and {spec.starts} random starts ({dist}, at rest, "
            f"{sc.history} history, seed {runs.seed}: start k from default_rng([seed, k])); dt = {sc.dt:g} s, "
            f"t_end = {sc.t_end:g} s, every sample of dt")


# ----------------------------------------------------------------------------- cases

def run_case(inp: ScenarioInput, runs: ScenarioRuns, rec: dict, *, meets_rule: bool, label: str) -> dict:
    """A replayable ``search-case`` (``attsync-verify replay FILE``) for one run of the scenario."""
    sc = inp.scenario
    system = sc.system
    a, s = rec["assumption"], rec["sync"]
    cell = f"{'held' if a['held_throughout'] else 'failed'}/{'sync' if s['synchronized'] else 'no-sync'}"
    return {
        "kind": CASE_KIND, "schema_version": 1, "version": __version__, "label": label, "index": rec["index"],
        "seed": runs.seed, "graph": system.network.name, "family": "tree" if system.network.is_tree else "cyclic",
        "scenario": sc.name, "system": system.describe(), "K_D_factor": None, "meets_rule": meets_rule,
        "init": {"kind": "scenario" if rec["index"] == 0 else runs.distribution, "run": rec["label"]},
        "history": sc.history, "dt": sc.dt, "t_end": sc.t_end, "sample_dt": sc.dt, "confirm_factor": 1.0,
        "criteria": dict(runs.criteria), "R0": rec["R0"], "w0": rec["w0"],
        "rotation_vectors": rec["rotation_vectors"],
        "expected": {"classification": {"cell": cell, "synchronized": s["synchronized"]},
                     "assumption": a, "sync": s, "confirm": None},
    }


# ----------------------------------------------------------------------------- checks

def _local(claim: Claim, inp: ScenarioInput):
    def check(budget: Budget, *, scenario_stability: ScenarioStability) -> ClaimResult:
        system = inp.scenario.system
        rec = scenario_stability.record
        rep = replay_linear_case(linear_case(system, claim=claim.id))
        a = rec["spectral_abscissa"]
        # error estimate: the change of the abscissa at collocation orders N + 8 and N + 16 (Newton
        # refines every root to a step of 1e-14). Not the replay's sigma_min term: for the 1x1 blocks
        # of uniform gains on a regular graph (rings) that relative singular value is 1 by definition.
        change8 = rec["convergence"]["max_root_change"] or 0.0
        err = max(change8, abs(a - rep["abscissa_order_plus_16"])) + 1e-13 * max(1.0, abs(a))
        zero = rec["zero_roots"]
        r0 = rec["rightmost_roots"][0] if rec["rightmost_roots"] else None
        root = "none" if r0 is None else f"{r0['re']:.6g} +/- {abs(r0['im']):.6g}i"
        details = {"spectral_abscissa": a, "error_estimate": err,
                   "abscissa_order_plus_16": rep["abscissa_order_plus_16"],
                   "rightmost_root": root, "zero_roots": dict(zero), "collocation_order": rec["collocation_order"],
                   "method": "Chebyshev collocation of the DDE generator at N and N + 8, bordered Newton refinement"}
        if not rec["newton_converged"]:
            return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                                message="Newton refinement of a rightmost root did not converge")
        if zero["count"] != 3 or not zero["algebraically_simple"]:
            return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                                message=f"{zero['count']} zero roots (expected 3, simple): the linear model fails "
                                        "a consistency check")
        if a < -10 * err:
            return claim.result("holds-on-samples", samples=1, worst_margin=-a, tolerance=err, details=details,
                                message=(f"spectral abscissa {a:.6g} (error estimate {err:.1e}); rightmost root "
                                         f"{root}; 3 simple zero roots (the common rotation) excluded"))
        if a > 10 * err:
            return claim.result("violated", samples=1, worst_margin=-a, tolerance=err, certificate="numerical",
                                counterexample=linear_case(system, claim=claim.id), details=details,
                                message=(f"spectral abscissa {a:.6g} > 0 (error estimate {err:.1e}): rightmost root "
                                         f"{root} in the right half plane"))
        return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                            message=f"spectral abscissa {a:.3g} is within 10x its error estimate {err:.1e} of 0")

    return check


def _sync_verdict(claim: Claim, budget: Budget, inp: ScenarioInput, runs: ScenarioRuns, subset: list, *,
                  meets_rule: bool, what: str, because: str) -> ClaimResult:
    """holds-on-samples when every run of ``subset`` synchronized; violated for a settled
    unsynchronized equilibrium that persists at dt, dt/2, dt/4 beyond 10x its error; else inconclusive."""
    N = len(subset)
    eps = float(runs.criteria["eps_angle_deg"])
    details = {"space": _space(inp, runs), "runs": N, "which_runs": what, "failure_rate_bound_95": min(1.0, 3.0 / N),
               "definition": subset[0]["sync"]["definition"]}
    unsync = [r for r in subset if not r["sync"]["synchronized"]]
    if not unsync:
        worst = max(r["sync"]["max_edge_angle_deg"] for r in subset)
        return claim.result("holds-on-samples", samples=N, seed=runs.seed, worst_margin=eps - worst, tolerance=eps,
                            details=details,
                            message=(f"{N}/{N} {what} synchronized (largest edge angle over the final window "
                                     f"{worst:.2g} deg < {eps:g} deg); " + (
                                         f"95% bound on the failure rate 3/N = {3.0 / N:.2g}" if N >= 3 else
                                         f"{N} run(s) are too few for a failure-rate bound (3/N needs N >= 3)")))
    tried = []
    for r in [r for r in unsync if r["sync"]["settled_unsynchronized"]][:2]:
        case = run_case(inp, runs, r, meets_rule=meets_rule, label="counterexample")
        p = persistence(case)
        tried.append({"run": r["label"], **p})
        if p["persists"] and p["exceeds_10x_error"]:
            return claim.result(
                "violated", samples=N, seed=runs.seed, certificate="numerical",
                counterexample={**case, "persistence": p},
                worst_margin=eps - p["max_edge_angle_deg"][0], tolerance=p["error_estimate_deg"],
                details={**details, "confirmations": tried},
                message=(f"{r['label']} settles at edge angles "
                         f"{', '.join(f'{x:.1f}' for x in p['edge_angles_deg_final'])} "
                         f"deg at dt, dt/2 and dt/4 (distance {p['violation_deg']:.3g} deg vs error estimate "
                         f"{p['error_estimate_deg']:.1e}) although {because}"))
    states = sorted({r["sync"]["state"] for r in unsync})
    return claim.result("inconclusive", samples=N, seed=runs.seed, details={**details, "confirmations": tried},
                        message=(f"{len(unsync)}/{N} {what} had not synchronized by t_end = {runs.t_end:g} s "
                                 f"(states: {', '.join(states)}) and none is a confirmed equilibrium: a longer "
                                 "horizon ([integration] t_end) is needed for a verdict"))


def _theorem1(claim: Claim, inp: ScenarioInput):
    def check(budget: Budget, *, scenario_conditions: Conditions, scenario_runs: ScenarioRuns) -> ClaimResult:
        v = scenario_conditions.values
        if not v["theorem1_rule_met"]:
            return claim.result("not-checked", message=(
                f"Theorem 1 does not apply: its rule K_D,i >= T k_P |N_i| I fails at body {v['theorem1_worst_body']} "
                f"(smallest eigenvalue of K_D,i - T k_P |N_i| I: {v['theorem1_margin_min']:.4g}); what the runs did is "
                "in the scenario section"))
        return _sync_verdict(claim, budget, inp, scenario_runs, list(scenario_runs.records), meets_rule=True,
                             what="runs", because="Theorem 1's hypotheses hold")

    return check


def _theorem2(claim: Claim, inp: ScenarioInput):
    def check(budget: Budget, *, scenario_conditions: Conditions, scenario_runs: ScenarioRuns) -> ClaimResult:
        v = scenario_conditions.values
        if not v["theorem1_rule_met"]:
            return claim.result("not-checked", message=(
                f"Theorem 2 does not apply: its gain rule K_D,i >= T k_P |N_i| I fails at body "
                f"{v['theorem1_worst_body']} (smallest eigenvalue {v['theorem1_margin_min']:.4g}); what the runs did "
                "is in the scenario section"))
        recs = list(scenario_runs.records)
        held = [r for r in recs if r["assumption"]["held_throughout"]]
        if not held:
            return claim.result("inconclusive", samples=0, seed=scenario_runs.seed,
                                details={"space": _space(inp, scenario_runs), "runs": len(recs)},
                                message=(f"no run kept R_l^T R_i + R_i^T R_l positive definite throughout "
                                         f"(0/{len(recs)}; at t = 0 the initial condition's smallest margin is "
                                         f"{v['initial_assumption_margin']:.3g}): Theorem 2 says nothing about "
                                         "these runs"))
        return _sync_verdict(claim, budget, inp, scenario_runs, held, meets_rule=True,
                             what="runs whose assumption held throughout",
                             because="Theorem 2's gain rule and assumption held along it")

    return check


def _w_monotone(claim: Claim, inp: ScenarioInput):
    def check(budget: Budget, *, scenario_conditions: Conditions, scenario_runs: ScenarioRuns) -> ClaimResult:
        v = scenario_conditions.values
        note = "" if v["W_rule_met"] else (
            f" (the gains miss the W rule K_D,i + P_i >= k_P T |N_i| I at body {v['W_worst_body']}, margin "
            f"{v['W_margin_min']:.4g}: nothing guarantees dW/dt <= 0)")
        res = check_nonpositive(claim, budget, scenario_runs.functional, "dWdt", note=note)
        details = {**res.details, "strategy": _space(inp, scenario_runs), "space": _space(inp, scenario_runs),
                   "W_rule_met": v["W_rule_met"],
                   "W_margin_min": v["W_margin_min"]}
        return replace(res, details=details)

    return check


def claims_for(inp: ScenarioInput) -> list[Claim]:
    """The scenario's claims, in ledger order (Theorem 1 on a tree, Theorem 2 on a cyclic graph).

    >>> from attsync_verify.sim.presets import preset
    >>> from attsync_verify.ledger.evidence.scenario import ScenarioInput
    >>> [c.id for c in claims_for(ScenarioInput.build(preset("paper-sim2")))]
    ['scenario.local_stability', 'scenario.theorem1', 'scenario.W_nonincreasing']
    """
    sc = inp.scenario
    name, T = sc.name, sc.system.delay
    local = Claim("scenario.local_stability", "scenario", "linearization",
                  f"synchronization of {name} is locally exponentially stable at its delay T = {T:g} s (every "
                  "non-zero characteristic root of the linearization has Re s < 0)",
                  "Chebyshev collocation of the DDE generator (orders N, N + 8, N + 16) and bordered Newton",
                  source="finding", requires=("scenario_stability",))
    local = replace(local, check=_local(local, inp))
    if sc.system.network.is_tree:
        thm = Claim("scenario.theorem1", "scenario", "Thm 1",
                    f"Theorem 1 on {name}: the graph is a tree and, when K_D,i >= T k_P |N_i| I, every run "
                    "synchronizes (skew_vee(R_j^T R_i) -> 0)",
                    "simulation of the initial condition and random starts; settled non-synchronized runs "
                    "confirmed at dt, dt/2, dt/4", source="paper",
                    requires=("scenario_conditions", "scenario_runs"))
        thm = replace(thm, check=_theorem1(thm, inp))
    else:
        thm = Claim("scenario.theorem2", "scenario", "Thm 2",
                    f"Theorem 2 on {name}: with K_D,i >= T k_P |N_i| I, every run along which R_l^T R_i + "
                    "R_i^T R_l stays positive definite synchronizes",
                    "simulation of the initial condition and random starts; the assumption's margin at every "
                    "sample; settled non-synchronized runs confirmed at dt, dt/2, dt/4", source="paper",
                    requires=("scenario_conditions", "scenario_runs"))
        thm = replace(thm, check=_theorem2(thm, inp))
    w = Claim("scenario.W_nonincreasing", "scenario", "W",
              f"the corrected functional W = V + (k_P/2) sum_i sum_(j in N_i) Q_j is non-increasing along every run "
              f"of {name} (dW/dt <= 0)",
              "dW/dt at every sample of dt; positive values above 100x rounding re-run at dt, dt/2, dt/4",
              source="finding", requires=("scenario_conditions", "scenario_runs"))
    w = replace(w, check=_w_monotone(w, inp))
    return [local, thm, w]
