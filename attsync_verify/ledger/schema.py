"""The report document's schema: its version and the shape of a section's content.

The seam between computing (the ledger's sections) and rendering (:mod:`attsync_verify.report`):
both import it, so it lives here, to the left of both (DESIGN.md places it in report/, but the
producer must not import the renderer's package; the direction of the arrows wins). It imports
nothing heavy: the renderer can rebuild a page from JSON without the simulator or sympy.
"""

from __future__ import annotations

from typing import Any

from ..io import dumps

__all__ = ["REPORT_SCHEMA_VERSION", "SECTION_KEYS", "VERDICTS", "validate_section_content"]

REPORT_SCHEMA_VERSION = 1
#: A section's content: ``values`` (the numbers and short strings its prose needs, by name),
#: ``figures``, ``tables``, ``verdicts`` (rows read from the ledger), ``cases`` (replayable JSON).
#: Its prose lives in the renderer's template ``report/templates/sections/<SECTION_ID>.html``,
#: which receives ``content`` (so ``content.values.NAME``), so rewording needs no recompute.
#: ``paragraphs`` (ready-made text) is the older form, still accepted.
SECTION_KEYS = ("values", "paragraphs", "figures", "tables", "verdicts", "cases")
#: the verdicts a ledger row or a section's verdict row may carry (the same as :data:`.claims.VERDICTS`)
VERDICTS = ("proved", "holds-on-samples", "violated", "conditional", "inconclusive", "not-checked", "error")


def validate_section_content(data: Any) -> list[str]:
    """Problems with a section's returned data against the shared section schema ([] when valid)."""
    problems: list[str] = []
    if not isinstance(data, dict):
        return [f"compute() must return a dict, got {type(data).__name__}"]
    allowed = set(SECTION_KEYS)
    for k in data:
        if k not in allowed:
            problems.append(f"unknown key {k!r}")
    for key in allowed - {"values"}:
        if key in data and not isinstance(data[key], list):
            problems.append(f"{key!r} must be a list")
    if "values" in data and (not isinstance(data["values"], dict) or
                             not all(isinstance(k, str) and k.isidentifier() for k in data["values"])):
        problems.append("'values' must be an object whose keys are identifiers")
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
