"""JSON Schema (draft 2020-12) of ``report.json`` and of ``stability --json``, generated from dataclasses
(issue 23).

:func:`report_schema` walks :class:`~attsync_verify.ledger.schema.ReportDocument` and the dataclasses its
fields name (type hints: ``str`` / ``int`` / ``float`` / ``bool``, ``X | None``, ``tuple[X, ...]``, ``Mapping``,
nested dataclasses as ``$defs``), with the vocabularies of the schema (verdicts, sources, certificates, styles,
scales) as enums, and the two places where the document's JSON differs from the dataclass (the ledger is
``{"claims": [...]}``; a header keeps unknown keys). The scenario section's ``values.verdict`` is described by
:class:`~attsync_verify.ledger.verdict_box.VerdictBox` (``$defs.VerdictBox``). The generated schema is shipped
as ``report/schemas/report.schema.json`` (:data:`SHIPPED`); a test holds the file equal to the generator and
validates real reports against it. The validator of record stays
:meth:`~attsync_verify.ledger.schema.ReportDocument.from_dict` (it also checks cross-references); this schema
is for other tools.

Regenerate the shipped file with ``python -m attsync_verify.report.json_schema``.
"""

from __future__ import annotations

import dataclasses
import json
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..ledger import schema as sch
from ..ledger.verdict_box import TONES, VerdictBox, VerdictItem

__all__ = ["SHIPPED", "SHIPPED_STABILITY", "report_schema", "stability_schema", "dumps_schema", "main"]

#: The shipped schema files (package data).
SHIPPED = Path(__file__).with_name("schemas") / "report.schema.json"
SHIPPED_STABILITY = Path(__file__).with_name("schemas") / "stability.schema.json"

#: Enumerations of the schema's vocabularies, by (class, field).
ENUMS: dict[tuple[str, str], tuple] = {
    ("LedgerRow", "verdict"): sch.VERDICTS,
    ("VerdictRow", "verdict"): sch.VERDICTS,
    ("Series", "style"): sch.STYLES,
    ("Panel", "yscale"): sch.YSCALES,
    ("HeatmapFigure", "xscale"): sch.YSCALES,
    ("HeatmapFigure", "yscale"): sch.YSCALES,
    ("HeatmapFigure", "cmap"): sch.CMAPS,
    ("VerdictItem", "tone"): TONES,
    ("VerdictBox", "tone"): TONES,
}


def _type(tp: Any, defs: dict, owner: str, name: str) -> dict:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if tp is type(None):
        return {"type": "null"}
    if origin in (typing.Union, types.UnionType):
        parts = [_type(a, defs, owner, name) for a in args]
        return parts[0] if len(parts) == 1 else {"anyOf": parts}
    if tp is str:
        out: dict = {"type": "string"}
        enum = ENUMS.get((owner, name))
        return {**out, "enum": list(enum)} if enum else out
    if tp is bool:
        return {"type": "boolean"}
    if tp is int:
        return {"type": "integer"}
    if tp is float:
        return {"type": "number"}
    if tp is tuple or origin is tuple:
        if args and len(args) == 2 and args[1] is Ellipsis:
            return {"type": "array", "items": _type(args[0], defs, owner, name)}
        return {"type": "array"}
    if tp is Mapping or origin is Mapping or tp is dict or origin is dict:
        return {"type": "object"}
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        _define(tp, defs)
        return {"$ref": f"#/$defs/{tp.__name__}"}
    if tp is Any:
        return {}
    raise TypeError(f"no JSON Schema for {tp!r} ({owner}.{name})")


def _define(cls: Any, defs: dict) -> None:
    if cls.__name__ in defs:
        return
    defs[cls.__name__] = {}  # a placeholder: recursion stops here
    import sys

    ns = {**vars(typing), **vars(sys.modules[cls.__module__])}
    hints = {f.name: eval(f.type, ns) if isinstance(f.type, str) else f.type  # noqa: S307 (our own annotations)
             for f in dataclasses.fields(cls)}
    props, required = {}, []
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        props[f.name] = _type(hints[f.name], defs, cls.__name__, f.name)
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            required.append(f.name)
    out: dict = {"type": "object", "description": (cls.__doc__ or "").strip().split("\n\n")[0],
                 "properties": props, "required": required}
    if cls.__name__ not in ("Header",):
        out["additionalProperties"] = False
    defs[cls.__name__] = out


def report_schema() -> dict:
    """The JSON Schema of ``report.json`` (see the module docstring)."""
    defs: dict = {}
    _define(sch.ReportDocument, defs)
    _define(VerdictBox, defs)
    _define(VerdictItem, defs)
    doc = defs.pop("ReportDocument")
    # report.json's own shapes: the ledger is {"claims": [...]}; the header keeps unknown keys (Header.extra)
    doc["properties"]["ledger"] = {"type": "object", "properties": {"claims": doc["properties"]["ledger"]},
                                   "required": ["claims"], "additionalProperties": False}
    doc["properties"]["schema_version"] = {"const": sch.SCHEMA_VERSION}
    doc["properties"]["kind"] = {"const": sch.KIND}
    doc["required"] = sorted({*doc["required"], "schema_version", "kind"})
    header = defs["Header"]
    header["properties"].pop("extra")
    header["additionalProperties"] = True
    # a section's content is the SectionContent dataclass, or null for a crashed or skipped section
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": f"urn:attsync-verify:report-schema:{sch.SCHEMA_VERSION}",
            "title": f"attsync-verify report.json (schema_version {sch.SCHEMA_VERSION})",
            **{k: v for k, v in doc.items() if k != "description"},
            "description": "Generated from attsync_verify.ledger.schema.ReportDocument by "
                           "attsync_verify.report.json_schema; the scenario section's values.verdict is "
                           "$defs.VerdictBox.",
            "$defs": dict(sorted(defs.items()))}


def stability_schema() -> dict:
    """The JSON Schema of ``attsync-verify stability --json`` (about synchronization), generated from
    :class:`~attsync_verify.report.stability_document.StabilityDocument`."""
    from .stability_document import StabilityDocument

    defs: dict = {}
    _define(StabilityDocument, defs)
    doc = defs.pop("StabilityDocument")
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": "urn:attsync-verify:stability-schema:1", "title": "attsync-verify stability --json",
            **{k: v for k, v in doc.items() if k != "description"},
            "description": "Generated from attsync_verify.report.stability_document.StabilityDocument by "
                           "attsync_verify.report.json_schema.", "$defs": dict(sorted(defs.items()))}


def dumps_schema(which: str = "report") -> str:
    """A schema (``report`` or ``stability``) as the text of its shipped file."""
    return json.dumps(report_schema() if which == "report" else stability_schema(), indent=1) + "\n"


def main() -> int:
    """Write :data:`SHIPPED` and :data:`SHIPPED_STABILITY` (``python -m attsync_verify.report.json_schema``)."""
    from ..io import write_atomic

    SHIPPED.parent.mkdir(exist_ok=True)
    for which, path in (("report", SHIPPED), ("stability", SHIPPED_STABILITY)):
        write_atomic(path, dumps_schema(which))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
