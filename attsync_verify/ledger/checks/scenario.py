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
``scenario.W_nonincreasing``  the corrected functional W is non-increasing along every run;
``scenario.certificate``      every run that an a-priori certificate (docs/certificates.md) certifies, the
                              initial condition included when W(0) is below a threshold, keeps that
                              certificate's guarantee at every sample and synchronizes (the check of
                              ``certificates.soundness``, on the scenario's runs; ``certificate-case``);
``scenario.no_stable_twisted`` (cycle graphs) no twisted state about ``e_z`` is locally stable; violated
                              by a stable one, an exact object (sympy-proved equilibrium) whose root count
                              is certified in ball arithmetic (``scenario.twisted``, replayed by
                              :func:`replay_twisted_case`).
"""

from __future__ import annotations

from dataclasses import replace


from ..._version import __version__
from ...analysis import certified as ce
from ...analysis.equilibria import ring_order
from ...search import CASE_KIND
from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.scenario import (Conditions, ScenarioCertificate, ScenarioEquilibria, ScenarioInput, ScenarioRuns,
                                 ScenarioStability, runs_space)
from ..evidence.scenario_equilibria import twisted_rows
from ..evidence.searches import case_system
from .certificates import check_soundness
from .functional import check_nonpositive
from .stability import linear_case, replay_linear_case
from .theorem2 import persistence

__all__ = ["claims_for", "run_case", "certificate_check", "twisted_check", "twisted_case", "replay_twisted_case",
           "CLAIM_IDS", "REPLAYERS", "TWISTED_CASE"]

CLAIM_IDS = ("scenario.local_stability", "scenario.theorem1", "scenario.theorem2", "scenario.W_nonincreasing",
             "scenario.certificate", "scenario.no_stable_twisted")
TWISTED_CASE = "scenario.twisted"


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
            cert = ce.certify_synchronization(system, a)
            details["ball_arithmetic"] = cert
            head = (f"spectral abscissa {a:.6g} (error estimate {err:.1e}); rightmost root {root}; 3 simple zero "
                    "roots (the common rotation) excluded")
            if cert["certified"]:
                return claim.result("proved", samples=1, worst_margin=cert["delta"], certificate="exact",
                                    details=details,
                                    message=(f"{head}; certified: the argument principle in ball arithmetic "
                                             f"({cert['split']}) counts {cert['zeros_in_half_plane']} roots in "
                                             f"Re s >= -{cert['delta']:.3g}, all 3 at 0"))
            return claim.result("holds-on-samples", samples=1, worst_margin=-a, tolerance=err,
                                details={**details, "space": "one deterministic spectral computation (not certified: "
                                                             f"{cert['reason']})"},
                                message=f"{head}; not certified in ball arithmetic: {cert['reason']}")
        if a > 10 * err:
            blocks, split = ce.synchronization_blocks(system)
            kr = ce.certify_root(blocks, complex(r0["re"], r0["im"]))
            exact = bool(kr["certified"] and kr["re_lower"] > 0)
            details["krawczyk"] = {**kr, "split": split,
                                   "meaning": "K(X) inside X: det Delta has exactly one zero in X, with Re s >= re_lower"}
            how = (f"; certified: a Krawczyk box ({split}) holds exactly one root, with Re s >= {kr['re_lower']:.6g} > 0"
                   if exact else "; the root is not certified in ball arithmetic")
            return claim.result("violated", samples=1, worst_margin=-a, tolerance=err,
                                certificate="exact" if exact else "numerical",
                                counterexample=linear_case(system, claim=claim.id), details=details,
                                message=(f"spectral abscissa {a:.6g} > 0 (error estimate {err:.1e}): rightmost root "
                                         f"{root} in the right half plane{how}"))
        return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                            message=f"spectral abscissa {a:.3g} is within 10x its error estimate {err:.1e} of 0")

    return check


def _sync_verdict(claim: Claim, budget: Budget, inp: ScenarioInput, runs: ScenarioRuns, subset: list, *,
                  meets_rule: bool, what: str, because: str) -> ClaimResult:
    """holds-on-samples when every run of ``subset`` synchronized; violated for a settled
    unsynchronized equilibrium that persists at dt, dt/2, dt/4 beyond 10x its error; else inconclusive."""
    N = len(subset)
    eps = float(runs.criteria["eps_angle_deg"])
    details = {"space": runs_space(inp, runs), "runs": N, "which_runs": what, "failure_rate_bound_95": min(1.0, 3.0 / N),
               "definition": subset[0]["sync"]["definition"]}
    unsync = [r for r in subset if not r["sync"]["synchronized"]]
    if not unsync:
        worst = max(r["sync"]["max_edge_angle_deg"] for r in subset)
        return claim.result("holds-on-samples", samples=N, seed=runs.seed, worst_margin=eps - worst, tolerance=eps,
                            details=details,
                            message=(f"{N}/{N} {what} synchronized (largest edge angle over the final window "
                                     f"{worst:.2g} deg < {eps:g} deg)"))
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
                                details={"space": runs_space(inp, scenario_runs), "runs": len(recs)},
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
        details = {**res.details, "strategy": runs_space(inp, scenario_runs), "space": runs_space(inp, scenario_runs),
                   "W_rule_met": v["W_rule_met"],
                   "W_margin_min": v["W_margin_min"]}
        return replace(res, details=details)

    return check


def certificate_check(claim: Claim, inp: ScenarioInput, *, threshold_factor: float = 1.0):
    """The check of ``scenario.certificate``: :func:`~attsync_verify.ledger.checks.certificates.check_soundness`
    on the scenario's runs (``threshold_factor`` 2 is the mutant: every threshold twice too large), with the
    initial condition's own certificate in front. ``not-checked`` when no run is certified (the reason: W(0)
    above every threshold, or gains below the W rule).

    Parameters
    ----------
    claim : Claim
    inp : ScenarioInput
    threshold_factor : float
        multiplies every threshold (1: the true check).

    Returns
    -------
    callable
        ``check(budget, *, scenario_certificate) -> ClaimResult``.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> inp = ScenarioInput.build(preset("paper-sim2"))
    >>> claim = claims_for(inp)[3]
    >>> claim.id, callable(certificate_check(claim, inp, threshold_factor=2.0))
    ('scenario.certificate', True)
    """

    def check(budget: Budget, *, scenario_certificate: ScenarioCertificate) -> ClaimResult:
        rec, runs = scenario_certificate.record, scenario_certificate.runs
        entries = [e for e in rec["certificates"] if e["threshold"] is not None]
        best = max(entries, key=lambda e: e["threshold"]) if entries else None
        ic = {"W0": rec["W0"], "certified": rec["certified"], "reason": rec["reason"],
              "best_certificate": None if best is None else best["name"],
              "best_threshold": None if best is None else best["threshold"],
              "largest_certified_cone_deg": rec["largest_certified_cone_deg"]}
        cone = rec["largest_certified_cone_deg"]
        w_max = rec["cone"]["w_max"]
        cone_txt = ("no cone certifies" if cone is None else
                    f"the largest certified cone is {cone:.4g} deg (rest history, "
                    + ("w_i = 0)" if w_max == 0 else f"|w_i| <= {w_max:g} rad/s)"))
        if threshold_factor == 1.0 and rec["rule"]["status"] != "strict":
            return claim.result("not-checked", details={"initial_condition": ic},
                                message=f"no certificate applies to {inp.scenario.name}: {rec['reason']}")
        res = check_soundness(claim, budget, runs, threshold_factor=threshold_factor)
        details = {**res.details, "initial_condition": ic}
        if res.details["certified_runs"] == 0:
            return claim.result("not-checked", details=details, message=(
                f"no run of {inp.scenario.name} is certified: the initial condition's W(0) = {rec['W0']:.6g} is not "
                f"below the largest threshold ({ic['best_certificate']}: {ic['best_threshold']:.6g}), and no random "
                f"start's is; {cone_txt}"))
        if rec["certified"]:
            e = next(e for e in rec["certificates"] if e["certified"])
            head = f"the initial condition is certified (W(0) = {rec['W0']:.6g} < {e['name']} {e['threshold']:.6g}); "
        else:
            head = f"the initial condition is not certified (W(0) = {rec['W0']:.6g}); "
        return replace(res, details=details, message=head + res.message)

    return check


def twisted_case(system, row: dict, *, claim: str) -> dict:
    """A replayable twisted-state case (``attsync-verify replay FILE``; :func:`replay_twisted_case`).

    Parameters
    ----------
    system : System
    row : dict
        a row of :func:`~attsync_verify.ledger.evidence.scenario_equilibria.twisted_rows`.
    claim : str

    Returns
    -------
    dict
        ``kind: "scenario.twisted"``, the graph, the system, ``q``, ``axis`` and the ``expected`` verdict,
        abscissa and certificate.

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.stability import paper_system
    >>> s = paper_system("ring:5", 1.0, K_D="theorem1")
    >>> case = twisted_case(s, twisted_rows(s, qs=[1])[0], claim="c")
    >>> case["kind"], case["q"], case["expected"]["verdict"]
    ('scenario.twisted', 1, 'stable')
    >>> replay_twisted_case(case)["matches_saved"]
    True
    """
    return {"kind": TWISTED_CASE, "claim": claim, "graph": system.network.name, "system": system.describe(),
            "q": row["q"], "axis": list(row["axis"]), "state": "R_i = exp(2 pi q i / n S(axis)), w = 0, constant history",
            "expected": {"verdict": row["spectrum"]["verdict"],
                         "spectral_abscissa": row["spectrum"]["spectral_abscissa"],
                         "certificate": dict(row["certificate"])}}


def replay_twisted_case(case: dict) -> dict:
    """Recompute the spectrum and the ball-arithmetic certificate of a saved twisted-state case.

    Parameters
    ----------
    case : dict
        from :func:`twisted_case`.

    Returns
    -------
    dict
        ``verdict``, ``spectral_abscissa``, ``error_estimate``, ``zero_roots``, ``certificate`` (its kind),
        ``certified``, ``locally_stable`` and ``matches_saved`` (same verdict, abscissa within 1e-9).

    Examples
    --------
    See :func:`twisted_case`.
    """
    system = case_system(case)
    (row,) = twisted_rows(system, qs=[int(case["q"])])
    sp, cert = row["spectrum"], row["certificate"]
    exp = case.get("expected", {})
    return {"graph": case["graph"], "q": row["q"], "axis": row["axis"], "verdict": sp["verdict"],
            "spectral_abscissa": sp["spectral_abscissa"], "error_estimate": sp["error_estimate"],
            "zero_roots": sp["zero_roots"]["count"], "certificate": cert["kind"], "certified": cert["certified"],
            "locally_stable": sp["verdict"] == "stable",
            "matches_saved": bool(sp["verdict"] == exp.get("verdict") and
                                  abs(sp["spectral_abscissa"] - exp.get("spectral_abscissa", float("nan"))) <= 1e-9)}


REPLAYERS = {TWISTED_CASE: replay_twisted_case}


def _root(sp: dict) -> str:
    r0 = sp["rightmost_roots"][0] if sp["rightmost_roots"] else None
    return "none" if r0 is None else f"{r0['re']:.6g} +/- {abs(r0['im']):.6g}i"


def twisted_check(claim: Claim, inp: ScenarioInput):
    """The check of ``scenario.no_stable_twisted`` over the rows of ``scenario_equilibria.twisted``.

    ``violated`` by the smallest stable winding (``exact`` when its argument-principle count is certified,
    ``numerical`` when only its abscissa is 10x beyond its error estimate); ``inconclusive`` when a state
    is degenerate or an abscissa is within 10x its error of 0; ``proved`` (``exact``) when every state is
    unstable with a certified Krawczyk root, else ``holds-on-samples`` over the states.

    Parameters
    ----------
    claim : Claim
    inp : ScenarioInput

    Returns
    -------
    callable
        ``check(budget, *, scenario_equilibria) -> ClaimResult``.

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.scenario import ScenarioEquilibria
    >>> from attsync_verify.ledger.evidence.stability import paper_system
    >>> from attsync_verify.sim.scenario import scenario_from_dict
    >>> inp = ScenarioInput.build(scenario_from_dict({"network": {"topology": "ring:3"}, "delay": {"T": 1.0}}))
    >>> claim = claims_for(inp)[-1]
    >>> eq = ScenarioEquilibria(order=(0, 1, 2), twisted=tuple(twisted_rows(inp.scenario.system)), reached=(),
    ...                         classes=())
    >>> twisted_check(claim, inp)(Budget(samples=1, level="quick"), scenario_equilibria=eq).verdict
    'proved'
    """

    def check(budget: Budget, *, scenario_equilibria: ScenarioEquilibria) -> ClaimResult:
        system = inp.scenario.system
        rows = list(scenario_equilibria.twisted)
        table = [{"q": r["q"], "edge_angle_deg": r["edge_angle_deg"], "verdict": r["spectrum"]["verdict"],
                  "spectral_abscissa": r["spectrum"]["spectral_abscissa"],
                  "error_estimate": r["spectrum"]["error_estimate"], "certificate": dict(r["certificate"])}
                 for r in rows]
        note = rows[0]["spectrum"]["axis_note"] if rows else ""
        details = {"twisted_states": table, "axis": "e_z (frame of the inertias)", "axis_note": note,
                   "method": "linearization about each twisted state (exact Fourier split where the bodies are equal), "
                             "collocation + Newton; ball arithmetic: argument-principle count (stable), Krawczyk "
                             "enclosure (unstable), exact rank of Delta(0) (degenerate)"}
        N = len(rows)
        for r in rows:
            sp, cert = r["spectrum"], r["certificate"]
            a, err = sp["spectral_abscissa"], sp["error_estimate"]
            if sp["verdict"] != "stable":
                continue
            case = twisted_case(system, r, claim=claim.id)
            msg = (f"twisted:{r['q']} (every edge at {r['edge_angle_deg']:.4g} deg, w = 0) is a locally stable "
                   f"equilibrium: spectral abscissa {a:.6g} (rightmost root {_root(sp)}), the "
                   f"{sp['zero_roots']['count']} zero roots those of its manifold of equilibria")
            if cert["certified"]:
                return claim.result("violated", samples=N, worst_margin=a, tolerance=err, certificate="exact",
                                    counterexample=case, details=details,
                                    message=msg + (f"; certified: the argument principle in ball arithmetic counts "
                                                   f"{cert['zeros_in_half_plane']} roots in Re s >= -{cert['delta']:.3g}, "
                                                   f"all at 0; an open set of starts never synchronizes"))
            if -a > 10 * err:
                return claim.result("violated", samples=N, worst_margin=a, tolerance=err, certificate="numerical",
                                    counterexample=case, details=details,
                                    message=msg + f" (error estimate {err:.1e}; not certified: {cert.get('reason', '')})")
            return claim.result("inconclusive", samples=N, worst_margin=a, tolerance=err, details=details,
                                message=f"twisted:{r['q']} looks stable but its abscissa {a:.3g} is within 10x its "
                                        f"error estimate {err:.1e} of 0")
        open_ = [r for r in rows if r["spectrum"]["verdict"] == "degenerate"
                 or not r["spectrum"]["spectral_abscissa"] > 10 * r["spectrum"]["error_estimate"]]
        if open_:
            r = open_[0]
            zr = r["spectrum"]["zero_roots"]
            why = zr["reasons"][-1]["reason"] if zr["extra"] else \
                f"abscissa {r['spectrum']['spectral_abscissa']:.3g} within 10x its error of 0"
            return claim.result("inconclusive", samples=N, details=details,
                                message=f"the linearization does not decide twisted:{r['q']} "
                                        f"({r['spectrum']['verdict']}): {why}")
        worst = min(r["spectrum"]["spectral_abscissa"] for r in rows)
        msg = (f"every twisted state q = 1..{rows[-1]['q']} is unstable (smallest abscissa {worst:.6g} > 0)"
               + ("" if note.startswith("isotropic") else
                  "; with anisotropic inertias other axes have other spectra: this covers e_z"))
        if all(r["certificate"]["certified"] for r in rows):
            return claim.result("proved", certificate="exact", samples=N, worst_margin=worst, details=details,
                                message=msg + "; each certified by a Krawczyk enclosure of a root with Re s > 0")
        return claim.result("holds-on-samples", samples=N, worst_margin=worst, details={**details, "space": (
            f"the {N} twisted states about e_z")}, message=msg + " (not all certified in ball arithmetic)")

    return check


def claims_for(inp: ScenarioInput) -> list[Claim]:
    """The scenario's claims, in ledger order (Theorem 1 on a tree, Theorem 2 on a cyclic graph).

    >>> from attsync_verify.sim.presets import preset
    >>> from attsync_verify.ledger.evidence.scenario import ScenarioInput
    >>> [c.id for c in claims_for(ScenarioInput.build(preset("paper-sim2")))]
    ['scenario.local_stability', 'scenario.theorem1', 'scenario.W_nonincreasing', 'scenario.certificate']
    """
    sc = inp.scenario
    name, T = sc.name, sc.system.delay
    local = Claim("scenario.local_stability", "scenario", "linearization",
                  f"synchronization of {name} is locally exponentially stable at its delay T = {T:g} s (every "
                  "non-zero characteristic root of the linearization has Re s < 0)",
                  "Chebyshev collocation of the DDE generator (orders N, N + 8, N + 16) and bordered Newton; "
                  "the root count certified by the argument principle in ball arithmetic",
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
    cert = Claim("scenario.certificate", "scenario", "W(0)",
                 f"every run of {name} that an a-priori certificate certifies (the W rule strict and W(0) below the "
                 "certificate's threshold; docs/certificates.md) keeps the certificate's guarantee at every sample "
                 "and synchronizes",
                 "W(0) of every run (history integrals in closed form), every certificate's threshold; the guarantee's "
                 "least margin at every sample; failing runs re-run over 4x the horizon and at dt, dt/2, dt/4",
                 source="finding", requires=("scenario_certificate",),
                 latex=r"W(0) < \text{threshold} \;\Rightarrow\; R_j^\top R_i \to I")
    out = [local, thm, w, replace(cert, check=certificate_check(cert, inp))]
    if ring_order(sc.system.network) is not None:
        tw = Claim("scenario.no_stable_twisted", "scenario", "twisted",
                   f"no twisted equilibrium R_i = exp(2 pi q i / n S(e_z)), w = 0 (1 <= q < n/2) of {name} is locally "
                   "stable (else an open set of starts never synchronizes)",
                   "spectrum of the linearization about each twisted state; ball-arithmetic certificates",
                   source="finding", requires=("scenario_equilibria",),
                   latex=r"\alpha(\text{twisted}_q) \ge 0,\ 1 \le q < \tfrac{n}{2}")
        out.append(replace(tw, check=twisted_check(tw, inp)))
    return out

