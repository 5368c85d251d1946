"""The paper's conclusion (Sec. 5) and the standing assumption on ``K_D,i`` against simulation 1.

* ``conclusion.stable`` (paper): "if the dissipation gain satisfies some inequality, the closed-loop
  networked system is stable". Read as: with ``K_D,i = T k_P |N_i| I`` synchronization is stable.
  Checked (a) LOCALLY: every non-zero characteristic root of the linearization about synchronization
  has ``Re s < 0`` (paper's gains, paper's tree, ``path:2``, ``ring:5``, delays up to 20 s; the three
  zero roots are the common rotation); (b) along nonlinear runs from Haar attitudes: bounded and
  synchronized at the horizon. Only (a) is a stability statement, and only a local one; (b) is a
  finite sample. Not claimed: global stability, or stability of the other equilibria (the antipodal
  equilibria of ``theorem1`` are equilibria too).
* ``conclusion.any_delay`` (paper): "the convergence ... holds with any bounded known constant delay".
  Checked under the rule at every delay up to 20 s (local roots and nonlinear runs). The rate degrades
  with the delay (on the paper's tree the abscissa is about ``-0.13 / T``), and "known" matters: with
  the gains designed for ``T = 1`` and an actual delay of 5 or 20 s the linearization is unstable
  (the mutant ``design_delay=1``, declared on both specs).
* ``simulation.sim1.kd_spd`` (paper): simulation 1 sets ``K_D,i = 0`` although Sec. 3 assumes ``K_D,i``
  symmetric positive definite. Exact (Sylvester's criterion in rational arithmetic): the first
  leading minor of ``K_D,i = 0`` is 0; the second simulation's ``K_D,i`` passes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...analysis import exact as X
from ...core.network import named_topology
from ...core.system import PAPER_DELAY, PAPER_K_P, theorem1_K_D
from ...errors import ConfigError
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.conclusion import TOPOLOGIES, LongDelays, rule_system
from ..evidence.conclusion import long_delays as long_delay_evidence
from ..notation import RULE

__all__ = ["CLAIMS", "STABLE", "ANY_DELAY", "KD_SPD", "check_stable", "check_any_delay", "check_kd_spd",
           "replay_gains_spd", "replay_roots", "SYNC_DEG"]

#: a nonlinear run is synchronized when every pair stays below this angle [deg] over its final window
SYNC_DEG = 1.0
ROOTS_KIND = "stability-roots"
SPD_KIND = "gains-spd"


def _space(ev: LongDelays) -> str:
    d = sorted({r.delay for r in ev.roots})
    rule = "K_D,i = T k_P |N_i| I" if ev.design_delay is None else \
        f"K_D,i = {ev.design_delay:g} k_P |N_i| I (designed for T = {ev.design_delay:g})"
    return (f"paper's gains (H, k_v = 5, k_P = 20, P_i = 5 I), {rule}; local: {', '.join(TOPOLOGIES)} at T = "
            f"{', '.join(f'{x:g}' for x in d)} s; nonlinear: paper-tree from Haar attitudes, rest history, T = "
            f"{', '.join(f'{x:g}' for x in sorted({r.delay for r in ev.runs}))} s")


def _verdict(claim: Claim, budget: Budget, ev: LongDelays, what: str) -> ClaimResult:
    """The one decision of both conclusion claims: every non-zero root in the left half-plane (a root
    beyond 10x its error estimate on the right violates), every nonlinear run synchronized."""
    rows, runs = ev.roots, ev.runs
    worst = max(rows, key=lambda r: r.abscissa)
    unstable = [r for r in rows if r.abscissa > 10 * r.error_estimate]
    all_converged, zero_roots_ok = all(r.converged for r in rows), all(r.zero_roots == 3 for r in rows)
    by_delay = {str(r.delay): r.abscissa for r in rows if r.topology == "paper-tree"}
    late = [r for r in runs if r.status != "ok" or r.final_window_max_pair_angle_deg >= SYNC_DEG]
    worst_angle = max(r.final_window_max_pair_angle_deg for r in runs)
    n = len(rows) + len(runs)
    details = {"local": {"rows": len(rows), "worst": worst.as_json(), "unstable": [r.as_json() for r in unstable],
                         "all_converged": all_converged, "zero_roots_ok": zero_roots_ok,
                         "by_delay_paper_tree": by_delay},
               "nonlinear": {"runs": len(runs), "not_synchronized": [r.as_json(with_R0=False) for r in late],
                             "worst_final_angle_deg": worst_angle,
                             "max_omega": max(r.max_omega for r in runs), "delays": sorted({r.delay for r in runs})},
               "space": _space(ev),
               "scope": "local: linearization about synchronization (modulo the common rotation), exponential "
                        "stability iff every non-zero root has Re s < 0; nonlinear: a finite sample of runs, not a "
                        "proof"}
    kw: dict[str, Any] = dict(samples=n, seed=budget.seed, details=details)
    if unstable:
        u = max(unstable, key=lambda r: r.abscissa)
        ce = {"kind": ROOTS_KIND, "claim": claim.id, "topology": u.topology, "delay": u.delay,
              "design_delay": ev.design_delay, "abscissa": u.abscissa, "error_estimate": u.error_estimate}
        return claim.result("violated", certificate="numerical", counterexample=ce, worst_margin=-u.abscissa,
                            tolerance=u.error_estimate,
                            message=f"{u.topology} at T = {u.delay:g} s: a characteristic root with Re s = "
                                    f"{u.abscissa:.4g} > 0 (error estimate {u.error_estimate:.1e}): locally unstable",
                            **kw)
    if not (all_converged and zero_roots_ok):
        return claim.result("inconclusive", message="a root did not converge or the zero roots are not the expected "
                                                    "three", **kw)
    if late:
        return claim.result("inconclusive", message=f"locally stable everywhere, but {len(late)} nonlinear runs are "
                                                    "not synchronized at their horizon", **kw)
    tree_rates = ", ".join(f"T={k}: {v:.3g}" for k, v in by_delay.items())
    return claim.result(
        "holds-on-samples", worst_margin=-worst.abscissa, tolerance=worst.error_estimate,
        message=(f"{what}: every non-zero characteristic root has Re s < 0 at all {len(rows)} (network, delay) points "
                 f"up to T = 20 s (largest {worst.abscissa:.3g} on {worst.topology} at T = {worst.delay:g}; paper's "
                 f"tree: {tree_rates}; the rate degrades like 1/T), and all {len(runs)} nonlinear runs synchronize "
                 f"(worst final pair angle {worst_angle:.2g} deg). This is "
                 "LOCAL stability plus samples, not a global proof"), **kw)


def _evidence(budget: Budget, long_delays: LongDelays, design_delay: float | None) -> LongDelays:
    """The evidence, or (the MUTANT ``design_delay``) the same computation with the gains designed for
    ``design_delay`` whatever the actual delay: the delay is not known."""
    return long_delays if design_delay is None else long_delay_evidence(budget, design_delay=design_delay)


def check_stable(budget: Budget, *, long_delays: LongDelays, design_delay: float | None = None) -> ClaimResult:
    return _verdict(STABLE, budget, _evidence(budget, long_delays, design_delay), "stable under the rule (locally)")


def check_any_delay(budget: Budget, *, long_delays: LongDelays, design_delay: float | None = None) -> ClaimResult:
    return _verdict(ANY_DELAY, budget, _evidence(budget, long_delays, design_delay),
                    "converges at every delay checked, with K_D,i set by the rule for the known delay")


def replay_roots(case: dict) -> dict:
    """Recompute the rightmost roots of a saved ``stability-roots`` case."""
    from ...analysis.stability import rightmost_roots

    try:
        sysm = rule_system(case["topology"], float(case["delay"]), design_delay=case.get("design_delay"))
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"stability-roots case: missing or malformed field {exc}") from None
    rs = rightmost_roots(sysm, count=3)
    k = int(np.argmax([r.real for r in rs.roots]))
    return {"claim": case.get("claim"), "abscissa": rs.abscissa, "root": [rs.roots[k].real, rs.roots[k].imag],
            "violated": rs.abscissa > 0, "certificate": "numerical"}


# --------------------------------------------------------------------------- simulation 1 vs the SPD assumption
def _gains(which: str) -> list:
    """``K_D,i`` of simulation 1 (0) or 2 (the rule at T = 1) on the paper's tree, as exact rationals."""
    net = named_topology("paper-tree")
    if which == "sim1":
        return [X.as_strings(X.scale(0, X.identity())) for _ in range(net.n)]
    KD = theorem1_K_D(net, k_P=PAPER_K_P, delay=PAPER_DELAY)
    return [[[str(X.frac(str(int(round(x))))) for x in row] for row in M] for M in KD]


def replay_gains_spd(case: dict) -> dict:
    """Sylvester's criterion, exactly, on every ``K_D,i`` of a saved ``gains-spd`` case."""
    try:
        res = [X.spd_by_minors(M) for M in case["K_D"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"gains-spd case: missing or malformed field {exc}") from None
    bad = [k + 1 for k, r in enumerate(res) if not r["positive_definite"]]
    return {"claim": case.get("claim"), "bodies_not_spd": bad, "leading_minors": [r["minors"] for r in res],
            "violated": bool(bad), "certificate": "exact"}


def check_kd_spd(budget: Budget, *, which: str = "sim1") -> ClaimResult:
    """Simulation ``which``'s ``K_D,i`` against the standing assumption that it is symmetric positive definite."""
    claim = KD_SPD
    case = {"kind": SPD_KIND, "claim": claim.id, "simulation": which, "K_D": _gains(which),
            "assumption": "Sec. 3: P_i, K_D,i are both symmetric positive definite matrices"}
    rep = replay_gains_spd(case)
    details = {"exact": rep,
               "criterion": "Sylvester: symmetric and every leading principal minor > 0 (exact rationals)"}
    if rep["violated"]:
        return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", counterexample=case,
                            worst_margin=0.0, tolerance=0.0, details=details,
                            message=f"exact: simulation {which[-1]} uses K_D,i = 0 for every body; its first leading "
                                    "minor is 0, so K_D,i is not positive definite, against the standing assumption of "
                                    "Sec. 3 (the simulation is a deliberate departure, to show the rule's effect, but "
                                    "the paper does not say so)")
    return claim.result("proved", samples=1, seed=budget.seed, details=details,
                        message=f"exact: simulation {which[-1]}'s K_D,i are symmetric with positive leading minors")


# --------------------------------------------------------------------------- the specs
_ROOTS_REPLAY = {ROOTS_KIND: replay_roots}
_UNKNOWN_DELAY = Mutant("the delay not known (gains designed for T = 1)", {"design_delay": 1.0},
                        expect=("violated",), why="K_D,i = 1 k_P |N_i| I at an actual delay of 5 or 20 s: the "
                        "linearization has a root with Re s > 0")

STABLE = Claim(
    id="conclusion.stable", source="paper", group="conclusion", equation="Sec. 5",
    statement="if the dissipation gain satisfies the inequality (K_D,i >= T k_P |N_i| I), the closed-loop networked "
              "system is stable",
    latex=RULE + r" \Rightarrow \text{the closed loop is stable}",
    method="characteristic roots of the linearization (collocation + Newton) at delays up to 20 s + nonlinear runs",
    check=check_stable, requires=("long_delays",), replayers=_ROOTS_REPLAY, mutants=(_UNKNOWN_DELAY,),
    sampling="grid")
ANY_DELAY = Claim(
    id="conclusion.any_delay", source="paper", group="conclusion", equation="Sec. 5",
    statement="the convergence of the synchronization errors holds with any bounded known constant delay (gains by the "
              "rule)",
    latex=r"\forall T > 0 \text{ known}:\ K_{D,i} = T k_P \left|\mathcal{N}_i\right| I \Rightarrow R_j^\top R_i \to I",
    method="characteristic roots and nonlinear runs under the rule at delays 0.1-20 s",
    check=check_any_delay, requires=("long_delays",), replayers=_ROOTS_REPLAY, mutants=(_UNKNOWN_DELAY,),
    sampling="grid")
KD_SPD = Claim(
    id="simulation.sim1.kd_spd", source="paper", group="simulation", equation="Sec. 4",
    statement="simulation 1's gains (K_D,i = 0) meet the paper's standing assumption that K_D,i is symmetric positive "
              "definite",
    latex=r"K_{D,i} \succ 0\ \text{(Sec. 3) for simulation 1's } K_{D,i} = 0",
    method="exact rational arithmetic (Sylvester)", check=check_kd_spd, replayers={SPD_KIND: replay_gains_spd},
    mutants=(Mutant("simulation 2's gains", {"which": "sim2"}, expect=("proved",),
                    why="K_D,i = T k_P |N_i| I is symmetric positive definite: the same exact check must say yes"),))

CLAIMS = (STABLE, ANY_DELAY, KD_SPD)
