"""Report section of a scenario report (``attsync-verify report --scenario FILE.toml``): what the
paper's theorems and the toolkit's analyses say about ONE user's system.

It computes nothing: every number is a field of the scenario's evidence
(:mod:`attsync_verify.ledger.evidence.scenario`: preconditions and margins, local stability and the chart on
its figure's axes, the gain recommendation, the runs with V, W and the basin estimate, the a-priori certificate
of the initial condition and the largest certified cone (issue 13), the twisted states of a ring with their
stability and the basin of each equilibrium the random starts reached (issue 14)), laid out here as the
section schema's values, figures, tables and cases, rounded by :func:`~attsync_verify.ledger.schema.round_sig`;
the verdicts are the scenario claims' rows. The prose and the figures' captions are
``report/templates/sections/scenario.html`` over ``values``.

``REPORT = "scenario"``: the paper's report never lists this section
(:func:`~attsync_verify.ledger.sections.section_modules`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..budget import Budget
from ..checks.scenario import CLAIM_IDS
from ..claims import ClaimResult
from ..evidence.scenario import (
    Conditions,
    Recommendation,
    Scaling,
    ScenarioCertificate,
    ScenarioChanges,
    ScenarioEquilibria,
    ScenarioInput,
    ScenarioStability,
)
from ..evidence.scenario_equilibria import E_Z
from ..evidence.scenario_margins import ScenarioMargins
from ..evidence.scenario_runs import FIGURE_RUNS, ScenarioRuns, search_case
from ..schema import round_sig
from ..verdict_box import verdict_box

SECTION_ID = "scenario"
TITLE = "The scenario: preconditions, certificates, local stability, equilibria, gain recommendation, trajectories"
ORDER = 10
REPORT = "scenario"
REQUIRES = ("scenario_input", "scenario_conditions", "scenario_stability", "scenario_runs", "scenario_certificate",
            "scenario_recommendation", "scenario_equilibria", "scenario_margins", "scenario_changes")
READS = CLAIM_IDS

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REPORT", "REQUIRES", "READS", "compute"]


def _series(label: str, x: Any, y: Any, style: str = "line") -> dict:
    return {"label": label, "x": [round_sig(a, 6) for a in x], "y": [round_sig(a, 6) for a in y], "style": style}


# ----------------------------------------------------------------------------- values

def _certificate_values(cert: ScenarioCertificate) -> dict:
    """The fields of ``attsync-verify certify --config FILE --json`` for the initial condition, the largest
    threshold, and how many runs are certified."""
    best = cert.initial.best
    return {**cert.initial.json, "best_certificate": None if best is None else best.name,
            "best_threshold": None if best is None else best.threshold, "W0_over_best": cert.W0_over_best,
            "runs_certified": cert.runs_certified, "runs": cert.runs.N, "starts_W0_min": cert.starts_W0_min}


def _twisted_values(eq: ScenarioEquilibria) -> dict:
    """Every twisted state about ``e_z`` (the numbers of ``attsync-verify stability --config FILE --equilibrium
    twisted:Q --json``) with its enclosure, and the windings by verdict."""
    rows = [{"q": r.q, "edge_angle_deg": r.edge_angle_deg, "verdict": r.spectrum.verdict,
             "spectral_abscissa": r.spectrum.spectral_abscissa, "error_estimate": r.spectrum.error_estimate,
             "rightmost_roots": [x.as_dict() for x in r.spectrum.rightmost_roots],
             "zero_roots": r.spectrum.zero_roots.as_dict(), "split": list(r.spectrum.split),
             "certificate": r.certificate.as_dict()} for r in eq.twisted]
    s = eq.twisted_summary
    return {"applies": eq.order is not None, "label_order": eq.label_order, "axis": list(E_Z), "rows": rows,
            "axis_note": s.axis_note, "stable": list(s.stable), "unstable": list(s.unstable),
            "degenerate": list(s.degenerate), "certified": s.certified}


# ----------------------------------------------------------------------------- figures (captions: the template)

def _chart_figure(name: str, cond: Conditions, stab: ScenarioStability, margins: ScenarioMargins) -> dict:
    """The stability chart on true log T / symlog c axes, coloured by the abscissa on a diverging scale centred
    on 0 (blue: locally stable) with the boundary drawn, the user's gains and the delay margin T* marked."""
    f = stab.figure
    overlays = [_series("Theorem 1: c = T k_P", f.x, f.theorem1, "dashed"),
                _series("W rule: K_D + P >= k_P T |N_i| I", f.x, f.W_rule, "dashed"),
                _series("c_min (bisection, 1e-6)", f.x, f.c_min)]
    overlays += [_series(f"nonlinear run {g.verdict} ({g.agree}/{g.total} agree)", g.x, g.y, "markers")
                 for g in f.markers]
    if f.scenario is not None:
        overlays.append(_series(f"{name}'s gains (T = {cond.delay:g} s, K_D,i = {cond.K_D_c_degree:.4g} |N_i| I)",
                                [f.scenario[0]], [f.scenario[1]], "markers"))
    T_star = margins.delay.delay_star
    ys = [c for c in f.y if c is not None]
    if T_star is not None and ys:
        overlays.append(_series(f"delay margin T* = {T_star:.6g} s (your gains)", [T_star, T_star],
                                [min(ys), max(ys)], "dashed"))
    return {"id": "scenario-stability-chart", "title": f"Stability chart of {name} (K_D,i = c |N_i| I)",
            "kind": "heatmap", "x": [round_sig(a, 6) for a in f.x], "y": [round_sig(a, 6) for a in f.y],
            "z": [[round_sig(a, 7) for a in row] for row in f.abscissa], "xlabel": "delay T [s]",
            "ylabel": "gain scale c (K_D,i = c |N_i| I) [N m s/rad]",
            "zlabel": "spectral abscissa [1/s] (blue: locally stable)", "overlays": overlays,
            "xscale": "log", "yscale": "symlog", "cmap": "RdBu_r", "center": 0.0}


def _ic_figure(name: str, runs: ScenarioRuns) -> dict:
    s = runs.runs[0].series
    t = s.t
    return {"id": "scenario-initial-condition", "title": f"{name} from its initial condition", "kind": "lines",
            "xlabel": "t [s]", "panels": [
                {"ylabel": "max edge angle [deg]", "yscale": "log",
                 "series": [_series("max edge angle", t, s.max_edge_angle_deg)]},
                {"ylabel": "assumption margin", "series": [_series("min pair margin", t, s.min_pair_margin),
                                                           _series("0", [t[0], t[-1]], [0.0, 0.0], "dashed")]},
                {"ylabel": "V and W", "yscale": "symlog",
                 "series": [_series("V (13)", t, s.V), _series("W", t, s.W, "dashed")]},
                {"ylabel": "dV/dt and dW/dt", "yscale": "symlog",
                 "series": [_series("dV/dt (16)", t, s.dVdt), _series("dW/dt", t, s.dWdt, "dashed")]}]}


def _starts_figure(name: str, runs: ScenarioRuns) -> dict:
    series = [_series("initial condition" if r.index == 0 else r.final_state, r.series.t, r.series.max_edge_angle_deg)
              for r in runs.runs[:FIGURE_RUNS + 1]]
    return {"id": "scenario-random-starts", "title": f"{name}: the largest edge angle from every start",
            "kind": "lines", "xlabel": "t [s]",
            "panels": [{"ylabel": "max edge angle [deg]", "yscale": "log", "series": series}]}


# ----------------------------------------------------------------------------- tables

def _body_table(cond: Conditions) -> dict:
    rows = [[i, d, round_sig(kd, 7), round_sig(p, 7), round_sig(t1, 7), round_sig(w, 7)]
            for i, (d, kd, p, t1, w) in enumerate(zip(cond.degrees, cond.K_D_min_eig, cond.P_min_eig,
                                                      cond.theorem1_margin, cond.W_margin, strict=True), start=1)]
    return {"title": "Per body: the gains against Theorem 1's rule and the W rule (smallest eigenvalues)",
            "columns": ["body", "|N_i|", "K_D,i", "P_i", "K_D,i - T k_P |N_i| I (Theorem 1)",
                        "K_D,i + P_i - T k_P |N_i| I (W rule)"], "rows": rows}


def _roots_table(stab: ScenarioStability, delay: float) -> dict:
    rows = [[round_sig(r.re, 12), round_sig(r.abs_im, 12), r.multiplicity, f"{r.collocation_error:.1e}"]
            for r in stab.rightmost_roots]
    return {"title": f"Rightmost characteristic roots at T = {delay:g} s (collocation N = {stab.collocation_order}, "
                     "Newton-refined; the 3 zero roots excluded)",
            "columns": ["Re s", "Im s (+/-)", "multiplicity", "|collocation - Newton|"], "rows": rows}


def _chart_table(stab: ScenarioStability) -> dict:
    rows = [[r.delay, round_sig(r.theorem1_c, 7), round_sig(r.c_min_degree_scaled, 7),
             round_sig(r.crossing_frequency, 5), round_sig(r.ratio_degree_scaled, 4),
             round_sig(r.theorem1_c_uniform, 7), round_sig(r.c_min_uniform, 7), round_sig(r.ratio_uniform, 4),
             round_sig(r.abscissa_theorem1, 5), round_sig(r.abscissa_kd0, 5)] for r in stab.chart]
    return {"title": "Theorem 1's gain against the smallest locally stabilizing gain, per chart delay (a dash for "
                     "c_min = 0: K_D = 0 is already locally stable)",
            "columns": ["T [s]", "T k_P", "c_min (c |N_i| I)", "omega at c_min [rad/s]", "T k_P / c_min",
                        "T k_P max|N_i|", "c_min (c I)", "T k_P max|N_i| / c_min (c I)", "abscissa at Theorem 1",
                        "abscissa at K_D = 0"], "rows": rows}


def _recommendation_table(rec: Recommendation) -> dict:
    def row(label: str, s: Scaling) -> list:
        return [label, round_sig(s.c_min, 7), round_sig(s.theorem1_c, 7), round_sig(s.theorem1_over_c_min, 4),
                round_sig(s.W_c, 7), round_sig(s.W_over_c_min, 4), round_sig(s.current_c, 7)]

    return {"title": "Recommendation: the smallest locally stabilizing K_D against the two rules",
            "columns": ["scaling", "c_min (local stability)", "Theorem 1's c", "Theorem 1 / c_min", "W rule's c",
                        "W rule / c_min", "this scenario's c"],
            "rows": [row("K_D,i = c |N_i| I", rec.degree), row("K_D,i = c I", rec.uniform)]}


def _sensitivity_table(ch: ScenarioChanges) -> dict:
    rows = [[g.name, g.unit, round_sig(g.value, 6), round_sig(g.low, 4), round_sig(g.low_value, 5),
             round_sig(g.high, 4), round_sig(g.high_value, 5), "yes" if g.checked else "no"] for g in ch.sensitivity]
    return {"title": "How far each gain can move and keep synchronization locally stable (one at a time, the others "
                     "as given; a dash: stable over the whole scan, x 1/100 to x 100)",
            "columns": ["gain", "unit", "yours", "lowest factor", "lowest value", "highest factor", "highest value",
                        "boundary recomputed (stable inside, unstable outside)"], "rows": rows}


def _targets_table(ch: ScenarioChanges) -> dict:
    rows = [["decay rate [1/s]" if t.target == "decay" else "delay margin [s]", round_sig(t.wanted, 6),
             round_sig(t.yours, 6), "-" if t.yours_reach is None else ("yes" if t.yours_reach else "no"), t.status,
             round_sig(t.c, 7), round_sig(t.above, 6), round_sig(t.below, 6), round_sig(t.searched_up_to, 4),
             "yes" if t.checked else "no"] for t in ch.targets]
    return {"title": "What to change: the smallest K_D,i = c |N_i| I reaching each [verify] target (other gains and "
                     "the delay as given), recomputed on the changed system at c (1 +/- 1e-3)",
            "columns": ["target", "wanted", "your c [N m s/rad]", "yours reaches it", "status",
                        "smallest c [N m s/rad]",
                        "at c (1 + 1e-3): decay rate [1/s] or T* [s]",
                        "at c (1 - 1e-3): decay rate [1/s] or first unstable delay [s]", "c scanned up to",
                        "recomputation confirms"], "rows": rows}


def _links_table(ch: ScenarioChanges) -> dict:
    rows = [[", ".join(f"{i}-{j}" for i, j in t.links), round_sig(t.abscissa, 5),
             round_sig(min((r for _, r in t.twisted_residuals), default=None), 3),
             f"{t.synchronized} of {t.starts}", round_sig(t.wilson_lo, 3), round_sig(t.wilson_hi, 3),
             "yes" if t.initial_synchronized else "no", t.method, t.extended,
             "yes" if t.works else "no"] for t in ch.links]
    return {"title": f"Added links, each rerun on the changed system (every start, t_end = {ch.links_t_end:g} s)",
            "columns": ["links added (1-based)", "abscissa at synchronization [1/s]",
                        "least residual of (24) at the old twisted states", "starts synchronized", "Wilson 95% low",
                        "Wilson 95% high", "initial condition synchronizes", "chosen by",
                        "runs extended to 2 t_end", "works"], "rows": rows}


def _faces_table(ch: ScenarioChanges) -> dict:
    f = ch.faces
    assert f is not None
    rows = [[f"ring:{m}", q, round_sig(a, 5), "no (4q nodes: the linearization does not decide)" if m == 4 * q
             else ("yes" if a < 0 else "no")] for m, q, a in f.abscissas]
    limit = "no ring up to the scenario's has a stable twisted state" if f.stable_ring is None else (
        f"ring:{f.stable_ring} is the shortest with a stable twisted state: dissections leave faces of at most "
        f"{f.max_face} nodes" if f.max_face is not None else "ring:3 already has a stable twisted state: no "
        "dissection can help")
    return {"title": f"Twisted states of shorter rings at these gains and delay ({limit})",
            "columns": ["ring", "q", "spectral abscissa [1/s]", "locally stable"], "rows": rows}


def _runs_table(runs: ScenarioRuns, eq: ScenarioEquilibria) -> dict:
    moving = {a.run: f"approaching {a.target} (unsettled)" for a in eq.approaching}
    rows = [[r.label, moving.get(r.index, r.final_state), round_sig(r.sync.max_edge_angle_deg, 4), r.assumption.holds,
             round_sig(r.assumption.min_margin, 4), round_sig(r.assumption.first_failure_time, 4),
             round_sig(r.functional.V0, 6), round_sig(r.functional.max_V_minus_V0, 3),
             round_sig(r.functional.max_dVdt_t_gt_0, 3), round_sig(r.functional.max_dWdt_t_gt_0, 3)]
            for r in runs.runs]
    return {"title": "Every run: final state, Theorem 2's assumption, V and W",
            "columns": ["run", "final state", "max edge angle, final 10 s [deg]", "assumption", "min margin",
                        "first failure [s]", "V(0)", "max V(t) - V(0)", "max dV/dt (t > 0)", "max dW/dt (t > 0)"],
            "rows": rows}


def _certificate_table(cert: ScenarioCertificate) -> dict:
    rows = [[e.name, e.formula, e.guarantee + ("" if e.root is None else f" (body {e.root})"),
             round_sig(e.threshold, 7), round_sig(e.margin, 7), "yes" if e.certified else "no",
             round_sig(e.angle_bound_deg, 4) if e.certified else (e.reason or "-")] for e in cert.initial.entries]
    return {"title": f"A-priori certificates of the initial condition: W(0) = {cert.initial.W0:.6g} against each "
                     "threshold (certified when W(0) + error < threshold and the W rule holds strictly)",
            "columns": ["certificate", "threshold", "keeps for all t", "threshold value", "margin (threshold - W(0))",
                        "certified", "largest angle along the run [deg] / why not"], "rows": rows}


def _twisted_table(eq: ScenarioEquilibria) -> dict:
    rows = [[r.q, round_sig(r.edge_angle_deg, 5), r.spectrum.verdict, round_sig(r.spectrum.spectral_abscissa, 6),
             r.spectrum.rightmost_roots[0].text if r.spectrum.rightmost_roots else "-", r.spectrum.zero_roots.count,
             r.certificate.kind or "-", "yes" if r.certificate.certified else "no"] for r in eq.twisted]
    return {"title": "Twisted states R_i = exp(2 pi q i / n S(e_z)), w = 0: the linearization about each (the numbers "
                     "of attsync-verify stability --equilibrium twisted:Q)",
            "columns": ["q", "edge angle [deg]", "verdict", "spectral abscissa [1/s]", "rightmost root",
                        "zero roots", "ball-arithmetic certificate", "certified"], "rows": rows}


def _basins_table(eq: ScenarioEquilibria) -> dict:
    b = eq.basins
    rows = [[r.state, r.count, round_sig(r.fraction, 4), round_sig(r.wilson_lo, 3), round_sig(r.wilson_hi, 3),
             "-" if not r.spectra else (f"{', '.join(r.verdicts)} at {r.spectra} reached axes/states, abscissa "
                                        f"{round_sig(r.abscissa_min, 4)} .. {round_sig(r.abscissa_max, 4)}")]
            for r in b.rows]
    return {"title": f"Basin estimate per final state of the {b.starts} random starts (Wilson 95% intervals)",
            "columns": ["final state", "starts", "fraction", "Wilson 95% low", "Wilson 95% high",
                        "linearization about the reached equilibria"], "rows": rows}


# ----------------------------------------------------------------------------- compute

def compute(_budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, ClaimResult],
            scenario_input: ScenarioInput, scenario_conditions: Conditions, scenario_stability: ScenarioStability,
            scenario_runs: ScenarioRuns, scenario_certificate: ScenarioCertificate,
            scenario_recommendation: Recommendation, scenario_equilibria: ScenarioEquilibria,
            scenario_margins: ScenarioMargins, scenario_changes: ScenarioChanges) -> dict:
    inp, cond, stab, runs = scenario_input, scenario_conditions, scenario_stability, scenario_runs
    cert, rec, eq = scenario_certificate, scenario_recommendation, scenario_equilibria
    sc = inp.scenario
    box = verdict_box(delay=sc.system.delay, stability=stab, runs=runs, certificate=cert, equilibria=eq,
                      margins=scenario_margins, changes=scenario_changes, verdicts=verdicts)
    values = {
        "verdict": box.as_dict(), "margins": scenario_margins.as_dict(), "changes": scenario_changes.as_dict(),
        "name": sc.name, "file": inp.path, "history": sc.history, "dt": sc.dt, "t_end": sc.t_end,
        "conditions": cond.as_dict(), "stability": {"delays": list(stab.delays), **stab.json},
        "recommendation": rec.as_dict(), "runs": runs.summary.as_dict(), "basin": runs.basin.as_dict(),
        "certificate": _certificate_values(cert), "twisted_stability": _twisted_values(eq),
        "equilibria": eq.basins.as_dict(), "approaching": [a.as_dict() for a in eq.approaching],
        "verify": inp.spec.as_dict(), "scenario": sc.describe(),
    }
    progress(0.5)
    figures = [_chart_figure(sc.name, cond, stab, scenario_margins), _ic_figure(sc.name, runs)]
    if len(runs.runs) > 1:
        figures.append(_starts_figure(sc.name, runs))
    tables = [_body_table(cond), _certificate_table(cert), _recommendation_table(rec),
              _roots_table(stab, sc.system.delay), _chart_table(stab)]
    if eq.order is not None:
        tables.append(_twisted_table(eq))
    if eq.basins.starts:
        tables.append(_basins_table(eq))
    if scenario_changes.sensitivity:
        tables.append(_sensitivity_table(scenario_changes))
    if scenario_changes.faces is not None:
        tables.append(_faces_table(scenario_changes))
    if scenario_changes.links:
        tables.append(_links_table(scenario_changes))
    if scenario_changes.targets:
        tables.append(_targets_table(scenario_changes))
    tables.append(_runs_table(runs, eq))
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    cases = [{"title": f"{r.label}: {r.final_state}",
              "json": search_case(sc, runs, r, meets_rule=cond.theorem1_rule_met, label="non-synchronizing"),
              "replay": "attsync-verify replay FILE"} for r in (runs.runs[i] for i in runs.saved)]
    progress(1.0)
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows, "cases": cases}
