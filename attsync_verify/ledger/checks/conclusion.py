"""The paper's conclusion (Sec. 5), as worded and generically, and simulation 1 against Theorem 1's hypotheses.

* ``conclusion.stable`` (paper): "if the dissipation gain satisfies some inequality, the closed-loop
  networked system is stable and the attitude synchronization errors converge to zero". The words quantify
  over every initial condition, so they are tried first against the exact objects of :mod:`.exact_cases`
  (:data:`AS_WORDED`): the antipodal path 1-2-3 equilibrium (a tree; every torque (6) is exactly 0 for ANY
  gains and delay, here the rule's) keeps a 90 deg pair for all t, so the errors do not converge:
  *violated, exactly* (the same counterexample as ``theorem1``; :func:`.exact_cases.exact_violation` decides,
  in the check and in the replay). The twisted ring:4 state refutes the words too (recorded).
* ``conclusion.any_delay`` (paper): "the convergence of the attitude synchronization errors holds with any
  bounded known constant communication time delay". The same exact equilibrium is one at every delay, under
  the rule for that delay (recomputed exactly at T = 1/10, 1, 20): *violated, exactly*.
* ``conclusion.stable.generic``, ``conclusion.any_delay.generic`` (findings): what does hold, away from those
  equilibria: (a) LOCALLY, every non-zero characteristic root of the linearization about synchronization has
  ``Re s < 0`` (paper's gains, paper's tree, ``path:2``, ``ring:5``, on the level's grid of delays from
  :data:`attsync_verify.ledger.evidence.conclusion.SIZES` (quick T = 1, 5, 20 s; default 7 delays from 0.1 to 20 s;
  thorough 9), not every delay up to 20 s; the three zero roots are the common rotation); (b) nonlinear runs from
  Haar attitudes (at quick T = 1 and 20 s, one each) are bounded and synchronized at the horizon. Only (a) is a
  stability statement, and only a local one; (b) is a finite sample. The rate degrades with the delay: on the
  paper's tree the abscissa times T is -0.121, -0.127, -0.129 at T = 1, 5, 20 s (quick; about ``-0.13 / T`` at
  these points, no law in T is proved), and "known" matters: with the gains designed for
  ``T = 1`` and an actual delay of 5 or 20 s the linearization is unstable (the mutant ``design_delay=1``).
  A paper claim none of whose exact objects refutes it (the mutant that removes a half turn) falls back to
  this same decision.
* ``simulation.sim1.kd_spd`` (finding): simulation 1 lies outside Theorem 1's hypotheses. The paper sets
  ``K_D,i = 0`` on purpose, to show that the dissipation term is needed; it never says that simulation 1 meets
  the assumption, so this is not a paper claim. Exact (Sylvester's criterion in rational arithmetic): the first
  leading minor of ``K_D,i = 0`` is 0, so it is not symmetric positive definite (Sec. 3), and
  ``K_D,i - T k_P |N_i| I`` has a negative diagonal entry, so the rule fails too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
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
from ..notation import RULE, skew_vee
from .exact_cases import EQ_KIND, exact_violation, paper_gains_exact, recompute, replay_exact_equilibrium
from .exact_cases import REPLAYERS as EXACT_REPLAYERS
from .theorem1 import antipodal_path3
from .theorem2 import twisted_ring4_case

__all__ = ["CLAIMS", "STABLE", "ANY_DELAY", "STABLE_GENERIC", "ANY_DELAY_GENERIC", "KD_SPD", "AsWorded",
           "AS_WORDED", "as_worded_objects", "check_stable", "check_any_delay", "check_stable_generic",
           "check_any_delay_generic", "check_kd_spd", "replay_gains_spd", "replay_roots", "SYNC_DEG"]

#: a nonlinear run is synchronized when every pair stays below this angle [deg] over its final window
SYNC_DEG = 1.0
ROOTS_KIND = "stability-roots"
SPD_KIND = "gains-spd"
#: the delays [s] at which the antipodal path equilibrium is recomputed exactly for ``conclusion.any_delay``
EXACT_DELAYS = (Fraction(1), Fraction(1, 10), Fraction(20))


# --------------------------------------------------------------------------- as worded: the exact objects
@dataclass(frozen=True)
class AsWorded:
    """One exact object tried against a conclusion claim's words: its name, the delay of its gains (the rule at
    that delay) and the ``exact-equilibrium`` case (:mod:`.exact_cases`) that :func:`exact_violation` decides."""

    name: str
    delay: Fraction
    case: dict[str, Any]


def _path3(delay: Fraction, flips: tuple[bool, bool]) -> dict[str, Any]:
    case = {**antipodal_path3(flips), "pair": [1, 3], "refutes": "skew_vee_to_zero"}
    if delay != 1:
        case["gains"] = paper_gains_exact([1, 2, 1], delay)
    return case


def _ring4(delay: Fraction) -> dict[str, Any]:
    case = {k: v for k, v in twisted_ring4_case().items() if k != "kind"}
    if delay != 1:
        case["gains"] = paper_gains_exact([2, 2, 2, 2], delay)
    return case


def as_worded_objects(claim_id: str, flips: tuple[bool, bool] = (True, True), ring4: bool = True) -> list[AsWorded]:
    """The exact objects tried against ``claim_id``'s words (:data:`AS_WORDED`), first the one that becomes the
    counterexample: the antipodal path 1-2-3 (a tree, so it refutes even the reading restricted to Theorem 1's
    trees) at the rule's gains for T = 1 (the very case of ``theorem1``); then the others. ``flips`` (a mutant)
    replaces a half turn of the path by the identity; ``ring4`` False (a mutant) leaves the ring out."""
    if claim_id == "conclusion.any_delay":
        return [AsWorded(f"antipodal path:3, T = {d}", d, _path3(d, flips)) for d in EXACT_DELAYS]
    path = [AsWorded("antipodal path:3, T = 1", Fraction(1), _path3(Fraction(1), flips))]
    return path + ([AsWorded("twisted ring:4, T = 1", Fraction(1), _ring4(Fraction(1)))] if ring4 else [])


#: The claims of this module whose words are tried against exact objects (claim id -> what the words quantify
#: over); tests/test_as_worded.py holds every paper claim to such an entry.
AS_WORDED = {"conclusion.stable": "every initial condition (and every undirected graph)",
             "conclusion.any_delay": "every bounded known constant delay (and every initial condition)"}


def _as_worded(claim: Claim, budget: Budget, objects: list[AsWorded], message: str) -> ClaimResult | None:
    """Violated/exact when an exact object refutes the words (:func:`exact_violation`, the one decision the
    replay shares); None when none does. The first refuting object is the counterexample; every object tried is
    in ``details["as_worded"]``."""
    tried = []
    for o in objects:
        rep = recompute(o.case)
        tried.append({"object": o.name, "delay": str(o.delay), "network": o.case["network"]["name"],
                      "refutes": exact_violation(rep, o.case["refutes"]),
                      "pair_skew_vee_norm_squared": str(rep.pair_skew_vee_norm_squared)})
    hit = [o for o, t in zip(objects, tried, strict=True) if t["refutes"]]
    if not hit:
        return None
    case = hit[0].case
    rep = recompute(case)
    details = {"as_worded": tried, "quantifies": AS_WORDED[claim.id],
               "exact": replay_exact_equilibrium(case, numeric=False),
               "generic": f"{claim.id}.generic says what holds away from these equilibria"}
    return claim.result("violated", samples=len(objects), seed=budget.seed, certificate="exact",
                        worst_margin=-float(rep.pair_skew_vee_norm_squared), tolerance=0.0,
                        counterexample={"kind": EQ_KIND, "claim": claim.id, **case}, details=details,
                        message=message.format(n=len(hit), of=len(objects),
                                               norm2=rep.pair_skew_vee_norm_squared))


# --------------------------------------------------------------------------- the generic decision
def _space(ev: LongDelays) -> str:
    d = sorted({r.delay for r in ev.roots})
    rule = "K_D,i = T k_P |N_i| I" if ev.design_delay is None else \
        f"K_D,i = {ev.design_delay:g} k_P |N_i| I (designed for T = {ev.design_delay:g})"
    return (f"paper's gains (H, k_v = 5, k_P = 20, P_i = 5 I), {rule}; local: {', '.join(TOPOLOGIES)} at T = "
            f"{', '.join(f'{x:g}' for x in d)} s; nonlinear: paper-tree from Haar attitudes, rest history, T = "
            f"{', '.join(f'{x:g}' for x in sorted({r.delay for r in ev.runs}))} s")


def _verdict(claim: Claim, budget: Budget, ev: LongDelays, what: str) -> ClaimResult:
    """The one decision of the generic conclusion claims (and of a paper claim no exact object refutes): every
    non-zero root in the left half-plane (a root beyond 10x its error estimate on the right violates), every
    nonlinear run synchronized. Sampled as a grid of (network, delay) linearizations plus Haar-random runs."""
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
               "space": _space(ev), "sampling_kind": "mixed",
               # one random family per delay (runs that share their network and delay; no bound pooled over them)
               "families": [{"family": "linearizations on (network, delay) points", "kind": "grid", "N": len(rows)}]
               + [{"family": f"Haar-random runs on the paper's tree at T = {d:g} s", "kind": "random",
                   "N": sum(1 for r in runs if r.delay == d)} for d in sorted({r.delay for r in runs})],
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
                 f"(delays {sorted({r.delay for r in rows})} s; largest {worst.abscissa:.3g} on {worst.topology} at "
                 f"T = {worst.delay:g}; abscissa on the paper's tree: {tree_rates}, smaller in magnitude at longer "
                 f"delays), and all {len(runs)} nonlinear runs synchronize "
                 f"(worst final pair angle {worst_angle:.2g} deg). This is "
                 "LOCAL stability plus samples, not a global proof"), **kw)


def _evidence(budget: Budget, long_delays: LongDelays, design_delay: float | None) -> LongDelays:
    """The evidence, or (the MUTANT ``design_delay``) the same computation with the gains designed for
    ``design_delay`` whatever the actual delay: the delay is not known."""
    return long_delays if design_delay is None else long_delay_evidence(budget, design_delay=design_delay)


_STABLE_WORDS = "stable under the rule (locally)"
_ANY_DELAY_WORDS = "converges at every delay checked, with K_D,i set by the rule for the known delay"


def check_stable(budget: Budget, *, long_delays: LongDelays, flips: tuple[bool, bool] = (True, True),
                 ring4: bool = True) -> ClaimResult:
    """As worded: the exact objects first (:func:`as_worded_objects`); none refuting, the generic decision."""
    hit = _as_worded(STABLE, budget, as_worded_objects(STABLE.id, flips, ring4), message=(
        "exact: on the path 1-2-3 with R_1 = I, R_2 = R_x(pi), R_3 = R_x(pi) R_u(pi) (u = (1,1,0)/sqrt 2), w = 0 and "
        "the rest history, every torque (6) is exactly 0 for ANY gains and delay (here the rule's, K_D,i = T k_P "
        "|N_i| I at T = 1): the state never moves and |skew_vee(R_3^T R_1)|^2 = {norm2} (a 90 deg pair) for all t, "
        "so the synchronization errors do not converge to zero ({n} of the {of} exact objects tried refute the "
        "words: the antipodal tree equilibrium and the twisted ring:4 state). What holds: conclusion.stable.generic"))
    return hit if hit is not None else _verdict(STABLE, budget, long_delays, _STABLE_WORDS)


def check_any_delay(budget: Budget, *, long_delays: LongDelays,
                    flips: tuple[bool, bool] = (True, True)) -> ClaimResult:
    """As worded: the exact objects first (:func:`as_worded_objects`); none refuting, the generic decision."""
    hit = _as_worded(ANY_DELAY, budget, as_worded_objects(ANY_DELAY.id, flips), message=(
        "exact: the antipodal path 1-2-3 equilibrium (R_1 = I, R_2 = R_x(pi), R_3 = R_x(pi) R_u(pi), w = 0, rest "
        "history) has every torque (6) exactly 0 for ANY gains and delay, so it is an equilibrium under the rule "
        "K_D,i = T k_P |N_i| I for every known delay T (recomputed exactly at T = 1, 1/10 and 20: {n} of {of} "
        "refute), and |skew_vee(R_3^T R_1)|^2 = {norm2} for all t: at no delay do the synchronization errors "
        "converge from this start. What holds: conclusion.any_delay.generic"))
    return hit if hit is not None else _verdict(ANY_DELAY, budget, long_delays, _ANY_DELAY_WORDS)


def check_stable_generic(budget: Budget, *, long_delays: LongDelays, design_delay: float | None = None) -> ClaimResult:
    return _verdict(STABLE_GENERIC, budget, _evidence(budget, long_delays, design_delay), _STABLE_WORDS)


def check_any_delay_generic(budget: Budget, *, long_delays: LongDelays,
                            design_delay: float | None = None) -> ClaimResult:
    return _verdict(ANY_DELAY_GENERIC, budget, _evidence(budget, long_delays, design_delay), _ANY_DELAY_WORDS)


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


# --------------------------------------------------------------------------- simulation 1 vs Theorem 1's hypotheses
def _gains(which: str) -> list:
    """``K_D,i`` of simulation 1 (0) or 2 (the rule at T = 1) on the paper's tree, as exact rationals."""
    net = named_topology("paper-tree")
    if which == "sim1":
        return [X.as_strings(X.scale(0, X.identity())) for _ in range(net.n)]
    KD = theorem1_K_D(net, k_P=PAPER_K_P, delay=PAPER_DELAY)
    return [[[str(X.frac(str(int(round(x))))) for x in row] for row in M] for M in KD]


def _degrees() -> list[int]:
    net = named_topology("paper-tree")
    return [sum(1 for e in net.edges if i in e) for i in range(net.n)]


def replay_gains_spd(case: dict) -> dict:
    """Sylvester's criterion, exactly, on every ``K_D,i`` of a saved ``gains-spd`` case, and the diagonal of
    ``K_D,i - T k_P |N_i| I`` (a negative entry: the rule fails). ``violated``: the case's finding, that the gains
    lie outside Theorem 1's hypotheses (not symmetric positive definite), is false for them."""
    try:
        res = [X.spd_by_minors(M) for M in case["K_D"]]
        margins = [[X.matrix(M)[k][k] - X.frac(case["T_k_P"]) * int(d) for k in range(3)]
                   for M, d in zip(case["K_D"], case["degrees"], strict=True)]
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"gains-spd case: missing or malformed field {exc}") from None
    bad = [k + 1 for k, r in enumerate(res) if not r["positive_definite"]]
    rule_fails = [k + 1 for k, m in enumerate(margins) if min(m) < 0]
    return {"claim": case.get("claim"), "bodies_not_spd": bad, "bodies_rule_fails": rule_fails,
            "leading_minors": [r["minors"] for r in res], "violated": not bad, "certificate": "exact"}


def check_kd_spd(budget: Budget, *, which: str = "sim1") -> ClaimResult:
    """Simulation ``which``'s ``K_D,i`` against Theorem 1's hypotheses (Sec. 3: symmetric positive definite; the
    rule ``K_D,i >= T k_P |N_i| I``): the finding is that simulation 1's lie outside them."""
    claim = KD_SPD
    case = {"kind": SPD_KIND, "claim": claim.id, "simulation": which, "K_D": _gains(which),
            "degrees": _degrees(), "T_k_P": str(X.frac(str(PAPER_DELAY)) * X.frac(str(PAPER_K_P))),
            "assumption": "Sec. 3: P_i, K_D,i are both symmetric positive definite matrices; Theorem 1: "
                          "K_D,i >= T k_P |N_i| I",
            "finding": "the gains lie outside Theorem 1's hypotheses (K_D,i not symmetric positive definite)"}
    rep = replay_gains_spd(case)
    details = {"exact": rep,
               "criterion": "Sylvester: symmetric and every leading principal minor > 0 (exact rationals); the rule "
                            "fails where K_D,i - T k_P |N_i| I has a negative diagonal entry",
               "paper": "Sec. 4 sets K_D,i = 0 on purpose ('without additional dissipation term ... attitude "
                        "synchronization cannot be achieved'); it never says that simulation 1 meets the assumption"}
    if rep["violated"]:
        return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", counterexample=case,
                            worst_margin=0.0, tolerance=0.0, details=details,
                            message=f"exact: simulation {which[-1]}'s K_D,i are symmetric with positive leading "
                                    "minors: these gains meet the SPD assumption, so they do not lie outside "
                                    "Theorem 1's hypotheses")
    return claim.result("proved", samples=1, seed=budget.seed, certificate="exact", details=details,
                        message=f"exact: simulation {which[-1]} uses K_D,i = 0 for every body; its first leading minor "
                                "is 0, so K_D,i is not positive definite (Sec. 3), and K_D,i - T k_P |N_i| I = "
                                f"-{case['T_k_P']} |N_i| I fails the rule on bodies {rep['bodies_rule_fails']}: "
                                "simulation 1 lies outside Theorem 1's hypotheses, on purpose (to show the "
                                "dissipation term is needed), so its non-synchronization contradicts nothing")


# --------------------------------------------------------------------------- the specs
_ROOTS_REPLAY = {ROOTS_KIND: replay_roots}
_AS_WORDED_REPLAY: dict[str, Callable[[dict], dict]] = {**EXACT_REPLAYERS, ROOTS_KIND: replay_roots}
_UNKNOWN_DELAY = Mutant("the delay not known (gains designed for T = 1)", {"design_delay": 1.0},
                        expect=("violated",), why="K_D,i = 1 k_P |N_i| I at an actual delay of 5 or 20 s: the "
                        "linearization has a root with Re s > 0")
_NO_FLIP = Mutant("one half turn of the path replaced by the identity", {"flips": (True, False)},
                  expect=("holds-on-samples", "inconclusive"),
                  why="R_3 = R_x(pi): the pair 1-3 is a half turn too, skew_vee = 0 on every pair of the path, so it "
                      "refutes nothing; the words then rest on the generic evidence, which refutes nothing either")
_NO_FLIP_STABLE = Mutant("one half turn of the path replaced by the identity, the ring left out",
                         {"flips": (True, False), "ring4": False}, expect=("holds-on-samples", "inconclusive"),
                         why="no exact object refutes the words any more; they then rest on the generic evidence, "
                             "which refutes nothing (with the ring kept, the ring alone still refutes them)")
_LOCAL = "the exact unsynchronized equilibria (antipodal trees, twisted rings) excluded"

STABLE = Claim(
    id="conclusion.stable", source="paper", group="conclusion", equation="Sec. 5",
    statement="if the dissipation gain satisfies the inequality (K_D,i >= T k_P |N_i| I), the closed-loop networked "
              "system is stable and the attitude synchronization errors converge to zero",
    latex=RULE + r" \Rightarrow \text{the closed loop is stable and } " + skew_vee(r"R_j^\top R_i") + r"\to 0",
    method="exact rational arithmetic: the antipodal path 1-2-3 equilibrium and the twisted ring:4 state at the rule's "
           "gains (every torque exactly 0, a 90 deg pair); the generic evidence in conclusion.stable.generic",
    check=check_stable, requires=("long_delays",), replayers=_AS_WORDED_REPLAY, mutants=(_NO_FLIP_STABLE,),
    sampling="mixed")
ANY_DELAY = Claim(
    id="conclusion.any_delay", source="paper", group="conclusion", equation="Sec. 5",
    statement="the convergence of the attitude synchronization errors holds with any bounded known constant "
              "communication time delay (gains by the rule)",
    latex=r"\forall T > 0 \text{ known}:\ K_{D,i} = T k_P \left|\mathcal{N}_i\right| I \Rightarrow "
          + skew_vee(r"R_j^\top R_i") + r"\to 0",
    method="exact rational arithmetic: the antipodal path 1-2-3 equilibrium under the rule at T = 1, 1/10 and 20 "
           "(every torque exactly 0 at any delay); the generic evidence in conclusion.any_delay.generic",
    check=check_any_delay, requires=("long_delays",), replayers=_AS_WORDED_REPLAY, mutants=(_NO_FLIP,),
    sampling="mixed")
STABLE_GENERIC = Claim(
    id="conclusion.stable.generic", source="finding", group="conclusion", equation="Sec. 5",
    statement="with K_D,i = T k_P |N_i| I synchronization is locally exponentially stable (modulo the common rotation) "
              "on the paper's tree, path:2 and ring:5 at the delays checked, and runs from Haar-random attitudes "
              "synchronize (" + _LOCAL + ")",
    latex=r"K_{D,i}=T k_P\left|\mathcal{N}_i\right| I\ \Rightarrow\ \max\{\operatorname{Re}s \ne 0\} < 0"
          r"\ \text{(locally; a.e. start synchronizes)}",
    method="characteristic roots of the linearization (collocation + Newton) at delays up to 20 s + nonlinear runs",
    check=check_stable_generic, requires=("long_delays",), replayers=_ROOTS_REPLAY, mutants=(_UNKNOWN_DELAY,),
    sampling="mixed")
ANY_DELAY_GENERIC = Claim(
    id="conclusion.any_delay.generic", source="finding", group="conclusion", equation="Sec. 5",
    statement="with K_D,i set by the rule for the known delay T, synchronization is locally stable at every delay "
              "checked (a grid of delays up to 20 s) and runs from Haar-random attitudes converge; the decay rate "
              "falls as the delay grows (at the delays checked), and an "
              "unknown delay (gains designed for T = 1) breaks it (" + _LOCAL + ")",
    latex=r"T \text{ known}:\ K_{D,i} = T k_P \left|\mathcal{N}_i\right| I \Rightarrow R_j^\top R_i\to I"
          r"\ \text{(locally; a.e. start)}",
    method="characteristic roots and nonlinear runs under the rule at delays 0.1-20 s",
    check=check_any_delay_generic, requires=("long_delays",), replayers=_ROOTS_REPLAY, mutants=(_UNKNOWN_DELAY,),
    sampling="mixed")
KD_SPD = Claim(
    id="simulation.sim1.kd_spd", source="finding", group="simulation", equation="Sec. 4",
    statement="simulation 1 lies outside Theorem 1's hypotheses: its K_D,i = 0 is not symmetric positive definite "
              "(Sec. 3) and fails K_D,i >= T k_P |N_i| I; the paper sets it so on purpose, to show the term is needed",
    latex=r"K_{D,i}=0\ (\text{simulation 1}):\ K_{D,i}\not\succ 0,\ K_{D,i}\not\succeq T k_P\left|\mathcal{N}_i"
          r"\right| I",
    method="exact rational arithmetic (Sylvester; the diagonal of K_D,i - T k_P |N_i| I)", check=check_kd_spd,
    replayers={SPD_KIND: replay_gains_spd},
    mutants=(Mutant("simulation 2's gains", {"which": "sim2"}, expect=("violated",),
                    why="K_D,i = T k_P |N_i| I is symmetric positive definite: the same exact check must say that "
                        "these gains do not lie outside the hypotheses"),))

CLAIMS = (STABLE, ANY_DELAY, STABLE_GENERIC, ANY_DELAY_GENERIC, KD_SPD)
