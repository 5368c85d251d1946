"""matplotlib figure of V (13), its terms, dV/dt (16) with its terms, and W along one run
(``attsync-verify simulate --functional --plot FILE.svg`` writes it to FILE-functional.svg)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from .figures import new_figure, svg_from_figure

__all__ = ["functional_figure"]


def functional_figure(t: ArrayLike, V: ArrayLike, V_terms: Mapping[str, ArrayLike], dVdt: ArrayLike,
                      dV_terms: Mapping[str, ArrayLike], W: ArrayLike, dWdt: ArrayLike | None = None, *,
                      title: str = "") -> str:
    """Three panels: V with its terms and W; dV/dt with its terms and dW/dt (symlog); the sign of dV/dt.

    NaN samples (after a divergence) are gaps.
    """
    t = np.asarray(t, dtype=float)
    fig = new_figure(figsize=(7.0, 7.5))

    axes = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [3, 3, 1]})
    ax = axes[0]
    ax.plot(t, np.asarray(V, dtype=float), color="k", lw=1.4, label="V (13)")
    for name, y in V_terms.items():
        ax.plot(t, np.asarray(y, dtype=float), lw=1.0, label=name)
    ax.plot(t, np.asarray(W, dtype=float), color="k", lw=1.0, ls="--", label="W")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_ylabel("V, terms, W")
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    ax = axes[1]
    ax.plot(t, np.asarray(dVdt, dtype=float), color="k", lw=1.4, label="dV/dt (16)")
    for name, y in dV_terms.items():
        ax.plot(t, np.asarray(y, dtype=float), lw=1.0, label=name)
    if dWdt is not None:
        ax.plot(t, np.asarray(dWdt, dtype=float), color="k", lw=1.0, ls="--", label="dW/dt")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_ylabel("dV/dt, terms")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    ax = axes[2]
    d = np.asarray(dVdt, dtype=float)
    ax.fill_between(t, 0.0, 1.0, where=d > 0, step="mid", color="tab:red", alpha=0.6, linewidth=0,
                    label=f"dV/dt > 0 ({100.0 * float(np.mean(d > 0)):.0f}% of samples)")
    ax.set_ylim(0.0, 1.0)
    ax.set_yticks([])
    ax.set_ylabel("sign")
    ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    if title:
        axes[0].set_title(title)
    return svg_from_figure(fig)
