"""The ``attsync-verify stability --json`` document as dataclasses: what its JSON Schema is generated from
(:func:`attsync_verify.report.json_schema.stability_schema`). The document itself is built by
:func:`stability_record` (``analysis.stability_chart.stability_summary`` plus the scenario); these classes
describe it, field by field, for the schema and its test."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["stability_record", "StabilityRoot",
           "StabilityZeroRoots", "StabilityConvergence", "StabilityChartRow", "StabilityChartGrid",
           "StabilityMarker", "StabilityDocument"]


@dataclass(frozen=True)
class StabilityRoot:
    """A rightmost characteristic root [1/s]: Newton-refined ``re`` + i ``im`` (``im >= 0``), the collocation
    estimate, the relative smallest singular value of Delta there and the multiplicity."""

    re: float
    im: float
    collocation_re: float
    collocation_im: float
    sigma_min: float
    multiplicity: int


@dataclass(frozen=True)
class StabilityZeroRoots:
    """The roots at 0 excluded from the abscissa (3: the common rotation) and their analytic check."""

    count: int
    nullity_of_Delta0: int | None
    algebraically_simple: bool | None
    expected: int
    meaning: str


@dataclass(frozen=True)
class StabilityConvergence:
    """The collocation order and the largest root change at the check order."""

    order: int
    order_check: int
    max_root_change: float | None


@dataclass(frozen=True)
class StabilityChartRow:
    """One chart delay [s]: Theorem 1's gain and c_min in both scalings, crossing frequencies [rad/s], ratios, the
    abscissa [1/s] at Theorem 1's gain and at K_D = 0, the zero roots there and whether c_min was confirmed."""

    delay: float
    theorem1_c: float
    theorem1_c_uniform: float
    c_min_degree_scaled: float | None
    crossing_frequency: float | None
    c_min_uniform: float | None
    crossing_frequency_uniform: float | None
    ratio_degree_scaled: float | None
    ratio_uniform: float | None
    stable_set_is_interval: bool
    abscissa_theorem1: float
    abscissa_kd0: float
    zero_roots_theorem1: int
    zero_roots_simple: bool
    c_min_confirmed: bool


@dataclass(frozen=True)
class StabilityChartGrid:
    """The chart's grid: delays [s], gain scales c (K_D,i = c |N_i| I, raw: not log10), and the abscissa [1/s],
    one row per c value."""

    delays: tuple[float, ...]
    c_values: tuple[float, ...]
    abscissa: tuple[tuple[float | None, ...], ...]


@dataclass(frozen=True)
class StabilityMarker:
    """A nonlinear run started 1e-3 from synchronization at (delay, c): its verdict and whether it agrees with
    the linear prediction."""

    delay: float
    c: float
    abscissa: float
    verdict: str
    sync_error_ratio: float | None
    predicted_ratio: float | None
    t_end: float
    dt: float
    decisive: bool
    agrees: bool


@dataclass(frozen=True)
class StabilityDocument:
    """The ``attsync-verify stability --json`` document (about synchronization)."""

    schema_version: int
    version: str
    scenario: Mapping
    spectral_abscissa: float
    rightmost_roots: tuple[StabilityRoot, ...]
    zero_roots: StabilityZeroRoots
    collocation_order: int
    newton_converged: bool
    convergence: StabilityConvergence
    c_min_degree_scaled: float | None
    crossing_frequency: float | None
    c_min_uniform: float | None
    crossing_frequency_uniform: float | None
    theorem1_c: float
    locally_stable: bool
    chart: tuple[StabilityChartRow, ...]
    chart_grid: StabilityChartGrid
    markers: tuple[StabilityMarker, ...]


def stability_record(scenario: Any, delays: Any, *, progress: Any = None) -> dict:
    """The ``stability --json`` document (plain data) of a resolved Scenario: ``stability_summary`` plus the
    scenario; the one composition behind the command and :func:`attsync_verify.api.stability`."""
    from .._version import __version__
    from ..analysis.stability_chart import stability_summary
    from ..sim.records import SCHEMA_VERSION

    return {"schema_version": SCHEMA_VERSION, "version": __version__, "scenario": scenario.describe(),
            **stability_summary(scenario.system, delays, progress=progress)}
