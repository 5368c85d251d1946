"""``attsync-verify stability``: local stability of synchronization, c_min and the stability chart."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence

from .._version import __version__
from ..analysis.stability_chart import DEFAULT_DELAYS
from ..core.system import System
from ..errors import ConfigError
from ..io import check_writable, dumps, write_atomic
from ..limits import clip
from ..sim.presets import Scenario
from ..sim.records import SCHEMA_VERSION
from ..sim.scenario import MIN_CHART_DELAY, load_scenario_file, resolve_scenario
from .common import add_scenario_source
from .progress import ProgressBar

NAME = "stability"
HELP = ("characteristic roots of the linearization about synchronization (c_min, a stability chart) or about "
        "an unsynchronized equilibrium (--equilibrium)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_source(p)
    p.add_argument("--delays", metavar="T1,T2,...", default=None,
                   help="chart delays in seconds, comma separated (default: the scenario file's [verify] delays, "
                        "else " + ",".join(f"{d:g}" for d in DEFAULT_DELAYS) + ")")
    p.add_argument("--equilibrium", metavar="twisted:Q[:AX,AY,AZ] | CASE.json",
                   help="analyse an unsynchronized equilibrium instead of synchronization: the twisted ring state "
                        "of winding Q about the axis (default e_z, in the frame of the inertias), or the final "
                        "state of a saved search case (polished to an exact equilibrium)")
    p.add_argument("--json", metavar="FILE", help="write the result as JSON")
    p.add_argument("--plot", metavar="FILE.svg", help="write the stability chart as SVG")


def parse_delays(text: str) -> list[float]:
    """``"0.1,0.5,1"`` -> ``[0.1, 0.5, 1.0]``: positive, finite, distinct, at most 24."""
    parts = [p.strip() for p in str(text).split(",")]
    if not parts or any(not p for p in parts):
        raise ConfigError(f"--delays must be comma-separated numbers, got {text!r}")
    out = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            raise ConfigError(f"--delays: {p!r} is not a number") from None
        if not math.isfinite(v) or v < MIN_CHART_DELAY:  # below 1 ms the chart's collocation is ill-conditioned
            raise ConfigError(f"--delays: every delay must be finite and at least {MIN_CHART_DELAY:g} s, got {clip(p)}")
        if v > 20:  # the collocation order is validated up to T = 16 s (thorough tests)
            raise ConfigError(f"--delays: {p!r} s is beyond the supported range (0, 20] s")
        out.append(v)
    if len(set(out)) != len(out):
        raise ConfigError(f"--delays: duplicate delay in {text!r}")
    if len(out) > 24:
        raise ConfigError(f"--delays: at most 24 delays, got {len(out)}")
    return sorted(out)


def stability_record(scenario: Scenario, delays: Sequence[float], *,
                     progress: Callable[[float], None] | None = None) -> dict:
    """The ``stability --json`` document: :func:`attsync_verify.report.stability_document.stability_record`
    (the API's too)."""
    from ..report.stability_document import stability_record as record

    return record(scenario, delays, progress=progress)


def resolve_equilibrium(spec: str, system: System) -> dict:
    """``{"R", "twisted", "source"}`` for ``--equilibrium`` (validated before any heavy work)."""
    from ..analysis.equilibria import parse_equilibrium, polish_equilibrium, ring_order, twist_of, twisted_state
    from ..ledger.evidence.cyclic import final_state
    from ..ledger.evidence.searches import case_system
    from .replay import load_case

    if str(spec).endswith(".json"):
        case = load_case(spec)
        if case.get("kind") != "search-case":
            raise ConfigError(f"--equilibrium {spec!r}: expected a search case (kind 'search-case'), got "
                              f"{case.get('kind')!r}")
        csys = case_system(case)
        if csys.n != system.n or csys.network.edge_labels() != system.network.edge_labels():
            raise ConfigError(f"--equilibrium {spec!r}: the case's graph {case.get('graph')!r} differs from the "
                              f"scenario's network {system.network.name!r}")
        pol = polish_equilibrium(final_state(case, csys), system.network)
        if not pol["converged"]:
            raise ConfigError(f"--equilibrium {spec!r}: the case's final state is not near an equilibrium "
                              f"(residual {pol['residual']:.3g} after polishing)")
        tw = twist_of(pol["R"], system.network)
        twisted = None if tw is None or tw["order"] != list(range(system.n)) else {"q": tw["q"], "axis": tw["axis"]}
        R = twisted_state(system.n, twisted["q"], twisted["axis"]) if twisted else pol["R"]
        return {"R": R, "twisted": twisted, "source": {"case": str(spec), "graph": case.get("graph"),
                                                       "polish_residual": pol["residual"],
                                                       "polish_distance": pol["distance"]}}
    eq = parse_equilibrium(spec)
    if ring_order(system.network) != list(range(system.n)):
        raise ConfigError(f"--equilibrium {spec!r} needs a ring network (ring:n), got {system.network.name!r}")
    if not 2 * eq["q"] < system.n:
        raise ConfigError(f"--equilibrium {spec!r}: the winding must satisfy 1 <= Q < n/2 = {system.n / 2:g}")
    return {"R": twisted_state(system.n, eq["q"], eq["axis"]), "twisted": {"q": eq["q"], "axis": eq["axis"]},
            "source": {"spec": spec}}


def equilibrium_record(scenario: Scenario, eq: dict) -> dict:
    """The ``stability --equilibrium --json`` document (plain data)."""
    from ..analysis.equilibrium_stability import equilibrium_spectrum

    out = equilibrium_spectrum(scenario.system, eq["R"], twisted=eq["twisted"], count=6, tol=1e-9)
    return {"schema_version": SCHEMA_VERSION, "version": __version__, "scenario": scenario.describe(),
            "equilibrium": {**eq["source"], "twisted": eq["twisted"], "R": eq["R"].tolist()}, **out,
            "locally_stable": out["verdict"] == "stable"}


def run(args: argparse.Namespace) -> int:
    # validate everything before any work
    delays = parse_delays(args.delays) if args.delays is not None else None
    scenario = resolve_scenario(preset_name=args.preset, config=args.config, overrides=None)
    if delays is None:  # precedence: default < the file's [verify] delays < --delays (what the scenario report charts)
        spec = load_scenario_file(args.config)[1] if args.config else None
        delays = list(spec.delays) if spec is not None and spec.delays is not None else list(DEFAULT_DELAYS)
    json_path = check_writable(args.json) if args.json else None
    plot_path = check_writable(args.plot, suffix=".svg") if args.plot else None
    if args.equilibrium is not None:
        if plot_path is not None:
            raise ConfigError("--plot draws the chart about synchronization; it cannot be combined with --equilibrium")
        rec = equilibrium_record(scenario, resolve_equilibrium(args.equilibrium, scenario.system))
        r0 = rec["rightmost_roots"][0] if rec["rightmost_roots"] else None
        root = "none" if r0 is None else f"{r0['re']:.6g} +/- {abs(r0['im']):.6g}i"
        z = rec["zero_roots"]
        print(f"{scenario.name} at {args.equilibrium}: spectral abscissa {rec['spectral_abscissa']:.6g} (rightmost "
              f"root {root}), {rec['verdict']}; {z['count']} zero roots excluded:")
        for r in z["reasons"]:
            print(f"  {r['count']}: {r['reason']}")
        print(f"  {rec['axis_note']}")
        if json_path is not None:
            write_atomic(json_path, dumps(rec))
            print(f"wrote {json_path}")
        return 0
    with ProgressBar(f"stability {scenario.name}") as bar:
        rec = stability_record(scenario, delays, progress=bar)
    r0 = rec["rightmost_roots"][0] if rec["rightmost_roots"] else None
    root = "none" if r0 is None else f"{r0['re']:.6g} +/- {abs(r0['im']):.6g}i"
    print(f"{scenario.name}: spectral abscissa {rec['spectral_abscissa']:.6g} (rightmost root {root}; "
          f"{rec['zero_roots']['count']} zero roots excluded), "
          f"locally {'stable' if rec['locally_stable'] else 'unstable'}")
    print(f"  at T = {scenario.system.delay:g}: c_min = {rec['c_min_degree_scaled']:.6g} (K_D,i = c |N_i| I), "
          f"{rec['c_min_uniform']:.6g} (K_D,i = c I); Theorem 1: c = {rec['theorem1_c']:.6g}")
    for r in rec["chart"]:
        print(f"  T = {r['delay']:<6g} c_min {r['c_min_degree_scaled']:<10.6g} omega {r['crossing_frequency']:<8.4g} "
              f"T k_P / c_min {r['ratio_degree_scaled']:<8.4g} c_min(uniform) {r['c_min_uniform']:.6g}")
    if json_path is not None:
        write_atomic(json_path, dumps(rec))
        print(f"wrote {json_path}")
    if plot_path is not None:
        from ..report.figures_stability import stability_chart_figure

        chart = {**rec["chart_grid"], "rows": rec["chart"], "markers": rec["markers"]}
        write_atomic(plot_path, stability_chart_figure(chart, title=f"{scenario.name}: local stability chart"))
        print(f"wrote {plot_path}")
    return 0
