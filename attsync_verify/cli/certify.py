"""``attsync-verify certify``: the a-priori bounds on synchronization of a scenario's initial condition.

Prints W(0) (with its terms), the W rule, every a-priori bound's threshold, verdict and margin, and the
largest certified cone; ``--json FILE`` writes the same as JSON (keys ``W0``, ``certificates`` (a list of
``{name, threshold, certified, margin, ...}``), ``certified``, ``largest_certified_cone_deg``, plus the
terms, the rule, the graph quantities and the scenario). Exit 0 whatever the verdict; bad input exit 2.
See docs/certificates.md and :mod:`attsync_verify.analysis.certificates`.
"""

from __future__ import annotations

import argparse
import math

from .._version import __version__
from ..analysis.certificates import Certification, certify
from ..errors import ConfigError
from ..io import check_writable, dumps, write_atomic
from ..sim.records import SCHEMA_VERSION
from ..sim.scenario import Scenario, resolve_scenario
from .common import add_scenario_source

NAME = "certify"
HELP = "a-priori synchronization certificates from W(0): thresholds, verdicts, margins, largest certified cone"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``certify``.

    Parameters
    ----------
    p : argparse.ArgumentParser

    Returns
    -------
    None

    Examples
    --------
    >>> parser = argparse.ArgumentParser()
    >>> add_arguments(parser)
    >>> parser.parse_args(["--preset", "paper-sim2", "--w-max", "0.1"]).w_max
    0.1
    """
    add_scenario_source(p)
    p.add_argument("--w-max", type=float, metavar="RAD_S", default=None,
                   help="bound on the angular speeds norm(w_i) in rad/s of the largest certified cone (default: the "
                        "scenario's largest norm(w_i(0)))")
    p.add_argument("--json", metavar="FILE", help="write the result as JSON")


def certify_record(scenario: Scenario, *, w_max: float | None = None) -> dict:
    """The ``certify --json`` document (plain data) for a resolved scenario.

    Parameters
    ----------
    scenario : Scenario
    w_max : float, optional

    Returns
    -------
    dict

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> rec = certify_record(preset("paper-sim2"))
    >>> round(rec["W0"], 2), rec["certified"], round(rec["largest_certified_cone_deg"], 3)
    (93.26, False, 26.565)
    """
    return _record(scenario, certify(scenario.system, scenario.R0, scenario.w0, scenario.history, w_max=w_max))


def _record(scenario: Scenario, c: Certification) -> dict:
    return {"schema_version": SCHEMA_VERSION, "version": __version__, "scenario": scenario.describe(), **c.as_dict()}


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.6g}"


def run(args: argparse.Namespace) -> int:
    """Print (and with ``--json`` write) the a-priori bounds of one scenario; 0 whatever the verdict.

    Parameters
    ----------
    args : argparse.Namespace
        from :func:`add_arguments`.

    Returns
    -------
    int
        the exit code (0; bad input raises a package error, exit 2 in :func:`attsync_verify.cli.main`).

    Examples
    --------
    >>> from attsync_verify.cli import main
    >>> main(["certify", "--preset", "paper-sim2"])  # doctest: +ELLIPSIS
    paper-sim2: W(0) = 93.2579 ...
    certified: false (W(0) is not below any certificate's threshold)
    largest certified cone: 26.5651 deg ...
    0
    """
    # validate everything before any work
    if args.w_max is not None and not (math.isfinite(args.w_max) and args.w_max >= 0):
        raise ConfigError(f"--w-max must be a non-negative finite number, got {args.w_max!r}")
    scenario = resolve_scenario(preset_name=args.preset, config=args.config, overrides=None)
    json_path = check_writable(args.json) if args.json else None
    c = certify(scenario.system, scenario.R0, scenario.w0, scenario.history, w_max=args.w_max)
    W = c.W
    print(f"{scenario.name}: W(0) = {W.W0:.6g} (V(0) = {W.V0:.6g}: kinetic {W.kinetic:.6g}, potential "
          f"{W.potential:.6g}, delay {W.delay_term:.6g}; history term {W.history_term:.6g}; "
          f"{scenario.history} history, {W.integrals.method}, error <= {W.error:.1e})")
    rule = c.rule
    words = "k_P T |N_i| I" if scenario.system.uniform_delay else "(k_P/2) sum_j (T_ij + T_ji) I"
    print(f"  W rule K_D,i + P_i >= {words}: {rule.status} (least margin {rule.least_margin:.6g} at body "
          f"{rule.worst_body})")
    for e in c.entries:
        verdict = "certified" if e.certified else "not certified"
        why = f" ({e.reason})" if e.reason and not e.certified else ""
        print(f"  {e.name:<12} threshold {_num(e.threshold):<10} {verdict:<14} margin {_num(e.margin)}{why}")
    print(f"certified: {'true' if c.certified else 'false'}" + (f" ({c.reason})" if c.reason else ""))
    cone = c.cone
    a = cone.alpha_deg
    print(f"largest certified cone: {'none' if a is None else f'{a:.6g} deg'} (rest history, |w_i| <= "
          f"{cone.w_max:g} rad/s, by {cone.bound}; the worst-case W(0) over the cone is "
          f"{'attained' if cone.exact else 'bounded, not attained'} on this graph)"
          + (f"; {cone.reason}" if cone.reason else ""))
    if json_path is not None:
        write_atomic(json_path, dumps(_record(scenario, c)))
        print(f"wrote {json_path}")
    return 0
