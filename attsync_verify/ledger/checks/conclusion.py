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
  (the mutant ``design_delay=1``).
* ``simulation.sim1.kd_spd`` (paper): simulation 1 sets ``K_D,i = 0`` although Sec. 3 assumes ``K_D,i``
  symmetric positive definite. Exact (Sylvester's criterion in rational arithmetic): the first
  leading minor of ``K_D,i = 0`` is 0; the second simulation's ``K_D,i`` passes.
"""

from __future__ import annotations

import numpy as np

from ...analysis import exact as X
from ...core.network import named_topology
from ...core.system import theorem1_K_D
from ...errors import ConfigError
from ..budget import Budget
from ..claims import PAPER_CLAIMS, Claim, ClaimResult
from ..evidence.conclusion import LongDelays

__all__ = ["CLAIMS", "REPLAYERS", "check_stable", "check_any_delay", "check_kd_spd", "replay_gains_spd"]

_STUBS = {c.id: c for c in PAPER_CLAIMS}
SYNC_DEG = 1.0


def _local(ev: LongDelays) -> dict:
    rows = list(ev.roots)
    worst = max(rows, key=lambda r: r["abscissa"])
    bad = [r for r in rows if r["abscissa"] > 10 * r["error_estimate"]]
    return {"rows": len(rows), "worst": dict(worst), "unstable": [dict(r) for r in bad],
            "all_converged": all(r["converged"] for r in rows), "zero_roots_ok": all(r["zero_roots"] == 3 for r in rows),
            "by_delay_paper_tree": {str(r["delay"]): r["abscissa"] for r in rows if r["topology"] == "paper-tree"}}


def _nonlinear(ev: LongDelays) -> dict:
    runs = list(ev.runs)
    late = [dict(r, R0=None) for r in runs if r["status"] != "ok" or r["final_window_max_pair_angle_deg"] >= SYNC_DEG]
    return {"runs": len(runs), "not_synchronized": late, "worst_final_angle_deg": max(r["final_window_max_pair_angle_deg"]
                                                                                      for r in runs),
            "max_omega": max(r["max_omega"] for r in runs), "delays": sorted({r["delay"] for r in runs})}


def _space(ev: LongDelays) -> str:
    d = sorted({r["delay"] for r in ev.roots})
    rule = "K_D,i = T k_P |N_i| I" if ev.design_delay is None else f"K_D,i = {ev.design_delay:g} k_P |N_i| I (designed for T = {ev.design_delay:g})"
    return (f"paper's gains (H, k_v = 5, k_P = 20, P_i = 5 I), {rule}; local: paper-tree, path:2, ring:5 at T = "
            f"{', '.join(f'{x:g}' for x in d)} s; nonlinear: paper-tree from Haar attitudes, rest history, T = "
            f"{', '.join(f'{x:g}' for x in sorted({r['delay'] for r in ev.runs}))} s")


def _verdict(claim: Claim, budget: Budget, ev: LongDelays, what: str) -> ClaimResult:
    loc, non = _local(ev), _nonlinear(ev)
    n = loc["rows"] + non["runs"]
    details = {"local": loc, "nonlinear": non, "space": _space(ev),
               "scope": "local: linearization about synchronization (modulo the common rotation), exponential stability "
                        "iff every non-zero root has Re s < 0; nonlinear: a finite sample of runs, not a proof"}
    if loc["unstable"]:
        u = max(loc["unstable"], key=lambda r: r["abscissa"])
        ce = {"kind": "stability-roots", "claim": claim.id, "topology": u["topology"], "delay": u["delay"],
              "design_delay": ev.design_delay, "abscissa": u["abscissa"], "error_estimate": u["error_estimate"]}
        return claim.result("violated", samples=n, seed=budget.seed, certificate="numerical", counterexample=ce,
                            worst_margin=-u["abscissa"], tolerance=u["error_estimate"], details=details,
                            message=f"{u['topology']} at T = {u['delay']:g} s: a characteristic root with Re s = "
                                    f"{u['abscissa']:.4g} > 0 (error estimate {u['error_estimate']:.1e}): locally unstable")
    if not (loc["all_converged"] and loc["zero_roots_ok"]):
        return claim.result("inconclusive", samples=n, seed=budget.seed, details=details,
                            message="a root did not converge or the zero roots are not the expected three")
    if non["not_synchronized"]:
        return claim.result("inconclusive", samples=n, seed=budget.seed, details=details,
                            message=f"locally stable everywhere, but {len(non['not_synchronized'])} nonlinear runs are "
                                    "not synchronized at their horizon")
    w = loc["worst"]
    bt = loc["by_delay_paper_tree"]
    return claim.result(
        "holds-on-samples", samples=n, seed=budget.seed, worst_margin=-w["abscissa"], tolerance=w["error_estimate"],
        details=details,
        message=(f"{what}: every non-zero characteristic root has Re s < 0 at all {loc['rows']} (network, delay) points up "
                 f"to T = 20 s (largest {w['abscissa']:.3g} on {w['topology']} at T = {w['delay']:g}; paper's tree: "
                 + ", ".join(f"T={k}: {v:.3g}" for k, v in bt.items()) + "; the rate degrades like 1/T), and all "
                 f"{non['runs']} nonlinear runs synchronize (worst final pair angle {non['worst_final_angle_deg']:.2g} "
                 "deg). This is LOCAL stability plus samples, not a global proof"))


def check_stable(budget: Budget, *, long_delays: LongDelays) -> ClaimResult:
    return _verdict(STABLE, budget, long_delays, "stable under the rule (locally)")


def check_any_delay(budget: Budget, *, long_delays: LongDelays) -> ClaimResult:
    return _verdict(ANY_DELAY, budget, long_delays, "converges at every delay checked, with K_D,i set by the rule for "
                                                    "the known delay")


# --------------------------------------------------------------------------- simulation 1 vs the SPD assumption
def _gains(which: str) -> list:
    net = named_topology("paper-tree")
    if which == "sim1":
        return [X.as_strings(X.scale(0, X.identity())) for _ in range(net.n)]
    KD = theorem1_K_D(net, k_P=20.0, delay=1.0)
    return [[[str(X.frac(str(int(round(x))))) for x in row] for row in M] for M in KD]


def replay_gains_spd(case: dict) -> dict:
    try:
        mats = case["K_D"]
        res = [X.spd_by_minors(M) for M in mats]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"gains-spd case: missing or malformed field {exc}") from None
    bad = [k + 1 for k, r in enumerate(res) if not r["positive_definite"]]
    return {"claim": case.get("claim"), "bodies_not_spd": bad, "leading_minors": [r["minors"] for r in res],
            "violated": bool(bad), "certificate": "exact"}


def check_kd_spd(budget: Budget, *, which: str = "sim1") -> ClaimResult:
    claim = KD_SPD
    case = {"kind": "gains-spd", "claim": claim.id, "simulation": which, "K_D": _gains(which),
            "assumption": "Sec. 3: P_i, K_D,i are both symmetric positive definite matrices"}
    rep = replay_gains_spd(case)
    details = {"exact": rep, "criterion": "Sylvester: symmetric and every leading principal minor > 0 (exact rationals)"}
    if rep["violated"]:
        return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", counterexample=case,
                            worst_margin=0.0, tolerance=0.0, details=details,
                            message=f"exact: simulation {which[-1]} uses K_D,i = 0 for every body; its first leading minor "
                                    "is 0, so K_D,i is not positive definite, against the standing assumption of Sec. 3 "
                                    "(the simulation is a deliberate departure, to show the rule's effect, but the paper "
                                    "does not say so)")
    return claim.result("proved", samples=1, seed=budget.seed, details=details,
                        message=f"exact: simulation {which[-1]}'s K_D,i are symmetric with positive leading minors")


STABLE = Claim(id="conclusion.stable", group="conclusion", equation="Sec. 5", statement=_STUBS["conclusion.stable"].statement,
               method="characteristic roots of the linearization (collocation + Newton) at delays up to 20 s + nonlinear "
                      "runs", check=check_stable, requires=("long_delays",), source="paper")
ANY_DELAY = Claim(id="conclusion.any_delay", group="conclusion", equation="Sec. 5",
                  statement=_STUBS["conclusion.any_delay"].statement,
                  method="characteristic roots and nonlinear runs under the rule at delays 0.1-20 s",
                  check=check_any_delay, requires=("long_delays",), source="paper")
KD_SPD = Claim(id="simulation.sim1.kd_spd", group="simulation", equation="Sec. 4",
               statement=_STUBS["simulation.sim1.kd_spd"].statement, method="exact rational arithmetic (Sylvester)",
               check=lambda budget: check_kd_spd(budget), source="paper")

CLAIMS = (STABLE, ANY_DELAY, KD_SPD)


def replay_roots(case: dict) -> dict:
    from ..evidence.conclusion import rule_system
    from ...analysis.stability import rightmost_roots

    try:
        sysm = rule_system(case["topology"], float(case["delay"]), design_delay=case.get("design_delay"))
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"stability-roots case: missing or malformed field {exc}") from None
    rs = rightmost_roots(sysm, count=3)
    k = int(np.argmax([r.real for r in rs.roots]))
    return {"claim": case.get("claim"), "abscissa": rs.abscissa, "root": [rs.roots[k].real, rs.roots[k].imag],
            "violated": rs.abscissa > 0, "certificate": "numerical"}


REPLAYERS = {"gains-spd": replay_gains_spd, "stability-roots": replay_roots}
