"""``attsync-verify simulate``: one scenario, JSON and an SVG plot like the paper's Figs. 2-5."""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np

from ..core import so3
from ..sim.scenario import resolve_scenario
from ..io import check_writable, dumps, write_atomic
from .common import add_scenario_source
from .progress import ProgressBar
from ..sim.records import simulation_record
from ..errors import StiffnessWarning
from ..sim.simulate import simulate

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
                   help="add V (13), V_terms, dVdt (16), W per sample to the JSON; with --plot also FILE-functional.svg")


def _overrides(args) -> dict:
    out = {}
    for key, val in (("dt", args.dt), ("t_end", args.t_end), ("sample_dt", args.sample_dt)):
        if val is not None:
            out[key] = val
    return out


def run(args) -> int:
    # validate everything before any work
    scenario = resolve_scenario(preset_name=args.preset, config=args.config, overrides=_overrides(args))
    json_path = check_writable(args.json) if args.json else None
    plot_path = check_writable(args.plot, suffix=".svg") if args.plot else None
    with ProgressBar(f"simulate {scenario.name}") as bar, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StiffnessWarning)
        traj = simulate(scenario.system, scenario.R0, scenario.w0, history=scenario.history, dt=scenario.dt,
                        t_end=scenario.t_end, sample_dt=scenario.sample_dt, error_estimate=args.error_estimate,
                        progress=bar)
    for w in caught:
        print(f"attsync-verify: warning: {w.message}", file=sys.stderr)
    rec = simulation_record(scenario, traj)
    from ..analysis.theorem2 import simulate_json_object

    rec["theorem2"] = simulate_json_object(traj)  # Theorem 2's assumption and the sync verdict (theorem2.py)
    if args.functional:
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
