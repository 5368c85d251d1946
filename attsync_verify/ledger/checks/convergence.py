"""The convergence half of Theorem 1's proof, link by link: the Barbalat chain after (20), the
closed loop (21), the limits (22)-(24) and the "finite increment theorem" (23).

Every link is checked along the runs of the evidence ``convergence_runs`` (trees, gains meeting the
rule, random inertias and gains, several delays; :mod:`attsync_verify.ledger.evidence.convergence`)
against the bound the proof's own argument gives (``B_w``, ``B_tau``, ``B_dw``, ``E(0)``; see
:mod:`attsync_verify.analysis.convergence`), or, for a limit, over the final window of each run:

* a bound link holds on a run when the measured supremum is at most the bound; it is violated only
  when a run exceeds its bound and, re-run at dt, dt/2 and dt/4, the excess stays above 10x its
  step-halving estimate (certificate ``numerical``);
* a limit link holds on a run when the quantity stays below its threshold over the final window;
  a run that has not got there is ``inconclusive`` (a finite run cannot refute a limit);
* (21) is checked on the densely sampled functional runs: the simulator's torque equals (21)'s right
  side to rounding, and a 4th-order difference of w matches (21) within its step-halving estimate;
* (23) as printed is violated exactly (sympy: ``w_j = 2 pi e_z``, ``T = 1``); its integral form holds;
* the uniform continuity link is ``conditional``: for a rest history with ``w(0) != 0`` the
  delayed velocity jumps at ``t = T``, so ``e_ij`` is discontinuous there (exact: the jump has
  norm ``|w_j(0)|``); Barbalat's lemma on ``[T, oo)`` repairs the argument.

The checks take the evidence as an argument, so ``tests/test_convergence.py`` feeds them the
mutant evidence :func:`~attsync_verify.ledger.evidence.convergence.below_rule_runs` (K_D,i = 0).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ...analysis import exact as X
from ...analysis.convergence import eq21_residuals
from ...errors import ConfigError
from ..budget import Budget
from ..claims import PAPER_CLAIMS, Claim, ClaimResult
from ..evidence.convergence import ConvergenceRuns, run_case
from ..evidence.functional import FunctionalRuns

__all__ = ["CLAIMS", "REPLAYERS", "BOUND_LINKS", "LIMIT_LINKS", "check_bound", "check_limit", "check_eq21",
           "check_eq23", "check_uniform_continuity", "EPS"]

_STUBS = {c.id: c for c in PAPER_CLAIMS}
#: thresholds of the limits over the final window (rad/s, rad/s^2, and dimensionless)
EPS = {"max_w": 1e-3, "max_e": 1e-3, "max_dw": 1e-3, "max_eq22": 1e-3, "max_eq24": 1e-3, "max_eq23_lag": 1e-3}

#: claim id -> (quantity key of chain_quantities, ratio keys, what is bounded)
BOUND_LINKS = {
    "proof.barbalat.w_bounded": ("w_bounded", ("ratio",), "sup_t |w_i| / (2 E(0) / lambda_min(H_i))^(1/2)"),
    "proof.barbalat.tau_bounded": ("tau_bounded", ("ratio", "ratio_e"), "sup_t |tau_i| / B_tau,i and sup_t |e_ij| / (B_w,i + B_w,j)"),
    "proof.barbalat.dw_bounded": ("dw_bounded", ("ratio",), "sup_t |dw_i/dt| / B_dw,i"),
    "proof.barbalat.L2": ("L2", ("ratio",), "max(int_0^t sum_i w_i^T P_i w_i, (k_v/2) int_0^t sum_ij |e_ij|^2) / E(0)"),
}
#: claim id -> (tail keys, statement of the threshold)
LIMIT_LINKS = {
    "proof.barbalat.w_to_0": (("max_w", "max_e"), "max |w_i| and max |e_ij| over the final window below 1e-3"),
    "proof.barbalat.dw_to_0": (("max_dw",), "max |dw_i/dt| over the final window below 1e-3"),
    "proof.eq22": (("max_eq22",), "max_i |sum_j skew_vee(R_j^T(t-T) R_i)| over the final window below 1e-3"),
    "proof.eq23.limit": (("max_eq23_lag",), "max_j |R_j^T(t-T) R_j(t) - I|_F over the final window below 1e-3"),
    "proof.eq24": (("max_eq24",), "max_i |sum_j skew_vee(R_j^T R_i)| over the final window below 1e-3"),
}


def _ratio(q: dict, key: str, rk: str) -> float:
    if key == "tau_bounded" and rk == "ratio_e":
        return q[key]["sup_e"] / q[key]["bound_e"] if q[key]["bound_e"] > 0 else 0.0
    return float(q[key][rk])


def _confirm_bound(case: dict, key: str, rk: str) -> dict:
    vals = [_ratio(run_case(case, dt_factor=f)["q"], key, rk) for f in (1, 2, 4)]
    est = abs(vals[1] - vals[2]) * 16.0 / 15.0
    return {"ratios_dt_dt2_dt4": vals, "error_estimate": est,
            "survives": bool(min(vals) > 1.0 and vals[2] - 1.0 > 10.0 * est)}


def check_bound(claim: Claim, budget: Budget, ev: ConvergenceRuns) -> ClaimResult:
    """A bound link of the chain: every run's measured supremum at most the proof's bound."""
    key, rks, what = BOUND_LINKS[claim.id]
    runs = ev.meets()
    ratios = [(max(_ratio(r["q"], key, rk) for rk in rks), k) for k, r in enumerate(runs)]
    worst, k = max(ratios)
    details = {"quantity": what, "space": ev.space, "evidence_rule": ev.rule, "max_ratio": worst,
               "runs_diverged": len(ev.runs) - len(runs)}
    if worst > 1.0:
        r = runs[k]
        rk = max(rks, key=lambda x: _ratio(r["q"], key, x))
        conf = _confirm_bound(r["case"], key, rk)
        details["confirmation"] = conf
        if conf["survives"]:
            return claim.result("violated", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst,
                                tolerance=conf["error_estimate"], certificate="numerical",
                                counterexample={**r["case"], "claim": claim.id, "quantity": key, "ratio_key": rk,
                                                "confirmation": conf},
                                details=details,
                                message=f"{what} = {worst:.4g} > 1 on a {r['graph']} run (T = {r['delay']:g}), "
                                        f"{conf['ratios_dt_dt2_dt4'][2]:.4g} at dt/4 (estimate {conf['error_estimate']:.1e})")
        return claim.result("inconclusive", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst,
                            details=details, message=f"{what} = {worst:.4g} > 1 but not confirmed at dt/2, dt/4")
    return claim.result("holds-on-samples", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst,
                        details=details, message=f"largest {what} = {worst:.3g} <= 1 over {len(runs)} runs")


def check_limit(claim: Claim, budget: Budget, ev: ConvergenceRuns) -> ClaimResult:
    """A limit of the chain or of (22)-(24): every run below the thresholds over its final window."""
    keys, what = LIMIT_LINKS[claim.id]
    runs = ev.meets()
    worst = {k: max(r["q"]["tail"][k] for r in runs) for k in keys}
    margin = min(EPS[k] - worst[k] for k in keys)
    late = [{"graph": r["graph"], "delay": r["delay"], "init": r["case"]["init"],
             **{k: r["q"]["tail"][k] for k in keys}} for r in runs if any(r["q"]["tail"][k] > EPS[k] for k in keys)]
    details = {"quantity": what, "thresholds": {k: EPS[k] for k in keys}, "worst": worst, "space": ev.space,
               "evidence_rule": ev.rule, "runs_not_yet_converged": late[:10],
               "reading": "a finite run can show that a quantity got small, never refute a limit: a run above the "
                          "threshold at the horizon makes the check inconclusive"}
    msg = ", ".join(f"{k} = {v:.2g}" for k, v in worst.items())
    if late:
        return claim.result("inconclusive", samples=len(runs), seed=budget.seed, worst_margin=margin, details=details,
                            message=f"{len(late)} of {len(runs)} runs above the threshold at the horizon (worst: {msg})")
    return claim.result("holds-on-samples", samples=len(runs), seed=budget.seed, worst_margin=margin, details=details,
                        message=f"{what} on all {len(runs)} runs (worst: {msg})")


# --------------------------------------------------------------------------- uniform continuity
def jump_case() -> dict:
    """The exact object behind the jump of ``e_ij`` at ``t = T``: two bodies, rest history, w_1(0) = 0,
    w_2(0) = (1/2, 0, 0): ``e_12(T+) - e_12(T-) = -R_1(T)^T R_2(0) w_2(0)`` has norm ``|w_2(0)| = 1/2``."""
    w2 = (Fraction(1, 2), Fraction(0), Fraction(0))
    return {"kind": "exact-jump", "claim": "proof.barbalat.uniform_continuity", "network": {"n": 2, "edges": [[1, 2]]},
            "history": "rest", "w0": [["0", "0", "0"], X.as_strings(w2)], "pair": [1, 2], "delay": "1",
            "jump_norm_squared": str(X.norm2(w2)),
            "argument": "w_2(t - T) -> w_2(0-) = 0 as t -> T- (rest history) and -> w_2(0) as t -> T+; R_1, R_2 are "
                        "continuous, so e_12 = w_1 - R_1^T R_2(t-T) w_2(t-T) jumps by -R_1(T)^T R_2(0) w_2(0), of "
                        "norm |w_2(0)| because rotations preserve norms; a discontinuous function is not uniformly "
                        "continuous"}


def replay_jump(case: dict) -> dict:
    try:
        w = [tuple(X.frac(x) for x in v) for v in case["w0"]]
        i, j = (int(x) - 1 for x in case["pair"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"exact-jump case: missing or malformed field {exc}") from None
    if case.get("history") != "rest":
        raise ConfigError("exact-jump case: the jump needs the rest history")
    n2 = X.norm2(w[j])
    return {"claim": case.get("claim"), "jump_norm_squared": str(n2), "violated": bool(n2 > 0),
            "certificate": "exact", "note": case.get("argument", "")}


def check_uniform_continuity(budget: Budget, *, convergence_runs: ConvergenceRuns) -> ClaimResult:
    claim = CLAIMS_BY_ID["proof.barbalat.uniform_continuity"]
    ev = convergence_runs
    runs = ev.meets()
    rw = max(r["q"]["uniform_continuity"]["ratio_w"] for r in runs)
    re_ = max(r["q"]["uniform_continuity"]["ratio_e"] for r in runs)
    jumps = [r for r in runs if r["q"]["uniform_continuity"]["max_jump_e_at_T"] > 0]
    details = {"space": ev.space, "lipschitz_ratio_w": rw, "lipschitz_ratio_e_off_T": re_,
               "runs_with_jump_at_T": len(jumps), "largest_jump": max((r["q"]["uniform_continuity"]["max_jump_e_at_T"]
                                                                       for r in jumps), default=0.0),
               "quantity": "max over samples of |w(t') - w(t)| / |t' - t| / B_dw (and of e_ij away from t = T)"}
    worst = max(rw, re_)
    if worst > 1.0:
        return claim.result("inconclusive", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst,
                            details=details, message=f"a Lipschitz quotient exceeds its bound ({worst:.3g})")
    ce = jump_case()
    return claim.result(
        "conditional", samples=len(runs), seed=budget.seed, worst_margin=1.0 - worst, counterexample=ce,
        certificate="exact", details=details,
        message=(f"w_i is Lipschitz with the bound B_dw on all {len(runs)} runs (largest quotient/bound {rw:.3g}) and so "
                 f"is e_ij away from t = T ({re_:.3g}); but for a rest history with w(0) != 0 the delayed velocity "
                 f"jumps at t = T, so e_ij (and tau_i) are discontinuous there: exactly |jump| = |w_j(0)| "
                 f"({len(jumps)} sampled runs, largest jump {details['largest_jump']:.3g}). Extra assumption: the "
                 "history is continuous at t = 0 (w(0-) = w(0)); without it Barbalat's lemma still applies on [T, oo)"))


# --------------------------------------------------------------------------- (21)
def check_eq21(budget: Budget, *, functional_meets: FunctionalRuns, functional_meets_fine: FunctionalRuns,
               mutant: str | None = None) -> ClaimResult:
    """(21) along the densely sampled functional runs (trees and cyclic graphs, every history kind):
    torque residual at rounding, motion residual within its step-halving estimate. ``mutant="gyro"``
    flips the sign of the gyroscopic term ``S(H w) w`` (H dw/dt + S(H w) w = ...)."""
    claim = CLAIMS_BY_ID["proof.eq21"]
    n, worst_tau, worst_gap, orders, bad = 0, 0.0, np.inf, [], []
    for (tr, _), (tr2, _) in zip(functional_meets.runs, functional_meets_fine.runs):
        sign = -1.0 if mutant == "gyro" else 1.0
        r1, r2 = eq21_residuals(tr, gyro_sign=sign), eq21_residuals(tr2, gyro_sign=sign)
        m1 = r1["motion"]
        m2 = r2["motion"][:, ::2]
        for b in range(m1.shape[0]):
            if tr.status[b] != "ok" or tr2.status[b] != "ok":
                continue
            n += 1
            scale = 1.0 + float(np.max(np.abs(tr.w[b])))
            worst_tau = max(worst_tau, float(r1["torque"][b]) / (1.0 + float(np.max(np.abs(tr.tau[b])))))
            ok = np.isfinite(m1[b]) & np.isfinite(m2[b])
            a1, a2 = float(np.max(m1[b][ok])), float(np.max(m2[b][ok]))
            est = float(np.max(np.abs(m1[b][ok] - m2[b][ok]))) * 16.0 / 15.0
            tol = 1e-10 * scale / r2["h"]
            worst_gap = min(worst_gap, est + tol - a2)
            if a1 > tol and a2 > tol:
                orders.append(np.log2(a1 / a2))
            if a2 > 10 * (est + tol):
                bad.append((a2, est, b))
    details = {"space": "the functional runs (trees, rings, random cyclic graphs; delays 0.5, 1; every history kind)",
               "max_relative_torque_residual": worst_tau, "observed_order_median": float(np.median(orders)) if orders else None,
               "runs_not_matching": len(bad), "mutant": mutant}
    if bad or worst_tau > 1e-12:
        a2, est, _ = max(bad) if bad else (worst_tau, 0.0, 0)
        return claim.result("inconclusive", samples=n, seed=budget.seed, worst_margin=float(worst_gap), details=details,
                            message=f"{len(bad)} runs whose motion residual {a2:.3g} exceeds 10x its estimate "
                                    f"{est:.1e}, or a torque residual {worst_tau:.1e} above rounding")
    return claim.result("holds-on-samples", samples=n, seed=budget.seed, worst_margin=float(worst_gap), details=details,
                        message=f"the simulator's torque equals (21)'s right side to {worst_tau:.1e} (relative) and a "
                                f"4th-order difference of w matches (21) within its step-halving estimate on {n} runs "
                                f"(observed order {details['observed_order_median']:.2f})")


# --------------------------------------------------------------------------- (23)
def check_eq23(budget: Budget, *, variant: str = "printed") -> ClaimResult:
    """(23) as printed: exact counterexample (sympy). ``variant="integral"``: the integral form, which
    the same check must find true (the check can say both)."""
    from ...analysis.symbolic import run_proof

    claim = CLAIMS_BY_ID["proof.eq23"]
    if variant == "integral":
        rec = run_proof("proof.eq23.integral_form")
        return claim.result("proved" if rec["verdict"] == "proved" else "inconclusive", details={"symbolic": rec},
                            message="the integral form R_j^T(t-T) R_j - I = R_j^T(t-T) int_(t-T)^t dR_j/ds ds holds (sympy)")
    rec = run_proof("proof.eq23.counterexample")
    ok = rec["verdict"] == "violated"
    correct = run_proof("proof.eq23.integral_form")
    ce = {"kind": "exact-eq23", "claim": "proof.eq23", "w_j": ["0", "0", "2*pi"], "delay": "1",
          "lhs": rec.get("lhs"), "rhs_frobenius_squared": rec.get("rhs_frobenius_squared"),
          "argument": "R_j(t) = exp(t S(w_j)); R_j^T(t-1) R_j(t) = exp(S(w_j)) = I, so the left side is 0 for every t, "
                      "while |R_j^T(t-T) dR_j/dt(xi) T|_F^2 = |S(w_j)|_F^2 = 2 |w_j|^2 = 8 pi^2 for every xi"}
    if not ok:
        return claim.result("inconclusive", details={"symbolic": rec}, message="the counterexample did not reduce")
    return claim.result("violated", samples=1, seed=budget.seed, certificate="exact", counterexample=ce,
                        details={"symbolic": rec, "integral_form": correct},
                        message="exact (sympy): for w_j = 2 pi e_z and T = 1 the left side R_j^T(t-T) R_j - I is 0 at "
                                "every t while the right side has |.|_F^2 = 8 pi^2 for EVERY xi: no mean value xi "
                                "exists (a mean value theorem does not hold for matrix-valued functions). The "
                                "integral form holds (sympy), and with it the conclusion R_j^T(t-T) R_j -> I "
                                "(proof.eq23.limit)")


def replay_eq23(case: dict) -> dict:
    from ...analysis.symbolic import run_proof

    if case.get("w_j") != ["0", "0", "2*pi"] or str(case.get("delay")) != "1":
        raise ConfigError("exact-eq23 case: only the case w_j = (0, 0, 2*pi), delay 1 is stored")
    rec = run_proof("proof.eq23.counterexample")
    return {"claim": "proof.eq23", "lhs": rec["lhs"], "rhs_frobenius_squared": rec["rhs_frobenius_squared"],
            "violated": rec["verdict"] == "violated", "certificate": "exact"}


# --------------------------------------------------------------------------- the ledger
def _bound_check(cid: str):
    def check(budget: Budget, *, convergence_runs: ConvergenceRuns) -> ClaimResult:
        return check_bound(CLAIMS_BY_ID[cid], budget, convergence_runs)
    return check


def _limit_check(cid: str):
    def check(budget: Budget, *, convergence_runs: ConvergenceRuns) -> ClaimResult:
        return check_limit(CLAIMS_BY_ID[cid], budget, convergence_runs)
    return check


def _c(cid: str, method: str, check, requires=()) -> Claim:
    s = _STUBS[cid]
    return Claim(id=cid, group=s.group, equation=s.equation, statement=s.statement, method=method, check=check,
                 requires=requires, source="paper")


_M = "runs on trees with rule gains (evidence convergence_runs)"
CLAIMS: tuple[Claim, ...] = (
    _c("proof.barbalat.w_bounded", f"{_M}: sup |w_i| against (2 E(0)/lambda_min(H_i))^(1/2), E(0) = W(0)",
       _bound_check("proof.barbalat.w_bounded"), ("convergence_runs",)),
    _c("proof.barbalat.tau_bounded", f"{_M}: sup |tau_i| and sup |e_ij| against the bounds from B_w",
       _bound_check("proof.barbalat.tau_bounded"), ("convergence_runs",)),
    _c("proof.barbalat.dw_bounded", f"{_M}: sup |dw_i/dt| (from (2)) against B_dw", _bound_check("proof.barbalat.dw_bounded"),
       ("convergence_runs",)),
    _c("proof.barbalat.uniform_continuity", f"{_M}: Lipschitz quotients on the samples against B_dw; the jump at t = T "
       "exactly", check_uniform_continuity, ("convergence_runs",)),
    _c("proof.barbalat.L2", f"{_M}: Simpson integrals of w^T P w and (k_v/2)|e|^2 against E(0)", _bound_check("proof.barbalat.L2"),
       ("convergence_runs",)),
    _c("proof.barbalat.w_to_0", f"{_M}: final window", _limit_check("proof.barbalat.w_to_0"), ("convergence_runs",)),
    _c("proof.barbalat.dw_to_0", f"{_M}: final window", _limit_check("proof.barbalat.dw_to_0"), ("convergence_runs",)),
    _c("proof.eq21", "densely sampled functional runs: torque vs (21), 4th-order difference of w vs (21), dt and dt/2",
       check_eq21, ("functional_meets", "functional_meets_fine")),
    _c("proof.eq22", f"{_M}: final window", _limit_check("proof.eq22"), ("convergence_runs",)),
    _c("proof.eq23", "sympy: exact counterexample w_j = 2 pi e_z, T = 1; the integral form proved",
       lambda budget: check_eq23(budget)),
    _c("proof.eq23.limit", f"{_M}: final window", _limit_check("proof.eq23.limit"), ("convergence_runs",)),
    _c("proof.eq24", f"{_M}: final window (the limit; the tree algebra is proof.eq24.tree)", _limit_check("proof.eq24"),
       ("convergence_runs",)),
)
CLAIMS_BY_ID = {c.id: c for c in CLAIMS}


def replay_convergence_run(case: dict) -> dict:
    """Re-run a saved ``convergence-run`` at dt, dt/2, dt/4 and re-measure its quantity."""
    key, rk = case.get("quantity"), case.get("ratio_key", "ratio")
    if key is None:
        out = run_case(case)
        return {"status": out["status"], "quantities": out["q"]}
    conf = _confirm_bound(case, key, rk)
    return {"claim": case.get("claim"), "quantity": key, **conf, "violated": conf["survives"]}


REPLAYERS = {"convergence-run": replay_convergence_run, "exact-jump": replay_jump, "exact-eq23": replay_eq23}
