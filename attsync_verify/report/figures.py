"""matplotlib figures rendered to SVG strings (Agg backend, no display needed)."""

from __future__ import annotations

import io
from typing import Sequence

import numpy as np

__all__ = ["attitude_figure", "svg_from_figure"]


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def svg_from_figure(fig) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight")
    _plt().close(fig)
    text = buf.getvalue()
    start = text.find("<svg")
    return text[start:] if start >= 0 else text


def attitude_figure(t: Sequence[float], sk: np.ndarray, sync_error: Sequence[float] | None = None, *,
                    title: str = "", labels: Sequence[str] | None = None) -> str:
    """Components of ``sk_i = skew_vee(R_i)`` of every body over time (the paper's Figs. 2-5),
    one panel per component, plus the sync error on a log axis when given.

    ``sk`` has shape ``(S, n, 3)``; NaN samples (after divergence) are left as gaps.
    """
    plt = _plt()
    t = np.asarray(t, dtype=float)
    sk = np.asarray(sk, dtype=float)
    n = sk.shape[1]
    labels = list(labels) if labels is not None else [f"body {i + 1}" for i in range(n)]
    panels = 4 if sync_error is not None else 3
    fig, axes = plt.subplots(panels, 1, figsize=(7.0, 2.0 * panels), sharex=True)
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
