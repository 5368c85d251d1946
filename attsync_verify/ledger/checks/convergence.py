"""The convergence half of Theorem 1's proof, link by link: the Barbalat chain after (20), the
closed loop (21), the limits (22)-(24) and the "finite increment theorem" (23).

Every link is checked along the runs of the evidence ``convergence_runs`` (trees, gains meeting the
rule, random inertias and gains, several delays; :mod:`attsync_verify.ledger.evidence.convergence`)
against the bound the proof's own argument gives (``B_w``, ``B_tau``, ``B_dw``, ``E(0)``; see
:mod:`attsync_verify.analysis.convergence`), or, for a limit, over the final window of each run:

* a bound link (:class:`BoundLink`, decided by :func:`bound_verdict`) holds on a run when the measured
  supremum is at most the bound; it is violated only when a run exceeds its bound and, re-run at dt, dt/2
  and dt/4, the excess stays above 10x its step-halving estimate (certificate ``numerical``);
* a limit link (:class:`LimitLink`, decided by :func:`limit_verdict`) holds on a run when the quantity
  stays below its threshold over the final window; a run that has not got there is ``inconclusive`` (a
  finite run cannot refute a limit);
* (21) is checked on the densely sampled functional runs: the simulator's torque equals (21)'s right
  side to rounding, and a 4th-order difference of w matches (21) within its step-halving estimate;
* (23) as printed is violated exactly (sympy: ``w_j = 2 pi e_z``, ``T = 1``); its integral form holds;
* the uniform continuity link is ``conditional``: for a rest history with ``w(0) != 0`` the
  delayed velocity jumps at ``t = T``, so ``e_ij`` is discontinuous there (exact: the jump has
  norm ``|w_j(0)|``); Barbalat's lemma on ``[T, oo)`` repairs the argument.

Mutants (on the specs): every bound and limit link is run on ``closed_loop="below-rule"``, the
evidence :func:`~attsync_verify.ledger.evidence.convergence.below_rule_runs` (the paper's first
simulation, K_D,i = 0, from near synchronization), which a bound link must find violated and a limit
link must not pass; (21) with the gyroscopic term's sign flipped must not match.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Literal

import numpy as np

from ...analysis import exact as X
from ...analysis.convergence import eq21_residuals
from ...errors import ConfigError
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.convergence import RUN_KIND, ConvergenceRun, ConvergenceRuns, TailMeasure, below_rule_runs, run_case
from ..evidence.functional import FunctionalRuns
from ..evidence.symbolic import ProofRecord
from ..notation import skew_vee
from .functional_cases import sampling_of_groups

__all__ = ["CLAIMS", "BOUND_CLAIMS", "LIMIT_CLAIMS", "BoundLink", "LimitLink", "Confirmation", "EPS",
           "bound_verdict", "limit_verdict", "confirm_bound", "check_uniform_continuity", "check_eq21", "check_eq23",
           "jump_case", "replay_jump", "replay_eq23", "replay_convergence_run"]

#: thresholds of the limits over the final window (rad/s, rad/s^2, and dimensionless)
EPS: Mapping[str, float] = {"max_w": 1e-3, "max_e": 1e-3, "max_dw": 1e-3, "max_eq22": 1e-3, "max_eq24": 1e-3,
                            "max_eq23_lag": 1e-3}
#: the runs a bound or limit check reads: the evidence (``rule``) or the mutant ``below-rule`` (K_D,i = 0)
ClosedLoop = Literal["rule", "below-rule"]
_RUNS = ("convergence_runs",)
_M = "runs on trees with rule gains (evidence convergence_runs)"
_WINDOW = f"{_M}: final window"
_E = "w_i - R_i^T R_j(t-T) w_j(t-T)"


def _runs(budget: Budget, convergence_runs: ConvergenceRuns, closed_loop: ClosedLoop) -> ConvergenceRuns:
    """The runs a link is checked on: the evidence, or (mutant) the paper's first simulation below the rule."""
    if closed_loop == "rule":
        return convergence_runs
    if closed_loop == "below-rule":
        return below_rule_runs(budget)
    raise ConfigError(f"closed_loop must be rule or below-rule, got {closed_loop!r}")


def runs_sampling(runs: list[ConvergenceRun]) -> dict[str, Any]:
    """How the runs of a convergence row were sampled: one random family per (tree, delay) group of the evidence
    (the tree and the delay are fixed points of the group; its runs draw inertias, gains and starts independently,
    the start families and histories in turn), so each family's 3/N bounds the failure rate on that tree and delay
    only, and none is pooled over trees or delays."""
    counts: dict[str, int] = {}
    for r in runs:
        name = f"{r.graph}, T = {r.delay:g}"
        counts[name] = counts.get(name, 0) + 1
    if len(counts) == 1:
        return {"sampling_kind": "random"}
    return {"sampling_kind": "mixed", "families": [{"family": k, "kind": "random", "N": n} for k, n in counts.items()]}


# --------------------------------------------------------------------------- the bound links
@dataclass(frozen=True)
class BoundLink:
    """A bound of the chain: the ratio(s) of measured supremum to the proof's bound, by the name of the
    quantity (:data:`~attsync_verify.ledger.evidence.convergence.BOUND_QUANTITIES`) and of its ratios."""

    quantity: str
    ratio_keys: tuple[str, ...]
    what: str


@dataclass(frozen=True)
class Confirmation:
    """A bound's ratio re-measured at dt, dt/2, dt/4, its step-halving estimate, and whether the excess
    survives (above 1 at every step and above 10x the estimate at dt/4)."""

    ratios_dt_dt2_dt4: tuple[float, float, float]
    error_estimate: float
    survives: bool

    def as_json(self) -> dict[str, Any]:
        return {"ratios_dt_dt2_dt4": list(self.ratios_dt_dt2_dt4), "error_estimate": self.error_estimate,
                "survives": self.survives}


def confirm_bound(case: Mapping[str, Any], quantity: str, ratio_key: str) -> Confirmation:
    """Re-run a ``convergence-run`` case at dt, dt/2, dt/4 and re-measure one bound's ratio."""
    a, b, c = (run_case(case, dt_factor=f).q.ratio(quantity, ratio_key) for f in (1, 2, 4))
    est = abs(b - c) * 16.0 / 15.0
    return Confirmation((a, b, c), est, bool(min(a, b, c) > 1.0 and c - 1.0 > 10.0 * est))


def bound_verdict(claim: Claim, link: BoundLink, budget: Budget, ev: ConvergenceRuns) -> ClaimResult:
    """The one decision of every bound link: every run's measured supremum at most the proof's bound."""
    runs = ev.meets()
    worst, k = max((max(r.q.ratio(link.quantity, rk) for rk in link.ratio_keys), k) for k, r in enumerate(runs))
    details: dict[str, Any] = {"quantity": link.what, "space": ev.space, "evidence_rule": ev.rule, "max_ratio": worst,
                               "runs_diverged": len(ev.runs) - len(runs), **runs_sampling(runs)}
    kw: dict[str, Any] = dict(samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst)
    if not worst > 1.0:
        return claim.result("holds-on-samples", details=details,
                            message=f"largest {link.what} = {worst:.3g} <= 1 over {len(runs)} runs", **kw)
    r = runs[k]
    rk = max(link.ratio_keys, key=lambda x: r.q.ratio(link.quantity, x))
    conf = confirm_bound(r.case, link.quantity, rk)
    details = {**details, "confirmation": conf.as_json()}
    if not conf.survives:
        return claim.result("inconclusive", details=details,
                            message=f"{link.what} = {worst:.4g} > 1 but not confirmed at dt/2, dt/4", **kw)
    return claim.result("violated", tolerance=conf.error_estimate, certificate="numerical",
                        counterexample={**r.case, "claim": claim.id, "quantity": link.quantity, "ratio_key": rk,
                                        "confirmation": conf.as_json()},
                        details=details,
                        message=f"{link.what} = {worst:.4g} > 1 on a {r.graph} run (T = {r.delay:g}), "
                                f"{conf.ratios_dt_dt2_dt4[2]:.4g} at dt/4 (estimate {conf.error_estimate:.1e})", **kw)


def replay_convergence_run(case: dict) -> dict:
    """Re-run a saved ``convergence-run`` at dt, dt/2, dt/4 and re-measure its quantity (a case without a
    ``quantity``: once, with all its chain quantities)."""
    quantity = case.get("quantity")
    if quantity is None:
        out = run_case(case)
        return {"status": out.status, "quantities": out.q.as_json()}
    conf = confirm_bound(case, quantity, case.get("ratio_key", "ratio"))
    return {"claim": case.get("claim"), "quantity": quantity, **conf.as_json(), "violated": conf.survives}


_BOUND_REPLAY = {RUN_KIND: replay_convergence_run}
_BELOW_BOUND = Mutant("K_D,i = 0 (the paper's first simulation)", {"closed_loop": "below-rule"},
                      expect=("violated",), why="below the rule W is not a Lyapunov functional: a run near "
                      "synchronization leaves the bound, confirmed at dt, dt/2, dt/4")

W_LINK = BoundLink("w_bounded", ("ratio",), "sup_t |w_i| / (2 E(0) / lambda_min(H_i))^(1/2)")
TAU_LINK = BoundLink("tau_bounded", ("ratio", "ratio_e"), "sup_t |tau_i| / B_tau,i and sup_t |e_ij| / (B_w,i + B_w,j)")
DW_LINK = BoundLink("dw_bounded", ("ratio",), "sup_t |dw_i/dt| / B_dw,i")
L2_LINK = BoundLink("L2", ("ratio",), "max(int_0^t sum_i w_i^T P_i w_i, (k_v/2) int_0^t sum_ij |e_ij|^2) / E(0)")


def check_w_bounded(budget: Budget, *, convergence_runs: ConvergenceRuns,
                    closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return bound_verdict(W_BOUNDED, W_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_tau_bounded(budget: Budget, *, convergence_runs: ConvergenceRuns,
                      closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return bound_verdict(TAU_BOUNDED, TAU_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_dw_bounded(budget: Budget, *, convergence_runs: ConvergenceRuns,
                     closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return bound_verdict(DW_BOUNDED, DW_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_L2(budget: Budget, *, convergence_runs: ConvergenceRuns, closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return bound_verdict(L2, L2_LINK, budget, _runs(budget, convergence_runs, closed_loop))


# --------------------------------------------------------------------------- the limit links
@dataclass(frozen=True)
class LimitLink:
    """A limit of the chain or of (22)-(24): the final-window measures that must fall below :data:`EPS`."""

    measures: tuple[TailMeasure, ...]
    what: str


def limit_verdict(claim: Claim, link: LimitLink, budget: Budget, ev: ConvergenceRuns) -> ClaimResult:
    """The one decision of every limit link: every run below the thresholds over its final window."""
    keys = link.measures
    runs = ev.meets()
    worst = {k: max(r.q.tail.measure(k) for r in runs) for k in keys}
    margin = min(EPS[k] - worst[k] for k in keys)
    late = [{"graph": r.graph, "delay": r.delay, "init": r.init, **{k: r.q.tail.measure(k) for k in keys}}
            for r in runs if any(r.q.tail.measure(k) > EPS[k] for k in keys)]
    details = {"quantity": link.what, "thresholds": {k: EPS[k] for k in keys}, "worst": worst, "space": ev.space,
               "evidence_rule": ev.rule, "runs_not_yet_converged": late[:10],
               "reading": "a finite run can show that a quantity got small, never refute a limit: a run above the "
                          "threshold at the horizon makes the check inconclusive", **runs_sampling(runs)}
    msg = ", ".join(f"{k} = {v:.2g}" for k, v in worst.items())
    kw: dict[str, Any] = dict(samples=len(runs), seed=budget.seed, worst_margin=margin, details=details)
    if late:
        return claim.result("inconclusive", message=f"{len(late)} of {len(runs)} runs above the threshold at the "
                                                    f"horizon (worst: {msg})", **kw)
    return claim.result("holds-on-samples", message=f"{link.what} on all {len(runs)} runs (worst: {msg})", **kw)


_BELOW_LIMIT = Mutant("K_D,i = 0 (the paper's first simulation)", {"closed_loop": "below-rule"},
                      expect=("inconclusive",), why="below the rule the runs oscillate: the limit is not reached, "
                      "and a finite run never refutes a limit")

W_TO_0_LINK = LimitLink(("max_w", "max_e"), "max |w_i| and max |e_ij| over the final window below 1e-3")
DW_TO_0_LINK = LimitLink(("max_dw",), "max |dw_i/dt| over the final window below 1e-3")
EQ22_LINK = LimitLink(("max_eq22",), "max_i |sum_j skew_vee(R_j^T(t-T) R_i)| over the final window below 1e-3")
EQ23_LIMIT_LINK = LimitLink(("max_eq23_lag",), "max_j |R_j^T(t-T) R_j(t) - I|_F over the final window below 1e-3")
EQ24_LINK = LimitLink(("max_eq24",), "max_i |sum_j skew_vee(R_j^T R_i)| over the final window below 1e-3")


def check_w_to_0(budget: Budget, *, convergence_runs: ConvergenceRuns, closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return limit_verdict(W_TO_0, W_TO_0_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_dw_to_0(budget: Budget, *, convergence_runs: ConvergenceRuns,
                  closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return limit_verdict(DW_TO_0, DW_TO_0_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_eq22(budget: Budget, *, convergence_runs: ConvergenceRuns, closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return limit_verdict(EQ22, EQ22_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_eq23_limit(budget: Budget, *, convergence_runs: ConvergenceRuns,
                     closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return limit_verdict(EQ23_LIMIT, EQ23_LIMIT_LINK, budget, _runs(budget, convergence_runs, closed_loop))


def check_eq24(budget: Budget, *, convergence_runs: ConvergenceRuns, closed_loop: ClosedLoop = "rule") -> ClaimResult:
    return limit_verdict(EQ24, EQ24_LINK, budget, _runs(budget, convergence_runs, closed_loop))


# --------------------------------------------------------------------------- uniform continuity
JUMP_KIND = "exact-jump"


def jump_case() -> dict:
    """The exact object behind the jump of ``e_ij`` at ``t = T``: two bodies, rest history, w_1(0) = 0,
    w_2(0) = (1/2, 0, 0): ``e_12(T+) - e_12(T-) = -R_1(T)^T R_2(0) w_2(0)`` has norm ``|w_2(0)| = 1/2``."""
    w2 = (Fraction(1, 2), Fraction(0), Fraction(0))
    return {"kind": JUMP_KIND, "claim": "proof.barbalat.uniform_continuity", "network": {"n": 2, "edges": [[1, 2]]},
            "history": "rest", "w0": [["0", "0", "0"], X.as_strings(w2)], "pair": [1, 2], "delay": "1",
            "jump_norm_squared": str(X.norm2(w2)),
            "argument": "w_2(t - T) -> w_2(0-) = 0 as t -> T- (rest history) and -> w_2(0) as t -> T+; R_1, R_2 are "
                        "continuous, so e_12 = w_1 - R_1^T R_2(t-T) w_2(t-T) jumps by -R_1(T)^T R_2(0) w_2(0), of "
                        "norm |w_2(0)| because rotations preserve norms; a discontinuous function is not uniformly "
                        "continuous"}


def replay_jump(case: dict) -> dict:
    """Recompute an ``exact-jump`` case exactly: the squared norm of the jump of ``e_ij`` at ``t = T``."""
    try:
        w = [tuple(X.frac(x) for x in v) for v in case["w0"]]
        _, j = (int(x) - 1 for x in case["pair"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"exact-jump case: missing or malformed field {exc}") from None
    if case.get("history") != "rest":
        raise ConfigError("exact-jump case: the jump needs the rest history")
    n2 = X.norm2(w[j])
    return {"claim": case.get("claim"), "jump_norm_squared": str(n2), "violated": bool(n2 > 0),
            "certificate": "exact", "note": case.get("argument", "")}


def check_uniform_continuity(budget: Budget, *, convergence_runs: ConvergenceRuns) -> ClaimResult:
    """Lipschitz quotients of w (and of e away from t = T) within B_dw on every run; the jump of e at t = T
    exactly (:func:`jump_case`): conditional on a history continuous at t = 0."""
    claim = UNIFORM_CONTINUITY
    ev = convergence_runs
    runs = ev.meets()
    uc = [r.q.uniform_continuity for r in runs]
    rw = max(u.ratio_w for u in uc)
    re_ = max(u.ratio_e for u in uc)
    jumps = [u.max_jump_e_at_T for u in uc if u.max_jump_e_at_T > 0]
    largest = max(jumps, default=0.0)
    details = {"space": ev.space, "lipschitz_ratio_w": rw, "lipschitz_ratio_e_off_T": re_,
               "runs_with_jump_at_T": len(jumps), "largest_jump": largest,
               "quantity": "max over samples of |w(t') - w(t)| / |t' - t| / B_dw (and of e_ij away from t = T)"}
    worst = max(rw, re_)
    if worst > 1.0:
        return claim.result("inconclusive", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst,
                            details=details, message=f"a Lipschitz quotient exceeds its bound ({worst:.3g})")
    return claim.result(
        "conditional", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst, counterexample=jump_case(),
        certificate="exact", details=details,
        message=(f"w_i is Lipschitz with the bound B_dw on all {len(runs)} runs (largest quotient/bound {rw:.3g}) "
                 f"and so is e_ij away from t = T ({re_:.3g}); but for a rest history with w(0) != 0 the delayed "
                 f"velocity jumps at t = T, so e_ij (and tau_i) are discontinuous there: exactly |jump| = |w_j(0)| "
                 f"({len(jumps)} sampled runs, largest jump {largest:.3g}). Extra assumption: the "
                 "history is continuous at t = 0 (w(0-) = w(0)); without it Barbalat's lemma still applies on [T, oo)"))


# --------------------------------------------------------------------------- (21)
def check_eq21(budget: Budget, *, functional_meets: FunctionalRuns, functional_meets_fine: FunctionalRuns,
               gyro_sign: float = 1.0) -> ClaimResult:
    """(21) along the densely sampled functional runs (trees and cyclic graphs, every history kind):
    torque residual at rounding, motion residual within its step-halving estimate. ``gyro_sign=-1`` (a
    MUTANT) flips the sign of the gyroscopic term ``S(H w) w`` (H dw/dt + S(H w) w = ...)."""
    claim = EQ21
    n, worst_tau, worst_gap = 0, 0.0, np.inf
    orders: list[float] = []
    bad: list[tuple[float, float, int]] = []
    counted: list[int] = []
    for (tr, _), (tr2, _) in zip(functional_meets.runs, functional_meets_fine.runs, strict=True):
        counted.append(0)
        r1, r2 = eq21_residuals(tr, gyro_sign=gyro_sign), eq21_residuals(tr2, gyro_sign=gyro_sign)
        m1 = r1["motion"]
        m2 = r2["motion"][:, ::2]
        torque, h = r1["torque"], r2["h"]
        for b in range(m1.shape[0]):
            if tr.status[b] != "ok" or tr2.status[b] != "ok":
                continue
            n += 1
            counted[-1] += 1
            scale = 1.0 + float(np.max(np.abs(tr.w[b])))
            worst_tau = max(worst_tau, float(torque[b]) / (1.0 + float(np.max(np.abs(tr.tau[b])))))
            ok = np.isfinite(m1[b]) & np.isfinite(m2[b])
            a1, a2 = float(np.max(m1[b][ok])), float(np.max(m2[b][ok]))
            est = float(np.max(np.abs(m1[b][ok] - m2[b][ok]))) * 16.0 / 15.0
            tol = 1e-10 * scale / h
            worst_gap = min(worst_gap, est + tol - a2)
            if a1 > tol and a2 > tol:
                orders.append(float(np.log2(a1 / a2)))
            if a2 > 10 * (est + tol):
                bad.append((a2, est, b))
    order = float(np.median(orders)) if orders else None
    details = {"space": "the functional runs (trees, rings, random cyclic graphs; delays 0.5, 1; every history kind)",
               "max_relative_torque_residual": worst_tau, "observed_order_median": order,
               "runs_not_matching": len(bad), "mutant": None if gyro_sign == 1.0 else "gyro",
               **sampling_of_groups([(f"group {i}: {g.network.name}, T = {g.delay:g}", g, "random")
                                     for i, g in enumerate(functional_meets.groups)], counted)}
    kw: dict[str, Any] = dict(samples=n, seed=budget.seed, worst_margin=float(worst_gap), details=details)
    if bad or worst_tau > 1e-12:
        a2, est, _ = max(bad) if bad else (worst_tau, 0.0, 0)
        return claim.result("inconclusive", message=f"{len(bad)} runs whose motion residual {a2:.3g} exceeds 10x its "
                                                    f"estimate {est:.1e}, or a torque residual {worst_tau:.1e} above "
                                                    "rounding", **kw)
    return claim.result("holds-on-samples", message=(
        f"the simulator's torque equals (21)'s right side to {worst_tau:.1e} (relative) and a 4th-order difference of "
        f"w matches (21) within its step-halving estimate on {n} runs (observed order {order:.2f})"), **kw)


# --------------------------------------------------------------------------- (23)
EQ23_KIND = "exact-eq23"


def check_eq23(budget: Budget, *, symbolic_proof_eq23_counterexample: ProofRecord,
               symbolic_proof_eq23_integral_form: ProofRecord,
               variant: Literal["printed", "integral"] = "printed") -> ClaimResult:
    """(23) as printed: exact counterexample (sympy). ``variant="integral"``: the integral form, which
    the same check must find true (the check can say both)."""
    claim = EQ23
    correct = symbolic_proof_eq23_integral_form
    if variant == "integral":
        return claim.result("proved" if correct.proved else "inconclusive",
                            details={"symbolic": correct.as_json()},
                            message="the integral form R_j^T(t-T) R_j - I = R_j^T(t-T) int_(t-T)^t dR_j/ds ds holds "
                                    "(sympy)")
    rec = symbolic_proof_eq23_counterexample
    if rec.verdict != "violated":
        return claim.result("inconclusive", details={"symbolic": rec.as_json()},
                            message="the counterexample did not reduce")
    ce = {"kind": EQ23_KIND, "claim": claim.id, "w_j": ["0", "0", "2*pi"], "delay": "1",
          "lhs": rec.lhs, "rhs_frobenius_squared": rec.rhs_frobenius_squared,
          "argument": "R_j(t) = exp(t S(w_j)); R_j^T(t-1) R_j(t) = exp(S(w_j)) = I, so the left side is 0 for every t, "
                      "while |R_j^T(t-T) dR_j/dt(xi) T|_F^2 = |S(w_j)|_F^2 = 2 |w_j|^2 = 8 pi^2 for every xi"}
    return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", counterexample=ce,
                        details={"symbolic": rec.as_json(), "integral_form": correct.as_json()},
                        message="exact (sympy): for w_j = 2 pi e_z and T = 1 the left side R_j^T(t-T) R_j - I is 0 at "
                                "every t while the right side has |.|_F^2 = 8 pi^2 for EVERY xi: no mean value xi "
                                "exists (a mean value theorem does not hold for matrix-valued functions). The "
                                "integral form holds (sympy), and with it the conclusion R_j^T(t-T) R_j -> I "
                                "(proof.eq23.limit)")


def replay_eq23(case: dict) -> dict:
    """Re-derive the stored ``exact-eq23`` case (sympy)."""
    from ...analysis.symbolic import run_proof

    if case.get("w_j") != ["0", "0", "2*pi"] or str(case.get("delay")) != "1":
        raise ConfigError("exact-eq23 case: only the case w_j = (0, 0, 2*pi), delay 1 is stored")
    rec = run_proof("proof.eq23.counterexample")
    return {"claim": "proof.eq23", "lhs": rec["lhs"], "rhs_frobenius_squared": rec["rhs_frobenius_squared"],
            "violated": rec["verdict"] == "violated", "certificate": "exact"}


# --------------------------------------------------------------------------- the specs
W_BOUNDED = Claim(
    id="proof.barbalat.w_bounded", source="paper", group="convergence", equation="(20)",
    statement="(20) gives V in L-infinity, hence w_i is bounded: |w_i(t)| <= (2 V(0) / lambda_min(H_i))^(1/2)",
    latex=r"V \in L_\infty \Rightarrow |\omega_i(t)| \le \big(2V(0)/\lambda_{\min}(H_i)\big)^{1/2}",
    method=f"{_M}: sup |w_i| against (2 E(0)/lambda_min(H_i))^(1/2), E(0) = W(0)",
    check=check_w_bounded, requires=_RUNS, replayers=_BOUND_REPLAY, mutants=(_BELOW_BOUND,))
TAU_BOUNDED = Claim(
    id="proof.barbalat.tau_bounded", source="paper", group="convergence", equation="(20)",
    statement=f"hence {_E} is bounded, and so is tau_i",
    latex=r"\sup_t |e_{ij}| < \infty,\quad \sup_t |\tau_i| < \infty",
    method=f"{_M}: sup |tau_i| and sup |e_ij| against the bounds from B_w",
    check=check_tau_bounded, requires=_RUNS, replayers=_BOUND_REPLAY, mutants=(_BELOW_BOUND,))
DW_BOUNDED = Claim(
    id="proof.barbalat.dw_bounded", source="paper", group="convergence", equation="(2)",
    statement="hence dw_i/dt is bounded (from (2))",
    latex=r"\sup_t |\dot\omega_i| < \infty",
    method=f"{_M}: sup |dw_i/dt| (from (2)) against B_dw",
    check=check_dw_bounded, requires=_RUNS, replayers=_BOUND_REPLAY, mutants=(_BELOW_BOUND,))
UNIFORM_CONTINUITY = Claim(
    id="proof.barbalat.uniform_continuity", source="paper", group="convergence", equation="(20)",
    statement=f"bounded dw_i/dt makes {_E} and w_i uniformly continuous",
    latex=r"e_{ij},\ \omega_i \text{ uniformly continuous}",
    method=f"{_M}: Lipschitz quotients on the samples against B_dw; the jump at t = T exactly",
    check=check_uniform_continuity, requires=_RUNS, replayers={JUMP_KIND: replay_jump})
L2 = Claim(
    id="proof.barbalat.L2", source="paper", group="convergence", equation="(20)",
    statement=f"(20) gives {_E} in L2 and w_i in L2",
    latex=r"e_{ij} \in L_2,\quad \omega_i \in L_2",
    method=f"{_M}: Simpson integrals of w^T P w and (k_v/2)|e|^2 against E(0)",
    check=check_L2, requires=_RUNS, replayers=_BOUND_REPLAY, mutants=(_BELOW_BOUND,))
W_TO_0 = Claim(
    id="proof.barbalat.w_to_0", source="paper", group="convergence", equation="(20)",
    statement=f"hence {_E} -> 0 and w_i -> 0 (Barbalat)",
    latex=r"e_{ij} \to 0,\quad \omega_i \to 0",
    method=_WINDOW, check=check_w_to_0, requires=_RUNS, mutants=(_BELOW_LIMIT,))
DW_TO_0 = Claim(
    id="proof.barbalat.dw_to_0", source="paper", group="convergence", equation="(21)",
    statement="dw_i/dt = H_i^-1 [tau_i + S(H_i w_i) w_i] is uniformly continuous, hence dw_i/dt -> 0 (Barbalat)",
    latex=r"\dot\omega_i \to 0",
    method=_WINDOW, check=check_dw_to_0, requires=_RUNS, mutants=(_BELOW_LIMIT,))
EQ21 = Claim(
    id="proof.eq21", source="paper", group="convergence", equation="(21)",
    statement=f"the closed loop: H_i dw_i/dt - S(H_i w_i) w_i = -k_v sum_j ({_E}) - k_P sum_j skew_vee(R_j^T(t-T) R_i) "
              "- (K_D,i + P_i) w_i",
    latex=r"H_i\dot\omega_i - S(H_i\omega_i)\omega_i = -k_v\sum_{j\in\mathcal{N}_i} e_{ij} "
          r"- k_P\sum_{j\in\mathcal{N}_i} " + skew_vee(r"R_j^\top(t-T)R_i") + r" - (K_{D,i}+P_i)\omega_i",
    method="densely sampled functional runs: torque vs (21), 4th-order difference of w vs (21), dt and dt/2",
    check=check_eq21, requires=("functional_meets", "functional_meets_fine"),
    mutants=(Mutant("the gyroscopic term with the wrong sign", {"gyro_sign": -1.0}, expect=("inconclusive",),
                    why="H dw/dt + S(H w) w = ... does not describe the simulated motion: the motion residual "
                        "exceeds 10x its step-halving estimate"),))
EQ22 = Claim(
    id="proof.eq22", source="paper", group="convergence", equation="(22)",
    statement="as t -> infinity, sum_{j in N_i} skew_vee(R_j^T(t-T) R_i) -> 0",
    latex=r"\sum_{j\in\mathcal{N}_i} " + skew_vee(r"R_j^\top(t-T) R_i") + r" \to 0",
    method=_WINDOW, check=check_eq22, requires=_RUNS, mutants=(_BELOW_LIMIT,))
EQ23 = Claim(
    id="proof.eq23", source="paper", group="convergence", equation="(23)",
    statement="finite increment theorem: R_j^T(t-T) R_j - I = R_j^T(t-T) dR_j/dt(xi) T for some xi in [t-T, t]",
    latex=r"R_j^\top(t-T) R_j - I = R_j^\top(t-T)\,\dot R_j(\xi)\,T \ \text{ for some } \xi\in[t-T,t]",
    method="sympy: exact counterexample w_j = 2 pi e_z, T = 1; the integral form proved",
    check=check_eq23, requires=("symbolic_proof_eq23_counterexample", "symbolic_proof_eq23_integral_form"),
    replayers={EQ23_KIND: replay_eq23},
    mutants=(Mutant("the integral form instead of the printed mean value", {"variant": "integral"},
                    expect=("proved",), why="the same check must be able to say yes: R_j^T(t-T) R_j - I = "
                    "R_j^T(t-T) int_(t-T)^t dR_j/ds ds holds (sympy)"),))
EQ23_LIMIT = Claim(
    id="proof.eq23.limit", source="paper", group="convergence", equation="(23)",
    statement="R_j^T(t-T) R_j(t) -> I as t -> infinity",
    latex=r"R_j^\top(t-T) R_j(t) \to I",
    method=_WINDOW, check=check_eq23_limit, requires=_RUNS, mutants=(_BELOW_LIMIT,))
EQ24 = Claim(
    id="proof.eq24", source="paper", group="convergence", equation="(24)",
    statement="at the extreme state t = infinity, sum_{j in N_i} skew_vee(R_j^T R_i) = 0 for every i (the limit of "
              "(22) with (23))",
    latex=r"\lim_{t\to\infty}\sum_{j\in\mathcal{N}_i}" + skew_vee(r"R_j^\top R_i") + r"=0\ \ \forall i;\quad"
          r"\text{on a tree } " + skew_vee(r"R_j^\top R_i") + r"=0\ \ \forall\{i,j\}",
    method=f"{_WINDOW} (the limit; the tree algebra is proof.eq24.tree)", check=check_eq24, requires=_RUNS,
    mutants=(_BELOW_LIMIT,))

BOUND_CLAIMS = (W_BOUNDED, TAU_BOUNDED, DW_BOUNDED, L2)
LIMIT_CLAIMS = (W_TO_0, DW_TO_0, EQ22, EQ23_LIMIT, EQ24)
CLAIMS: tuple[Claim, ...] = (W_BOUNDED, TAU_BOUNDED, DW_BOUNDED, UNIFORM_CONTINUITY, L2, W_TO_0, DW_TO_0, EQ21, EQ22,
                             EQ23, EQ23_LIMIT, EQ24)
