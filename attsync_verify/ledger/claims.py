"""The claim ledger: claim -> checks -> evidence -> verdict.

Every claim of the paper is listed in :data:`PAPER_CLAIMS` (so a claim with no check
yet shows as ``not-checked``, never hidden). Checks live in the modules of
:mod:`attsync_verify.ledger.checks`; each such module exposes ``CLAIMS``, a tuple of
:class:`Claim` with a ``check`` function, and optionally ``REPLAYERS``, a mapping from a
counterexample ``kind`` to a function that re-runs a saved case. A checked claim
replaces the stub of the same id; a module may also add claims of its own (findings
such as the conservatism ratio).

A claim declares the evidence it needs (``requires``: names of kinds in
:mod:`attsync_verify.ledger.evidence`); its check is called as ``check(budget, **evidence)``, with
one keyword per name, and the planner computes each kind once per budget for every claim and
section that needs it.

Verdicts (DESIGN.md): ``proved`` (sympy reduced the residual to exactly 0),
``holds-on-samples`` (N samples, seed, worst margin), ``violated`` (a replayable
counterexample that survives step refinement), ``conditional`` (holds only under a
named extra assumption), ``inconclusive``, ``not-checked``, and ``error`` (the check
crashed; never shown as a pass).
"""

from __future__ import annotations

import time
import traceback
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Mapping

from ..errors import ConfigError
from ..io import submodules
from .budget import Budget
from .schema import VERDICTS

__all__ = [
    "VERDICTS",
    "SOURCES",
    "CERTIFICATES",
    "Budget",
    "Claim",
    "ClaimResult",
    "PAPER_CLAIMS",
    "all_claims",
    "select_claims",
    "run_claim",
    "run_claims",
    "replayers",
]



#: Where a claim comes from (DESIGN.md): the paper says it (each proof step included), an
#: alternative reading of garbled print, or the toolkit's own finding.
SOURCES = ("paper", "reading", "finding")
#: How a ``violated`` verdict is certified: an exact object and an exact violation, or a numerical
#: violation beyond 10x its error estimate that persists at dt, dt/2, dt/4.
CERTIFICATES = ("exact", "numerical")


@dataclass(frozen=True)
class ClaimResult:
    """The evidence for one claim. Plain data; ``as_dict`` is what report.json stores."""

    claim: str
    group: str
    equation: str
    statement: str
    method: str
    verdict: str
    source: str = "paper"
    certificate: str | None = None
    latex: str = ""
    samples: int | None = None
    seed: int | None = None
    worst_margin: float | None = None
    tolerance: float | None = None
    counterexample: dict | None = None
    details: dict = field(default_factory=dict)
    message: str = ""
    runtime_s: float | None = None

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r}; expected one of {VERDICTS}")
        if self.verdict == "violated" and self.counterexample is None:
            raise ValueError(f"claim {self.claim}: a `violated` verdict needs a counterexample")
        if self.source not in SOURCES:
            raise ValueError(f"claim {self.claim}: unknown source {self.source!r}; expected one of {SOURCES}")
        if self.certificate is not None and self.certificate not in CERTIFICATES:
            raise ValueError(f"claim {self.claim}: unknown certificate {self.certificate!r}; expected one of "
                             f"{CERTIFICATES}")

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Claim:
    """A claim of the paper (or a reading of it, or a finding about it) and the function that checks it.

    ``check(budget, **evidence)`` returns a :class:`ClaimResult` (use :meth:`result` to fill in
    the claim's own fields); ``None`` means not checked yet. ``requires`` names the evidence
    kinds the check receives as keyword arguments; ``source`` is one of :data:`SOURCES` (empty:
    derived by :func:`all_claims` from the paper's list). ``latex`` is the statement in LaTeX
    (math mode), rendered to MathML on the report page.
    """

    id: str
    group: str
    equation: str
    statement: str
    method: str = ""
    check: Callable[..., ClaimResult] | None = None
    requires: tuple[str, ...] = ()
    source: str = ""
    latex: str = ""

    def result(self, verdict: str, **kw) -> ClaimResult:
        return ClaimResult(claim=self.id, group=self.group, equation=self.equation, statement=self.statement,
                           method=kw.pop("method", self.method), verdict=verdict,
                           source=kw.pop("source", self.source or "paper"), latex=kw.pop("latex", self.latex), **kw)


def _stub(id: str, group: str, equation: str, statement: str) -> Claim:
    return Claim(id=id, group=group, equation=equation, statement=statement, source="paper")


#: Every claim of the paper, in reading order (PAPER.md). Check modules replace these by id.
PAPER_CLAIMS: tuple[Claim, ...] = (
    _stub("model.eq3", "proof-steps", "(3)", "d/dt (R_j^T R_i) = R_j^T R_i S(w_i - R_i^T R_j w_j)"),
    _stub("model.eq4", "proof-steps", "(4)", "skew(R_j^T R_i) = (R_j^T R_i - R_i^T R_j)/2, and skew_vee(R) = sin(theta) n"),
    _stub("model.trace_kinetic", "proof-steps", "(18)", "tr(dR/dt^T dR/dt) = 2 w^T w for dR/dt = R S(w)"),
    _stub("model.trace_hat", "proof-steps", "(17)", "tr(A S(w)) = -2 skew_vee(A)^T w for any 3x3 A"),
    _stub("lemma1.eq5", "lemma1", "(5)", "int_0^t w_ij^T skew_vee(R_j^T R_i) dr = phi(R_j^T(t) R_i(t)) - phi(R_j^T(0) R_i(0))"),
    _stub("lemma1.passivity", "lemma1", "(5)", "int_0^t w_ij^T skew_vee(R_j^T R_i) dr >= -phi(R_j^T(0) R_i(0))"),
    _stub("lemma2.eq7", "lemma2", "(7)", "int tr(A^T B) <= [int tr(A^T A)]^(1/2) [int tr(B^T B)]^(1/2)"),
    _stub("lemma2.eq8", "lemma2", "(8)", "tr{[int_0^t A]^T [int_0^t A]} <= t int_0^t tr(A^T A)"),
    _stub("proof.eq15", "proof-steps", "(15)", "1/2 sum_i sum_j (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i) = sum_i sum_j w_i^T skew_vee(R_j^T R_i)"),
    _stub("proof.eq16", "functional", "(16)", "dV/dt = -(k_v/2) sum sum |w_i - R_i^T R_j(t-T) w_j(t-T)|^2 - sum w_i^T (K_D,i + P_i) w_i + k_P sum sum X_ij"),
    _stub("proof.eq17", "proof-steps", "(17)", "X_ij = -(1/2) tr{(R_j - R_j(t-T))^T R_i S(w_i)}"),
    _stub("proof.eq18", "functional", "(18)", "int_0^t X_ij dr <= (T/2) int_0^t (w_i^T w_i + w_j^T w_j) dr"),
    _stub("proof.eq20", "functional", "(20)", "V(t) + dissipation integrals <= V(0), D_i = K_D,i - k_P T |N_i| I"),
    _stub("functional.monotone", "functional", "(13)", "V of (13) is non-increasing along trajectories (dV/dt <= 0)"),
    _stub("proof.eq24", "proof-steps", "(24)", "in the limit, sum_{j in N_i} skew_vee(R_j^T R_i) = 0 for every i; on a tree every skew_vee(R_j^T R_i) = 0"),
    _stub("proof.eq25", "proof-steps", "(25)", "sum_i sum_l skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) = (1/4) sum sum sum tr[R_l^T R_i - R_l^T R_i R_j^T R_i]"),
    _stub("proof.eq26", "proof-steps", "(26)", "sum_i sum_l sum_j tr(R_l^T R_j) = sum_i sum_l sum_j tr(R_l^T R_i) (undirected graph)"),
    _stub("proof.eq27", "proof-steps", "(27)", "(1/4) sum sum sum tr[(R_l^T R_i + R_i^T R_l) - (R_l^T R_i + R_i^T R_l) R_j^T R_i] = 0"),
    _stub("proof.eq28", "proof-steps", "(28)", "sum sum skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) >= (1/4) sum sum sum lambda_min(R_l^T R_i + R_i^T R_l) tr(I - R_j^T R_i)"),
    _stub("theorem1", "theorems", "Thm 1", "on a tree with K_D,i >= T k_P |N_i| I, skew_vee(R_j^T R_i) -> 0 for all i, j"),
    _stub("theorem2", "theorems", "Thm 2", "on a connected graph with K_D,i >= T k_P |N_i| I and R_l^T R_i + R_i^T R_l > 0 for all i, l, synchronization is achieved"),
    _stub("simulation.sim1", "simulation", "Fig. 2", "with K_D,i = 0 (T = 1 s) the paper's network does not synchronize (instability)"),
    _stub("simulation.sim2", "simulation", "Figs. 3-5", "with K_D,i = T k_P |N_i| I the paper's network synchronizes"),
)


def _check_modules():
    from . import checks

    return submodules(checks)


def all_claims() -> list[Claim]:
    """Every claim: the paper's (checked ones replaced by their check), then added findings."""
    by_id = {c.id: c for c in PAPER_CLAIMS}
    order = [c.id for c in PAPER_CLAIMS]
    for mod in _check_modules():
        for c in getattr(mod, "CLAIMS", ()):
            if c.id not in by_id:
                order.append(c.id)
            elif by_id[c.id].check is not None and c.check is not None:
                raise RuntimeError(f"claim {c.id} is checked by two modules")
            by_id[c.id] = c
    from dataclasses import replace

    from .latex import latex_of  # the one table of LaTeX statements, for claims that set none

    return [c if c.latex else replace(c, latex=latex_of(c.id)) for c in (_with_source(by_id[i]) for i in order)]


def _with_source(c: Claim) -> Claim:
    """A claim whose module did not set ``source``: paper if the paper lists it, a reading if its id says
    so, a finding otherwise."""
    if c.source:
        return c
    from dataclasses import replace

    paper = {p.id for p in PAPER_CLAIMS}
    return replace(c, source="paper" if c.id in paper else "reading" if ".reading" in c.id else "finding")


def replayers() -> dict[str, Callable[[dict], dict]]:
    """Counterexample kind -> function re-running a saved case (from every check module)."""
    out: dict[str, Callable[[dict], dict]] = {}
    for mod in _check_modules():
        out.update(getattr(mod, "REPLAYERS", {}))
    return out


def select_claims(names: list[str] | None) -> list[Claim]:
    """Claims by id or group name; ``None`` or empty means all. Unknown names are an error."""
    claims = all_claims()
    if not names:
        return claims
    groups = {c.group for c in claims}
    ids = {c.id for c in claims}
    out: list[Claim] = []
    for name in names:
        if name not in ids and name not in groups:
            raise ConfigError(f"unknown claim or group {name!r}; `attsync-verify check --list` lists them")
        out.extend(c for c in claims if (c.id == name or c.group == name) and c not in out)
    return out


def run_claim(claim: Claim, budget: Budget, evidence: Mapping[str, Any] | None = None) -> ClaimResult:
    """Run one claim's check; a crash becomes an ``error`` result, never a pass.

    ``evidence`` holds the kinds the claim ``requires`` (computed here when missing, for a claim run
    on its own); only the required ones are passed to the check.
    """
    if claim.check is None:
        return claim.result("not-checked", message="no check implemented yet")
    t0 = time.perf_counter()
    try:
        ev = dict(evidence or {})
        missing = [n for n in claim.requires if n not in ev]
        if missing:
            from .evidence import gather, registry

            ev = gather(missing, budget, registry(), have=ev)
        res = claim.check(budget, **{n: ev[n] for n in claim.requires})
    except Exception as exc:  # a check that raises must show as an error row
        return claim.result("error", message=f"{type(exc).__name__}: {exc}",
                            details={"traceback": traceback.format_exc()},
                            runtime_s=time.perf_counter() - t0)
    fix = {}
    if res.runtime_s is None:
        fix["runtime_s"] = time.perf_counter() - t0
    if claim.source and res.source != claim.source:  # the ledger's claim says where it comes from
        fix["source"] = claim.source
    if claim.latex and not res.latex:
        fix["latex"] = claim.latex
    return ClaimResult(**{**res.as_dict(), **fix}) if fix else res


def run_claims(claims: list[Claim], budget: Budget, progress: Callable[[Claim], None] | None = None) -> list[ClaimResult]:
    """Run claims in order; the evidence they require is computed once and shared among them."""
    from .evidence import gather, registry

    evidence = gather(sorted({n for c in claims if c.check is not None for n in c.requires}), budget, registry())
    out = []
    for c in claims:
        if progress is not None:
            progress(c)
        out.append(run_claim(c, budget, evidence))
    return out
