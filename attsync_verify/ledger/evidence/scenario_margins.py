"""The margins of ONE user's system at its own gains (issue 23): how far the delay and ``K_D`` can move
before synchronization stops being locally stable, and how fast it decays where it is.

The evidence ``scenario_margins`` of a scenario report (its kind is registered in
:mod:`attsync_verify.ledger.evidence.scenario`):

- the **delay margin** ``T*``: the first delay, scanning up from ``T / 32`` on :data:`DELAY_GRID` points to
  ``DELAY_SPAN x T``, at which a root of the linearization about synchronization crosses into ``Re s >= 0``,
  with ``K_D``, ``P``, ``k_v``, ``k_P`` and ``H`` held at the user's values; bisected (Brent) to
  :data:`DELAY_TOL` on the spectral abscissa, then certified on both sides at ``T* -/+ CERT_OFFSET``: the
  argument principle in ball arithmetic counts only the 3 zero roots in ``Re s >= a / 2`` below, and a
  Krawczyk box holds a root with ``Re s > 0`` above (:mod:`attsync_verify.analysis.certified`). The scan is a
  grid: a stability switch that opens and closes between two grid delays is not seen (say so where it is used);
- the **gain margins** on ``K_D`` along the user's own shape ``K_D(c) = c B`` (``B = |N_i| I`` or ``I`` when
  ``K_D`` has that shape, else ``B`` = the user's ``K_D`` and ``c`` a factor; ``B = |N_i| I`` from ``c = 0``
  when ``K_D = 0``): the smallest ``c`` below the user's from which every larger ``c`` up to it is stable on
  the grid, and the first ``c`` above it at which stability is lost (None: stable on the whole scan);
- the **decay rate** ``-alpha`` and the settling time to 2 % of a linear mode, ``4 / |alpha|`` [s].

Every number is a linearization's: local, not a statement about large initial errors.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...analysis import certified as ce
from ...analysis.stability import rightmost_roots, variant
from ...core.system import System
from .scenario_equilibria import as_json

__all__ = ["DELAY_GRID", "DELAY_SPAN", "DELAY_TOL", "CERT_OFFSET", "GAIN_GRID", "GAIN_SPAN", "DelayMargin",
           "GainMargin", "ScenarioMargins", "delay_margin", "gain_margin", "scenario_margins"]

#: Delays scanned for the delay margin (geometric from T/32 to DELAY_SPAN x T).
DELAY_GRID = 24
DELAY_SPAN = 8.0
#: Brent's tolerance on T* [s] (absolute).
DELAY_TOL = 1e-9
#: The certificates are taken at T* -/+ this [s].
CERT_OFFSET = 1e-3
#: Gain scales scanned above the user's (geometric up to GAIN_SPAN x max(c, T k_P)) and below it (linear).
GAIN_GRID = 10
GAIN_SPAN = 100.0


def _abscissa(system: System) -> float:
    return float(rightmost_roots(system, count=1).abscissa)


@dataclass(frozen=True)
class DelayMargin:
    """The delay margin of the user's gains: ``delay_star`` [s] (None when no crossing was found on the scan:
    ``status`` ``"no crossing"`` up to ``searched_up_to``, or ``"unstable at the smallest delay"``), the
    crossing frequency [rad/s], the margin ``delay_star - T`` and ratio ``delay_star / T``, and the two
    certificates at ``delay_star -/+ offset``: ``certified_below`` (only the 3 zero roots in ``Re s >= a/2``,
    argument principle) and ``certified_above`` (a Krawczyk box with ``Re s > 0``), with ``reason`` when one
    fails."""

    delay: float
    delay_star: float | None
    status: str
    searched_from: float
    searched_up_to: float
    grid_points: int
    crossing_frequency: float | None
    margin: float | None
    ratio: float | None
    offset: float
    abscissa_below: float | None
    abscissa_above: float | None
    certified_below: bool
    certified_above: bool
    reason: str | None

    @property
    def certified(self) -> bool:
        """Both sides certified in ball arithmetic."""
        return self.certified_below and self.certified_above

    def as_dict(self) -> dict:
        return {**as_json(self), "certified": self.certified}


def delay_margin(system: System, *, grid: int = DELAY_GRID, span: float = DELAY_SPAN, tol: float = DELAY_TOL,
                 offset: float = CERT_OFFSET, progress: Callable[[float], None] = lambda _f: None) -> DelayMargin:
    """The :class:`DelayMargin` of ``system`` at its own gains (see the module docstring)."""
    from scipy.optimize import brentq

    T = system.delay
    delays = np.geomspace(T / 32.0, span * T, grid)
    base: dict[str, Any] = dict(delay=T, searched_from=float(delays[0]), searched_up_to=float(delays[-1]),
                                grid_points=grid, offset=offset)
    prev = None
    for k, d in enumerate(delays):
        a = _abscissa(variant(system, delay=float(d)))
        progress(0.6 * (k + 1) / grid)
        if a >= 0:
            break
        prev = float(d)
    else:
        return DelayMargin(**base, delay_star=None, status="no crossing", crossing_frequency=None, margin=None,
                           ratio=None, abscissa_below=None, abscissa_above=None, certified_below=False,
                           certified_above=False, reason=f"stable at every scanned delay up to {delays[-1]:.4g} s")
    if prev is None:
        return DelayMargin(**base, delay_star=None, status="unstable at the smallest delay", crossing_frequency=None,
                           margin=None, ratio=None, abscissa_below=None, abscissa_above=a, certified_below=False,
                           certified_above=False, reason=f"unstable already at T = {delays[0]:.4g} s")
    star = float(brentq(lambda x: _abscissa(variant(system, delay=x)), prev, float(d), xtol=tol))
    lo, hi = max(prev, star - offset), star + offset
    s_lo, s_hi = variant(system, delay=lo), variant(system, delay=hi)
    r_lo, r_hi = rightmost_roots(s_lo, count=1), rightmost_roots(s_hi, count=1)
    reasons = []
    below = False
    if r_lo.abscissa < 0:
        c = ce.certify_synchronization(s_lo, r_lo.abscissa)
        below = bool(c["certified"])
        if not below:
            reasons.append(f"below: {c.get('reason') or 'the argument principle did not conclude'}")
    else:
        reasons.append(f"below: abscissa {r_lo.abscissa:.3g} >= 0 at T* - {offset:g}")
    progress(0.8)
    above = False
    if r_hi.abscissa > 0:
        blocks, _split = ce.synchronization_blocks(s_hi)
        box = ce.certify_root(blocks, complex(r_hi.roots[0]))
        above = bool(box.get("certified") and (box.get("re_lower") or 0.0) > 0)
        if not above:
            reasons.append("above: no Krawczyk box with Re s > 0")
    else:
        reasons.append(f"above: abscissa {r_hi.abscissa:.3g} <= 0 at T* + {offset:g}")
    progress(1.0)
    root = rightmost_roots(variant(system, delay=star), count=1).roots[0]
    return DelayMargin(**base, delay_star=star, status="crossing", crossing_frequency=abs(float(root.imag)),
                       margin=star - T, ratio=star / T, abscissa_below=float(r_lo.abscissa),
                       abscissa_above=float(r_hi.abscissa), certified_below=below, certified_above=above,
                       reason="; ".join(reasons) or None)


@dataclass(frozen=True)
class GainMargin:
    """How far ``K_D = c B`` can move along the user's shape (``shape``: ``"c |N_i| I"``, ``"c I"`` or
    ``"c x (your K_D)"``) at the user's delay: the user's ``c``, whether it is ``stable`` there, ``c_low`` (the
    smallest stable ``c`` connected to the user's on the scan; 0 when ``c = 0`` is stable) and ``c_high`` (the
    first unstable ``c`` above, None: stable up to ``searched_up_to``), and their ratios to the user's ``c``."""

    shape: str
    c: float
    stable: bool
    c_low: float | None
    c_high: float | None
    searched_up_to: float
    low_ratio: float | None
    high_ratio: float | None

    def as_dict(self) -> dict:
        return as_json(self)


def _shape(system: System) -> tuple[str, float, np.ndarray]:
    """The user's K_D as ``c B``: (shape, c, B)."""
    K = system.gains.K_D
    deg = system.network.degrees.astype(float)
    eye = np.eye(3)
    scale = max(1.0, float(np.abs(K).max()))
    if float(np.abs(K).max()) == 0.0:
        return "c |N_i| I", 0.0, deg[:, None, None] * eye
    for name, w in (("c |N_i| I", deg), ("c I", np.ones(system.n))):
        c = float(K[0, 0, 0] / w[0])
        if np.abs(K - (c * w)[:, None, None] * eye).max() <= 1e-12 * scale:
            return name, c, w[:, None, None] * eye
    return "c x (your K_D)", 1.0, np.array(K)


def gain_margin(system: System, *, grid: int = GAIN_GRID, span: float = GAIN_SPAN, tol: float = 1e-6,
                progress: Callable[[float], None] = lambda _f: None) -> GainMargin:
    """The :class:`GainMargin` of ``system`` (see the module docstring)."""
    from scipy.optimize import brentq

    shape, c0, B = _shape(system)

    def alpha(c: float) -> float:
        return _abscissa(variant(system, K_D=c * B))

    stable = alpha(c0) < 0
    top = span * max(c0, system.delay * system.gains.k_P, 1e-3)
    if not stable:
        progress(1.0)
        return GainMargin(shape=shape, c=c0, stable=False, c_low=None, c_high=None, searched_up_to=top,
                          low_ratio=None, high_ratio=None)
    c_low: float | None = 0.0
    if c0 > 0:
        lows = np.linspace(0.0, c0, grid)[:-1]
        al = [alpha(float(c)) for c in lows]
        bad = [k for k, a in enumerate(al) if a >= 0]
        if bad:
            k = bad[-1]
            nxt = float(lows[k + 1]) if k + 1 < len(lows) else c0
            c_low = float(brentq(alpha, float(lows[k]), nxt, xtol=tol))
    progress(0.5)
    c_high = None
    prev = c0
    for c in np.geomspace(max(c0, 1e-3), top, grid)[1:]:
        if alpha(float(c)) >= 0:
            c_high = float(brentq(alpha, prev, float(c), xtol=tol))
            break
        prev = float(c)
    progress(1.0)

    def ratio(x: float | None) -> float | None:
        return None if x is None or c0 <= 0 else x / c0

    return GainMargin(shape=shape, c=c0, stable=True, c_low=c_low, c_high=c_high, searched_up_to=top,
                      low_ratio=ratio(c_low), high_ratio=ratio(c_high))


@dataclass(frozen=True)
class ScenarioMargins:
    """The margins of the user's system at its gains: the spectral ``abscissa`` [1/s] (the scenario's stability
    evidence), ``decay_rate = -abscissa``, ``settling_time_2pct = 4 / |abscissa|`` [s] (None unless stable), the
    :class:`DelayMargin` and the :class:`GainMargin`."""

    abscissa: float
    locally_stable: bool
    decay_rate: float
    settling_time_2pct: float | None
    delay: DelayMargin
    gain: GainMargin

    def as_dict(self) -> dict:
        return {"abscissa": self.abscissa, "locally_stable": self.locally_stable, "decay_rate": self.decay_rate,
                "settling_time_2pct": self.settling_time_2pct, "delay": self.delay.as_dict(),
                "gain": self.gain.as_dict()}


def scenario_margins(system: System, abscissa: float, *,
                     progress: Callable[[float], None] = lambda _f: None) -> ScenarioMargins:
    """The :class:`ScenarioMargins` of ``system`` whose spectral abscissa at its delay is ``abscissa``."""
    stable = abscissa < 0
    dm = delay_margin(system, progress=lambda f: progress(0.7 * f))
    gm = gain_margin(system, progress=lambda f: progress(0.7 + 0.3 * f))
    return ScenarioMargins(abscissa=float(abscissa), locally_stable=bool(stable), decay_rate=-float(abscissa),
                           settling_time_2pct=4.0 / abs(abscissa) if stable else None, delay=dm, gain=gm)
