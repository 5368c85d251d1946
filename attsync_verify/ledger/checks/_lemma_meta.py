"""The ledger metadata of the claims checked in :mod:`.lemmas` and :mod:`.proof_steps`:
their method text and, for claims the paper does not list, group, equation and statement.

A separate module so both check modules build the same :class:`Claim` without importing
each other (no import cycle).
"""

from __future__ import annotations

from dataclasses import replace

from ...analysis import lemmas as L
from ..claims import PAPER_CLAIMS, Claim

__all__ = ["SPECS", "claim_meta"]

_METHOD_SYM = "sympy (quaternion-parametrised rotations, exact polynomial reduction) + numeric samples"
#: claim id -> (method, None for a paper claim or (group, equation, statement) for an added one)
SPECS = [
    ("model.eq3", _METHOD_SYM, None),
    ("model.eq4", "sympy (generic matrices; Rodrigues) + numeric samples", None),
    ("model.trace_kinetic", _METHOD_SYM, None),
    ("model.trace_hat", "sympy (generic A) + numeric samples", None),
    ("lemma1.eq5", "RKMK4 kinematics with trigonometric-polynomial signals, Simpson, N/2N/4N step "
     "error estimate; constant velocities in closed form (exp) to 1e-12; sympy: integrand = d/dt phi", None),
    ("lemma1.passivity", "as lemma1.eq5, running integral + phi(0) >= 0 over the grid", None),
    ("lemma2.eq7", "exact rational arithmetic on polynomial matrices + Gauss-Legendre on smooth ones", None),
    ("lemma2.eq8", "exact rational arithmetic on polynomial matrices + Gauss-Legendre on smooth ones", None),
    ("lemma2.eq8_sharp", "sympy (constant A gives equality) + exact counterexamples for c < 1",
     ("lemma2", "(8)", "the factor t in (8) is sharp: for every c < 1, c*t in place of t fails on some A")),
    ("proof.eq15", "sympy per edge (both orientations) + random trees and cyclic graphs", None),
    ("proof.eq17", "sympy (generic matrices) + numeric samples", None),
    ("proof.eq24.tree", "incidence-matrix bound |skew_vee| <= |node sums| / sigma_min(B) on random trees and "
     "on (24)-equilibria (antipodal trees)", None),
    ("proof.eq25", "sympy: middle step and corrected term identity; (26) relabelling; numeric samples", None),
    ("proof.eq25.reading_b", "exact rational arithmetic (rotations from rational quaternions); sympy finds a non-zero "
     "residual",
     ("proof-steps", "(25)", "reading b: the last equality of (25) term by term, skew_vee^T(R_l^T R_i) skew_vee(R_j^T R_i) = "
      "1/4 tr[R_l^T R_i - R_l^T R_i R_j^T R_i] for each i, l, j")),
    ("proof.eq26", "sympy: re-indexing of the double sum over a symbolic number of nodes (symmetric adjacency) + "
     "numeric samples", None),
    ("proof.eq27", "sympy term identity + (26); numeric on general configurations and (24)-equilibria", None),
    ("proof.eq27.reading_b", "sympy (cyclic trace) + numeric",
     ("proof-steps", "(27)", "reading b: " + L.EQ27_READINGS["b"] + " sums to 0")),
    ("proof.eq27.reading_c", "exact rational arithmetic on exact (24)-equilibria (antipodal trees, twisted ring:4) + "
     "numeric on sampled ones",
     ("proof-steps", "(27)", "reading c: " + L.EQ27_READINGS["c"] + " sums to 0")),
    ("proof.eq27.reading_d", "sympy term identity + (26); numeric",
     ("proof-steps", "(27)", "reading d: " + L.EQ27_READINGS["d"] + " sums to 0")),
    ("proof.eq28", "numeric on random connected graphs: Haar (assumption mostly fails), cone (holds), "
     "(24)-equilibria", None),
    ("proof.eq28.conclusion", "(24)-equilibria with and without Theorem 2's assumption", None),
]



_BY_ID = {cid: (method, new) for cid, method, new in SPECS}
_STUBS = {c.id: c for c in PAPER_CLAIMS}
#: the sources of the claims added here (the paper's own claims, stubs in PAPER_CLAIMS, are "paper"):
#: readings of garbled print and the toolkit's findings
SOURCES = {"lemma2.eq8_sharp": "finding", "proof.eq25.reading_b": "reading", "proof.eq27.reading_b": "reading",
           "proof.eq27.reading_c": "reading", "proof.eq27.reading_d": "reading"}


def claim_meta(cid: str) -> Claim:
    """The ledger's :class:`Claim` ``cid`` without its check function."""
    method, new = _BY_ID[cid]
    if new is None:
        return replace(_STUBS[cid], method=method)
    group, eq, statement = new
    return Claim(id=cid, group=group, equation=eq, statement=statement, method=method, source=SOURCES[cid])
