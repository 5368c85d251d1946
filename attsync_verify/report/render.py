"""Render a report document (``report.json``) into one self-contained HTML page.

Rendering only: this module reads the JSON document built by :mod:`attsync_verify.report.assemble`,
validates it with the schema's one validator (:class:`~attsync_verify.ledger.schema.ReportDocument`)
and never imports the simulator, the search or sympy, so every page can be rebuilt from its JSON
(``attsync-verify render report.json --out DIR``). Jinja2 runs with autoescape and
``StrictUndefined``; figures are drawn by matplotlib into inline SVG; claims' LaTeX statements become
MathML (latex2mathml) when the page is built; the page has no scripts and a Content-Security-Policy
forbidding any fetch. Counterexamples and cases are also written as JSON files under ``cases/``
next to the page, so the replay commands shown work as printed.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..ledger.claims import case_slug, check_case_slugs
from ..ledger.schema import SOURCES, ReportDocument, SchemaError
from .mathml import latex_to_mathml, safe_mathml

__all__ = ["render_html", "write_site", "load_report", "validate_report", "case_files"]

TEMPLATES = Path(__file__).with_name("templates")
VERDICT_ORDER = ("proved", "holds-on-samples", "conditional", "violated", "inconclusive", "not-checked", "error")
SOURCE_TITLES = {"paper": "The paper's claims", "reading": "Readings of garbled print",
                 "finding": "The toolkit's findings"}


def _fail(msg: str):
    from ..errors import ConfigError

    raise ConfigError(msg)


def validate_report(data: Any, *, source: str = "report") -> ReportDocument:
    """The document as typed objects; a foreign ``schema_version`` or any field that does not match the
    schema raises :class:`~attsync_verify.ledger.schema.SchemaError` (a ConfigError) naming the field."""
    doc = ReportDocument.from_dict(data, source=source)
    ids = [c.claim for c in doc.ledger]
    try:
        check_case_slugs(ids)
    except ValueError as exc:  # a tampered report: two rows would overwrite each other's case file
        raise SchemaError([f"ledger: {exc}"], source=source) from None
    owner: dict[str, str] = {}  # a section's cases/<id>-<k>.json must not be a claim's cases/<id>.json either
    for path, who in _case_owners(doc):
        key = path.casefold()
        if key in owner:
            raise SchemaError([f"{who} and {owner[key]} both write {path}"], source=source)
        owner[key] = who
    return doc


def _case_owners(doc: ReportDocument) -> list[tuple[str, str]]:
    """(case file path, who writes it) for every case file of the page, as :func:`case_files` names them."""
    out = [(f"cases/{_slug(c.claim)}.json", f"claim {c.claim!r}") for c in doc.ledger if c.counterexample is not None]
    for s in doc.sections:
        for k, case in enumerate(s.content.cases if s.content else ()):
            if "kind" in case.json:
                out.append((f"cases/{_slug(s.id)}-{k + 1}.json", f"section {s.id!r} case {k + 1}"))
    return out


def load_report(path: str | Path) -> dict:
    """Read ``report.json`` and validate it (ConfigError for unreadable, malformed or foreign files)."""
    from ..io import read_json

    p = Path(path)
    data = read_json(p, what="report file")  # a regular file below the size cap; one line otherwise
    validate_report(data, source=str(p))
    return data


# -- helpers used by the template ------------------------------------------------------------------

_slug = case_slug


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def _fmt(value: Any) -> str:
    """A table cell / evidence value as text: floats to 4 significant digits, null as a dash."""
    if value is None:
        return "\u2014"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "\u2014"
        if value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
            return f"{value:.3e}"
        return f"{value:.4g}"
    if isinstance(value, (list, tuple, Mapping)):
        return json.dumps(_plain(value))
    return str(value)


def _sig(value: Any, digits: int = 3) -> str:
    """A number to ``digits`` significant digits for prose (``{{ values.x|sig(4) }}``); null as a dash."""
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return _fmt(value)
    if not math.isfinite(value):
        return "\u2014"
    return f"{value:.{digits}g}"


def _fixed(value: Any, decimals: int = 1) -> str:
    """A number with ``decimals`` digits after the point (``{{ values.angle|fixed(1) }}``); null as a dash."""
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return _fmt(value)
    if not math.isfinite(value):
        return "\u2014"
    return f"{value:.{decimals}f}"


def _pretty(obj: Any) -> str:
    return json.dumps(_plain(obj), indent=1, sort_keys=False)


def case_files(report: dict | ReportDocument) -> dict[str, dict]:
    """Relative path (``cases/NAME.json``) -> replayable case dict, for every counterexample of the
    ledger and every case of a section that has a ``kind``."""
    doc = report if isinstance(report, ReportDocument) else validate_report(report)
    out: dict[str, dict] = {}
    for c in doc.ledger:
        if c.counterexample is not None:
            out[f"cases/{_slug(c.claim)}.json"] = _plain(c.counterexample)
    for s in doc.sections:
        for k, case in enumerate(s.content.cases if s.content else ()):
            if "kind" in case.json:
                out[f"cases/{_slug(s.id)}-{k + 1}.json"] = _plain(case.json)
    return out


def _figure_tasks(doc: ReportDocument) -> list[tuple[str, str, Any]]:
    """(page-unique key, "section" | "case", data) for every figure of the page, in page order."""
    from . import figures as F

    tasks = []
    for s in doc.sections:
        if s.content is None:
            continue
        for k, fig in enumerate(s.content.figures):
            tasks.append((f"{s.id}-fig-{k + 1}", "section", fig))
        for k, case in enumerate(s.content.cases):
            data = _plain(case.json)
            if F.has_figure_data(data):
                tasks.append((f"{s.id}-case-{k + 1}", "case", data))
    for c in doc.ledger:
        ce = _plain(c.counterexample) if c.counterexample is not None else None
        if ce is not None and F.has_figure_data(ce):
            tasks.append((f"claim-{_slug(c.claim)}-ce", "case", ce))
    return tasks


def _draw(task: tuple[str, str, Any]) -> tuple[str, str, str | None]:
    """(key, svg, error): one figure; a figure that cannot be drawn must not take the page down, so its
    error is returned and shown in its place."""
    from . import figures as F

    key, kind, data = task
    try:
        svg = F.figure_svg(data, salt=f"attsync-{key}") if kind == "section" else \
            (F.case_figure(data, salt=f"attsync-{key}") or "")
        return key, svg, None
    except Exception as exc:
        return key, "", f"{type(exc).__name__}: {exc}"


def _figures(doc: ReportDocument) -> tuple[dict[str, str], dict[str, str]]:
    """Every figure of the page as an SVG string, keyed by a page-unique id, and the errors of
    figures that could not be drawn. (Drawing on worker processes was measured slower: each
    spawned process pays the imports.)"""
    drawn = [_draw(t) for t in _figure_tasks(doc)]
    svgs = {key: svg for key, svg, _ in drawn}
    errors = {key: err for key, _, err in drawn if err is not None}
    return svgs, errors


def _environment():
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=True,
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    env.filters.update(fmt=_fmt, pretty=_pretty, slug=_slug, sig=_sig, fixed=_fixed, tex=latex_to_mathml,
                       mathml=safe_mathml)
    return env


def _findings(doc: ReportDocument, claim_case: dict[str, str]) -> list[dict]:
    rows = {c.claim: c for c in doc.ledger}
    sections = {s.id: s for s in doc.sections}
    return [{"question": f.question, "row": rows[f.claim], "section": sections.get(f.section) if f.section else None,
             "case": claim_case.get(f.claim)} for f in doc.findings]


def _by_source(doc: ReportDocument) -> list[tuple[str, str, list, dict]]:
    """(source, title, rows, verdict counts) for the paper's claims, then readings, then findings."""
    out = []
    for src in SOURCES:
        rows = [c for c in doc.ledger if c.source == src]
        counts = {v: sum(1 for c in rows if c.verdict == v) for v in VERDICT_ORDER}
        out.append((src, SOURCE_TITLES[src], rows, counts))
    return out


def render_html(report: dict | ReportDocument, *, errors: dict | None = None) -> str:
    """The HTML page for a report document. Deterministic: same JSON, same bytes.

    A figure that cannot be drawn is shown as an error box in its place; its message is also put
    into ``errors`` (figure id -> message) when a dict is given, so commands can exit non-zero.
    """
    import markupsafe

    doc = report if isinstance(report, ReportDocument) else validate_report(report)
    raw, fig_errors = _figures(doc)
    if errors is not None:
        errors.update(fig_errors)
    svgs = {k: markupsafe.Markup(v) for k, v in raw.items()}
    claim_case = {c.claim: f"cases/{_slug(c.claim)}.json" for c in doc.ledger if c.counterexample is not None}
    n_figures = sum(1 for v in svgs.values() if v)
    template = _environment().get_template("report.html")
    prose = {s.id: f"sections/{s.id}.html" for s in doc.sections
             if (TEMPLATES / "sections" / f"{s.id}.html").is_file()}
    return template.render(doc=doc, prose=prose, header=doc.header, verdicts=VERDICT_ORDER,
                           ledger={c.claim: c for c in doc.ledger}, by_source=_by_source(doc),
                           findings=_findings(doc, claim_case), sections=doc.sections, repro=doc.reproducibility,
                           svgs=svgs, fig_errors=fig_errors, claim_case=claim_case, case_paths=case_files(doc),
                           n_figures=n_figures, css=(TEMPLATES / "report.css").read_text(encoding="utf-8"))


#: The list of files a report run wrote into its directory (relative paths): the only files a later run
#: may remove. Anything else in the directory (a user's own files, in ``cases/`` or beside it) is never
#: touched.
MANIFEST = ".attsync-manifest.json"


def _previous_outputs(out: Path) -> list[str]:
    """The relative paths the previous report run listed in its manifest (none when absent or unreadable:
    then nothing is removed)."""
    try:
        data = json.loads((out / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, list):
        return []
    return [f for f in files if isinstance(f, str) and _safe_relative(f)]


def _safe_relative(rel: str) -> bool:
    """A manifest entry names a file inside the report directory: relative, no ``..``, no absolute part."""
    p = Path(rel)
    return bool(rel) and not p.is_absolute() and ".." not in p.parts and p.parts[0] != MANIFEST


#: The lock a report run holds on its directory (fcntl, advisory): two runs into one OUT never interleave.
LOCK = ".attsync-lock"
#: The staging directory of a run inside OUT (same filesystem, so its files are renamed into place), and the
#: journal that marks a commit in progress: a run that finds one finishes the commit it describes.
STAGING = ".attsync-staging"
JOURNAL = ".attsync-commit.json"


def _stage_file(staging: Path, rel: str, data: str) -> None:
    """Write one file of the new report into the staging directory (complete and fsynced)."""
    from ..io import write_atomic

    write_atomic(staging / rel, data)


def _roll_forward(out: Path) -> None:
    """Finish a commit that a killed run started (its journal lists the staged files), or drop the
    staging files of a run that was killed before its commit: either way the report is whole again."""
    import shutil

    journal = out / JOURNAL
    try:
        todo = json.loads(journal.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        todo = None
    staging = out / STAGING
    if isinstance(todo, dict) and isinstance(todo.get("files"), list):
        for rel in [f for f in todo["files"] if isinstance(f, str) and _safe_relative(f)] + [MANIFEST]:
            src = staging / rel
            if src.is_file():
                (out / rel).parent.mkdir(parents=True, exist_ok=True)
                os.replace(src, out / rel)
        _remove_stale(out, todo.get("remove", []), keep=set(todo["files"]))
    shutil.rmtree(staging, ignore_errors=True)
    journal.unlink(missing_ok=True)
    for pattern in (".index.html.*.tmp", ".report.json.*.tmp", f"{MANIFEST}.*.tmp", f"{JOURNAL}.*.tmp"):
        for tmp in out.glob("." + pattern.lstrip(".")):  # write_atomic's temporaries of a killed run
            if tmp.is_file() and not tmp.is_symlink():
                tmp.unlink(missing_ok=True)


def _remove_stale(out: Path, before: list, *, keep: set) -> None:
    for rel in before:
        if isinstance(rel, str) and _safe_relative(rel) and rel not in keep:
            stale = out / rel
            if stale.is_file() and not stale.is_symlink():
                stale.unlink()


def write_site(report: dict | ReportDocument, out_dir: str | Path, *, report_json: bool = False,
               errors: dict | None = None) -> Path:
    """Write ``index.html`` (and the ``cases/*.json`` files; ``report.json`` too when asked) into
    ``out_dir`` as a whole, and the manifest of what was written. Returns the page's path; figure
    errors go to ``errors``.

    The run holds an fcntl lock on ``OUT/.attsync-lock`` (a second run into the same OUT waits), builds
    every file in ``OUT/.attsync-staging/``, writes a journal listing them, then renames them into place
    (cases, report.json, index.html, the manifest) and removes the journal. A run killed while staging
    leaves the old report untouched (the next run drops the staging files); a run killed during the
    renames leaves its journal, and the next run finishes the commit first. Stale temporaries of a
    dead run are removed by the next run.

    A file that an earlier run listed in its manifest and this run no longer writes (a case of a claim
    that is not violated any more) is removed; no other file is ever removed."""
    import fcntl

    from ..io import dumps, write_atomic

    out = Path(out_dir)
    doc = report if isinstance(report, ReportDocument) else validate_report(report)
    html = render_html(doc, errors=errors)
    cases = case_files(doc)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / LOCK, "a+b") as lock:
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX)  # released when the file closes, also when the process dies
        _roll_forward(out)  # a dead run's commit is finished (or its staging dropped) before ours starts
        before = _previous_outputs(out)
        staging = out / STAGING
        names = list(cases)
        for rel, case in cases.items():
            _stage_file(staging, rel, dumps(case, indent=1) + "\n")
        if report_json:
            data = report if isinstance(report, dict) else doc.as_dict()
            _stage_file(staging, "report.json", dumps(data) + "\n")
            names.append("report.json")
        _stage_file(staging, "index.html", html)
        names.append("index.html")
        if not report_json and "report.json" in before:  # render keeps (and still owns) the report.json it read
            names.append("report.json")
        _stage_file(staging, MANIFEST, json.dumps({"written_by": "attsync-verify", "files": sorted(names)},
                                                  indent=1) + "\n")
        staged = [n for n in names if (staging / n).is_file()]
        write_atomic(out / JOURNAL, json.dumps({"files": staged, "remove": before}) + "\n")  # the commit point
        _roll_forward(out)  # the renames: cases, report.json, index.html, then the manifest
    return out / "index.html"
