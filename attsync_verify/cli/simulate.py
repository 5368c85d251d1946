"""``attsync-verify simulate``: one scenario, JSON and an SVG plot like the paper's Figs. 2-5."""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np

from ..analysis.step_limit import check_step
from ..core import so3
from ..errors import ConfigError, StiffnessWarning
from ..io import check_writable, dumps, output_kind, write_atomic
from ..limits import check_run_time
from ..sim.presets import Scenario
from ..sim.records import record_bytes, simulation_record
from ..sim.resources import check_memory, format_bytes, remedy_for, simulation_bytes
from ..sim.scenario import resolve_scenario
from ..sim.simulate import simulate, step_counts
from .common import add_memory_limit, add_scenario_source
from .progress import ProgressBar

NAME = "simulate"
HELP = "simulate one scenario of the delayed closed loop (1), (2), (6)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_source(p)
    p.add_argument("--t-end", type=float, metavar="S", help="final time [s]")
    p.add_argument("--dt", type=float, metavar="S", help="integration step [s]; must divide the delay")
    p.add_argument("--sample-dt", type=float, metavar="S", help="sampling interval [s], a multiple of dt")
    p.add_argument("--json", metavar="FILE", help="write the result as JSON")
    p.add_argument("--plot", metavar="FILE.svg", help="write an SVG of skew_vee(R_i) over time")
    p.add_argument("--error-estimate", action="store_true", help="rerun at dt/2 and report an error estimate")
    p.add_argument("--functional", action="store_true",
                   help="add V (13), V_terms, dVdt (16), W per sample to the JSON; with --plot also "
                        "FILE-functional.svg")
    add_memory_limit(p)


def _overrides(args: argparse.Namespace) -> dict[str, float]:
    out: dict[str, float] = {}
    for key, val in (("dt", args.dt), ("t_end", args.t_end), ("sample_dt", args.sample_dt)):
        if val is not None:
            out[key] = val
    return out


def preflight(scenario: Scenario, *, error_estimate: bool, functional: bool, json: bool,
              memory_limit: int | float | str | None) -> float:
    """Refuse (MemoryLimitError, one line) a scenario whose run, record and analysis would not fit.

    Returns the estimated peak in bytes: the run (:func:`~attsync_verify.sim.resources.simulation_bytes`),
    the record and Theorem 2 object (:func:`~attsync_verify.sim.records.record_bytes`) and, with
    ``functional``, the dense rerun at ``sample_dt = dt`` and its series
    (:func:`~attsync_verify.analysis.functional.functional_bytes`).
    """
    system = scenario.system
    if functional and system.link_delays is not None:  # before any work: what the per-link series can take
        from ..analysis.functional_per_link import check_per_link_series

        check_per_link_series(system, scenario.dt, scenario.history)
    n, E = system.n, system.network.n_edges
    m, N, _, S = step_counts(system.delay, scenario.dt, scenario.t_end, scenario.sample_dt)
    tab = 0 if scenario.history == "rest" else 1
    parts = simulation_bytes(n=n, runs=1, samples=S, m=m, tabulated=tab, error_estimate=error_estimate)
    need = parts["total"] + record_bytes(n=n, edges=E, samples=S, json=json)
    size = (f"{S} samples x {n} bodies: {format_bytes(parts['outputs'])}; delay buffers of {2 * m + 4} half-steps: "
            f"{format_bytes(parts['state'])}")
    if functional:
        from ..analysis.functional import functional_bytes

        need += simulation_bytes(n=n, runs=1, samples=N + 1, m=m, tabulated=tab)["total"]
        need += functional_bytes(n=n, edges=E, samples=N + 1)
        size += f"; --functional: a dense rerun of {N + 1} samples"
    check_memory(need, memory_limit, what=f"simulate {scenario.name} (n = {n})", size=size, remedy=remedy_for(parts))
    # the run time: the run, the dt/2 rerun of --error-estimate (2x the steps), the dense rerun of --functional
    check_run_time(n * N * (1 + 2 * error_estimate + functional), what=f"simulate {scenario.name} (n = {n}, {N} steps)",
                   allow_long=True if scenario.allow_long else None)  # the file's allow_long, else --yes
    return need


def run(args: argparse.Namespace) -> int:
    # validate everything before any work
    scenario = resolve_scenario(preset_name=args.preset, config=args.config, overrides=_overrides(args))
    check_step(scenario.system, scenario.dt)  # before any run: a step RK4 cannot take is bad input
    json_path = check_writable(args.json) if args.json else None
    plot_path = check_writable(args.plot, suffix=".svg") if args.plot else None
    if plot_path is not None and args.functional and output_kind(plot_path) in ("stdout", "stream"):
        raise ConfigError("--functional with --plot writes a second figure next to the first: give --plot a file path")
    preflight(scenario, error_estimate=args.error_estimate, functional=args.functional, json=json_path is not None,
              memory_limit=args.memory_limit)
    with ProgressBar(f"simulate {scenario.name}") as bar, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StiffnessWarning)
        traj = simulate(scenario.system, scenario.R0, scenario.w0, history=scenario.history, dt=scenario.dt,
                        t_end=scenario.t_end, sample_dt=scenario.sample_dt, error_estimate=args.error_estimate,
                        progress=bar, memory_limit=args.memory_limit)
    for w in caught:
        print(f"attsync-verify: warning: {w.message}", file=sys.stderr)
    rec = simulation_record(scenario, traj)
    from ..analysis.theorem2 import simulate_json_object

    rec["theorem2"] = simulate_json_object(traj)  # Theorem 2's assumption and the sync verdict (theorem2.py)
    if args.functional and scenario.system.link_delays is not None:
        from ..analysis.functional_per_link import per_link_functional_record

        rec.update(per_link_functional_record(scenario, rec["t"]))  # one window per ordered pair
    elif args.functional:
        from ..analysis.functional import functional_record

        rec.update(functional_record(scenario, rec["t"]))  # a dense rerun (sample_dt = dt); functional.py
    fin = rec["final"]
    line = (f"{scenario.name}: status {rec['status']}, t = {fin['t']:g} s, sync error {fin['sync_error']:.3e}, "
            f"max edge angle {fin['max_edge_angle_deg']:.3g} deg, max |w| {fin['max_omega']:.3e} rad/s, "
            f"orthogonality error {rec['orthogonality_error']:.1e}")
    if rec["error_estimate"] is not None:
        line += f", error estimate (sync error) {rec['error_estimate']['sync_error']:.1e}"
    print(line)
    if json_path is not None:
        write_atomic(json_path, dumps(rec))
        print(f"wrote {json_path}")
    if plot_path is not None:
        from ..report.figures import attitude_figure

        svg = attitude_figure(rec["t"], np.asarray(so3.skew_vee(traj.R)), rec["sync_error"],
                              title=f"{scenario.name}: skew_vee(R_i)")
        write_atomic(plot_path, svg)
        print(f"wrote {plot_path}")
        if args.functional:
            from ..report.figures_functional import functional_figure

            fpath = plot_path.with_name(plot_path.stem + "-functional.svg")
            write_atomic(fpath, functional_figure(rec["t"], rec["V"], rec["V_terms"], rec["dVdt"], rec["dV_terms"],
                                                  rec["W"], rec["dWdt"], title=f"{scenario.name}: V, dV/dt, W"))
            print(f"wrote {fpath}")
    return 0
