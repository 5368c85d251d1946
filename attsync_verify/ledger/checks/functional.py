"""Claims about the Lyapunov-Krasovskii functional V of (13) along trajectories, the proof
steps (16), (18), (20), and the corrected functional W (issue 4).

What the proof claims and what a reader assumes are recorded separately:

* ``proof.eq16`` -- (16) is an identity for dV/dt (checked against a 4th-order numerical
  derivative of V; the residual must shrink with the step like the integrator's error);
* ``functional.monotone`` -- the reader's assumption dV/dt <= 0 pointwise (the proof never
  claims it: (16) carries the sign-indefinite ``k_P sum X_ij``);
* ``functional.V_le_V0`` -- V(t) <= V(0), the consequence of (20);
* ``proof.eq20`` / ``.rest`` / ``.nonrest`` and ``proof.eq18`` / ``.rest`` / ``.nonrest`` --
  the integrated balance and bound, separately for rest histories (``w = 0`` on [-T, 0]) and
  for non-rest histories consistent with the kinematics (constant velocity, axis profiles);
* ``proof.eq18.corrected`` -- (18) with the boundary remainder ``(Q_j(0) - Q_j(t))/2`` that
  the swap of integration order drops (holds for every history);
* ``proof.eq20.below_rule`` and ``functional.V_le_V0.below_rule`` -- gains below Theorem 1's
  rule: (20) never uses the rule, so it still holds; what fails is ``D_i >= 0``, and with it
  the bound ``V(t) <= V(0)``;
* ``functional.W_monotone``, ``functional.W_balance``, ``functional.W_monotone.sum_rule`` and
  ``functional.dW_symbolic`` -- the corrected functional W (docs/functional.md).

Sampling: :func:`~attsync_verify.ledger.checks.functional_cases.draw_groups` (seeded by the budget):
groups of 12 runs on path:2, random trees, rings and random cyclic graphs, delays 0.5 or 1,
random SPD inertias and gains meeting the rule, random attitudes, and the four histories
rest with w(0) = 0, rest with w(0) != 0, constant velocity, axis profile (bumps of speed about
fixed axes, R consistent with (1)). One batched simulate call per group at dt (and one at
dt/2 for error estimates); a violation is confirmed on its single case at dt, dt/2, dt/4.
"""

from __future__ import annotations

import numpy as np

from ..budget import Budget
from ..claims import PAPER_CLAIMS, Claim, ClaimResult
from ..evidence import functional as fe
from ...analysis import exact as X
from ..evidence.functional import FunctionalRuns
from ..evidence.functional_targets import HardFamilies
from . import functional_cases as fc
from .functional_exact import EXACT_QUANTITIES, exact_nonrest_case

__all__ = ["CLAIMS", "REPLAYERS", "check_nonpositive", "check_identity"]

REST_KINDS = ("rest0", "rest")
NONREST_KINDS = ("constant-velocity", "axis-profile")
ALL_KINDS = fe.HISTORY_CYCLE
KIND_ORDER = {"rest0": 0, "rest": 1, "constant-velocity": 2, "axis-profile": 3}
STRATEGY = ("groups of runs on path:2, random trees (n 3-6), rings (n 3-5), random cyclic graphs (n 4-6, "
            "1-2 cycles); delay 0.5 or 1 s; random SPD inertia (eigenvalues 3-40); k_v log-uniform in [0.1, 10], k_P in "
            "[1, 40], P_i SPD (scale log-uniform in [0.01, 8]), K_D,i = T k_P |N_i| I (+ random PSD); half the runs at "
            "the rule's boundary (K_D,i = T k_P |N_i| I exactly, k_v in [0.1, 3], k_P in [5, 40], P_i scale in "
            "[0.01, 1]); random attitudes (angles up to 2.5 rad "
            "norm-scaled), velocities N(0, sigma^2), sigma in [0.1, 1.5]; histories {kinds}; dt = T/m, "
            "sample_dt = dt, horizon {horizon} T")


def _strategy(level: str, kinds) -> str:
    c = fe.LEVELS[level]
    return STRATEGY.format(kinds=", ".join(kinds), horizon=c["horizon"])


def check_nonpositive(claim: Claim, budget: Budget, evidence: FunctionalRuns, name: str, *, kinds=ALL_KINDS,
                      mutant=None, max_confirm: int = 3, note: str = "", exact: bool = False,
                      hard: HardFamilies | None = None, families: tuple = ()) -> ClaimResult:
    """Check that the quantity ``name`` (see ``QUANTITIES``) is <= 0 along every run of the given
    history kinds: the sampled runs of ``evidence`` (its rule: meets, below or sum), the seeded hard
    ``families`` of ``hard`` (targeted, the same at every level), and, with ``exact`` and a non-rest
    kind, the exact non-rest case at ``t = 0+`` (:mod:`.functional_exact`). A positive value above the
    rounding level is re-run at dt, dt/2, dt/4 (hard families first, then the smallest network); one
    that survives gives ``violated`` (numerical); a positive exact right derivative gives ``violated``
    (exact)."""
    pool = [(g, r, "sampled") for g, r in zip(evidence.groups, evidence.runs)]
    if hard is not None:
        pool = [(hard.groups[f], hard.runs[f], f) for f in families] + pool
    rule = evidence.rule
    cands, n_runs, worst, per_kind, incomplete, details_diverged = [], 0, -np.inf, {}, [], []
    for gi, (g, (traj, fs), tag) in enumerate(pool):
        q = fc.quantity(name, fs, mutant)
        tol = fc.rounding_tol(fs, name)
        for b in range(g.B):
            if g.kinds[b] not in kinds:
                continue
            n_runs += 1
            # a diverged run (or non-finite values) leaves the sample incomplete: values just before a
            # blow-up need not be accurate, so they are not evaluated
            if traj.status[b] != "ok" or not np.all(np.isfinite(fs.V[b])):
                incomplete.append({"group": gi, "run": b, "status": traj.status[b]})
                if traj.status[b] != "ok":
                    details_diverged.append({"group": gi, "run": b, "t": float(traj.diverged_time[b])})
                continue
            qb = q[b]
            mx = float(np.nanmax(qb)) if np.any(np.isfinite(qb)) else np.nan
            rel = mx / float(fs.scale[b])
            k = per_kind.setdefault(g.kinds[b], {"runs": 0, "positive_runs": 0, "max": -np.inf, "max_rel": -np.inf,
                                                 "max_t_gt_0": -np.inf})
            k["runs"] += 1
            if np.any(np.isfinite(qb[1:])):
                k["max_t_gt_0"] = max(k["max_t_gt_0"], float(np.nanmax(qb[1:])))
            k["max"] = max(k["max"], mx)
            k["max_rel"] = max(k["max_rel"], rel)
            worst = max(worst, mx)
            if mx > 100 * tol[b]:
                k["positive_runs"] += 1
                cands.append((tag == "sampled", g.network.n, -rel, gi, b))
    fam = {f: hard.descriptions[f] for f in families} if hard is not None else {}
    details = {"quantity": fc.QUANTITIES[name][1], "per_history": per_kind, "strategy": _strategy(budget.level, kinds),
               "space": _space(kinds, rule, fam), "rule": rule, "hard_families": fam,
               "positive_means": "above 100x the rounding level at dt (unrefined)"}
    if exact and mutant is None and name in EXACT_QUANTITIES and set(kinds) & set(NONREST_KINDS):
        g, ex = exact_nonrest_case(name)
        if ex["positive"]:
            conf = fc.confirm(g, 0, name)
            case = {**fc.case_dict(g, 0, name, conf, claim.id), "exact": ex}
            details.update(exact=ex, sampled_positive_runs=len(cands))
            return claim.result("violated", samples=n_runs + 1, seed=budget.seed, worst_margin=-float(X.frac(ex["value"])),
                                tolerance=0.0, certificate="exact", counterexample=case, details=details,
                                message=f"exact: two bodies with the paper's gains at the rule and a non-rest history "
                                        f"consistent with (1) (rational end values): {ex['meaning']} = {ex['value']} > 0, "
                                        f"so the quantity is > 0 on some (0, eps); also positive on {len(cands)} of "
                                        f"{n_runs} sampled runs at dt{note}")
    cands.sort()
    tried = []
    # hard families first, then the smallest network, among clearly positive candidates (1e-6 of the scale)
    robust = [c for c in cands if -c[2] > 1e-6] or cands
    for _, n, negrel, gi, b in robust[:max_confirm]:
        g = pool[gi][0]
        conf = fc.confirm(g, b, name, mutant=mutant)
        tried.append({"group": gi, "run": b, "n": n, "history": g.kinds[b], "source": pool[gi][2], **conf})
        if conf["survives"]:
            case = fc.case_dict(g, b, name, conf, claim.id)
            details["confirmations"] = tried
            origin = "seeded hard family " + pool[gi][2] if pool[gi][2] != "sampled" else "a sampled run"
            msg = (f"violated on {len(cands)}/{n_runs} runs at dt; confirmed on {origin}: n={n} "
                   f"({g.network.name}), {g.kinds[b]} history, t={conf['t']:.3g} s, "
                   f"value {conf['value_dt4']:.3e} vs error estimate {conf['error_estimate_dt2']:.1e}{note}")
            return claim.result("violated", samples=n_runs, seed=budget.seed, worst_margin=0.0 - worst,
                                tolerance=conf["rounding_tol"], counterexample=case, details=details,
                                message=msg, certificate="numerical")
    details["confirmations"] = tried
    details["incomplete_runs"] = incomplete
    details["diverged_runs"] = details_diverged
    if incomplete:
        return claim.result("inconclusive", samples=n_runs, seed=budget.seed, worst_margin=None, details=details,
                            message=f"{len(incomplete)}/{n_runs} runs did not complete (diverged or non-finite); "
                                    "no verdict from an incomplete sample")
    # a positive value at dt that the refined steps bring within their error estimate of 0 is
    # discretisation error, not a violation
    resolved = [c for c in tried if c["value_dt4"] - c["error_estimate_dt2"] <= c["rounding_tol"]]
    untried_robust = [c for c in robust[len(tried):] if -c[2] > 1e-6]
    if tried and len(resolved) == len(tried) and not untried_robust:
        return claim.result("holds-on-samples", samples=n_runs, seed=budget.seed, worst_margin=0.0 - worst,
                            details=details,
                            message=f"max {fc.QUANTITIES[name][1]} = {worst:.3e} at dt over {n_runs} runs; the "
                                    f"{len(tried)} positive value(s) are within the error estimate at dt/2, dt/4 "
                                    f"(largest refined {max(c['value_dt4'] for c in tried):.1e}){note}")
    if tried:
        return claim.result("inconclusive", samples=n_runs, seed=budget.seed, worst_margin=0.0 - worst, details=details,
                            message=f"{len(cands)} runs positive at dt but none survived dt/2, dt/4 beyond 10x "
                                    f"the error estimate{note}")
    return claim.result("holds-on-samples", samples=n_runs, seed=budget.seed, worst_margin=0.0 - worst,
                        details=details,
                        message=f"max {fc.QUANTITIES[name][1]} = {worst:.3e} over {n_runs} runs "
                                f"(margin = -max; 0 is attained at t = 0){note}")


def _space(kinds, rule: str, families: dict) -> str:
    rules = {"meets": "gains meeting Theorem 1's rule", "below": "K_D,i below the rule",
             "sum": "K_D,i below the rule, K_D,i + P_i at or above it"}
    out = (f"path:2, random trees, rings, random cyclic graphs; delays 0.5, 1 s; random SPD inertias; {rules[rule]}; "
           f"histories {', '.join(kinds)}") if rule in rules else f"{rule}; histories {', '.join(kinds)}"
    if families:
        out += "; plus the seeded hard families " + ", ".join(families)
    return out


def check_identity(claim: Claim, budget: Budget, coarse: FunctionalRuns, fine: FunctionalRuns, name: str = "eq16", *,
                   mutant=None) -> ClaimResult:
    """Sampled check of an identity whose residual ``|q|`` must vanish with the step:
    holds when, for every run, max |q(dt/2)| <= max est + rounding with est the Richardson
    estimate |q(dt) - q(dt/2)| 16/15 (``coarse`` at dt, ``fine`` the same groups at dt/2); a run
    whose residual does not shrink is confirmed at dt/4."""
    groups, runs = coarse.groups, coarse.runs
    runs2 = fine.runs
    n_runs, worst_ratio, orders, cands = 0, 0.0, [], []
    worst_abs, worst_rel = 0.0, 0.0
    worst_gap = np.inf  # min over runs of (estimate + rounding) - residual: >= 0 where (16) holds
    incomplete = 0
    for gi, (g, (tr, fs), (tr2, fs2)) in enumerate(zip(groups, runs, runs2)):
        q1 = fc.quantity(name, fs, mutant)
        q2 = fc.quantity(name, fs2, mutant)[:, ::2]
        q2 = np.where(np.isnan(q1), np.nan, q2)   # compare on the points valid at both steps
        tol = fc.rounding_tol(fs2, name)
        mag = np.nanmax(np.abs(fs.dV_kv) + np.abs(fs.dV_damping) + np.abs(fs.dV_X), axis=-1) + 1e-300
        for b in range(g.B):
            n_runs += 1
            if tr.status[b] != "ok" or tr2.status[b] != "ok" or not (np.all(np.isfinite(fs.V[b]))
                                                                   and np.all(np.isfinite(fs2.V[b]))):
                incomplete += 1
                continue
            m1, m2 = np.nanmax(q1[b]), np.nanmax(q2[b])
            est = np.nanmax(np.abs(q1[b] - q2[b])) * 16.0 / 15.0
            ratio = m2 / (est + tol[b])
            worst_ratio = max(worst_ratio, ratio)
            worst_gap = min(worst_gap, est + tol[b] - m2)
            worst_abs, worst_rel = max(worst_abs, m2), max(worst_rel, m2 / mag[b])
            if m2 > tol[b] and m1 > tol[b]:
                orders.append(np.log2(m1 / m2))
            if ratio > 1:
                cands.append((-ratio, g.network.n, gi, b))
    details = {"quantity": fc.QUANTITIES[name][1], "strategy": _strategy(budget.level, ALL_KINDS),
               "worst_ratio_residual_to_estimate": worst_ratio, "max_residual_dt2": worst_abs,
               "max_relative_residual_dt2": worst_rel,
               "observed_order": {"min": float(np.min(orders)) if orders else None,
                                  "median": float(np.median(orders)) if orders else None},
               "runs_not_yet_converging_at_dt2": len(cands)}
    cands.sort()
    resolved = 0
    for _, n, gi, b in cands[:3]:
        conf = fc.confirm(groups[gi], b, name, mutant=mutant)
        details.setdefault("confirmations", []).append(conf)
        if conf["survives"]:
            return claim.result("violated", samples=n_runs, seed=budget.seed, worst_margin=-conf["value_dt4"],
                                tolerance=conf["rounding_tol"], certificate="numerical",
                                counterexample=fc.case_dict(groups[gi], b, name, conf, claim.id),
                                details=details,
                                message=f"residual {conf['value_dt4']:.3e} does not shrink with the step "
                                        f"(estimate {conf['error_estimate_dt2']:.1e})")
        resolved += conf["value_dt4"] <= 0.5 * conf["value_dt2"] or conf["value_dt4"] <= conf["rounding_tol"]
    if cands and resolved == len(cands):
        worst_ratio = 1.0  # every slow run converges at dt/4
        details["resolved_at_dt4"] = resolved
    if incomplete:
        return claim.result("inconclusive", samples=n_runs, seed=budget.seed, details=details,
                            message=f"{incomplete}/{n_runs} runs did not complete (diverged or non-finite)")
    if worst_ratio <= 1.0:
        med = details["observed_order"]["median"]
        # margin: how far inside its own error estimate the worst run stays (>= 0: holds; a run that
        # only converged at dt/4 counts as 0)
        return claim.result("holds-on-samples", samples=n_runs, seed=budget.seed,
                            worst_margin=float(max(0.0, worst_gap)) if cands else float(worst_gap),
                            tolerance=None, details=details,
                            message=f"residual at dt/2 within its step-halving estimate on {n_runs} runs "
                                    f"(max {worst_abs:.2e}, relative {worst_rel:.1e}, observed order "
                                    f"{med:.2f} median)" if med is not None else "residual at rounding level")
    return claim.result("inconclusive", samples=n_runs, seed=budget.seed, worst_margin=-worst_abs, details=details,
                        message=f"residual/estimate ratio up to {worst_ratio:.2g} but not confirmed at dt/4")


def _combined(claim: Claim, budget: Budget, evidence: FunctionalRuns, name: str, assumption: str, *,
              hard: HardFamilies | None = None, families: tuple = ()) -> ClaimResult:
    """A paper claim split by history: conditional when it holds for rest histories (sampled runs and
    the hard ``families``) and is violated for non-rest ones (exact case at 0+ first); the paper does
    not say which history it assumes."""
    rest = check_nonpositive(claim, budget, evidence, name, kinds=REST_KINDS, hard=hard, families=families)
    nonrest = check_nonpositive(claim, budget, evidence, name, kinds=NONREST_KINDS, exact=True)
    details = {"rest": {"verdict": rest.verdict, "message": rest.message, **rest.details},
               "nonrest": {"verdict": nonrest.verdict, "message": nonrest.message, **nonrest.details},
               "space": rest.details.get("space", "") + " | non-rest: " + nonrest.details.get("space", "")}
    n = (rest.samples or 0) + (nonrest.samples or 0)
    if rest.verdict == "holds-on-samples" and nonrest.verdict == "violated":
        return claim.result("conditional", samples=n, seed=budget.seed, worst_margin=nonrest.worst_margin,
                            counterexample=nonrest.counterexample, certificate=nonrest.certificate, details=details,
                            message=f"holds only under the assumption: {assumption} ({rest.samples} rest runs, "
                                    f"max {rest.details['quantity']} = {0.0 - (rest.worst_margin or 0.0):.3g}); fails "
                                    f"otherwise: {nonrest.message}")
    if rest.verdict == "violated":
        return claim.result("violated", samples=n, seed=budget.seed, worst_margin=rest.worst_margin,
                            counterexample=rest.counterexample, certificate=rest.certificate, details=details,
                            message=f"fails even for rest histories: {rest.message}")
    verdict = "holds-on-samples" if (rest.verdict == nonrest.verdict == "holds-on-samples") else "inconclusive"
    return claim.result(verdict, samples=n, seed=budget.seed, worst_margin=min(rest.worst_margin, nonrest.worst_margin),
                        details=details, message=f"rest: {rest.message}; non-rest: {nonrest.message}")


def check_identity_proved(claim: Claim, budget: Budget, coarse: FunctionalRuns, fine: FunctionalRuns, name: str,
                          proof: str, *, mutant=None) -> ClaimResult:
    """An identity for dV/dt: ``proved`` when the sympy per-node / per-edge proof ``proof`` reduces to 0
    (every graph, matrix gains) AND the trajectory check (4th-order difference of V, Richardson
    estimate) agrees; a trajectory violation wins over the proof (something would be wrong)."""
    res = check_identity(claim, budget, coarse, fine, name, mutant=mutant)
    if res.verdict != "holds-on-samples" or mutant is not None:
        return res
    from ...analysis.symbolic import run_proof

    rec = run_proof(proof)
    if rec["verdict"] != "proved":
        return res
    return claim.result("proved", samples=res.samples, seed=budget.seed, worst_margin=res.worst_margin,
                        details={**res.details, "symbolic": rec},
                        message=f"sympy: dV/dt - rhs is a sum of node terms (zero for any matrix K_D,i + P_i) and "
                                f"per-edge terms (zero with free-quaternion rotations), so the identity holds on every "
                                f"graph; along {res.samples} sampled runs {res.message}")


def _symbolic(claim: Claim, budget: Budget) -> ClaimResult:
    from ...analysis.symbolic.functional import dW_steps

    steps = dW_steps()
    ok = all(s["residual"] == "0" for s in steps)
    return claim.result("proved" if ok else "inconclusive", details={"steps": steps},
                        method="sympy: residuals of each algebraic step reduced to exactly 0",
                        message=f"{sum(s['residual'] == '0' for s in steps)}/{len(steps)} steps reduce to 0: "
                                + "; ".join(s["name"] for s in steps))


def sharpness_group(fraction: float, *, eps: float = 0.05, tau: float = 0.02, k_P: float = 10.0) -> fe.Group:
    """The two-body case that attains the bound (*) of docs/functional.md to leading order.

    Both bodies at the identity at t = 0; before, they turned about the same axis in opposite
    directions with speed ``eps`` (after a boundary layer of width ``tau`` at s = -T that makes
    ``e_ij(0) = 0``). Damping ``K_D,i + P_i = fraction * T k_P |N_i| I``.
    """
    from ...core.network import network_from
    from ...core.system import PAPER_INERTIA, System

    net = network_from("path:2")
    delay = 1.0
    G = fraction * delay * k_P
    sysm = System.build(net, inertia=PAPER_INERTIA, k_v=1.0, k_P=k_P, P=0.5, K_D=max(G - 0.5, 0.0), delay=delay)
    alpha = np.array([eps, -eps])
    axes = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": (-2 * alpha).tolist(),
            "k": 1, "shape": "exp", "tau": tau}
    return fe.Group(network=net, delay=delay, systems=(sysm,), R0=np.stack([np.eye(3)] * 2)[None],
                    w0=(alpha[:, None] * axes)[None], histories=(desc,), kinds=("axis-profile",), dt=delay / 40,
                    t_end=0.5)


def check_sharpness(claim: Claim, budget: Budget, *, fraction: float = 0.8) -> ClaimResult:
    """dW/dt <= 0 for every history with damping ``fraction`` of Theorem 1's rule: violated by
    :func:`sharpness_group` when fraction < 1 (while the same history at the rule gives dW/dt < 0)."""
    conf = fc.confirm(sharpness_group(fraction), 0, "dWdt")
    at_rule = fc.confirm(sharpness_group(1.0), 0, "dWdt")
    details = {"fraction_of_rule": fraction, "case": conf, "same_history_at_the_rule": at_rule,
               "leading_order_prediction": 2 * 0.05 ** 2 * 10.0 * (1 - fraction)}
    if conf["survives"]:
        g = sharpness_group(fraction)
        return claim.result("violated", samples=1, seed=budget.seed, worst_margin=-conf["value_dt4"],
                            tolerance=conf["rounding_tol"], counterexample=fc.case_dict(g, 0, "dWdt", conf, claim.id),
                            certificate="numerical",
                            details=details,
                            message=f"with K_D,i + P_i = {fraction:g} T k_P |N_i| I a two-body history gives dW/dt = "
                                    f"{conf['value_dt4']:.3e} at t = {conf['t']:.3g} s (estimate "
                                    f"{conf['error_estimate_dt2']:.1e}); at the rule the same history gives "
                                    f"max dW/dt = {at_rule['value_dt4']:.3e}: the rule cannot be weakened for W")
    return claim.result("holds-on-samples", samples=1, seed=budget.seed, worst_margin=-conf["value_dt4"],
                        details=details, message=f"the constructed history gives max dW/dt = {conf['value_dt4']:.3e}")


def paper_gain_group(budget: Budget) -> fe.Group:
    """The paper's tree and second-simulation gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i at the rule),
    random attitudes (angles up to 0.95 pi), rest history with w(0) = 0 and w(0) ~ N(0, 1)."""
    from ...sim.presets import preset

    sc = preset("paper-sim2")
    B = {"quick": 8, "default": 16, "thorough": 64}[budget.level]
    rng = np.random.default_rng([budget.seed, 4, 7])
    v = rng.normal(size=(B, 6, 3))
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    from ...core import so3

    R0 = so3.exp(v * rng.uniform(0, 0.95 * np.pi, size=(B, 6, 1)))
    w0 = rng.normal(size=(B, 6, 3)) * (np.arange(B) % 2 == 1)[:, None, None]
    kinds = tuple("rest" if b % 2 else "rest0" for b in range(B))
    return fe.Group(network=sc.system.network, delay=1.0, systems=(sc.system,) * B, R0=R0, w0=w0,
                    histories=({"type": "rest"},) * B, kinds=kinds, dt=0.02,
                    t_end={"quick": 10.0, "default": 20.0, "thorough": 40.0}[budget.level])


def check_paper_gains(claim: Claim, budget: Budget, hard: HardFamilies, *, family: str = "paper_tree",
                      sampled: bool = True) -> ClaimResult:
    """dV/dt <= 0 with the paper's gains and rest histories: the seeded hard ``family`` first, then (with
    ``sampled``) random attitudes on the paper's tree (one batched call)."""
    groups, runs = (), ()
    if sampled:
        g = paper_gain_group(budget)
        traj, fs = fe.run_group(g, 1)
        groups, runs = (g,), ((traj, fs),)
    ev = FunctionalRuns(rule="meets", factor=1, groups=groups, runs=runs)
    res = check_nonpositive(claim, budget, ev, "dVdt", kinds=REST_KINDS, hard=hard, families=(family,))
    space = ("the paper's gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I, H), T = 1, rest history: "
             f"{hard.descriptions[family]}" + ("; random attitudes on the paper's tree (angles up to 0.95 pi), "
                                              "w(0) = 0 or N(0, 1)" if sampled else ""))
    return ClaimResult(**{**res.as_dict(), "details": {**res.details, "space": space}})


REST_ASSUMPTION = "rest initial history (w = 0 on [-T, 0])"

_S = "simulation on seeded random samples (numpy); violations confirmed at dt, dt/2, dt/4"
_EVIDENCE = {"meets": "functional_meets", "below": "functional_below", "sum": "functional_sum"}


def _nonpos(cid: str, name: str, *, kinds=ALL_KINDS, rule: str = "meets", note: str = "", exact: bool = False,
            families: tuple = ()):
    """(check, requires) of a claim "quantity ``name`` <= 0" on the sampled runs of ``rule`` (plus the
    hard ``families`` and, with ``exact``, the exact non-rest case)."""
    ev_name = _EVIDENCE[rule]
    if families:
        def run_h(budget, evidence, hard):
            return check_nonpositive(CLAIMS_BY_ID[cid], budget, evidence, name, kinds=kinds, note=note, exact=exact,
                                     hard=hard, families=families)
        return _bind_hard(run_h, ev_name)

    def run(budget: Budget, evidence: FunctionalRuns) -> ClaimResult:
        return check_nonpositive(CLAIMS_BY_ID[cid], budget, evidence, name, kinds=kinds, note=note, exact=exact)

    return _bind(run, ev_name)


def _combined_claim(cid: str, name: str, families: tuple = ("rest0", "rest")):
    def check(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies) -> ClaimResult:
        return _combined(CLAIMS_BY_ID[cid], budget, functional_meets, name, REST_ASSUMPTION, hard=functional_hard,
                         families=families)
    return check, ("functional_meets", "functional_hard")


def _bind_hard(run, evidence_name: str):
    if evidence_name == "functional_meets":
        def check(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies) -> ClaimResult:
            return run(budget, functional_meets, functional_hard)
    elif evidence_name == "functional_below":
        def check(budget: Budget, *, functional_below: FunctionalRuns, functional_hard: HardFamilies) -> ClaimResult:
            return run(budget, functional_below, functional_hard)
    else:
        raise ValueError(f"no hard families for {evidence_name}")
    return check, (evidence_name, "functional_hard")


def _bind(run, evidence_name: str):
    """A check taking the evidence ``evidence_name`` as a keyword-only argument of that name."""
    if evidence_name == "functional_meets":
        def check(budget: Budget, *, functional_meets: FunctionalRuns) -> ClaimResult:
            return run(budget, functional_meets)
    elif evidence_name == "functional_below":
        def check(budget: Budget, *, functional_below: FunctionalRuns) -> ClaimResult:
            return run(budget, functional_below)
    else:
        def check(budget: Budget, *, functional_sum: FunctionalRuns) -> ClaimResult:
            return run(budget, functional_sum)
    return check, (evidence_name,)


def _identity(cid: str, name: str, proof: str):
    def check(budget: Budget, *, functional_meets: FunctionalRuns, functional_meets_fine: FunctionalRuns) -> ClaimResult:
        return check_identity_proved(CLAIMS_BY_ID[cid], budget, functional_meets, functional_meets_fine, name, proof)
    return check, ("functional_meets", "functional_meets_fine")


def _paper_gains(cid: str, family: str, sampled: bool):
    def check(budget: Budget, *, functional_hard: HardFamilies) -> ClaimResult:
        return check_paper_gains(CLAIMS_BY_ID[cid], budget, functional_hard, family=family, sampled=sampled)
    return check, ("functional_hard",)


def _c(id, group, eq, statement, fn, method=_S, source="finding"):
    check, requires = fn if isinstance(fn, tuple) else (fn, ())
    return Claim(id=id, group=group, equation=eq, statement=statement, method=method, check=check, requires=requires,
                 source=source)


_STUB = {c.id: c.statement for c in PAPER_CLAIMS}
_SE = _S + "; exact non-rest case at t = 0+ (rational arithmetic)"
_SH = _S + "; seeded hard families"
CLAIMS: tuple[Claim, ...] = (
    _c("proof.eq14", "functional", "(14)", _STUB["proof.eq14"], _identity("proof.eq14", "eq14", "proof.eq14.edge"),
       method="sympy per node and per edge (free-quaternion rotations, matrix gains) + 4th-order difference of V vs "
              "(14) at dt and dt/2", source="paper"),
    _c("proof.eq16", "functional", "(16)", _STUB["proof.eq16"], _identity("proof.eq16", "eq16", "proof.eq16.edge"),
       method="sympy per node and per edge (free-quaternion rotations, matrix gains) + 4th-order difference of V vs "
              "(16) at dt and dt/2", source="paper"),
    _c("functional.monotone", "functional", "(13)",
       "V of (13) is non-increasing along trajectories (dV/dt <= 0); the reader's assumption, not the proof's",
       _nonpos("functional.monotone", "dVdt", exact=True), method=_SE),
    _c("functional.monotone.rest", "functional", "(13)",
       "dV/dt <= 0 along trajectories with a rest history (w = 0 on [-T, 0]; w(0) = 0 or not)",
       _nonpos("functional.monotone.rest", "dVdt", kinds=REST_KINDS, families=("rest", "rest0")), method=_SH),
    _c("functional.monotone.rest0", "functional", "(13)",
       "dV/dt <= 0 along trajectories with the rest history and w(0) = 0 (the paper's simulation setting)",
       _nonpos("functional.monotone.rest0", "dVdt", kinds=("rest0",), families=("rest0",)), method=_SH),
    _c("functional.monotone.paper_gains", "functional", "(13)",
       "with the paper's tree and gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I), dV/dt <= 0 "
       "along rest-history trajectories",
       _paper_gains("functional.monotone.paper_gains", "paper_tree", True),
       method="simulation: a seeded hard family (two adjacent bodies with opposite velocities) + random attitudes; "
              "violations confirmed at dt, dt/2, dt/4"),
    _c("functional.monotone.paper_gains_two_bodies", "functional", "(13)",
       "with the paper's gains and inertia on two bodies (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I), "
       "dV/dt <= 0 along rest-history trajectories",
       _paper_gains("functional.monotone.paper_gains_two_bodies", "rest", False),
       method="simulation: w(0) = +-a v (v: smallest principal axis of H), rest history; confirmed at dt, dt/2, dt/4"),
    _c("functional.V_le_V0", "functional", "(20)", "V(t) <= V(0) for all t >= 0 (gains meeting Theorem 1's rule)",
       _nonpos("functional.V_le_V0", "V-V0", exact=True), method=_SE),
    _c("functional.V_le_V0.rest", "functional", "(20)", "V(t) <= V(0) for rest histories (gains meeting the rule)",
       _nonpos("functional.V_le_V0.rest", "V-V0", kinds=REST_KINDS, families=("rest0", "rest")), method=_SH),
    _c("proof.eq19", "functional", "(19)", _STUB["proof.eq19"], _combined_claim("proof.eq19", "balance20"),
       method=_SE + "; (19) is (20) before D_i is named: the same inequality, the same quantity", source="paper"),
    _c("proof.eq20", "functional", "(20)", _STUB["proof.eq20"], _combined_claim("proof.eq20", "balance20"),
       method=_SE, source="paper"),
    _c("proof.eq20.rest", "functional", "(20)", "(20) along trajectories with a rest history (w = 0 on [-T, 0])",
       _nonpos("proof.eq20.rest", "balance20", kinds=REST_KINDS, families=("rest0", "rest")), method=_SH),
    _c("proof.eq20.nonrest", "functional", "(20)",
       "(20) along trajectories with non-rest histories consistent with (1) (constant velocity, axis profiles)",
       _nonpos("proof.eq20.nonrest", "balance20", kinds=NONREST_KINDS, exact=True), method=_SE),
    _c("proof.eq18", "functional", "(18)", _STUB["proof.eq18"], _combined_claim("proof.eq18", "eq18"), method=_SE,
       source="paper"),
    _c("proof.eq18.rest", "functional", "(18)", "(18) for every ordered pair, rest history",
       _nonpos("proof.eq18.rest", "eq18", kinds=REST_KINDS, families=("rest0", "rest")), method=_SH),
    _c("proof.eq18.nonrest", "functional", "(18)", "(18) for every ordered pair, non-rest histories",
       _nonpos("proof.eq18.nonrest", "eq18", kinds=NONREST_KINDS, exact=True), method=_SE),
    _c("proof.eq18.corrected", "functional", "(18)",
       "int_0^t X_ij <= (T/2) int_0^t (|w_i|^2 + |w_j|^2) + (Q_j(0) - Q_j(t))/2, "
       "Q_j(t) = int_{t-T}^t (s - t + T)|w_j(s)|^2 ds, for every history",
       _nonpos("proof.eq18.corrected", "eq18corr")),
    _c("proof.eq20.below_rule", "functional", "(20)",
       "with K_D,i below T k_P |N_i| I (D_i indefinite), (20) still holds for rest histories",
       _nonpos("proof.eq20.below_rule", "balance20", kinds=REST_KINDS, rule="below", families=("below",),
               note="; (20) never uses the rule: what fails below it is D_i >= 0, see functional.V_le_V0.below_rule"),
       method=_SH),
    _c("functional.V_le_V0.below_rule", "functional", "(20)",
       "with K_D,i below T k_P |N_i| I, V(t) <= V(0) still holds (rest histories)",
       _nonpos("functional.V_le_V0.below_rule", "V-V0", kinds=REST_KINDS, rule="below", families=("below",)),
       method=_SH),
    _c("functional.W_monotone", "functional", "W",
       "W = V + (k_P/2) sum_i sum_{j in N_i} int_{-T}^0 int_{t+theta}^t |w_j|^2 ds dtheta has dW/dt <= 0 along "
       "every trajectory, every history, under Theorem 1's rule",
       _nonpos("functional.W_monotone", "dWdt")),
    _c("functional.W_balance", "functional", "W",
       "W(t) + dissipation integrals of (20) <= W(0) for every history (the corrected (20))",
       _nonpos("functional.W_balance", "Wbalance")),
    _c("functional.W_monotone.sum_rule", "functional", "W",
       "dW/dt <= 0 already when K_D,i + P_i >= T k_P |N_i| I (K_D,i itself below the rule)",
       _nonpos("functional.W_monotone.sum_rule", "dWdt", rule="sum")),
    _c("functional.W_rule_sharp", "functional", "W",
       "dW/dt <= 0 for every history also with K_D,i + P_i = 0.8 T k_P |N_i| I (below Theorem 1's rule)",
       lambda b: check_sharpness(CLAIMS_BY_ID["functional.W_rule_sharp"], b),
       method="constructed two-body history attaining the Cauchy-Schwarz bound; confirmed at dt, dt/2, dt/4"),
    _c("functional.dW_symbolic", "functional", "W",
       "dW/dt = -(k_v/2) sum|e_ij|^2 - sum w_i^T (K_D,i + P_i - k_P T |N_i| I) w_i - k_P sum_ij [(a_ij - b_j)^2/2 + "
       "(a_ij b_j - X_ij)] with a_ij = sqrt(T)|w_i|, b_j = (int_{t-T}^t |w_j|^2)^(1/2); each algebraic step",
       lambda b: _symbolic(CLAIMS_BY_ID["functional.dW_symbolic"], b), method="sympy"),
)
CLAIMS_BY_ID = {c.id: c for c in CLAIMS}

REPLAYERS = {"functional-case": fc.replay_case}
