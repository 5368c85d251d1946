"""The stability chart of ``stability --plot`` and the API's ``StabilityResult.plot()`` as a
:class:`~attsync_verify.ledger.schema.HeatmapFigure` spec, drawn by the one heatmap drawer,
:func:`~attsync_verify.report.figures.draw_heatmap`, exactly as the report's charts: spectral abscissa over delay
and gain scale on true log / symlog axes, a diverging colormap centred on 0 with the boundary drawn, Theorem 1's
line ``c = T k_P``, the computed ``c_min``, nonlinear-simulation markers, the user's gains and the delay margin."""

from __future__ import annotations

from typing import Any

from .figures import draw_heatmap, svg_from_figure

__all__ = ["stability_chart_spec", "stability_chart_figure", "draw_stability_chart"]


def _series(label: str, x: list, y: list, style: str = "line") -> dict:
    return {"label": label, "x": x, "y": y, "style": style}


def stability_chart_spec(chart: dict, *, title: str = "", point: tuple[float, float] | None = None,
                         delay_margin: float | None = None) -> dict:
    """The heatmap spec of a chart dict of :func:`attsync_verify.analysis.stability_chart.stability_chart`
    (``delays``, ``c_values``, ``abscissa``, ``rows``, ``markers``); ``point``: the user's own ``(T, c)``;
    ``delay_margin``: a vertical line at ``T*``."""
    x = [float(v) for v in chart["delays"]]
    y = [float(v) for v in chart["c_values"]]
    rows = chart["rows"]
    overlays = [_series("Theorem 1: c = T k_P", x, [r["theorem1_c"] for r in rows], "dashed"),
                _series("c_min (K_D,i = c |N_i| I)", x, [r["c_min_degree_scaled"] for r in rows])]
    for verdict in ("decays", "grows", "diverged"):
        pts = [m for m in chart.get("markers", []) if m["verdict"] == verdict]
        if pts:
            agree = sum(1 for m in pts if m["agrees"])
            overlays.append(_series(f"nonlinear run {verdict} ({agree}/{len(pts)} agree)", [m["delay"] for m in pts],
                                    [m["c"] for m in pts], "markers"))
    if point is not None:
        overlays.append(_series(f"your gains (T = {point[0]:g} s, c = {point[1]:.4g})", [point[0]], [point[1]],
                                "markers"))
    if delay_margin is not None and y:
        overlays.append(_series(f"delay margin T* = {delay_margin:.4g} s", [delay_margin, delay_margin],
                                [min(y), max(y)], "dashed"))
    return {"id": "stability-chart", "title": title, "kind": "heatmap", "x": x, "y": y,
            "z": [[float(v) for v in row] for row in chart["abscissa"]], "xlabel": "delay T [s]",
            "ylabel": "gain scale c (K_D,i = c |N_i| I) [N m s/rad]",
            "zlabel": "spectral abscissa [1/s] (blue: locally stable)", "overlays": overlays,
            "xscale": "log", "yscale": "symlog", "cmap": "RdBu_r", "center": 0.0}


def stability_chart_figure(chart: dict, *, title: str = "", point: tuple[float, float] | None = None,
                           delay_margin: float | None = None) -> str:
    """:func:`stability_chart_spec` drawn as an SVG string."""
    fig = draw_heatmap(stability_chart_spec(chart, title=title, point=point, delay_margin=delay_margin))
    if title:
        fig.axes[0].set_title(title)
    return svg_from_figure(fig, salt="attsync-stability-chart", tight=False)


def draw_stability_chart(ax: Any, chart: dict, *, point: tuple[float, float] | None = None,
                         delay_margin: float | None = None) -> Any:
    """:func:`stability_chart_spec` drawn on ``ax``; returns ``ax``."""
    draw_heatmap(stability_chart_spec(chart, point=point, delay_margin=delay_margin), ax=ax)
    return ax
