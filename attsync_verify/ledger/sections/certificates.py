"""Report section: the a-priori bounds on synchronization from the corrected functional W.

Computes nothing: it reads the evidence ``certificate_runs`` (the sampled runs, their tallies per bound and per
family, shared with the claims ``certificates.soundness`` and ``certificates.conservatism``) and
``paper_bounds`` (the thresholds and cones at the paper's gains), and the verdict rows of its claims; the prose
and the figure's caption are ``report/templates/sections/certificates.html`` over ``values``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ..budget import Budget
from ..evidence.certificates import FAMILIES, CertificateRuns, FamilyTally, PaperBounds, RunRecord
from ..schema import LedgerRow, round_sig, sampling_words

SECTION_ID = "certificates"
TITLE = "A-priori bounds on synchronization from the corrected functional W"
ORDER = 35
REQUIRES = ("certificate_runs", "paper_bounds")
READS = ("certificates.symbolic", "certificates.soundness", "certificates.conservatism", "certificates.level_set",
         "certificates.cone_bound")
_SYMBOLIC, SOUNDNESS, CONSERVATISM, _LEVEL_SET, _CONE_BOUND = READS

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "OUTCOMES", "LEVEL_BOUND", "LEVEL_LINE", "BEST_LINE",
           "PAPER_POINT", "compute"]

#: the figure's outcome classes: (label, run, synchronized only within 4x the horizon) -> whether it belongs
OUTCOMES: tuple[tuple[str, Callable[[RunRecord, bool], bool]], ...] = (
    ("certified, synchronized", lambda r, late: r.certified and (r.synchronized or late)),
    ("not certified, synchronized", lambda r, _late: not r.certified and r.synchronized),
    ("not synchronized", lambda r, late: not (r.synchronized or late)))
#: the bound whose threshold the figure draws with the largest one
LEVEL_BOUND = "T2-level"
LEVEL_LINE = f"{LEVEL_BOUND} threshold"
BEST_LINE = "largest threshold"
PAPER_POINT = "paper-sim2 start"


def _bounds_table(paper: PaperBounds) -> dict:
    rows = [[r.graph, r.diameter, r.radius, *(round_sig(t) for t in r.thresholds), round_sig(r.cone_deg),
             r.cone_bound] for r in paper.rows]
    return {"title": f"Thresholds on W(0) and the largest certified cone at the paper's bodies and gains "
                     f"(k_P = {paper.k_P:g})",
            "columns": ["graph", "diameter d", "radius", *(f"{k} threshold" for k in paper.names),
                        "largest cone [deg] (w = 0)", "by"],
            "rows": rows}


def _soundness_table(runs: CertificateRuns) -> dict:
    rows = [[t.name, t.certified, t.kept, t.synchronized, t.synchronized_after_4x, round_sig(t.worst_margin_deg, 4),
             round_sig(t.largest_rho, 4)] for t in runs.tallies]
    return {"title": "Soundness per a-priori bound: the runs it certified",
            "columns": ["a-priori bound", "certified runs", "kept the guarantee at every sample", "synchronized",
                        "of which only within 4x the horizon", "least guarantee margin [deg]",
                        "largest W(0)/threshold"],
            "rows": rows}


def _family_table(runs: CertificateRuns) -> dict:
    have = {f.family: f for f in runs.families}
    rows = []
    for fam in FAMILIES:
        f = have.get(fam, FamilyTally(fam, 0, 0, 0, 0, 0, 0))
        rows.append([fam, f.runs, f.certified, f.certified_synchronized, f.uncertified, round_sig(f.fraction_kept),
                     round_sig(f.fraction_synchronized)])
    return {"title": "Per graph family: certified runs, and the uncertified random starts (W(0) in 1-4x the largest "
                     "threshold)",
            "columns": ["family", "runs", "certified", "certified and synchronized", "uncertified random starts",
                        "fraction that kept Theorem 2's assumption", "fraction that synchronized"],
            "rows": rows}


def _figure(runs: CertificateRuns) -> dict:
    """One panel per family; every panel lists the same labels in the same order (empty where absent), so that
    colours agree between panels and the legend is drawn once. A certified run that synchronized only on its
    late re-run (4x the horizon) counts as synchronized."""
    late = runs.late_resolved
    paper = runs.paper_run
    panels = []
    for fam in FAMILIES:
        rs = [(k, r) for k, r in enumerate(runs.rows) if r.family == fam]
        series = []
        for label, belongs in OUTCOMES:
            pts = [r for k, r in rs if belongs(r, k in late) and r is not paper]
            series.append({"label": label, "x": [round_sig(r.W0 / r.k_P, 4) for r in pts],
                           "y": [round_sig(r.margin_deg("assumption"), 4) for r in pts], "style": "markers"})
        lines: dict[str, set[float]] = {LEVEL_LINE: set(), BEST_LINE: set()}
        for _, r in rs:                                # once per distinct graph and k_P
            thr = {b.name: b.threshold for b in r.bounds if b.threshold is not None}
            if LEVEL_BOUND in thr:
                lines[LEVEL_LINE].add(round_sig(thr[LEVEL_BOUND] / r.k_P, 5))
            lines[BEST_LINE].add(round_sig(max(thr.values()) / r.k_P, 5))
        for label, xs in lines.items():       # an empty series keeps the label (and its colour) in every panel
            series.extend({"label": label, "x": [x, x], "y": [-90.0, 90.0], "style": "line"} for x in sorted(xs))
            if not xs:
                series.append({"label": label, "x": [], "y": [], "style": "line"})
        pts = [r for _, r in rs if r is paper]
        series.append({"label": PAPER_POINT, "x": [round_sig(r.W0 / r.k_P, 5) for r in pts],
                       "y": [round_sig(r.margin_deg("assumption"), 4) for r in pts], "style": "markers"})
        panels.append({"ylabel": f"{fam} [deg]", "yscale": "linear", "series": series})
    return {"id": "certificates-outcomes", "kind": "lines", "xlabel": "W(0) / k_P",
            "title": "W(0) against the outcome, per graph family, with the thresholds", "panels": panels}


def compute(budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, LedgerRow],
            certificate_runs: CertificateRuns, paper_bounds: PaperBounds) -> dict:
    runs = certificate_runs
    paper = runs.paper_run
    sound, cons = verdicts[SOUNDNESS], verdicts[CONSERVATISM]
    total = runs.all_families
    values = {
        "paper_W0": round_sig(paper.W0), "paper_kP": round_sig(paper.k_P), "paper_certified": paper.certified,
        "paper_synchronized": paper.synchronized,
        "paper_assumption_margin_deg": round_sig(paper.margin_deg("assumption"), 4),
        "paper_T1": round_sig(paper.bound("T1-tree").threshold),
        "paper_T2": round_sig(paper.bound("T2-diameter").threshold),
        "paper_level": round_sig(paper.bound("T2-level").threshold),
        "paper_ball": round_sig(paper.bound("ball-level").threshold),
        "cone_paper_tree": round_sig(paper_bounds.row("paper-tree").cone_deg),
        "cone_ring5": round_sig(paper_bounds.row("ring:5").cone_deg),
        "cone_ring8": round_sig(paper_bounds.row("ring:8").cone_deg),
        "runs": runs.N, "certified_runs": sound.samples, "soundness_verdict": sound.verdict,
        # how the soundness row was sampled, in the ledger's one wording (a 3/N only for its random families)
        "soundness_sampling": sampling_words(sound.details["sampling"]) if "sampling" in sound.details else None,
        "conservatism_verdict": cons.verdict, "uncertified": total.uncertified,
        "uncertified_synchronized": total.synchronized, "uncertified_kept": total.kept_assumption,
        "level": budget.level, "space": runs.space,
    }
    progress(1.0)
    rows = [{"claim": cid, "verdict": verdicts[cid].verdict, "text": verdicts[cid].message} for cid in READS]
    return {"values": values, "figures": [_figure(runs)],
            "tables": [_bounds_table(paper_bounds), _soundness_table(runs), _family_table(runs)], "verdicts": rows}
