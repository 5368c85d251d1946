"""The sympy proofs: every identity proves, no false identity ever proves, and the exact
Lemma 2 arithmetic agrees with sympy's integration."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from attsync_verify.analysis import symbolic as Y
from attsync_verify.analysis.symbolic import certificates as YC
from attsync_verify.analysis.symbolic import functional as YF
from attsync_verify.analysis.symbolic.ring import Ctx, is_zero
from attsync_verify.ledger.evidence import registry
from attsync_verify.ledger.evidence import symbolic as ES

EXPECT_INCONCLUSIVE: set[str] = set()               # every proof record is an identity or a counterexample
EXPECT_VIOLATED = {"proof.eq23.counterexample"}      # (23) as printed: an exact counterexample


@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("name", sorted(Y.PROOFS))
def test_proofs(name, quick_evidence):
    """Each proof's verdict, read from its evidence kind; the record is the one :func:`run_proof` computes."""
    rec = quick_evidence[ES.proof_kind(name)]
    want = "inconclusive" if name in EXPECT_INCONCLUSIVE else "violated" if name in EXPECT_VIOLATED else "proved"
    assert isinstance(rec, ES.ProofRecord) and rec.name == name
    assert rec.verdict == want, rec
    assert rec.substitutions and rec.statement
    direct = Y.run_proof(name)          # computed afresh: the same record (its runtime aside)
    assert {k: v for k, v in direct.items() if k != "runtime_s"} == \
        {k: v for k, v in rec.as_json().items() if k != "runtime_s"}
    assert list(rec.as_json()) == list(direct)     # the same keys in the same (sorted) order


def test_the_evidence_lists_every_proof_and_step_once():
    """The evidence's explicit lists (written out so that listing them imports no sympy) are the analysis
    modules' names, and each is one kind of the registry."""
    assert ES.PROOF_NAMES == tuple(Y.PROOFS)
    assert ES.DW_STEP_NAMES == YF.DW_STEP_NAMES
    assert ES.CERTIFICATE_STEP_NAMES == YC.STEP_NAMES
    kinds = [ES.proof_kind(n) for n in ES.PROOF_NAMES] + list(ES.DW_KINDS) + list(ES.CERTIFICATE_KINDS)
    assert [k.name for k in ES.KINDS] == kinds and len(set(kinds)) == len(kinds)
    reg = registry()
    assert all(reg[k] is kind for k, kind in zip(kinds, ES.KINDS, strict=True))


def test_run_proof_computes_afresh_and_refuses_an_unknown_name(monkeypatch):
    """No memo: a second call runs the proof function again (a module cache would return the first record)."""
    calls = []
    monkeypatch.setitem(Y.PROOFS, "test.counted", lambda: calls.append(1) or {"verdict": "proved", "statement": "s",
                                                                              "substitutions": ["t"], "residual": "0"})
    assert Y.run_proof("test.counted") == Y.run_proof("test.counted")
    assert len(calls) == 2
    with pytest.raises(KeyError, match="unknown proof"):
        Y.run_proof("test.no_such_proof")


def test_a_record_with_an_unknown_key_is_refused():
    with pytest.raises(ValueError, match="not fields of ProofRecord"):
        ES.ProofRecord.from_record("x", {"verdict": "proved", "statement": "s", "substitutions": [], "residual": "0",
                                         "extra": 1})


def _frac_proof(build):
    c = Ctx(["R", "Q"], ["A"], ["w"])
    return Y.prove(build(c), statement="false", substitutions=[])["verdict"]


@pytest.mark.parametrize("build", [
    lambda c: c.generic("A").T * c.generic("A") - c.eye(),                  # R^T R = I needs a rotation
    lambda c: c.rotation("R").trace() - 3,                                   # not every rotation is I
    lambda c: (c.rotation("R") * c.rotation("Q") - c.rotation("Q") * c.rotation("R")),   # rotations do not commute
    lambda c: (c.rotation("R") * Y.hat(c.vector("w"))).trace() - c.vector("w").dot(c.vector("w")) * 0 + 1,
    lambda c: Y.vee_skew(c.rotation("R")).dot(c.vector("w")) - c.vector("w").dot(c.vector("w")),
], ids=["orthogonality-of-generic", "trace-is-3", "commute", "constant", "skew-dot"])
def test_false_identities_never_prove(build):
    assert _frac_proof(build) == "inconclusive"


def test_rotation_parametrisation_is_orthogonal_with_det_one():
    c = Ctx(["R"], [], [])
    R = c.rotation("R")
    assert is_zero(R.T * R - c.eye())
    # det via the rows: R[0] . (R[1] x R[2]) = 1
    r = R.rows
    det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
           + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
    assert is_zero(det - 1)


def test_sympy_expression_path_also_refuses_false_identities():
    import sympy as sp

    x = sp.symbols("x", real=True)
    rec = Y.prove(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1 + x, statement="false", substitutions=[])
    assert rec["verdict"] == "inconclusive"


def test_lemma2_fractions_agree_with_sympy_integration():
    rng = np.random.default_rng(3)

    def mk(d: int, p: int, q: int) -> list:
        return [[[str(Fraction(int(rng.integers(-4, 5)), int(rng.integers(1, 4)))) for _ in range(q)]
                 for _ in range(p)] for _ in range(d)]

    for _ in range(4):
        p, q = rng.integers(1, 3, size=2)
        A, B = mk(int(rng.integers(1, 4)), p, q), mk(int(rng.integers(1, 4)), p, q)
        t = Fraction(int(rng.integers(1, 5)), 2)
        a, b = Y.lemma2_exact(A, B, t), Y.lemma2_exact_fractions(A, B, t)
        for k in ("IAB", "IAA", "IBB", "eq7_holds", "eq8_holds", "eq7_gap", "eq8_margin_exact"):
            assert str(a[k]) == str(b[k]), k


def test_lemma_modules_do_not_import_sympy():
    pkg = Path(__file__).resolve().parents[1] / "attsync_verify"
    symbolic = pkg / "analysis" / "symbolic"
    mine = [p for p in pkg.rglob("*.py") if symbolic not in p.parents]
    assert len(mine) > 30
    offenders = [str(p.relative_to(pkg)) for p in mine
                 if "import sympy" in p.read_text() or "from sympy" in p.read_text()]
    assert offenders == []  # sympy is imported only by analysis/symbolic (STYLE.md)
    code = ("import sys, attsync_verify.analysis.lemmas, attsync_verify.testing.strategies, "
            "attsync_verify.ledger.checks.lemmas, attsync_verify.ledger.checks.proof_steps; "
            "print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"
