"""Render a report document (``report.json``) into one self-contained HTML page.

Rendering only: this module reads the JSON document built by :mod:`attsync_verify.report.assemble`
and never imports the simulator, the search or sympy, so every page can be rebuilt from its JSON
(``attsync-verify render report.json --out DIR``). Jinja2 runs with autoescape and
``StrictUndefined``; figures are drawn by matplotlib into inline SVG; the page has no scripts
and a Content-Security-Policy forbidding any fetch. Counterexamples and cases are also written as
JSON files under ``cases/`` next to the page, so the replay commands shown work as printed.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any

__all__ = ["render_html", "write_site", "load_report", "validate_report", "case_files"]

TEMPLATES = Path(__file__).with_name("templates")
VERDICT_ORDER = ("proved", "holds-on-samples", "conditional", "violated", "inconclusive", "not-checked", "error")


def _schema_version() -> int:
    from ..ledger.schema import REPORT_SCHEMA_VERSION  # a constant; the schema module imports nothing heavy

    return REPORT_SCHEMA_VERSION


def _fail(msg: str):
    from ..errors import ConfigError

    raise ConfigError(msg)


def validate_report(data: Any, *, source: str = "report") -> dict:
    """Check the document's shape and ``schema_version`` (raises ConfigError naming the field)."""
    if not isinstance(data, dict):
        _fail(f"{source}: a report must be a JSON object, got {type(data).__name__}")
    version = data.get("schema_version")
    if version != _schema_version():
        _fail(f"{source}: schema_version {version!r} is not supported (this toolkit renders {_schema_version()})")
    if data.get("kind") != "attsync-verify-report":
        _fail(f"{source}: kind must be 'attsync-verify-report', got {data.get('kind')!r}")
    for key, typ in (("header", dict), ("ledger", dict), ("sections", list), ("reproducibility", dict)):
        if not isinstance(data.get(key), typ):
            _fail(f"{source}: field {key!r} must be a {typ.__name__}, got {type(data.get(key)).__name__}")
    header = data["header"]
    for key in ("citation", "toolkit_version", "date", "summary", "budget", "machine"):
        if key not in header:
            _fail(f"{source}: header.{key} is missing")
    claims = data["ledger"].get("claims")
    if not isinstance(claims, list):
        _fail(f"{source}: ledger.claims must be a list")
    for i, c in enumerate(claims):
        if not isinstance(c, dict) or not all(k in c for k in ("claim", "verdict", "statement")):
            _fail(f"{source}: ledger.claims[{i}] needs claim, verdict and statement")
        if c["verdict"] not in VERDICT_ORDER:
            _fail(f"{source}: ledger.claims[{i}].verdict {c['verdict']!r} is not a verdict")
    for i, s in enumerate(data["sections"]):
        if not isinstance(s, dict) or not all(k in s for k in ("id", "title", "status")):
            _fail(f"{source}: sections[{i}] needs id, title and status")
        if s["status"] not in ("ok", "error", "skipped"):
            _fail(f"{source}: sections[{i}].status {s['status']!r} must be ok, error or skipped")
        if s["status"] == "ok" and not isinstance(s.get("content"), dict):
            _fail(f"{source}: sections[{i}].content must be an object when status is ok")
    return data


def load_report(path: str | Path) -> dict:
    """Read ``report.json`` and validate it (ConfigError for unreadable, malformed or foreign files)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        _fail(f"cannot read report file {str(p)!r}: {exc.strerror}")
    except UnicodeDecodeError as exc:
        _fail(f"report file {str(p)!r} is not UTF-8 text: {exc}")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        _fail(f"malformed JSON in {str(p)!r}: {exc}")
    return validate_report(data, source=str(p))


# -- helpers used by the template ------------------------------------------------------------------

def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", str(text)).strip("-") or "item"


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
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def _sig(value: Any, digits: int = 3) -> str:
    """A number to ``digits`` significant digits for prose (``{{ values.x|sig(4) }}``); null as a dash."""
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return _fmt(value)
    if not math.isfinite(value):
        return "\u2014"
    return f"{value:.{digits}g}"


def _pretty(obj: Any) -> str:
    return json.dumps(obj, indent=1, sort_keys=False)


def case_files(report: dict) -> dict[str, dict]:
    """Relative path (``cases/NAME.json``) -> replayable case dict, for every counterexample of the
    ledger and every case of a section that has a ``kind``."""
    out: dict[str, dict] = {}
    for c in report["ledger"]["claims"]:
        ce = c.get("counterexample")
        if isinstance(ce, dict):
            out[f"cases/{_slug(c['claim'])}.json"] = ce
    for s in report["sections"]:
        for k, case in enumerate(((s.get("content") or {}).get("cases") or [])):
            if isinstance(case, dict) and isinstance(case.get("json"), dict) and "kind" in case["json"]:
                out[f"cases/{_slug(s['id'])}-{k + 1}.json"] = case["json"]
    return out


def _figure_tasks(report: dict) -> list[tuple[str, str, dict]]:
    """(page-unique key, "section" | "case", data) for every figure of the page, in page order."""
    from . import figures as F

    tasks = []
    for s in report["sections"]:
        content = s.get("content") or {}
        for k, fig in enumerate(content.get("figures") or []):
            key = f"{s['id']}-fig-{k + 1}"
            tasks.append((key, "section", {**fig, "id": key} if isinstance(fig, dict) else fig))
        for k, case in enumerate(content.get("cases") or []):
            data = case.get("json") if isinstance(case, dict) else None
            if isinstance(data, dict) and F.has_figure_data(data):
                tasks.append((f"{s['id']}-case-{k + 1}", "case", data))
    for c in report["ledger"]["claims"]:
        ce = c.get("counterexample")
        if isinstance(ce, dict) and F.has_figure_data(ce):
            tasks.append((f"claim-{_slug(c['claim'])}-ce", "case", ce))
    return tasks


def _draw(task: tuple[str, str, dict]) -> tuple[str, str, str | None]:
    """(key, svg, error): one figure; a malformed figure must not take the page down, so its
    error is returned and shown in its place."""
    from . import figures as F

    key, kind, data = task
    try:
        svg = F.figure_svg(data) if kind == "section" else (F.case_figure(data, salt=f"attsync-{key}") or "")
        return key, svg, None
    except Exception as exc:
        return key, "", f"{type(exc).__name__}: {exc}"


def _figures(report: dict) -> tuple[dict[str, str], dict[str, str]]:
    """Every figure of the page as an SVG string, keyed by a page-unique id, and the errors of
    figures that could not be drawn. (Drawing on worker processes was measured slower: each
    spawned process pays the imports.)"""
    drawn = [_draw(t) for t in _figure_tasks(report)]
    svgs = {key: svg for key, svg, _ in drawn}
    errors = {key: err for key, _, err in drawn if err is not None}
    return svgs, errors


def _environment():
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), autoescape=True,
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             keep_trailing_newline=True)
    env.filters["fmt"] = _fmt
    env.filters["pretty"] = _pretty
    env.filters["slug"] = _slug
    env.filters["sig"] = _sig
    return env


def render_html(report: dict, *, errors: dict | None = None) -> str:
    """The HTML page for a (validated) report document. Deterministic: same JSON, same bytes.

    A figure that cannot be drawn is shown as an error box in its place; its message is also put
    into ``errors`` (figure id -> message) when a dict is given, so commands can exit non-zero.
    """
    import markupsafe

    validate_report(report)
    raw, fig_errors = _figures(report)
    if errors is not None:
        errors.update(fig_errors)
    svgs = {k: markupsafe.Markup(v) for k, v in raw.items()}
    cases = {v_path: v for v_path, v in case_files(report).items()}
    claim_case = {c["claim"]: f"cases/{_slug(c['claim'])}.json" for c in report["ledger"]["claims"]
                  if isinstance(c.get("counterexample"), dict)}
    header = report["header"]
    summary = header["summary"]
    n_figures = sum(1 for v in svgs.values() if v)
    template = _environment().get_template("report.html")
    prose = {s["id"]: f"sections/{s['id']}.html" for s in report["sections"]
             if (TEMPLATES / "sections" / f"{s['id']}.html").is_file()}
    return template.render(report=report, prose=prose, header=header, summary=summary, verdicts=VERDICT_ORDER,
                           claims=report["ledger"]["claims"], sections=report["sections"],
                           repro=report["reproducibility"], svgs=svgs, fig_errors=fig_errors,
                           claim_case=claim_case, case_paths=cases, n_figures=n_figures,
                           css=(TEMPLATES / "report.css").read_text(encoding="utf-8"))


def write_site(report: dict, out_dir: str | Path, *, report_json: bool = False, errors: dict | None = None) -> Path:
    """Write ``index.html`` (and the ``cases/*.json`` files; ``report.json`` too when asked) into
    ``out_dir``, each atomically. Returns the page's path; figure errors go to ``errors``."""
    from ..io import dumps, write_atomic

    out = Path(out_dir)
    html = render_html(report, errors=errors)
    cases = case_files(report)
    written = [write_atomic(out / rel, dumps(case, indent=1) + "\n") for rel, case in cases.items()]
    for old in sorted((out / "cases").glob("*.json")):  # cases of an earlier report in this directory
        if f"cases/{old.name}" not in cases:
            old.unlink()
    if report_json:
        written.append(write_atomic(out / "report.json", dumps(report) + "\n"))
    page = write_atomic(out / "index.html", html)
    for p in [*written, page]:  # temp files are created 0600; a report is meant to be read (and served)
        os.chmod(p, 0o644)
    return page
