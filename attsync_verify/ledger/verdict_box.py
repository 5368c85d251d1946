"""The verdict box of a scenario report (issue 23): the user's question answered in one screen, in the
user's terms: will it synchronize, how stable, with what margins, certified or not and why, and the
stable unsynchronized states.

It computes nothing: every item is a field of the scenario's evidence or a claim's verdict, picked here
into a :class:`VerdictBox` of :class:`VerdictItem` s. ``VerdictBox.as_dict()`` is ``values["verdict"]`` of
the scenario section (the page's box and the terminal's come from it; :meth:`VerdictBox.from_dict` reads
it back). An item's ``tone`` is its meaning, one palette on every page (``report.css``):

- ``guaranteed`` (green): certified (ball arithmetic, an a-priori certificate) or proved;
- ``sampled`` (amber): holds on the runs or on the linearization only (local, sampled);
- ``fails`` (red): the system fails it (a run that does not synchronize, an unstable root, a stable
  unsynchronized state);
- ``not-applicable`` (grey): a sufficient method whose guarantee does not apply (no certificate, no
  crossing found): not a failure of the system.

``passed`` is what ``report --require ITEM`` gates on and ``shortfall`` says by how much it failed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

from .claims import ClaimResult
from .evidence.scenario import ScenarioCertificate, ScenarioChanges, ScenarioEquilibria, ScenarioStability
from .evidence.scenario_margins import ScenarioMargins
from .evidence.scenario_runs import ScenarioRuns

__all__ = ["TONES", "REQUIRABLE", "VerdictItem", "VerdictBox", "verdict_box"]

#: The meanings of a line, in the order of the palette.
TONES = ("guaranteed", "sampled", "fails", "not-applicable")
#: The items ``report --require`` accepts.
REQUIRABLE = ("synchronized", "locally-stable", "certified", "delay-margin", "no-stable-unsynchronized")


@dataclass(frozen=True)
class VerdictItem:
    """One line of the box: ``key`` (a :data:`REQUIRABLE` name or ``gain-margin``/``cone``), its ``label``
    and ``text`` (numbers with units), ``tone`` (:data:`TONES`), ``passed`` (None: informational) and the
    ``shortfall`` when it did not pass (what failed, by how much)."""

    key: str
    label: str
    text: str
    tone: str
    passed: bool | None
    shortfall: str | None = None

    def __post_init__(self) -> None:
        if self.tone not in TONES:
            raise ValueError(f"VerdictItem.tone must be one of {TONES}, got {self.tone!r}")


@dataclass(frozen=True)
class VerdictBox:
    """The verdict box: a one-line ``headline`` and the :class:`VerdictItem` s, in the order shown."""

    headline: str
    tone: str
    items: tuple[VerdictItem, ...]

    def item(self, key: str) -> VerdictItem:
        for it in self.items:
            if it.key == key:
                return it
        raise KeyError(f"no verdict item {key!r}; known: {[it.key for it in self.items]}")

    def as_dict(self) -> dict:
        return {"headline": self.headline, "tone": self.tone,
                "items": [{f.name: getattr(it, f.name) for f in fields(it)} for it in self.items]}

    @classmethod
    def from_dict(cls, d: Mapping) -> VerdictBox:
        return cls(headline=d["headline"], tone=d["tone"], items=tuple(VerdictItem(**it) for it in d["items"]))


def _g(x: float | None, digits: int = 3) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def _sync_item(runs: ScenarioRuns, cert: ScenarioCertificate, eq: ScenarioEquilibria) -> VerdictItem:
    b, ic = runs.basin, runs.runs[0]
    failed = b.starts - b.synchronized
    ic_ok = bool(ic.sync.synchronized)
    moving = {a.run: a for a in eq.approaching}
    ic_state = f"approaching {moving[0].target} (unsettled)" if 0 in moving else ic.final_state
    share = (f"from {b.synchronized} of {b.starts} random starts ({_pct(b.fraction)}, Wilson 95% "
             f"[{_pct(b.wilson_lo)}, {_pct(b.wilson_hi)}])" if b.starts else "no random starts ([verify] starts = 0)")
    text = f"{share}; your initial condition ends {ic_state} by t_end = {runs.t_end:g} s"
    groups: dict[str, list] = {}
    for a in eq.approaching:
        groups.setdefault(a.target, []).append(a)
    for target, group in groups.items():
        ends = [a.suggested_t_end for a in group]
        tip = (f"rerun with t_end >= {max(e for e in ends if e is not None):g} s (a linear estimate from the "
               f"abscissa {group[0].abscissa:.3g} 1/s)" if all(e is not None for e in ends)
               else "it is not stable there: it will move on")
        text += (f"; {len(group)} run(s) still approaching {target} (within {max(a.distance_deg for a in group):.2g} "
                 f"deg, not settled): {tip}")
    passed = ic_ok and failed == 0
    short = []
    if not ic_ok:
        short.append(f"your initial condition ends {ic_state}")
    if failed:
        starts_moving = {t: sum(1 for a in g if a.run > 0) for t, g in groups.items()}
        how = ", ".join(f"{k} still approaching {t}" for t, k in starts_moving.items() if k)
        short.append(f"{failed} of {b.starts} random starts did not synchronize by t_end ({_pct(failed / b.starts)}"
                     + (f"; {how}" if how else "") + ")")
    tone = ("guaranteed" if cert.initial.certified and failed == 0 and ic_ok else "sampled") if passed else "fails"
    return VerdictItem("synchronized", "Synchronizes", text, tone, passed, "; ".join(short) or None)


def _local_item(stab: ScenarioStability, m: ScenarioMargins, verdict: ClaimResult | None, delay: float) -> VerdictItem:
    if m.locally_stable:
        text = (f"yes at T = {delay:g} s: decay rate {m.decay_rate:.3g} 1/s (time constant {1 / m.decay_rate:.3g} s), "
                f"settles to 2% in {m.settling_time_2pct:.3g} s (4/|alpha|)")
        proved = verdict is not None and verdict.verdict == "proved"
        tone = "guaranteed" if proved else "sampled"
        if proved:
            text += "; certified (argument principle, ball arithmetic)"
        return VerdictItem("locally-stable", "Locally stable", text, tone, True)
    c = stab.c_min_degree_scaled
    short = f"spectral abscissa {m.abscissa:+.3g} 1/s >= 0 at T = {delay:g} s"
    return VerdictItem("locally-stable", "Locally stable",
                       f"no at T = {delay:g} s: spectral abscissa {m.abscissa:+.3g} 1/s (grows); K_D,i = c |N_i| I "
                       f"needs c >= {_g(c, 4)}", "fails", False, short)


def _delay_item(m: ScenarioMargins) -> VerdictItem:
    d = m.delay
    if not m.locally_stable:
        return VerdictItem("delay-margin", "Delay margin", f"none: unstable at T = {d.delay:g} s", "fails", False,
                           f"unstable at the given delay T = {d.delay:g} s")
    if d.delay_star is None:
        return VerdictItem("delay-margin", "Delay margin",
                           f"no crossing found: stable at every scanned delay from {d.searched_from:.3g} to "
                           f"{d.searched_up_to:.3g} s ({d.grid_points} delays)", "not-applicable", True)
    how = (f"certified on both sides (argument principle at T* - {d.offset:g} s, Krawczyk box at T* + {d.offset:g} s)"
           if d.certified else f"not certified: {d.reason}")
    text = (f"stable for T < T* = {d.delay_star:.6g} s ({d.ratio:.3g} x your T, +{d.margin:.4g} s; crossing at "
            f"{d.crossing_frequency:.3g} rad/s); {how}")
    return VerdictItem("delay-margin", "Delay margin", text, "guaranteed" if d.certified else "sampled", True)


def _gain_item(m: ScenarioMargins) -> VerdictItem:
    g = m.gain
    if not g.stable:
        return VerdictItem("gain-margin", "Gain margin on K_D", f"none: K_D = {g.shape} with c = {g.c:.4g} is not "
                           "locally stabilizing", "fails", None)
    hi = (f"loses stability above c = {g.c_high:.4g} (x{g.high_ratio:.3g})" if g.c_high is not None and g.high_ratio
          else f"stable up to c = {g.searched_up_to:.4g} (the scan's end)")
    lo = f"c >= {g.c_low:.4g}" + (f" (x{g.low_ratio:.3g} of yours)" if g.low_ratio is not None else "")
    return VerdictItem("gain-margin", "Gain margin on K_D",
                       f"K_D,i = {g.shape}, yours c = {g.c:.4g}: locally stable for {lo}; {hi}", "sampled", None)


def _certified_item(cert: ScenarioCertificate) -> VerdictItem:
    c = cert.initial
    if c.certified:
        e = c.certifying
        by = "" if e is None else f" by {e.name} (W(0) = {c.W0:.4g} < {e.threshold:.4g})"
        return VerdictItem("certified", "A-priori certificate",
                           f"the guarantee applies: your initial condition is certified{by}", "guaranteed", True)
    why = c.reason
    if c.best is not None and cert.W0_over_best is not None:
        why += f"; W(0) = {c.W0:.4g} is {cert.W0_over_best:.3g} x the largest threshold {c.best.threshold:.4g}"
    return VerdictItem("certified", "A-priori certificate", f"the guarantee does not apply: {why}",
                       "not-applicable", False, why)


def _cone_item(cert: ScenarioCertificate) -> VerdictItem:
    c = cert.initial
    if c.largest_certified_cone_deg is None:
        return VerdictItem("cone", "Certified cone", "none with these gains (the W rule must hold strictly)",
                           "not-applicable", None)
    w = "at rest" if c.cone_w_max == 0 else f"with |w_i| <= {c.cone_w_max:.3g} rad/s"
    return VerdictItem("cone", "Certified cone",
                       f"every start {w} within {c.largest_certified_cone_deg:.4g} deg of a common rotation "
                       f"synchronizes (by {c.cone_certificate})", "guaranteed", None)


def _unsync_item(eq: ScenarioEquilibria) -> VerdictItem:
    found = []
    rows = {r.key: r for r in eq.basins.rows}
    for t in eq.twisted:
        if t.spectrum.verdict == "stable":
            row = next((r for r in eq.basins.rows if r.q == t.q), None)
            moving = sum(1 for a in eq.approaching if a.q == t.q and a.run > 0)
            share = "" if not eq.basins.starts else \
                (f", basin: {0 if row is None else row.count} of {eq.basins.starts} starts settled there"
                 + (f", {moving} more approaching it" if moving else ""))
            cert = " (certified)" if t.certificate.certified else ""
            found.append(f"twisted q = {t.q} ({t.edge_angle_deg:.3g} deg per edge): stable, abscissa "
                         f"{t.spectrum.spectral_abscissa:.3g} 1/s{cert}{share}")
    for c in eq.classes:
        if c.q is None and any(s.verdict == "stable" for s in c.spectra):
            row = rows.get(c.key)
            share = "" if row is None else f", basin {row.count} of {eq.basins.starts} starts ({_pct(row.fraction)})"
            found.append(f"{c.kind}: stable{share}")
    if found:
        return VerdictItem("no-stable-unsynchronized", "Stable unsynchronized states", "; ".join(found), "fails",
                           False, f"{len(found)} stable unsynchronized state(s): " + "; ".join(found))
    what = "no twisted state is locally stable" if eq.order is not None else "none reached by the runs"
    tone = "sampled"
    return VerdictItem("no-stable-unsynchronized", "Stable unsynchronized states", f"none found ({what})", tone, True)


def _change_item(ch: ScenarioChanges) -> VerdictItem | None:
    if not ch.links:
        return None
    t = ch.link
    if t is not None:
        links = ", ".join(f"{i}-{j}" for i, j in t.links)
        why = ""
        if t.method == "dissection" and ch.faces is not None and ch.faces.stable_ring is not None:
            why = (f" ({len(t.links)} link(s): the fewest non-crossing links leaving no cycle face longer than "
                   f"{ch.faces.max_face} nodes; ring:{ch.faces.stable_ring} is the shortest ring with a stable "
                   "twisted state at these gains)")
        # a set works when each old twisted state is no equilibrium of the new graph or a linearly unstable one
        still = ", ".join(str(q) for q, _, _ in t.still_equilibria)
        twisted = (f"the old twisted states q = {still} are still equilibria, linearly unstable on the new graph"
                   if still else "no twisted state of the old ring is an equilibrium")
        return VerdictItem("what-to-change", "What to change",
                           f"add link(s) {links}{why}: rerun on the changed graph, every start synchronizes "
                           f"({t.synchronized} of {t.starts}, Wilson 95% [{_pct(t.wilson_lo)}, {_pct(t.wilson_hi)}]) "
                           f"and {twisted}", "sampled", None)
    best = max(ch.links, key=lambda x: x.synchronized)
    links = ", ".join(f"{i}-{j}" for i, j in best.links)
    return VerdictItem("what-to-change", "What to change",
                       f"no link set tried ({len(ch.links)} trials) made every start synchronize; the best, {links}, "
                       f"synchronizes {best.synchronized} of {best.starts} starts on rerun (the tables below list "
                       "every trial and how far each gain can move)", "not-applicable", None)


def _target_items(ch: ScenarioChanges) -> tuple[VerdictItem, ...]:
    """One line per ``[verify] target_decay`` / ``delay_margin``: the smallest K_D scale that reaches it,
    recomputed on the changed system (amber: a local, scanned result), or why none was found."""
    out = []
    for t in ch.targets:
        what = (f"decay rate {t.wanted:g} 1/s at your delay" if t.target == "decay"
                else f"delay margin {t.wanted:g} s (locally stable for every delay up to it)")
        yours = "" if t.yours is None else \
            f"; yours, c = {t.yours:.4g}, {'reaches' if t.yours_reach else 'does not reach'} it"
        key, label = f"target-{t.target.replace('_', '-')}", f"What to change: {what.split(' (')[0]}"
        if t.c is None:
            best = "" if t.best_scanned is None else f" (the best decay rate on the scan: {t.best_scanned:.4g} 1/s)"
            out.append(VerdictItem(key, label, f"no K_D,i = c |N_i| I with c up to {t.searched_up_to:.4g} reaches the "
                                   f"{what}{best}: change another gain or the delay{yours}", "not-applicable", None))
            continue
        if t.target == "decay":
            check = f"recomputed: decay rate {t.above:.4g} 1/s at c (1 + 1e-3)" + (
                "" if t.below is None else f", {t.below:.4g} 1/s at c (1 - 1e-3)")
        else:
            star = (f"T* = {t.above:.6g} s" if t.above is not None
                    else f"no crossing up to {t.margin_searched_up_to:.4g} s")
            check = f"recomputed: {star} at c (1 + 1e-3)" + (
                "" if t.below is None else f", unstable at T = {t.below:.4g} s at c (1 - 1e-3)")
        ok = "" if t.checked else " (the recomputation does not confirm it: see the table)"
        out.append(VerdictItem(key, label, f"K_D,i = c |N_i| I with c >= {t.c:.6g} N m s/rad reaches the {what} "
                               f"({check}; local, on a scan of c){ok}{yours}",
                               "sampled" if t.checked else "not-applicable", None))
    return tuple(out)


def verdict_box(*, delay: float, stability: ScenarioStability, runs: ScenarioRuns, certificate: ScenarioCertificate,
                equilibria: ScenarioEquilibria, margins: ScenarioMargins, changes: ScenarioChanges,
                verdicts: Mapping[str, ClaimResult]) -> VerdictBox:
    """The :class:`VerdictBox` of a scenario from its evidence and its claims' verdicts."""
    local = verdicts.get("scenario.local_stability")
    items: tuple[VerdictItem, ...] = (
        _sync_item(runs, certificate, equilibria), _local_item(stability, margins, local, delay),
        _delay_item(margins), _gain_item(margins), _certified_item(certificate), _cone_item(certificate),
             _unsync_item(equilibria))
    change = _change_item(changes)
    if change is not None:
        items = (*items, change)
    items = (*items, *_target_items(changes))
    sync = items[0]
    if sync.passed and items[1].passed:
        head, tone = ("Synchronizes: certified from your initial condition" if sync.tone == "guaranteed" else
                      "Synchronizes on every run, locally stable (sampled, not certified)"), sync.tone
    elif sync.passed:
        head, tone = "Every run synchronized, but synchronization is not locally stable", "fails"
    else:
        head, tone = f"Does not always synchronize: {sync.shortfall}", "fails"
    return VerdictBox(headline=head, tone=tone, items=items)
