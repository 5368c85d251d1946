"""Claims about the a-priori bounds on synchronization from W(0) (issue 13; docs/certificates.md). All are the
toolkit's findings (source ``finding``); the ids keep the name ``certificates.*`` (the command ``certify``):

* ``certificates.symbolic`` -- every algebraic step (sympy, :mod:`attsync_verify.analysis.symbolic.certificates`);
* ``certificates.soundness`` -- every run that an a-priori bound certifies keeps that bound's guarantee at every
  sample and synchronizes (evidence ``certificate_runs``); a run that breaks it is re-run at dt/2 and dt/4
  (and one that has not synchronized by the horizon, over 4x the horizon) before it counts;
* ``certificates.conservatism`` -- per graph family, the fraction of uncertified runs (W(0) between the largest
  threshold and 4x it) that keep Theorem 2's assumption, and that synchronize;
* ``certificates.level_set`` -- the level-set values ``U_A``/``U_B`` are the infima of the potential over the
  attitudes that break the assumption / the 90 deg ball (attained by the single-axis minimiser; no sampled 3-D
  configuration below them);
* ``certificates.cone_bound`` -- the bound on W(0) over a cone of rest-history starts (used by the largest
  certified cone) holds on samples and is attained on bipartite graphs.

Each verdict is decided here, in its check; :func:`check_soundness` also decides ``scenario.certificate`` (on a
scenario's runs). The mutants of every claim are on its spec.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...analysis import certificates as ac
from ...core import so3
from ...core.network import Network, network_from
from ...core.system import paper_system
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.certificates import (
    LATE_HORIZON,
    CertificateRuns,
    RunRecord,
    bound_tallies,
    case_from_run,
    family_tallies,
    rerun_case,
    rerun_late,
    resolved_late,
)
from ..evidence.symbolic import CERTIFICATE_KINDS, StepRecord
from ..notation import TR, W_RULE

__all__ = ["CLAIMS", "SYMBOLIC", "SOUNDNESS", "CONSERVATISM", "LEVEL_SET", "CONE_BOUND", "LEVEL_GRAPHS",
           "MAX_CONFIRM", "Confirmation", "check_symbolic", "check_soundness", "check_conservatism",
           "check_level_set", "check_cone_bound", "replay_certificate_case"]

#: graphs of the level-set and cone checks (plus random ones drawn from the budget's seed)
LEVEL_GRAPHS = ("path:2", "path:5", "star:5", "paper-tree", "ring:3", "ring:4", "ring:5", "ring:6", "ring:7",
                "ring:8", "complete:4", "wheel:6", "random:7:2:1", "random:8:3:2")
#: failing runs refined one at a time at dt, dt/2, dt/4 after the batched 4x-horizon rerun
MAX_CONFIRM = 8
#: sampled violating configurations per value and graph (level set), sampled starts per graph and cone
LEVEL_SAMPLES = {"quick": 40, "default": 120, "thorough": 600}
CONE_SAMPLES = {"quick": 30, "default": 100, "thorough": 500}
CASE_KIND = "certificate-case"


# --------------------------------------------------------------------------- symbolic
def check_symbolic(budget: Budget,  # noqa: ARG001 (a check's signature; sympy does the same work at every level)
                   *, symbolic_certificates_double_count: StepRecord,
                   symbolic_certificates_angle_quaternion: StepRecord,
                   symbolic_certificates_relative_quaternion: StepRecord,
                   symbolic_certificates_skew_vee_quaternion: StepRecord,
                   symbolic_certificates_critical_quaternion: StepRecord, symbolic_certificates_convexity: StepRecord,
                   symbolic_certificates_h_forms: StepRecord, symbolic_certificates_cone_edge: StepRecord,
                   symbolic_certificates_history_constant: StepRecord,
                   symbolic_certificates_history_sin2: StepRecord, symbolic_certificates_history_exp: StepRecord,
                   mutation: tuple[str, Mapping[str, Any]] | None = None) -> ClaimResult:
    """Every algebraic step behind the a-priori bounds reduces to 0 in sympy (the evidence, one kind per step;
    ``mutation``: one step recomputed with a deliberately wrong constant, ``(name, {constant: value})``: the
    mutants)."""
    steps = [symbolic_certificates_double_count, symbolic_certificates_angle_quaternion,
             symbolic_certificates_relative_quaternion, symbolic_certificates_skew_vee_quaternion,
             symbolic_certificates_critical_quaternion, symbolic_certificates_convexity, symbolic_certificates_h_forms,
             symbolic_certificates_cone_edge, symbolic_certificates_history_constant,
             symbolic_certificates_history_sin2, symbolic_certificates_history_exp]
    if mutation is not None:
        from ...analysis.symbolic.certificates import certificate_step  # a wrong step: its own computation

        name, constants = mutation
        steps = [StepRecord.from_record(certificate_step(name, **constants)) if s.name == name else s for s in steps]
    bad = [s for s in steps if not s.proved]
    details = {"steps": [s.as_json() for s in steps]}
    if bad:
        return SYMBOLIC.result("inconclusive", details=details,
                               message=f"{len(bad)} step(s) did not reduce to 0: {', '.join(s.name for s in bad)}")
    return SYMBOLIC.result("proved", details=details, message=f"{len(steps)}/{len(steps)} steps reduce to 0: "
                                                               + "; ".join(s.name for s in steps))


# --------------------------------------------------------------------------- soundness
@dataclass(frozen=True)
class Confirmation:
    """A failing candidate re-run at dt, dt/2 and dt/4 over 4x the horizon (:func:`judge`)."""

    margins_deg: tuple[float, ...]
    error_estimate_deg: float
    states: tuple[str, ...]
    guarantee_broken: bool
    settles_unsynchronized: bool
    resolved: bool

    @property
    def survives(self) -> bool:
        """The failure persists: a broken guarantee, or a settled unsynchronized state."""
        return self.guarantee_broken or self.settles_unsynchronized

    def as_json(self) -> dict:
        return {"margins_deg": list(self.margins_deg), "error_estimate_deg": self.error_estimate_deg,
                "states": list(self.states), "guarantee_broken": self.guarantee_broken,
                "settles_unsynchronized": self.settles_unsynchronized, "survives": self.survives,
                "resolved": self.resolved, "horizon_factor": int(LATE_HORIZON)}


def judge(reruns: tuple[RunRecord, ...], key: str) -> Confirmation:
    """A candidate re-run at dt, dt/2 and dt/4 over 4x the horizon. A broken guarantee persists when the margin
    at dt/4 is negative beyond 10x its step-halving change; a failure to synchronize persists when every rerun
    settles at an unsynchronized equilibrium; the candidate is resolved when every rerun keeps the guarantee
    and synchronizes (anything else is undecided)."""
    m = tuple(r.margin_deg(key) for r in reruns)
    est = abs(m[1] - m[2])
    return Confirmation(margins_deg=m, error_estimate_deg=est, states=tuple(r.state for r in reruns),
                        guarantee_broken=bool(m[2] < 0 and -m[2] > 10 * est),
                        settles_unsynchronized=all(r.state == "equilibrium" for r in reruns),
                        resolved=all(x > 0 for x in m) and all(r.synchronized for r in reruns))


def _factors(threshold_factor: float | Mapping[str, float]) -> dict[str, float]:
    if isinstance(threshold_factor, Mapping):
        return {n: float(threshold_factor.get(n, 1.0)) for n in ac.BOUND_NAMES}
    return {n: float(threshold_factor) for n in ac.BOUND_NAMES}


def check_soundness(claim: Claim, budget: Budget, runs: CertificateRuns, *,
                    threshold_factor: float | Mapping[str, float] = 1.0) -> ClaimResult:
    """Every run certified by an a-priori bound (its threshold times ``threshold_factor``, a number or a mapping by
    bound name: 2 is the mutant) keeps that bound's guarantee at every sample and synchronizes.

    Every run that fails for some bound is re-run over 4x the horizon (the evidence's late re-runs, else batched
    per group here): one that now synchronizes and keeps every guarantee was only slow. What is left is re-run
    one at a time at dt, dt/2 and dt/4 (smallest network first, broken guarantees before slow synchronization, at
    most :data:`MAX_CONFIRM` runs) and judged for each bound that certified it.

    Parameters
    ----------
    claim : Claim
        ``certificates.soundness`` or a scenario's ``scenario.certificate``.
    budget : Budget
    runs : CertificateRuns
    threshold_factor : float or mapping

    Returns
    -------
    ClaimResult
        ``holds-on-samples`` (N = certified runs), ``violated`` with a replayable ``certificate-case``, or
        ``inconclusive`` (no certified run, or failures that refinement did not settle).

    Examples
    --------
    >>> empty = CertificateRuns(groups=(), rows=(), paper=(0, 0), space="none")
    >>> check_soundness(SOUNDNESS, Budget(samples=1, level="quick"), empty).verdict
    'inconclusive'
    """
    factors = _factors(threshold_factor)
    rows = runs.rows
    fails: dict[int, list[tuple[str, str]]] = {}
    certified_runs = 0
    certified_rows: list[RunRecord] = []
    for idx, row in enumerate(rows):
        names = [n for n in ac.BOUND_NAMES if row.certified_by(n, factors[n])]
        certified_runs += bool(names)
        if names:
            certified_rows.append(row)
        failed = [(n, kind) for n in names if (kind := row.failure(n)) is not None]
        if failed:
            fails[idx] = failed
    # 1. every failing run once more over 4x the horizon: slow synchronization resolves here
    late = {i: rec for i in fails if (rec := runs.late_record(i)) is not None}
    late.update(rerun_late(runs.groups, rows, [i for i in fails if i not in late]))
    resolved = [i for i in sorted(fails) if resolved_late(late[i], [n for n, _ in fails[i]])]
    remaining = [i for i in sorted(fails) if i not in resolved]

    def details(tried: list[dict]) -> dict:
        return {"space": runs.space, "runs": runs.N, "certified_runs": certified_runs,
                "per_certificate": {t.name: t.as_json() for t in bound_tallies(rows, factors=factors,
                                                                               resolved=resolved)},
                "threshold_factor": threshold_factor, "synchronized_means": "analysis.theorem2 sync_report over the "
                                                                          "final 10 s (edge angles < 1 deg, |w| < "
                                                                          "1e-3 rad/s)",
                "resolved_runs": list(resolved), "confirmations": tried, **runs_sampling(runs, certified_rows)}

    def worst() -> float | None:
        return min((t.worst_margin_deg for t in bound_tallies(rows, factors=factors, resolved=resolved)
                    if t.worst_margin_deg is not None), default=None)

    # 2. what is left, one run at a time at dt, dt/2, dt/4 (smallest network first, broken guarantees first)
    order = sorted(remaining, key=lambda i: (rows[i].n, min(k == "sync" for _, k in fails[i]), i))
    tried: list[dict] = []
    unresolved = 0
    for idx in order[:MAX_CONFIRM]:
        row = rows[idx]
        g = runs.groups[row.group]
        reruns = rerun_case(case_from_run(g, row.b, claim=claim.id, certificate=fails[idx][0][0]),
                            factors=(1, 2, 4), horizon=LATE_HORIZON)
        judged = []
        for name, kind in fails[idx]:
            key = row.bound(name).key
            conf = judge(reruns, key)
            judged.append(conf)
            tried.append({"run": idx, "certificate": name, "candidate": kind, **conf.as_json()})
            if conf.survives:
                case = {**case_from_run(g, row.b, claim=claim.id, certificate=name, factor=factors[name]),
                        "guarantee_key": key, "confirmation": conf.as_json()}
                what = (f"its guarantee ({row.bound(name).guarantee}) fails: least margin "
                        f"{conf.margins_deg[2]:.3g} deg at dt/4" if conf.guarantee_broken else
                        "it settles at an unsynchronized equilibrium (dt, dt/2, dt/4, 4x the horizon)")
                return claim.result("violated", samples=certified_runs, seed=budget.seed, certificate="numerical",
                                    worst_margin=worst(), counterexample=case, details=details(tried),
                                    message=f"{len(fails)} certified runs fail at first; confirmed: {name} on "
                                            f"{row.network} (n = {row.n}, {row.start} start, W(0) = {row.W0:.4g} < "
                                            f"{factors[name]:g} x {row.bound(name).threshold:.4g}), {what}")
        if all(c.resolved for c in judged):
            resolved.append(idx)
        else:
            unresolved += 1
    if certified_runs == 0:
        return claim.result("inconclusive", samples=0, seed=budget.seed, details=details(tried),
                            message=f"no certified run among {runs.N}")
    if unresolved or len(remaining) > MAX_CONFIRM:
        return claim.result("inconclusive", samples=certified_runs, seed=budget.seed, details=details(tried),
                            message=f"{len(fails)} certified runs fail at first, {unresolved} not resolved by "
                                    f"refinement{'' if len(remaining) <= MAX_CONFIRM else ' (too many to re-run)'}")
    tallies = bound_tallies(rows, factors=factors, resolved=resolved)
    least = worst()
    counts = ", ".join(f"{t.name} {t.certified}" for t in tallies)
    return claim.result("holds-on-samples", samples=certified_runs, seed=budget.seed, worst_margin=least,
                        details=details(tried),
                        message=f"{certified_runs} of {runs.N} runs certified ({counts}); every one kept its guarantee "
                                f"at every sample (least margin {least:.3g} deg) and synchronized"
                                f"{f' ({len(resolved)} only within 4x the horizon)' if resolved else ''}")


def _check_soundness(budget: Budget, *, certificate_runs: CertificateRuns,
                     threshold_factor: float | Mapping[str, float] = 1.0) -> ClaimResult:
    return check_soundness(SOUNDNESS, budget, certificate_runs, threshold_factor=threshold_factor)


def runs_sampling(runs: CertificateRuns, rows: list[RunRecord]) -> dict[str, Any]:
    """How the ``rows`` of a certificate row were sampled: one family per (group, start) with runs among them. The
    runs of a group share its network and delay (drawn once for the group) and draw their gains, inertias and
    starts independently: its ``random`` starts (a scenario's ``haar`` / ``cone`` starts) are random draws given
    the network and delay; the level-set starts (``worst-assumption``, ``worst-ball``, ``kinetic``: the minimiser,
    scaled) are optimized points; the ``antipodal`` starts and a scenario's own initial condition are constructed
    points (grid)."""
    counts: dict[tuple[int, str], int] = {}
    for r in rows:   # a scenario's groups are chunks of ONE system: one family per start kind
        key = (0 if runs.groups[r.group].family == "scenario" else r.group, r.start)
        counts[key] = counts.get(key, 0) + 1

    def kind(start: str) -> str:
        if start.startswith("worst") or start == "kinetic":
            return "optimized"
        return "grid" if start in ("antipodal", "scenario") else "random"

    def name(g: int, start: str) -> str:
        grp = runs.groups[g]
        where = f"{grp.network.name}, T = {grp.delay:g}"
        return f"{where}, {start} starts" if grp.family == "scenario" else f"group {g}: {where}, {start} starts"

    fams = [{"family": name(g, start), "kind": kind(start), "N": n} for (g, start), n in counts.items()]
    if len(fams) == 1:
        return {"sampling_kind": fams[0]["kind"]}
    return {"sampling_kind": "mixed", "families": fams}


# --------------------------------------------------------------------------- conservatism
def check_conservatism(budget: Budget, *, certificate_runs: CertificateRuns,
                       unsynchronized: bool = False) -> ClaimResult:
    """Per family, among the random starts certified by no bound (W(0) in [1, 4] x the largest threshold), the
    fraction that keep Theorem 2's assumption at every sample and the fraction that synchronize
    (``unsynchronized``: every run counted as not synchronized, the mutant).

    Returns
    -------
    ClaimResult
        ``holds-on-samples`` when every family has an uncertified run that synchronized (the bounds are not
        necessary), else ``inconclusive``; the fractions are in ``details["per_family"]``.

    Examples
    --------
    >>> empty = CertificateRuns(groups=(), rows=(), paper=(0, 0), space="none")
    >>> check_conservatism(Budget(samples=1, level="quick"), certificate_runs=empty).verdict
    'inconclusive'
    """
    runs = certificate_runs
    fams = [f for f in family_tallies(runs.rows, synchronized=(lambda _r: False) if unsynchronized else None)
            if f.uncertified]
    total = sum(f.uncertified for f in fams)
    details = {"space": runs.space, "sample": "random starts with W(0) = rho x the largest threshold, rho uniform in "
                                              "[1, 1.5] and [1.5, 4] in turn (certified by none)",
               "per_family": {f.family: {"uncertified": f.uncertified, "kept_assumption": f.kept_assumption,
                                         "synchronized": f.synchronized, "fraction_kept": f.fraction_kept,
                                         "fraction_synchronized": f.fraction_synchronized} for f in fams},
               **runs_sampling(runs, [r for r in runs.rows if r.start == "random" and r.target == "none"
                                      and not r.certified and r.family in {f.family for f in fams}])}
    msg = "; ".join(f"{f.family}: {f.synchronized}/{f.uncertified} synchronized, {f.kept_assumption}/"
                    f"{f.uncertified} kept the assumption" for f in fams)
    if not fams or any(f.synchronized == 0 for f in fams):
        return CONSERVATISM.result("inconclusive", samples=total, seed=budget.seed, details=details,
                                   message=f"a family without an uncertified synchronized run: {msg or 'no runs'}")
    return CONSERVATISM.result("holds-on-samples", samples=total, seed=budget.seed,
                               worst_margin=min(f.synchronized / f.uncertified for f in fams), details=details,
                               message=f"the a-priori bounds are sufficient, not necessary: {msg}")


# --------------------------------------------------------------------------- level sets
def _violating_samples(rng: np.random.Generator, net: Network, count: int, root: int | None) -> np.ndarray:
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


def _potential(R: np.ndarray, net: Network) -> np.ndarray:
    """``U = sum_edges (1 - cos theta_e)`` of attitudes ``R (..., n, 3, 3)``."""
    e = net.edges
    return np.sum(so3.phi(np.swapaxes(R[..., e[:, 1], :, :], -1, -2) @ R[..., e[:, 0], :, :]), axis=-1)


@dataclass(frozen=True)
class LevelRow:
    """One level-set value on one graph against its sampled violating configurations."""

    graph: str
    value: str
    U: float
    attained_by_minimiser: float
    minimiser_angle_deg: float
    level_gap: float | None
    least_sampled_U: float
    samples: int
    slack: float

    def as_json(self) -> dict:
        return {"graph": self.graph, "value": self.value, "U": self.U,
                "attained_by_minimiser": self.attained_by_minimiser, "minimiser_angle_deg": self.minimiser_angle_deg,
                "level_gap": self.level_gap, "least_sampled_U": self.least_sampled_U, "samples": self.samples,
                "slack": self.slack}


def check_level_set(budget: Budget, *, scale: float = 1.0) -> ClaimResult:
    """U_A and U_B against sampled violating configurations and their single-axis minimisers (``scale`` != 1:
    the mutant values scale x U)."""
    rng = budget.rng(LEVEL_SET.id)
    per_graph = budget.pick(LEVEL_SAMPLES)
    rows, worst, n_samples = [], np.inf, 0
    families: list[dict[str, Any]] = []
    names = list(LEVEL_GRAPHS) + [f"random:{int(rng.integers(4, 9))}:{int(rng.integers(1, 3))}:{budget.seed + k}"
                                  for k in range(2)]
    for name in names:
        net = network_from(name)
        gb = ac.graph_bounds(net)
        values = (("U_A", gb.U_A, gb.pair_A, gb.p_A, None),
                  ("U_B", gb.U_B, (gb.root_B, gb.target_B), gb.p_B, gb.root_B))
        for label, U0, pair, p, root in values:
            if U0 is None or pair is None or p is None or pair[0] is None or pair[1] is None:
                raise ValueError(f"the level-set program was not solved on {name}: {gb.level_reason}")
            U = scale * U0
            Rm = so3.exp(p[:, None] * np.array([0.0, 0.0, 1.0]))
            ang = so3.angle(np.swapaxes(Rm[pair[1]], -1, -2) @ Rm[pair[0]])
            attained = float(_potential(Rm, net))
            samples = _violating_samples(rng, net, per_graph, root)
            near = so3.exp(0.05 * rng.normal(size=(per_graph, net.n, 3))) @ Rm[None]   # 3-D perturbations of it
            m = -ac.guarantee_margins(near, net, "assumption" if root is None else "ball", root)
            near = near[m >= 0]
            Us = np.concatenate([_potential(samples, net), _potential(near, net)])
            n_samples += Us.size + 1
            families += [{"family": f"{name} {label}: random violating sets", "kind": "random", "N": int(len(samples))},
                         {"family": f"{name} {label}: 3-D perturbations of the minimiser", "kind": "random",
                          "N": int(len(near))},
                         {"family": f"{name} {label}: the minimiser", "kind": "optimized", "N": 1}]
            slack = float(min(Us.min(), attained) - U)
            worst = min(worst, slack / max(U, 1e-300))
            rows.append(LevelRow(graph=name, value=label, U=U, attained_by_minimiser=attained,
                                 minimiser_angle_deg=float(np.degrees(ang)), level_gap=gb.level_gap,
                                 least_sampled_U=float(Us.min()), samples=int(Us.size), slack=slack))
    details = {"graphs": [r.as_json() for r in rows],
               "sampled": f"{per_graph} random 3-D attitude sets per value and graph with the largest pair angle (U_B: "
                          "angle from the root) in [90, 120] deg, plus the minimiser perturbed in 3-D (kept when still "
                          "violating)",
               "sampling_kind": "mixed", "families": [f for f in families if f["N"] > 0]}
    bad = [r for r in rows if r.slack < -1e-9 * max(1.0, r.U) or abs(r.minimiser_angle_deg - 90) > 1e-6]
    if bad:
        b = bad[0]
        return LEVEL_SET.result("violated", samples=n_samples, seed=budget.seed, worst_margin=worst,
                                certificate="numerical", details=details,
                                counterexample={"kind": "certificate-level-set", "claim": LEVEL_SET.id, **b.as_json(),
                                                "scale": scale},
                                message=f"{b.value} = {b.U:.6g} on {b.graph} is not a lower bound: a violating "
                                        f"configuration has U = {min(b.least_sampled_U, b.attained_by_minimiser):.6g}")
    gap = max(r.level_gap or 0.0 for r in rows)
    return LEVEL_SET.result("holds-on-samples", samples=n_samples, seed=budget.seed, worst_margin=worst,
                            details=details,
                            message=f"on {len(names)} graphs no sampled violating configuration has U below U_A / U_B "
                                    f"and the single-axis minimisers attain them (largest Frank-Wolfe gap {gap:.1e})")


# --------------------------------------------------------------------------- the cone
@dataclass(frozen=True)
class ConeRow:
    """The largest sampled W(0) in one cone (alpha, w_max) on one graph against its bound."""

    graph: str
    alpha_deg: float
    w_max: float
    bound: float
    largest_W0: float
    bipartite: bool
    attained: bool

    def as_json(self) -> dict:
        return {"graph": self.graph, "alpha_deg": self.alpha_deg, "w_max": self.w_max, "bound": self.bound,
                "largest_W0": self.largest_W0, "bipartite": self.bipartite, "attained": self.attained}


def check_cone_bound(budget: Budget, *, edge_angle: float = 2.0) -> ClaimResult:
    """W(0) <= cone_W0_bound over rest starts within alpha of a common rotation with |w_i| <= w_max; attained on
    bipartite graphs. ``edge_angle``: the bound's largest edge angle in units of alpha (2, the triangle inequality;
    1 is the mutant, ``1 - cos(alpha)`` in place of ``1 - cos(2 alpha)``)."""
    import networkx as nx

    rng = budget.rng(CONE_BOUND.id)
    count = budget.pick(CONE_SAMPLES)
    rows, worst, n = [], np.inf, 0
    families: list[dict[str, Any]] = []
    for name in LEVEL_GRAPHS:
        net = network_from(name)
        system = paper_system(net)
        bip = ac.graph_bounds(net, level=False).bipartite
        cones = ((np.radians(rng.uniform(1, 89)), 0.0), (np.radians(rng.uniform(1, 89)), rng.uniform(0, 1)))
        for alpha, w_max in cones:
            bound = ac.cone_W0_bound(system, alpha * edge_angle / 2.0, w_max)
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
                color = nx.bipartite.color(net.to_networkx())
                a = np.array([0.0, 0.0, 1.0])
                sgn = np.array([1.0 if color[i] else -1.0 for i in range(net.n)])
                top = np.linalg.eigh(system.inertia)[1][:, :, -1]
                W.append(ac.initial_W(system, so3.exp(alpha * sgn[:, None] * a), w_max * top).W0)
            cone = f"{name}, alpha = {np.degrees(alpha):.3g} deg, w_max = {w_max:.3g}"
            families.append({"family": f"{cone}: random rest starts", "kind": "random", "N": count})
            if bip:
                families.append({"family": f"{cone}: the extremal bipartite start", "kind": "grid", "N": 1})
            largest = float(np.max(W))
            slack = float(bound - largest)
            worst = min(worst, slack / bound)
            n += len(W)
            rows.append(ConeRow(graph=name, alpha_deg=float(np.degrees(alpha)), w_max=float(w_max), bound=bound,
                                largest_W0=largest, bipartite=bip, attained=bool(bip and abs(slack) <= 1e-9 * bound)))
    bad = [r for r in rows if r.largest_W0 > r.bound * (1 + 1e-12)]
    details = {"rows": [r.as_json() for r in rows],
               "sampled": f"{count} rest starts per graph and (alpha, w_max): attitudes R_c exp(theta_i n_i) with "
                          "theta_i <= alpha (30% on the boundary), |w_i| <= w_max; paper's bodies/gains",
               "sampling_kind": "mixed", "families": families}
    if bad:
        b = bad[0]
        return CONE_BOUND.result("violated", samples=n, seed=budget.seed, worst_margin=worst, certificate="numerical",
                                 counterexample={"kind": "certificate-cone", "claim": CONE_BOUND.id, **b.as_json()},
                                 details=details,
                                 message=f"W(0) = {b.largest_W0:.6g} exceeds the bound {b.bound:.6g} on {b.graph} "
                                         f"(alpha {b.alpha_deg:.3g} deg)")
    att = sum(r.attained for r in rows)
    worst = 0.0 if -1e-12 < worst < 0 else worst          # attained: equal up to rounding
    return CONE_BOUND.result("holds-on-samples", samples=n, seed=budget.seed, worst_margin=worst, details=details,
                             message=f"W(0) <= the cone bound on {n} starts over {len(LEVEL_GRAPHS)} graphs; attained "
                                     f"(to rounding) in all {att} (bipartite graph, alpha) cases")


# --------------------------------------------------------------------------- replay
def _margin_or_none(r: RunRecord, key: str) -> float | None:
    try:
        return r.margin_deg(key)
    except KeyError:
        return None


def replay_certificate_case(case: dict) -> dict:
    """Re-run a saved ``certificate-case`` at dt, dt/2, dt/4 and re-evaluate its a-priori bound and guarantee.

    Parameters
    ----------
    case : dict
        a ``certificate-case`` (``attsync-verify replay FILE``).

    Returns
    -------
    dict
        ``W0``, ``threshold``, ``certified_by_threshold`` (with the case's factor), the guarantee's least margin
        [deg] at each step, the states and whether each rerun synchronized.
    """
    runs = rerun_case(case, factors=(1, 2, 4))
    key = str(case.get("guarantee_key", "assumption"))
    name = case.get("certificate")
    r0 = runs[0]
    thr = r0.bound(name).threshold if name in ac.BOUND_NAMES else None
    factor = float(case.get("threshold_factor", 1.0))
    return {"claim": case.get("claim"), "certificate": name, "W0": r0.W0, "threshold": thr,
            "threshold_factor": factor, "certified_by_threshold": bool(thr is not None and r0.W0 < factor * thr),
            "guarantee_margin_deg": [_margin_or_none(r, key) for r in runs], "states": [r.state for r in runs],
            "synchronized": [r.synchronized for r in runs]}


# --------------------------------------------------------------------------- the ledger
_W_RULE_STRICT = W_RULE.replace(r"\succeq", r"\succ")


def _doubled(name: str) -> Mutant:
    return Mutant(f"the {name} threshold 2x too large", {"threshold_factor": {name: 2.0}}, expect=("violated",),
                  why=f"the structured starts beyond {name}'s threshold (up to 2x) are then certified and break its "
                      "guarantee")


SYMBOLIC = Claim(
    id="certificates.symbolic", source="finding", group="certificates", equation="W",
    statement="every algebraic step behind the a-priori bounds (double count of the edges, quaternion form of the "
              "relative angle and of the critical-point condition, convexity, h(L), the cone's extremal edge, the "
              "history integrals)",
    latex=r"\phi(A)+\phi(A^\top)=2\phi(A),\quad " + TR + r"(R(p)^\top R(q))=4(p\cdot q)^2-1,\ \dots",
    method="sympy", check=check_symbolic, requires=CERTIFICATE_KINDS,
    mutants=(Mutant("each edge counted once", {"mutation": ("double_count", {"factor": 1})}, expect=("inconclusive",),
                    why="phi(A) + phi(A^T) = 1 phi(A): the double count of the edges is refuted"),
             Mutant("the cone's edge at alpha", {"mutation": ("cone_edge", {"angle_factor": 1})},
                    expect=("inconclusive",), why="the extremal edge angle alpha in place of 2 alpha"),
             Mutant("the sin^2 profile's mean with beta^2/2", {"mutation": ("history_sin2", {"beta2": 0.5})},
                    expect=("inconclusive",), why="3/8 beta^2 replaced by beta^2/2 in the closed form of J")))
SOUNDNESS = Claim(
    id="certificates.soundness", source="finding", group="certificates", equation="W",
    statement="every run that an a-priori bound certifies (W(0) below its threshold, the W rule met strictly) keeps "
              "the bound's guarantee at every sample (edges < 180 deg, Theorem 2's assumption, or the 90 deg ball) "
              "and synchronizes",
    latex=r"W(0)<c_k,\ " + _W_RULE_STRICT + r"\ \Rightarrow\ \text{guarantee}_k\ \forall t,\ R_j^\top R_i\to I",
    method="batched simulation of seeded starts near every threshold; failures re-run at dt/2, dt/4 and 4x the "
           "horizon",
    check=_check_soundness, requires=("certificate_runs",), replayers={CASE_KIND: replay_certificate_case},
    mutants=(Mutant("every threshold 2x too large", {"threshold_factor": 2.0}, expect=("violated",),
                    why="the structured starts beyond their threshold (up to 2x) are then certified and break it"),
             *(_doubled(name) for name in ac.BOUND_NAMES)))
CONSERVATISM = Claim(
    id="certificates.conservatism", source="finding", group="certificates", equation="W",
    statement="the a-priori bounds are sufficient, not necessary: per graph family, uncertified runs (W(0) in 1-4x "
              "the largest threshold) that keep Theorem 2's assumption and that synchronize",
    latex=r"\#\{W(0)\ge \max_k c_k,\ \text{synchronized}\}>0",
    method="the uncertified random starts of the soundness sample",
    check=check_conservatism, requires=("certificate_runs",),
    mutants=(Mutant("no run synchronizes", {"unsynchronized": True}, expect=("inconclusive",),
                    why="without an uncertified run that synchronized the bounds' conservatism is not shown"),))
LEVEL_SET = Claim(
    id="certificates.level_set", source="finding", group="certificates", equation="W",
    statement="U_A = min over pairs of u(i, l) is the infimum of sum_edges (1 - cos theta_e) over attitudes breaking "
              "Theorem 2's assumption (U_B: over attitudes with a body 90 deg or more from body r*), attained by a "
              "configuration about one axis",
    latex=r"U_A=\min_{i<l}\min_{p\in[0,\pi/2]^V,\,p_i=0,\,p_l=\pi/2}\sum_{(a,b)\in E}(1-\cos(p_a-p_b))",
    method="batched projected Newton with the Frank-Wolfe lower bound; sampled 3-D violating configurations",
    check=check_level_set,
    mutants=(Mutant("U_A and U_B 5% too large", {"scale": 1.05}, expect=("violated",),
                    why="a level value above the infimum: the minimiser and the sampled configurations lie below it"),))
CONE_BOUND = Claim(
    id="certificates.cone_bound", source="finding", group="certificates", equation="W",
    statement="over rest-history starts within alpha of a common rotation with |w_i| <= w_max, W(0) <= (w_max^2/2) "
              "sum lambda_max(H_i) + k_P |E| (1 - cos 2 alpha), attained on bipartite graphs",
    latex=r"W(0)\le \tfrac{\omega_{\max}^2}{2}\sum_i\lambda_{\max}(H_i)+k_P|E|(1-\cos 2\alpha)",
    method="sampled starts in the cone, including its boundary and the extremal bipartite start",
    check=check_cone_bound,
    mutants=(Mutant("1 - cos(alpha) for 1 - cos(2 alpha)", {"edge_angle": 1.0}, expect=("violated",),
                    why="two bodies of the cone are up to 2 alpha apart: the extremal bipartite start exceeds it"),))

CLAIMS = (SYMBOLIC, SOUNDNESS, CONSERVATISM, LEVEL_SET, CONE_BOUND)
