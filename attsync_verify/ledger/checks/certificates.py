"""Claims about the a-priori synchronization certificates (issue 13; docs/certificates.md). All are
the toolkit's findings (source ``finding``):

* ``certificates.symbolic`` -- every algebraic step (sympy, :mod:`attsync_verify.analysis.symbolic.certificates`);
* ``certificates.soundness`` -- every certified run keeps its certificate's guarantee at every sample
  and synchronizes (evidence ``certificate_runs``); a run that breaks it is re-run at dt/2 and dt/4
  (and one that has not synchronized by the horizon, over 4x the horizon) before it counts;
* ``certificates.conservatism`` -- per graph family, the fraction of uncertified runs (W(0) between
  the largest threshold and 4x it) that keep Theorem 2's assumption, and that synchronize;
* ``certificates.level_set`` -- the level-set values ``U_A``/``U_B`` are the infima of the potential over
  the attitudes that break the assumption / the 90 deg ball (attained by the single-axis minimiser; no
  sampled 3-D configuration below them);
* ``certificates.cone_bound`` -- the bound on W(0) over a cone of rest-history starts (used by the largest
  certified cone) holds on samples and is attained on bipartite graphs.
"""

from __future__ import annotations

import numpy as np

from ...analysis import certificates as ac
from ...core import so3
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, System
from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.certificates import CertificateRuns, case_from_run, evaluate_run, rerun_case, simulate_group

__all__ = ["CLAIMS", "REPLAYERS", "check_soundness", "check_conservatism", "check_level_set", "check_cone_bound",
           "replay_certificate_case", "LEVEL_GRAPHS"]

#: graphs of the level-set and cone checks (plus random ones drawn from the budget's seed)
LEVEL_GRAPHS = ("path:2", "path:5", "star:5", "paper-tree", "ring:3", "ring:4", "ring:5", "ring:6", "ring:7",
                "ring:8", "complete:4", "wheel:6", "random:7:2:1", "random:8:3:2")
#: failing runs refined one at a time at dt, dt/2, dt/4 after the batched 4x-horizon rerun
MAX_CONFIRM = 8


def _key(entry) -> str:
    return entry["guarantee"] if entry["root"] is None else f"ball@{entry['root']}"


def _factor(threshold_factor, name: str) -> float:
    return float(threshold_factor.get(name, 1.0) if isinstance(threshold_factor, dict) else threshold_factor)


def _certified(row, name: str, factor: float) -> bool:
    c = row["certificates"][name]
    if factor == 1.0:
        return bool(c["certified"])
    return (row["rule"] == "strict" and c["threshold"] is not None
            and row["W0"] + row["W0_error"] < factor * c["threshold"])


def _judge(reruns: list, key: str) -> dict:
    """A candidate re-run at dt, dt/2 and dt/4 over 4x the horizon. A broken guarantee persists when the margin
    at dt/4 is negative beyond 10x its step-halving change; a failure to synchronize persists when every rerun
    settles at an unsynchronized equilibrium; the candidate is resolved when every rerun keeps the guarantee
    and synchronizes (anything else is undecided)."""
    m = [r["margins"][key]["min_deg"] for r in reruns]
    est = abs(m[1] - m[2])
    states = [r["state"] for r in reruns]
    broken = bool(m[2] < 0 and -m[2] > 10 * est)
    stuck = all(s == "equilibrium" for s in states)
    resolved = all(x > 0 for x in m) and all(r["synchronized"] for r in reruns)
    return {"margins_deg": m, "error_estimate_deg": est, "states": states, "guarantee_broken": broken,
            "settles_unsynchronized": stuck, "survives": broken or stuck, "resolved": resolved, "horizon_factor": 4}


def check_soundness(claim: Claim, budget: Budget, runs: CertificateRuns, *,
                    threshold_factor: float | dict = 1.0) -> ClaimResult:
    """Every run certified by a certificate (its threshold times ``threshold_factor``, a number or a dict by
    certificate name: 2 is the mutant) keeps that certificate's guarantee at every sample and synchronizes.

    Every run that fails for some certificate is re-run over 4x the horizon (batched per group): one that now
    synchronizes and keeps every guarantee was only slow. What is left is re-run one at a time at dt, dt/2 and
    dt/4 (smallest network first, broken guarantees before slow synchronization, at most :data:`MAX_CONFIRM`
    runs) and judged for each certificate that certified it.

    Parameters
    ----------
    claim : Claim
    budget : Budget
    runs : CertificateRuns
    threshold_factor : float or dict

    Returns
    -------
    ClaimResult
        ``holds-on-samples`` (N = certified runs), ``violated`` with a replayable ``certificate-case``, or
        ``inconclusive`` (no certified run, or failures that refinement did not settle).

    Examples
    --------
    >>> empty = CertificateRuns(groups=(), rows=(), paper=(0, 0), space="none")
    >>> check_soundness(CLAIMS_BY_ID["certificates.soundness"], Budget(samples=1, level="quick"), empty).verdict
    'inconclusive'
    """
    per = {name: {"certified": 0, "kept": 0, "synchronized": 0, "synchronized_after_4x": 0, "worst_margin_deg": None,
                  "largest_rho": None} for name in ac.CERTIFICATE_NAMES}
    fails: dict = {}
    certified_runs = 0
    for idx, row in enumerate(runs.rows):
        any_cert = False
        for name in ac.CERTIFICATE_NAMES:
            if not _certified(row, name, _factor(threshold_factor, name)):
                continue
            any_cert = True
            p = per[name]
            p["certified"] += 1
            m = row["margins"][_key(row["certificates"][name])]["min_deg"]
            p["worst_margin_deg"] = m if p["worst_margin_deg"] is None else min(p["worst_margin_deg"], m)
            ratio = row["W0"] / row["certificates"][name]["threshold"]
            p["largest_rho"] = ratio if p["largest_rho"] is None else max(p["largest_rho"], ratio)
            p["kept"] += m > 0
            p["synchronized"] += bool(row["synchronized"])
            if m <= 0 or not row["synchronized"]:
                fails.setdefault(idx, []).append((name, "guarantee" if m <= 0 else "sync"))
        certified_runs += any_cert
    details = {"space": runs.space, "runs": runs.N, "certified_runs": certified_runs, "per_certificate": per,
               "threshold_factor": threshold_factor, "failure_rate_bound": 3.0 / certified_runs if certified_runs
               else None, "synchronized_means": "analysis.theorem2 sync_report over the final 10 s (edge angles < 1 "
                                                 "deg, |w| < 1e-3 rad/s)", "resolved_runs": []}
    # 1. every failing run once more over 4x the horizon, batched per group: slow synchronization resolves here
    by_group: dict = {}
    for idx in fails:
        by_group.setdefault(runs.rows[idx]["group"], []).append(idx)
    late_rows = {}
    for gi, idxs in by_group.items():
        g = runs.groups[gi]
        traj = simulate_group(g, runs=[runs.rows[i]["b"] for i in idxs], t_end=4.0 * g.t_end)
        for k, i in enumerate(idxs):
            late_rows[i] = evaluate_run(g, runs.rows[i]["b"], traj, k)
    tried, unresolved = [], 0
    remaining = []
    for idx in sorted(fails):
        r = late_rows[idx]
        if r["synchronized"] and all(r["margins"][_key(runs.rows[idx]["certificates"][n])]["min_deg"] > 0
                                     for n, _ in fails[idx]):
            details["resolved_runs"].append(idx)
            for name, kind in fails[idx]:
                per[name]["synchronized"] += 1
                per[name]["synchronized_after_4x"] += 1
        else:
            remaining.append(idx)
    # 2. what is left, one run at a time at dt, dt/2, dt/4 (smallest network first, broken guarantees first)
    order = sorted(remaining, key=lambda i: (runs.rows[i]["n"], min(k == "sync" for _, k in fails[i]), i))
    for idx in order[:MAX_CONFIRM]:
        row = runs.rows[idx]
        g = runs.groups[row["group"]]
        reruns = rerun_case(case_from_run(g, row["b"], claim=claim.id, certificate=fails[idx][0][0]),
                            factors=(1, 2, 4), horizon=4.0)
        judged = []
        for name, kind in fails[idx]:
            conf = _judge(reruns, _key(row["certificates"][name]))
            judged.append(conf)
            tried.append({"run": idx, "certificate": name, "candidate": kind, **conf})
            if conf["survives"]:
                case = case_from_run(g, row["b"], claim=claim.id, certificate=name,
                                     factor=_factor(threshold_factor, name))
                case["guarantee_key"] = _key(row["certificates"][name])
                case["confirmation"] = conf
                details["confirmations"] = tried
                what = (f"its guarantee ({row['certificates'][name]['guarantee']}) fails: least margin "
                        f"{conf['margins_deg'][2]:.3g} deg at dt/4" if conf["guarantee_broken"] else
                        "it settles at an unsynchronized equilibrium (dt, dt/2, dt/4, 4x the horizon)")
                return claim.result("violated", samples=certified_runs, seed=budget.seed, certificate="numerical",
                                    worst_margin=min(v["worst_margin_deg"] for v in per.values()
                                                     if v["worst_margin_deg"] is not None),
                                    counterexample=case, details=details,
                                    message=f"{len(fails)} certified runs fail at first; confirmed: {name} on "
                                            f"{row['network']} (n = {row['n']}, {row['start']} start, W(0) = "
                                            f"{row['W0']:.4g} < {_factor(threshold_factor, name):g} x "
                                            f"{row['certificates'][name]['threshold']:.4g}), {what}")
        if all(c["resolved"] for c in judged):
            details["resolved_runs"].append(idx)
            for name, kind in fails[idx]:
                if kind == "sync":
                    per[name]["synchronized"] += 1
                    per[name]["synchronized_after_4x"] += 1
        else:
            unresolved += 1
    details["confirmations"] = tried
    if certified_runs == 0:
        return claim.result("inconclusive", samples=0, seed=budget.seed, details=details,
                            message=f"no certified run among {runs.N}")
    if unresolved or len(remaining) > MAX_CONFIRM:
        return claim.result("inconclusive", samples=certified_runs, seed=budget.seed, details=details,
                            message=f"{len(fails)} certified runs fail at first, {unresolved} not resolved by "
                                    f"refinement{'' if len(remaining) <= MAX_CONFIRM else ' (too many to re-run)'}")
    worst = min((v["worst_margin_deg"] for v in per.values() if v["worst_margin_deg"] is not None), default=None)
    counts = ", ".join(f"{k} {v['certified']}" for k, v in per.items())
    late = len(details["resolved_runs"])
    return claim.result("holds-on-samples", samples=certified_runs, seed=budget.seed, worst_margin=worst,
                        details=details,
                        message=f"{certified_runs} of {runs.N} runs certified ({counts}); every one kept its guarantee "
                                f"at every sample (least margin {worst:.3g} deg) and synchronized"
                                f"{f' ({late} only within 4x the horizon)' if late else ''}; "
                                + (f"failure rate < {3.0 / certified_runs:.3g} (95%)" if certified_runs >= 3 else
                                   f"{certified_runs} run(s) are too few for a failure-rate bound (3/N needs N >= 3)"))


def check_conservatism(claim: Claim, budget: Budget, runs: CertificateRuns) -> ClaimResult:
    """Per family, among the random starts certified by no certificate (W(0) in [1, 4] x the largest threshold),
    the fraction that keep Theorem 2's assumption at every sample and the fraction that synchronize.

    Parameters
    ----------
    claim : Claim
    budget : Budget
    runs : CertificateRuns

    Returns
    -------
    ClaimResult
        ``holds-on-samples`` when every family has an uncertified run that synchronized (the certificates are
        not necessary), else ``inconclusive``; the fractions are in ``details["per_family"]``.

    Examples
    --------
    >>> empty = CertificateRuns(groups=(), rows=(), paper=(0, 0), space="none")
    >>> check_conservatism(CLAIMS_BY_ID["certificates.conservatism"], Budget(samples=1, level="quick"), empty).verdict
    'inconclusive'
    """
    fam: dict = {}
    for row in runs.rows:
        if row["start"] != "random" or row["target"] != "none" or row["certified"]:
            continue
        f = fam.setdefault(row["family"], {"uncertified": 0, "kept_assumption": 0, "synchronized": 0})
        f["uncertified"] += 1
        f["kept_assumption"] += row["margins"]["assumption"]["min_deg"] > 0
        f["synchronized"] += bool(row["synchronized"])
    for f in fam.values():
        f["fraction_kept"] = f["kept_assumption"] / f["uncertified"]
        f["fraction_synchronized"] = f["synchronized"] / f["uncertified"]
    total = sum(f["uncertified"] for f in fam.values())
    details = {"space": runs.space, "sample": "random starts with W(0) = rho x the largest threshold, rho uniform in "
                                              "[1, 1.5] and [1.5, 4] in turn (certified by none)", "per_family": fam}
    msg = "; ".join(f"{k}: {v['synchronized']}/{v['uncertified']} synchronized, {v['kept_assumption']}/"
                    f"{v['uncertified']} kept the assumption" for k, v in fam.items())
    if not fam or any(f["synchronized"] == 0 for f in fam.values()):
        return claim.result("inconclusive", samples=total, seed=budget.seed, details=details,
                            message=f"a family without an uncertified synchronized run: {msg or 'no runs'}")
    return claim.result("holds-on-samples", samples=total, seed=budget.seed,
                        worst_margin=min(f["fraction_synchronized"] for f in fam.values()), details=details,
                        message=f"the certificates are sufficient, not necessary: {msg}")


def _violating_samples(rng, net, count: int, root: int | None) -> np.ndarray:
    """Random 3-D attitude sets scaled so that their largest pair angle (or, with ``root``, their largest angle
    from body ``root``) is between 90 and 120 deg: each breaks the assumption (or the ball). Bisection on the
    scale, batched over the samples; shapes that never get far enough apart are drawn again."""
    guarantee = "assumption" if root is None else "ball"
    out = np.empty((0, net.n, 3, 3))
    while out.shape[0] < count:
        k = 2 * (count - out.shape[0])
        Rc = so3.random_rotations(rng, (k,))[:, None]
        v = rng.normal(size=(k, net.n, 3)) * rng.uniform(0.2, 1.0, size=(k, net.n, 1))
        goal = np.radians(rng.uniform(0.0, 30.0, size=k))
        hi = np.pi / np.max(np.linalg.norm(v, axis=-1), axis=-1)
        ok = -ac.guarantee_margins(Rc @ so3.exp(hi[:, None, None] * v), net, guarantee, root) >= goal
        Rc, v, goal, hi = Rc[ok], v[ok], goal[ok], hi[ok]
        lo = np.zeros_like(hi)
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            below = -ac.guarantee_margins(Rc @ so3.exp(mid[:, None, None] * v), net, guarantee, root) < goal
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        out = np.concatenate([out, Rc @ so3.exp(hi[:, None, None] * v)])
    return out[:count]


def _U(R, net) -> np.ndarray:
    e = net.edges
    return np.sum(so3.phi(np.swapaxes(R[..., e[:, 1], :, :], -1, -2) @ R[..., e[:, 0], :, :]), axis=-1)


def check_level_set(claim: Claim, budget: Budget, *, scale: float = 1.0) -> ClaimResult:
    """U_A and U_B against sampled violating configurations and their single-axis minimisers (``scale`` != 1:
    the mutant values scale x U).

    Parameters
    ----------
    claim : Claim
    budget : Budget
    scale : float

    Returns
    -------
    ClaimResult

    Examples
    --------
    >>> r = check_level_set(CLAIMS_BY_ID["certificates.level_set"], Budget(samples=1, level="quick"))  # doctest: +SKIP
    >>> r.verdict                                                                                        # doctest: +SKIP
    'holds-on-samples'
    """
    rng = np.random.default_rng([budget.seed, 131])
    per_graph = 40 if budget.level == "quick" else 120 if budget.level == "default" else 600
    rows, worst, n_samples = [], np.inf, 0
    names = list(LEVEL_GRAPHS) + [f"random:{int(rng.integers(4, 9))}:{int(rng.integers(1, 3))}:{budget.seed + k}"
                                  for k in range(2)]
    for name in names:
        net = network_from(name)
        gb = ac.graph_bounds(net)
        for label, U, pair, p in (("U_A", gb.U_A, gb.pair_A, gb.p_A), ("U_B", gb.U_B, (gb.root_B, gb.target_B), gb.p_B)):
            U = scale * U
            root = None if label == "U_A" else gb.root_B
            Rm = so3.exp(p[:, None] * np.array([0.0, 0.0, 1.0]))
            ang = so3.angle(Rm[pair[1]].T @ Rm[pair[0]])
            attained = float(_U(Rm, net))
            samples = _violating_samples(rng, net, per_graph, root)
            near = so3.exp(0.05 * rng.normal(size=(per_graph, net.n, 3))) @ Rm[None]   # 3-D perturbations of it
            m = -ac.guarantee_margins(near, net, "assumption" if root is None else "ball", root)
            near = near[m >= 0]
            Us = np.concatenate([_U(samples, net), _U(near, net)])
            n_samples += Us.size + 1
            slack = float(min(Us.min(), attained) - U)
            worst = min(worst, slack / max(U, 1e-300))
            rows.append({"graph": name, "value": label, "U": U, "attained_by_minimiser": attained,
                         "minimiser_angle_deg": float(np.degrees(ang)), "level_gap": gb.level_gap,
                         "least_sampled_U": float(Us.min()), "samples": int(Us.size), "slack": slack})
    details = {"graphs": rows, "sampled": f"{per_graph} random 3-D attitude sets per value and graph with the largest "
                                          "pair angle (U_B: angle from the root) in [90, 120] deg, plus the "
                                          "minimiser perturbed in 3-D (kept when still violating)"}
    bad = [r for r in rows if r["slack"] < -1e-9 * max(1.0, r["U"]) or abs(r["minimiser_angle_deg"] - 90) > 1e-6]
    if bad:
        b = bad[0]
        return claim.result("violated", samples=n_samples, seed=budget.seed, worst_margin=worst, certificate="numerical",
                            counterexample={"kind": "certificate-level-set", "claim": claim.id, **b, "scale": scale},
                            details=details,
                            message=f"{b['value']} = {b['U']:.6g} on {b['graph']} is not a lower bound: a violating "
                                    f"configuration has U = {min(b['least_sampled_U'], b['attained_by_minimiser']):.6g}")
    return claim.result("holds-on-samples", samples=n_samples, seed=budget.seed, worst_margin=worst, details=details,
                        message=f"on {len(names)} graphs no sampled violating configuration has U below U_A / U_B and "
                                f"the single-axis minimisers attain them (largest Frank-Wolfe gap "
                                f"{max(r['level_gap'] for r in rows):.1e}); failure rate < {3.0 / n_samples:.2g}")


def check_cone_bound(claim: Claim, budget: Budget, *, mutant: bool = False) -> ClaimResult:
    """W(0) <= cone_W0_bound over rest starts within alpha of a common rotation with |w_i| <= w_max; attained on
    bipartite graphs (``mutant``: the bound with 1 - cos(alpha) in place of 1 - cos(2 alpha)).

    Parameters
    ----------
    claim : Claim
    budget : Budget
    mutant : bool

    Returns
    -------
    ClaimResult

    Examples
    --------
    >>> r = check_cone_bound(CLAIMS_BY_ID["certificates.cone_bound"], Budget(samples=1, level="quick"))  # doctest: +SKIP
    >>> r.verdict                                                                                          # doctest: +SKIP
    'holds-on-samples'
    """
    rng = np.random.default_rng([budget.seed, 137])
    count = 30 if budget.level == "quick" else 100 if budget.level == "default" else 500
    rows, worst, n = [], np.inf, 0
    for name in LEVEL_GRAPHS:
        net = network_from(name)
        system = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
        bip = ac.graph_bounds(net, level=False).bipartite
        for alpha, w_max in ((np.radians(rng.uniform(1, 89)), 0.0), (np.radians(rng.uniform(1, 89)), rng.uniform(0, 1))):
            bound = ac.cone_W0_bound(system, alpha, w_max)
            if mutant:
                bound = ac.cone_W0_bound(system, alpha / 2.0, w_max)
            W = []
            for _ in range(count):
                Rc = so3.random_rotations(rng)
                ax = rng.normal(size=(net.n, 3))
                ax /= np.linalg.norm(ax, axis=-1, keepdims=True)
                th = alpha * np.where(rng.uniform(size=net.n) < 0.3, 1.0, rng.uniform(size=net.n))
                wv = rng.normal(size=(net.n, 3))
                wv *= w_max * rng.uniform(size=(net.n, 1)) / np.linalg.norm(wv, axis=-1, keepdims=True)
                W.append(ac.initial_W(system, Rc @ so3.exp(th[:, None] * ax), wv).W0)
            if bip:   # the extremal start: the two sides at exp(+-alpha S(a)), w_i on the top eigenvector of H_i
                import networkx as nx

                color = nx.bipartite.color(net.to_networkx())
                a = np.array([0.0, 0.0, 1.0])
                sgn = np.array([1.0 if color[i] else -1.0 for i in range(net.n)])
                top = np.linalg.eigh(system.inertia)[1][:, :, -1]
                W.append(ac.initial_W(system, so3.exp(alpha * sgn[:, None] * a), w_max * top).W0)
            W = np.array(W)
            slack = float(bound - W.max())
            worst = min(worst, slack / bound)
            n += W.size
            rows.append({"graph": name, "alpha_deg": float(np.degrees(alpha)), "w_max": float(w_max), "bound": bound,
                         "largest_W0": float(W.max()), "bipartite": bip, "attained": bool(bip and abs(slack) <= 1e-9 * bound)})
    bad = [r for r in rows if r["largest_W0"] > r["bound"] * (1 + 1e-12)]
    details = {"rows": rows, "sampled": f"{count} rest starts per graph and (alpha, w_max): attitudes R_c exp(theta_i n_i) "
                                       "with theta_i <= alpha (30% on the boundary), |w_i| <= w_max; paper's bodies/gains"}
    if bad:
        b = bad[0]
        return claim.result("violated", samples=n, seed=budget.seed, worst_margin=worst, certificate="numerical",
                            counterexample={"kind": "certificate-cone", "claim": claim.id, **b}, details=details,
                            message=f"W(0) = {b['largest_W0']:.6g} exceeds the bound {b['bound']:.6g} on {b['graph']} "
                                    f"(alpha {b['alpha_deg']:.3g} deg)")
    att = sum(r["attained"] for r in rows)
    worst = 0.0 if -1e-12 < worst < 0 else worst          # attained: equal up to rounding
    return claim.result("holds-on-samples", samples=n, seed=budget.seed, worst_margin=worst, details=details,
                        message=f"W(0) <= the cone bound on {n} starts over {len(LEVEL_GRAPHS)} graphs; attained (to "
                                f"rounding) in all {att} (bipartite graph, alpha) cases; failure rate < {3.0 / n:.2g}")


def _symbolic(claim: Claim, budget: Budget) -> ClaimResult:
    from ...analysis.symbolic.certificates import certificate_steps

    steps = certificate_steps()
    bad = [s for s in steps if s["residual"] != "0"]
    details = {"steps": steps}
    if bad:
        return claim.result("inconclusive", details=details,
                            message=f"{len(bad)} step(s) did not reduce to 0: {', '.join(s['name'] for s in bad)}")
    return claim.result("proved", details=details,
                        message=f"{len(steps)}/{len(steps)} steps reduce to 0: " + "; ".join(s["name"] for s in steps))


def replay_certificate_case(case: dict) -> dict:
    """Re-run a saved ``certificate-case`` at dt, dt/2, dt/4 and re-evaluate its certificate and guarantee.

    Parameters
    ----------
    case : dict
        a ``certificate-case`` (``attsync-verify replay FILE``).

    Returns
    -------
    dict
        ``W0``, ``threshold``, ``certified_by_threshold`` (with the case's factor), the guarantee's least margin
        [deg] at each step, the states and whether each rerun synchronized.

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.certificates import draw_groups
    >>> g = draw_groups(Budget(samples=1, seed=0, level="quick"))[0]
    >>> case = case_from_run(g, 0, claim="c", certificate="T1-tree")                  # doctest: +SKIP
    >>> replay_certificate_case(case)["certified_by_threshold"]                          # doctest: +SKIP
    False
    """
    runs = rerun_case(case, factors=(1, 2, 4))
    key = case.get("guarantee_key", "assumption")
    name = case.get("certificate")
    r0 = runs[0]
    c = r0["certificates"].get(name, {})
    thr = c.get("threshold")
    factor = float(case.get("threshold_factor", 1.0))
    return {"claim": case.get("claim"), "certificate": name, "W0": r0["W0"], "threshold": thr,
            "threshold_factor": factor, "certified_by_threshold": bool(thr is not None and r0["W0"] < factor * thr),
            "guarantee_margin_deg": [r["margins"].get(key, {}).get("min_deg") for r in runs],
            "states": [r["state"] for r in runs], "synchronized": [r["synchronized"] for r in runs]}


def _c(id, statement, check, latex, *, method="", requires=()):
    return Claim(id=id, group="certificates", equation="W", statement=statement, method=method, check=check,
                 requires=requires, source="finding", latex=latex)


def _soundness(budget, *, certificate_runs):
    return check_soundness(CLAIMS_BY_ID["certificates.soundness"], budget, certificate_runs)


def _conservatism(budget, *, certificate_runs):
    return check_conservatism(CLAIMS_BY_ID["certificates.conservatism"], budget, certificate_runs)


CLAIMS = (
    _c("certificates.symbolic", "every algebraic step behind the certificates (double count of the edges, quaternion "
       "form of the relative angle and of the critical-point condition, convexity, h(L), the cone's extremal edge, the "
       "history integrals)", lambda b: _symbolic(CLAIMS_BY_ID["certificates.symbolic"], b),
       r"\phi(A)+\phi(A^\top)=2\phi(A),\quad \operatorname{tr}(R(p)^\top R(q))=4(p\cdot q)^2-1,\ \dots",
       method="sympy"),
    _c("certificates.soundness", "every run certified by a certificate (W(0) below its threshold, the W rule met "
       "strictly) keeps the certificate's guarantee at every sample (edges < 180 deg, Theorem 2's assumption, or the "
       "90 deg ball) and synchronizes", _soundness,
       r"W(0)<c_k,\ K_{D,i}+P_i\succ k_P T|N_i|I\ \Rightarrow\ \text{guarantee}_k\ \forall t,\ R_j^\top R_i\to I",
       method="batched simulation of seeded starts near every threshold; failures re-run at dt/2, dt/4 and 4x the "
              "horizon", requires=("certificate_runs",)),
    _c("certificates.conservatism", "the certificates are sufficient, not necessary: per graph family, uncertified "
       "runs (W(0) in 1-4x the largest threshold) that keep Theorem 2's assumption and that synchronize",
       _conservatism, r"\#\{W(0)\ge \max_k c_k,\ \text{synchronized}\}>0",
       method="the uncertified random starts of the soundness sample", requires=("certificate_runs",)),
    _c("certificates.level_set", "U_A = min over pairs of u(i, l) is the infimum of sum_edges (1 - cos theta_e) over "
       "attitudes breaking Theorem 2's assumption (U_B: over attitudes with a body 90 deg or more from body r*), "
       "attained by a configuration about one axis", lambda b: check_level_set(CLAIMS_BY_ID["certificates.level_set"], b),
       r"U_A=\min_{i<l}\min_{p\in[0,\pi/2]^V,\,p_i=0,\,p_l=\pi/2}\sum_{(a,b)\in E}(1-\cos(p_a-p_b))",
       method="batched projected Newton with the Frank-Wolfe lower bound; sampled 3-D violating configurations"),
    _c("certificates.cone_bound", "over rest-history starts within alpha of a common rotation with |w_i| <= w_max, "
       "W(0) <= (w_max^2/2) sum lambda_max(H_i) + k_P |E| (1 - cos 2 alpha), attained on bipartite graphs",
       lambda b: check_cone_bound(CLAIMS_BY_ID["certificates.cone_bound"], b),
       r"W(0)\le \tfrac{w_{\max}^2}{2}\sum_i\lambda_{\max}(H_i)+k_P|E|(1-\cos 2\alpha)",
       method="sampled starts in the cone, including its boundary and the extremal bipartite start"),
)
CLAIMS_BY_ID = {c.id: c for c in CLAIMS}

REPLAYERS = {"certificate-case": replay_certificate_case}
