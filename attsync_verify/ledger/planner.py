"""The planner: which evidence, claims and sections run, grouped into units, in which process.

Every claim declares the evidence it needs (``Claim.requires``); every section declares its
evidence (``REQUIRES``) and the claims whose verdicts it shows (``READS``). The planner joins
jobs that share evidence, directly or through a section, into *units* (connected components);
a unit computes each of its evidence kinds once (:func:`~attsync_verify.ledger.evidence.gather`),
then runs its claims, then its sections with the verdicts of the claims they read. Nothing is
shared through module state, and nothing depends on file names.

With ``jobs > 1`` units run on a spawned process pool, heaviest first (by the evidence's cost);
results are keyed by job, so the outcome does not depend on scheduling (only the timings do).
"""

from __future__ import annotations

import json
import os
import sys
import time
import traceback
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from typing import Any, TextIO

from ..io import dumps
from .budget import Budget
from .claims import Claim, ClaimResult, all_claims, run_claim
from .evidence import closure, gather
from .evidence import registry as evidence_registry
from .schema import SchemaError, SectionContent, SectionRow

__all__ = ["Unit", "Plan", "plan", "execute", "run_unit", "run_section", "section_row", "section_result_row",
           "StatusLine"]


@dataclass(frozen=True)
class Unit:
    """Jobs that share evidence: ``evidence`` (in dependency order), ``claims`` (ledger order), ``sections``."""

    evidence: tuple[str, ...]
    claims: tuple[str, ...]
    sections: tuple[str, ...]
    cost: float

    @property
    def jobs(self) -> int:
        return len(self.claims) + len(self.sections)


@dataclass(frozen=True)
class Plan:
    units: tuple[Unit, ...]
    claims: tuple[str, ...] = ()      # every claim that runs (selected, or read by a selected section)
    sections: tuple[str, ...] = ()
    skipped_sections: Mapping[str, str] = field(default_factory=dict)


def plan(claims: list[Claim], sections: list, *, selected_claims: Collection[str] | None = None,
         selected_sections: Collection[str] | None = None, registry: Mapping | None = None) -> Plan:
    """Group the selected claims and sections into units (see the module docstring).

    ``selected_claims`` / ``selected_sections``: sets of ids, or None for every one. A claim that
    a selected section reads always runs.
    """
    registry = evidence_registry() if registry is None else registry
    by_id = {c.id: c for c in claims}
    secs = [m for m in sections if selected_sections is None or m.SECTION_ID in selected_sections]
    skipped = {m.SECTION_ID: "skipped by the report config ([run] sections)" for m in sections if m not in secs}
    run_claims = [c.id for c in claims
                  if c.check is not None and (selected_claims is None or c.id in selected_claims)]
    for m in secs:
        for cid in getattr(m, "READS", ()):
            if cid in by_id and by_id[cid].check is not None and cid not in run_claims:
                run_claims.append(cid)
    run_claims.sort(key=[c.id for c in claims].index)
    parent: dict = {}

    def find(x):
        parent.setdefault(x, x)
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(a, b):
        parent[find(a)] = find(b)

    needs: dict = {}
    for cid in run_claims:
        node = ("claim", cid)
        find(node)
        needs[node] = closure(by_id[cid].requires, registry)
        for e in needs[node]:
            union(node, ("evidence", e))
    for m in secs:
        node = ("section", m.SECTION_ID)
        find(node)
        needs[node] = closure(getattr(m, "REQUIRES", ()), registry)
        for e in needs[node]:
            union(node, ("evidence", e))
        for cid in getattr(m, "READS", ()):
            if cid in run_claims:
                union(node, ("claim", cid))
    groups: dict = {}
    for node in list(parent):
        if node[0] != "evidence":
            groups.setdefault(find(node), []).append(node)
    units = []
    for members in groups.values():
        ev = closure(sorted({e for n in members for e in needs[n]}), registry)
        cl = tuple(c for c in run_claims if ("claim", c) in members)
        se = tuple(m.SECTION_ID for m in secs if ("section", m.SECTION_ID) in members)
        cost = sum(registry[e].cost for e in ev) + 0.05 * len(cl) + 0.5 * len(se)
        units.append(Unit(evidence=tuple(ev), claims=cl, sections=se, cost=cost))
    units.sort(key=lambda u: (-u.cost, u.claims[:1] + u.sections[:1]))
    return Plan(units=tuple(units), claims=tuple(run_claims), sections=tuple(m.SECTION_ID for m in secs),
                skipped_sections=skipped)


# -------------------------------------------------------------------------- running one unit

def section_result_row(mod: Any, status: str, *, sid: str | None = None, runtime_s: float | None = None,
                       error: str | None = None, tb: str | None = None, content: dict | None = None) -> dict:
    """A section's row in report.json (the schema's :class:`SectionRow`), for a result or an error."""
    sid = sid if sid is not None else mod.SECTION_ID
    row = SectionRow(id=sid, title=getattr(mod, "TITLE", sid), status=status, order=getattr(mod, "ORDER", 100),
                     runtime_s=runtime_s, error=error, traceback=tb)
    return {**row.as_dict(), "content": content}


def run_section(mod: Any, budget: Budget, evidence: Mapping[str, Any], verdicts: Mapping[str, ClaimResult],
                progress: Callable[[float], None]) -> dict:
    """Run one section; a crash or invalid data is an ``error`` row, never a pass."""
    t0 = time.perf_counter()
    try:
        kw = {name: evidence[name] for name in getattr(mod, "REQUIRES", ())}
        content = mod.compute(budget, progress, verdicts=verdicts, **kw)
        try:
            plain = json.loads(dumps(content))  # numpy values become JSON numbers, NaN becomes null
        except (TypeError, ValueError) as exc:
            return section_result_row(mod, "error", error=f"invalid section data: not JSON-serialisable: {exc}",
                                      runtime_s=time.perf_counter() - t0)
        try:  # the schema's one validator (the renderer uses the same one)
            checked = SectionContent.from_dict(plain).as_dict()
        except SchemaError as exc:
            return section_result_row(mod, "error", error=f"invalid section data: {exc}",
                                      runtime_s=time.perf_counter() - t0)
    except Exception as exc:  # a crashing section is an error row, never a pass
        return section_result_row(mod, "error", error=f"{type(exc).__name__}: {exc}", tb=traceback.format_exc(),
                                  runtime_s=time.perf_counter() - t0)
    return section_result_row(mod, "ok", content=checked, runtime_s=time.perf_counter() - t0)


def section_row(mod: Any, budget: Budget, *, registry: Mapping | None = None) -> dict:
    """Run one section on its own (its evidence and the claims it reads included), in this process:
    the row the report would hold (``status``, ``content``, ...)."""
    registry = evidence_registry() if registry is None else registry
    by_id = {c.id: c for c in all_claims()}
    reads = [by_id[cid] for cid in getattr(mod, "READS", ()) if cid in by_id]
    p = plan(reads, [mod], registry=registry)
    res = execute(p, budget, claims=reads, sections=[mod], registry=registry)
    return res["sections"][mod.SECTION_ID]


def _claim_row(claim: Claim, res: ClaimResult) -> dict:
    try:
        return json.loads(dumps(res.as_dict()))
    except Exception as exc:  # unserialisable evidence in a result
        return json.loads(dumps(claim.result("error", message=f"{type(exc).__name__}: {exc}",
                                             details={"traceback": traceback.format_exc()}).as_dict()))


def _error_result(claim: Claim, message: str, tb: str | None = None) -> ClaimResult:
    return claim.result("error", message=message, details={"traceback": tb} if tb else {})


def run_unit(unit: Unit, budget: Budget, *, claims: Mapping[str, Claim], sections: Mapping[str, Any],
             registry: Mapping, notify: Callable[[str, str, float], None],
             have: Mapping[str, Any] | None = None) -> dict:
    """Run one unit in this process. Returns ``{"claims": {id: row}, "sections": {id: row},
    "evidence": {name: seconds}}``; evidence that fails to compute turns every job needing it into
    an error row. ``have`` holds evidence computed already for this budget (not recomputed)."""
    out: dict = {"claims": {}, "sections": {}, "evidence": {}}
    evidence: dict = {n: have[n] for n in unit.evidence if have is not None and n in have}
    failed: dict[str, str] = {}
    for name in unit.evidence:
        if name in evidence:
            continue
        kind = registry[name]
        bad = [d for d in kind.requires if d in failed]
        if bad:
            failed[name] = failed[bad[0]]
            continue
        notify("evidence", name, 0.0)
        t0 = time.perf_counter()
        try:
            evidence.update(gather([name], budget, registry, have=evidence,
                                   progress=lambda n, f: notify("evidence", n, min(f, 0.99))))
        except Exception as exc:
            failed[name] = f"evidence {name!r} failed: {type(exc).__name__}: {exc}\n{traceback.format_exc()}"
        out["evidence"][name] = time.perf_counter() - t0
        notify("evidence", name, 1.0)
    results: dict[str, ClaimResult] = {}
    for cid in unit.claims:
        c = claims[cid]
        notify("claim", cid, 0.0)
        miss = [failed[e] for e in closure(c.requires, registry) if e in failed]
        if miss:
            msg, _, tb = miss[0].partition("\n")
            results[cid] = _error_result(c, msg, tb)
        else:
            results[cid] = run_claim(c, budget, evidence)
        out["claims"][cid] = _claim_row(c, results[cid])
        notify("claim", cid, 1.0)
    for sid in unit.sections:
        mod = sections[sid]
        notify("section", sid, 0.0)
        miss = [failed[e] for e in closure(getattr(mod, "REQUIRES", ()), registry) if e in failed]
        if miss:
            msg, _, tb = miss[0].partition("\n")
            out["sections"][sid] = section_result_row(mod, "error", runtime_s=0.0, error=msg, tb=tb)
        else:
            reads = {cid: results[cid] for cid in getattr(mod, "READS", ()) if cid in results}
            out["sections"][sid] = run_section(mod, budget, evidence, reads, _section_progress(notify, sid))
        notify("section", sid, 1.0)
    return out


def _section_progress(notify: Callable[[str, str, float], None], sid: str) -> Callable[[float], None]:
    """A section's progress callback: ``notify("section", sid, fraction)``, below 1 until the section is done."""
    def progress(fraction: float) -> None:
        notify("section", sid, min(float(fraction), 0.99))
    return progress


def _ignore_notice(_kind: str, _key: str, _frac: float) -> None:
    pass


# -------------------------------------------------------------------------- processes

_WORKER_QUEUE = None  # set in each spawned worker by its initializer (progress messages to the parent)


def _init_worker(queue, parent: int | None = None) -> None:
    """Worker initializer: the progress queue, and the worker dies with its parent (a killed
    ``report`` leaves no orphaned worker)."""
    global _WORKER_QUEUE
    if parent is not None:
        from ..search.executors import die_with_parent

        die_with_parent(parent)
    _WORKER_QUEUE = queue


def _open_pool(workers: int, ctx: Any, queue: Any) -> Any:
    """The planner's process pool: ``workers`` spawned processes that die with this one."""
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                               initargs=(queue, os.getpid()))


def _worker_notify(kind: str, key: str, frac: float) -> None:
    if _WORKER_QUEUE is not None:
        try:
            _WORKER_QUEUE.put_nowait((kind, key, float(frac)))
        except Exception:  # progress must never break a run
            pass


def _worker_unit(unit: Unit, budget: Budget) -> dict:  # top level: pickled by reference
    from .sections import section_modules

    return run_unit(unit, budget, claims={c.id: c for c in all_claims()},
                    sections={m.SECTION_ID: m for m in section_modules()}, registry=evidence_registry(),
                    notify=_worker_notify)


def execute(p: Plan, budget: Budget, *, claims: list[Claim], sections: list, registry: Mapping, jobs: int = 1,
            status: StatusLine | None = None, spawn: bool = True, have: Mapping[str, Any] | None = None) -> dict:
    """Run every unit of ``p``: in this process when ``jobs <= 1``, when ``spawn`` is false (the
    claims, sections or registry were injected: tests), when evidence is handed in (``have``: computed
    already for this budget, e.g. once per test session) or when there is a single unit; else on
    ``jobs`` spawned worker processes, which rebuild the built-in claims, sections and registry.

    Returns ``{"claims": {id: row}, "sections": {id: row}, "evidence": {name: seconds}}``.
    """
    notify = status.update if status is not None else _ignore_notice
    if jobs > 1 and spawn and have is None and len(p.units) > 1:
        return _run_parallel(p, budget, jobs, notify)
    merged: dict = {"claims": {}, "sections": {}, "evidence": {}}
    cl = {c.id: c for c in claims}
    se = {m.SECTION_ID: m for m in sections}
    for unit in p.units:
        res = run_unit(unit, budget, claims=cl, sections=se, registry=registry, notify=notify, have=have)
        for k in merged:
            merged[k].update(res[k])
    return merged


def _run_parallel(p: Plan, budget: Budget, jobs: int, notify) -> dict:
    import multiprocessing as mp
    import queue as _queue
    from concurrent.futures import FIRST_COMPLETED, wait

    ctx = mp.get_context("spawn")  # never fork: numba's threading layer (OpenMP) is not fork-safe
    q = ctx.Queue()
    workers = min(jobs, len(p.units))
    merged: dict = {"claims": {}, "sections": {}, "evidence": {}}
    saved = os.environ.get("NUMBA_NUM_THREADS")
    if saved is None:  # the spawned workers inherit the environment: share the cores, do not oversubscribe
        os.environ["NUMBA_NUM_THREADS"] = str(max(1, (os.cpu_count() or 1) // workers))
    try:
        with _open_pool(workers, ctx, q) as pool:
            futures = {pool.submit(_worker_unit, unit, budget): unit for unit in p.units}
            pending = set(futures)
            while pending:
                done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
                while True:
                    try:
                        notify(*q.get_nowait())
                    except _queue.Empty:
                        break
                for fut in done:
                    unit = futures[fut]
                    try:
                        res = fut.result()
                    except Exception as exc:  # a worker died: every job of the unit is an error
                        res = _crash_rows(unit, exc)
                    for k in merged:
                        merged[k].update(res[k])
    finally:
        if saved is None:
            os.environ.pop("NUMBA_NUM_THREADS", None)
    return merged


def _crash_rows(unit: Unit, exc: BaseException) -> dict:
    from .sections import section_modules

    msg = f"worker process failed: {type(exc).__name__}: {exc}"
    by_id = {c.id: c for c in all_claims()}
    mods = {m.SECTION_ID: m for m in section_modules()}
    return {"claims": {cid: json.loads(dumps(by_id[cid].result("error", message=msg).as_dict()))
                       for cid in unit.claims},
            "sections": {sid: section_result_row(mods.get(sid), "error", sid=sid, error=msg) for sid in unit.sections},
            "evidence": {}}


# -------------------------------------------------------------------------- the status line

class StatusLine:
    """The report's progress on stderr, TTY only (tqdm): one bar counting the jobs done, the running
    sections and evidence with their own percentages after it, and a line per finished section.
    The hand-written line it replaces did nothing tqdm cannot: several concurrent bars become the
    bar's postfix. Silent when stderr is not a terminal (``enabled`` overrides)."""

    def __init__(self, total: int, stream: TextIO | None = None, enabled: bool | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total = max(1, total)
        self.running: dict[str, float] = {}
        self.t0 = time.perf_counter()
        self._bar: Any = None  # a tqdm bar when enabled
        self._drawn = 0.0
        if self.enabled:
            from tqdm import tqdm  # type: ignore[import-untyped]  # no type information (types-tqdm: not installed)

            self._bar = tqdm(total=self.total, desc="report", unit="job", file=self.stream, leave=False,
                             mininterval=0.2, bar_format="{desc} {n}/{total} jobs |{bar:20}| {elapsed}{postfix}")

    def update(self, kind: str, key: str, frac: float) -> None:
        label = key if kind in ("section", "evidence") else "claims"
        if frac >= 1.0:
            self.running.pop(label, None)
            if kind != "evidence" and self._bar is not None:
                self._bar.update(1)
            if kind == "section" and self._bar is not None:
                self._bar.write(f"  section {key:<14} done  {time.perf_counter() - self.t0:7.1f}s", file=self.stream)
        elif kind in ("section", "evidence"):
            self.running[label] = frac
        self.draw(force=frac >= 1.0)

    def draw(self, *, force: bool = False) -> None:
        if self._bar is None:
            return
        self._bar.set_postfix_str(" ".join(f"{k} {int(100 * v)}%" for k, v in self.running.items()), refresh=False)
        now = time.perf_counter()
        if force or now - self._drawn >= 0.2:  # progress callbacks can be frequent: redraw at most 5 times a second
            self._drawn = now
            self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
