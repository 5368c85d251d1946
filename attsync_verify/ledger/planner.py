"""Computation of the verification report: the schema-versioned ``report.json`` document.

This module runs every claim of the ledger and every report section and collects plain data;
it renders nothing (that is :mod:`attsync_verify.report.render`, which needs only the JSON).

Document layout (``schema_version`` :data:`REPORT_SCHEMA_VERSION`)::

    {"schema_version": 1, "kind": "attsync-verify-report",
     "header": {title, citation, doi, toolkit_version, git {revision, dirty}, date, machine {...},
                level, budget {samples, seed, level}, seeds {...}, jobs, runtime_s,
                summary {verdict: count}, sections_summary {ok, error, skipped}, exit_code},
     "ledger": {"claims": [ClaimResult.as_dict() + runtime_s, ...]},
     "sections": [{id, title, order, status "ok"|"error"|"skipped", runtime_s, error, traceback,
                   content (the section schema) | null}, ...],
     "reproducibility": {commands, versions, config, config_file},
     "timings": {"sections": {id: s}, "claims": {id: s}, "total_s": s}}

Budgets and configuration
-------------------------
Precedence, applied in :func:`resolve_config`:
  1. built-in defaults (:data:`LEVELS`, seed 0, 2 worker processes);
  2. the ``--config FILE.toml`` file (:data:`CONFIG_SCHEMA`; unknown keys are an error);
  3. command-line flags (``--quick`` / ``--thorough``, ``--seed``, ``--jobs``).

Execution: claims and sections run in "units" (a section plus the claims of the check module of
the same name, which share its cached simulations; or the claims of one check module). With
``jobs > 1`` units run on a ``ProcessPoolExecutor``; every job gets the same budget whatever
process runs it and results are reassembled in ledger / ``ORDER`` order, so the document does
not depend on scheduling (only the timings do).
"""

from __future__ import annotations

import datetime as _dt
import importlib
import json
import os
import platform
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from .._version import __version__
from .claims import VERDICTS, Budget, Claim, all_claims, run_claim
from ..errors import ConfigError
from ..io import dumps, read_toml

__all__ = [
    "REPORT_SCHEMA_VERSION", "LEVELS", "CONFIG_SCHEMA", "CITATION", "ReportConfig", "load_config",
    "resolve_config", "build_report", "validate_section_content", "git_revision", "versions",
]

REPORT_SCHEMA_VERSION = 1
CITATION = ('Hanlei Wang and Yongchun Xie, "On Attitude Synchronization of Multiple Rigid Bodies with Time '
            'Delays", Proceedings of the 18th IFAC World Congress, Milano, 2011, pp. 8774-8779')
DOI = "10.3182/20110828-6-IT-1002.00144"

#: Samples per sampled check at each level (the same numbers as ``attsync-verify check``). Sections
#: and checks scale their inner work from ``budget.level`` (see their modules).
LEVELS: dict[str, dict[str, int]] = {"quick": {"samples": 10}, "default": {"samples": 50},
                                     "thorough": {"samples": 1000}}
#: ``--config FILE.toml``: tables and their keys (anything else is an error).
CONFIG_SCHEMA: dict[str, set[str]] = {"budget": {"level", "samples", "seed"}, "run": {"jobs", "claims", "sections"}}
MAX_JOBS = 16
VERSION_PACKAGES = ("numpy", "scipy", "sympy", "hypothesis", "networkx", "matplotlib", "jinja2", "numba")


@dataclass(frozen=True)
class ReportConfig:
    """The resolved configuration of one report run.

    ``claims`` / ``sections`` restrict what runs (None = everything); claims left out still appear
    in the ledger as ``not-checked`` ("skipped by the report config"), sections as ``skipped``.
    """

    level: str = "default"
    samples: int | None = None
    seed: int = 0
    jobs: int = 2
    claims: tuple[str, ...] | None = None
    sections: tuple[str, ...] | None = None
    config_file: str | None = None

    def budget(self) -> Budget:
        return Budget(samples=self.samples or LEVELS[self.level]["samples"], seed=self.seed, level=self.level)

    def as_dict(self) -> dict:
        b = self.budget()
        return {"level": self.level, "samples": b.samples, "seed": self.seed, "jobs": self.jobs,
                "claims": None if self.claims is None else list(self.claims),
                "sections": None if self.sections is None else list(self.sections),
                "config_file": self.config_file}


def _int(where: str, value, *, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum or \
            (maximum is not None and value > maximum):
        rng = f">= {minimum}" if maximum is None else f"in {minimum}..{maximum}"
        raise ConfigError(f"{where} must be an integer {rng}, got {value!r}")
    return value


def _names(where: str, value) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(f"{where} must be a list of non-empty strings, got {value!r}")
    return tuple(value)


def load_config(path: str | Path) -> dict:
    """Read and validate a report config file; returns the parsed tables (unknown keys are an error).

    Example::

        [budget]
        level = "quick"        # quick | default | thorough
        samples = 20           # samples per sampled check (default: the level's)
        seed = 3
        [run]
        jobs = 2               # worker processes
        claims = ["lemma1"]    # only these claim ids / groups run (others: not-checked)
        sections = ["simulation"]   # only these section ids run (others: skipped)
    """
    p = Path(path)
    data = read_toml(p)
    for key, val in data.items():
        if key not in CONFIG_SCHEMA:
            raise ConfigError(f"unknown table {key!r} in {str(p)!r}; known: {', '.join(sorted(CONFIG_SCHEMA))}")
        if not isinstance(val, dict):
            raise ConfigError(f"[{key}] in {str(p)!r} must be a table, got {val!r}")
        for k in val:
            if k not in CONFIG_SCHEMA[key]:
                raise ConfigError(f"unknown key {k!r} in [{key}] of {str(p)!r}; known: "
                                  f"{', '.join(sorted(CONFIG_SCHEMA[key]))}")
    return data


def resolve_config(*, config_file: str | Path | None = None, level: str | None = None, seed: int | None = None,
                   jobs: int | None = None) -> ReportConfig:
    """Defaults < config file < flags (see the module docstring). Everything is validated here."""
    # 1. built-in defaults
    kw: dict[str, Any] = {"level": "default", "samples": None, "seed": 0, "jobs": 2, "claims": None,
                          "sections": None, "config_file": None}
    # 2. the config file
    if config_file is not None:
        data = load_config(config_file)
        kw["config_file"] = str(config_file)
        b, r = data.get("budget", {}), data.get("run", {})
        if "level" in b:
            if b["level"] not in LEVELS:
                raise ConfigError(f"[budget] level must be one of {', '.join(LEVELS)}, got {b['level']!r}")
            kw["level"] = b["level"]
        if "samples" in b:
            kw["samples"] = _int("[budget] samples", b["samples"], minimum=1)
        if "seed" in b:
            kw["seed"] = _int("[budget] seed", b["seed"], minimum=0)
        if "jobs" in r:
            kw["jobs"] = _int("[run] jobs", r["jobs"], minimum=1, maximum=MAX_JOBS)
        if "claims" in r:
            kw["claims"] = _names("[run] claims", r["claims"])
        if "sections" in r:
            kw["sections"] = _names("[run] sections", r["sections"])
    # 3. command-line flags
    if level is not None:
        if level not in LEVELS:
            raise ConfigError(f"level must be one of {', '.join(LEVELS)}, got {level!r}")
        kw["level"] = level
    if seed is not None:
        kw["seed"] = _int("--seed", seed, minimum=0)
    if jobs is not None:
        kw["jobs"] = _int("--jobs", jobs, minimum=1, maximum=MAX_JOBS)
    cfg = ReportConfig(**kw)
    # names must exist (validated before any work)
    if cfg.claims is not None:
        from .claims import select_claims

        select_claims(list(cfg.claims))
    if cfg.sections is not None:
        known = {m.SECTION_ID for m in _section_modules()}
        for s in cfg.sections:
            if s not in known:
                raise ConfigError(f"unknown section {s!r} in [run] sections; known: {', '.join(sorted(known)) or '(none)'}")
    return cfg


def _section_modules() -> list:
    from .sections import section_modules

    return section_modules()


# -- header pieces ---------------------------------------------------------------------------------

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

    out = {"python": platform.python_version(), "attsync-verify": __version__}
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


# -- section schema --------------------------------------------------------------------------------

def validate_section_content(data: Any) -> list[str]:
    """Problems with a section's returned data against the shared section schema ([] when valid)."""
    problems: list[str] = []
    if not isinstance(data, dict):
        return [f"compute() must return a dict, got {type(data).__name__}"]
    allowed = {"paragraphs", "figures", "tables", "verdicts", "cases"}
    for k in data:
        if k not in allowed:
            problems.append(f"unknown key {k!r}")
    for key in allowed:
        if key in data and not isinstance(data[key], list):
            problems.append(f"{key!r} must be a list")
    if problems:
        return problems
    for i, p in enumerate(data.get("paragraphs", [])):
        if not isinstance(p, str):
            problems.append(f"paragraphs[{i}] must be a string")
    for i, f in enumerate(data.get("figures", [])):
        if not isinstance(f, dict) or f.get("kind") not in ("lines", "heatmap"):
            problems.append(f"figures[{i}] must be a dict with kind 'lines' or 'heatmap'")
        elif f["kind"] == "lines" and not isinstance(f.get("panels"), list):
            problems.append(f"figures[{i}] (lines) needs a list of panels")
        elif f["kind"] == "heatmap" and not all(isinstance(f.get(k), list) for k in ("x", "y", "z")):
            problems.append(f"figures[{i}] (heatmap) needs lists x, y, z")
    for i, t in enumerate(data.get("tables", [])):
        if not isinstance(t, dict) or not isinstance(t.get("columns"), list) or not isinstance(t.get("rows"), list):
            problems.append(f"tables[{i}] needs 'columns' and 'rows' lists")
        elif any(not isinstance(r, list) for r in t["rows"]):
            problems.append(f"tables[{i}] rows must be lists")
    for i, v in enumerate(data.get("verdicts", [])):
        if not isinstance(v, dict) or v.get("verdict") not in VERDICTS:
            problems.append(f"verdicts[{i}] needs a verdict in {VERDICTS}")
    for i, c in enumerate(data.get("cases", [])):
        if not isinstance(c, dict) or not isinstance(c.get("json"), dict):
            problems.append(f"cases[{i}] needs a 'json' dict")
    try:
        dumps(data)
    except (TypeError, ValueError) as exc:
        problems.append(f"not JSON-serialisable: {exc}")
    return problems


# -- execution -------------------------------------------------------------------------------------

_PROGRESS_QUEUE = None


def _init_worker(queue) -> None:  # runs in each worker process
    global _PROGRESS_QUEUE
    _PROGRESS_QUEUE = queue


def _unit_key(claim: Claim) -> str:
    mod = getattr(claim.check, "__module__", "") or ""
    return mod.rsplit(".", 1)[-1] if mod.startswith("attsync_verify.ledger.checks.") else f"claim:{claim.id}"


def _run_section(mod, budget: Budget, progress: Callable[[float], None]) -> dict:
    t0 = time.perf_counter()
    row = {"id": mod.SECTION_ID, "title": getattr(mod, "TITLE", mod.SECTION_ID), "order": getattr(mod, "ORDER", 100),
           "status": "ok", "runtime_s": None, "error": None, "traceback": None, "content": None}
    try:
        content = mod.compute(budget, progress)
        problems = validate_section_content(content)
        if problems:
            row.update(status="error", error="invalid section data: " + "; ".join(problems[:5]))
        else:
            row["content"] = json.loads(dumps(content))
    except Exception as exc:  # a crashing section is an error row, never a pass
        row.update(status="error", error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    row["runtime_s"] = time.perf_counter() - t0
    return row


def _run_claim(claim: Claim, budget: Budget) -> dict:
    t0 = time.perf_counter()
    try:
        res = run_claim(claim, budget)
        d = json.loads(dumps(res.as_dict()))
    except Exception as exc:  # e.g. an invalid ClaimResult or unserialisable evidence
        d = json.loads(dumps(claim.result("error", message=f"{type(exc).__name__}: {exc}",
                                          details={"traceback": traceback.format_exc()}).as_dict()))
    if d.get("runtime_s") is None:
        d["runtime_s"] = time.perf_counter() - t0
    return d


def _execute_unit(unit: list[tuple[str, str]], budget: Budget, sections=None, claims=None,
                  notify: Callable[[str, str, float], None] | None = None) -> dict[tuple[str, str], dict]:
    """Run the jobs of one unit in order: ("section", id) and ("claim", id)."""
    if sections is None:
        sections = {m.SECTION_ID: m for m in _section_modules()}
    if claims is None:
        claims = {c.id: c for c in all_claims()}
    if notify is None:
        def notify(kind, key, frac):
            if _PROGRESS_QUEUE is not None:
                try:
                    _PROGRESS_QUEUE.put_nowait((kind, key, float(frac)))
                except Exception:  # progress must never break a run
                    pass
    out = {}
    for kind, key in unit:
        notify(kind, key, 0.0)
        if kind == "section":
            # the section's own progress stays below 1: completion is reported once, below
            out[(kind, key)] = _run_section(sections[key], budget,
                                            lambda f, k=key: notify("section", k, min(float(f), 0.99)))
        else:
            out[(kind, key)] = _run_claim(claims[key], budget)
        notify(kind, key, 1.0)
    return out


def _worker_unit(unit, budget):  # top-level for pickling
    return _execute_unit(unit, budget)


class _Status:
    """One status line on stderr (TTY only): a bar per running section, a count of claims done."""

    def __init__(self, total: int, stream=None, enabled: bool | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total = max(1, total)
        self.done = 0
        self.running: dict[str, float] = {}
        self.t0 = time.perf_counter()
        self._last = ""

    def update(self, kind: str, key: str, frac: float) -> None:
        label = key if kind == "section" else "claims"
        if frac >= 1.0:
            self.done += 1
            self.running.pop(label, None)
            if kind == "section" and self.enabled:
                self.stream.write(f"\r\033[K  section {key:<14} done  {time.perf_counter() - self.t0:7.1f}s\n")
        elif kind == "section":
            self.running[label] = frac
        self.draw()

    def draw(self) -> None:
        if not self.enabled:
            return
        bars = " ".join(f"{k} [{'#' * int(10 * v)}{'.' * (10 - int(10 * v))}]" for k, v in self.running.items())
        line = f"report {self.done}/{self.total} jobs  {bars}  {time.perf_counter() - self.t0:6.0f}s"
        if line == self._last:  # redraw only on change
            return
        self._last = line
        self.stream.write("\r\033[K" + line[:200])
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\r\033[K")
            self.stream.flush()


def _plan(section_mods: list, claim_list: list[Claim], cfg: ReportConfig) -> tuple[list, dict]:
    """Units of jobs: each section with the claims of its check module, then the remaining modules."""
    units: dict[str, list[tuple[str, str]]] = {}
    skipped: dict[str, str] = {}
    for m in section_mods:
        if cfg.sections is not None and m.SECTION_ID not in cfg.sections:
            skipped[m.SECTION_ID] = "skipped by the report config ([run] sections)"
            continue
        units.setdefault(m.SECTION_ID, []).append(("section", m.SECTION_ID))
    selected = None
    if cfg.claims is not None:
        from .claims import select_claims

        selected = {c.id for c in select_claims(list(cfg.claims))}
    for c in claim_list:
        if selected is not None and c.id not in selected:
            continue
        if c.check is None:
            continue  # not-checked stubs are filled in without a job
        units.setdefault(_unit_key(c), []).append(("claim", c.id))
    ordered = [u for k, u in units.items() if u and u[0][0] == "section"] + \
              [u for k, u in units.items() if u and u[0][0] == "claim"]
    return ordered, {"sections": skipped, "claims": selected}


def build_report(config: ReportConfig, *, date: str | None = None, section_modules: list | None = None,
                 claims: list[Claim] | None = None, progress: bool | None = None, argv: list[str] | None = None,
                 out_dir: str | None = None) -> dict:
    """Run every claim and section under ``config`` and return the report document (plain JSON data).

    Parameters
    ----------
    config : ReportConfig
    date : ISO-8601 timestamp to record (default: ``SOURCE_DATE_EPOCH`` if set, else now, UTC);
        injectable so tests are stable.
    section_modules, claims : override discovery (tests); with either given the run is in-process.
    progress : draw the status line on stderr (default: when stderr is a terminal).
    argv : the command-line flags used, for the reproducibility commands.
    out_dir : where the report is written, for the reproducibility commands.

    Notes
    -----
    With ``config.jobs > 1`` the workers are spawned (not forked: numba's threading layer is not
    fork-safe), so a script calling this must do so under ``if __name__ == "__main__":``.
    """
    t_start = time.perf_counter()
    budget = config.budget()
    injected = section_modules is not None or claims is not None
    section_mods = list(section_modules) if section_modules is not None else _section_modules()
    claim_list = list(claims) if claims is not None else all_claims()
    units, skipped = _plan(section_mods, claim_list, config)
    status = _Status(sum(len(u) for u in units), enabled=progress)
    results: dict[tuple[str, str], dict] = {}
    sec_by_id = {m.SECTION_ID: m for m in section_mods}
    claim_by_id = {c.id: c for c in claim_list}
    if config.jobs <= 1 or injected or len(units) <= 1:
        for unit in units:
            results.update(_execute_unit(unit, budget, sec_by_id, claim_by_id, notify=status.update))
    else:
        results.update(_run_parallel(units, budget, config.jobs, status))
    status.close()

    ledger = []
    for c in claim_list:
        if ("claim", c.id) in results:
            ledger.append(results[("claim", c.id)])
        elif c.check is not None and skipped["claims"] is not None and c.id not in skipped["claims"]:
            ledger.append(json.loads(dumps(c.result("not-checked", message="skipped by the report config ([run] claims)")
                                           .as_dict())))
        else:
            ledger.append(json.loads(dumps(c.result("not-checked", message="no check implemented yet").as_dict())))
    sections = []
    for m in section_mods:
        if ("section", m.SECTION_ID) in results:
            sections.append(results[("section", m.SECTION_ID)])
        else:
            sections.append({"id": m.SECTION_ID, "title": getattr(m, "TITLE", m.SECTION_ID),
                             "order": getattr(m, "ORDER", 100), "status": "skipped", "runtime_s": None,
                             "error": skipped["sections"].get(m.SECTION_ID, "not run"), "traceback": None,
                             "content": None})
    sections.sort(key=lambda s: (s["order"], s["id"]))
    summary = {v: 0 for v in VERDICTS}
    for r in ledger:
        summary[r["verdict"]] += 1
    sec_summary = {k: sum(1 for s in sections if s["status"] == k) for k in ("ok", "error", "skipped")}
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
            "jobs": config.jobs, "runtime_s": runtime, "summary": summary, "sections_summary": sec_summary,
            "exit_code": exit_code,
        },
        "ledger": {"claims": ledger},
        "sections": sections,
        "reproducibility": _reproducibility(config, argv, out_dir),
        "timings": {"sections": {s["id"]: s["runtime_s"] for s in sections},
                    "claims": {r["claim"]: r["runtime_s"] for r in ledger}, "total_s": runtime},
    }
    return json.loads(dumps(report))


def _now() -> str:
    """The report's timestamp: ``SOURCE_DATE_EPOCH`` when set (reproducible builds), else now (UTC)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch is not None and epoch.strip().isdigit():
        return _dt.datetime.fromtimestamp(int(epoch), _dt.timezone.utc).isoformat(timespec="seconds")
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _run_parallel(units, budget: Budget, jobs: int, status: _Status) -> dict:
    import multiprocessing as mp

    ctx = mp.get_context("spawn")  # never fork: numba's threading layer (OpenMP) is not fork-safe
    q = ctx.Queue()
    results: dict = {}
    workers = min(jobs, len(units))
    # the spawned workers inherit the environment: share the cores instead of oversubscribing them
    saved = os.environ.get("NUMBA_NUM_THREADS")
    if saved is None:
        os.environ["NUMBA_NUM_THREADS"] = str(max(1, (os.cpu_count() or 1) // workers))
    try:
        _pool_loop(ctx, q, units, budget, workers, status, results)
    finally:
        if saved is None:
            os.environ.pop("NUMBA_NUM_THREADS", None)
    return results


def _pool_loop(ctx, q, units, budget: Budget, workers: int, status: "_Status", results: dict) -> None:
    import queue as _queue
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                             initargs=(q,)) as pool:
        futures = {pool.submit(_worker_unit, unit, budget): unit for unit in units}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
            while True:
                try:
                    status.update(*q.get_nowait())
                except _queue.Empty:
                    break
            for fut in done:
                unit = futures[fut]
                try:
                    results.update(fut.result())
                except (BrokenProcessPool, Exception) as exc:  # a worker died: every job of the unit is an error
                    for kind, key in unit:
                        results[(kind, key)] = _crash_row(kind, key, exc)


def _crash_row(kind: str, key: str, exc: BaseException) -> dict:
    msg = f"worker process failed: {type(exc).__name__}: {exc}"
    if kind == "section":
        return {"id": key, "title": key, "order": 100, "status": "error", "runtime_s": None, "error": msg,
                "traceback": None, "content": None}
    c = {c.id: c for c in all_claims()}[key]
    return json.loads(dumps(c.result("error", message=msg).as_dict()))


def _reproducibility(config: ReportConfig, argv: list[str] | None, out_dir: str | None) -> dict:
    out = out_dir or "reports/latest"
    flags = argv if argv is not None else (
        ([f"--{config.level}"] if config.level != "default" else []) + (["--seed", str(config.seed)] if config.seed else [])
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


def import_section(name: str):
    """A section module by its module name (for tools and tests)."""
    return importlib.import_module(f"attsync_verify.ledger.sections.{name}")
