"""The quantities, the two sampled tests, the step-refinement confirmation and the case files of the
functional claims (:mod:`attsync_verify.ledger.checks.functional`); the sampled runs themselves are
evidence (:mod:`attsync_verify.ledger.evidence.functional`).

- :func:`sign_test`: a quantity claimed ``<= 0`` along every run (sampled groups, seeded hard families,
  an exact case at ``t = 0+``); :func:`identity_test`: a residual that must vanish with the step.
  Each returns an :class:`Outcome` (verdict, numbers, the ``details`` of the row), which a claim turns
  into its row with :meth:`Outcome.result`.
- A candidate violation is confirmed by re-running its single case at dt, dt/2 and dt/4
  (:func:`confirm`, a :class:`Confirmation`); a confirmed one is saved as a :class:`FunctionalCase`
  (kind ``functional-case``) that ``attsync-verify replay`` re-runs (:func:`replay_case`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...analysis.functional import FunctionalSeries
from ...core import so3
from ...core.network import Network, network_from
from ...core.system import System
from ...errors import ConfigError
from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.functional import HISTORY_CYCLE, SIZES, FunctionalRuns, Group, GroupRun, run_group
from ..evidence.functional_targets import EXACT_QUANTITIES, ExactCases, HardFamilies, from_json
from .functional_exact import replay_exact

__all__ = ["Quantity", "QUANTITIES", "DVDT", "V_RISE", "BALANCE20", "EQ18", "EQ18_CORRECTED", "DWDT", "W_BALANCE",
           "EQ16_RESIDUAL", "EQ14_RESIDUAL", "quantity_named", "SeriesMutant", "Outcome", "Confirmation",
           "Violation", "FunctionalCase", "CASE_KIND", "REST_KINDS", "NONREST_KINDS", "sign_test", "identity_test",
           "confirm", "case_of", "group_from_case", "replay_case", "rounding_tol", "fd_residual", "strategy"]

FloatArray = NDArray[np.float64]
#: a deliberately wrong variant of the series (a mutant: a missing factor, a dropped term)
SeriesMutant = Callable[[FunctionalSeries], FunctionalSeries]
CASE_KIND = "functional-case"
REST_KINDS = ("rest0", "rest")
NONREST_KINDS = ("constant-velocity", "axis-profile")


# --------------------------------------------------------------------------- quantities
def fd_residual(fs: FunctionalSeries, rhs: FloatArray | None = None) -> FloatArray:
    """4th-order central difference of V minus (16) (or minus ``rhs``, e.g. (14)'s right side), NaN
    where the stencil leaves a segment between multiples of the delay (V has kinks there)."""
    V, h, m = fs.V, fs.t[1] - fs.t[0], fs.m
    rhs = fs.dVdt if rhs is None else rhs
    r = np.full(V.shape, np.nan)
    fd = (V[..., :-4] - 8 * V[..., 1:-3] + 8 * V[..., 3:-1] - V[..., 4:]) / (12 * h)
    r[..., 2:-2] = fd - rhs[..., 2:-2]
    pos = np.arange(V.shape[-1]) % m
    r[..., (pos < 2) | (pos > m - 2)] = np.nan
    return r


@dataclass(frozen=True)
class Quantity:
    """A quantity q(t) per run, claimed ``<= 0`` (or, for an identity residual, to vanish with the step):
    its name (as saved in a case), its value along a series, its description; ``per_step``: a residual of
    a numerical derivative, whose rounding level grows like 1/h."""

    name: str
    of: Callable[[FunctionalSeries], FloatArray]
    description: str
    per_step: bool = False


DVDT = Quantity("dVdt", lambda fs: fs.dVdt, "dV/dt of (16)")
V_RISE = Quantity("V-V0", lambda fs: fs.V - fs.V[..., :1], "V(t) - V(0)")
BALANCE20 = Quantity("balance20", lambda fs: fs.balance, "(20): V(t) + dissipation integrals - V(0)")
EQ18 = Quantity("eq18", lambda fs: np.max(fs.eq18_margin, axis=-1),
                "(18): max over pairs of int X_ij - (T/2) int (|w_i|^2 + |w_j|^2)")
EQ18_CORRECTED = Quantity("eq18corr", lambda fs: np.max(fs.eq18_margin - fs.eq18_remainder, axis=-1),
                          "corrected (18): max over pairs of int X_ij - (T/2) int (|w_i|^2+|w_j|^2) "
                          "- (Q_j(0)-Q_j(t))/2")
DWDT = Quantity("dWdt", lambda fs: fs.dWdt, "dW/dt")
W_BALANCE = Quantity("Wbalance", lambda fs: fs.W_balance, "W(t) + dissipation integrals - W(0)")
EQ16_RESIDUAL = Quantity("eq16", lambda fs: np.abs(fd_residual(fs)), "|numerical dV/dt - (16)|", per_step=True)
EQ14_RESIDUAL = Quantity("eq14", lambda fs: np.abs(fd_residual(fs, fs.dV14)), "|numerical dV/dt - (14)|",
                         per_step=True)
#: every quantity by name (the names a case file may carry)
QUANTITIES: Mapping[str, Quantity] = {q.name: q for q in (DVDT, V_RISE, BALANCE20, EQ18, EQ18_CORRECTED, DWDT,
                                                          W_BALANCE, EQ16_RESIDUAL, EQ14_RESIDUAL)}


def quantity_named(name: str | Quantity) -> Quantity:
    """The quantity of a name (a Quantity is returned as it is)."""
    if isinstance(name, Quantity):
        return name
    if not isinstance(name, str) or name not in QUANTITIES:
        raise ConfigError(f"functional-case quantity must be one of {sorted(QUANTITIES)}, got {name!r}")
    return QUANTITIES[name]


def _values(q: Quantity, fs: FunctionalSeries, mutant: SeriesMutant | None = None) -> FloatArray:
    return q.of(fs if mutant is None else mutant(fs))


def rounding_tol(fs: FunctionalSeries, q: Quantity) -> FloatArray:
    """Per-run rounding-level tolerance (the quantities are sums of O(scale) terms)."""
    base = 1e-11 * fs.scale
    return base / (fs.t[1] - fs.t[0]) if q.per_step else base


# --------------------------------------------------------------------------- confirmation
@dataclass(frozen=True)
class Violation:
    """A quantity's largest value on the common grid of dt, dt/2, dt/4 (the ``violation`` of a case file):
    its time, the three values, the Richardson error estimates (order 4) of the dt and dt/2 values, the
    rounding level and the ratio of the dt/4 value to its estimate."""

    t: float
    value_dt: float
    value_dt2: float
    value_dt4: float
    error_estimate_dt: float
    error_estimate_dt2: float
    rounding_tol: float
    ratio: float

    def as_json(self) -> dict[str, float]:
        return {"t": self.t, "value_dt": self.value_dt, "value_dt2": self.value_dt2, "value_dt4": self.value_dt4,
                "error_estimate_dt": self.error_estimate_dt, "error_estimate_dt2": self.error_estimate_dt2,
                "rounding_tol": self.rounding_tol, "ratio": self.ratio}


@dataclass(frozen=True)
class Confirmation:
    """:func:`confirm`'s result: the :class:`Violation` measured at sample ``index``, and ``survives``:
    positive at every step and above 10x the error estimate of the refined values (DESIGN.md)."""

    violation: Violation
    index: int
    survives: bool

    def as_json(self) -> dict[str, Any]:
        v = self.violation
        return {"t": v.t, "index": self.index, "value_dt": v.value_dt, "value_dt2": v.value_dt2,
                "value_dt4": v.value_dt4, "error_estimate_dt": v.error_estimate_dt,
                "error_estimate_dt2": v.error_estimate_dt2, "rounding_tol": v.rounding_tol, "survives": self.survives,
                "ratio": v.ratio}


def confirm(group: Group, b: int, quantity: Quantity | str, *, mutant: SeriesMutant | None = None) -> Confirmation:
    """Re-run case ``b`` at dt, dt/2, dt/4 and measure the largest value of ``quantity`` on the common grid."""
    q = quantity_named(quantity)
    vals, tol = [], 0.0
    for factor in (1, 2, 4):
        fs = run_group(group, factor, b).series
        vals.append(_values(q, fs, mutant)[0][::factor])
        tol = max(tol, float(rounding_tol(fs, q)[0]))
    q1, q2, q4 = vals
    ok = np.isfinite(q1) & np.isfinite(q2) & np.isfinite(q4)
    k = int(np.argmax(np.where(ok, q4, -np.inf)))
    v1, v2, v4 = float(q1[k]), float(q2[k]), float(q4[k])
    est1 = abs(v1 - v2) * 16.0 / 15.0
    est2 = abs(v2 - v4) * 16.0 / 15.0
    # DESIGN.md: positive at dt, dt/2 and dt/4, and 10x above the error estimate of the refined values
    survives = bool(min(v1, v2, v4) > 0 and v4 > 10 * max(est2, tol) and v2 > 10 * max(est2, tol))
    return Confirmation(Violation(t=float(group.dt * k), value_dt=v1, value_dt2=v2, value_dt4=v4,
                                  error_estimate_dt=est1, error_estimate_dt2=est2, rounding_tol=tol,
                                  ratio=v4 / max(est2, tol, 1e-300)), index=k, survives=survives)


# --------------------------------------------------------------------------- case files
@dataclass(frozen=True)
class CaseNetwork:
    n: int
    edges: list[list[int]]
    name: str = "case"
    tree: bool = False


@dataclass(frozen=True)
class CaseGains:
    k_v: float
    k_P: float
    P: list
    K_D: list


@dataclass(frozen=True)
class FunctionalCase:
    """A replayable ``functional-case``: everything needed to re-run one run and re-measure its quantity
    (the one serializer of the case files: :meth:`as_json`, :meth:`from_json`). ``exact``: the exact
    record of an exact non-rest case (:meth:`~attsync_verify.ledger.evidence.functional_targets.ExactCase.as_json`)."""

    quantity: str
    network: CaseNetwork
    inertia: list
    gains: CaseGains
    delay: float
    R0: list
    w0: list
    history: Mapping[str, Any]
    dt: float
    t_end: float
    claim: str | None = None
    quantity_description: str = ""
    history_kind: str = "?"
    violation: Violation | None = None
    exact: Mapping[str, Any] | None = None
    kind: str = CASE_KIND

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "kind": self.kind, "claim": self.claim, "quantity": self.quantity,
            "quantity_description": self.quantity_description,
            "network": {"n": self.network.n, "edges": self.network.edges, "name": self.network.name,
                        "tree": self.network.tree},
            "inertia": self.inertia, "gains": {"k_v": self.gains.k_v, "k_P": self.gains.k_P, "P": self.gains.P,
                                               "K_D": self.gains.K_D},
            "delay": self.delay, "R0": self.R0, "w0": self.w0, "history": dict(self.history),
            "history_kind": self.history_kind, "dt": self.dt, "t_end": self.t_end}
        if self.violation is not None:
            out.update(violation=self.violation.as_json())
        if self.exact is not None:
            out.update(exact=dict(self.exact))
        return out

    @classmethod
    def from_json(cls, data: Any) -> FunctionalCase:
        what = "malformed functional-case"
        return from_json(cls, data, what=what, convert={
            "network": lambda d: from_json(CaseNetwork, d, what=f"{what} network"),
            "gains": lambda d: from_json(CaseGains, d, what=f"{what} gains"),
            "violation": lambda d: from_json(Violation, d, what=f"{what} violation")})

    def group(self) -> Group:
        """The case as a group of one run."""
        try:
            net = Network(n=int(self.network.n), edges=np.array(self.network.edges, dtype=np.int64).reshape(-1, 2) - 1,
                          name=self.network.name)
            net = network_from(net.edge_labels(), n=net.n)
            g = self.gains
            sysm = System.build(net, inertia=self.inertia, k_v=g.k_v, k_P=g.k_P, P=g.P, K_D=g.K_D, delay=self.delay)
            R0 = so3.validate_rotations(np.asarray(self.R0, dtype=float)[None], "R0")
            w0 = so3.validate_vectors(np.asarray(self.w0, dtype=float)[None], "w0")
        except (KeyError, TypeError) as exc:
            raise ConfigError(f"malformed functional-case: missing or bad field {exc}") from None
        return Group(network=net, delay=float(self.delay), systems=(sysm,), R0=R0, w0=w0,
                     histories=(dict(self.history),), kinds=(self.history_kind,), dt=float(self.dt),
                     t_end=float(self.t_end))


def case_of(group: Group, b: int, quantity: Quantity, conf: Confirmation, claim: str, *,
            exact: Mapping[str, Any] | None = None) -> FunctionalCase:
    """The case file of run ``b`` of ``group``, its confirmation and (for an exact case) its exact record."""
    s = group.systems[b]
    net = group.network
    return FunctionalCase(
        claim=claim, quantity=quantity.name, quantity_description=quantity.description,
        network=CaseNetwork(n=net.n, edges=net.edge_labels(), name=net.name, tree=bool(net.is_tree)),
        inertia=s.inertia.tolist(), gains=CaseGains(k_v=s.gains.k_v, k_P=s.gains.k_P, P=s.gains.P.tolist(),
                                                     K_D=s.gains.K_D.tolist()),
        delay=group.delay, R0=group.R0[b].tolist(), w0=group.w0[b].tolist(), history=group.histories[b],
        history_kind=group.kinds[b], dt=group.dt, t_end=group.t_end, violation=conf.violation, exact=exact)


def group_from_case(case: Mapping[str, Any]) -> Group:
    """The group of one run of a saved ``functional-case``."""
    return FunctionalCase.from_json(case).group()


def replay_case(case: dict) -> dict:
    """Re-run a saved ``functional-case`` at dt, dt/2, dt/4 and re-measure its quantity; a case with an
    ``exact`` record (an exact non-rest history) also recomputes its exact right derivative at 0+."""
    fc = FunctionalCase.from_json(case)
    q = quantity_named(fc.quantity)
    conf = confirm(fc.group(), 0, q)
    out = {"claim": fc.claim, "quantity": q.description, **conf.as_json(),
           "verdict": "violated" if conf.survives else "not reproduced", "certificate": "numerical"}
    if fc.exact is not None:
        out.update(replay_exact(fc.exact, q.name))
    return out


# --------------------------------------------------------------------------- outcomes
@dataclass(frozen=True)
class Outcome:
    """What a sampled test found: the verdict and its numbers, and the ``details`` of the row (JSON)."""

    verdict: str
    samples: int
    message: str
    details: Mapping[str, Any]
    worst_margin: float | None = None
    tolerance: float | None = None
    certificate: str | None = None
    counterexample: Mapping[str, Any] | None = None
    space: str = ""

    def result(self, claim: Claim, budget: Budget, *, space: str | None = None) -> ClaimResult:
        """The claim's row (``space`` replaces the sampled space of the details)."""
        details = dict(self.details) if space is None else {**self.details, "space": space}
        return claim.result(self.verdict, samples=self.samples, seed=budget.seed, worst_margin=self.worst_margin,
                            tolerance=self.tolerance, certificate=self.certificate, counterexample=self.counterexample,
                            details=details, message=self.message)


def strategy(budget: Budget, kinds: tuple[str, ...]) -> str:
    """The sampling strategy of the sampled groups, in words."""
    return ("groups of runs on path:2, random trees (n 3-6), rings (n 3-5), random cyclic graphs (n 4-6, 1-2 cycles); "
            "delay 0.5 or 1 s; random SPD inertia (eigenvalues 3-40); k_v log-uniform in [0.1, 10], k_P in [1, 40], "
            "P_i SPD (scale log-uniform in [0.01, 8]), K_D,i = T k_P |N_i| I (+ random PSD); half the runs at the "
            "rule's boundary (K_D,i = T k_P |N_i| I exactly, k_v in [0.1, 3], k_P in [5, 40], P_i scale in "
            "[0.01, 1]); random attitudes (angles up to 2.5 rad norm-scaled), velocities N(0, sigma^2), sigma in "
            f"[0.1, 1.5]; histories {', '.join(kinds)}; dt = T/m, sample_dt = dt, horizon "
            f"{budget.pick(SIZES).horizon} T")


_RULE_WORDS = {"meets": "gains meeting Theorem 1's rule", "below": "K_D,i below the rule",
               "sum": "K_D,i below the rule, K_D,i + P_i at or above it"}


def _space(kinds: tuple[str, ...], rule: str, families: Mapping[str, str]) -> str:
    if rule in _RULE_WORDS:
        out = (f"path:2, random trees, rings, random cyclic graphs; delays 0.5, 1 s; random SPD inertias; "
               f"{_RULE_WORDS[rule]}; histories {', '.join(kinds)}")
    else:
        out = f"{rule}; histories {', '.join(kinds)}"
    if families:
        out += "; plus the seeded hard families " + ", ".join(families)
    return out


# --------------------------------------------------------------------------- the sign test
@dataclass(frozen=True)
class _Pool:
    """One group of the pool a sign test reads: its origin (``sampled`` or a hard family's name)."""

    group: Group
    run: GroupRun
    source: str


@dataclass(frozen=True)
class RunMax:
    """One run's largest value of the quantity (over all samples and over t > 0), relative to its scale."""

    pool: int
    run: int
    kind: str
    n: int
    max: float
    rel: float
    max_after_0: float
    positive: bool
    sampled: bool


def _group_family(i: int, g: Group) -> str:
    return f"group {i}: {g.network.name}, T = {g.delay:g}"


def sampling_of_groups(groups: Sequence[tuple[str, Group, str]], counts: Sequence[int]) -> dict[str, Any]:
    """How a row over runs of several groups was sampled (``details["sampling_kind"]`` and ``["families"]``):
    one family per group with runs in the row, ``(name, group, kind)``, ``counts[i]`` runs of group ``i``. The
    runs of a sampled group share its network and delay, drawn once for the group, and are independent given
    them (gains, inertia, start drawn per run, the histories in turn): the random draws of a family are the
    runs of ONE group, and its 3/N bounds the failure rate on that network and delay only; a hard family is a
    fixed set of points (grid)."""
    fams = [{"family": name, "kind": kind, "N": int(n)} for (name, _, kind), n in zip(groups, counts, strict=True)
            if n > 0]
    if len(fams) == 1:
        return {"sampling_kind": fams[0]["kind"]}
    return {"sampling_kind": "mixed", "families": fams}


def pool_sampling(pool: Sequence[_Pool], run_pools: Sequence[int], rule: str) -> dict[str, Any]:
    """:func:`sampling_of_groups` of a sign test's pool (``run_pools``: the pool index of each counted run). The
    groups of the gain rules (:data:`_RULE_WORDS`) are random draws; the groups of another source (a scenario's
    fixed cases) and the hard families are fixed points."""
    kind = "random" if rule in _RULE_WORDS else "grid"
    named = [(_group_family(i, p.group) if p.source == "sampled" else f"hard family {p.source}", p.group,
              kind if p.source == "sampled" else "grid") for i, p in enumerate(pool)]
    return sampling_of_groups(named, [sum(1 for k in run_pools if k == i) for i in range(len(pool))])


def _per_kind(rows: list[RunMax]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for kind in dict.fromkeys(r.kind for r in rows):
        rs = [r for r in rows if r.kind == kind]
        out[kind] = {"runs": len(rs), "positive_runs": sum(r.positive for r in rs),
                     "max": max([-np.inf, *(r.max for r in rs)]), "max_rel": max([-np.inf, *(r.rel for r in rs)]),
                     "max_t_gt_0": max([-np.inf, *(r.max_after_0 for r in rs)])}
    return out


def sign_test(claim_id: str, budget: Budget, evidence: FunctionalRuns, quantity: Quantity | str, *,
              kinds: tuple[str, ...] = HISTORY_CYCLE, mutant: SeriesMutant | None = None, max_confirm: int = 3,
              note: str = "", exact: ExactCases | None = None, hard: HardFamilies | None = None,
              families: tuple[str, ...] = ()) -> Outcome:
    """Whether ``quantity`` is <= 0 along every run of the history ``kinds``: the sampled runs of
    ``evidence`` (its rule: meets, below or sum), the seeded hard ``families`` of ``hard`` (targeted, the
    same at every level), and, with ``exact`` and a non-rest kind, the exact non-rest case at ``t = 0+``.
    A positive value above the rounding level is re-run at dt, dt/2, dt/4 (hard families first, then the
    smallest network); one that survives gives ``violated`` (numerical); a positive exact right derivative
    gives ``violated`` (exact)."""
    q = quantity_named(quantity)
    pool = [_Pool(g, r, "sampled") for g, r in evidence.pairs()]
    if hard is not None:
        pool = [_Pool(f.group, f.run, f.name) for f in (hard.family(name) for name in families)] + pool
    rows: list[RunMax] = []
    incomplete, diverged = [], []
    for gi, p in enumerate(pool):
        traj, fs = p.run.trajectory, p.run.series
        values = _values(q, fs, mutant)
        tol = rounding_tol(fs, q)
        for b in range(p.group.B):
            if p.group.kinds[b] not in kinds:
                continue
            # a diverged run (or non-finite values) leaves the sample incomplete: values just before a
            # blow-up need not be accurate, so they are not evaluated
            if traj.status[b] != "ok" or not np.all(np.isfinite(fs.V[b])):
                incomplete.append({"group": gi, "run": b, "status": traj.status[b]})
                if traj.status[b] != "ok":
                    diverged.append({"group": gi, "run": b, "t": float(traj.diverged_time[b])})
                continue
            qb = values[b]
            mx = float(np.nanmax(qb)) if np.any(np.isfinite(qb)) else np.nan
            after = float(np.nanmax(qb[1:])) if np.any(np.isfinite(qb[1:])) else -np.inf
            rows.append(RunMax(pool=gi, run=b, kind=p.group.kinds[b], n=p.group.network.n, max=mx,
                               rel=mx / float(fs.scale[b]), max_after_0=after, positive=bool(mx > 100 * tol[b]),
                               sampled=p.source == "sampled"))
    n_runs = len(rows) + len(incomplete)
    worst = max([-np.inf, *(r.max for r in rows)])
    fam = {name: hard.family(name).description for name in families} if hard is not None else {}
    space = _space(kinds, evidence.rule, fam)
    base = {"quantity": q.description, "per_history": _per_kind(rows), "strategy": strategy(budget, kinds),
            "space": space, "rule": evidence.rule, "hard_families": fam,
            "positive_means": "above 100x the rounding level at dt (unrefined)",
            **pool_sampling(pool, [r.pool for r in rows], evidence.rule)}
    cands = sorted((r for r in rows if r.positive), key=lambda r: (r.sampled, r.n, -r.rel, r.pool, r.run))
    if exact is not None and mutant is None and set(kinds) & set(NONREST_KINDS) and q.name in EXACT_QUANTITIES:
        ex = exact.case(q.name)
        if ex.value.positive:
            conf = confirm(ex.group, 0, q)
            record = ex.as_json()
            return Outcome("violated", samples=n_runs + 1, worst_margin=-float(ex.value.value), tolerance=0.0,
                           certificate="exact",
                           counterexample=case_of(ex.group, 0, q, conf, claim_id, exact=record).as_json(),
                           details={**base, "exact": record, "sampled_positive_runs": len(cands)}, space=space,
                           message=f"exact: two bodies with the paper's gains at the rule and a non-rest history "
                                   f"consistent with (1) (rational end values): {ex.value.meaning} = "
                                   f"{ex.value.value} > 0, so the quantity is > 0 on some (0, eps); also positive on "
                                   f"{len(cands)} of {n_runs} sampled runs at dt{note}")
    tried = []
    # hard families first, then the smallest network, among clearly positive candidates (1e-6 of the scale)
    robust = [c for c in cands if c.rel > 1e-6] or cands
    for c in robust[:max_confirm]:
        p = pool[c.pool]
        conf = confirm(p.group, c.run, q, mutant=mutant)
        tried.append((c, conf))
        if conf.survives:
            v = conf.violation
            origin = "seeded hard family " + p.source if p.source != "sampled" else "a sampled run"
            return Outcome("violated", samples=n_runs, worst_margin=0.0 - worst, tolerance=v.rounding_tol,
                           certificate="numerical", counterexample=case_of(p.group, c.run, q, conf, claim_id).as_json(),
                           details={**base, "confirmations": _confirmations(pool, tried)}, space=space,
                           message=f"violated on {len(cands)}/{n_runs} runs at dt; confirmed on {origin}: n={c.n} "
                                   f"({p.group.network.name}), {p.group.kinds[c.run]} history, t={v.t:.3g} s, "
                                   f"value {v.value_dt4:.3e} vs error estimate {v.error_estimate_dt2:.1e}{note}")
    details = {**base, "confirmations": _confirmations(pool, tried), "incomplete_runs": incomplete,
               "diverged_runs": diverged}
    if incomplete:
        return Outcome("inconclusive", samples=n_runs, details=details, space=space,
                       message=f"{len(incomplete)}/{n_runs} runs did not complete (diverged or non-finite); "
                               "no verdict from an incomplete sample")
    # a positive value at dt that the refined steps bring within their error estimate of 0 is
    # discretisation error, not a violation
    confs = [conf.violation for _, conf in tried]
    resolved = [v for v in confs if v.value_dt4 - v.error_estimate_dt2 <= v.rounding_tol]
    untried_robust = [c for c in robust[len(tried):] if c.rel > 1e-6]
    if tried and len(resolved) == len(tried) and not untried_robust:
        return Outcome("holds-on-samples", samples=n_runs, worst_margin=0.0 - worst, details=details, space=space,
                       message=f"max {q.description} = {worst:.3e} at dt over {n_runs} runs; the {len(tried)} "
                               f"positive value(s) are within the error estimate at dt/2, dt/4 (largest refined "
                               f"{max(v.value_dt4 for v in confs):.1e}){note}")
    if tried:
        return Outcome("inconclusive", samples=n_runs, worst_margin=0.0 - worst, details=details, space=space,
                       message=f"{len(cands)} runs positive at dt but none survived dt/2, dt/4 beyond 10x the error "
                               f"estimate{note}")
    return Outcome("holds-on-samples", samples=n_runs, worst_margin=0.0 - worst, details=details, space=space,
                   message=f"max {q.description} = {worst:.3e} over {n_runs} runs (margin = -max; 0 is attained at "
                           f"t = 0){note}")


def _confirmations(pool: list[_Pool], tried: list[tuple[RunMax, Confirmation]]) -> list[dict[str, Any]]:
    return [{"group": c.pool, "run": c.run, "n": c.n, "history": pool[c.pool].group.kinds[c.run],
             "source": pool[c.pool].source, **conf.as_json()} for c, conf in tried]


# --------------------------------------------------------------------------- the identity test
def identity_test(claim_id: str, budget: Budget, coarse: FunctionalRuns, fine: FunctionalRuns,
                  quantity: Quantity | str = EQ16_RESIDUAL, *, mutant: SeriesMutant | None = None) -> Outcome:
    """Sampled check of an identity whose residual ``|q|`` must vanish with the step: holds when, for every
    run, max |q(dt/2)| <= max est + rounding with est the Richardson estimate |q(dt) - q(dt/2)| 16/15
    (``coarse`` at dt, ``fine`` the same groups at dt/2); a run whose residual does not shrink is
    confirmed at dt/4."""
    q = quantity_named(quantity)
    n_runs, worst_ratio, orders, cands = 0, 0.0, [], []
    worst_abs, worst_rel = 0.0, 0.0
    worst_gap = np.inf  # min over runs of (estimate + rounding) - residual: >= 0 where the identity holds
    incomplete = 0
    groups = coarse.groups
    for gi, (g, r1, r2) in enumerate(zip(groups, coarse.runs, fine.runs, strict=True)):
        tr, fs, tr2, fs2 = r1.trajectory, r1.series, r2.trajectory, r2.series
        q1 = _values(q, fs, mutant)
        q2 = _values(q, fs2, mutant)[:, ::2]
        q2 = np.where(np.isnan(q1), np.nan, q2)   # compare on the points valid at both steps
        tol = rounding_tol(fs2, q)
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
    med = float(np.median(orders)) if orders else None
    details: dict[str, Any] = {
        "quantity": q.description, "strategy": strategy(budget, HISTORY_CYCLE),
        "worst_ratio_residual_to_estimate": worst_ratio, "max_residual_dt2": worst_abs,
        "max_relative_residual_dt2": worst_rel,
        "observed_order": {"min": float(np.min(orders)) if orders else None, "median": med},
        "runs_not_yet_converging_at_dt2": len(cands),
        **sampling_of_groups([(_group_family(i, g), g, "random" if coarse.rule in _RULE_WORDS else "grid")
                              for i, g in enumerate(groups)], [g.B for g in groups])}
    cands.sort()
    resolved, confirmations = 0, []
    for _, _n, gi, b in cands[:3]:
        conf = confirm(groups[gi], b, q, mutant=mutant)
        confirmations.append(conf.as_json())
        v = conf.violation
        if conf.survives:
            return Outcome("violated", samples=n_runs, worst_margin=-v.value_dt4, tolerance=v.rounding_tol,
                           certificate="numerical",
                           counterexample=case_of(groups[gi], b, q, conf, claim_id).as_json(),
                           details={**details, "confirmations": confirmations},
                           message=f"residual {v.value_dt4:.3e} does not shrink with the step "
                                   f"(estimate {v.error_estimate_dt2:.1e})")
        resolved += v.value_dt4 <= 0.5 * v.value_dt2 or v.value_dt4 <= v.rounding_tol
    if confirmations:
        details.update(confirmations=confirmations)
    if cands and resolved == len(cands):
        worst_ratio = 1.0  # every slow run converges at dt/4
        details.update(resolved_at_dt4=resolved)
    if incomplete:
        return Outcome("inconclusive", samples=n_runs, details=details,
                       message=f"{incomplete}/{n_runs} runs did not complete (diverged or non-finite)")
    if worst_ratio <= 1.0:
        # margin: how far inside its own error estimate the worst run stays (>= 0: holds; a run that
        # only converged at dt/4 counts as 0)
        return Outcome("holds-on-samples", samples=n_runs,
                       worst_margin=float(max(0.0, worst_gap)) if cands else float(worst_gap), details=details,
                       message=f"residual at dt/2 within its step-halving estimate on {n_runs} runs "
                               f"(max {worst_abs:.2e}, relative {worst_rel:.1e}, observed order "
                               f"{med:.2f} median)" if med is not None else "residual at rounding level")
    return Outcome("inconclusive", samples=n_runs, worst_margin=-worst_abs, details=details,
                   message=f"residual/estimate ratio up to {worst_ratio:.2g} but not confirmed at dt/4")
