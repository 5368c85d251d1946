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

from dataclasses import replace

from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.cyclic import BasinRow, Basins, TwistedProof, TwistedTable, basin_run, pool_basins
from ..notation import skew_vee

__all__ = ["CLAIMS", "TWISTED", "SMALLEST", "REMARK", "BASIN_CASE", "check_twisted_equilibrium",
           "check_smallest_stable", "check_remark", "replay_basin_case"]

BASIN_CASE = "cyclic.basin"


# ---------------------------------------------------------------- cyclic.twisted_equilibrium

def check_twisted_equilibrium(budget: Budget, *, twisted_proof: TwistedProof,
                              neighbours_same_side: bool = False) -> ClaimResult:
    """``neighbours_same_side``: prove the deliberately wrong state with both neighbours at ``theta + alpha``
    instead (a mutant: the proof must fail)."""
    del budget  # an exact proof: no sizes, no random stream
    claim = TWISTED
    proof = twisted_proof
    if neighbours_same_side:
        from ...analysis.symbolic.equilibria import twisted_equilibrium_proof  # sympy: only for the mutant

        proof = TwistedProof.from_record(twisted_equilibrium_proof(mutant=True))
    details = {"proof": proof.record, "consequence": (
        "a run started at a twisted state at rest (constant history) stays there for all t: synchronization is not "
        "achieved from every initial condition once Theorem 2's assumption is dropped (for n >= 5 every twisted "
        "state has a pair of bodies more than 90 deg apart)")}
    if proof.verdict != "proved":
        return claim.result("inconclusive", details=details, message="sympy did not reduce every residual to 0")
    return claim.result("proved", certificate="exact", details=details,
                        message=("sympy: the torque (6), the gyroscopic term and dR/dt vanish at every twisted "
                                 "state for every n, integer q, unit axis, gain, inertia and delay"))


# ---------------------------------------------------------------- cyclic.smallest_stable_twisted

def check_smallest_stable(budget: Budget, *, twisted_classification: TwistedTable,
                          certificates: bool = True) -> ClaimResult:
    """``certificates=False`` reads the rows without their certificates (a mutant: an estimate never
    certifies a verdict)."""
    del budget  # the classification is the same at every level (it decides the verdict)
    claim = SMALLEST
    table = twisted_classification
    rows = table.rows if certificates else tuple(replace(r, certificate=None) for r in table.rows)
    per_delay: dict[str, int | None] = {}
    problems = []
    for T in table.delays:
        at = [r for r in rows if r.delay == T]
        stable = sorted(r.n for r in at if r.verdict == "stable")
        per_delay[str(T)] = min(stable) if stable else None
        problems += [f"ring:{r.n} q={r.q} T={T}: {r.verdict} not certified" for r in at
                     if r.certificate is None or not r.certificate.certified]
    ring3 = [r for r in rows if r.n == 3]
    ring4 = [r for r in rows if r.n == 4]
    details: dict = {
        "smallest_n_per_delay": per_delay, "rows": [r.as_json() for r in rows],
        "ring3": "unstable at every delay (certified real root > 0)" if all(
            r.verdict == "unstable" for r in ring3) else "not unstable everywhere",
        "ring4": ("degenerate at every delay: edge angle 90 deg, extra zero roots beyond the 5 of symmetry; the "
                  "other roots are in the left half plane" if all(r.verdict == "degenerate" for r in ring4)
                  else "not degenerate everywhere"),
        "gains": "paper's (k_v = 5, k_P = 20, P = 5 I, H of the paper), K_D,i = T k_P |N_i| I",
        "axis": "e_z (frame of the inertias)"}
    if problems:
        return claim.result("inconclusive", details={**details, "problems": problems},
                            message="; ".join(problems[:3]))
    found = {v for v in per_delay.values() if v is not None}
    if None in per_delay.values() or len(found) != 1:
        return claim.result("inconclusive", details=details,
                            message=f"no common smallest ring with a stable twisted state: {per_delay}")
    n = found.pop()
    worst = max(r.spectral_abscissa for r in rows if r.n == n and r.verdict == "stable")
    return claim.result("proved", certificate="exact", samples=len(rows), worst_margin=-worst, details=details,
                        message=(f"ring:{n} (q = 1, edge angle {360 / n:g} deg) is the smallest ring with a locally "
                                 f"stable twisted state at T = {', '.join(per_delay)} s (largest abscissa "
                                 f"{worst:.4g}; certified by an argument-principle count); ring:3 q=1 is unstable "
                                 f"(certified root > 0), ring:4 q=1 degenerate (90 deg edges: Delta(0) has nullity "
                                 "8 > 5 exactly)"))


# ---------------------------------------------------------------- theorem2.remark_restrictive

def replay_basin_case(case: dict) -> dict:
    """Re-run a saved basin case (same n, delay, samples and seed) and return its counts."""
    return basin_run(int(case["n"]), float(case["delay"]), int(case["samples"]), int(case["seed"])).as_json()


#: the fields of a basin row the remark's details show per ring
_PER_RING = ("n", "delay", "samples", "synchronized", "assumption_at_t0", "synchronized_failed_at_t0", "failed_at_t0")


def _per_ring(row: BasinRow) -> dict:
    return {k: getattr(row, k) for k in _PER_RING}


def check_remark(budget: Budget, *, basins: Basins, sync_counted: bool = True) -> ClaimResult:
    """``sync_counted=False`` counts no run as synchronized (a mutant: a synchronization classification that
    always says no)."""
    claim = REMARK
    rows = basins.rows if sync_counted else tuple(replace(r, synchronized=0, synchronized_failed_at_t0=0)
                                                  for r in basins.rows)
    pool = basins.pooled if sync_counted else pool_basins(rows)
    settings = basins.settings
    details = {"pooled": pool.as_json(), "settings": settings.as_json(), "per_ring": [_per_ring(r) for r in rows],
               "reading": ("'somewhat restrictive' measured: the assumption rarely holds at t = 0 for random starts, "
                           "and most starts that violate it still synchronize")}
    lo_sync, hi_sync = pool.sync_given_failed_wilson
    hi_held = pool.assumption_wilson[1]
    N = pool.starts
    rate = "n/a" if pool.sync_given_failed is None else f"{pool.sync_given_failed:.3f}"
    msg = (f"{N} Haar-random starts on ring:{settings.ns[0]}..{settings.ns[-1]} at T = "
           f"{', '.join(f'{t:g}' for t in settings.delays)} s: the assumption holds at t = 0 for "
           f"{pool.assumption_at_t0} (Wilson 95% upper bound {hi_held:.3f}); of the {pool.failed_at_t0} that "
           f"violate it, {pool.synchronized_failed_at_t0} synchronize ({rate}, "
           f"Wilson 95% [{lo_sync:.3f}, {hi_sync:.3f}])")
    if lo_sync > 0.5 and hi_held < 0.5:
        return claim.result("holds-on-samples", samples=N, seed=budget.seed, worst_margin=lo_sync - 0.5,
                            tolerance=0.5, details=details, message=msg)
    if hi_sync < 0.5:
        worst = min(rows, key=lambda r: r.synchronized_failed_at_t0 / max(1, r.failed_at_t0))
        case = {"kind": BASIN_CASE, "claim": claim.id, "n": worst.n, "delay": worst.delay,
                "samples": worst.samples, "seed": worst.seed, "expected": worst.as_json()}
        return claim.result("violated", samples=N, seed=budget.seed, worst_margin=hi_sync - 0.5, tolerance=0.5,
                            counterexample=case, certificate="numerical", details=details,
                            message=msg + ": most starts that violate the assumption do not synchronize")
    return claim.result("inconclusive", samples=N, seed=budget.seed, details=details, message=msg)


# ---------------------------------------------------------------- the specs

TWISTED = Claim(
    id="cyclic.twisted_equilibrium", source="finding", group="theorems", equation="Thm 2",
    statement="finding: on ring:n every twisted state R_i = exp(2 pi q i / n S(a)), w = 0 is an equilibrium of "
              "(1), (2), (6), for every gain, inertia and delay (so without the assumption synchronization is not "
              "achieved from every initial condition)",
    latex=(r"R_i=\exp\!\left(\tfrac{2\pi q i}{n} S(a)\right),\ \omega_i=0:\ \sum_{j\in\mathcal{N}_i}"
           + skew_vee(r"R_j^\top R_i") + r"=0,\ \dot R_i=0,\ \dot\omega_i=0"),
    method="sympy: the closed-loop right-hand side at w = 0 reduced to 0 modulo cos^2 + sin^2 = 1 and |a| = 1",
    check=check_twisted_equilibrium, requires=("twisted_proof",),
    mutants=(Mutant("both neighbours on the same side", {"neighbours_same_side": True}, expect=("inconclusive",),
                    why="neighbours at theta + alpha and theta + alpha: not an equilibrium, the residuals do not "
                        "reduce to 0"),))
SMALLEST = Claim(
    id="cyclic.smallest_stable_twisted", source="finding", group="stability", equation="Thm 2",
    statement="finding: the smallest ring with a locally stable twisted state at the paper's gains under the rule "
              "(T = 0.5, 1, 2, 4 s); ring:3 and ring:4 classified",
    latex=r"\min\{n : \exists q,\ \alpha(\text{twisted}_{n,q}) < 0\}",
    method="spectra of the linearization about each twisted state (exact Fourier split), certified in ball "
           "arithmetic (Krawczyk enclosure for unstable, argument-principle count for stable)",
    check=check_smallest_stable, requires=("twisted_classification",),
    mutants=(Mutant("the certificates dropped", {"certificates": False}, expect=("inconclusive",),
                    why="the numerical spectra alone: an estimate never certifies a verdict, so nothing is proved"),))
REMARK = Claim(
    id="theorem2.remark_restrictive", source="paper", group="theorems", equation="Thm 2 (remark)",
    statement="the remark after Theorem 2: the positive-definiteness assumption is somewhat restrictive (random "
              "starts rarely meet it, yet synchronize anyway)",
    latex=(r"\Pr\left[\text{sync}\mid\exists\, i,l:\ R_l^\top R_i+R_i^\top R_l\not\succ 0\text{ at }t=0\right]"
           r">\tfrac12"),
    method="Haar-random starts on ring:3..12 at T = 0.5, 1, 2 s, rule gains, rest history: P(assumption at t = 0) "
           "and P(synchronized | assumption fails at t = 0) with Wilson 95% intervals",
    check=check_remark, requires=("basins",), replayers={BASIN_CASE: replay_basin_case}, sampling="grid",
    mutants=(Mutant("nothing synchronizes", {"sync_counted": False}, expect=("violated",),
                    why="a synchronization classification that always says no: most starts that violate the "
                        "assumption then fail to synchronize, with a replayable basin case"),))

CLAIMS = (TWISTED, SMALLEST, REMARK)
