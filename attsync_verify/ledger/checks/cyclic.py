"""Cyclic graphs: twisted equilibria exactly, their stability, and how often Theorem 2's assumption matters.

Claims
------
``cyclic.twisted_equilibrium`` (finding): every twisted ring state ``R_i = exp(2 pi q i / n S(a))``,
``w = 0`` is an equilibrium of (1), (2), (6) for every gain, inertia and delay; ``proved`` by sympy
(``certificate: exact``). It contradicts "synchronization for every initial condition" without
Theorem 2's assumption: a run started there never synchronizes.

``cyclic.smallest_stable_twisted`` (finding): for the twist axis ``e_z``, the smallest ring whose
linearization about a twisted state decides that it is locally stable, at the paper's gains under the
rule, at every delay of {0.5, 1, 2, 4} s, with ring:3 and ring:4 classified. Every verdict is certified:
unstable by a Krawczyk enclosure of a root in ``Re s > 0``; stable by an argument-principle count in
ball arithmetic of the roots in ``Re s >= -delta`` that finds only those in the square of half-width
``delta / 2`` around 0, as many there, block by block, as the exact nullity of ``Delta(0)``
(:func:`~attsync_verify.analysis.certified.twisted_nullity`, resting on the sympy lemma
:func:`~attsync_verify.analysis.symbolic.equilibria.twisted_kernel_proof`): a kernel of dimension m
makes ``det Delta`` vanish to order >= m at 0, so a count of m says the roots there are exactly the
symmetry zeros, semisimple; degenerate by the exact rational rank of ``Delta(0)`` (a kernel beyond the
5 symmetry directions: the linearization does not decide). ``certificate: exact``. "Decides stable"
means: every non-zero root in ``Re s < 0`` and the zero roots exactly those of the manifold of
equilibria. ring:4 is degenerate, so the claim says "whose linearization decides": it does not say that
ring:4's twisted state is unstable. Other axes are not certified (with the paper's anisotropic H the
spectrum depends on the axis).

``cyclic.ring4_twisted_unstable`` (finding): ring:4's twisted state, which its linearization does not
decide, is not stable. Exact part: on the curve of rest states with edge angles ``pi/2 + (t, t, t, -3t)``
(tending to it as ``t -> 0``) the potential ``k_P sum (1 - cos)`` is ``4 k_P sin^3 t`` below it, negative
for ``t < 0``. Numerical part: the runs from ``t = -0.04, -0.02, -0.01`` at each delay leave it (an edge
10 deg from 90) and synchronize. The LaSalle argument that makes leaving certain under the W rule is
stated, not machine-checked, so the verdict is ``holds-on-samples`` (grid sampling), never ``proved``.

``cyclic.only_q1_stable`` (finding): for the twist axis ``e_z`` at the paper's gains under the rule, the
only locally stable twisted states on ring:3..12 at the table's delays (T = 0.5, 1 s at the quick and
default levels, 0.5..4 s at the thorough level) are q = 1 on n >= 5. ``holds-on-samples`` over that grid:
ring:3..5 are certified in ball arithmetic (the classification), ring:6..12 numerical (collocation, with
an error estimate); nothing is claimed for n > 12, other delays, gains or axes.

``theorem2.remark_restrictive`` (paper): the remark after Theorem 2 says its condition "seems somewhat
restrictive", and that is all it says. Measured meaning: Haar-random starts on rings rarely meet it at t = 0:
``holds-on-samples`` when, pooled over the measured rings and delays, the Wilson 95% upper bound of
P(assumption holds at t = 0) is below 1/2; ``violated`` (with a replayable basin case) when its lower bound is
above 1/2.

``cyclic.sync_without_assumption`` (finding): the toolkit's own result beside the remark: most starts that violate
the assumption at t = 0 still synchronize. ``holds-on-samples`` when the pooled Wilson 95% lower bound of
P(synchronized | assumption fails at t = 0) exceeds 1/2; ``violated`` (a replayable basin case) when a majority of
the violating starts does not synchronize.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...analysis import certified as ce
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.base import freeze
from ..evidence.cyclic import (
    RING4_LEAVE_DEG,
    BasinRow,
    Basins,
    CountCertificate,
    Ring4Nonlinear,
    TwistedProof,
    TwistedRow,
    TwistedTable,
    basin_run,
    pool_basins,
)
from ..notation import skew_vee
from ..schema import sampling_record, sampling_words

__all__ = ["CLAIMS", "TWISTED", "SMALLEST", "RING4", "ONLY_Q1", "REMARK", "SYNC_ANYWAY", "BASIN_CASE",
           "RING4_ARGUMENT", "check_only_q1", "check_twisted_equilibrium", "check_smallest_stable",
           "check_ring4_unstable", "check_remark", "check_sync_anyway", "replay_basin_case"]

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

def _stable_problems(row: TwistedRow, lemma_proved: bool, nullity_offset: int) -> list[str]:
    """Why the stable verdict of ``row`` is not certified ([] when it is): the argument-principle count must
    hold, and the roots it finds in the square around 0 must be, block by block, the exact nullity of
    ``Delta(0)`` (:func:`~attsync_verify.analysis.certified.twisted_nullity`, from the sympy lemma)."""
    cert = row.certificate
    name = f"ring:{row.n} q={row.q} T={row.delay}"
    if not isinstance(cert, CountCertificate) or not cert.certified:
        return [f"{name}: stable not certified"]
    expected = list(ce.twisted_nullity(row.n, row.q))
    expected[0] += nullity_offset
    out = []
    if list(cert.origin_per_block) != expected:
        out.append(f"{name}: {list(cert.origin_per_block)} roots in the square around 0 per block, the exact nullity "
                   f"of Delta(0) is {expected}")
    if not lemma_proved:
        out.append(f"{name}: the lemma on the kernel of Delta(0) is not proved")
    return out


def check_smallest_stable(budget: Budget, *, twisted_classification: TwistedTable, certificates: bool = True,
                          nullity_offset: int = 0, kernel_mutant: bool = False) -> ClaimResult:
    """``certificates=False`` reads the rows without their certificates (a mutant: an estimate never
    certifies a verdict); ``nullity_offset`` miscounts the exact nullity of ``Delta(0)`` in mode 0 (a mutant:
    the roots at 0 are then not the symmetry zeros); ``kernel_mutant`` uses the deliberately wrong lemma on the
    kernel of ``Delta(0)`` (a mutant: the proof fails, so no stable verdict is certified)."""
    del budget  # the classification is the same at every level (it decides the verdict)
    claim = SMALLEST
    table = twisted_classification
    rows = table.rows if certificates else tuple(replace(r, certificate=None) for r in table.rows)
    lemma = table.kernel_lemma
    if kernel_mutant:
        from ...analysis.symbolic.equilibria import twisted_kernel_proof  # sympy: only for the mutant

        lemma = freeze(twisted_kernel_proof(mutant=True))
    lemma_proved = lemma is not None and lemma["verdict"] == "proved"
    per_delay: dict[str, int | None] = {}
    problems = []
    for T in table.delays:
        at = [r for r in rows if r.delay == T]
        stable = sorted(r.n for r in at if r.verdict == "stable")
        per_delay[str(T)] = min(stable) if stable else None
        for r in at:
            if r.verdict == "stable":
                problems += _stable_problems(r, lemma_proved, nullity_offset)
            elif r.certificate is None or not r.certificate.certified:
                problems.append(f"ring:{r.n} q={r.q} T={T}: {r.verdict} not certified")
    ring3 = [r for r in rows if r.n == 3]
    ring4 = [r for r in rows if r.n == 4]
    details: dict = {
        "smallest_n_per_delay": per_delay, "rows": [r.as_json() for r in rows],
        "ring3": "unstable at every delay (certified real root > 0)" if all(
            r.verdict == "unstable" for r in ring3) else "not unstable everywhere",
        "ring4": ("degenerate at every delay: edge angle 90 deg, extra zero roots beyond the 5 of symmetry; the "
                  "other roots are in the left half plane; the linearization does not decide it (its nonlinear "
                  "verdict: cyclic.ring4_twisted_unstable)"
                  if all(r.verdict == "degenerate" for r in ring4) else "not degenerate everywhere"),
        "gains": "paper's (k_v = 5, k_P = 20, P = 5 I, H of the paper), K_D,i = T k_P |N_i| I",
        "axis": ("the twist axis e_z only (frame of the inertias): with the paper's anisotropic H the spectrum depends "
                 "on the axis, and other axes are not certified"),
        "decides": ("stable: every non-zero root in Re s < -delta (argument-principle count) and the roots in the "
                    "square |Re s|, |Im s| <= delta / 2 exactly the exact nullity of Delta(0), which is the 5 "
                    "symmetry directions; unstable: a certified root in Re s > 0; degenerate (the linearization does "
                    "not decide): an exact kernel of Delta(0) beyond the symmetry"),
        "kernel_lemma": None if lemma is None else {"verdict": lemma["verdict"], "statement": lemma["statement"]}}
    if problems:
        return claim.result("inconclusive", details={**details, "problems": problems},
                            message="; ".join(problems[:3]))
    found = {v for v in per_delay.values() if v is not None}
    if None in per_delay.values() or len(found) != 1:
        return claim.result("inconclusive", details=details,
                            message=f"no common smallest ring with a stable twisted state: {per_delay}")
    n = found.pop()
    worst = max(r.spectral_abscissa for r in rows if r.n == n and r.verdict == "stable")
    null = next(r.certificate.nullity for r in rows if r.n == n and isinstance(r.certificate, CountCertificate))
    return claim.result("proved", certificate="exact", samples=len(rows), worst_margin=-worst, details=details,
                        message=(f"for the twist axis e_z: ring:{n} (q = 1, edge angle {360 / n:g} deg) is the "
                                 "smallest ring whose linearization decides that a twisted state is locally stable, "
                                 f"at T = {', '.join(per_delay)} s (largest abscissa {worst:.4g}; certified by an "
                                 f"argument-principle count, its {null} roots at 0 exactly the nullity of Delta(0), "
                                 "the symmetry directions); ring:3 q=1 is unstable (certified root > 0); ring:4 q=1 is "
                                 "degenerate (90 deg edges: Delta(0) has nullity 8 > 5 exactly), which its "
                                 "linearization does not decide"))


# ---------------------------------------------------------------- cyclic.ring4_twisted_unstable

RING4_ARGUMENT = (
    "a hand argument, not machine-checked: under the W rule strictly (K_D,i + P_i > k_P T |N_i| I, true at these "
    "gains: the margin is P_i = 5 I) W is non-increasing and dW/dt < 0 where w != 0; at a rest state with its "
    "constant history W is the potential. If the run from a curve state with t < 0 stayed in a small neighbourhood "
    "of the twisted state, its omega-limit set (LaSalle-Krasovskii) would consist of equilibria near it, where the "
    "potential (real-analytic, constant on the connected pieces of its critical set through the state) equals the "
    "twisted state's value; but W stays at most its start, 4 k_P sin^3 t below that value. So every such run leaves "
    "the neighbourhood, and the curve states tend to the twisted state as t -> 0: it is not Lyapunov stable")


def check_ring4_unstable(budget: Budget, *, ring4_nonlinear: Ring4Nonlinear, power: int = 3) -> ClaimResult:
    """``power``: the exponent of the closed-form potential drop ``4 k_P sin^power t`` the starts are held to (a
    mutant: ``power = 2`` is not the drop of these states, so they are not the states the argument is about)."""
    seed = budget.seed  # the same runs at every level; the row records the run's seed like every sampled row
    claim = RING4
    ev = ring4_nonlinear
    runs = ev.runs
    details: dict = {
        "curve": "rest states about e_z with edge angles pi/2 + (t, t, t, -3 t), t < 0, tending to twisted:1 on ring:4",
        "identity": "k_P sum_edges (1 - cos angle) = 4 k_P + 4 k_P sin^3 t (1 - cos(pi/2 + x) = 1 + sin x, "
                    "3 sin t - sin 3t = 4 sin^3 t): below the twisted state's 4 k_P for every t < 0",
        "argument": RING4_ARGUMENT, "runs": [r.as_json() for r in runs],
        "method": (f"rest-history runs (dt = {runs[0].dt if runs else None}, t_end = "
                   f"{runs[0].t_end if runs else None} s) at the paper's gains under the rule; 'leaves': an edge "
                   f"{RING4_LEAVE_DEG:g} deg from 90"),
        "space": (f"t in {{{', '.join(f'{t:g}' for t in ev.curve)}}} rad x T in "
                  f"{{{', '.join(f'{T:g}' for T in ev.delays)}}} s")}
    bad_identity = [r for r in runs if not abs(r.potential_drop - 4.0 * ev.k_P * np.sin(r.t) ** power)
                    <= 1e-9 * max(1.0, abs(r.potential_drop))]
    if bad_identity or not runs:
        r0 = bad_identity[0] if bad_identity else None
        return claim.result("inconclusive", details=details, message=(
            "no runs" if r0 is None else
            f"the start at t = {r0.t:g} has potential drop {r0.potential_drop:.6g}, not 4 k_P sin^{power} t = "
            f"{4.0 * ev.k_P * np.sin(r0.t) ** power:.6g}: not the states the argument is about"))
    stayed = [r for r in runs if r.leaves_at is None or not r.synchronized or not r.potential_drop < 0]
    if stayed:
        r0 = stayed[0]
        return claim.result("inconclusive", samples=len(runs), details=details, message=(
            f"the run from t = {r0.t:g} at T = {r0.delay:g} s did not leave the twisted state and synchronize by "
            f"{r0.t_end:g} s (ends: {r0.state})"))
    last = max(r.leaves_at for r in runs if r.leaves_at is not None)
    closest = min(r.start_deviation_deg for r in runs)
    return claim.result("holds-on-samples", samples=len(runs), seed=seed, worst_margin=runs[0].t_end - last,
                        details=details,
                        message=(f"ring:4's twisted state (q = 1, 90 deg edges, twist axis e_z) is not stable: rest "
                                 "states on a curve into it have potential exactly 4 k_P sin^3 t below it (t < 0), "
                                 f"and every run from them ({closest:.3g} to "
                                 f"{max(r.start_deviation_deg for r in runs):.3g} deg from it) leaves it (by "
                                 f"{last:g} s) and synchronizes at T = {', '.join(f'{T:g}' for T in ev.delays)} s "
                                 "(numerical); under the W rule a LaSalle argument (stated, not machine-checked) "
                                 "makes that leaving certain"))


# ---------------------------------------------------------------- cyclic.only_q1_stable

def check_only_q1(budget: Budget, *, twisted_table: TwistedTable, twisted_classification: TwistedTable,
                  relabel: tuple[tuple[int, int, str], ...] = ()) -> ClaimResult:
    """``relabel``: ``(n, q, verdict)`` triples that replace the table's verdict of ``twisted:q`` on ``ring:n`` at
    every delay (a mutant: a stable state with q >= 2 must not pass)."""
    seed = budget.seed  # a fixed grid, no random stream; the row records the run's seed like every sampled row
    claim = ONLY_Q1
    table, cls = twisted_table, twisted_classification
    swap = {(n, q): v for n, q, v in relabel}
    rows = tuple(replace(r, verdict=swap[(r.n, r.q)]) if (r.n, r.q) in swap else r for r in table.rows)
    expected = {(n, 1) for n in table.ns if n >= 5}
    wrong = [r for r in rows if (r.verdict == "stable") != ((r.n, r.q) in expected) and r.verdict != "degenerate"]
    degenerate = sorted({(r.n, r.q) for r in rows if r.verdict == "degenerate"})
    close = [r for r in rows if r.verdict != "degenerate" and not abs(r.spectral_abscissa) > 10 * r.error_estimate]
    certified = [r for r in cls.rows if r.certificate is not None and r.certificate.certified]
    keys = {(c.n, c.q, c.delay) for c in certified}
    numerical = [r for r in rows if (r.n, r.q, r.delay) not in keys]
    space = (f"every twisted state q = 1 .. < n/2 on ring:{table.ns[0]}..{table.ns[-1]} x T in "
             f"{{{', '.join(f'{t:g}' for t in table.delays)}}} s, the paper's gains with K_D,i = T k_P |N_i| I, twist "
             "axis e_z")
    details: dict = {
        "space": space, "ns": list(table.ns), "delays": list(table.delays),
        "certified": sorted({f"ring:{r.n} q={r.q} T={r.delay:g}" for r in certified}),
        "numerical": (f"{len(numerical)} of the {len(rows)} (n, q, T) spectra: collocation + Newton with an error "
                      "estimate, not certified in ball arithmetic"),
        "degenerate": [f"ring:{n} q={q}" for n, q in degenerate],
        "not_covered": "n > 12, other delays, other gains, other twist axes"}
    if wrong:
        r = wrong[0]
        return claim.result("inconclusive", samples=len(rows), details=details, message=(
            f"ring:{r.n} q={r.q} at T = {r.delay:g} s is {r.verdict} (abscissa {r.spectral_abscissa:.4g}): not "
            "'only q = 1 on n >= 5'"))
    if close:
        r = close[0]
        return claim.result("inconclusive", samples=len(rows), details=details, message=(
            f"ring:{r.n} q={r.q} at T = {r.delay:g} s: abscissa {r.spectral_abscissa:.3g} within 10x its error "
            f"estimate {r.error_estimate:.1e} of 0"))
    worst = min(abs(r.spectral_abscissa) for r in rows if r.verdict != "degenerate")
    n_cert = len(keys)
    return claim.result(
        "holds-on-samples", samples=len(rows), seed=seed, worst_margin=worst, details=details,
        message=(f"for the twist axis e_z, at the paper's gains with K_D,i = T k_P |N_i| I: on ring:{table.ns[0]}.."
                 f"{table.ns[-1]} at T = {', '.join(f'{t:g}' for t in table.delays)} s the only locally stable "
                 f"twisted states are q = 1 on n >= 5 (smallest |abscissa| {worst:.3g}; "
                 f"{', '.join(f'ring:{n} q={q}' for n, q in degenerate) or 'none'} degenerate); certified in ball "
                 f"arithmetic on ring:{', '.join(str(n) for n in cls.ns)} ({n_cert} (n, q, T) states at T = "
                 f"{', '.join(f'{t:g}' for t in cls.delays)} s), numerical elsewhere"))


# ---------------------------------------------------------------- theorem2.remark_restrictive

def replay_basin_case(case: dict) -> dict:
    """Re-run a saved basin case (same n, delay, samples and seed) and return its counts."""
    return basin_run(int(case["n"]), float(case["delay"]), int(case["samples"]), int(case["seed"])).as_json()


#: the fields of a basin row the remark's details show per ring
_PER_RING = ("n", "delay", "samples", "synchronized", "assumption_at_t0", "synchronized_failed_at_t0", "failed_at_t0")


def _per_ring(row: BasinRow) -> dict:
    return {k: getattr(row, k) for k in _PER_RING}


def _basin_rows(basins: Basins, *, sync_counted: bool, assumption_counted: bool) -> tuple[BasinRow, ...]:
    """The basin rows, or (mutants) rows in which no run counts as synchronized (``sync_counted`` False) or every
    start counts as meeting the assumption at t = 0 (``assumption_counted`` False)."""
    rows = basins.rows
    if not sync_counted:
        rows = tuple(replace(r, synchronized=0, synchronized_failed_at_t0=0) for r in rows)
    if not assumption_counted:
        rows = tuple(replace(r, assumption_at_t0=r.samples, failed_at_t0=0, synchronized_failed_at_t0=0) for r in rows)
    return rows


def _basin_details(basins: Basins, rows: tuple[BasinRow, ...], reading: str) -> dict:
    pool = pool_basins(rows)
    return {"pooled": pool.as_json(), "settings": basins.settings.as_json(), "per_ring": [_per_ring(r) for r in rows],
            "reading": reading}


def _basin_case(claim: Claim, worst: BasinRow) -> dict:
    return {"kind": BASIN_CASE, "claim": claim.id, "n": worst.n, "delay": worst.delay, "samples": worst.samples,
            "seed": worst.seed, "expected": worst.as_json()}


def _proportion(res: ClaimResult, claim: Claim) -> ClaimResult:
    """A sampled basin row says how it was sampled (:func:`~attsync_verify.ledger.schema.sampling_record`: random
    Haar draws) without the 3/N bound: that bound is for zero failures in N draws, and these rows estimate a
    proportion (some draws go each way) with its Wilson 95% interval, which the message states."""
    if res.verdict != "holds-on-samples":
        return res
    N = int(res.samples or 0)
    record = sampling_record("random", N, res.seed, claim.method, proportion=True)
    msg = f"{res.message.rstrip().rstrip('.')}. {sampling_words(record)}"
    return replace(res, details={**res.details, "sampling": record}, message=msg)


def _starts(basins: Basins, N: int) -> str:
    st = basins.settings
    return (f"{N} Haar-random starts on ring:{st.ns[0]}..{st.ns[-1]} at T = {', '.join(f'{t:g}' for t in st.delays)} s "
            "(rule gains, w = 0, rest history)")


def check_remark(budget: Budget, *, basins: Basins, assumption_counted: bool = True) -> ClaimResult:
    """The remark's words: Theorem 2's condition "seems somewhat restrictive", measured as how rarely it holds at
    t = 0 over Haar-random starts: ``holds-on-samples`` when the Wilson 95% upper bound of P(assumption at t = 0) is
    below 1/2, ``violated`` (a replayable basin case) when its lower bound is above 1/2, else ``inconclusive``.
    ``assumption_counted=False`` (a mutant) counts every start as meeting the assumption."""
    claim = REMARK
    rows = _basin_rows(basins, sync_counted=True, assumption_counted=assumption_counted)
    pool = pool_basins(rows)
    details = _basin_details(basins, rows, "'somewhat restrictive' measured: the fraction of Haar-random starts that "
                                           "meet the assumption at t = 0 (all pairs within 90 deg) is small")
    lo_held, hi_held = pool.assumption_wilson
    N = pool.starts
    msg = (f"{_starts(basins, N)}: the assumption holds at t = 0 for {pool.assumption_at_t0} "
           f"(Wilson 95% [{lo_held:.3f}, {hi_held:.3f}]): it is rarely met, as the remark says; whether the starts "
           "that violate it synchronize anyway is the finding cyclic.sync_without_assumption")
    if hi_held < 0.5:
        return _proportion(claim.result("holds-on-samples", samples=N, seed=budget.seed, worst_margin=0.5 - hi_held,
                                        tolerance=0.5, details=details, message=msg), claim)
    if lo_held > 0.5:
        worst = max(rows, key=lambda r: r.assumption_at_t0 / max(1, r.samples))
        return claim.result("violated", samples=N, seed=budget.seed, worst_margin=0.5 - lo_held, tolerance=0.5,
                            counterexample=_basin_case(claim, worst), certificate="numerical", details=details,
                            message=f"{_starts(basins, N)}: the assumption holds at t = 0 for {pool.assumption_at_t0} "
                                    f"(Wilson 95% [{lo_held:.3f}, {hi_held:.3f}]): most starts meet it, so it is not "
                                    "restrictive on these starts")
    return claim.result("inconclusive", samples=N, seed=budget.seed, details=details, message=msg)


def check_sync_anyway(budget: Budget, *, basins: Basins, sync_counted: bool = True) -> ClaimResult:
    """Most starts that violate the assumption at t = 0 still synchronize: ``holds-on-samples`` when the pooled
    Wilson 95% lower bound of P(synchronized | assumption fails at t = 0) exceeds 1/2, ``violated`` (a replayable
    basin case) when its upper bound is below 1/2. ``sync_counted=False`` counts no run as synchronized (a mutant:
    a synchronization classification that always says no)."""
    claim = SYNC_ANYWAY
    rows = _basin_rows(basins, sync_counted=sync_counted, assumption_counted=True)
    pool = pool_basins(rows)
    details = _basin_details(basins, rows, "the toolkit's finding beside the remark: starts that violate the "
                                           "assumption at t = 0 mostly synchronize anyway")
    lo_sync, hi_sync = pool.sync_given_failed_wilson
    N = pool.failed_at_t0
    rate = "n/a" if pool.sync_given_failed is None else f"{pool.sync_given_failed:.3f}"
    msg = (f"{_starts(basins, pool.starts)}: of the {N} that violate the assumption at t = 0, "
           f"{pool.synchronized_failed_at_t0} synchronize ({rate}, Wilson 95% [{lo_sync:.3f}, {hi_sync:.3f}])")
    if lo_sync > 0.5:
        return _proportion(claim.result("holds-on-samples", samples=N, seed=budget.seed, worst_margin=lo_sync - 0.5,
                                        tolerance=0.5, details=details, message=msg), claim)
    if hi_sync < 0.5:
        worst = min(rows, key=lambda r: r.synchronized_failed_at_t0 / max(1, r.failed_at_t0))
        return claim.result("violated", samples=N, seed=budget.seed, worst_margin=hi_sync - 0.5, tolerance=0.5,
                            counterexample=_basin_case(claim, worst), certificate="numerical", details=details,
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
    statement="finding: for the twist axis e_z, the smallest ring whose linearization about a twisted state decides "
              "that it is locally stable, at the paper's gains under the rule (T = 0.5, 1, 2, 4 s); ring:3 and "
              "ring:4 classified (ring:4 is degenerate: its linearization does not decide it)",
    latex=(r"\min\{n : \exists q,\ \alpha(\text{twisted}_{n,q}, a = e_z) < 0,\ "
           r"\#\{\text{roots near } 0\} = \dim\ker\Delta(0) = 5\}"),
    method="spectra of the linearization about each twisted state (exact Fourier split), certified in ball "
           "arithmetic (Krawczyk enclosure for unstable; for stable, an argument-principle count whose roots near 0 "
           "equal the exact nullity of Delta(0) from a sympy lemma; the exact rank of Delta(0) for degenerate)",
    check=check_smallest_stable, requires=("twisted_classification",),
    mutants=(Mutant("the certificates dropped", {"certificates": False}, expect=("inconclusive",),
                    why="the numerical spectra alone: an estimate never certifies a verdict, so nothing is proved"),
             Mutant("the nullity of Delta(0) miscounted", {"nullity_offset": 1}, expect=("inconclusive",),
                    why="one more zero root expected in mode 0 than the lemma gives: the roots counted near 0 are "
                        "then not the symmetry zeros, so the stable verdict is not certified"),
             Mutant("the kernel lemma with a flipped sign", {"kernel_mutant": True}, expect=("inconclusive",),
                    why="the eigenvalues of Delta_k(0) swapped: sympy does not reduce the residuals to 0, the nullity "
                        "is unproved and no stable verdict is certified")))
RING4 = Claim(
    id="cyclic.ring4_twisted_unstable", source="finding", group="stability", equation="Thm 2",
    statement="finding: ring:4's twisted state (q = 1, 90 deg edges, twist axis e_z), which its linearization does "
              "not decide, is not stable at the paper's gains under the rule (T = 0.5, 1, 2, 4 s): rest states "
              "arbitrarily close to it have a lower potential, and the runs from them leave it",
    latex=(r"U\big(\tfrac{\pi}{2}+(t,t,t,-3t)\big)-U(\text{twisted}_{4,1})=4k_P\sin^3 t<0\ (t<0)"
           r"\ \Rightarrow\ \text{twisted}_{4,1}\ \text{not stable}"),
    method="the exact potential drop 4 k_P sin^3 t on a curve of rest states into the state; rest-history runs "
           "from three points of the curve at four delays; a LaSalle argument under the W rule (stated, not "
           "machine-checked)",
    check=check_ring4_unstable, requires=("ring4_nonlinear",), sampling="grid",
    mutants=(Mutant("the drop with sin^2", {"power": 2}, expect=("inconclusive",),
                    why="4 k_P sin^2 t > 0 is not the drop of these starts (it is 4 k_P sin^3 t < 0): they are not "
                        "the states the argument is about"),))
ONLY_Q1 = Claim(
    id="cyclic.only_q1_stable", source="finding", group="stability", equation="Thm 2",
    statement="finding: for the twist axis e_z, at the paper's gains under the rule (K_D,i = T k_P |N_i| I), the "
              "only locally stable twisted states on ring:3..12 at the table's delays are q = 1 on n >= 5; "
              "certified on ring:3..5, numerical on ring:6..12; nothing is claimed for n > 12",
    latex=(r"\{(n,q):\ \alpha(\text{twisted}_{n,q}, a=e_z)<0,\ 3\le n\le 12\}=\{(n,1):\ 5\le n\le 12\}"),
    method="spectra of the linearization about every twisted state on ring:3..12 (exact Fourier split, collocation "
           "+ Newton with an error estimate); ring:3..5 also certified in ball arithmetic (cyclic.smallest_stable_"
           "twisted's classification)",
    check=check_only_q1, requires=("twisted_table", "twisted_classification"), sampling="grid",
    mutants=(Mutant("ring:12 q = 2 said stable", {"relabel": ((12, 2, "stable"),)}, expect=("inconclusive",),
                    why="a stable state with q >= 2 is not 'only q = 1': the finding must not pass"),
             Mutant("ring:5 q = 1 said unstable", {"relabel": ((5, 1, "unstable"),)}, expect=("inconclusive",),
                    why="q = 1 on n = 5 not stable: the set of stable states is then not the one stated"),))
_BASIN_METHOD = "Haar-random starts on ring:3..12 at T = 0.5, 1, 2 s, rule gains, rest history"
REMARK = Claim(
    id="theorem2.remark_restrictive", source="paper", group="theorems", equation="Thm 2 (remark)",
    statement="the remark after Theorem 2: the sufficient condition (R_l^T R_i + R_i^T R_l > 0 for all i, l) seems "
              "somewhat restrictive (measured: random starts rarely meet it at t = 0)",
    latex=r"\Pr\left[R_l^\top R_i+R_i^\top R_l\succ 0\ \forall i,l\text{ at }t=0\right]<\tfrac12",
    method=_BASIN_METHOD + ": P(assumption at t = 0) with its Wilson 95% interval",
    check=check_remark, requires=("basins",), replayers={BASIN_CASE: replay_basin_case}, sampling="random",
    mutants=(Mutant("every start counted as meeting the assumption", {"assumption_counted": False},
                    expect=("violated",),
                    why="an assumption test that always says yes: the assumption then holds at every start, it is "
                        "not restrictive, and the check must say so with a replayable basin case"),))
SYNC_ANYWAY = Claim(
    id="cyclic.sync_without_assumption", source="finding", group="theorems", equation="Thm 2 (remark)",
    statement="most Haar-random starts on rings that violate Theorem 2's assumption at t = 0 synchronize anyway "
              "(rule gains, rest history)",
    latex=(r"\Pr\left[\text{sync}\mid\exists\, i,l:\ R_l^\top R_i+R_i^\top R_l\not\succ 0\text{ at }t=0\right]"
           r">\tfrac12"),
    method=_BASIN_METHOD + ": P(synchronized | assumption fails at t = 0) with its Wilson 95% interval",
    check=check_sync_anyway, requires=("basins",), replayers={BASIN_CASE: replay_basin_case}, sampling="random",
    mutants=(Mutant("nothing synchronizes", {"sync_counted": False}, expect=("violated",),
                    why="a synchronization classification that always says no: most starts that violate the "
                        "assumption then fail to synchronize, with a replayable basin case"),))

CLAIMS = (TWISTED, SMALLEST, RING4, ONLY_Q1, REMARK, SYNC_ANYWAY)
