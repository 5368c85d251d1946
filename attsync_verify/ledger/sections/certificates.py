"""Report section: a-priori synchronization certificates from the corrected functional W.

Plain data only (the section schema); the prose is ``report/templates/sections/certificates.html`` over
``values``. The sampled runs are the evidence ``certificate_runs`` (shared with the claims
``certificates.soundness`` and ``certificates.conservatism``, whose verdicts the section reads); the table of
thresholds and cones at the paper's gains is computed here from closed forms and the level-set program
(cheap, no simulation).
"""

from __future__ import annotations

import math


from ...analysis import certificates as ac
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, System
from ..budget import Budget
from ..evidence.certificates import FAMILIES, CertificateRuns

SECTION_ID = "certificates"
TITLE = "A-priori synchronization certificates from the corrected functional W"
ORDER = 35
REQUIRES = ("certificate_runs",)
READS = ("certificates.symbolic", "certificates.soundness", "certificates.conservatism", "certificates.level_set",
         "certificates.cone_bound")
#: graphs of the thresholds-and-cones table, at the paper's bodies and gains (k_v 5, k_P 20, P 5 I, T 1,
#: K_D,i = T k_P |N_i| I)
CONE_GRAPHS = ("paper-tree", "ring:5", "ring:6", "ring:7", "ring:8", "complete:4", "wheel:6")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "CONE_GRAPHS", "compute", "cone_table"]


def _num(x, digits: int = 6):
    if x is None:
        return None
    x = float(x)
    return float(f"{x:.{digits}g}") if math.isfinite(x) else None


def cone_table() -> dict:
    """Thresholds (in units of k_P and absolute) and the largest certified cone (w = 0) per graph of
    :data:`CONE_GRAPHS` at the paper's gains.

    Returns
    -------
    dict
        a section table ``{"title", "columns", "rows"}``.

    Examples
    --------
    >>> t = cone_table()
    >>> t["rows"][0][0], t["rows"][0][-2]
    ('paper-tree', 26.5651)
    """
    rows = []
    for name in CONE_GRAPHS:
        net = network_from(name)
        system = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
        gb = ac.graph_bounds(net)
        thr = {c.name: c.threshold for c in ac.certificate_thresholds(system, gb)}
        cone = ac.largest_certified_cone(system, w_max=0.0, bounds=gb)
        rows.append([name, gb.diameter, gb.radius] + [_num(thr[k]) for k in ac.CERTIFICATE_NAMES] +
                    [_num(cone["alpha_deg"]), cone["certificate"]])
    return {"title": "Thresholds on W(0) and the largest certified cone at the paper's bodies and gains (k_P = 20)",
            "columns": ["graph", "diameter d", "radius"] + [f"{k} threshold" for k in ac.CERTIFICATE_NAMES] +
                       ["largest cone [deg] (w = 0)", "by"],
            "rows": rows}


def _family_tables(runs: CertificateRuns, verdicts) -> dict:
    cons = verdicts["certificates.conservatism"].details.get("per_family", {})
    rows = []
    for fam in FAMILIES:
        rs = [r for r in runs.rows if r["family"] == fam]
        cert = [r for r in rs if r["certified"]]
        c = cons.get(fam, {})
        rows.append([fam, len(rs), len(cert), sum(bool(r["synchronized"]) for r in cert), c.get("uncertified", 0),
                     _num(c.get("fraction_kept")), _num(c.get("fraction_synchronized"))])
    return {"title": "Per graph family: certified runs, and the uncertified random starts (W(0) in 1-4x the largest "
                     "threshold)",
            "columns": ["family", "runs", "certified", "certified and synchronized", "uncertified random starts",
                        "fraction that kept Theorem 2's assumption", "fraction that synchronized"],
            "rows": rows}


def _soundness_table(verdicts) -> dict:
    per = verdicts["certificates.soundness"].details.get("per_certificate", {})
    rows = [[k, v["certified"], v["kept"], v["synchronized"], v.get("synchronized_after_4x", 0),
             _num(v["worst_margin_deg"], 4), _num(v["largest_rho"], 4)] for k, v in per.items()]
    return {"title": "Soundness per certificate: the runs it certified",
            "columns": ["certificate", "certified runs", "kept the guarantee at every sample", "synchronized",
                        "of which only within 4x the horizon", "least guarantee margin [deg]",
                        "largest W(0)/threshold"],
            "rows": rows}


OUTCOMES = (("certified, synchronized", lambda r, late: r["certified"] and (r["synchronized"] or late)),
            ("not certified, synchronized", lambda r, late: not r["certified"] and r["synchronized"]),
            ("not synchronized", lambda r, late: not (r["synchronized"] or late)))
LEVEL_LINE = "T2-level threshold"
BEST_LINE = "largest threshold"
PAPER_POINT = "paper-sim2 start"


def _figure(runs: CertificateRuns, late: set) -> dict:
    """One panel per family; every panel lists the same labels in the same order (empty where absent), so that
    colours agree between panels and the legend is drawn once. ``late``: indices of the certified runs that
    synchronized only within 4x the horizon (from the soundness check)."""
    g, b = runs.paper
    panels = []
    for fam in FAMILIES:
        rs = [(k, r) for k, r in enumerate(runs.rows) if r["family"] == fam]
        series = []
        for label, pick in OUTCOMES:
            pts = [r for k, r in rs if pick(r, k in late) and (r["group"], r["b"]) != (g, b)]
            series.append({"label": label, "x": [_num(r["W0"] / r["k_P"], 4) for r in pts],
                           "y": [_num(r["margins"]["assumption"]["min_deg"], 4) for r in pts], "style": "markers"})
        lines = {LEVEL_LINE: set(), BEST_LINE: set()}
        for _, r in rs:                                # once per distinct graph and k_P
            thr = {k: v["threshold"] for k, v in r["certificates"].items() if v["threshold"] is not None}
            if thr.get("T2-level") is not None:
                lines[LEVEL_LINE].add(_num(thr["T2-level"] / r["k_P"], 5))
            lines[BEST_LINE].add(_num(max(thr.values()) / r["k_P"], 5))
        for label, xs in lines.items():
            for x in sorted(xs) or [None]:
                series.append({"label": label, "x": [] if x is None else [x, x],
                               "y": [] if x is None else [-90.0, 90.0], "style": "line"})
        pts = [r for _, r in rs if (r["group"], r["b"]) == (g, b)]
        series.append({"label": PAPER_POINT, "x": [_num(r["W0"] / r["k_P"], 5) for r in pts],
                       "y": [_num(r["margins"]["assumption"]["min_deg"], 4) for r in pts], "style": "markers"})
        panels.append({"ylabel": f"{fam} [deg]", "yscale": "linear", "series": series})
    return {"id": "certificates-outcomes", "kind": "lines", "xlabel": "W(0) / k_P",
            "title": "W(0) against the outcome, per graph family, with the thresholds",
            "caption": ("Each marker is one sampled run: x = W(0)/k_P, y = the least margin of Theorem 2's assumption "
                        "over the run in degrees (90 deg minus the largest pair angle; above 0: the assumption held at "
                        "every sample); one panel per graph family. Synchronized: by the 60 s horizon, or (certified "
                        "runs only) within 4x the horizon on the soundness check's rerun. Vertical lines, per "
                        "distinct graph and k_P: the T2-level threshold (the exact level set of the potential inside "
                        "the assumption region: the assumption is kept to its left) and the largest threshold of any "
                        "certificate (synchronization certified to its left). The paper's own initial condition "
                        "(paper-sim2: rest history, w(0) = 0) is on the paper-tree panel."),
            "panels": panels}


def compute(budget: Budget, progress, *, verdicts, certificate_runs: CertificateRuns) -> dict:
    runs = certificate_runs
    g, b = runs.paper
    paper = next(r for r in runs.rows if r["group"] == g and r["b"] == b)
    pthr = {k: v["threshold"] for k, v in paper["certificates"].items()}
    cons = verdicts["certificates.conservatism"].details.get("per_family", {})
    table = cone_table()
    progress(0.5)
    cones = {row[0]: row[-2] for row in table["rows"]}
    snd = verdicts["certificates.soundness"]
    unc = sum(v.get("uncertified", 0) for v in cons.values())
    values = {
        "paper_W0": _num(paper["W0"]), "paper_kP": _num(paper["k_P"]), "paper_certified": bool(paper["certified"]),
        "paper_synchronized": bool(paper["synchronized"]),
        "paper_assumption_margin_deg": _num(paper["margins"]["assumption"]["min_deg"], 4),
        "paper_T1": _num(pthr["T1-tree"]), "paper_T2": _num(pthr["T2-diameter"]), "paper_level": _num(pthr["T2-level"]),
        "paper_ball": _num(pthr["ball-level"]),
        "cone_paper_tree": cones["paper-tree"], "cone_ring5": cones["ring:5"], "cone_ring8": cones["ring:8"],
        "runs": runs.N, "certified_runs": snd.details.get("certified_runs"), "soundness_verdict": snd.verdict,
        "soundness_bound": _num(snd.details.get("failure_rate_bound"), 3),
        "conservatism_verdict": verdicts["certificates.conservatism"].verdict, "uncertified": unc,
        "uncertified_synchronized": sum(v.get("synchronized", 0) for v in cons.values()),
        "uncertified_kept": sum(v.get("kept_assumption", 0) for v in cons.values()),
        "level": budget.level, "space": runs.space,
    }
    progress(1.0)
    rows = [{"claim": cid, "verdict": verdicts[cid].verdict, "text": verdicts[cid].message} for cid in READS]
    late = set(snd.details.get("resolved_runs", []))
    return {"values": values, "figures": [_figure(runs, late)],
            "tables": [table, _soundness_table(verdicts), _family_tables(runs, verdicts)], "verdicts": rows}
