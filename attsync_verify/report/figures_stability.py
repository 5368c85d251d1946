"""The stability chart as an SVG (matplotlib, Agg): spectral abscissa over delay and gain scale,
Theorem 1's line ``c = T k_P``, the computed ``c_min`` and nonlinear-simulation markers."""

from __future__ import annotations

from typing import Any

import numpy as np

from .figures import new_figure, svg_from_figure

__all__ = ["stability_chart_figure", "draw_stability_chart"]


def stability_chart_figure(chart: dict, *, title: str = "", point: tuple[float, float] | None = None,
                           delay_margin: float | None = None) -> str:
    """Render a chart dict of :func:`attsync_verify.analysis.stability_chart.stability_chart` to SVG
    (:func:`draw_stability_chart` on a new figure)."""
    fig = new_figure(figsize=(7.0, 4.6))
    ax = fig.subplots()
    draw_stability_chart(ax, chart, point=point, delay_margin=delay_margin)
    if title:
        ax.set_title(title)
    return svg_from_figure(fig)


def draw_stability_chart(ax: Any, chart: dict, *, point: tuple[float, float] | None = None,
                         delay_margin: float | None = None) -> Any:
    """Draw the chart on ``ax`` and return it.

    Colour: the spectral abscissa (negative: locally stable), on a diverging scale centred at 0;
    the black contour is the stability boundary. Axes: true log delay, symlog gain (``c = 0`` has its row).
    Lines: Theorem 1's ``c = T k_P`` (dashed) and the bisected ``c_min`` (solid). Markers: nonlinear runs near
    synchronization (o decays, x grows), black when they agree with the linear prediction; ``point``: the
    user's own ``(T, c)``; ``delay_margin``: a vertical line at ``T*``.
    """
    from matplotlib.colors import TwoSlopeNorm

    x = np.asarray(chart["delays"], dtype=float)
    y = np.asarray(chart["c_values"], dtype=float)
    Z = np.asarray(chart["abscissa"], dtype=float)
    fig = ax.figure
    lim = max(float(np.nanmax(np.abs(Z))), 1e-6)
    norm = TwoSlopeNorm(vmin=-lim, vcenter=0.0, vmax=lim)
    mesh = ax.pcolormesh(x, y, Z, shading="nearest", cmap="RdBu_r", norm=norm)
    if len(x) > 1 and len(y) > 1:
        ax.contour(x, y, Z, levels=[0.0], colors="k", linewidths=0.8)
    fig.colorbar(mesh, ax=ax, label="spectral abscissa [1/s] (blue: locally stable)")
    rows = chart["rows"]
    ax.plot(x, [r["theorem1_c"] for r in rows], "k--", lw=1.4, label="Theorem 1: c = T k_P")
    ax.plot(x, [r["c_min_degree_scaled"] for r in rows], "-", color="tab:green", lw=1.6, marker="s", ms=4,
            label="c_min (K_D,i = c |N_i| I)")
    for verdict, mk in (("decays", "o"), ("grows", "x"), ("diverged", "x")):
        pts = [m for m in chart.get("markers", []) if m["verdict"] == verdict]
        if pts:
            ax.scatter([m["delay"] for m in pts], [m["c"] for m in pts], marker=mk,
                       c=["k" if m["agrees"] else "tab:orange" for m in pts], s=36, zorder=5,
                       label=f"nonlinear run {verdict}")
    if point is not None:
        ax.scatter([point[0]], [point[1]], marker="*", s=160, c="gold", edgecolors="k", zorder=6,
                   label=f"your gains (T = {point[0]:g} s, c = {point[1]:.4g})")
    if delay_margin is not None:
        ax.axvline(delay_margin, color="#b3261e", ls=":", lw=1.4, label=f"delay margin T* = {delay_margin:.4g} s")
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=max(float(y[y > 0].min()), 1e-3) if np.any(y > 0) else 1.0)
    ax.set_xlabel("delay T [s]")
    ax.set_ylabel("gain scale c (K_D,i = c |N_i| I) [N m s/rad]")
    ax.legend(fontsize=7, loc="upper left")
    return ax
