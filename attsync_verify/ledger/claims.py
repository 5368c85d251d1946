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

Verdicts (DESIGN.md): ``proved`` (a symbolic or exact argument covering the general statement:
every rotation, every graph, matrix-valued gains where the claim allows them),
``holds-on-samples`` (N samples, the sampled space, the seed, the worst margin and the 95% upper
bound 3/N on the failure rate; :func:`run_claim` writes them into the details and the message),
``violated`` (a replayable counterexample with a certificate), ``conditional`` (holds only under a
named extra assumption), ``inconclusive``, ``not-checked``, and ``error`` (the check crashed;
never shown as a pass).

Certificates of a ``violated`` verdict (:data:`CERTIFICATES`; :class:`ClaimResult` refuses a
violated result without one):

- ``exact``: the counterexample is an exact object (rational numbers, rotations from rational
  quaternions, sympy expressions) and the violation is an exact number: a torque that is exactly 0,
  ``|skew_vee| = 1``, ``dV/dt(0+) = 10/3``, a Frobenius norm ``8 pi^2``. Nothing depends on a step
  size or on rounding; ``attsync-verify replay`` recomputes the same exact numbers.
- ``numerical``: a floating-point violation beyond its own error estimate: for a simulated
  quantity, positive at dt, dt/2 and dt/4 and at least 10x the step-halving estimate; for an
  algebraic identity evaluated in floats, at least 10x the rounding level.

Sources (:data:`SOURCES`): ``paper`` (a statement the paper makes, each proof step included),
``reading`` (an alternative reading of garbled print), ``finding`` (the toolkit's own result).
Every claim sets it explicitly.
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
    "annotate_sampled",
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
        if self.verdict == "violated" and self.certificate is None:
            raise ValueError(f"claim {self.claim}: a `violated` verdict needs a certificate ({' or '.join(CERTIFICATES)})")
        if self.verdict == "holds-on-samples" and not (isinstance(self.samples, int) and self.samples >= 1):
            raise ValueError(f"claim {self.claim}: a `holds-on-samples` verdict needs the number of samples N >= 1")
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


_E = "w_i - R_i^T R_j(t-T) w_j(t-T)"

#: Every claim of the paper (each proof step included), in reading order (PAPER.md). Check
#: modules replace these by id; readings and findings are added by the check modules.
PAPER_CLAIMS: tuple[Claim, ...] = (
    _stub("model.eq3", "proof-steps", "(3)", "d/dt (R_j^T R_i) = R_j^T R_i S(w_i - R_i^T R_j w_j)"),
    _stub("model.eq4", "proof-steps", "(4)", "skew(R_j^T R_i) = (R_j^T R_i - R_i^T R_j)/2, and skew_vee(R) = sin(theta) n"),
    _stub("model.trace_kinetic", "proof-steps", "(18)", "tr(dR/dt^T dR/dt) = 2 w^T w for dR/dt = R S(w)"),
    _stub("model.trace_hat", "proof-steps", "(17)", "tr(A S(w)) = -2 skew_vee(A)^T w for any 3x3 A"),
    _stub("lemma1.eq5", "lemma1", "(5)", "int_0^t w_ij^T skew_vee(R_j^T R_i) dr = phi(R_j^T(t) R_i(t)) - phi(R_j^T(0) R_i(0))"),
    _stub("lemma1.passivity", "lemma1", "(5)", "int_0^t w_ij^T skew_vee(R_j^T R_i) dr >= -phi(R_j^T(0) R_i(0))"),
    _stub("lemma2.eq7", "lemma2", "(7)", "int tr(A^T B) <= [int tr(A^T A)]^(1/2) [int tr(B^T B)]^(1/2)"),
    _stub("lemma2.eq8", "lemma2", "(8)", "tr{[int_0^t A]^T [int_0^t A]} <= t int_0^t tr(A^T A)"),
    _stub("proof.eq14", "functional", "(14)",
          f"dV/dt = -(k_v/2) sum sum |{_E}|^2 - sum w_i^T (K_D,i + P_i) w_i - k_P sum sum w_i^T skew_vee(R_j^T(t-T) R_i) "
          "+ (k_P/2) sum sum (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i)"),
    _stub("proof.eq15", "proof-steps", "(15)", "1/2 sum_i sum_j (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i) = sum_i sum_j w_i^T skew_vee(R_j^T R_i)"),
    _stub("proof.eq16", "functional", "(16)", "dV/dt = -(k_v/2) sum sum |w_i - R_i^T R_j(t-T) w_j(t-T)|^2 - sum w_i^T (K_D,i + P_i) w_i + k_P sum sum X_ij"),
    _stub("proof.eq17", "proof-steps", "(17)", "X_ij = -(1/2) tr{(R_j - R_j(t-T))^T R_i S(w_i)}"),
    _stub("proof.eq18", "functional", "(18)", "int_0^t X_ij dr <= (T/2) int_0^t (w_i^T w_i + w_j^T w_j) dr"),
    _stub("proof.eq19", "functional", "(19)",
          f"V(t) - V(0) <= -(k_v/2) sum sum int_0^t |{_E}|^2 - sum int_0^t w_i^T (K_D,i - k_P T |N_i| I) w_i "
          "- sum int_0^t w_i^T P_i w_i"),
    _stub("proof.eq20", "functional", "(20)", "V(t) + dissipation integrals <= V(0), D_i = K_D,i - k_P T |N_i| I"),
    _stub("proof.barbalat.w_bounded", "convergence", "(20)",
          "(20) gives V in L-infinity, hence w_i is bounded: |w_i(t)| <= (2 V(0) / lambda_min(H_i))^(1/2)"),
    _stub("proof.barbalat.tau_bounded", "convergence", "(20)", f"hence {_E} is bounded, and so is tau_i"),
    _stub("proof.barbalat.dw_bounded", "convergence", "(2)", "hence dw_i/dt is bounded (from (2))"),
    _stub("proof.barbalat.uniform_continuity", "convergence", "(20)",
          f"bounded dw_i/dt makes {_E} and w_i uniformly continuous"),
    _stub("proof.barbalat.L2", "convergence", "(20)", f"(20) gives {_E} in L2 and w_i in L2"),
    _stub("proof.barbalat.w_to_0", "convergence", "(20)", f"hence {_E} -> 0 and w_i -> 0 (Barbalat)"),
    _stub("proof.barbalat.dw_to_0", "convergence", "(21)",
          "dw_i/dt = H_i^-1 [tau_i + S(H_i w_i) w_i] is uniformly continuous, hence dw_i/dt -> 0 (Barbalat)"),
    _stub("proof.eq21", "convergence", "(21)",
          f"the closed loop: H_i dw_i/dt - S(H_i w_i) w_i = -k_v sum_j ({_E}) - k_P sum_j skew_vee(R_j^T(t-T) R_i) "
          "- (K_D,i + P_i) w_i"),
    _stub("proof.eq22", "convergence", "(22)", "as t -> infinity, sum_{j in N_i} skew_vee(R_j^T(t-T) R_i) -> 0"),
    _stub("proof.eq23", "convergence", "(23)",
          "finite increment theorem: R_j^T(t-T) R_j - I = R_j^T(t-T) dR_j/dt(xi) T for some xi in [t-T, t]"),
    _stub("proof.eq23.limit", "convergence", "(23)", "R_j^T(t-T) R_j(t) -> I as t -> infinity"),
    _stub("proof.eq24", "convergence", "(24)",
          "at the extreme state t = infinity, sum_{j in N_i} skew_vee(R_j^T R_i) = 0 for every i (the limit of (22) with (23))"),
    _stub("proof.eq24.tree", "proof-steps", "(24)",
          "on a tree, sum_{j in N_i} skew_vee(R_j^T R_i) = 0 for every i forces skew_vee(R_j^T R_i) = 0 on every edge "
          "(the incidence matrix has rank n - 1)"),
    _stub("proof.tree.all_pairs", "proof-steps", "Thm 1",
          "skew_vee(R_j^T R_i) = 0 on every edge of a tree and the connectedness of the tree give "
          "skew_vee(R_j^T R_i) = 0 for all i, j"),
    _stub("proof.eq25", "proof-steps", "(25)", "sum_i sum_l skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) = (1/4) sum sum sum tr[R_l^T R_i - R_l^T R_i R_j^T R_i]"),
    _stub("proof.eq26", "proof-steps", "(26)", "sum_i sum_l sum_j tr(R_l^T R_j) = sum_i sum_l sum_j tr(R_l^T R_i) (undirected graph)"),
    _stub("proof.eq27", "proof-steps", "(27)", "(1/4) sum sum sum tr[(R_l^T R_i + R_i^T R_l) - (R_l^T R_i + R_i^T R_l) R_j^T R_i] = 0"),
    _stub("proof.eq28", "proof-steps", "(28)", "sum sum skew_vee^T(R_l^T R_i) sum_j skew_vee(R_j^T R_i) >= (1/4) sum sum sum lambda_min(R_l^T R_i + R_i^T R_l) tr(I - R_j^T R_i)"),
    _stub("proof.eq28.conclusion", "proof-steps", "(28)",
          "from (25) = 0 and (28): tr(I - R_j^T R_i) = 0 on every edge (needs R_l^T R_i + R_i^T R_l > 0)"),
    _stub("theorem1", "theorems", "Thm 1", "on a tree with K_D,i >= T k_P |N_i| I, skew_vee(R_j^T R_i) -> 0 for all i, j"),
    _stub("theorem2", "theorems", "Thm 2", "on a connected graph with K_D,i >= T k_P |N_i| I and R_l^T R_i + R_i^T R_l > 0 for all i, l, synchronization is achieved"),
    _stub("theorem2.remark_restrictive", "theorems", "Thm 2 (remark)",
          "the remark after Theorem 2: the positive-definiteness assumption is somewhat restrictive (random "
          "starts rarely meet it, yet synchronize anyway)"),
    _stub("simulation.sim1.kd_spd", "simulation", "Sec. 4",
          "simulation 1's gains (K_D,i = 0) meet the paper's standing assumption that K_D,i is symmetric positive definite"),
    _stub("simulation.sim1", "simulation", "Fig. 2", "with K_D,i = 0 (T = 1 s) the paper's network does not synchronize (instability)"),
    _stub("simulation.sim2", "simulation", "Figs. 3-5", "with K_D,i = T k_P |N_i| I the paper's network synchronizes"),
    _stub("conclusion.stable", "conclusion", "Sec. 5",
          "if the dissipation gain satisfies the inequality (K_D,i >= T k_P |N_i| I), the closed-loop networked system is stable"),
    _stub("conclusion.any_delay", "conclusion", "Sec. 5",
          "the convergence of the synchronization errors holds with any bounded known constant delay (gains by the rule)"),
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
    """The claim, with a derived source only when its module did not set ``source`` (every built-in
    claim sets it; tests/test_ledger.py asserts so): paper if the paper lists it, a reading if its id
    says so, a finding otherwise. (Its LaTeX comes from :mod:`.latex` in :func:`all_claims`.)"""
    from dataclasses import replace

    if c.source:
        return c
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
    res = annotate_sampled(res, claim)
    fix = {}
    if res.runtime_s is None:
        fix["runtime_s"] = time.perf_counter() - t0
    if claim.source and res.source != claim.source:  # the ledger's claim says where it comes from
        fix["source"] = claim.source
    if claim.latex and not res.latex:
        fix["latex"] = claim.latex
    return ClaimResult(**{**res.as_dict(), **fix}) if fix else res


def annotate_sampled(res: ClaimResult, claim: Claim) -> ClaimResult:
    """A ``holds-on-samples`` result with its sampling statement in ``details["sampling"]`` and in the
    message: N, the seed, the sampled space (the check's ``details["space"]``, else its ``strategy``,
    else the claim's method) and the 95% upper bound 3/N on the failure rate (no failure among N
    independent draws: a failure rate above 3/N would give that with probability below 5%); below
    N = 3 that bound is vacuous, and the message says so (``failure_rate_upper_95`` is then 1).
    Other verdicts are returned unchanged."""
    if res.verdict != "holds-on-samples" or "sampling" in res.details:
        return res
    N = int(res.samples)
    space = str(res.details.get("space") or res.details.get("strategy") or claim.method or "(not stated)")
    bound = min(1.0, 3.0 / N) if N > 0 else 1.0
    sampling = {"N": N, "seed": res.seed, "space": space, "failure_rate_upper_95": bound,
                "rule": "zero failures in N independent draws: the failure rate is below 3/N with 95% confidence"}
    msg = res.message.rstrip().rstrip(".")
    rate = (f"95% upper bound on the failure rate 3/N = {bound:.2g}" if N >= 3 else
            f"N = {N} is too few for a failure-rate bound (3/N needs N >= 3)")
    msg = f"{msg}. [N = {N}, seed {res.seed}; sampled: {space}; {rate}]"
    return ClaimResult(**{**res.as_dict(), "details": {**res.details, "sampling": sampling}, "message": msg})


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
