"""The verification report's document: run the planner over the ledger and the sections, then
assemble ``report.json`` (header, ledger, sections, reproducibility, timings). Renders nothing
(that is :mod:`attsync_verify.report.render`, which needs only the JSON).

Document layout (``schema_version`` :data:`~attsync_verify.ledger.schema.REPORT_SCHEMA_VERSION`)::

    {"schema_version": 2, "kind": "attsync-verify-report",
     "header": {title, citation, doi, toolkit_version, git {revision, dirty}, date, machine {...},
                level, budget {samples, seed, level}, seeds {...}, jobs, runtime_s,
                summary {verdict: count}, summary_by_source {paper|reading|finding: {verdict: count}},
                sections_summary {ok, error, skipped},
                counterexamples {rows, distinct, by_source {src: {rows, distinct}}, shared [[claim, ...]]},
                distinct_counterexamples, exit_code},
     "findings": [{claim, question, section}, ...] (the page opens with them: ledger/headlines.py),
     "ledger": {"claims": [ClaimResult.as_dict() + runtime_s, ...]},
     "sections": [{id, title, order, status "ok"|"error"|"skipped", runtime_s, error, traceback,
                   content (the section schema: values, figures, tables, verdicts, cases) | null}, ...],
     "reproducibility": {commands, versions, config, config_file},
     "timings": {"sections": {id: s}, "claims": {id: s}, "evidence": {name: s}, "total_s": s}}

The shape is :class:`attsync_verify.ledger.schema.ReportDocument`; the document is validated by it
before it is returned.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from .._version import __version__
from ..errors import ConfigError
from ..io import dumps
from ..ledger.claims import SOURCES, VERDICTS, Claim, all_claims, select_claims
from ..ledger.evidence import EvidenceKind
from ..ledger.evidence import registry as evidence_registry
from ..ledger.headlines import counterexample_counts
from ..ledger.headlines import findings as headline_findings
from ..ledger.planner import StatusLine, execute, plan, section_result_row
from ..ledger.schema import REPORT_SCHEMA_VERSION, ReportDocument, SchemaError
from ..ledger.sections import section_modules as default_sections
from .config import ReportConfig

if TYPE_CHECKING:  # the scenario report imports the scenario's evidence when it is built
    from ..ledger.evidence.scenario import ScenarioInput

__all__ = ["CITATION", "DOI", "VERSION_PACKAGES", "build_report", "build_scenario_report", "git_revision", "versions"]

CITATION = ('Hanlei Wang and Yongchun Xie, "On Attitude Synchronization of Multiple Rigid Bodies with Time '
            'Delays", Proceedings of the 18th IFAC World Congress, Milano, 2011, pp. 8774-8779')
DOI = "10.3182/20110828-6-IT-1002.00144"
VERSION_PACKAGES = ("numpy", "scipy", "sympy", "hypothesis", "networkx", "matplotlib", "jinja2", "numba",
                    "latex2mathml", "tqdm")


def git_revision(path: str | Path | None = None) -> dict:
    """``{"revision": sha | None, "dirty": bool | None}`` of the checkout holding the package."""
    where = Path(path) if path is not None else Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=10)
        if rev.returncode != 0:
            return {"revision": None, "dirty": None, "note": "not a git checkout"}
        st = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=where,
                            capture_output=True, text=True, timeout=10)
        return {"revision": rev.stdout.strip(), "dirty": bool(st.stdout.strip()) if st.returncode == 0 else None}
    except (OSError, subprocess.SubprocessError):
        return {"revision": None, "dirty": None, "note": "git not available"}


def versions() -> dict:
    """Versions of Python and of the numerical packages (from their metadata; nothing is imported)."""
    from importlib import metadata

    out: dict[str, str | None] = {"python": platform.python_version(), "attsync-verify": __version__}
    for name in VERSION_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _machine() -> dict:
    try:
        from ..sim.simulate import numba_available

        backend = "numba" if numba_available() else "numpy"
    except ImportError:  # pragma: no cover
        backend = "numpy"
    return {"platform": platform.platform(), "machine": platform.machine(), "processor": platform.processor(),
            "python": platform.python_version(), "cpu_count": os.cpu_count(), "simulator_backend": backend}


def build_report(config: ReportConfig, *, date: str | None = None, section_modules: list | None = None,
                 claims: list[Claim] | None = None, registry: Mapping[str, EvidenceKind] | None = None,
                 progress: bool | None = None,
                 argv: list[str] | None = None, out_dir: str | None = None,
                 evidence: dict | None = None) -> dict:
    """Run every claim and section under ``config`` and return the report document (plain JSON data).

    Parameters
    ----------
    config : ReportConfig
    date : ISO-8601 timestamp to record (default: ``SOURCE_DATE_EPOCH`` if set, else now, UTC);
        injectable so tests are stable.
    section_modules, claims, registry : override discovery (tests); with any given the run is in-process.
    progress : draw the status line on stderr (default: when stderr is a terminal).
    argv : the command-line flags used, for the reproducibility commands.
    out_dir : where the report is written, for the reproducibility commands.
    evidence : evidence computed already under ``config``'s budget (name -> object; e.g. once per test
        session); the run is then in-process and recomputes none of it.

    Notes
    -----
    With ``config.jobs > 1`` the workers are spawned (not forked: numba's threading layer is not
    fork-safe), so a script calling this must do so under ``if __name__ == "__main__":``.
    """
    t_start = time.perf_counter()
    budget = config.budget()
    injected = section_modules is not None or claims is not None or registry is not None
    section_mods = list(section_modules) if section_modules is not None else default_sections()
    claim_list = list(claims) if claims is not None else all_claims()
    registry = registry if registry is not None else evidence_registry()
    selected = None if config.claims is None else {c.id for c in select_claims(list(config.claims))}
    p = plan(claim_list, section_mods, selected_claims=selected,
             selected_sections=None if config.sections is None else set(config.sections), registry=registry)
    status = StatusLine(sum(u.jobs for u in p.units), enabled=progress)
    try:
        results = execute(p, budget, claims=claim_list, sections=section_mods, registry=registry, jobs=config.jobs,
                          status=status, spawn=not injected and section_mods == default_sections(), have=evidence)
    finally:
        status.close()

    ledger = []
    for c in claim_list:
        if c.id in results["claims"]:
            ledger.append(results["claims"][c.id])
        elif c.check is not None and selected is not None and c.id not in selected:
            skipped = c.result("not-checked", message="skipped by the report config ([run] claims)")
            ledger.append(json.loads(dumps(skipped.as_dict())))
        else:
            ledger.append(json.loads(dumps(c.result("not-checked", message="no check implemented yet").as_dict())))
    sections = []
    for m in section_mods:
        if m.SECTION_ID in results["sections"]:
            sections.append(results["sections"][m.SECTION_ID])
        else:
            sections.append(section_result_row(m, "skipped", error=p.skipped_sections.get(m.SECTION_ID, "not run")))
    sections.sort(key=lambda s: (s["order"], s["id"]))
    summary = {v: 0 for v in VERDICTS}
    by_source = {src: {v: 0 for v in VERDICTS} for src in SOURCES}
    for r in ledger:
        summary[r["verdict"]] += 1
        by_source[r.get("source") or "paper"][r["verdict"]] += 1
    sec_summary = {k: sum(1 for s in sections if s["status"] == k) for k in ("ok", "error", "skipped")}
    # violated rows and the distinct counterexamples behind them (one saved case refuting two claims counts once)
    counterexamples = counterexample_counts(ledger, SOURCES)
    exit_code = 1 if (summary["error"] or sec_summary["error"]) else 0
    runtime = time.perf_counter() - t_start
    report = {
        "schema_version": REPORT_SCHEMA_VERSION,
        "kind": "attsync-verify-report",
        "header": {
            "title": "attsync-verify: verification report",
            "citation": CITATION, "doi": DOI, "toolkit_version": __version__, "git": git_revision(),
            "date": date if date is not None else _now(),
            "machine": _machine(), "level": config.level, "budget": {"samples": budget.samples, "seed": budget.seed,
                                                                     "level": budget.level},
            "seeds": {"budget_seed": budget.seed,
                      "note": "every check and section derives its random draws from the budget seed"},
            "jobs": config.jobs, "runtime_s": runtime, "summary": summary, "summary_by_source": by_source,
            "sections_summary": sec_summary,
            "counterexamples": counterexamples, "distinct_counterexamples": counterexamples["distinct"],
            "exit_code": exit_code,
        },
        "findings": headline_findings([r["claim"] for r in ledger if r["verdict"] != "not-checked"],
                                      [s["id"] for s in sections if s["status"] == "ok"]),
        "ledger": {"claims": ledger},
        "sections": sections,
        "reproducibility": _reproducibility(config, argv, out_dir),
        "timings": {"sections": {s["id"]: s["runtime_s"] for s in sections},
                    "claims": {r["claim"]: r["runtime_s"] for r in ledger}, "evidence": results["evidence"],
                    "total_s": runtime},
    }
    report = json.loads(dumps(report))
    try:
        ReportDocument.from_dict(report, source="report")  # the one validator (sections were checked one by one)
    except SchemaError as exc:  # not bad input: the assembler itself produced a wrong shape
        raise RuntimeError(f"internal error: the assembled report does not match its schema: {exc}") from exc
    return report


def build_scenario_report(config: ReportConfig, scenario_input: ScenarioInput, *, date: str | None = None,
                          progress: bool | None = None, argv: list[str] | None = None,
                          out_dir: str | None = None) -> dict:
    """The report document of ONE user's system (``report --scenario FILE.toml``): the same schema,
    page and exit codes as :func:`build_report`, with the scenario's claims as its ledger, the
    ``scenario`` section, and the evidence built for that scenario (run in this process).

    Parameters
    ----------
    config : ReportConfig
        Level and seed (the seed draws the random starts); ``claims``/``sections`` must be None.
    scenario_input : attsync_verify.ledger.evidence.scenario.ScenarioInput
    date, progress, argv, out_dir : as for :func:`build_report`.
    """
    from ..ledger.checks.scenario import claims_for
    from ..ledger.evidence.scenario import scenario_registry
    from ..ledger.sections import scenario as scenario_section

    inp = scenario_input
    inp = replace(inp, spec=inp.spec.at_level(config.level))  # [verify] starts from the level unless set
    if config.claims is not None or config.sections is not None:
        raise ConfigError("[run] claims and sections select parts of the paper's report; a scenario report has "
                          "its own")
    if argv is None:
        argv = ([f"--{config.level}"] if config.level != "default" else []) + \
            (["--seed", str(config.seed)] if config.seed else []) + \
            (["--scenario", inp.path] if inp.path else [])
    config = replace(config, jobs=1)  # injected claims, sections and registry run in this process
    report = build_report(config, date=date, section_modules=[scenario_section], claims=claims_for(inp),
                          registry=scenario_registry(inp), progress=progress, argv=argv, out_dir=out_dir)
    h = report["header"]
    h["title"] = f"attsync-verify: scenario report, {inp.scenario.name}"
    h["scenario"] = {"name": inp.scenario.name, "file": inp.path}
    h["budget"]["samples"] = inp.spec.starts + 1  # the runs behind every sampled verdict
    repro = report["reproducibility"]
    repro["config"]["samples"] = inp.spec.starts + 1
    if not inp.path:  # built in Python: no file for the command line to read
        repro["commands"] = [c if not c.startswith("attsync-verify report") else
                             "# built in Python (attsync_verify.verify) from a scenario without a file: save it as "
                             "TOML and run attsync-verify report --scenario FILE.toml" for c in repro["commands"]]
    repro["scenario_file"] = {"path": inp.path, "text": inp.text} if inp.path else None
    repro["scenario"] = json.loads(dumps({**inp.scenario.describe(), "verify": inp.spec.as_dict()}))
    return report


def _now() -> str:
    """The report's timestamp: ``SOURCE_DATE_EPOCH`` when set (reproducible builds), else now (UTC)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is not None and epoch.strip().isdigit():
        return _dt.datetime.fromtimestamp(int(epoch), _dt.UTC).isoformat(timespec="seconds")
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def _reproducibility(config: ReportConfig, argv: list[str] | None, out_dir: str | None) -> dict:
    out = out_dir or "reports/latest"
    flags = argv if argv is not None else (
        ([f"--{config.level}"] if config.level != "default" else [])
        + (["--seed", str(config.seed)] if config.seed else [])
        + (["--config", config.config_file] if config.config_file else []))
    report_cmd = " ".join(["attsync-verify", "report", *flags])
    git = git_revision()
    commands = []
    if git.get("revision"):
        commands.append(f"git checkout {git['revision']}")
    commands += ["python3 -m pip install -e .", report_cmd,
                 f"attsync-verify render {out}/report.json --out {out}"]
    cfg_text = None
    if config.config_file:
        try:
            cfg_text = Path(config.config_file).read_text(encoding="utf-8")
        except OSError:
            cfg_text = None
    return {"commands": commands, "versions": versions(), "config": config.as_dict(),
            "config_file": {"path": config.config_file, "text": cfg_text} if config.config_file else None,
            "python_executable": sys.executable}


