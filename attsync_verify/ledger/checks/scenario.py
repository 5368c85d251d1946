"""The verdicts of a scenario report: the paper's theorems and the toolkit's findings, applied to
ONE user's system (``attsync-verify report --scenario FILE.toml``, :func:`attsync_verify.verify`).

One spec per claim, here (:data:`SPECS`); :func:`claims_for` picks those that apply to a scenario and writes
its name and delay into their statements (:func:`scenario_claim`). They read the evidence of
:mod:`attsync_verify.ledger.evidence.scenario` and are not part of the paper's ledger, so this module is not
one of ``CHECK_MODULES`` and exposes no ``CLAIMS``. Counterexamples use the existing replayable kinds:
``stability.linear`` (local instability), ``search-case`` (a run that settles away from synchronization
although the theorem's hypotheses held, confirmed at dt, dt/2, dt/4), ``functional-case`` (dW/dt > 0,
confirmed at dt, dt/2, dt/4), ``certificate-case``, and ``scenario.twisted`` (a stable twisted state,
replayed by :func:`replay_twisted_case`).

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
                              ``certificates.soundness``, on the scenario's runs);
``scenario.no_stable_twisted`` (cycle graphs) no twisted state about ``e_z`` is locally stable; violated
                              by a stable one, an exact object (sympy-proved equilibrium) whose root count
                              is certified in ball arithmetic.

The mutants of the specs are stated for the reference scenario :data:`REFERENCE_SCENARIO` (ring:7 at T = 2 s,
where twisted:1 is stable and six of the starts settle there); tests/test_scenario_report.py runs them on it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any

from ...analysis import certified as ce
from ...analysis.equilibria import ring_order
from ...core.system import System
from ...search import CASE_KIND, persistence_of
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.scenario import Conditions, ScenarioCertificate, ScenarioEquilibria, ScenarioInput, ScenarioStability
from ..evidence.scenario_equilibria import Enclosure, Spectrum, TwistedState, twisted_rows
from ..evidence.scenario_runs import ScenarioRun, ScenarioRuns, search_case
from ..evidence.searches import case_system
from ..notation import RULE, W_DEF, skew_vee
from .certificates import check_soundness, replay_certificate_case
from .functional import check_nonpositive
from .functional_cases import replay_case as replay_functional_case
from .stability import linear_case, replay_linear_case
from .theorem2 import replay_case as replay_search_case

__all__ = ["LOCAL_STABILITY", "THEOREM1", "THEOREM2", "W_NONINCREASING", "CERTIFICATE", "NO_STABLE_TWISTED", "SPECS",
           "CLAIM_IDS", "TWISTED_CASE", "REFERENCE_SCENARIO", "RUN_SELECTORS", "Relabel",
           "scenario_claim", "claims_for", "check_local_stability", "check_theorem1", "check_theorem2",
           "sync_verdict", "check_W_nonincreasing", "check_certificate", "check_no_stable_twisted",
           "twisted_case", "replay_twisted_case"]

TWISTED_CASE = "scenario.twisted"
#: The scenario the specs' mutants are stated for.
REFERENCE_SCENARIO = "examples/ring7.toml"


def scenario_claim(spec: Claim, inp: ScenarioInput) -> Claim:
    """The spec with the scenario's name and delay written into its statement (``{name}``, ``{delay}``)."""
    sc = inp.scenario
    return replace(spec, statement=spec.statement.format(name=sc.name, delay=sc.system.delay))


# ----------------------------------------------------------------------------- local stability

def check_local_stability(budget: Budget, *, scenario_input: ScenarioInput, scenario_stability: ScenarioStability,
                          abscissa_factor: float = 1.0) -> ClaimResult:
    """``proved`` (exact) when the abscissa is below -10x its error estimate and the argument principle in
    ball arithmetic counts only the 3 zero roots in ``Re s >= abscissa / 2``; ``violated`` (exact with a
    Krawczyk enclosure of the rightmost root in ``Re s > 0``, else numerical) when it is above 10x its error;
    else ``holds-on-samples`` or ``inconclusive``. ``abscissa_factor`` (a mutant: 4) asks the ball arithmetic
    to confirm an abscissa that many times further left than the spectrum's."""
    del budget  # deterministic: one spectral computation
    claim = scenario_claim(LOCAL_STABILITY, scenario_input)
    system = scenario_input.scenario.system
    stab = scenario_stability
    rep = replay_linear_case(linear_case(system, claim=claim.id))
    a, a16 = stab.spectral_abscissa, rep["abscissa_order_plus_16"]
    # error estimate: the change of the abscissa at collocation orders N + 8 and N + 16 (Newton refines every
    # root to a step of 1e-14). Not the replay's sigma_min term: for the 1x1 blocks of uniform gains on a
    # regular graph (rings) that relative singular value is 1 by definition.
    err = max(stab.max_root_change or 0.0, abs(a - a16)) + 1e-13 * max(1.0, abs(a))
    zero = stab.zero_roots
    r0 = stab.rightmost_roots[0] if stab.rightmost_roots else None
    root = "none" if r0 is None else r0.text
    details: dict[str, Any] = {
        "spectral_abscissa": a, "error_estimate": err, "abscissa_order_plus_16": a16, "rightmost_root": root,
        "zero_roots": zero.as_dict(), "collocation_order": stab.collocation_order,
        "method": "Chebyshev collocation of the DDE generator at N and N + 8, bordered Newton refinement"}
    if not stab.newton_converged:
        return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                            message="Newton refinement of a rightmost root did not converge")
    if zero.count != 3 or not zero.algebraically_simple:
        return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                            message=f"{zero.count} zero roots (expected 3, simple): the linear model fails "
                                    "a consistency check")
    if a < -10 * err:
        count = Enclosure.of(ce.certify_synchronization(system, a * abscissa_factor))
        details["ball_arithmetic"] = count.as_dict()
        head = (f"spectral abscissa {a:.6g} (error estimate {err:.1e}); rightmost root {root}; 3 simple zero "
                "roots (the common rotation) excluded")
        if count.certified:
            return claim.result("proved", samples=1, worst_margin=count.delta, certificate="exact", details=details,
                                message=(f"{head}; certified: the argument principle in ball arithmetic "
                                         f"({count.split}) counts {count.zeros_in_half_plane} roots in "
                                         f"Re s >= -{count.delta:.3g}, all 3 at 0"))
        return claim.result("holds-on-samples", samples=1, worst_margin=-a, tolerance=err,
                            details={**details, "space": "one deterministic spectral computation (not certified: "
                                                         f"{count.reason})"},
                            message=f"{head}; not certified in ball arithmetic: {count.reason}")
    if a > 10 * err and r0 is not None:
        blocks, split = ce.synchronization_blocks(system)
        box = Enclosure.of(ce.certify_root(blocks, complex(r0.re, r0.im)))
        exact = bool(box.certified and box.re_lower is not None and box.re_lower > 0)
        details["krawczyk"] = {**box.as_dict(), "split": split,
                               "meaning": "K(X) inside X: det Delta has exactly one zero in X, with Re s >= re_lower"}
        how = (f"; certified: a Krawczyk box ({split}) holds exactly one root, with Re s >= {box.re_lower:.6g} > 0"
               if exact else "; the root is not certified in ball arithmetic")
        return claim.result("violated", samples=1, worst_margin=-a, tolerance=err,
                            certificate="exact" if exact else "numerical",
                            counterexample=linear_case(system, claim=claim.id), details=details,
                            message=(f"spectral abscissa {a:.6g} > 0 (error estimate {err:.1e}): rightmost root "
                                     f"{root} in the right half plane{how}"))
    return claim.result("inconclusive", samples=1, worst_margin=-a, tolerance=err, details=details,
                        message=f"spectral abscissa {a:.3g} is within 10x its error estimate {err:.1e} of 0")


# ----------------------------------------------------------------------------- Theorems 1 and 2 on the runs

#: The runs a :class:`Relabel` mutant may pick: the first that settled at a twisted state, the initial condition.
RUN_SELECTORS: Mapping[str, Callable[[ScenarioRun], bool]] = MappingProxyType({
    "first twisted": lambda r: r.twisted_q is not None,
    "initial condition": lambda r: r.index == 0,
})


@dataclass(frozen=True)
class Relabel:
    """A deliberately wrong label on one run (a mutant of the theorems' checks): the run ``run`` (a key of
    :data:`RUN_SELECTORS`) said to keep Theorem 2's assumption throughout (``held_throughout``) or to settle at
    an unsynchronized equilibrium (``settled_unsynchronized``)."""

    run: str
    held_throughout: bool | None = None
    settled_unsynchronized: bool = False

    def apply(self, runs: tuple[ScenarioRun, ...]) -> tuple[ScenarioRun, ...]:
        k = next(i for i, r in enumerate(runs) if RUN_SELECTORS[self.run](r))
        r = runs[k]
        if self.held_throughout is not None:
            r = replace(r, assumption=replace(r.assumption, held_throughout=self.held_throughout))
        if self.settled_unsynchronized:
            r = replace(r, sync=replace(r.sync, synchronized=False, settled_unsynchronized=True, state="equilibrium"))
        return runs[:k] + (r,) + runs[k + 1:]


def runs_sampling(runs: ScenarioRuns, subset: list[ScenarioRun]) -> dict[str, Any]:
    """How a scenario row over ``subset`` of its runs was sampled: the scenario's own initial condition (run 0,
    one fixed point) and the random starts (i.i.d. draws of the scenario's distribution, ``runs.distribution``)."""
    fixed = sum(1 for r in subset if r.index == 0)
    counts = (("the scenario's initial condition", "grid", fixed),
              (f"random starts ({runs.distribution})", "random", len(subset) - fixed))
    fams: list[dict[str, Any]] = [{"family": f, "kind": k, "N": n} for f, k, n in counts if n > 0]
    if len(fams) == 1:
        return {"sampling_kind": fams[0]["kind"]}
    return {"sampling_kind": "mixed", "families": fams}


def sync_verdict(claim: Claim, inp: ScenarioInput, runs: ScenarioRuns, subset: list[ScenarioRun], *,
                 meets_rule: bool, what: str, because: str) -> ClaimResult:
    """The one decision of both theorems' checks: ``holds-on-samples`` when every run of ``subset``
    synchronized; ``violated`` for a settled unsynchronized equilibrium that persists at dt, dt/2, dt/4 beyond
    10x its error; else ``inconclusive``."""
    N = len(subset)
    eps = float(runs.criteria.eps_angle_deg)
    details: dict[str, Any] = {"space": runs.space, "runs": N, "which_runs": what,
                               "definition": subset[0].sync.definition, **runs_sampling(runs, subset)}
    unsync = [r for r in subset if not r.sync.synchronized]
    if not unsync:
        worst = max(r.sync.max_edge_angle_deg or 0.0 for r in subset)
        return claim.result("holds-on-samples", samples=N, seed=runs.seed, worst_margin=eps - worst, tolerance=eps,
                            details=details,
                            message=(f"{N}/{N} {what} synchronized (largest edge angle over the final window "
                                     f"{worst:.2g} deg < {eps:g} deg)"))
    tried = []
    for r in [r for r in unsync if r.sync.settled_unsynchronized][:2]:
        case = search_case(inp.scenario, runs, r, meets_rule=meets_rule, label="counterexample")
        p = persistence_of(case)
        tried.append({"run": r.label, **p.to_json()})
        if p.confirmed and p.max_edge_angle_deg is not None:
            return claim.result(
                "violated", samples=N, seed=runs.seed, certificate="numerical",
                counterexample={**case, "persistence": p.to_json()},
                worst_margin=eps - p.max_edge_angle_deg[0], tolerance=p.error_estimate_deg,
                details={**details, "confirmations": tried},
                message=(f"{r.label} settles at edge angles {', '.join(f'{x:.1f}' for x in p.edge_angles_deg_final)} "
                         f"deg at dt, dt/2 and dt/4 (distance {p.violation_deg:.3g} deg vs error estimate "
                         f"{p.error_estimate_deg:.1e}) although {because}"))
    states = sorted({r.sync.state for r in unsync})
    return claim.result("inconclusive", samples=N, seed=runs.seed, details={**details, "confirmations": tried},
                        message=(f"{len(unsync)}/{N} {what} had not synchronized by t_end = {runs.t_end:g} s "
                                 f"(states: {', '.join(states)}) and none is a confirmed equilibrium: a longer "
                                 "horizon ([integration] t_end) is needed for a verdict"))


def check_theorem1(budget: Budget, *, scenario_input: ScenarioInput, scenario_conditions: Conditions,
                   scenario_runs: ScenarioRuns, relabel: Relabel | None = None) -> ClaimResult:
    """Theorem 1 on a tree: every run synchronizes (:func:`sync_verdict`); ``not-checked`` below its rule."""
    del budget  # the runs are the evidence's
    claim = scenario_claim(THEOREM1, scenario_input)
    cond = scenario_conditions
    if not cond.theorem1_rule_met:
        return claim.result("not-checked", message=(
            f"Theorem 1 does not apply: its rule K_D,i >= T k_P |N_i| I fails at body {cond.theorem1_worst_body} "
            f"(smallest eigenvalue of K_D,i - T k_P |N_i| I: {cond.theorem1_margin_min:.4g}); what the runs did is "
            "in the scenario section"))
    runs = scenario_runs.runs if relabel is None else relabel.apply(scenario_runs.runs)
    return sync_verdict(claim, scenario_input, scenario_runs, list(runs), meets_rule=True, what="runs",
                        because="Theorem 1's hypotheses hold")


def check_theorem2(budget: Budget, *, scenario_input: ScenarioInput, scenario_conditions: Conditions,
                   scenario_runs: ScenarioRuns, relabel: Relabel | None = None) -> ClaimResult:
    """Theorem 2: every run whose assumption held throughout synchronizes (:func:`sync_verdict`);
    ``not-checked`` below its gain rule, ``inconclusive`` when no run kept the assumption."""
    del budget  # the runs are the evidence's
    claim = scenario_claim(THEOREM2, scenario_input)
    cond = scenario_conditions
    if not cond.theorem1_rule_met:
        return claim.result("not-checked", message=(
            f"Theorem 2 does not apply: its gain rule K_D,i >= T k_P |N_i| I fails at body {cond.theorem1_worst_body} "
            f"(smallest eigenvalue {cond.theorem1_margin_min:.4g}); what the runs did is in the scenario section"))
    runs = scenario_runs.runs if relabel is None else relabel.apply(scenario_runs.runs)
    held = [r for r in runs if r.assumption.held_throughout]
    if not held:
        return claim.result("inconclusive", samples=0, seed=scenario_runs.seed,
                            details={"space": scenario_runs.space, "runs": len(runs)},
                            message=(f"no run kept R_l^T R_i + R_i^T R_l positive definite throughout "
                                     f"(0/{len(runs)}; at t = 0 the initial condition's smallest margin is "
                                     f"{cond.initial_assumption_margin:.3g}): Theorem 2 says nothing about these "
                                     "runs"))
    return sync_verdict(claim, scenario_input, scenario_runs, held, meets_rule=True,
                        what="runs whose assumption held throughout",
                        because="Theorem 2's gain rule and assumption held along it")


# ----------------------------------------------------------------------------- W and the certificates

def check_W_nonincreasing(budget: Budget, *, scenario_input: ScenarioInput, scenario_conditions: Conditions,
                          scenario_runs: ScenarioRuns) -> ClaimResult:
    """:func:`~attsync_verify.ledger.checks.functional.check_nonpositive` of dW/dt on the scenario's runs."""
    claim = scenario_claim(W_NONINCREASING, scenario_input)
    cond = scenario_conditions
    note = "" if cond.W_rule_met else (
        f" (the gains miss the W rule K_D,i + P_i >= k_P T |N_i| I at body {cond.W_worst_body}, margin "
        f"{cond.W_margin_min:.4g}: nothing guarantees dW/dt <= 0)")
    res = check_nonpositive(claim, budget, scenario_runs.functional, "dWdt", note=note)
    how = runs_sampling(scenario_runs, list(scenario_runs.runs)) if res.samples == len(scenario_runs.runs) else {}
    details = {k: v for k, v in res.details.items() if not (how and k in ("sampling_kind", "families"))}
    return replace(res, details={**details, "strategy": scenario_runs.space, "space": scenario_runs.space,
                                 "W_rule_met": cond.W_rule_met, "W_margin_min": cond.W_margin_min, **how})


def check_certificate(budget: Budget, *, scenario_input: ScenarioInput, scenario_certificate: ScenarioCertificate,
                      threshold_factor: float = 1.0) -> ClaimResult:
    """:func:`~attsync_verify.ledger.checks.certificates.check_soundness` on the scenario's runs, with the
    initial condition's certificate stated first; ``not-checked`` when no certificate applies or no run is
    certified. ``threshold_factor`` 2 is the mutant of issue 13 (every threshold twice too large; its
    reference is a start just above the level-set threshold, tests/test_scenario_report.py)."""
    claim = scenario_claim(CERTIFICATE, scenario_input)
    name = scenario_input.scenario.name
    c = scenario_certificate.initial
    best = c.best
    ic = {"W0": c.W0, "certified": c.certified, "reason": c.reason,
          "best_certificate": None if best is None else best.name,
          "best_threshold": None if best is None else best.threshold,
          "largest_certified_cone_deg": c.largest_certified_cone_deg}
    cone = c.largest_certified_cone_deg
    cone_txt = ("no cone certifies" if cone is None else
                f"the largest certified cone is {cone:.4g} deg (rest history, "
                + ("w_i = 0)" if c.cone_w_max == 0 else f"|w_i| <= {c.cone_w_max:g} rad/s)"))
    if threshold_factor == 1.0 and c.rule_status != "strict":
        return claim.result("not-checked", details={"initial_condition": ic},
                            message=f"no certificate applies to {name}: {c.reason}")
    res = check_soundness(claim, budget, scenario_certificate.runs, threshold_factor=threshold_factor)
    details = {**res.details, "initial_condition": ic}
    if not res.samples:  # no certified run
        largest = "no certificate has a threshold" if best is None else f"{best.name}: {best.threshold:.6g}"
        return claim.result("not-checked", details=details, message=(
            f"no run of {name} is certified: the initial condition's W(0) = {c.W0:.6g} is not below the largest "
            f"threshold ({largest}), and no random start's is; {cone_txt}"))
    e = c.certifying
    head = (f"the initial condition is certified (W(0) = {c.W0:.6g} < {e.name} {e.threshold:.6g}); "
            if c.certified and e is not None else f"the initial condition is not certified (W(0) = {c.W0:.6g}); ")
    return replace(res, details=details, message=head + res.message)


# ----------------------------------------------------------------------------- twisted states

def twisted_case(system: System, row: TwistedState, *, claim: str) -> dict:
    """A replayable twisted-state case (``attsync-verify replay FILE``; :func:`replay_twisted_case`): ``kind:
    "scenario.twisted"``, the graph, the system, ``q``, ``axis`` and the ``expected`` verdict, abscissa and
    enclosure."""
    return {"kind": TWISTED_CASE, "claim": claim, "graph": system.network.name, "system": system.describe(),
            "q": row.q, "axis": list(row.axis), "state": "R_i = exp(2 pi q i / n S(axis)), w = 0, constant history",
            "expected": {"verdict": row.spectrum.verdict, "spectral_abscissa": row.spectrum.spectral_abscissa,
                         "certificate": row.certificate.as_dict()}}


def replay_twisted_case(case: dict) -> dict:
    """Recompute the spectrum and the ball-arithmetic enclosure of a saved twisted-state case.

    Returns
    -------
    dict
        ``verdict``, ``spectral_abscissa``, ``error_estimate``, ``zero_roots``, ``certificate`` (its kind),
        ``certified``, ``locally_stable`` and ``matches_saved`` (same verdict, abscissa within 1e-9).
    """
    system = case_system(case)
    (row,) = twisted_rows(system, qs=[int(case["q"])])
    sp, cert = row.spectrum, row.certificate
    exp = case.get("expected", {})
    return {"graph": case["graph"], "q": row.q, "axis": list(row.axis), "verdict": sp.verdict,
            "spectral_abscissa": sp.spectral_abscissa, "error_estimate": sp.error_estimate,
            "zero_roots": sp.zero_roots.count, "certificate": cert.kind, "certified": cert.certified,
            "locally_stable": sp.verdict == "stable",
            "matches_saved": bool(sp.verdict == exp.get("verdict") and
                                  abs(sp.spectral_abscissa - exp.get("spectral_abscissa", math.nan)) <= 1e-9)}


def _root(sp: Spectrum) -> str:
    return sp.rightmost_roots[0].text if sp.rightmost_roots else "none"


def _twisted_variant(rows: tuple[TwistedState, ...], verdicts: tuple[tuple[int, str], ...],
                     uncertified: tuple[int, ...], windings: tuple[int, ...] | None) -> list[TwistedState]:
    """The rows a mutant sees: only ``windings``, some verdicts replaced, some enclosures dropped."""
    relabel = dict(verdicts)
    out = []
    for r in rows:
        if windings is not None and r.q not in windings:
            continue
        if r.q in relabel:
            r = replace(r, spectrum=replace(r.spectrum, verdict=relabel[r.q]))
        if r.q in uncertified:
            r = replace(r, certificate=Enclosure.missing("mutant"))
        out.append(r)
    return out


def check_no_stable_twisted(budget: Budget, *, scenario_input: ScenarioInput, scenario_equilibria: ScenarioEquilibria,
                            verdicts: tuple[tuple[int, str], ...] = (), uncertified: tuple[int, ...] = (),
                            windings: tuple[int, ...] | None = None) -> ClaimResult:
    """No twisted state about ``e_z`` is locally stable.

    ``violated`` by the smallest stable winding (``exact`` when its argument-principle count is certified,
    ``numerical`` when only its abscissa is 10x beyond its error estimate); ``inconclusive`` when a state is
    degenerate or an abscissa is within 10x its error of 0; ``proved`` (``exact``) when every state is unstable
    with a certified Krawczyk root, else ``holds-on-samples`` over the states. The mutants replace the verdict
    of some windings (``verdicts``: ``(q, verdict)`` pairs), drop their enclosures (``uncertified``) or keep only
    some ``windings``.
    """
    del budget  # deterministic: the spectra are the evidence's
    claim = scenario_claim(NO_STABLE_TWISTED, scenario_input)
    system = scenario_input.scenario.system
    rows = _twisted_variant(scenario_equilibria.twisted, verdicts, uncertified, windings)
    table = [{"q": r.q, "edge_angle_deg": r.edge_angle_deg, "verdict": r.spectrum.verdict,
              "spectral_abscissa": r.spectrum.spectral_abscissa, "error_estimate": r.spectrum.error_estimate,
              "certificate": r.certificate.as_dict()} for r in rows]
    note = rows[0].spectrum.axis_note if rows else ""
    details = {"twisted_states": table, "axis": "e_z (frame of the inertias)", "axis_note": note,
               "method": "linearization about each twisted state (exact Fourier split where the bodies are equal), "
                         "collocation + Newton; ball arithmetic: argument-principle count (stable), Krawczyk "
                         "enclosure (unstable), exact rank of Delta(0) (degenerate)"}
    N = len(rows)
    for r in rows:
        sp, cert = r.spectrum, r.certificate
        a, err = sp.spectral_abscissa, sp.error_estimate
        if sp.verdict != "stable":
            continue
        case = twisted_case(system, r, claim=claim.id)
        msg = (f"twisted:{r.q} (every edge at {r.edge_angle_deg:.4g} deg, w = 0) is a locally stable "
               f"equilibrium: spectral abscissa {a:.6g} (rightmost root {_root(sp)}), the "
               f"{sp.zero_roots.count} zero roots those of its manifold of equilibria")
        if cert.certified:
            return claim.result("violated", samples=N, worst_margin=a, tolerance=err, certificate="exact",
                                counterexample=case, details=details,
                                message=msg + (f"; certified: the argument principle in ball arithmetic counts "
                                               f"{cert.zeros_in_half_plane} roots in Re s >= -{cert.delta:.3g}, "
                                               "all at 0; an open set of starts never synchronizes"))
        if -a > 10 * err:
            return claim.result("violated", samples=N, worst_margin=a, tolerance=err, certificate="numerical",
                                counterexample=case, details=details,
                                message=msg + f" (error estimate {err:.1e}; not certified: {cert.reason or ''})")
        return claim.result("inconclusive", samples=N, worst_margin=a, tolerance=err, details=details,
                            message=f"twisted:{r.q} looks stable but its abscissa {a:.3g} is within 10x its "
                                    f"error estimate {err:.1e} of 0")
    undecided = [r for r in rows if r.spectrum.verdict == "degenerate"
                 or not r.spectrum.spectral_abscissa > 10 * r.spectrum.error_estimate]
    if undecided:
        r = undecided[0]
        zr = r.spectrum.zero_roots
        why = zr.last_reason if zr.extra else \
            f"abscissa {r.spectrum.spectral_abscissa:.3g} within 10x its error of 0"
        return claim.result("inconclusive", samples=N, details=details,
                            message=f"the linearization does not decide twisted:{r.q} ({r.spectrum.verdict}): {why}")
    worst = min(r.spectrum.spectral_abscissa for r in rows)
    msg = (f"every twisted state q = 1..{rows[-1].q} is unstable (smallest abscissa {worst:.6g} > 0)"
           + ("" if note.startswith("isotropic") else
              "; with anisotropic inertias other axes have other spectra: this covers e_z"))
    if all(r.certificate.certified for r in rows):
        return claim.result("proved", certificate="exact", samples=N, worst_margin=worst, details=details,
                            message=msg + "; each certified by a Krawczyk enclosure of a root with Re s > 0")
    return claim.result("holds-on-samples", samples=N, worst_margin=worst,
                        details={**details, "space": f"the {N} twisted states about e_z"},
                        message=msg + " (not all certified in ball arithmetic)")


# ----------------------------------------------------------------------------- the specs

LOCAL_STABILITY = Claim(
    id="scenario.local_stability", source="finding", group="scenario", equation="linearization",
    statement="synchronization of {name} is locally exponentially stable at its delay T = {delay:g} s (every "
              "non-zero characteristic root of the linearization has Re s < 0)",
    latex=r"\det\Delta(s)=0,\ s\neq 0\ \Rightarrow\ \operatorname{Re}s<0\quad\text{(synchronization, delay }T\text{)}",
    method="Chebyshev collocation of the DDE generator (orders N, N + 8, N + 16) and bordered Newton; the root count "
           "certified by the argument principle in ball arithmetic",
    check=check_local_stability, requires=("scenario_input", "scenario_stability"), sampling="grid",
    replayers=MappingProxyType({"stability.linear": replay_linear_case}),
    mutants=(Mutant("the abscissa claimed 3x further left", {"abscissa_factor": 3.0}, expect=("holds-on-samples",),
                    why="the argument principle then counts the rightmost roots too: an abscissa the spectrum does "
                        "not have is not certified"),))
THEOREM1 = Claim(
    id="scenario.theorem1", source="paper", group="scenario", equation="Thm 1",
    statement="Theorem 1 on {name}: the graph is a tree and, when K_D,i >= T k_P |N_i| I, every run synchronizes "
              "(skew_vee(R_j^T R_i) -> 0)",
    latex=r"\text{tree},\ " + RULE + r"\ \Rightarrow\ " + skew_vee(r"R_j^\top R_i") + r"\to 0\ \ \forall i,j\ "
          r"\text{(every run)}",
    method="simulation of the initial condition and random starts; settled non-synchronized runs confirmed at dt, "
           "dt/2, dt/4",
    check=check_theorem1, requires=("scenario_input", "scenario_conditions", "scenario_runs"),
    replayers=MappingProxyType({CASE_KIND: replay_search_case}))
THEOREM2 = Claim(
    id="scenario.theorem2", source="paper", group="scenario", equation="Thm 2",
    statement="Theorem 2 on {name}: with K_D,i >= T k_P |N_i| I, every run along which R_l^T R_i + R_i^T R_l stays "
              "positive definite synchronizes",
    latex=RULE + r",\ R_l^\top R_i+R_i^\top R_l\succ 0\ \forall i,l,\ \forall t\ \Rightarrow\ \text{synchronization}",
    method="simulation of the initial condition and random starts; the assumption's margin at every sample; settled "
           "non-synchronized runs confirmed at dt, dt/2, dt/4",
    check=check_theorem2, requires=("scenario_input", "scenario_conditions", "scenario_runs"),
    replayers=MappingProxyType({CASE_KIND: replay_search_case}),
    mutants=(Mutant("a run that settled at a twisted state said to keep the assumption",
                    {"relabel": Relabel("first twisted", held_throughout=True)}, expect=("violated",),
                    why="a counterexample to Theorem 2 if the assumption held: the check must confirm it at dt, dt/2 "
                        "and dt/4 and say violated, with a replayable search case"),
             Mutant("the initial condition said to settle unsynchronized",
                    {"relabel": Relabel("initial condition", settled_unsynchronized=True)}, expect=("inconclusive",),
                    why="the confirmation reruns synchronize: an unconfirmed failure is inconclusive, never holds and "
                        "never violated")))
W_NONINCREASING = Claim(
    id="scenario.W_nonincreasing", source="finding", group="scenario", equation="W",
    statement="the corrected functional W = V + (k_P/2) sum_i sum_(j in N_i) Q_j is non-increasing along every run "
              "of {name} (dW/dt <= 0)",
    latex=W_DEF + r",\quad\dot W\le 0\ \text{along every run}",
    method="dW/dt at every sample of dt; positive values above 100x rounding re-run at dt, dt/2, dt/4",
    check=check_W_nonincreasing, requires=("scenario_input", "scenario_conditions", "scenario_runs"),
    replayers=MappingProxyType({"functional-case": replay_functional_case}))
CERTIFICATE = Claim(
    id="scenario.certificate", source="finding", group="scenario", equation="W(0)",
    statement="every run of {name} that an a-priori certificate certifies (the W rule strict and W(0) below the "
              "certificate's threshold; docs/certificates.md) keeps the certificate's guarantee at every sample and "
              "synchronizes",
    latex=r"W(0) < \text{threshold} \;\Rightarrow\; R_j^\top R_i \to I",
    method="W(0) of every run (history integrals in closed form), every certificate's threshold; the guarantee's "
           "least margin at every sample; failing runs re-run over 4x the horizon and at dt, dt/2, dt/4",
    check=check_certificate, requires=("scenario_input", "scenario_certificate"),
    replayers=MappingProxyType({"certificate-case": replay_certificate_case}))
NO_STABLE_TWISTED = Claim(
    id="scenario.no_stable_twisted", source="finding", group="scenario", equation="twisted",
    statement="no twisted equilibrium R_i = exp(2 pi q i / n S(e_z)), w = 0 (1 <= q < n/2) of {name} is locally "
              "stable (else an open set of starts never synchronizes)",
    latex=r"\alpha(\text{twisted}_q) \ge 0,\ 1 \le q < \tfrac{n}{2}",
    method="spectrum of the linearization about each twisted state; ball-arithmetic certificates",
    check=check_no_stable_twisted, requires=("scenario_input", "scenario_equilibria"), sampling="grid",
    replayers=MappingProxyType({TWISTED_CASE: replay_twisted_case}),
    mutants=(Mutant("the stable winding said unstable", {"verdicts": ((1, "unstable"),)}, expect=("inconclusive",),
                    why="twisted:1's abscissa is negative: a verdict it does not have must not pass as 'every state "
                        "unstable'"),
             Mutant("the stable winding without its enclosure", {"uncertified": (1,)}, expect=("violated",),
                    why="still a stable state, but without the ball-arithmetic count the violation is only "
                        "numerical (the certificate must drop to numerical)"),
             Mutant("the stable winding left out", {"windings": (2, 3)}, expect=("proved",),
                    why="the unstable windings alone, each with a Krawczyk enclosure of a root in Re s > 0: the "
                        "verdict must rest on twisted:1")))

#: Every scenario claim, in ledger order (:func:`claims_for` picks the theorem by the graph).
SPECS = (LOCAL_STABILITY, THEOREM1, THEOREM2, W_NONINCREASING, CERTIFICATE, NO_STABLE_TWISTED)
CLAIM_IDS = tuple(c.id for c in SPECS)


def claims_for(inp: ScenarioInput) -> list[Claim]:
    """The scenario's claims, in ledger order (Theorem 1 on a tree, Theorem 2 on a cyclic graph, the twisted
    states on a cycle graph), with its name and delay in their statements.

    >>> from attsync_verify.sim.presets import preset
    >>> [c.id for c in claims_for(ScenarioInput.build(preset("paper-sim2")))]
    ['scenario.local_stability', 'scenario.theorem1', 'scenario.W_nonincreasing', 'scenario.certificate']
    """
    net = inp.scenario.system.network
    specs = [LOCAL_STABILITY, THEOREM1 if net.is_tree else THEOREM2, W_NONINCREASING, CERTIFICATE]
    if ring_order(net) is not None:
        specs.append(NO_STABLE_TWISTED)
    return [scenario_claim(s, inp) for s in specs]
