"""The notebook API: verify your own system and look at the report in place.

``verify(scenario)`` runs what ``attsync-verify report --scenario FILE.toml`` runs and returns a
:class:`Report`, which renders itself in Jupyter (``_repr_html_``: the same page, in an isolated
frame) and saves the same files. The report machinery is imported inside the functions, so
``import attsync_verify`` stays light.

Typed results (issue 23), in python-control's shape: frozen dataclasses with numpy fields (complex roots as
complex, figure data raw: delays and gains, not their logarithms), ``.to_json()`` at the boundary and
``.plot(ax=None)`` that draws on a given matplotlib axis: :func:`stability` -> :class:`StabilityResult` (what
``attsync-verify stability --scenario FILE`` computes), :func:`margins` -> :class:`MarginsResult` (the verdict
box's delay and gain margins, decay rate, settling time), :func:`certify` -> :class:`CertifyResult`
(``attsync-verify certify --scenario FILE``), :func:`simulate` -> a Trajectory from a scenario's own start.
Each takes a scenario as :func:`verify` does: a TOML path (a missing file raises ``FileNotFoundError``), a
Scenario or a dict of its tables.
"""

from __future__ import annotations

import html
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .errors import ConfigError

if TYPE_CHECKING:
    from .ledger.verdict_box import VerdictBox

__all__ = ["verify", "Report", "StabilityResult", "MarginsResult", "CertifyResult", "resolve", "stability", "margins",
           "certify", "simulate"]


class Report:
    """A report document (``report.json``) with accessors for notebooks.

    Parameters
    ----------
    document : dict
        The document built by :func:`verify` (or read from a ``report.json``; see :meth:`load`).

    Attributes
    ----------
    document : dict
        The plain-JSON document (the same schema as ``attsync-verify report``).
    """

    def __init__(self, document: dict) -> None:
        from .report.render import validate_report

        validate_report(document)  # raises ConfigError naming the field; the document stays plain JSON
        self.document = document

    @classmethod
    def load(cls, path: str | os.PathLike) -> Report:
        """A report from its ``report.json`` (validated; ConfigError for foreign or malformed files)."""
        from .report.render import load_report

        return cls(load_report(Path(path)))

    @property
    def verdicts(self) -> dict[str, str]:
        """Claim id -> verdict, in ledger order."""
        return {c["claim"]: c["verdict"] for c in self.document["ledger"]["claims"]}

    @property
    def claims(self) -> list[dict]:
        """The ledger rows (verdict, message, samples, seed, worst margin, counterexample, details)."""
        return self.document["ledger"]["claims"]

    def section(self, section_id: str = "scenario") -> dict:
        """The content of a section (``values``, ``figures``, ``tables``, ...); KeyError if it did not run."""
        for s in self.document["sections"]:
            if s["id"] == section_id:
                if s["status"] != "ok":
                    raise KeyError(f"section {section_id!r} is {s['status']}: {s.get('error')}")
                return s["content"]
        raise KeyError(f"no section {section_id!r}; the report has {[s['id'] for s in self.document['sections']]}")

    @property
    def values(self) -> dict:
        """The scenario section's numbers by name (the page's prose is written over them)."""
        return self.section("scenario")["values"]

    def figure(self, figure_id: str, section_id: str = "scenario") -> dict:
        """The data of one figure by its id (``kind``, ``panels``/``series`` or ``x``, ``y``, ``z``)."""
        figs = self.section(section_id).get("figures", [])
        for f in figs:
            if f.get("id") == figure_id:
                return f
        raise KeyError(f"no figure {figure_id!r}; known: {[f.get('id') for f in figs]}")

    @property
    def verdict(self) -> VerdictBox:
        """The verdict box of a scenario report (:class:`~attsync_verify.ledger.verdict_box.VerdictBox`: will it
        synchronize, margins with units, certified or not and why); KeyError for the paper's report."""
        from .ledger.verdict_box import VerdictBox

        return VerdictBox.from_dict(self.values["verdict"])

    @property
    def exit_code(self) -> int:
        """0 when every check and section ran to completion, 1 when one crashed (as the command's)."""
        return int(self.document["header"]["exit_code"])

    def to_json(self, *, indent: int | None = None) -> str:
        """The document as JSON text (what ``report.json`` holds)."""
        from .io import dumps

        return dumps(self.document, indent=indent)

    def save(self, directory: str | os.PathLike) -> Path:
        """Write ``index.html``, ``report.json`` and the replayable ``cases/*.json`` into
        ``directory`` (created if missing), each atomically; returns the page's path."""
        from .report.render import write_site

        out = Path(directory)
        if out.exists() and not out.is_dir():
            raise ConfigError(f"{str(out)!r} exists and is not a directory")
        out.mkdir(parents=True, exist_ok=True)
        return write_site(self.document, out, report_json=True)

    def html(self) -> str:
        """The report page (one self-contained HTML document)."""
        from .report.render import render_html

        return render_html(self.document)

    def _repr_html_(self) -> str:
        # the same page, in a frame: its stylesheet styles <body> and <table>, which must not
        # restyle the notebook around it (srcdoc keeps it self-contained: no files, no network)
        return (f'<iframe srcdoc="{html.escape(self.html(), quote=True)}" '
                'style="width: 100%; height: 900px; border: 1px solid #d9dee3;" '
                f'title="{html.escape(self.document["header"].get("title", "attsync-verify report"))}"></iframe>')

    def __repr__(self) -> str:
        h = self.document["header"]
        counts = ", ".join(f"{k} {v}" for k, v in h["summary"].items() if v)
        return f"<Report {h.get('title', '')!r}: {counts}>"


def _resolve(scenario: Any) -> tuple:
    return resolve(scenario)


def verify(scenario: Any, level: str = "default", *, seed: int = 0, verify_table: dict | None = None,
           progress: bool = False) -> Report:
    """Verify one system: what ``attsync-verify report --scenario FILE.toml`` computes.

    Parameters
    ----------
    scenario : str, os.PathLike, Scenario or dict
        A scenario TOML file (``simulate``'s format plus an optional ``[verify]`` table), a
        resolved :class:`~attsync_verify.sim.presets.Scenario` (e.g. ``preset("paper-sim2")``), or
        the same tables as a dict.
    level : str
        Budget level recorded in the report (``quick``, ``default`` (the CLI's default too) or
        ``thorough``); the work is set by the ``[verify]`` table, so every level gives the same verdicts.
    seed : int
        Seed of the random starts.
    verify_table : dict, optional
        A ``[verify]`` table replacing the scenario's (``delays``, ``starts``, ``distribution``,
        ``cone_deg``).
    progress : bool
        Draw the status line on stderr.

    Returns
    -------
    Report

    Raises
    ------
    ConfigError (and the other package errors)
        For a bad scenario, before any work.

    Examples
    --------
    A whole verification (skipped as a doctest: it simulates; tests/test_api.py runs it):

    >>> import attsync_verify as av
    >>> r = av.verify({"network": {"topology": "path:3"}, "delay": {"T": 0.5},
    ...                "integration": {"dt": 0.05, "t_end": 40},
    ...                "verify": {"delays": [0.5], "starts": 2}})  # doctest: +SKIP
    >>> for claim, verdict in r.verdicts.items():  # doctest: +SKIP
    ...     print(claim, verdict)
    scenario.local_stability proved
    scenario.theorem1 holds-on-samples
    scenario.W_nonincreasing holds-on-samples
    scenario.certificate holds-on-samples
    >>> r.values["stability"]["locally_stable"]  # doctest: +SKIP
    True
    """
    from .ledger.evidence.scenario import ScenarioInput, validate_for_report
    from .report.assemble import build_scenario_report
    from .report.config import resolve_config
    from .sim.scenario import verify_spec_from_dict

    sc, spec, path, text = _resolve(scenario)
    if verify_table is not None:
        spec = verify_spec_from_dict(verify_table)
    cfg = resolve_config(level=level, seed=seed, jobs=1)
    spec = spec.at_level(cfg.level)  # [verify] starts from the level unless the table sets it
    validate_for_report(sc, spec)
    doc = build_scenario_report(cfg, ScenarioInput.build(sc, spec, path=path, text=text), progress=progress)
    return Report(doc)


# ----------------------------------------------------------------------------- typed results (issue 23)

def resolve(scenario: Any) -> tuple:
    """(Scenario, VerifySpec, path, text) from a path, a Scenario or a dict (validated); a path that does not
    exist raises FileNotFoundError."""
    from .sim.presets import Scenario
    from .sim.scenario import VerifySpec, load_scenario_file, scenario_from_dict, verify_spec_from_dict

    if isinstance(scenario, (str, os.PathLike)):
        p = Path(scenario)
        if not p.is_file():
            raise FileNotFoundError(f"no scenario file {str(p)!r}")
        sc, spec = load_scenario_file(p)
        return sc, spec, str(scenario), p.read_text(encoding="utf-8")
    if isinstance(scenario, Scenario):
        return scenario, VerifySpec(), None, None
    if isinstance(scenario, dict):
        return scenario_from_dict(scenario, name=str(scenario.get("name", "scenario"))), \
            verify_spec_from_dict(scenario.get("verify")), None, None
    raise ConfigError(f"scenario must be a path to a TOML file, a Scenario or a dict, got {type(scenario).__name__}")


def _axis(ax: Any) -> Any:
    if ax is not None:
        return ax
    from .report.figures import new_figure

    return new_figure(figsize=(7.0, 4.6)).subplots()


@dataclass(frozen=True, eq=False)
class StabilityResult:
    """The linearization about synchronization at the scenario's delay and its stability chart.

    Attributes
    ----------
    name : str
    delay : float [s]
    spectral_abscissa : float [1/s]
        the largest real part of the non-zero roots (negative: locally stable).
    roots : ndarray of complex, shape (R,)
        the rightmost roots (Newton-refined, Im >= 0), by decreasing real part; ``multiplicity`` (R,).
    zero_roots : int
        the roots at 0 excluded (3: the common rotation).
    locally_stable : bool
    c_min_degree, c_min_uniform, theorem1_c : float
        the smallest locally stabilizing ``c`` for ``K_D,i = c |N_i| I`` and ``c I``, and Theorem 1's ``T k_P``.
    K_D_c : float or None
        the scenario's own ``c`` (``K_D,i = c |N_i| I``), None when its ``K_D`` has another shape.
    delays : ndarray, shape (D,) [s]; c_values : ndarray, shape (C,)
        the chart's grid; ``abscissa`` (C, D) [1/s]; ``c_min`` and ``theorem1`` (D,) per delay.
    record : dict
        the ``attsync-verify stability --json`` document (what :meth:`to_json` writes).
    """

    name: str
    delay: float
    spectral_abscissa: float
    roots: NDArray[np.complex128]
    multiplicity: NDArray[np.int64]
    zero_roots: int
    locally_stable: bool
    c_min_degree: float
    c_min_uniform: float
    theorem1_c: float
    K_D_c: float | None
    delays: NDArray[np.float64]
    c_values: NDArray[np.float64]
    abscissa: NDArray[np.float64]
    c_min: NDArray[np.float64]
    theorem1: NDArray[np.float64]
    record: dict = field(repr=False)

    def to_json(self, *, indent: int | None = None) -> str:
        from .io import dumps

        return dumps(self.record, indent=indent)

    def plot(self, ax: Any = None, *, delay_margin: float | None = None) -> Any:
        """The chart on ``ax`` (a new figure's when None): true log axes, a diverging colormap centred on a
        zero abscissa with the boundary drawn, the scenario's own gain point and, given, its delay margin."""
        from .report.figures_stability import draw_stability_chart

        rec = self.record
        chart = {**rec["chart_grid"], "rows": rec["chart"], "markers": rec["markers"]}
        point = None if self.K_D_c is None else (self.delay, self.K_D_c)
        return draw_stability_chart(_axis(ax), chart, point=point, delay_margin=delay_margin)


def _scale(K_D: np.ndarray, deg: np.ndarray) -> float | None:
    c = float(K_D[0, 0, 0] / deg[0])
    target = (c * deg)[:, None, None] * np.eye(3)
    return c if np.abs(K_D - target).max() <= 1e-12 * max(1.0, float(np.abs(K_D).max())) else None


def stability(scenario: Any, *, delays: Any = None) -> StabilityResult:
    """The local stability of synchronization of ``scenario`` and its chart over ``delays`` (default: the file's
    ``[verify] delays``, else the ``stability`` command's), the numbers of ``attsync-verify stability``."""
    from .analysis.stability_chart import DEFAULT_DELAYS

    sc, spec, _path, _text = resolve(scenario)
    ds = list(delays) if delays is not None else list(spec.delays) if spec.delays is not None else list(DEFAULT_DELAYS)
    from .report.stability_document import stability_record

    rec = stability_record(sc, ds)
    grid = rec["chart_grid"]
    roots = np.array([complex(r["re"], r["im"]) for r in rec["rightmost_roots"]], dtype=np.complex128)
    system = sc.system
    return StabilityResult(
        name=sc.name, delay=system.delay, spectral_abscissa=float(rec["spectral_abscissa"]), roots=roots,
        multiplicity=np.array([int(r["multiplicity"]) for r in rec["rightmost_roots"]], dtype=np.int64),
        zero_roots=int(rec["zero_roots"]["count"]), locally_stable=bool(rec["locally_stable"]),
        c_min_degree=float(rec["c_min_degree_scaled"]), c_min_uniform=float(rec["c_min_uniform"]),
        theorem1_c=float(rec["theorem1_c"]), K_D_c=_scale(system.gains.K_D, system.network.degrees.astype(float)),
        delays=np.asarray(grid["delays"], dtype=float), c_values=np.asarray(grid["c_values"], dtype=float),
        abscissa=np.asarray(grid["abscissa"], dtype=float),
        c_min=np.array([r["c_min_degree_scaled"] for r in rec["chart"]], dtype=float),
        theorem1=np.array([r["theorem1_c"] for r in rec["chart"]], dtype=float), record=rec)


@dataclass(frozen=True, eq=False)
class MarginsResult:
    """The margins of the scenario's own gains (:mod:`attsync_verify.ledger.evidence.scenario_margins`).

    Attributes
    ----------
    abscissa, decay_rate : float [1/s]; settling_time_2pct : float or None [s] (4 / |abscissa|)
    delay_star : float or None [s]
        the delay margin (stable for T < T*), None when no crossing was found on the scan (``delay_status``).
    delay_certified : bool
        both sides of T* certified in ball arithmetic.
    gain_shape : str; c : float; c_low, c_high : float or None
        ``K_D = c B`` along the user's shape, and the range of ``c`` that keeps local stability.
    """

    name: str
    delay: float
    abscissa: float
    decay_rate: float
    settling_time_2pct: float | None
    delay_star: float | None
    delay_status: str
    delay_certified: bool
    crossing_frequency: float | None
    gain_shape: str
    c: float
    c_low: float | None
    c_high: float | None
    record: dict = field(repr=False)

    def to_json(self, *, indent: int | None = None) -> str:
        from .io import dumps

        return dumps(self.record, indent=indent)

    def plot(self, ax: Any = None) -> Any:
        """The delay margin on a delay axis: the user's T, T* and the stable range (a bar)."""
        ax = _axis(ax)
        top = self.delay_star if self.delay_star is not None else self.record["delay"]["searched_up_to"]
        ax.barh([0], [top], color="#1b5e20" if self.delay_certified else "#b26a00", alpha=0.35,
                label="stable delays" + ("" if self.delay_star is not None else " (scan's end, no crossing)"))
        ax.axvline(self.delay, color="k", lw=1.5, label=f"your T = {self.delay:g} s")
        if self.delay_star is not None:
            ax.axvline(self.delay_star, color="#b3261e", lw=1.5, ls="--", label=f"T* = {self.delay_star:.4g} s")
        ax.set_xlabel("delay T [s]")
        ax.set_yticks([])
        ax.legend(fontsize=8)
        return ax


def margins(scenario: Any) -> MarginsResult:
    """The delay margin, gain margins, decay rate and settling time of ``scenario``'s own gains."""
    from .analysis.stability import spectral_abscissa
    from .ledger.evidence.scenario_margins import scenario_margins

    sc, _spec, _path, _text = resolve(scenario)
    m = scenario_margins(sc.system, spectral_abscissa(sc.system))
    return MarginsResult(name=sc.name, delay=sc.system.delay, abscissa=m.abscissa, decay_rate=m.decay_rate,
                         settling_time_2pct=m.settling_time_2pct, delay_star=m.delay.delay_star,
                         delay_status=m.delay.status, delay_certified=m.delay.certified,
                         crossing_frequency=m.delay.crossing_frequency, gain_shape=m.gain.shape, c=m.gain.c,
                         c_low=m.gain.c_low, c_high=m.gain.c_high, record=m.as_dict())


@dataclass(frozen=True, eq=False)
class CertifyResult:
    """The a-priori certificates of the scenario's initial condition (docs/certificates.md).

    Attributes
    ----------
    W0 : float
        the corrected functional at t = 0.
    certified : bool; reason : str
    names : tuple of str; thresholds : ndarray (K,) (nan where a certificate has none); certified_each : ndarray of
        bool (K,)
    cone_deg : float or None
        the largest certified cone of rest-history starts [deg].
    record : dict
        the ``attsync-verify certify --json`` fields.
    """

    name: str
    W0: float
    certified: bool
    reason: str
    names: tuple[str, ...]
    thresholds: NDArray[np.float64]
    certified_each: NDArray[np.bool_]
    cone_deg: float | None
    record: dict = field(repr=False)

    def to_json(self, *, indent: int | None = None) -> str:
        from .io import dumps

        return dumps(self.record, indent=indent)

    def plot(self, ax: Any = None) -> Any:
        """W(0) against each certificate's threshold (certified where W(0) is below it)."""
        ax = _axis(ax)
        y = np.arange(len(self.names))
        ax.barh(y, np.nan_to_num(self.thresholds), color=["#1b5e20" if c else "#6b7680" for c in self.certified_each])
        ax.axvline(self.W0, color="#b3261e", lw=1.5, label=f"W(0) = {self.W0:.4g}")
        ax.set_yticks(y, self.names)
        ax.set_xlabel("threshold on W(0) [J] (W in the units of k_P: N m)")
        ax.legend(fontsize=8)
        return ax


def certify(scenario: Any, *, w_max: float | None = None) -> CertifyResult:
    """The a-priori certificates of ``scenario``'s initial condition (``attsync-verify certify``)."""
    from .analysis.certificates import certify as certify_

    sc, _spec, _path, _text = resolve(scenario)
    c = certify_(sc.system, sc.R0, sc.w0, sc.history, w_max=w_max)
    rec = c.as_dict()
    entries = rec["certificates"]
    cone = rec.get("largest_certified_cone_deg")
    return CertifyResult(name=sc.name, W0=float(rec["W0"]), certified=bool(rec["certified"]), reason=str(rec["reason"]),
                         names=tuple(e["name"] for e in entries),
                         thresholds=np.array([np.nan if e["threshold"] is None else e["threshold"] for e in entries],
                                             dtype=float),
                         certified_each=np.array([bool(e["certified"]) for e in entries]),
                         cone_deg=None if cone is None else float(cone), record=rec)


def simulate(scenario: Any, R0: Any = None, w0: Any = None, *, history: Any = None, dt: float | None = None,
             t_end: float | None = None, sample_dt: float | None = None, error_estimate: bool = False,
             progress: Any = None, backend: str = "auto", threads: int | None = None,
             memory_limit: int | float | str | None = None) -> Any:
    """Simulate a scenario from its own start, or a system from a given one.

    ``simulate(scenario)``: the scenario's system from its ``R0``, ``w0`` and history at its ``dt``, ``t_end``
    and ``sample_dt`` (each overridable; a step beyond RK4's stability limit is refused first, ConfigError
    naming the ``dt <=`` bound). ``simulate(system, R0, w0, ...)``: exactly
    :func:`attsync_verify.sim.simulate.simulate` (defaults ``dt = 0.01``, ``t_end = 80``, rest history).

    Returns
    -------
    Trajectory
    """
    from .analysis.step_limit import check_step
    from .core.system import System
    from .sim.simulate import simulate as simulate_

    common = dict(error_estimate=error_estimate, progress=progress, backend=backend, threads=threads,
                  memory_limit=memory_limit)
    if isinstance(scenario, System) or (isinstance(scenario, (list, tuple)) and scenario
                                        and isinstance(scenario[0], System)):
        if R0 is None or w0 is None:
            raise ConfigError("simulate(system, R0, w0): a system needs R0 and w0 (or pass a Scenario or a file)")
        return simulate_(scenario, R0, w0, history="rest" if history is None else history,
                         dt=0.01 if dt is None else dt, t_end=80.0 if t_end is None else t_end, sample_dt=sample_dt,
                         **common)
    if R0 is not None or w0 is not None:
        raise ConfigError("simulate(scenario): a scenario brings its own R0 and w0")
    sc, _spec, _path, _text = resolve(scenario)
    step = sc.dt if dt is None else float(dt)
    check_step(sc.system, step, field="dt")
    return simulate_(sc.system, sc.R0, sc.w0, history=sc.history if history is None else history, dt=step,
                     t_end=sc.t_end if t_end is None else t_end,
                     sample_dt=sample_dt if sample_dt is not None else sc.sample_dt if dt is None else None, **common)
