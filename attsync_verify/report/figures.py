"""matplotlib figures rendered to SVG strings (the object API with an SVG canvas; no pyplot, no display)."""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # matplotlib and the schema are imported when a figure is drawn, not with this module
    from matplotlib.figure import Figure

    from ..ledger.schema import HeatmapFigure, LinesFigure

__all__ = ["new_figure", "page_figure", "PAGE_WIDTH", "attitude_figure", "svg_from_figure", "figure_svg",
           "lines_figure", "heatmap_figure", "draw_lines", "draw_heatmap", "figure_pdf",
           "trajectory_figure", "has_trajectory", "refinement_figure", "case_figure",
           "has_figure_data"]


def new_figure(*, figsize: tuple[float, float]) -> Figure:
    """A matplotlib ``Figure`` with its own SVG canvas (the object API: no pyplot, no global
    figure registry, and no backend switch, so a notebook user's backend is left alone)."""
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasSVG(fig)
    return fig


def page_figure(panels: int, *, panel_height: float, right: float = 0.3,
                bottom: float = 0.55) -> tuple[Figure, NDArray[np.object_]]:
    """A figure of :data:`PAGE_WIDTH` with ``panels`` stacked axes sharing x, laid out with fixed
    margins in inches (left 0.95 for tick labels and the y label, ``right``, ``bottom`` for the x
    axis, 0.15 on top, 0.28 between panels): the canvas is exactly as wide as asked and the plot
    area a known share of it, whatever the legends and labels. (Measured: half the cost of
    matplotlib's constrained layout, which measures every tick label twice per figure.)

    Returns the figure and a 1-d array of its axes.
    """
    n = max(1, panels)
    height = n * panel_height + bottom + 0.15 + 0.28 * (n - 1)
    fig = new_figure(figsize=(PAGE_WIDTH, height))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    fig.subplots_adjust(left=0.95 / PAGE_WIDTH, right=1 - right / PAGE_WIDTH, bottom=bottom / height,
                        top=1 - 0.15 / height, hspace=0.28 / panel_height)
    return fig, axes


_SUPERSCRIPT = str.maketrans("0123456789-", "\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079\u207b")
_LOG_LABEL = re.compile(r"^\$\\mathdefault\{(-?)(?:(\d+)\\times)?(\d+)(?:\^\{(-?\d+)\})?\}\$$")


def plain_log_label(label: str) -> str:
    r"""A log axis' tick label written as plain text, ``10⁻²`` and ``6×10⁻³`` and ``−10¹``, instead of
    matplotlib's mathtext ``$\mathdefault{10^{-2}}$`` (the same glyphs; parsing mathtext was a third of
    the time of drawing a report's figures). A label outside that form is returned unchanged.

    Examples
    --------
    >>> plain_log_label(r"$\mathdefault{6\times10^{-3}}$"), plain_log_label(r"$\mathdefault{-10^{2}}$")
    ('6×10⁻³', '−10²')
    >>> plain_log_label(r"$\mathdefault{0}$"), plain_log_label("1e-5")
    ('0', '1e-5')
    """
    m = _LOG_LABEL.match(label)
    if m is None:
        return label
    sign, coeff, base, exp = m.groups()
    text = (f"{coeff}\u00d7" if coeff else "") + base + (exp.translate(_SUPERSCRIPT) if exp is not None else "")
    return ("\u2212" if sign else "") + text


def _plain_log_labels(fig: Figure) -> None:
    """Give every log and symlog axis of ``fig`` tick labels as plain text (:func:`plain_log_label`),
    keeping each formatter's settings (which ticks are labelled)."""
    from matplotlib.ticker import LogFormatterSciNotation

    class PlainLogFormatter(LogFormatterSciNotation):
        def __call__(self, x: float, pos: int | None = None) -> str:
            return plain_log_label(super().__call__(x, pos))

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for get, put in ((axis.get_major_formatter, axis.set_major_formatter),
                             (axis.get_minor_formatter, axis.set_minor_formatter)):
                f = get()
                if type(f) is LogFormatterSciNotation:
                    plain = PlainLogFormatter.__new__(PlainLogFormatter)
                    plain.__dict__.update(vars(f))  # the same base, thresholds and linthresh
                    put(plain)


def svg_from_figure(fig: Figure, *, salt: str = "attsync-verify", tight: bool = True) -> str:
    """The figure as an inline ``<svg>`` string, deterministic: no date in the metadata, text kept
    as text (``svg.fonttype = none``), element ids hashed from ``salt`` (give each figure of a page
    its own salt so ids stay unique)."""
    import matplotlib

    _plain_log_labels(fig)
    buf = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": salt, "svg.fonttype": "none"}):
        fig.savefig(buf, format="svg", bbox_inches="tight" if tight else None, metadata={"Date": None})
    text = buf.getvalue()
    start = text.find("<svg")
    text = text[start:] if start >= 0 else text
    return _prefix_ids(text, re.sub(r"[^A-Za-z0-9_-]+", "-", salt))


def _prefix_ids(svg: str, prefix: str) -> str:
    """Prefix every element id (and its ``url(#..)`` / ``href="#.."`` references) so that several
    figures can live in one HTML page without duplicate ids."""
    ids = set(re.findall(r'(?<![\w-])id="([^"]+)"', svg))
    if not ids:
        return svg

    def sub(m):
        return f"{m.group(1)}{prefix}-{m.group(2)}{m.group(3)}" if m.group(2) in ids else m.group(0)

    svg = re.sub(r'(?<![\w-])(id=")([^"]+)(")', sub, svg)
    svg = re.sub(r"(url\(#)([^)]+)(\))", sub, svg)
    return re.sub(r'(href="#)([^"]+)(")', sub, svg)


def attitude_figure(t: ArrayLike, sk: ArrayLike, sync_error: ArrayLike | None = None, *,
                    title: str = "", labels: Sequence[str] | None = None) -> str:
    """Components of ``sk_i = skew_vee(R_i)`` of every body over time (the paper's Figs. 2-5),
    one panel per component, plus the sync error on a log axis when given.

    ``sk`` has shape ``(S, n, 3)``; NaN samples (after divergence) are left as gaps.
    """
    t = np.asarray(t, dtype=float)
    sk = np.asarray(sk, dtype=float)
    n = sk.shape[1]
    labels = list(labels) if labels is not None else [f"body {i + 1}" for i in range(n)]
    panels = 4 if sync_error is not None else 3
    fig = new_figure(figsize=(7.0, 2.0 * panels))

    axes = fig.subplots(panels, 1, sharex=True)
    for c, name in enumerate(("sk_x", "sk_y", "sk_z")):
        ax = axes[c]
        for i in range(n):
            ax.plot(t, sk[:, i, c], lw=1.0, label=labels[i])
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=min(n, 6), fontsize=7, loc="upper right")
    if sync_error is not None:
        ax = axes[3]
        se = np.asarray(sync_error, dtype=float)
        ax.semilogy(t, np.where(se > 0, se, np.nan), color="k", lw=1.0)
        ax.set_ylabel("sync error")
        ax.grid(alpha=0.3, which="both")
    axes[-1].set_xlabel("t [s]")
    if title:
        axes[0].set_title(title)
    return svg_from_figure(fig)


# -- the report's generic figure kinds (section schema: "lines" and "heatmap") ----------------------

_STYLES: dict[str, dict[str, Any]] = {"line": {"ls": "-"}, "dashed": {"ls": "--"},
                                      "markers": {"ls": "none", "marker": "o", "ms": 3}}
_TAB = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
        "#17becf")
MAX_LEGEND = 12
#: overlay colours on a diverging (blue-white-red) heatmap: none of them white, blue or red
_DIVERGING_OVERLAYS = ("k", "#2e7d32", "#6a1b9a", "#e65100", "#00838f", "#5d4037", "#c2185b", "#827717")
#: every page figure is this wide (inches; 8 in = 576 pt = 768 CSS px), laid out with fixed margins
#: (:func:`page_figure`): legends sit inside the axes and never widen the figure (a wider canvas
#: is what squeezed the plot area when the page scaled it down)
PAGE_WIDTH = 8.0
LABEL_WRAP = 58


def _text(s) -> str:
    """Plain text for matplotlib: no mathtext (``$`` escaped)."""
    return str(s).replace("$", r"\$")


def _legend_label(s) -> str:
    """A legend entry, wrapped so that a long run description stays inside the axes."""
    import textwrap

    return "\n".join(textwrap.wrap(_text(s), LABEL_WRAP)) or _text(s)


def _legend(ax, n: int, labels: list[str], *, face: str = "white") -> None:
    """The legend inside the axes: one column when labels are long, else two or three."""
    longest = max((len(lab) for lab in labels), default=0)
    ax.legend(fontsize=7, ncol=1 if longest > 40 else min(2 if longest > 20 else 3, n), loc="best", framealpha=0.85,
              facecolor=face)


def _floats(values) -> np.ndarray:
    """A JSON list (null = NaN) as a float array; anything non-numeric becomes NaN."""
    out = np.full(len(values), np.nan)
    for k, v in enumerate(values):
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out[k] = float(v)
    return out


def _axis_values(values) -> np.ndarray:
    """x values: numbers, or (for categories) positions 0..n-1."""
    arr = _floats(values)
    return arr if np.all(np.isfinite(arr)) or not len(values) else np.arange(len(values), dtype=float)


def _set_scale(ax, yscale: str, ys: list[np.ndarray]) -> None:
    if yscale == "log":
        if any(np.any(np.isfinite(y) & (y > 0)) for y in ys):
            ax.set_yscale("log")
    elif yscale == "symlog":
        ax.set_yscale("symlog", linthresh=1e-6)


def lines_figure(spec: LinesFigure | dict[str, Any], *, salt: str | None = None) -> str:
    """:func:`draw_lines` as an inline SVG string (``salt``: see :func:`svg_from_figure`)."""
    typed = cast("LinesFigure", _typed(spec))
    return svg_from_figure(draw_lines(typed), salt=salt or f"attsync-{typed.id}", tight=False)


def draw_lines(spec: LinesFigure | dict[str, Any]) -> Figure:
    """A ``kind: lines`` figure of the section schema (:class:`~attsync_verify.ledger.schema.LinesFigure`,
    or its dict): stacked panels sharing x, one colour per distinct series label (legend of distinct
    labels inside the axes, omitted beyond 12), NaN/null as gaps; on a log axis non-positive values
    are gaps too. :data:`PAGE_WIDTH` wide."""
    spec = cast("LinesFigure", _typed(spec))  # the caller's contract (figure_svg dispatches on the kind)
    panels = list(spec.panels)
    fig, axes = page_figure(len(panels), panel_height=2.1)
    previous: list[str] = []
    for ax, panel in zip(axes, panels, strict=False):  # no panels: one empty axes
        colours: dict[str, str] = {}
        ys = []
        for s in panel.series:
            x = _axis_values(s.x)
            y = _floats(s.y)
            m = min(len(x), len(y))
            x, y = x[:m], y[:m]
            if panel.yscale == "log":
                y = np.where(y > 0, y, np.nan)
            ys.append(y)
            style = dict(_STYLES.get(s.style, _STYLES["line"]))
            if s.style == "dashed":
                colour = "0.35"
            else:
                colour = colours.setdefault(s.label, _TAB[len(colours) % len(_TAB)])
            label = _legend_label(s.label) if s.label else ""
            first = label and label not in [h.get_label() for h in ax.get_lines()]
            ax.plot(x, y, color=colour, lw=1.0, label=label if first else "_nolegend_", **style)
        _set_scale(ax, panel.yscale, ys)
        ax.set_ylabel(_text(panel.ylabel))
        ax.grid(alpha=0.3, which="both")
        handles, labels = ax.get_legend_handles_labels()
        if 0 < len(labels) <= MAX_LEGEND and not set(labels) <= set(previous):  # no repeat of the legend above
            _legend(ax, len(labels), labels)
        previous = labels
    axes[-1].set_xlabel(_text(spec.xlabel))
    return fig


def heatmap_figure(spec: HeatmapFigure | dict[str, Any], *, salt: str | None = None) -> str:
    """:func:`draw_heatmap` as an inline SVG string (``salt``: see :func:`svg_from_figure`)."""
    typed = cast("HeatmapFigure", _typed(spec))
    return svg_from_figure(draw_heatmap(typed), salt=salt or f"attsync-{typed.id}", tight=False)


def draw_heatmap(spec: HeatmapFigure | dict[str, Any], ax: Any = None) -> Figure:
    """A ``kind: heatmap`` figure (:class:`~attsync_verify.ledger.schema.HeatmapFigure`, or its dict):
    ``z`` (len(y) rows x len(x) cols, null = blank) over x and y, a colour bar labelled ``zlabel`` and
    optional overlay lines/markers, with their legend inside the axes. :data:`PAGE_WIDTH` wide, or on the
    caller's ``ax`` (matplotlib axes; its figure is returned). The one heatmap drawer: the report's charts,
    ``stability --plot`` and the API's ``.plot()`` all draw through it."""
    spec = cast("HeatmapFigure", _typed(spec))  # the caller's contract (figure_svg dispatches on the kind)
    x = _axis_values(spec.x)
    y = _axis_values(spec.y)
    z = np.full((len(y), len(x)), np.nan)
    for r, row in enumerate(spec.z[:len(y)]):
        vals = _floats(list(row)[:len(x)])
        z[r, :len(vals)] = vals
    text_x = any(isinstance(v, str) for v in spec.x)
    if ax is None:  # right: room for the colour bar's labels
        fig, (ax,) = page_figure(1, panel_height=4.2, right=1.2, bottom=0.85 if text_x else 0.55)
    else:
        fig = ax.figure
    xscale = spec.xscale if not text_x else "linear"
    yscale = spec.yscale if not any(isinstance(v, str) for v in spec.y) else "linear"
    if z.size and np.any(np.isfinite(z)):
        norm = None
        if spec.center is not None:
            from matplotlib.colors import TwoSlopeNorm

            reach = max(float(np.nanmax(np.abs(z - spec.center))), 1e-12)
            norm = TwoSlopeNorm(vmin=spec.center - reach, vcenter=spec.center, vmax=spec.center + reach)
        mesh = ax.pcolormesh(_edges(x, xscale), _edges(y, yscale), np.ma.masked_invalid(z), shading="flat",
                             cmap=spec.cmap, norm=norm)
        cb = fig.colorbar(mesh, ax=ax, fraction=0.05, pad=0.02)  # taken from the axes, labels inside the margin
        cb.set_label(_text(spec.zlabel))
        if spec.center is not None and len(x) > 1 and len(y) > 1 and np.nanmin(z) < spec.center < np.nanmax(z):
            ax.contour(x, y, np.ma.masked_invalid(z), levels=[spec.center], colors="k", linewidths=1.0)
            name = _text(spec.zlabel.split(" (")[0])  # the quantity and its unit, without the colour key
            ax.plot([], [], color="k", lw=1.0, label=f"boundary: {name} = {spec.center:g}")
    else:
        ax.text(0.5, 0.5, "no finite values", ha="center", va="center", transform=ax.transAxes)
    for k, ov in enumerate(spec.overlays):
        ox, oy = _floats(ov.x), _floats(ov.y)
        m = min(len(ox), len(oy))
        style = dict(_STYLES.get(ov.style, _STYLES["line"]))
        colours = _DIVERGING_OVERLAYS if spec.cmap == "RdBu_r" else ("w", "r", "k", "m")  # seen on white too
        ax.plot(ox[:m], oy[:m], color=colours[k % len(colours)], lw=1.2, label=_legend_label(ov.label), **style)
    _heatmap_scale(ax, "x", xscale, x)
    _heatmap_scale(ax, "y", yscale, y)
    labels = [h for h in ax.get_legend_handles_labels()[1] if not h.startswith("_")]
    if labels:
        _legend(ax, len(labels), labels, face="0.75")  # white overlays show
    ax.set_xlabel(_text(spec.xlabel))
    ax.set_ylabel(_text(spec.ylabel))
    _categories(ax, list(spec.x), "x")
    _categories(ax, list(spec.y), "y")
    return fig


def _typed(spec: LinesFigure | HeatmapFigure | dict[str, Any]) -> LinesFigure | HeatmapFigure:
    """A section figure as its schema dataclass (a dict is validated: SchemaError names the field)."""
    if isinstance(spec, dict):
        from ..ledger.schema import figure_from_dict

        return figure_from_dict(spec)
    return spec


def _edges(c: np.ndarray, scale: str = "linear") -> np.ndarray:
    """Cell edges around centres ``c``: midpoints on the axis' scale (geometric on ``log``, arithmetic in
    the linear part of ``symlog`` and geometric between positive centres beyond it); unit width (a factor
    of 10 on ``log``) for a single cell."""
    if c.size == 0:
        return np.array([0.0, 1.0])
    if scale == "log" and np.all(c > 0):
        return 10.0 ** _edges(np.log10(c))
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = (c[1:] + c[:-1]) / 2
    if scale == "symlog":
        both = (c[1:] > 0) & (c[:-1] > 0) & (c[:-1] >= _linthresh(c))
        mid = np.where(both, np.sqrt(np.abs(c[1:] * c[:-1])), mid)
    first = c[0] - (mid[0] - c[0])
    last = c[-1] + (c[-1] - mid[-1])
    if scale == "symlog" and c[-1] > 0 and mid[-1] > 0:
        last = c[-1] * c[-1] / mid[-1]
    return np.concatenate([[first], mid, [last]])


def _linthresh(c: np.ndarray) -> float:
    """A ``symlog`` axis' linear range: its smallest positive value (so that 0 has a row of its own)."""
    pos = c[np.isfinite(c) & (c > 0)]
    return float(pos.min()) if pos.size else 1.0


def _heatmap_scale(ax, which: str, scale: str, c: np.ndarray) -> None:
    """Set a heatmap axis' scale on raw values (``log`` only when every value is positive)."""
    setter = ax.set_xscale if which == "x" else ax.set_yscale
    if scale == "log" and c.size and np.all(np.isfinite(c) & (c > 0)):
        setter("log")
    elif scale == "symlog":
        setter("symlog", linthresh=_linthresh(c))


def _categories(ax, values, which: str) -> None:
    if values and not np.all(np.isfinite(_floats(values))):
        pos = np.arange(len(values))
        labels = [_text(v) for v in values]
        (ax.set_xticks if which == "x" else ax.set_yticks)(pos, labels, fontsize=7,
                                                             **({"rotation": 30} if which == "x" else {}))


def figure_svg(spec: LinesFigure | HeatmapFigure | dict[str, Any], *, salt: str | None = None) -> str:
    """Draw a section figure (a schema dataclass or its dict) with :func:`lines_figure` or
    :func:`heatmap_figure`; ``salt`` keeps the SVG's element ids unique on the page."""
    typed = _typed(spec)
    if typed.kind == "lines":
        return lines_figure(cast("LinesFigure", typed), salt=salt)
    return heatmap_figure(cast("HeatmapFigure", typed), salt=salt)


def figure_pdf(spec: LinesFigure | HeatmapFigure | dict[str, Any]) -> bytes:
    """A section figure as a PDF document (for ``render --format latex``), drawn by the same code as the
    page's SVG; deterministic (no creation date in the metadata)."""
    typed = _typed(spec)
    fig = draw_lines(cast("LinesFigure", typed)) if typed.kind == "lines" else \
        draw_heatmap(cast("HeatmapFigure", typed))
    _plain_log_labels(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="pdf", metadata={"CreationDate": None, "ModDate": None})
    return buf.getvalue()


def _trajectory_data(case: dict) -> dict | None:
    inner = case.get("trajectory")
    traj = inner if isinstance(inner, dict) else case
    t = traj.get("t") if isinstance(traj, dict) else None
    if not isinstance(t, list) or len(t) < 2:
        return None
    series = {}
    for key, val in traj.items():
        if key == "t" or not isinstance(val, list) or len(val) != len(t):
            continue
        arr = _floats([v if not isinstance(v, list) else None for v in val])
        if np.any(np.isfinite(arr)):
            series[key] = arr
        elif val and all(isinstance(v, list) for v in val):  # (S, k) rows: one series per column
            width = min(len(v) for v in val)
            for c in range(min(width, 12)):
                col = _floats([v[c] for v in val])
                if np.any(np.isfinite(col)):
                    series[f"{key}[{c}]"] = col
    return {"t": _floats(t), "series": series} if series else None


def has_trajectory(case: dict) -> bool:
    """Whether a counterexample / case dict carries time-series data to plot."""
    return isinstance(case, dict) and _trajectory_data(case) is not None


def trajectory_figure(case: dict, *, salt: str) -> str | None:
    """A figure of a counterexample's time series: ``case["trajectory"]`` (or the case itself)
    with ``t`` and same-length numeric lists, one panel per quantity (at most 6), log axis when a
    quantity is positive and spans more than two decades. None when there is nothing to plot."""
    data = _trajectory_data(case)
    if data is None:
        return None
    items = list(data["series"].items())[:6]
    fig, axes = page_figure(len(items), panel_height=1.6)
    for ax, (name, y) in zip(axes, items, strict=True):
        ax.plot(data["t"], y, lw=1.0, color="#1f77b4")
        fin = y[np.isfinite(y)]
        if fin.size and np.all(fin > 0) and fin.max() / fin.min() > 100:
            ax.set_yscale("log")
        ax.set_ylabel(_text(name), fontsize=8)
        ax.grid(alpha=0.3, which="both")
    axes[-1].set_xlabel("t [s]")
    return svg_from_figure(fig, salt=salt, tight=False)


def _refinement_data(case: dict) -> dict | None:
    """Step-refinement evidence in a case: ``{"value_dt", "value_dt2", "value_dt4", ...}`` (with the
    case's ``dt``), or a dict with a list ``dt`` and same-length numeric lists (e.g. ``persistence``)."""
    if not isinstance(case, dict):
        return None
    for key, d in case.items():
        if not isinstance(d, dict):
            continue
        if all(isinstance(d.get(k), (int, float)) for k in ("value_dt", "value_dt2", "value_dt4")) and \
                isinstance(case.get("dt"), (int, float)) and case["dt"] > 0:
            dt = float(case["dt"])
            est = [d.get("error_estimate_dt"), d.get("error_estimate_dt2"), None]
            return {"title": key, "dt": np.array([dt, dt / 2, dt / 4]),
                    "series": {"value": _floats([d["value_dt"], d["value_dt2"], d["value_dt4"]])},
                    "error": _floats(est)}
        steps = d.get("dt")
        if isinstance(steps, list) and len(steps) >= 2 and np.all(np.isfinite(_floats(steps))):
            series = {k: _floats(v) for k, v in d.items()
                      if k != "dt" and isinstance(v, list) and len(v) == len(steps) and np.any(np.isfinite(_floats(v)))}
            if series:
                return {"title": key, "dt": _floats(steps), "series": series, "error": None}
    return None


def has_figure_data(case: dict) -> bool:
    """Whether a counterexample / case carries data for a figure (time series or step refinement)."""
    return has_trajectory(case) or _refinement_data(case) is not None


def refinement_figure(case: dict, *, salt: str) -> str | None:
    """The value of a violation at each step (dt, dt/2, dt/4, ...; log x axis) with its error
    estimate as error bars where the case gives one: the evidence that it persists under refinement."""
    data = _refinement_data(case)
    if data is None:
        return None
    items = list(data["series"].items())[:4]
    fig, axes = page_figure(len(items), panel_height=1.7)
    for ax, (name, y) in zip(axes, items, strict=True):
        err = data["error"]
        if err is not None and np.any(np.isfinite(err)):
            ax.errorbar(data["dt"], y, yerr=np.where(np.isfinite(err), err, 0.0), fmt="o-", color="#c62828", lw=1.0,
                        ms=4, capsize=3, label="value ± error estimate")
            ax.legend(fontsize=7, loc="best")
        else:
            ax.plot(data["dt"], y, "o-", color="#c62828", lw=1.0, ms=4)
        ax.axhline(0.0, color="0.5", lw=0.8, ls="--")
        fin = y[np.isfinite(y)]
        if fin.size:  # the values and the zero line in view, neither on the frame
            lo, hi = min(0.0, float(fin.min())), max(0.0, float(fin.max()))
            pad = 0.12 * (hi - lo) or 1.0
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(_text(name), fontsize=8)
        ax.grid(alpha=0.3, which="both")
    ax0 = axes[-1]
    ax0.set_xscale("log")
    ax0.set_xlabel(_text(f"step dt [s] ({data['title']})"))
    return svg_from_figure(fig, salt=salt, tight=False)


def case_figure(case: dict, *, salt: str) -> str | None:
    """The figure of a counterexample or case: its time series when it has one, else its
    step-refinement evidence; None when it carries neither."""
    if has_trajectory(case):
        return trajectory_figure(case, salt=salt)
    return refinement_figure(case, salt=salt)
