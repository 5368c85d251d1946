"""Cyclic graphs: twisted equilibria exactly, their stability, and how often Theorem 2's assumption matters.

Claims
------
``cyclic.twisted_equilibrium`` (finding): every twisted ring state ``R_i = exp(2 pi q i / n S(a))``,
``w = 0`` is an equilibrium of (1), (2), (6) for every gain, inertia and delay; ``proved`` by sympy
(``certificate: exact``). It contradicts "synchronization for every initial condition" without
Theorem 2's assumption: a run started there never synchronizes.

``cyclic.smallest_stable_twisted`` (finding): the smallest ring with a locally stable twisted state
at the paper's gains under the rule, at every delay of {0.5, 1, 2, 4} s, with ring:3 and ring:4
classified. Every verdict is certified: stable by an argument-principle count and unstable by a
Krawczyk enclosure in ball arithmetic, degenerate by the exact rational rank of ``Delta(0)`` (a
kernel beyond the 5 symmetry directions: not exponentially stable modulo symmetry):
``certificate: exact``. "Locally stable" means: every non-zero root in ``Re s < 0`` and the zero
roots exactly those of the manifold of equilibria.

``theorem2.remark_restrictive`` (paper): the remark after Theorem 2 calls its assumption "somewhat
restrictive". Measured meaning: Haar-random starts on rings rarely meet it at t = 0, yet most of
those that violate it still synchronize. ``holds-on-samples`` when, pooled over the measured rings
and delays, the Wilson 95% lower bound of P(synchronized | assumption fails at t = 0) exceeds 1/2
and the upper bound of P(assumption holds at t = 0) is below 1/2; ``violated`` (with a replayable
basin case) when a majority of the violating starts does not synchronize.
"""

from __future__ import annotations

from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.cyclic import Basins, TwistedProof, TwistedTable, basin_run, wilson

__all__ = ["CLAIMS", "REPLAYERS", "check_twisted_equilibrium", "check_smallest_stable", "check_remark",
           "pooled_basins", "replay_basin_case"]

BASIN_CASE = "cyclic.basin"


def check_twisted_equilibrium(budget: Budget, *, twisted_proof: TwistedProof) -> ClaimResult:
    claim = TWISTED
    rec = twisted_proof.record
    details = {"proof": rec, "consequence": ("a run started at a twisted state at rest (constant history) stays "
                                             "there for all t: synchronization is not achieved from every initial "
                                             "condition once Theorem 2's assumption is dropped (for n >= 5 every "
                                             "twisted state has a pair of bodies more than 90 deg apart)")}
    if rec["verdict"] != "proved":
        return claim.result("inconclusive", details=details, message="sympy did not reduce every residual to 0")
    return claim.result("proved", certificate="exact", details=details,
                        message=("sympy: the torque (6), the gyroscopic term and dR/dt vanish at every twisted "
                                 "state for every n, integer q, unit axis, gain, inertia and delay"))


def _classify(rows) -> dict:
    by_n: dict = {}
    for r in rows:
        by_n.setdefault(r["n"], []).append(r)
    return by_n


def check_smallest_stable(budget: Budget, *, twisted_classification: TwistedTable) -> ClaimResult:
    claim = SMALLEST
    rows = twisted_classification.rows
    per_delay = {}
    problems = []
    for T in twisted_classification.delays:
        at = [r for r in rows if r["delay"] == T]
        stable = sorted(r["n"] for r in at if r["verdict"] == "stable")
        per_delay[str(T)] = min(stable) if stable else None
        for r in at:
            cert = r.get("certificate")
            if not (cert and cert["certified"]):
                problems.append(f"ring:{r['n']} q={r['q']} T={T}: {r['verdict']} not certified")
    smallest = set(per_delay.values())
    ring3 = [r for r in rows if r["n"] == 3]
    ring4 = [r for r in rows if r["n"] == 4]
    details = {"smallest_n_per_delay": per_delay, "rows": [dict(r) for r in rows],
               "ring3": "unstable at every delay (certified real root > 0)" if all(
                   r["verdict"] == "unstable" for r in ring3) else "not unstable everywhere",
               "ring4": ("degenerate at every delay: edge angle 90 deg, extra zero roots beyond the 5 of symmetry; "
                         "the other roots are in the left half plane" if all(
                             r["verdict"] == "degenerate" for r in ring4) else "not degenerate everywhere"),
               "gains": "paper's (k_v = 5, k_P = 20, P = 5 I, H of the paper), K_D,i = T k_P |N_i| I",
               "axis": "e_z (frame of the inertias)"}
    if problems:
        return claim.result("inconclusive", details={**details, "problems": problems},
                            message="; ".join(problems[:3]))
    if None in smallest or len(smallest) != 1:
        return claim.result("inconclusive", details=details,
                            message=f"no common smallest ring with a stable twisted state: {per_delay}")
    n = smallest.pop()
    worst = max(r["spectral_abscissa"] for r in rows if r["n"] == n and r["verdict"] == "stable")
    return claim.result("proved", certificate="exact", samples=len(rows), worst_margin=-worst, details=details,
                        message=(f"ring:{n} (q = 1, edge angle {360 / n:g} deg) is the smallest ring with a locally "
                                 f"stable twisted state at T = {', '.join(per_delay)} s (largest abscissa "
                                 f"{worst:.4g}; certified by an argument-principle count); ring:3 q=1 is unstable "
                                 f"(certified root > 0), ring:4 q=1 degenerate (90 deg edges: Delta(0) has nullity 8 > 5 exactly)"))


def pooled_basins(rows) -> dict:
    """Pooled counts and Wilson intervals over the basin rows.

    Examples
    --------
    >>> pooled_basins([{"samples": 10, "assumption_at_t0": 0, "failed_at_t0": 10, "synchronized_failed_at_t0": 8,
    ...                 "synchronized": 8}])["sync_given_failed"]
    0.8
    """
    N = sum(r["samples"] for r in rows)
    held = sum(r["assumption_at_t0"] for r in rows)
    failed = sum(r["failed_at_t0"] for r in rows)
    sf = sum(r["synchronized_failed_at_t0"] for r in rows)
    return {"starts": N, "assumption_at_t0": held, "failed_at_t0": failed, "synchronized_failed_at_t0": sf,
            "synchronized": sum(r["synchronized"] for r in rows),
            "assumption_fraction": held / N if N else None, "assumption_wilson": list(wilson(held, N)),
            "sync_given_failed": sf / failed if failed else None, "sync_given_failed_wilson": list(wilson(sf, failed))}


def replay_basin_case(case: dict) -> dict:
    """Re-run a saved basin case (same n, delay, samples and seed) and return its counts."""
    return basin_run(int(case["n"]), float(case["delay"]), int(case["samples"]), int(case["seed"]))


def check_remark(budget: Budget, *, basins: Basins) -> ClaimResult:
    claim = REMARK
    pool = pooled_basins(basins.rows)
    details = {"pooled": pool, "settings": basins.settings,
               "per_ring": [{k: r[k] for k in ("n", "delay", "samples", "synchronized", "assumption_at_t0",
                                                "synchronized_failed_at_t0", "failed_at_t0")} for r in basins.rows],
               "reading": ("'somewhat restrictive' measured: the assumption rarely holds at t = 0 for random starts, "
                           "and most starts that violate it still synchronize")}
    lo_sync = pool["sync_given_failed_wilson"][0]
    hi_sync = pool["sync_given_failed_wilson"][1]
    hi_held = pool["assumption_wilson"][1]
    N = pool["starts"]
    msg = (f"{N} Haar-random starts on ring:{basins.settings['ns'][0]}..{basins.settings['ns'][-1]} at T = "
           f"{', '.join(f'{t:g}' for t in basins.settings['delays'])} s: the assumption holds at t = 0 for "
           f"{pool['assumption_at_t0']} (Wilson 95% upper bound {hi_held:.3f}); of the {pool['failed_at_t0']} that "
           f"violate it, {pool['synchronized_failed_at_t0']} synchronize ({pool['sync_given_failed']:.3f}, "
           f"Wilson 95% [{lo_sync:.3f}, {hi_sync:.3f}])")
    if lo_sync > 0.5 and hi_held < 0.5:
        return claim.result("holds-on-samples", samples=N, seed=budget.seed, worst_margin=lo_sync - 0.5,
                            tolerance=0.5, details=details, message=msg)
    if hi_sync < 0.5:
        worst = min(basins.rows, key=lambda r: r["synchronized_failed_at_t0"] / max(1, r["failed_at_t0"]))
        case = {"kind": BASIN_CASE, "claim": claim.id, "n": worst["n"], "delay": worst["delay"],
                "samples": worst["samples"], "seed": worst["seed"], "expected": dict(worst)}
        return claim.result("violated", samples=N, seed=budget.seed, worst_margin=hi_sync - 0.5, tolerance=0.5,
                            counterexample=case, certificate="numerical", details=details,
                            message=msg + ": most starts that violate the assumption do not synchronize")
    return claim.result("inconclusive", samples=N, seed=budget.seed, details=details, message=msg)


TWISTED = Claim("cyclic.twisted_equilibrium", "theorems", "Thm 2",
                "finding: on ring:n every twisted state R_i = exp(2 pi q i / n S(a)), w = 0 is an equilibrium of "
                "(1), (2), (6), for every gain, inertia and delay (so without the assumption synchronization is not "
                "achieved from every initial condition)",
                "sympy: the closed-loop right-hand side at w = 0 reduced to 0 modulo cos^2 + sin^2 = 1 and |a| = 1",
                check_twisted_equilibrium, requires=("twisted_proof",), source="finding",
                latex=(r"R_i = \exp\!\left(\tfrac{2\pi q i}{n} S(a)\right),\ \omega_i = 0:\ "
                       r"\sum_{j \in N_i} \operatorname{skew\_vee}(R_j^T R_i) = 0,\ \dot R_i = 0,\ \dot\omega_i = 0"))
SMALLEST = Claim("cyclic.smallest_stable_twisted", "stability", "Thm 2",
                 "finding: the smallest ring with a locally stable twisted state at the paper's gains under the rule "
                 "(T = 0.5, 1, 2, 4 s); ring:3 and ring:4 classified",
                 "spectra of the linearization about each twisted state (exact Fourier split), certified in ball "
                 "arithmetic (Krawczyk enclosure for unstable, argument-principle count for stable)",
                 check_smallest_stable, requires=("twisted_classification",), source="finding",
                 latex=r"\min\{n : \exists q,\ \alpha(\text{twisted}_{n,q}) < 0\}")
REMARK = Claim("theorem2.remark_restrictive", "theorems", "Thm 2 (remark)",
               "the remark after Theorem 2: the positive-definiteness assumption is somewhat restrictive (random "
               "starts rarely meet it, yet synchronize anyway)",
               "Haar-random starts on ring:3..12 at T = 0.5, 1, 2 s, rule gains, rest history: P(assumption at t = 0) "
               "and P(synchronized | assumption fails at t = 0) with Wilson 95% intervals",
               check_remark, requires=("basins",), source="paper",
               latex=r"\Pr[\text{sync} \mid \exists\, i,l:\ R_l^T R_i + R_i^T R_l \not> 0 \text{ at } t = 0] > \tfrac12")

CLAIMS = (TWISTED, SMALLEST, REMARK)
REPLAYERS = {BASIN_CASE: replay_basin_case}
