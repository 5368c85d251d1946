"""The report document's schema: frozen dataclasses, :data:`SCHEMA_VERSION`, and ONE validator.

The seam between computing (the ledger's sections, :mod:`attsync_verify.report.assemble`) and
rendering (:mod:`attsync_verify.report.render`): both import it, so it lives to the left of both
(DESIGN.md places it in report/, but the producer must not import the renderer's package; the
direction of the arrows wins). Standard library and :mod:`attsync_verify.errors` only: no numpy,
matplotlib or sympy, so a page can be rebuilt from its JSON alone.

:meth:`SectionContent.from_dict` (the producer: an invalid section is an error row) and
:meth:`ReportDocument.from_dict` (the renderer) share one reader, whose :class:`SchemaError` lists
every problem with its field path (``figures[2].panels[0].ylabel: missing``); ``as_dict()`` gives
the plain JSON form back. A section's content is ``values`` (the numbers and short strings its
prose needs, by name), ``figures`` (:class:`LinesFigure`, :class:`HeatmapFigure`), ``tables``,
``verdicts`` (rows read from the ledger) and ``cases`` (replayable JSON); its prose is the template
``report/templates/sections/<SECTION_ID>.html`` over ``values``, so rewording needs no recompute.

>>> c = SectionContent.from_dict({"values": {"rate": 0.1}, "tables": [{"columns": ["a"], "rows": [[1]]}]})
>>> c.values["rate"], c.tables[0].rows
(0.1, ((1,),))
>>> SectionContent.from_dict({"figures": [{"kind": "lines", "xlabel": "t [s]", "panels": [{"series": []}]}]})
Traceback (most recent call last):
...
attsync_verify.ledger.schema_reader.SchemaError: figures[0].panels[0].ylabel: missing
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from .schema_reader import (
    Plain,
    Reader,
    SchemaError,
    frozen,
    is_number,
    join_path,
    json_problem,
    kind_of,
    plain,
    read_fields,
)

__all__ = ["SCHEMA_VERSION", "REPORT_SCHEMA_VERSION", "KIND", "VERDICTS", "SOURCES", "CERTIFICATES", "SAMPLINGS",
           "SECTION_KEYS", "STYLES", "YSCALES", "CMAPS", "STATUSES", "round_sig", "failure_rate_bound",
           "failure_rate_words",
           "sampling_record", "sampling_words",
           "SchemaError", "Series", "Panel", "LinesFigure", "HeatmapFigure", "Figure", "Table",
           "VerdictRow", "Case", "SectionContent", "LedgerRow", "SectionRow", "Finding", "Header",
           "ReportDocument", "figure_from_dict"]

#: Version of report.json. 2: sections send ``values`` (prose in templates) instead of
#: ``paragraphs``; the document gains ``findings``; typed, validated figures (axis labels required).
SCHEMA_VERSION = 2
REPORT_SCHEMA_VERSION = SCHEMA_VERSION  # the name the assembler and older callers use
KIND = "attsync-verify-report"
#: the verdicts a ledger row or a section's verdict row may carry (DESIGN.md, "Verdicts mean something")
VERDICTS = ("proved", "holds-on-samples", "violated", "conditional", "inconclusive", "not-checked", "error")
#: where a claim comes from: the paper (each proof step included), an alternative reading of garbled
#: print, the toolkit's own finding
SOURCES = ("paper", "reading", "finding")
#: how a ``violated`` verdict is certified: an exact object and an exact violation, or a numerical
#: violation beyond 10x its error estimate that persists at dt, dt/2, dt/4
CERTIFICATES = ("exact", "numerical")
#: how a sampled verdict was sampled (DESIGN.md): N i.i.d. draws from a named distribution (``random``: the 3/N
#: bound applies), a deterministic set of points (``grid``: the points, no bound), a targeted search whose runs
#: are not independent draws (``optimized``: an optimizer, a hard family; no bound), or several families each
#: with its own N and kind (``mixed``: a bound per random family, none pooled)
SAMPLINGS = ("random", "grid", "optimized", "mixed")
SECTION_KEYS = ("values", "figures", "tables", "verdicts", "cases")
STYLES = ("line", "dashed", "markers")
YSCALES = ("linear", "log", "symlog")
#: the colormaps a heatmap may name: sequential ``viridis``, diverging ``RdBu_r`` (for a ``center``)
CMAPS = ("viridis", "RdBu_r")
STATUSES = ("ok", "error", "skipped")


def round_sig(x: Any, digits: int = 6) -> Any:
    """A number rounded to ``digits`` significant digits for report.json (None for None, NaN and inf;
    booleans unchanged): the one number format of the sections.

    >>> round_sig(3.14159265, 4), round_sig(float("nan")), round_sig(True)
    (3.142, None, True)
    """
    if x is None or isinstance(x, bool):
        return x
    v = float(x)
    return float(f"{v:.{digits}g}") if math.isfinite(v) else None


def failure_rate_bound(N: int) -> float:
    """The 95% upper bound ``3/N`` on the failure rate after N independent draws without a failure (the
    rule of three: a rate above 3/N gives no failure in N draws with probability below 5%), capped at 1;
    vacuous (1) below N = 3.

    >>> failure_rate_bound(60), failure_rate_bound(2)
    (0.05, 1.0)
    """
    return min(1.0, 3.0 / N) if N > 0 else 1.0


def failure_rate_words(N: int) -> str:
    """The bound of :func:`failure_rate_bound` in words (the one wording of the ledger).

    >>> failure_rate_words(60)
    '95% upper bound on the failure rate 3/N = 0.05'
    """
    if N >= 3:
        return f"95% upper bound on the failure rate 3/N = {failure_rate_bound(N):.2g}"
    return f"N = {N} is too few for a failure-rate bound (3/N needs N >= 3)"


def sampling_record(kind: str, N: int, seed: int | None, space: str,
                    families: tuple[Mapping[str, Any], ...] | list[Mapping[str, Any]] = (), *,
                    proportion: bool = False) -> dict[str, Any]:
    """How a sampled row was sampled (``details["sampling"]`` of the ledger): its kind (:data:`SAMPLINGS`), N, the
    seed, the sampled space and, for ``mixed``, each family (``{"family", "kind", "N"}``, the Ns adding up to N).
    The 95% bound 3/N on the failure rate is given for random draws only (``failure_rate_upper_95``; per random
    family for ``mixed``, never pooled); grid points and optimized runs get none. A row that estimates a
    proportion (``proportion=True``: some draws go each way, its message gives the Wilson interval) is no
    zero-failure check and gets no 3/N bound either.

    >>> sampling_record("grid", 27, 0, "c in {1, 1.5, 2} x 9 delays")["failure_rate_upper_95"] is None
    True
    >>> r = sampling_record("mixed", 12, 0, "s", [{"family": "Haar", "kind": "random", "N": 10},
    ...                                           {"family": "antipodal", "kind": "grid", "N": 2}])
    >>> [f.get("failure_rate_upper_95") for f in r["families"]]
    [0.3, None]
    """
    if kind not in SAMPLINGS:
        raise ValueError(f"unknown sampling {kind!r}; expected one of {SAMPLINGS}")
    fams = [dict(f) for f in families]
    if kind == "mixed":
        if len(fams) < 2:
            raise ValueError("a mixed sampling lists its families (at least two)")
        bad = [f for f in fams if f.get("kind") not in SAMPLINGS[:3] or not isinstance(f.get("N"), int)]
        if bad:
            raise ValueError(f"a family needs a kind in {SAMPLINGS[:3]} and an integer N, got {bad[0]!r}")
        if sum(f["N"] for f in fams) != N:
            raise ValueError(f"the families' N add up to {sum(f['N'] for f in fams)}, not N = {N}")
        for f in fams:
            f["failure_rate_upper_95"] = failure_rate_bound(f["N"]) if f["kind"] == "random" else None
    elif fams:
        raise ValueError(f"only a mixed sampling lists families, got {kind!r} with {len(fams)}")
    out: dict[str, Any] = {"kind": kind, "N": N, "seed": seed, "space": space,
                           "failure_rate_upper_95": failure_rate_bound(N) if kind == "random" else None}
    if kind == "random" and proportion:
        out["failure_rate_upper_95"] = None
        out["estimate"] = "proportion"
        out["rule"] = ("a proportion over N independent draws, with its Wilson 95% interval (in the message); not a "
                       "zero-failure check, so no 3/N bound")
    elif kind == "random":
        out["rule"] = "zero failures in N independent draws: the failure rate is below 3/N with 95% confidence"
    if fams:
        out["families"] = fams
    return out


def sampling_words(record: Mapping[str, Any]) -> str:
    """The bracketed statement a sampled row's message ends with (the one wording; :func:`sampling_record`).

    >>> sampling_words(sampling_record("random", 60, 4, "trees"))
    '[N = 60 random draws, seed 4; sampled: trees; 95% upper bound on the failure rate 3/N = 0.05]'
    >>> sampling_words(sampling_record("grid", 27, 0, "27 points"))
    '[N = 27 grid points, seed 0; sampled: 27 points; not random draws: no failure-rate bound]'
    """
    kind, N, seed, space = record["kind"], record["N"], record["seed"], record["space"]
    if kind == "random" and record.get("estimate") == "proportion":
        return (f"[N = {N} random draws, seed {seed}; sampled: {space}; a proportion with its Wilson 95% interval, "
                "not a zero-failure check: no failure-rate bound]")
    if kind == "random":
        return f"[N = {N} random draws, seed {seed}; sampled: {space}; {failure_rate_words(N)}]"
    if kind == "grid":
        return f"[N = {N} grid points, seed {seed}; sampled: {space}; not random draws: no failure-rate bound]"
    if kind == "optimized":
        return (f"[N = {N} runs of a targeted search, seed {seed}; searched: {space}; not independent draws: "
                "no failure-rate bound]")
    parts = []
    for f in record["families"]:
        what = {"random": "random draws", "grid": "grid points", "optimized": "targeted runs"}[f["kind"]]
        bound = f" (3/N = {f['failure_rate_upper_95']:.2g})" if f["kind"] == "random" and f["N"] >= 3 else ""
        parts.append(f"{f['family']}: {f['N']} {what}{bound}")
    return (f"[N = {N} in {len(parts)} families, seed {seed}: {'; '.join(parts)}; sampled: {space}; no pooled "
            "failure-rate bound]")


# -------------------------------------------------------------------------- figures

@dataclass(frozen=True)
class Series(Plain):
    """One curve (or a set of markers): ``x`` numbers or category strings, ``y`` numbers; null = gap."""

    label: str
    x: tuple
    y: tuple
    style: str = "line"

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> Series:
        d = r.obj(data, path, ("label", "x", "y", "style"))
        x = r.axis(r.seq(d, "x", path, required=True), join_path(path, "x"), allow_text=True)
        y = r.axis(r.seq(d, "y", path, required=True), join_path(path, "y"), allow_text=False)
        if len(x) != len(y):
            r.fail(path, f"x has {len(x)} values and y {len(y)}")
        return cls(label=r.text(d, "label", path, default=""), x=x, y=y,
                   style=r.choice(d, "style", path, STYLES, default="line"))


@dataclass(frozen=True)
class Panel(Plain):
    """One axes of a lines figure; ``ylabel`` (with units) is required."""

    ylabel: str
    series: tuple[Series, ...]
    yscale: str = "linear"

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> Panel:
        d = r.obj(data, path, ("ylabel", "series", "yscale"))
        series = tuple(Series.read(r, s, f"{path}.series[{i}]") for i, s in enumerate(r.seq(d, "series", path)))
        return cls(ylabel=r.text(d, "ylabel", path, nonempty=True), series=series,
                   yscale=r.choice(d, "yscale", path, YSCALES, default="linear"))


@dataclass(frozen=True)
class LinesFigure(Plain):
    """Stacked panels sharing the x axis (``kind: lines``)."""

    xlabel: str
    panels: tuple[Panel, ...]
    id: str = ""
    title: str = ""
    caption: str = ""
    kind: str = "lines"

    @classmethod
    def read(cls, r: Reader, d: dict, path: str) -> LinesFigure:
        r.obj(d, path, ("kind", "id", "title", "caption", "xlabel", "panels"))
        panels = tuple(Panel.read(r, p, f"{path}.panels[{i}]") for i, p in enumerate(r.seq(d, "panels", path,
                                                                                            required=True)))
        return cls(xlabel=r.text(d, "xlabel", path, nonempty=True), panels=panels, id=r.text(d, "id", path, default=""),
                   title=r.text(d, "title", path, default=""), caption=r.text(d, "caption", path, default=""))


@dataclass(frozen=True)
class HeatmapFigure(Plain):
    """``z`` (``len(y)`` rows of ``len(x)`` values, null = blank) over ``x`` and ``y``, with overlays
    (``kind: heatmap``); the three labels are required.

    ``xscale``/``yscale`` (:data:`YSCALES`) are the axes' scales, the values staying raw (``symlog``: linear
    below the smallest positive value, so that 0 keeps its row); ``cmap`` (:data:`CMAPS`) the colormap;
    ``center`` (a number or null) centres a diverging norm on that value of ``z`` (equal reach both sides) and
    draws its contour, the boundary between the two signs."""

    x: tuple
    y: tuple
    z: tuple[tuple, ...]
    xlabel: str
    ylabel: str
    zlabel: str
    overlays: tuple[Series, ...] = ()
    id: str = ""
    title: str = ""
    caption: str = ""
    xscale: str = "linear"
    yscale: str = "linear"
    cmap: str = "viridis"
    center: float | None = None
    kind: str = "heatmap"

    @classmethod
    def read(cls, r: Reader, d: dict, path: str) -> HeatmapFigure:
        r.obj(d, path, ("kind", "id", "title", "caption", "x", "y", "z", "xlabel", "ylabel", "zlabel", "overlays",
                        "xscale", "yscale", "cmap", "center"))
        x = r.axis(r.seq(d, "x", path, required=True), join_path(path, "x"), allow_text=True)
        y = r.axis(r.seq(d, "y", path, required=True), join_path(path, "y"), allow_text=True)
        rows = r.seq(d, "z", path, required=True)
        if len(rows) != len(y):
            r.fail(join_path(path, "z"), f"has {len(rows)} rows for {len(y)} y values")
        z = []
        for i, row in enumerate(rows):
            if not isinstance(row, list):
                r.fail(f"{path}.z[{i}]", f"must be a list, got {kind_of(row)}")
                continue
            if len(row) != len(x):
                r.fail(f"{path}.z[{i}]", f"has {len(row)} values for {len(x)} x values")
            z.append(r.axis(row, f"{path}.z[{i}]", allow_text=False))
        overlays = tuple(Series.read(r, s, f"{path}.overlays[{i}]") for i, s in enumerate(r.seq(d, "overlays", path)))
        return cls(x=x, y=y, z=tuple(z), xlabel=r.text(d, "xlabel", path, nonempty=True),
                   ylabel=r.text(d, "ylabel", path, nonempty=True), zlabel=r.text(d, "zlabel", path, nonempty=True),
                   overlays=overlays, id=r.text(d, "id", path, default=""), title=r.text(d, "title", path, default=""),
                   caption=r.text(d, "caption", path, default=""),
                   xscale=r.choice(d, "xscale", path, YSCALES, default="linear"),
                   yscale=r.choice(d, "yscale", path, YSCALES, default="linear"),
                   cmap=r.choice(d, "cmap", path, CMAPS, default="viridis"), center=_center(r, d, path))


def _center(r: Reader, d: dict, path: str) -> float | None:
    """A heatmap's ``center``: a finite number (``Reader.number``) or null."""
    v = r.number(d, "center", path)
    return None if v is None else float(v)


Figure = LinesFigure | HeatmapFigure
_FIGURES: dict[str, type[LinesFigure] | type[HeatmapFigure]] = {"lines": LinesFigure, "heatmap": HeatmapFigure}


def _read_figure(r: Reader, data: Any, path: str):
    # the kind is checked as a string first: a tampered one (a list, an object) is not hashable
    if not isinstance(data, dict) or not isinstance(data.get("kind"), str) or data["kind"] not in _FIGURES:
        got = data.get("kind") if isinstance(data, dict) else kind_of(data)
        r.fail(path, f"must be an object with kind 'lines' or 'heatmap', got {got!r}")
        return None
    return _FIGURES[data["kind"]].read(r, data, path)


def figure_from_dict(data: Any) -> Figure:
    """One figure of the section schema, validated (:class:`SchemaError` naming the field path).

    >>> figure_from_dict({"kind": "heatmap", "x": [1], "y": [2], "z": [[3]], "xlabel": "T [s]",
    ...                   "ylabel": "c", "zlabel": "abscissa [1/s]"}).z
    ((3,),)
    """
    r = Reader()
    return r.done(_read_figure(r, data, ""))


# -------------------------------------------------------------------------- tables, verdicts, cases

@dataclass(frozen=True)
class Table(Plain):
    """Rows of scalar cells (number, string, boolean or null), one per column."""

    columns: tuple[str, ...]
    rows: tuple[tuple, ...]
    title: str = ""

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> Table:
        d = r.obj(data, path, ("title", "columns", "rows"))
        cols = r.seq(d, "columns", path, required=True)
        if not all(isinstance(c, str) for c in cols):
            r.fail(join_path(path, "columns"), "must be a list of strings")
        rows = []
        for i, row in enumerate(r.seq(d, "rows", path, required=True)):
            p = f"{path}.rows[{i}]"
            if not isinstance(row, list):
                r.fail(p, f"must be a list, got {kind_of(row)}")
                continue
            if len(row) != len(cols):
                r.fail(p, f"has {len(row)} cells for {len(cols)} columns")
            for k, cell in enumerate(row):
                if not (cell is None or isinstance(cell, (str, bool)) or is_number(cell)):
                    r.fail(f"{p}[{k}]", f"must be a number, string, boolean or null, got {kind_of(cell)}")
            rows.append(tuple(row))
        return cls(columns=tuple(cols), rows=tuple(rows), title=r.text(d, "title", path, default=""))


@dataclass(frozen=True)
class VerdictRow(Plain):
    """A claim's verdict as a section shows it (read from the ledger, never recomputed)."""

    claim: str
    verdict: str
    text: str = ""

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> VerdictRow:
        d = r.obj(data, path, ("claim", "verdict", "text"))
        return cls(claim=r.text(d, "claim", path), verdict=r.choice(d, "verdict", path, VERDICTS),
                   text=r.text(d, "text", path, default=""))


@dataclass(frozen=True)
class Case(Plain):
    """A replayable case: ``json`` is the file ``attsync-verify replay`` reads (when it has a ``kind``)."""

    json: Mapping
    title: str = "case"
    replay: str = ""

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> Case:
        d = r.obj(data, path, ("title", "json", "replay"))
        return cls(json=r.mapping(d, "json", path, required=True), title=r.text(d, "title", path, default="case"),
                   replay=r.text(d, "replay", path, default=""))


@dataclass(frozen=True)
class SectionContent(Plain):
    """What a section's ``compute`` returns (see the module docstring)."""

    values: Mapping[str, Any] = field(default_factory=lambda: frozen({}))
    figures: tuple[Figure, ...] = ()
    tables: tuple[Table, ...] = ()
    verdicts: tuple[VerdictRow, ...] = ()
    cases: tuple[Case, ...] = ()

    @classmethod
    def read(cls, r: Reader, data: Any, path: str = "") -> SectionContent:
        if not isinstance(data, dict):
            r.fail(path, f"a section's content must be an object, got {kind_of(data)}")
            return cls()
        d = r.obj(data, path, SECTION_KEYS)
        values = r.mapping(d, "values", path)
        for k, v in values.items():
            if not (isinstance(k, str) and k.isidentifier()):
                r.fail(join_path(path, "values"), f"key {k!r} is not an identifier")
            elif (bad := json_problem(v)) is not None:
                r.fail(join_path(join_path(path, "values"), k), f"not JSON: {bad}")
        figures = tuple(f for f in (_read_figure(r, x, f"{join_path(path, 'figures')}[{i}]")
                                    for i, x in enumerate(r.seq(d, "figures", path))) if f is not None)
        tables = tuple(Table.read(r, x, f"{join_path(path, 'tables')}[{i}]")
                       for i, x in enumerate(r.seq(d, "tables", path)))
        verdicts = tuple(VerdictRow.read(r, x, f"{join_path(path, 'verdicts')}[{i}]")
                         for i, x in enumerate(r.seq(d, "verdicts", path)))
        cases = tuple(Case.read(r, x, f"{join_path(path, 'cases')}[{i}]")
                      for i, x in enumerate(r.seq(d, "cases", path)))
        for i, c in enumerate(cases):
            if (bad := json_problem(dict(c.json))) is not None:
                r.fail(f"{join_path(path, 'cases')}[{i}].json", f"not JSON: {bad}")
        return cls(values=values, figures=figures, tables=tables, verdicts=verdicts, cases=cases)

    @classmethod
    def from_dict(cls, data: Any) -> SectionContent:
        """Validate a section's content (plain JSON data); :class:`SchemaError` lists every problem."""
        r = Reader()
        return r.done(cls.read(r, data))


# -------------------------------------------------------------------------- the document

@dataclass(frozen=True)
class LedgerRow(Plain):
    """One claim's result in the ledger: what a check returns (``ClaimResult`` in the ledger is this type)
    and what report.json stores, validated on construction (a ``violated`` row carries a counterexample and
    a certificate; a ``holds-on-samples`` row its number of samples; the source, verdict and certificate
    come from their vocabularies)."""

    claim: str
    verdict: str
    statement: str
    group: str = ""
    equation: str = ""
    method: str = ""
    source: str = "paper"
    certificate: str | None = None
    latex: str = ""
    samples: int | None = None
    seed: int | None = None
    worst_margin: float | None = None
    tolerance: float | None = None
    counterexample: Mapping | None = None
    details: Mapping = field(default_factory=lambda: frozen({}))
    message: str = ""
    runtime_s: float | None = None

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r}; expected one of {VERDICTS}")
        if self.verdict == "violated" and self.counterexample is None:
            raise ValueError(f"claim {self.claim}: a `violated` verdict needs a counterexample")
        if self.verdict == "violated" and self.certificate is None:
            raise ValueError(f"claim {self.claim}: a `violated` verdict needs a certificate "
                             f"({' or '.join(CERTIFICATES)})")
        if self.verdict == "holds-on-samples" and not (isinstance(self.samples, int) and self.samples >= 1):
            raise ValueError(f"claim {self.claim}: a `holds-on-samples` verdict needs the number of samples N >= 1")
        if self.source not in SOURCES:
            raise ValueError(f"claim {self.claim}: unknown source {self.source!r}; expected one of {SOURCES}")
        if self.certificate is not None and self.certificate not in CERTIFICATES:
            raise ValueError(f"claim {self.claim}: unknown certificate {self.certificate!r}; expected one of "
                             f"{CERTIFICATES}")

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> LedgerRow:
        d = r.obj(data, path, tuple(f.name for f in fields(cls)))
        cert = r.opt_str(d, "certificate", path)
        if cert not in (None, *CERTIFICATES):
            r.fail(join_path(path, "certificate"), f"{cert!r} is not one of {', '.join(CERTIFICATES)}, null")
            cert = None
        kw = read_fields(r, cls, d, path, verdict=r.choice(d, "verdict", path, VERDICTS), certificate=cert,
                         source=r.choice(d, "source", path, SOURCES, default="paper"))
        try:
            return cls(**kw)
        except (ValueError, TypeError) as exc:
            r.fail(path, str(exc))
            return cls(claim=str(kw.get("claim", "")), verdict="error", statement="")


@dataclass(frozen=True)
class SectionRow(Plain):
    """A section as the report holds it: ``content`` when ``status`` is ok, else ``error``."""

    id: str
    title: str
    status: str
    order: int | float = 100
    runtime_s: float | None = None
    error: str | None = None
    traceback: str | None = None
    content: SectionContent | None = None

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> SectionRow:
        d = r.obj(data, path, tuple(f.name for f in fields(cls)))
        status = r.choice(d, "status", path, STATUSES)
        content = None
        if status == "ok" or d.get("content") is not None:
            content = SectionContent.read(r, d.get("content"), join_path(path, "content"))
        return cls(**read_fields(r, cls, d, path, id=r.text(d, "id", path, nonempty=True), status=status,
                                 content=content))


@dataclass(frozen=True)
class Finding(Plain):
    """A finding the page opens with: a question, the claim that answers it (its verdict and message
    come from the ledger row), and the section showing its evidence."""

    claim: str
    question: str
    section: str | None = None

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> Finding:
        d = r.obj(data, path, ("claim", "question", "section"))
        return cls(claim=r.text(d, "claim", path), question=r.text(d, "question", path, nonempty=True),
                   section=r.opt_str(d, "section", path))


@dataclass(frozen=True)
class Header(Plain):
    """The run's metadata: the fields without a default are required; unknown keys go to ``extra``."""

    citation: str
    toolkit_version: str
    date: str
    summary: Mapping
    budget: Mapping
    machine: Mapping
    title: str = "attsync-verify report"
    doi: str = ""
    git: Mapping = field(default_factory=lambda: frozen({}))
    level: str = ""
    seeds: Mapping = field(default_factory=lambda: frozen({}))
    jobs: int | None = None
    runtime_s: float | None = None
    summary_by_source: Mapping = field(default_factory=lambda: frozen({}))
    sections_summary: Mapping = field(default_factory=lambda: frozen({}))
    exit_code: int = 0
    extra: Mapping = field(default_factory=lambda: frozen({}))

    def as_dict(self) -> dict[str, Any]:
        out = {f.name: plain(getattr(self, f.name)) for f in fields(self) if f.name != "extra"}
        return {**out, **plain(self.extra)}

    @classmethod
    def read(cls, r: Reader, data: Any, path: str) -> Header:
        d = data if isinstance(data, dict) else {}
        if not isinstance(data, dict):
            r.fail(path, f"must be an object, got {kind_of(data)}")
        summary = r.mapping(d, "summary", path, required=True)
        for k, v in summary.items():
            if k not in VERDICTS or not isinstance(v, int) or isinstance(v, bool):
                r.fail(f"{path}.summary.{k}", "must be a verdict with an integer count")
        known = {f.name for f in fields(cls)} - {"extra"}
        return cls(**read_fields(r, cls, d, path, summary=summary,
                             extra=frozen({k: v for k, v in d.items() if k not in known})))


@dataclass(frozen=True)
class ReportDocument(Plain):
    """The whole of report.json (schema :data:`SCHEMA_VERSION`)."""

    header: Header
    ledger: tuple[LedgerRow, ...]
    sections: tuple[SectionRow, ...]
    reproducibility: Mapping
    findings: tuple[Finding, ...] = ()
    timings: Mapping | None = None
    schema_version: int = SCHEMA_VERSION
    kind: str = KIND

    def as_dict(self) -> dict[str, Any]:
        out = {"schema_version": self.schema_version, "kind": self.kind, "header": self.header.as_dict(),
               "findings": plain(self.findings), "ledger": {"claims": plain(self.ledger)},
               "sections": plain(self.sections), "reproducibility": plain(self.reproducibility)}
        if self.timings is not None:
            out["timings"] = plain(self.timings)
        return out

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "report") -> ReportDocument:
        """Validate a whole document. A foreign ``schema_version`` or ``kind`` is refused first (nothing
        else is read); then every problem is listed with its field path (:class:`SchemaError`)."""
        r = Reader()
        if not isinstance(data, dict):
            r.fail("", f"a report must be a JSON object, got {kind_of(data)}")
        elif data.get("schema_version") != SCHEMA_VERSION:
            r.fail("schema_version", f"{data.get('schema_version')!r} is not supported (this toolkit renders "
                                     f"{SCHEMA_VERSION})")
        elif data.get("kind") != KIND:
            r.fail("kind", f"must be {KIND!r}, got {data.get('kind')!r}")
        r.done(None, source=source)  # nothing else is read from a foreign document
        d = r.obj(data, "", ("schema_version", "kind", "header", "findings", "ledger", "sections", "reproducibility",
                             "timings"))
        header = Header.read(r, d.get("header"), "header")
        led = r.obj(d.get("ledger"), "ledger", ("claims",))
        rows = tuple(LedgerRow.read(r, c, f"ledger.claims[{i}]")
                     for i, c in enumerate(r.seq(led, "claims", "ledger", required=True)))
        secs = tuple(SectionRow.read(r, s, f"sections[{i}]") for i, s in enumerate(r.seq(d, "sections", "",
                                                                                        required=True)))
        findings = tuple(Finding.read(r, f, f"findings[{i}]") for i, f in enumerate(r.seq(d, "findings", "")))
        claim_ids = {c.claim for c in rows}
        section_ids = {s.id for s in secs}
        for i, f in enumerate(findings):
            if f.claim not in claim_ids:
                r.fail(f"findings[{i}].claim", f"{f.claim!r} is not a claim of the ledger")
            if f.section is not None and f.section not in section_ids:
                r.fail(f"findings[{i}].section", f"{f.section!r} is not a section of the report")
        repro = r.mapping(d, "reproducibility", "", required=True)
        timings = r.mapping(d, "timings", "", nullable=True)
        return r.done(cls(header=header, ledger=rows, sections=secs, reproducibility=repro, findings=findings,
                          timings=timings), source=source)
