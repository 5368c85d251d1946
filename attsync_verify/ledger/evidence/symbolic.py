"""Evidence: the sympy proofs, one kind per named proof.

Each proof is computed once per report, as its own evidence kind, and handed to the checks that declare it
(``Claim.requires``); nothing is memoized in a module (DESIGN.md). One kind per proof, not one for all of
them: the planner joins every job that shares evidence into one unit, so claims that use different proofs
stay in different units, and claims that use the same proof (theorem1 and definition.synchronization, the
zero set of skew_vee) share its one computation.

Three families of kinds, each from an explicit list of names (sympy is not imported to list them; a test
holds each list equal to the analysis module's):

* :data:`PROOF_NAMES`, the proofs of :data:`attsync_verify.analysis.symbolic.PROOFS`
  (:func:`~attsync_verify.analysis.symbolic.run_proof`): kinds ``symbolic_<name with . as _>``, e.g.
  ``symbolic_definition_skew_vee_zero_set``, each a :class:`ProofRecord`;
* :data:`DW_STEP_NAMES`, the algebraic steps of dW/dt
  (:func:`~attsync_verify.analysis.symbolic.functional.dW_step`): kinds ``symbolic_dW_<step>``, each a
  :class:`StepRecord`;
* :data:`CERTIFICATE_STEP_NAMES`, the algebraic steps behind the a-priori bounds
  (:func:`~attsync_verify.analysis.symbolic.certificates.certificate_step`): kinds
  ``symbolic_certificates_<step>``, each a :class:`StepRecord`.

A proof is the same at every budget level. Its record is plain frozen data; ``as_json()`` gives back the
record the analysis function returns (the JSON of a claim's ``details``), whichever way it was computed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any

from ..budget import Budget
from .base import EvidenceKind

__all__ = ["PROOF_NAMES", "DW_STEP_NAMES", "CERTIFICATE_STEP_NAMES", "ProofRecord", "StepRecord", "proof_kind",
           "dW_kind", "certificate_kind", "DW_KINDS", "CERTIFICATE_KINDS", "KINDS"]

#: the names of :data:`attsync_verify.analysis.symbolic.PROOFS`, in its order
PROOF_NAMES = ("model.eq3", "model.eq4", "model.trace_kinetic", "model.trace_hat", "lemma1.differential",
               "proof.eq15.edge", "proof.eq17", "proof.eq25.middle", "proof.eq25.term_corrected",
               "proof.eq27.a_term", "proof.eq27.d_term",
               "lemma2.eq7_equality", "proof.eq14.edge", "proof.eq16.edge", "proof.eq26.reindex",
               "definition.skew_vee_zero_set", "proof.eq23.counterexample", "proof.eq23.integral_form",
               "lemma2.eq8_constant", "proof.eq28.term", "proof.eq24.tree_induction",
               "certificates.kP_U_le_W", "certificates.jensen", "certificates.clipping", "certificates.ball_lemma",
               "certificates.limit_23")
#: :data:`attsync_verify.analysis.symbolic.functional.DW_STEP_NAMES`
DW_STEP_NAMES = ("kinetic", "kv_square", "kv_symmetry", "leibniz_Q", "fubini_Q", "skew_frobenius", "young",
                 "dW_assembly", "cauchy_schwarz_vec", "frobenius_invariance", "cauchy_schwarz_time", "X_bound",
                 "eq18_rest", "eq20_rest")
#: :data:`attsync_verify.analysis.symbolic.certificates.STEP_NAMES`
CERTIFICATE_STEP_NAMES = ("double_count", "angle_quaternion", "relative_quaternion", "skew_vee_quaternion",
                          "critical_quaternion", "convexity", "h_forms", "cone_edge", "history_constant",
                          "history_sin2", "history_exp")


def proof_kind(name: str) -> str:
    """The evidence kind of the proof ``name`` of :data:`PROOF_NAMES`.

    >>> proof_kind("definition.skew_vee_zero_set")
    'symbolic_definition_skew_vee_zero_set'
    """
    return "symbolic_" + name.replace(".", "_")


def dW_kind(step: str) -> str:
    """The evidence kind of the dW/dt step ``step`` of :data:`DW_STEP_NAMES`.

    >>> dW_kind("dW_assembly")
    'symbolic_dW_dW_assembly'
    """
    return "symbolic_dW_" + step


def certificate_kind(step: str) -> str:
    """The evidence kind of the certificate step ``step`` of :data:`CERTIFICATE_STEP_NAMES`.

    >>> certificate_kind("double_count")
    'symbolic_certificates_double_count'
    """
    return "symbolic_certificates_" + step


#: the kinds of the dW/dt steps and of the certificate steps, in their order
DW_KINDS = tuple(dW_kind(s) for s in DW_STEP_NAMES)
CERTIFICATE_KINDS = tuple(certificate_kind(s) for s in CERTIFICATE_STEP_NAMES)


@dataclass(frozen=True)
class ProofRecord:
    """The record of one proof of :data:`PROOF_NAMES`: its ``verdict`` (``proved`` only when the residual
    reduced to exactly 0; ``violated`` for an exact counterexample; else ``inconclusive``), ``statement``,
    ``substitutions`` and ``residual``, and what some proofs add (None where the proof does not set it):
    ``runtime_s`` (seconds of the reduction), ``lhs`` and ``rhs_frobenius_squared`` (the counterexample to
    (23)), ``single_pair_is_not_zero`` and ``leibniz`` (the per-edge proofs of (14) and (16)).

    >>> r = ProofRecord.from_record("x", {"verdict": "proved", "statement": "s", "substitutions": ["a"],
    ...                                   "residual": "0"})
    >>> r.proved, r.substitutions, r.as_json()
    (True, ('a',), {'residual': '0', 'statement': 's', 'substitutions': ['a'], 'verdict': 'proved'})
    """

    name: str
    verdict: str
    statement: str
    substitutions: tuple[str, ...]
    residual: str
    runtime_s: float | None = None
    lhs: str | None = None
    rhs_frobenius_squared: str | None = None
    single_pair_is_not_zero: bool | None = None
    leibniz: str | None = None

    @property
    def proved(self) -> bool:
        return self.verdict == "proved"

    @classmethod
    def from_record(cls, name: str, record: Mapping[str, Any]) -> ProofRecord:
        """The record of :func:`~attsync_verify.analysis.symbolic.run_proof` as frozen data; a key this type
        does not know is an error (it would be lost in :meth:`as_json`)."""
        known = {f.name for f in fields(cls)} - {"name"}
        unknown = sorted(set(record) - known)
        if unknown:
            raise ValueError(f"proof {name!r}: record keys {unknown} are not fields of ProofRecord")
        data: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in record.items()}
        return cls(name=name, **data)

    def as_json(self) -> dict[str, Any]:
        """The record as :func:`~attsync_verify.analysis.symbolic.run_proof` returns it: keys sorted, the
        optional fields only where the proof sets them, the substitutions as a list."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "name"}
        return {k: list(v) if isinstance(v, tuple) else v for k, v in sorted(out.items()) if v is not None}


@dataclass(frozen=True)
class StepRecord:
    """One algebraic step (of dW/dt or of the certificates): its ``name``, ``statement`` and sympy ``residual``
    (a string; ``"0"`` means proved).

    >>> s = StepRecord.from_record({"name": "young", "statement": "a b", "residual": "0"})
    >>> s.proved, s.as_json()
    (True, {'name': 'young', 'statement': 'a b', 'residual': '0'})
    """

    name: str
    statement: str
    residual: str

    @property
    def proved(self) -> bool:
        return self.residual == "0"

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> StepRecord:
        """A step's record (``{"name", "statement", "residual"}``) as frozen data."""
        return cls(**{f.name: str(record[f.name]) for f in fields(cls)})

    def as_json(self) -> dict[str, str]:
        """The record as the analysis function returns it (same keys, same order)."""
        return {"name": self.name, "statement": self.statement, "residual": self.residual}


#: relative cost of one proof (they take 0.01-1.3 s; the planner only orders units by it)
COST = 0.1


def _proof(name: str) -> EvidenceKind:
    def compute(budget: Budget, progress: Callable[[float], None]) -> ProofRecord:
        del budget, progress  # one exact proof, the same at every level
        from ...analysis.symbolic import run_proof  # sympy: imported only when a proof runs

        return ProofRecord.from_record(name, run_proof(name))

    return EvidenceKind(proof_kind(name), compute, title=f"sympy proof {name}", cost=COST)


def _dW_step(step: str) -> EvidenceKind:
    def compute(budget: Budget, progress: Callable[[float], None]) -> StepRecord:
        del budget, progress  # one exact step, the same at every level
        from ...analysis.symbolic.functional import dW_step

        return StepRecord.from_record(dW_step(step))

    return EvidenceKind(dW_kind(step), compute, title=f"sympy step {step} of dW/dt", cost=COST)


def _certificate_step(step: str) -> EvidenceKind:
    def compute(budget: Budget, progress: Callable[[float], None]) -> StepRecord:
        del budget, progress  # one exact step, the same at every level
        from ...analysis.symbolic.certificates import certificate_step

        return StepRecord.from_record(certificate_step(step))

    return EvidenceKind(certificate_kind(step), compute, title=f"sympy step {step} of the a-priori bounds",
                        cost=COST)


KINDS = (tuple(_proof(n) for n in PROOF_NAMES) + tuple(_dW_step(s) for s in DW_STEP_NAMES)
         + tuple(_certificate_step(s) for s in CERTIFICATE_STEP_NAMES))
