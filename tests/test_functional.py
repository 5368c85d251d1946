"""Unit, mutant and bad-input tests of attsync_verify.analysis.functional and the functional claims."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from attsync_verify.analysis.functional import (
    axis_profile_history,
    cumulative_integral,
    functional_series,
    history_from_description,
    history_samples,
)
from attsync_verify.analysis.symbolic.functional import _dW_assembly, dW_step
from attsync_verify.core import so3
from attsync_verify.core.network import network_from
from attsync_verify.core.system import System
from attsync_verify.errors import ConfigError, ShapeError
from attsync_verify.ledger.checks import functional as chk
from attsync_verify.ledger.checks import functional_cases as fc
from attsync_verify.ledger.claims import Budget, all_claims, replayers
from attsync_verify.ledger.evidence.functional import FunctionalRuns, GroupRun, run_group
from attsync_verify.sim.simulate import simulate

BUDGET = Budget(samples=16, seed=0, level="quick")


def _system(topology="path:3", K_D="theorem1", delay=1.0):
    net = network_from(topology)
    return System.build(net, inertia=np.diag([10.0, 14.0, 18.0]), k_v=2.0, k_P=10.0, P=0.5, K_D=K_D, delay=delay)


@pytest.fixture(scope="module")
def small_run():
    sysm = _system()
    rng = np.random.default_rng(3)
    R0 = so3.random_rotations(rng, (3,))
    w0 = 0.5 * rng.normal(size=(3, 3))
    hist = axis_profile_history(R0, rng.normal(size=(3, 3)), w0[:, 0] * 0, [1.0, -2.0, 0.5], k=1, delay=1.0)
    runs = {}
    for name, h, w in (("rest", "rest", w0), ("cv", "constant-velocity", w0), ("axis", hist, np.zeros((3, 3)))):
        traj = simulate(sysm, R0, w, history=h, dt=0.05, t_end=3.0, sample_dt=0.05)
        runs[name] = (traj, functional_series(traj, h))
    return runs


# ----------------------------------------------------------------------------- known values
def test_cumulative_integral_is_fourth_order():
    errs = []
    for h in (0.1, 0.05):
        t = np.arange(0, 2.0 + 1e-12, h)
        F = cumulative_integral(np.cos(3 * t), h, int(round(0.5 / h)))
        errs.append(np.max(np.abs(F - np.sin(3 * t) / 3)))
    assert errs[1] < errs[0] / 12


def test_cumulative_integral_uses_left_limit():
    h, m = 0.1, 5
    f = np.where(np.arange(11) >= 5, 1.0, 0.0)   # jumps at index 5 (t = 0.5)
    F = cumulative_integral(f, h, m, left_at={5: 0.0})
    assert F[5] == pytest.approx(0.0) and F[10] == pytest.approx(0.5)


def test_terms_add_up_and_X_matches_eq17(small_run):
    for _traj, fs in small_run.values():
        np.testing.assert_allclose(fs.V, fs.kinetic + fs.potential + fs.delay_term, rtol=1e-14)
        np.testing.assert_allclose(fs.dVdt, fs.dV_kv + fs.dV_damping + fs.dV_X, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(fs.X, fs.X17, atol=1e-12)
        assert np.all(fs.dV_kv <= 0) and np.all(fs.dV_damping <= 0)


def test_Q_of_constant_velocity_history_at_zero(small_run):
    traj, fs = small_run["cv"]
    # int_{-T}^0 (s + T) |w0|^2 ds = T^2 |w0|^2 / 2
    np.testing.assert_allclose(fs.Q[0], 0.5 * np.sum(traj.w[0] ** 2, -1), rtol=1e-12)
    np.testing.assert_allclose(fs.J[0], np.sum(traj.w[0] ** 2, -1), rtol=1e-12)


def test_rest_history_has_no_remainder(small_run):
    _, fs = small_run["rest"]
    assert np.all(fs.Q[0] == 0.0) and np.all(fs.eq18_remainder <= 1e-12)


def test_W_balance_from_dWdt(small_run):
    """W(t) - W(0) equals the integral of dW/dt (dense samples)."""
    for _, fs in small_run.values():
        h = fs.t[1] - fs.t[0]
        integral = cumulative_integral(fs.dWdt, h, fs.m)
        np.testing.assert_allclose(fs.W - fs.W[0], integral, atol=2e-3 * float(fs.scale))


def test_axis_profile_history_is_consistent():
    rng = np.random.default_rng(0)
    R0 = so3.random_rotations(rng, (2,))
    hist = axis_profile_history(R0, rng.normal(size=(2, 3)), [0.3, 0.0], [1.0, -2.0], k=2, delay=1.0)
    R, w = hist(0.0)
    np.testing.assert_allclose(R, R0, atol=1e-14)
    e = 1e-5
    for s in (-0.7, -0.2):
        Rp, _ = hist(s + e)
        Rm, _ = hist(s - e)
        Rs, ws = hist(s)
        dR = (Rp - Rm) / (2 * e)
        np.testing.assert_allclose(dR, Rs @ so3.hat(ws), atol=1e-8)   # (1): dR/ds = R S(w)


def test_history_samples_match_the_simulator():
    rng = np.random.default_rng(1)
    R0 = so3.random_rotations(rng, (2,))
    w0 = rng.normal(size=(2, 3))
    HR, Hw = history_samples("constant-velocity", R0, w0, 1.0, 0.25)
    np.testing.assert_allclose(HR[0], R0 @ so3.exp(-w0), atol=1e-14)
    assert Hw.shape == (5, 2, 3)


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs,exc", [
    (dict(axes=np.zeros((2, 3))), ConfigError),
    (dict(axes=np.ones((3, 3))), ShapeError),
    (dict(k=0), ConfigError),
    (dict(beta=[np.nan, 1.0]), ConfigError),
], ids=["zero-axis", "axes-shape", "k-zero", "beta-nan"])
def test_axis_profile_bad_input(kwargs, exc):
    args = dict(axes=np.ones((2, 3)), alpha=[0.0, 0.0], beta=[1.0, 1.0], k=1)
    args.update(kwargs)
    with pytest.raises(exc):
        axis_profile_history(np.stack([np.eye(3)] * 2), args["axes"], args["alpha"], args["beta"], k=args["k"],
                             delay=1.0)


def test_functional_series_bad_input():
    sysm = _system("path:2")
    R0 = np.stack([np.eye(3)] * 2)
    traj = simulate(sysm, R0, np.zeros((2, 3)), dt=0.05, t_end=1.5, sample_dt=0.15)   # 0.15 does not divide 1
    with pytest.raises(ConfigError, match="divide the delay"):
        functional_series(traj)
    hist = axis_profile_history(R0, np.ones((2, 3)), [0, 0], [1, 1], k=1, delay=1.0)
    traj = simulate(sysm, R0, np.zeros((2, 3)), history=hist, dt=0.05, t_end=1.0, sample_dt=0.05)
    with pytest.raises(ConfigError, match="callable"):
        functional_series(traj)
    with pytest.raises(ConfigError):
        history_from_description({"type": "sideways"}, R0, np.zeros((2, 3)), 1.0)


# ----------------------------------------------------------------------------- claims and mutants
CLAIMS = {c.id: c for c in chk.CLAIMS}


def _claim(cid):
    return {c.id: c for c in all_claims()}[cid]


@pytest.fixture(scope="module")
def ev(quick_evidence):
    """The functional evidence at BUDGET: the sampled runs computed once here (BUDGET's 16 samples are not the
    session's 10); the hard families, the exact cases and the sympy records are the same at every budget
    (their computes ignore it), so they are the session's quick objects (tests/conftest.py)."""
    from attsync_verify.ledger.evidence import gather, registry

    proofs = {n for cid in ("functional.W_monotone", "proof.eq18.rest", "proof.eq20.rest") for n in CLAIMS[cid].requires
              if n.startswith("symbolic_")}
    same = ["functional_hard", "functional_exact", "symbolic_proof_eq14_edge", "symbolic_proof_eq16_edge",
            *sorted(proofs)]
    return {**gather(["functional_meets", "functional_meets_fine"], BUDGET, registry()),
            **{n: quick_evidence[n] for n in same}}


def _run(cid, ev, **variant):
    """A claim's own check with its evidence (and a variant: a mutant)."""
    c = CLAIMS[cid]
    return c.check(BUDGET, **{n: ev[n] for n in c.requires}, **variant)


def test_claims_are_registered():
    ids = {c.id for c in all_claims()}
    for cid in ("proof.eq16", "proof.eq18", "proof.eq20", "functional.monotone", "functional.W_monotone",
                "proof.eq20.rest", "proof.eq20.nonrest", "proof.eq18.rest", "proof.eq18.nonrest",
                "functional.V_le_V0", "proof.eq20.below_rule"):
        assert cid in ids
        assert _claim(cid).check is not None
    assert "functional-case" in replayers()


def test_every_proved_claim_has_a_mutant():
    proved = ("proof.eq14", "proof.eq16", "functional.dW_symbolic", "functional.W_monotone",
              "functional.W_monotone.sum_rule", "proof.eq18.rest", "proof.eq20.rest")
    for cid in proved:
        assert CLAIMS[cid].mutants, cid


@pytest.mark.xdist_group("quick")
def test_eq16_holds_and_its_kv_mutant_fails(ev):
    res = chk.check_identity(CLAIMS["proof.eq16"], BUDGET, ev["functional_meets"], ev["functional_meets_fine"])
    assert res.verdict == "holds-on-samples", res.message
    bad = _run("proof.eq16", ev, mutant=chk.kv_quarter_in_V)
    assert bad.verdict == "violated"
    assert bad.counterexample["kind"] == "functional-case"


@pytest.mark.xdist_group("quick")
def test_W_monotone_holds_and_V_in_its_place_is_not_called_monotone(ev):
    res = _run("functional.W_monotone", ev)
    assert res.verdict == "proved", res.message                     # sympy steps + the samples agree
    assert _run("functional.W_monotone", ev, mutated_step="cauchy_schwarz_time").verdict == "holds-on-samples"
    v = chk.check_nonpositive(CLAIMS["functional.monotone"], BUDGET, ev["functional_meets"], "dVdt")
    assert v.verdict == "violated"
    without_extra = _run("functional.W_monotone", ev, mutant=chk.V_in_place_of_W)
    assert without_extra.verdict == "violated"


@pytest.mark.xdist_group("quick")
def test_rest_and_nonrest_split_of_eq18_eq20(ev):
    meets = ev["functional_meets"]
    assert chk.check_nonpositive(CLAIMS["proof.eq20.rest"], BUDGET, meets, "balance20",
                                 kinds=chk.REST_KINDS).verdict == "holds-on-samples"
    assert chk.check_nonpositive(CLAIMS["proof.eq18.rest"], BUDGET, meets, "eq18",
                                 kinds=chk.REST_KINDS).verdict == "holds-on-samples"
    assert chk.check_nonpositive(CLAIMS["proof.eq18.nonrest"], BUDGET, meets, "eq18",
                                 kinds=chk.NONREST_KINDS).verdict == "violated"
    # the corrected (18) holds for every history; without its remainder it is the printed (18) and fails
    assert _run("proof.eq18.corrected", ev).verdict == "holds-on-samples"
    assert _run("proof.eq18.corrected", ev, mutant=chk.eq18_without_remainder).verdict == "violated"


@pytest.mark.xdist_group("quick")
def test_eq18_rest_mutant_with_quarter_T_fails(ev):
    res = chk.check_nonpositive(CLAIMS["proof.eq18.rest"], BUDGET, ev["functional_meets"], "eq18",
                                kinds=chk.REST_KINDS, mutant=chk.eq18_quarter_T)
    assert res.verdict == "violated"


@pytest.mark.xdist_group("quick")
def test_balance20_rest_mutant_without_delay_correction_fails(ev):
    """(20) with D_i = K_D,i (the k_P T |N_i| I correction dropped) must fail for rest histories:
    int_D grows by k_P T sum_i |N_i| int |w_i|^2 = k_P sum_ij (int X_ij - margin_ij)."""
    res = chk.check_nonpositive(CLAIMS["proof.eq20.rest"], BUDGET, ev["functional_meets"], "balance20",
                                kinds=chk.REST_KINDS, mutant=chk.balance_without_delay_correction)
    assert res.verdict == "violated"


@pytest.mark.xdist_group("quick")
def test_violation_replays(ev):
    res = chk.check_nonpositive(CLAIMS["proof.eq18.nonrest"], BUDGET, ev["functional_meets"], "eq18",
                                kinds=chk.NONREST_KINDS)
    case = res.counterexample
    out = fc.replay_case(case)
    assert out["survives"] and out["verdict"] == "violated"
    assert out["value_dt4"] == pytest.approx(case["violation"]["value_dt4"], rel=1e-9)


@pytest.mark.xdist_group("quick")
def test_a_case_file_round_trips_through_its_dataclass(ev):
    case = _run("functional.monotone", ev).counterexample
    assert fc.FunctionalCase.from_json(case).as_json() == case
    g = fc.group_from_case(case)
    assert g.B == 1 and ev["functional_exact"].find(g) is not None
    with pytest.raises(ConfigError, match="malformed functional-case"):
        fc.FunctionalCase.from_json({k: v for k, v in case.items() if k != "gains"})


@pytest.mark.xdist_group("quick")
def test_runs_are_rows_with_named_fields(ev):
    meets = ev["functional_meets"]
    assert all(isinstance(r, GroupRun) for r in meets.runs)
    g, r = next(meets.pairs())
    traj, fs = r                       # a row still unpacks like the pair it replaces
    assert traj is r.trajectory and fs is r.series and fs.V.shape[0] == g.B
    again = FunctionalRuns(rule="meets", factor=1, groups=(g,), runs=((traj, fs),))
    assert again.runs[0].series is fs
    with pytest.raises(ValueError, match="groups"):
        FunctionalRuns(rule="meets", factor=1, groups=(g, g), runs=(r,))


def test_sampled_groups_come_from_the_evidence_stream():
    from attsync_verify.ledger.evidence.functional import draw_groups

    a = draw_groups(BUDGET, rule="meets")
    b = draw_groups(Budget(samples=16, seed=0, level="quick"), rule="meets")
    c = draw_groups(BUDGET, rule="below")
    assert np.array_equal(a[0].R0, b[0].R0) and not np.array_equal(a[1].R0, c[1].R0)
    assert [g.B for g in a] == [8, 8] and a[0].dt == a[0].delay / 10


@pytest.mark.xdist_group("quick")
def test_symbolic_steps_are_proved_and_a_wrong_rule_is_not(quick_evidence):
    ev = {k: quick_evidence[k] for k in chk.DW_SYMBOLIC.requires}  # one evidence kind per step
    steps = list(ev.values())
    assert [s.name for s in steps] == list(chk.DW_STEPS) and [s.residual for s in steps] == ["0"] * len(steps)
    assert steps[0].as_json() == dW_step(chk.DW_STEPS[0])           # the record the analysis computes
    assert _dW_assembly(mutated=True)["residual"] != "0"            # a wrong rule: its own computation
    assert chk.check_dW_symbolic(BUDGET, **ev).verdict == "proved"
    assert chk.check_dW_symbolic(BUDGET, **ev, steps=chk.DW_STEPS + ("cauchy_schwarz_in_time",)).verdict == \
        "inconclusive"


def test_simulate_cli_functional(tmp_path):
    import json

    from attsync_verify.cli import main

    js, svg = tmp_path / "run.json", tmp_path / "run.svg"
    assert main(["simulate", "--preset", "paper-sim2", "--t-end", "4", "--dt", "0.05", "--sample-dt", "0.1",
                 "--functional", "--json", str(js), "--plot", str(svg)]) == 0
    rec = json.loads(js.read_text())
    assert len(rec["V"]) == len(rec["t"]) == len(rec["dVdt"]) == len(rec["W"]) == 41
    assert set(rec["V_terms"]) == {"kinetic", "potential", "delay"}
    np.testing.assert_allclose(rec["V"], np.sum([rec["V_terms"][k] for k in rec["V_terms"]], axis=0), rtol=1e-12)
    assert (tmp_path / "run-functional.svg").read_text().startswith("<svg")


@pytest.mark.xdist_group("quick")
def test_section_shape(quick_config, quick_evidence):
    """The section run on its own by the planner (its claims and evidence included); each evidence kind's
    compute hands over the session's quick object of that name instead of building it again."""
    from dataclasses import replace

    from attsync_verify.ledger.evidence import registry
    from attsync_verify.ledger.planner import section_row
    from attsync_verify.ledger.sections import functional as sec

    def ready(name):
        return lambda budget, progress, **_: quick_evidence[name]

    reg = {n: replace(k, compute=ready(n), requires=()) for n, k in registry().items()}
    row = section_row(sec, quick_config.budget(), registry=reg)
    assert row["status"] == "ok", row["error"]
    d = row["content"]
    assert d["figures"] and d["tables"][0]["rows"][1][0] == "paper-sim2"
    assert all(c["json"]["kind"] == "functional-case" for c in d["cases"])
    assert len(d["figures"]) == 2 + len(d["cases"])          # every case's series is found in the evidence


def test_the_section_imports_neither_the_simulator_nor_the_search():
    import ast
    from pathlib import Path

    from attsync_verify.ledger.sections import functional as sec

    tree = ast.parse(Path(sec.__file__).read_text())
    mods = [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [m for m in mods if m.split(".")[-1] in ("sim", "search") or ".sim." in m or ".search." in m
                or m.startswith(("sim", "search"))]


def test_rule_sharpness_case_and_its_control():
    bad = chk.check_sharpness(BUDGET, fraction=0.8)
    assert bad.verdict == "violated"
    ok = chk.check_sharpness(BUDGET, fraction=1.0)
    assert ok.verdict == "holds-on-samples" and ok.worst_margin > 0


# ----------------------------------------------------------------------------- exact cases, hard families, (14)
@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("name,value", [("dVdt", "10/3"), ("V-V0", "10/3"), ("balance20", "5"), ("eq18", "1/2")])
def test_exact_nonrest_case_values_and_their_float_twin(name, value, ev):
    """The exact right derivatives at 0+ with the paper's gains; the float group simulates the same
    history, and its value at the first samples approaches the exact derivative."""
    ex = ev["functional_exact"].case(name)
    assert ex.value.value == Fraction(value) and ex.value.positive
    assert ex.as_json()["value"] == value and ex.as_json()["family_size"] == 60
    fs = run_group(ex.group, 4, 0).series
    q = fc.quantity_named(name).of(fs)[0]
    h = fs.t[1] - fs.t[0]
    slope = q[0] if name == "dVdt" else q[1] / h
    assert slope == pytest.approx(float(Fraction(value)), rel=0.02)


@pytest.mark.xdist_group("quick")
def test_exact_case_is_the_counterexample_and_replays(ev):
    res = _run("functional.monotone", ev)
    assert res.verdict == "violated" and res.certificate == "exact" and res.counterexample["exact"]["value"] == "10/3"
    out = fc.replay_case(res.counterexample)
    assert out["certificate"] == "exact" and out["exact_value"] == "10/3" and out["verdict"] == "violated"
    # the exact path applies only to the paper's quantities: W's is checked on the samples alone
    assert chk.check_nonpositive(CLAIMS["functional.W_monotone"], BUDGET, ev["functional_meets"], "dWdt",
                                 exact=ev["functional_exact"]).verdict == "holds-on-samples"


@pytest.mark.parametrize("cid,name,kinds,families", [
    ("functional.monotone.rest0", "dVdt", ("rest0",), ("rest0",)),
    ("functional.monotone.rest", "dVdt", ("rest0", "rest"), ("rest", "rest0")),
])
@pytest.mark.xdist_group("quick")
def test_rest_histories_are_violated_by_the_hard_family_at_any_budget(cid, name, kinds, families, ev):
    empty = FunctionalRuns(rule="meets", factor=1, groups=(), runs=())   # no sampled runs at all
    res = chk.check_nonpositive(CLAIMS[cid], BUDGET, empty, name, kinds=kinds, hard=ev["functional_hard"],
                                families=families)
    assert res.verdict == "violated" and res.certificate == "numerical", res.message
    assert res.counterexample["violation"]["value_dt4"] > 10 * res.counterexample["violation"]["error_estimate_dt2"]
    assert ev["functional_hard"].find(fc.group_from_case(res.counterexample)) is not None


@pytest.mark.xdist_group("quick")
def test_paper_gains_two_body_case_of_the_issue(ev):
    res = chk.check_paper_gains(CLAIMS["functional.monotone.paper_gains_two_bodies"], BUDGET, ev["functional_hard"],
                                family="rest", sampled=False)
    assert res.verdict == "violated"
    v = res.counterexample["violation"]
    assert v["value_dt4"] > 0.2 and 0.5 < v["t"] < 1.0      # dV/dt about +0.22 near t = 0.74 s (w(0) = +-0.5 v)


@pytest.mark.xdist_group("quick")
def test_eq14_is_proved_and_its_kv_mutant_fails(ev):
    res = _run("proof.eq14", ev)
    assert res.verdict == "proved" and res.details["symbolic"]["single_pair_is_not_zero"]
    bad = _run("proof.eq14", ev, mutant=chk.kv_quarter_in_eq14)
    assert bad.verdict == "violated"


def test_eq14_edge_proof_rejects_a_wrong_coupling_factor():
    from attsync_verify.analysis.symbolic.ring import Ctx, prove
    from attsync_verify.analysis.symbolic.steps import _pair_terms

    c = Ctx(["Q", "Dij", "Dji"], [], ["wi", "wj", "wid", "wjd"], scalars=("k_v", "k_P"))
    ok = _pair_terms(c, "i", "j", "14") + _pair_terms(c, "j", "i", "14")
    assert prove(ok, statement="", substitutions=[])["verdict"] == "proved"
    # (14) with k_P in place of k_P/2 on the last term: the edge residual is the extra half term, not 0
    wi, wj = c.vector("wi"), c.vector("wj")
    from attsync_verify.analysis.symbolic.ring import vee_skew

    Q = c.rotation("Q")
    extra = (wi - Q.T * wj).dot(vee_skew(Q)) * c.symbol("k_P") / 2
    assert prove(ok - extra, statement="", substitutions=[])["verdict"] == "inconclusive"


@pytest.mark.xdist_group("quick")
def test_eq19_is_conditional_and_its_mutant_without_the_delay_correction_fails(ev):
    """(19) is (20) before D_i is named: conditional (rest histories hold, the exact non-rest case fails);
    with K_D,i in place of K_D,i - k_P T |N_i| I (the correction dropped) it fails even for rest histories."""
    res = _run("proof.eq19", ev)
    assert res.verdict == "conditional" and res.certificate == "exact"
    assert res.counterexample["exact"]["value"] == "5"
    bad = chk.check_nonpositive(CLAIMS["proof.eq19"], BUDGET, ev["functional_meets"], "balance20",
                                kinds=chk.REST_KINDS, mutant=chk.balance_without_delay_correction)
    assert bad.verdict == "violated"
    assert _run("proof.eq19", ev, mutant=chk.balance_without_delay_correction).verdict == "violated"
