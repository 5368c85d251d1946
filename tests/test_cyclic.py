"""Cyclic graphs: twisted equilibria (exact), the linearization about an equilibrium, certified roots,
the CLI's --equilibrium, the basin and catalogue evidence, the claims and their mutants."""

import json

import numpy as np
import pytest

from attsync_verify.analysis import certified as ce
from attsync_verify.analysis import equilibria as eq
from attsync_verify.analysis import equilibrium_stability as es
from attsync_verify.analysis import linearize as lz
from attsync_verify.analysis import stability as st
from attsync_verify.analysis.symbolic.equilibria import twisted_equilibrium_proof
from attsync_verify.cli import main
from attsync_verify.core import so3
from attsync_verify.core.control import ControlParams, angular_acceleration, control_torque
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import System, paper_system
from attsync_verify.ledger.checks import cyclic as cc
from attsync_verify.ledger.claims import run_claim
from attsync_verify.ledger.evidence import cyclic as ec
from attsync_verify.search import SearchConfig, make_case, run_batch, sample_spec
from attsync_verify.search.space import build_payload
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate


def ring(n, T=1.0):
    return paper_system(named_topology(f"ring:{n}"), K_D="theorem1", delay=T)


# ------------------------------------------------------------------ exact equilibria

@pytest.mark.parametrize("n,q", [(3, 1), (5, 2), (8, 3), (12, 5)])
def test_twisted_states_are_equilibria_numerically(n, q):
    R = eq.twisted_state(n, q, (1.0, -2.0, 0.5))
    assert eq.equilibrium_residual(R, named_topology(f"ring:{n}")) < 1e-14


# thorough: test_cyclic_claims_at_the_quick_level asserts the proof (the session's evidence runs it) and
# test_twisted_equilibrium_mutant_fails_the_proof the mutant's failure with its non-zero residual
@pytest.mark.thorough
def test_sympy_proof_and_its_mutant():
    assert twisted_equilibrium_proof()["verdict"] == "proved"
    bad = twisted_equilibrium_proof(mutant=True)
    assert bad["verdict"] == "inconclusive" and any(r != "0" for r in bad["steps"][1]["residuals"])


@pytest.mark.parametrize("bad", [(2, 1), (5, 0), (6, 3), (5, 2.0)])
def test_twisted_state_rejects_bad_windings(bad):
    with pytest.raises(Exception, match="ring needs|winding"):
        eq.twisted_state(*bad)


# ------------------------------------------------------------------ linearization about an equilibrium

def test_linearization_about_a_twisted_state_matches_the_nonlinear_law_to_second_order():
    system = ring(5)
    Rb = eq.twisted_state(5, 1, (0.3, 0.4, 0.8))
    qp = lz.linearize_about(system, Rb)
    params = ControlParams.from_systems([system])
    rng = np.random.default_rng(2)
    dirs = [rng.standard_normal((5, 3)) for _ in range(4)]
    errs = []
    for e in (1e-3, 5e-4, 2.5e-4):
        x, v, xd, vd = (e * d for d in dirs)
        R, Rd = Rb @ so3.exp(x), Rb @ so3.exp(xd)
        tau = control_torque(params, R[None], v[None], Rd[None], np.einsum("nij,nj->ni", Rd, vd)[None])
        acc = angular_acceleration(params, v[None], tau)[0].reshape(-1)
        lin = np.linalg.solve(qp.M2, -qp.M1 @ v.reshape(-1) - qp.M0 @ x.reshape(-1) + qp.B1 @ vd.reshape(-1)
                              + qp.B0 @ xd.reshape(-1))
        errs.append(np.abs(acc - lin).max() / np.abs(lin).max())
    assert errs[0] < 1e-2 and errs[1] / errs[0] == pytest.approx(0.5, abs=0.05)
    assert errs[2] / errs[1] == pytest.approx(0.5, abs=0.05)


@pytest.mark.parametrize("n,q,axis", [(5, 1, (0, 0, 1)), (6, 2, (1, 0, 0)), (7, 1, (1, 1, 1))])
def test_fourier_split_equals_the_unsplit_problem(n, q, axis):
    system = ring(n)
    R = eq.twisted_state(n, q, axis)
    split = st.rightmost_roots(lz.twisted_blocks(system, q, axis), count=4, zero_tol=1e-6)
    full = st.rightmost_roots([lz.linearize_about(system, R)], count=4, zero_tol=1e-6)
    assert split.abscissa == pytest.approx(full.abscissa, abs=1e-9)
    assert split.zero_roots["count"] == full.zero_roots["count"] == 5
    for a in split.roots[:2]:
        assert min(abs(a - b) for b in full.roots) < 1e-8


def test_synchronization_is_the_q0_case_of_linearize_about():
    system = preset("paper-sim2").system
    R = np.broadcast_to(so3.exp(np.array([0.3, -0.2, 1.0])), (6, 3, 3))
    a = st.rightmost_roots([lz.linearize_about(system, R)], count=2)
    b = st.rightmost_roots(system, count=2)
    assert a.abscissa == pytest.approx(b.abscissa, abs=1e-10)


def test_ring5_twisted1_decays_at_its_spectral_abscissa_in_a_nonlinear_run():
    """Done-when: the abscissa of twisted:1 on ring:5 agrees with a perturbed nonlinear run to 1e-3."""
    system = ring(5)
    out = es.twisted_spectrum(system, 1, count=2)
    assert out["verdict"] == "stable" and out["spectral_abscissa"] == pytest.approx(-0.16638573, abs=1e-7)
    R = eq.twisted_state(5, 1)
    x0 = np.random.default_rng(0).standard_normal((5, 3))
    x0 *= 1e-4 / np.abs(x0).max()
    tr = simulate(system, R @ so3.exp(x0), np.zeros((5, 3)), dt=0.05, t_end=40.0, sample_dt=0.05)
    r0 = out["rightmost_roots"][0]
    rate = es.modal_rate(system, R, complex(r0["re"], r0["im"]), tr.t, tr.R, tr.w, (5.0, 40.0))
    assert abs(rate - out["spectral_abscissa"]) < 1e-3
    # a wrong root (shifted by 0.01) does not reproduce its own real part
    wrong = es.modal_rate(system, R, complex(r0["re"] + 0.01, 0.0), tr.t, tr.R, tr.w, (5.0, 40.0))
    assert abs(wrong - (r0["re"] + 0.01)) > 1e-3


def test_ring3_is_unstable_and_ring4_degenerate_with_reasons():
    r3 = es.twisted_spectrum(ring(3), 1, count=1)
    assert r3["verdict"] == "unstable" and r3["spectral_abscissa"] > 0.3
    r4 = es.twisted_spectrum(ring(4), 1, count=1)
    assert r4["verdict"] == "degenerate" and r4["spectral_abscissa"] < -0.3
    z = r4["zero_roots"]
    assert (z["count"], z["nullity_of_Delta0"], z["symmetry"], z["extra"]) == (8, 8, 5, 3)
    assert "90 deg" in z["reasons"][-1]["reason"]
    # the one-parameter family of ring:4 equilibria with alternating edge angles 90 + u, 90 - u
    u = 0.3
    theta = np.array([0.0, np.pi / 2 + u, np.pi, 3 * np.pi / 2 + u])
    assert eq.equilibrium_residual(so3.exp(np.outer(theta, [0, 0, 1.0])), named_topology("ring:4")) < 1e-14


def test_the_spectrum_depends_on_the_axis_only_for_anisotropic_inertias():
    aniso = [es.twisted_spectrum(ring(5), 1, ax, count=1)["spectral_abscissa"] for ax in ((0, 0, 1), (1, 0, 0))]
    assert abs(aniso[0] - aniso[1]) > 1e-3
    iso_sys = System.build(named_topology("ring:5"), inertia=20.0, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
    iso = [es.twisted_spectrum(iso_sys, 1, ax, count=1)["spectral_abscissa"] for ax in ((0, 0, 1), (1, 0, 0))]
    assert iso[0] == pytest.approx(iso[1], abs=1e-10)
    assert es.axis_note(iso_sys).startswith("isotropic")


def test_not_an_equilibrium_is_refused():
    with pytest.raises(Exception, match="not an equilibrium"):
        es.equilibrium_spectrum(ring(5), so3.exp(np.outer(np.arange(5) * 0.3, [0, 0, 1.0])))


# ------------------------------------------------------------------ polishing and canonical forms

def test_polish_and_canonical_form_are_invariant_under_rotation_and_relabelling():
    net = named_topology("ring:6")
    R = eq.twisted_state(6, 1, (0, 1, 0)) @ so3.exp(np.full((6, 3), 2e-3))
    pol = eq.polish_equilibrium(R, net)
    assert pol["converged"] and pol["distance"] < 1e-2
    G = so3.random_rotations(np.random.default_rng(4))
    perm = [3, 2, 1, 0, 5, 4]  # a reflection of the ring
    a = eq.canonical_form(pol["R"], net)["signature"]
    b = eq.canonical_form(G[None] @ pol["R"][perm], net)["signature"]
    assert a == b and a[0] == pytest.approx(60.0, abs=1e-3)
    tw = eq.twist_of(pol["R"], net)
    assert tw is not None and tw["q"] == 1


# ------------------------------------------------------------------ certified roots

def test_krawczyk_certifies_the_kd0_root_and_rejects_a_wrong_guess():
    blocks = ce.ball_blocks(preset("paper-sim1").system)
    root = st.rightmost_roots(preset("paper-sim1").system, count=1).roots[0]
    ok = ce.certify_root(blocks, root)
    assert ok["certified"] and ok["re_lower"] > 0.0997 and ok["enclosure"][1] - ok["enclosure"][0] < 1e-12
    assert not ce.certify_root(blocks, root + 0.01)["certified"]  # mutant: not a root


def test_argument_principle_counts_roots_and_catches_an_unstable_system():
    stable = ce.certify_stable(ce.ball_blocks(preset("paper-sim2").system), delta=0.06)
    assert stable["certified"] and stable["zeros_in_half_plane"] == stable["zeros_at_origin"] == 3
    # K_D = 0 at T = 1: three complex pairs in Re s > 0 and one at Re s = -0.00196 (docs/stability.md)
    # -> 3 zero roots + 8 others in Re s >= -0.01
    unstable = ce.certify_stable(ce.ball_blocks(preset("paper-sim1").system), delta=0.01)
    assert not unstable["certified"] and unstable["zeros_in_half_plane"] == 11


def test_synchronization_certificate_on_both_splits_and_its_mutants():
    s = ring(7, 2.0)
    a = st.rightmost_roots(s, count=1).abscissa
    fourier = ce.certify_synchronization(s, a)
    assert fourier["certified"] and fourier["split"] == "Fourier modes"
    assert fourier["zeros_in_half_plane"] == fourier["zeros_at_origin"] == 3
    # the same count on the unsplit (per principal axis, 7 x 7) blocks
    blocks = ce.ball_blocks(s)
    unsplit = ce.certify_stable(blocks, delta=fourier["delta"])
    assert blocks[0].size == 7 and unsplit["certified"] and unsplit["zeros_in_half_plane"] == 3
    # mutant: an abscissa 3x too far left puts the three double roots near -0.107 inside the counted
    # half plane: 3 + 6 roots
    wrong = ce.certify_synchronization(s, 3 * a)
    assert not wrong["certified"] and wrong["zeros_in_half_plane"] == 9 and "expected 3" in wrong["reason"]
    assert not ce.certify_synchronization(s, 0.1)["certified"]
    big = ce.certify_synchronization(s, a, max_block=2)
    assert not big["certified"] and "beyond the counted size" in big["reason"]


def test_exact_nullity_of_the_90_degree_twisted_state():
    assert ce.exact_nullity_at_zero(ce.ball_blocks(ring(4), twisted={"q": 1, "axis": [0, 0, 1]})) == 8
    assert ce.exact_nullity_at_zero(ce.ball_blocks(ring(5), twisted={"q": 1, "axis": [0, 0, 1]})) is None


def test_kernel_lemma_of_delta0_is_proved_and_its_mutant_fails():
    from attsync_verify.analysis.symbolic.equilibria import twisted_kernel_proof

    good, bad = twisted_kernel_proof(), twisted_kernel_proof(mutant=True)
    assert good["verdict"] == "proved" and all(s["zero"] for s in good["steps"])
    assert bad["verdict"] == "inconclusive" and not bad["steps"][0]["zero"]


@pytest.mark.parametrize("n", range(3, 13))
def test_twisted_nullity_is_the_nullity_of_delta0(n):
    """The lemma's integer nullity per Fourier block against the SVD of the unsplit Delta(0), every winding,
    about a tilted axis and at anisotropic inertia (the lemma says none of them matters at s = 0)."""
    s = ring(n)
    for q in [q for q in range(1, n) if 2 * q < n]:
        blocks = ce.ball_blocks(s, twisted={"q": q, "axis": [0, 0, 1]})
        per = ce.twisted_nullity(n, q)
        total = sum(m * b.copies for m, b in zip(per, blocks, strict=True))
        z = es.zero_root_reasons(s, eq.twisted_state(n, q, (1.0, -2.0, 0.5)))
        assert z["nullity_of_Delta0"] == total == 5 + (n - 1) * (n == 4 * q)
    assert ce.twisted_nullity(n, 0) == (3,) + (0,) * (n // 2)


def test_twisted_nullity_agrees_with_the_exact_rank_at_ring4():
    blocks = ce.ball_blocks(ring(4), twisted={"q": 1, "axis": [0, 0, 1]})
    assert sum(m * b.copies for m, b in zip(ce.twisted_nullity(4, 1), blocks, strict=True)) == \
        ce.exact_nullity_at_zero(blocks) == 8


def test_stable_twisted_certificate_counts_the_exact_nullity_at_zero():
    s = ring(5)
    sp_ = es.twisted_spectrum(s, 1, count=1)
    blocks = ce.ball_blocks(s, twisted={"q": 1, "axis": [0, 0, 1]})
    ok = ce.certify_at_nullity(blocks, sp_["spectral_abscissa"], ce.twisted_nullity(5, 1))
    assert ok["certified"] and ok["origin_per_block"] == [3, 1, 0] and ok["nullity"] == 5
    # mutant: one zero root more expected in mode 0 than Delta(0)'s kernel has: not certified, and says why
    wrong = ce.certify_at_nullity(blocks, sp_["spectral_abscissa"], (4, 1, 0))
    assert not wrong["certified"] and "expected 6" in wrong["reason"]
    cert = ec.twisted_certificate(s, 1, sp_)
    assert cert["certified"] and cert["nullity"] == 5 and cert["kernel_lemma"] == "proved"
    assert cert["axis"] == [0.0, 0.0, 1.0]
    lemma = {"verdict": "inconclusive"}
    assert not ec.twisted_certificate(s, 1, sp_, lemma=lemma)["certified"]
    # another coordinate axis is exactly unit in binary64: certified; (1, 1, 1)/sqrt(3) is not, so not certified
    ey = es.twisted_spectrum(s, 1, (0.0, 1.0, 0.0), count=1)
    assert ec.twisted_certificate(s, 1, ey, (0.0, 1.0, 0.0))["certified"]
    diag = es.twisted_spectrum(s, 1, (1.0, 1.0, 1.0), count=1)
    out = ec.twisted_certificate(s, 1, diag, (1.0, 1.0, 1.0))
    assert diag["verdict"] == "stable" and not out["certified"] and "not exactly of norm 1" in out["reason"]


# ------------------------------------------------------------------ CLI

def _ring5_config(tmp_path):
    cfg = tmp_path / "ring5.toml"
    cfg.write_text('name = "ring5"\n[network]\ntopology = "ring:5"\n')
    return cfg


def test_cli_equilibrium_twisted_json(tmp_path, capsys):
    out = tmp_path / "r5.json"
    assert main(["stability", "--config", str(_ring5_config(tmp_path)), "--equilibrium", "twisted:1",
                 "--json", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["spectral_abscissa"] == pytest.approx(-0.16638573, abs=1e-7) and rec["verdict"] == "stable"
    assert rec["zero_roots"]["count"] == 5 and len(rec["zero_roots"]["reasons"]) == 2
    assert "depends on its axis" in rec["axis_note"] and rec["rightmost_roots"]
    assert "anisotropic" in capsys.readouterr().out


def test_cli_equilibrium_from_a_search_case(tmp_path):
    cfg = SearchConfig(graphs=("ring:5",), samples=1, t_end=60.0, delays=(1.0,), inits=("twisted-perturbed",),
                       below_rule_fraction=0.0, seed=3)
    res = run_batch(build_payload(cfg, [0])).results[0]
    case = make_case(cfg, sample_spec(cfg, 0), res)
    path = tmp_path / "case.json"
    path.write_text(json.dumps(json.loads(json.dumps(case, default=lambda a: np.asarray(a).tolist()))))
    out = tmp_path / "eq.json"
    code = main(["stability", "--config", str(_ring5_config(tmp_path)), "--equilibrium", str(path), "--json", str(out)])
    assert code == 0
    rec = json.loads(out.read_text())
    assert rec["equilibrium"]["polish_residual"] < 1e-12 and rec["zero_roots"]["count"] >= 3


@pytest.mark.parametrize("spec,fragment", [("twisted:3", "winding"), ("twisted:x", "integer"),
                                           ("twisted:1:0,0,0", "non-zero"), ("spiral:1", "twisted:Q"),
                                           ("missing.json", "cannot read")])
def test_cli_equilibrium_bad_input_is_exit_2(tmp_path, capsys, spec, fragment):
    assert main(["stability", "--config", str(_ring5_config(tmp_path)), "--equilibrium", spec]) == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_cli_equilibrium_needs_a_ring(capsys):
    assert main(["stability", "--preset", "paper-sim1", "--equilibrium", "twisted:1"]) == 2
    assert "ring" in capsys.readouterr().err


# ------------------------------------------------------------------ evidence, claims, mutants, section

def test_wilson_interval_known_values():
    lo, hi = ec.wilson(0, 20)
    assert lo == 0.0 and hi == pytest.approx(0.1611, abs=1e-4)
    assert ec.wilson(10, 10)[1] == pytest.approx(1.0)


@pytest.fixture(scope="module")
def quick_claims(quick_config, quick_evidence):
    """The cyclic claims on the session's quick evidence (tests/conftest.py)."""
    return {c.id: run_claim(c, quick_config.budget(), quick_evidence) for c in cc.CLAIMS}


@pytest.mark.xdist_group("quick")
def test_cyclic_claims_at_the_quick_level(quick_claims):
    assert quick_claims["cyclic.twisted_equilibrium"].verdict == "proved"
    assert quick_claims["cyclic.twisted_equilibrium"].certificate == "exact"
    sm = quick_claims["cyclic.smallest_stable_twisted"]
    assert sm.verdict == "proved" and sm.certificate == "exact"
    assert set(sm.details["smallest_n_per_delay"].values()) == {5}
    rem = quick_claims["theorem2.remark_restrictive"]
    assert rem.source == "paper" and rem.verdict == "holds-on-samples"
    assert "synchronize (" not in rem.message     # the remark's words only: how often it holds at t = 0
    anyway = quick_claims["cyclic.sync_without_assumption"]
    assert anyway.source == "finding" and anyway.verdict == "holds-on-samples"


def _mutant(claim, name):
    return next(m for m in claim.mutants if m.name == name)


@pytest.mark.xdist_group("quick")
def test_remark_mutant_nothing_synchronizes_is_violated_and_replayable(quick_config, quick_evidence, mutant_run):
    """The spec's mutant: a sync classification that is deliberately wrong (no run counts as synchronized)."""
    b, ev = quick_config.budget(), quick_evidence["basins"]
    mutant = _mutant(cc.SYNC_ANYWAY, "nothing synchronizes")
    res = mutant_run(cc.SYNC_ANYWAY, mutant)
    assert res.verdict in mutant.expect and res.verdict == "violated" and res.counterexample["kind"] == "cyclic.basin"
    assert res.counterexample["expected"]["synchronized"] == 0
    small = {**res.counterexample, "samples": 2}
    out = cc.replay_basin_case(json.loads(json.dumps(small)))
    assert out["samples"] == 2 and "synchronized" in out
    # the right classification on the same evidence holds
    assert cc.check_sync_anyway(b, basins=ev).verdict == "holds-on-samples"
    # the remark's own mutant: every start counted as meeting the assumption makes it not restrictive
    always = _mutant(cc.REMARK, "every start counted as meeting the assumption")
    bad = mutant_run(cc.REMARK, always)
    assert bad.verdict == "violated" and bad.counterexample["kind"] == "cyclic.basin"
    assert cc.check_remark(b, basins=ev).verdict == "holds-on-samples"


@pytest.mark.xdist_group("quick")
def test_smallest_stable_mutant_without_certificates_is_inconclusive(quick_config, quick_evidence, mutant_run):
    b, ev = quick_config.budget(), quick_evidence["twisted_classification"]
    mutant = _mutant(cc.SMALLEST, "the certificates dropped")
    res = mutant_run(cc.SMALLEST, mutant)
    assert res.verdict in mutant.expect and "not certified" in res.message
    assert all("certificate" not in r for r in res.details["rows"])
    # the same rows with their certificates prove it
    assert cc.check_smallest_stable(b, twisted_classification=ev).verdict == "proved"


@pytest.mark.xdist_group("quick")
def test_twisted_equilibrium_mutant_fails_the_proof(mutant_run):
    mutant = _mutant(cc.TWISTED, "both neighbours on the same side")
    res = mutant_run(cc.TWISTED, mutant)
    assert res.verdict in mutant.expect and res.verdict != "proved"
    assert any(r != "0" for r in res.details["proof"]["steps"][1]["residuals"])


def test_basin_run_is_replayable_and_typed():
    a = ec.basin_run(3, 1.0, 2, 0)
    assert (a.synchronized, a.assumption_at_t0, a.samples) == (2, 0, 2)
    assert ec.basin_run(3, 1.0, 2, 0) == a  # the same stream for a replay
    assert json.loads(json.dumps(a.as_json()))["sync_wilson"] == list(a.sync_wilson)


def test_final_state_and_catalogue_entry_of_a_search_case():
    cfg = SearchConfig(graphs=("ring:5",), samples=1, t_end=20.0, delays=(1.0,), inits=("haar",))
    case = make_case(cfg, sample_spec(cfg, 0), run_batch(build_payload(cfg, [0])).results[0])
    assert ec.final_state(case).shape == (5, 3, 3)
    e = ec.catalogue_entry(ec.SearchCase.from_json(case), eq.twisted_state(5, 1), spectrum=False)
    assert e is not None and e.kind == "twisted q=1" and e.signature[0] == 72.0 and e.spectral_abscissa is None


@pytest.mark.xdist_group("quick")
def test_section_schema_at_the_quick_level(quick_report):
    from attsync_verify.ledger.schema import SectionContent

    row = next(s for s in quick_report["sections"] if s["id"] == "cyclic")
    assert row["status"] == "ok", row.get("error")
    content = row["content"]
    SectionContent.from_dict(content)  # raises SchemaError naming the field when invalid
    titles = [t["title"] for t in content["tables"]]
    assert any(t.startswith("Basins") for t in titles) and any("Twisted" in t for t in titles)
    assert {f["id"] for f in content["figures"]} == {"cyclic-twisted-chart", "cyclic-basins"}
    assert content["values"]["ring4_nullity"] == 8 and content["cases"]




# ------------------------------------------------------------------ the twisted claims on their own evidence

# Both kinds are "the same at every level" (they decide verdicts), so the session's quick evidence holds
# exactly what ec.compute_classification(Budget(), ...) and ec.compute_ring4(Budget(), ...) compute.
@pytest.fixture(scope="module")
def classification(quick_evidence):
    return quick_evidence["twisted_classification"]


@pytest.fixture(scope="module")
def ring4_evidence(quick_evidence):
    return quick_evidence["ring4_nonlinear"]


@pytest.mark.xdist_group("quick")
def test_smallest_stable_states_its_axis_and_checks_the_nullity(classification):
    from attsync_verify.ledger.budget import Budget

    b = Budget()
    res = cc.check_smallest_stable(b, twisted_classification=classification)
    assert res.verdict == "proved" and res.certificate == "exact"
    assert res.message.startswith("for the twist axis e_z") and "linearization decides" in res.message
    assert "e_z" in cc.SMALLEST.statement and "linearization" in cc.SMALLEST.statement
    r5 = classification.at(5, 1, 1.0)
    assert r5.certificate.origin_per_block == (3, 1, 0) and r5.certificate.nullity == 5
    for m in cc.SMALLEST.mutants:
        out = cc.check_smallest_stable(b, twisted_classification=classification, **m.variant)
        assert out.verdict in m.expect, m.name
    miscount = cc.check_smallest_stable(b, twisted_classification=classification, nullity_offset=1)
    assert "exact nullity of Delta(0) is [4, 1, 0]" in miscount.message


@pytest.mark.xdist_group("quick")
def test_ring4_curve_lowers_the_potential_exactly_and_its_runs_leave(ring4_evidence):
    from attsync_verify.ledger.budget import Budget
    from attsync_verify.ledger.claims import run_claim

    for t in (-0.3, -0.01, 0.2):
        R = ec.ring4_curve_state(t)
        rel = np.swapaxes(R[[1, 2, 3, 0]], -1, -2) @ R
        assert 20.0 * so3.phi(rel).sum() - 80.0 == pytest.approx(80.0 * np.sin(t) ** 3, abs=1e-12)
    res = run_claim(cc.RING4, Budget(), {"ring4_nonlinear": ring4_evidence})
    assert res.verdict == "holds-on-samples" and res.samples == 12
    assert res.details["sampling"]["kind"] == "grid" and res.details["sampling"]["failure_rate_upper_95"] is None
    assert all(r["synchronized"] and r["leaves_at"] is not None for r in res.details["runs"])
    (m,) = cc.RING4.mutants
    assert cc.check_ring4_unstable(Budget(), ring4_nonlinear=ring4_evidence, **m.variant).verdict in m.expect
    # a run that never leaves makes it inconclusive, never a silent pass
    from dataclasses import replace

    stuck = replace(ring4_evidence, runs=(replace(ring4_evidence.runs[0], leaves_at=None),) + ring4_evidence.runs[1:])
    assert cc.check_ring4_unstable(Budget(), ring4_nonlinear=stuck).verdict == "inconclusive"


@pytest.mark.xdist_group("quick")
def test_only_q1_states_its_range_and_what_is_certified(classification, quick_evidence):
    from attsync_verify.ledger.budget import Budget
    from attsync_verify.ledger.claims import run_claim

    table = quick_evidence["twisted_table"]  # ec.compute_table at the quick level, as the session computed it
    assert table.ns == tuple(range(3, 13)) and table.delays == ec.TABLE_LEVELS["quick"].delays
    ev = {"twisted_table": table, "twisted_classification": classification}
    res = run_claim(cc.ONLY_Q1, Budget(level="quick"), ev)
    assert res.verdict == "holds-on-samples" and res.samples == 60
    assert res.details["sampling"]["kind"] == "grid" and res.details["sampling"]["failure_rate_upper_95"] is None
    assert "ring:3..12 at T = 0.5, 1 s" in res.message and "for the twist axis e_z" in res.message
    assert "ring:5 q=1 T=1" in res.details["certified"] and res.details["degenerate"] == ["ring:4 q=1"]
    assert "n > 12" in res.details["not_covered"] and "nothing is claimed for n > 12" in cc.ONLY_Q1.statement
    for m in cc.ONLY_Q1.mutants:
        out = cc.check_only_q1(Budget(), twisted_table=table, twisted_classification=classification, **m.variant)
        assert out.verdict in m.expect, m.name
