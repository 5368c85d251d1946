"""The claim ledger: claim -> checks -> evidence -> verdict.

Each claim is ONE frozen :class:`Claim` in its check module (one of :data:`CHECK_MODULES`, which
expose them as ``CLAIMS``): id, source, words, LaTeX, method, the evidence it requires, the check, the
replayers of its cases and its mutants. :data:`PAPER_ORDER` lists the paper's claims in reading order;
every other claim follows in module order. :func:`all_claims` joins them and refuses an id defined twice.

A claim declares the evidence it needs (``requires``: names of kinds in
:mod:`attsync_verify.ledger.evidence`); its check is called as ``check(budget, **evidence)``, with
one keyword per name, and the planner computes each kind once per budget for every claim and
section that needs it.

Verdicts (DESIGN.md): ``proved`` (a symbolic or exact argument covering the general statement:
every rotation, every graph, matrix-valued gains where the claim allows them),
``holds-on-samples`` (how it was sampled, N samples, the sampled space, the seed, the worst margin, and a
failure-rate bound for random draws only: :func:`annotate_sampled` writes them into the details and the
message with :func:`~.schema.sampling_record` and :func:`~.schema.sampling_words`),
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

import importlib
import re
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

from ..errors import ConfigError
from .budget import Budget
from .schema import CERTIFICATES, SAMPLINGS, SOURCES, VERDICTS, LedgerRow, sampling_record, sampling_words

__all__ = [
    "VERDICTS",
    "SOURCES",
    "CERTIFICATES",
    "Budget",
    "Claim",
    "ClaimResult",
    "Mutant",
    "CHECK_MODULES",
    "PAPER_ORDER",
    "all_claims",
    "case_slug",
    "check_case_slugs",
    "select_claims",
    "run_claim",
    "run_claims",
    "annotate_sampled",
    "replayers",
]

#: One claim's result: the ledger's row type, defined once in the schema (validated on construction: a
#: ``violated`` row needs a counterexample and a certificate, a ``holds-on-samples`` row its N).
ClaimResult = LedgerRow


@dataclass(frozen=True)
class Mutant:
    """A deliberately wrong variant of a claim's check (DESIGN.md: a check that cannot fail is a defect).

    ``check(budget, **evidence, **variant)`` must give one of the verdicts ``expect``; ``why`` says what
    the variant alters (a missing factor, a flipped sign, a different object). tests/test_claim_specs.py
    runs every claim's mutants.
    """

    name: str
    variant: Mapping[str, Any]
    expect: tuple[str, ...]
    why: str = ""

    def __post_init__(self) -> None:
        bad = [v for v in self.expect if v not in VERDICTS]
        if not self.expect or bad:
            raise ValueError(f"mutant {self.name}: expect must name verdicts of {VERDICTS}, got {self.expect!r}")


@dataclass(frozen=True)
class Claim:
    """One claim, in one place: its id, source, words, LaTeX, method, the evidence it requires, the check,
    the replayers of the cases it writes and its mutants (docs/contributing.md, "adding a claim").

    ``check(budget, **evidence)`` returns a :class:`ClaimResult` (use :meth:`result` to fill in the
    claim's own fields); ``requires`` names the evidence kinds the check receives as keyword arguments
    (:mod:`attsync_verify.ledger.evidence`); ``source`` is one of :data:`SOURCES`; ``latex`` is the
    statement in LaTeX (math mode; ``^\\top``, ``\\succeq``), rendered to MathML on the report page;
    ``replayers`` maps a counterexample ``kind`` the check writes to the function that re-runs a saved case
    (``attsync-verify replay``); ``mutants`` are the wrong variants that must make the check fail;
    ``sampling`` (:data:`~attsync_verify.ledger.schema.SAMPLINGS`) says how a ``holds-on-samples`` verdict of the
    check was sampled (a check may say so itself, in ``details["sampling_kind"]``, with ``details["families"]``
    for a mixed one).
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
    replayers: Mapping[str, Callable[[dict], dict]] = field(default_factory=lambda: MappingProxyType({}))
    mutants: tuple[Mutant, ...] = ()
    sampling: str = ""

    def __post_init__(self) -> None:
        if self.sampling and self.sampling not in SAMPLINGS:
            raise ValueError(f"claim {self.id}: sampling must be one of {SAMPLINGS}, got {self.sampling!r}")

    def result(self, verdict: str, **kw: Any) -> ClaimResult:
        return ClaimResult(claim=self.id, group=self.group, equation=self.equation, statement=self.statement,
                           method=kw.pop("method", self.method), verdict=verdict,
                           source=kw.pop("source", self.source or "paper"), latex=kw.pop("latex", self.latex), **kw)


#: The modules of :mod:`attsync_verify.ledger.checks` whose ``CLAIMS`` make up the ledger (an explicit
#: list: no discovery by file name).
CHECK_MODULES = ("lemmas", "proof_steps", "functional", "convergence", "theorem1", "theorem2", "cyclic",
                 "simulation", "conclusion", "certificates", "stability", "delays")

#: The paper's claims in reading order (PAPER.md: the model, Lemmas 1-2, every step of both proofs, the
#: theorems, the simulation section, the conclusion): the ledger opens with them. Readings of garbled print
#: and the toolkit's findings follow in the order of :data:`CHECK_MODULES` and of each module's ``CLAIMS``,
#: so a new finding is added in its check module alone (docs/contributing.md).
PAPER_ORDER: tuple[str, ...] = (
    "model.eq3", "model.eq4", "model.trace_kinetic", "model.trace_hat", "lemma1.eq5", "lemma1.passivity",
    "lemma2.eq7", "lemma2.eq8", "proof.eq14", "proof.eq15", "proof.eq16", "proof.eq17", "proof.eq18", "proof.eq19",
    "proof.eq20", "proof.barbalat.w_bounded", "proof.barbalat.tau_bounded", "proof.barbalat.dw_bounded",
    "proof.barbalat.uniform_continuity", "proof.barbalat.L2", "proof.barbalat.w_to_0", "proof.barbalat.dw_to_0",
    "proof.eq21", "proof.eq22", "proof.eq23", "proof.eq23.limit", "proof.eq24", "proof.eq24.tree",
    "proof.tree.all_pairs", "proof.eq25", "proof.eq26", "proof.eq27", "proof.eq28", "proof.eq28.conclusion",
    "theorem1", "theorem2", "theorem2.remark_restrictive", "simulation.sim1",
    "simulation.sim2", "conclusion.stable", "conclusion.any_delay",
)


#: The check modules of the scenario report (``report --scenario``): their ``SPECS`` are not in the paper's
#: ledger, but their cases replay like every other.
SCENARIO_CHECK_MODULES = ("scenario",)


def _check_modules() -> list:
    return [importlib.import_module(f"{__package__}.checks.{name}") for name in CHECK_MODULES]


def case_slug(text: str) -> str:
    """The file-name form of an id: a claim's counterexample is saved as ``cases/<slug>.json``.

    >>> case_slug("theorem1/rule (a)")
    'theorem1-rule-a'
    """
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", str(text)).strip("-") or "item"


def check_case_slugs(ids: list[str]) -> None:
    """Refuse (ValueError naming both) two ids whose case files would be one file: the same slug,
    or slugs equal but for case (one file on a case-insensitive filesystem)."""
    seen: dict[str, str] = {}
    for i in ids:
        key = case_slug(i).casefold()
        if key in seen:
            raise ValueError(f"claim ids {seen[key]!r} and {i!r} name one case file, cases/{case_slug(i)}.json: "
                             "give one of them another id")
        seen[key] = i


def all_claims() -> list[Claim]:
    """Every claim of the ledger: the paper's in :data:`PAPER_ORDER`, then the others in the order of
    :data:`CHECK_MODULES` and of each module's ``CLAIMS``. An id defined by two modules, a paper claim
    missing from the order or a claim of the order that no module defines is an error, and so is a claim
    without its source or LaTeX statement, and two ids naming one case file (:func:`check_case_slugs`)."""
    by_id: dict[str, Claim] = {}
    for mod in _check_modules():
        for c in getattr(mod, "CLAIMS", ()):
            if c.id in by_id:
                raise RuntimeError(f"claim {c.id} is defined by two check modules")
            if c.source not in SOURCES or not c.latex.strip():
                raise RuntimeError(f"claim {c.id}: a spec sets its source (one of {SOURCES}) and its LaTeX")
            by_id[c.id] = c
    try:
        check_case_slugs(list(by_id))
    except ValueError as exc:
        raise RuntimeError(str(exc)) from None
    missing = [i for i in PAPER_ORDER if i not in by_id]
    unlisted = [i for i, c in by_id.items() if c.source == "paper" and i not in PAPER_ORDER]
    if missing or unlisted:
        raise RuntimeError(f"PAPER_ORDER and the check modules disagree: not defined {missing}, paper claims not in "
                           f"PAPER_ORDER {unlisted}")
    return [by_id[i] for i in PAPER_ORDER] + [c for i, c in by_id.items() if i not in PAPER_ORDER]


def replayers() -> dict[str, Callable[[dict], dict]]:
    """Counterexample kind -> function re-running a saved case: every claim's ``replayers`` (the paper's
    ledger and the scenario report's). One function per kind."""
    out: dict[str, Callable[[dict], dict]] = {}

    def add(kind: str, fn: Callable[[dict], dict], where: str) -> None:
        if kind in out and out[kind] is not fn and getattr(out[kind], "__wrapped__", None) is not fn \
                and getattr(fn, "__wrapped__", None) is not out[kind]:
            raise RuntimeError(f"replay kind {kind!r} has two replayers ({where})")
        out.setdefault(kind, fn)

    mods = _check_modules() + [importlib.import_module(f"{__package__}.checks.{m}") for m in SCENARIO_CHECK_MODULES]
    for mod in mods:
        for c in (*getattr(mod, "CLAIMS", ()), *getattr(mod, "SPECS", ())):
            for kind, fn in c.replayers.items():
                add(kind, fn, c.id)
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
        res = annotate_sampled(claim.check(budget, **{n: ev[n] for n in claim.requires}), claim)
    except Exception as exc:  # a check that raises (or a sampled row that does not say how) is an error row
        return claim.result("error", message=f"{type(exc).__name__}: {exc}",
                            details={"traceback": traceback.format_exc()},
                            runtime_s=time.perf_counter() - t0)
    fix: dict[str, Any] = {}
    if res.runtime_s is None:
        fix["runtime_s"] = time.perf_counter() - t0
    if claim.source and res.source != claim.source:  # the ledger's claim says where it comes from
        fix["source"] = claim.source
    if claim.latex and not res.latex:
        fix["latex"] = claim.latex
    return replace(res, **fix) if fix else res


def annotate_sampled(res: ClaimResult, claim: Claim) -> ClaimResult:
    """A ``holds-on-samples`` result with its sampling statement in ``details["sampling"]`` and at the end of its
    message (:func:`~.schema.sampling_record`, :func:`~.schema.sampling_words`):
    how it was sampled (the check's ``details["sampling_kind"]``, else the claim's ``sampling``), N, the seed,
    the sampled space (the check's ``details["space"]``, else its ``strategy``, else the claim's method), the
    families of a mixed sampling (``details["families"]``), and the 95% bound 3/N for random draws only. A
    sampled row that does not say how it was sampled is an error. Other verdicts are returned unchanged."""
    if res.verdict != "holds-on-samples" or "sampling" in res.details:
        return res
    kind = str(res.details.get("sampling_kind") or claim.sampling)
    if not kind:
        raise ValueError(f"claim {claim.id}: a holds-on-samples row must say how it was sampled (Claim.sampling or "
                         f"details['sampling_kind']: one of {SAMPLINGS})")
    N = int(res.samples or 0)
    space = str(res.details.get("space") or res.details.get("strategy") or claim.method or "(not stated)")
    record = sampling_record(kind, N, res.seed, space, tuple(res.details.get("families", ())))
    msg = f"{res.message.rstrip().rstrip('.')}. {sampling_words(record)}"
    details = {k: v for k, v in res.details.items() if k != "sampling_kind"}
    return replace(res, details={**details, "sampling": record}, message=msg)


def run_claims(claims: list[Claim], budget: Budget,
               progress: Callable[[Claim], None] | None = None) -> list[ClaimResult]:
    """Run claims in order; the evidence they require is computed once and shared among them."""
    from .evidence import gather, registry

    evidence = gather(sorted({n for c in claims if c.check is not None for n in c.requires}), budget, registry())
    out = []
    for c in claims:
        if progress is not None:
            progress(c)
        out.append(run_claim(c, budget, evidence))
    return out
