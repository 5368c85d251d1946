"""The stability chart of ``stability --plot`` and the API's ``StabilityResult.plot()``: the report's chart spec
(:func:`~attsync_verify.ledger.sections.stability.chart_heatmap`) drawn by the one heatmap drawer,
:func:`~attsync_verify.report.figures.draw_heatmap`: spectral abscissa over delay
and gain scale on true log / symlog axes, a diverging colormap centred on 0 with the boundary drawn, Theorem 1's
line ``c = T k_P``, the computed ``c_min``, nonlinear-simulation markers, the user's gains and the delay margin."""

from __future__ import annotations

from typing import Any

from .figures import draw_heatmap, svg_from_figure

__all__ = ["stability_chart_spec", "stability_chart_figure", "draw_stability_chart"]


def stability_chart_spec(chart: dict, *, title: str = "", point: tuple[float, float] | None = None,
                         delay_margin: float | None = None) -> dict:
    """The heatmap spec of a chart dict of :func:`attsync_verify.analysis.stability_chart.stability_chart`
    (``delays``, ``c_values``, ``abscissa``, ``rows``, ``markers``): the report's own chart
    (:func:`~attsync_verify.ledger.sections.stability.chart_heatmap`), plus ``point``, the user's own ``(T, c)``,
    and ``delay_margin``, a vertical line at ``T*``."""
    from ..ledger.sections.stability import chart_heatmap

    rows = chart["rows"]
    spec = chart_heatmap("stability-chart", title, chart["delays"], chart["c_values"], chart["abscissa"],
                         [r["theorem1_c"] for r in rows], [r["c_min_degree_scaled"] for r in rows],
                         [(m["delay"], m["c"], m["verdict"], m["agrees"]) for m in chart.get("markers", [])])
    if point is not None:
        spec["overlays"].append({"label": f"your gains (T = {point[0]:g} s, c = {point[1]:.4g})",
                                 "x": [point[0]], "y": [point[1]], "style": "markers"})
    ys = [c for c in spec["y"] if c is not None]
    if delay_margin is not None and ys:
        spec["overlays"].append({"label": f"delay margin T* = {delay_margin:.4g} s", "x": [delay_margin, delay_margin],
                                 "y": [min(ys), max(ys)], "style": "dashed"})
    return spec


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
