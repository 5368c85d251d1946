"""Local stability of synchronization: linearization, characteristic roots by two methods,
growth rates of simulated linear and nonlinear runs, c_min, the CLI, bad input and mutants."""

import json

import numpy as np
import pytest

from attsync_verify.analysis import stability as st
from attsync_verify.cli import main
from attsync_verify.core import so3
from attsync_verify.core.control import ControlParams, angular_acceleration, control_torque
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import System
from attsync_verify.errors import AttsyncError, ConfigError, NotSPDError
from attsync_verify.ledger.checks import stability as cs
from attsync_verify.ledger.claims import Budget
from attsync_verify.ledger.evidence.stability import paper_on
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate


@pytest.fixture(scope="module")
def sim1():
    return preset("paper-sim1").system


@pytest.fixture(scope="module")
def sim2():
    return preset("paper-sim2").system


# ------------------------------------------------------------------ linearization

def _linear_rhs(system, x, v, xd, vd):
    """H_i v_i' from the linearized law, written out body by body (the reference)."""
    g, net = system.gains, system.network
    out = np.zeros(np.shape(x), dtype=np.result_type(x, v, xd, vd))
    for i in range(system.n):
        for j in net.neighbours(i):
            out[i] -= g.k_v * (v[i] - vd[j]) + g.k_P * (x[i] - xd[j])
        out[i] -= (g.K_D[i] + g.P[i]) @ v[i]
    return out


@pytest.mark.parametrize("name", ["paper-sim1", "paper-sim2"])
def test_linearization_matches_the_nonlinear_law_to_second_order(name):
    system = preset(name).system
    params = ControlParams.from_systems([system])
    rng = np.random.default_rng(3)
    dirs = [rng.standard_normal((system.n, 3)) for _ in range(4)]
    errs = []
    for eps in (1e-3, 5e-4, 2.5e-4):
        x, v, xd, vd = (eps * d for d in dirs)
        R, Rd = so3.exp(x), so3.exp(xd)
        tau = control_torque(params, R[None], v[None], Rd[None], np.einsum("nij,nj->ni", Rd, vd)[None])
        acc = angular_acceleration(params, v[None], tau)[0]  # includes the gyroscopic S(Hw)w
        lin = np.einsum("nij,nj->ni", system.H_inv, _linear_rhs(system, x, v, xd, vd))
        errs.append(np.abs(acc - lin).max() / np.abs(lin).max())
    # the residual is O(eps^2) relative O(eps): halving eps halves the relative error
    assert errs[0] < 5e-3
    assert 1.7 < errs[0] / errs[1] < 2.3 and 1.7 < errs[1] / errs[2] < 2.3


def test_characteristic_matrix_is_the_laplace_transform_of_the_reference(sim1):
    qp = st.linearize(sim1)
    s = 0.3 + 1.1j
    X = np.random.default_rng(0).standard_normal((sim1.n, 3)).astype(complex)
    # x(t) = X e^{st}: H x'' + ... of the reference equals Delta(s) X e^{st}
    ref = s * s * np.einsum("nij,nj->ni", sim1.inertia, X) - _linear_rhs(sim1, X, s * X, X * np.exp(-s * sim1.delay),
                                                                      s * X * np.exp(-s * sim1.delay))
    np.testing.assert_allclose(qp(s) @ X.ravel(), ref.ravel(), rtol=1e-13, atol=1e-12)
    h = 1e-6
    np.testing.assert_allclose(qp.derivative(s), (qp(s + h) - qp(s - h)) / (2 * h), rtol=1e-7, atol=1e-6)


# ------------------------------------------------------------------ the two methods

@pytest.mark.parametrize("name, abscissa", [("paper-sim1", 0.0997220286907), ("paper-sim2", -0.1208632122697)])
def test_collocation_and_newton_agree_on_the_rightmost_roots(name, abscissa):
    system = preset(name).system
    rs = st.rightmost_roots(system, order=24, count=6)
    assert len(rs.roots) == 6 and rs.converged
    for r, c, sm in zip(rs.roots, rs.collocation, rs.sigma_min, strict=True):
        assert abs(r - c) < 1e-8
        assert sm < 1e-13  # Delta(s) is singular at the refined root
    assert rs.abscissa == pytest.approx(abscissa, abs=1e-12)
    assert rs.zero_roots["count"] == 3 and rs.zero_roots["nullity_of_Delta0"] == 3
    assert rs.zero_roots["algebraically_simple"]


def test_split_blocks_equal_the_unsplit_problem():
    for system in (preset("paper-sim1").system, paper_on("ring:5", 1.0), paper_on("ring:6", 2.0)):
        a = st.rightmost_roots(system, count=4)
        b = st.rightmost_roots(system, count=4, split=False)
        assert len(st.characteristic_blocks(system)) > 1
        for r1, r2 in zip(a.roots, b.roots, strict=False):
            assert abs(r1 - r2) < 1e-9
        assert a.zero_roots["count"] == b.zero_roots["count"] == 3
    # ring:5 has double adjacency eigenvalues: double roots, counted as multiplicity 2
    assert max(st.rightmost_roots(paper_on("ring:5", 1.0), count=4).multiplicity) == 2


def test_unequal_inertias_and_zero_roots_without_a_split():
    rng = np.random.default_rng(5)
    H = []
    for _ in range(4):
        A = rng.standard_normal((3, 3))
        H.append(A @ A.T + 5 * np.eye(3))
    system = System.build(named_topology("star:4"), inertia=H, k_v=2.0, k_P=3.0, P=np.diag([1.0, 2.0, 3.0]),
                          K_D=0.5, delay=0.7)
    assert len(st.characteristic_blocks(system)) == 1
    rs = st.rightmost_roots(system, order=20, count=3)
    assert rs.zero_roots["count"] == 3 and rs.zero_roots["algebraically_simple"]
    for r, c in zip(rs.roots, rs.collocation, strict=True):
        assert abs(r - c) < 1e-8
    # Delta(0) = k_P L x I3
    A = np.zeros((4, 4))
    A[system.network.src, system.network.dst] = 1
    L = np.diag(system.network.degrees.astype(float)) - A
    np.testing.assert_allclose(st.linearize(system)(0.0).real, 3.0 * np.kron(L, np.eye(3)), atol=1e-14)


def test_collocation_converges_geometrically(sim1):
    tab = st.convergence_table(sim1, orders=(3, 4, 6, 8, 12), reference_order=40)
    err = [r["collocation_error"] for r in tab["rows"]]
    assert err[0] > err[1] > err[2] > err[3] and err[4] < 1e-12
    assert all(r["refined_error"] < 1e-13 for r in tab["rows"][1:])


# ------------------------------------------------------------------ growth rates

def _linear_dde(qp, y0, h, t_end):
    """Classical RK4 by the method of steps for y' = A0 y + A1 y(t - T), constant history y0;
    delayed half-step values from the cubic Hermite interpolant of the stored steps."""
    A0, A1 = qp.first_order
    m = int(round(qp.delay / h))
    N = int(round(t_end / h))
    Y = np.empty((N + 1 + m, A0.shape[0]))
    F = np.zeros_like(Y)
    Y[: m + 1] = y0
    F[m] = A0 @ y0 + A1 @ y0
    for k in range(N):
        i = k + m
        yd0, yd1 = Y[i - m], Y[i - m + 1]
        ydh = 0.5 * (yd0 + yd1) + h * (F[i - m] - F[i - m + 1]) / 8.0
        y = Y[i]
        k1 = A0 @ y + A1 @ yd0
        k2 = A0 @ (y + 0.5 * h * k1) + A1 @ ydh
        k3 = A0 @ (y + 0.5 * h * k2) + A1 @ ydh
        k4 = A0 @ (y + h * k3) + A1 @ yd1
        Y[i + 1] = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        F[i + 1] = A0 @ Y[i + 1] + A1 @ Y[i + 1 - m]
    return np.arange(N + 1) * h, Y[m:]


@pytest.mark.parametrize("name", ["paper-sim1", "paper-sim2"])
def test_linear_dde_growth_rate_matches_the_spectral_abscissa(name):
    system = preset(name).system
    rs = st.rightmost_roots(system, count=2)
    y0 = np.concatenate([1e-4 * np.random.default_rng(1).standard_normal(3 * system.n), np.zeros(3 * system.n)])
    t, Y = _linear_dde(st.linearize(system), y0, 0.02, 50.0)
    n3 = 3 * system.n
    tt, p = st.modal_amplitude(system, rs.roots[0], t, Y[:, :n3].reshape(-1, system.n, 3),
                               Y[:, n3:].reshape(-1, system.n, 3))
    rate = st.growth_rate(tt, p, (5.0, 50.0))
    assert rate == pytest.approx(rs.abscissa, rel=1e-3)
    # the raw state grows (K_D = 0) or decays (Theorem 1) accordingly
    # the relative attitudes grow (K_D = 0) or decay (Theorem 1) accordingly
    X = Y[:, :n3].reshape(-1, system.n, 3)
    rel = np.linalg.norm(X - X[:, :1], axis=(1, 2))
    assert (rel[-1] > 10 * rel[0]) == (rs.abscissa > 0)
    assert (rel[-1] < 0.1 * rel[0]) == (rs.abscissa < 0)


def test_nonlinear_growth_rate_from_1e4_matches_the_spectral_abscissa(sim1, sim2):
    x0 = np.random.default_rng(2).standard_normal((6, 3))
    x0 *= 1e-4 / np.abs(x0).max()
    traj = simulate([sim1, sim2], np.stack([so3.exp(x0)] * 2), np.zeros((6, 3)), dt=0.01, t_end=30.0, sample_dt=0.01)
    for b, system in enumerate((sim1, sim2)):
        run = traj[b]
        rs = st.rightmost_roots(system, count=2)
        t, p = st.modal_amplitude(system, rs.roots[0], run.t, so3.log(run.R), run.w)
        rate = st.growth_rate(t, p, (5.0, 30.0))
        assert rate == pytest.approx(rs.abscissa, rel=1e-3), (b, rate, rs.abscissa)


# ------------------------------------------------------------------ c_min

def test_c_min_bisection_paper_tree_at_T1(sim1):
    for scaling, expected in (("degree", 3.0744112), ("uniform", 6.8938813)):
        r = st.c_min(sim1, scaling)
        assert r["c_min"] == pytest.approx(expected, abs=2e-6)
        assert r["bracket"][1] - r["bracket"][0] <= 2.0001e-6 and r["confirmed"] and r["interval"]
        lo = st.spectral_abscissa(st.system_with_scale(sim1, r["c_min"] - 1e-5, scaling))
        hi = st.spectral_abscissa(st.system_with_scale(sim1, r["c_min"] + 1e-5, scaling))
        assert lo > 0 > hi
        # the crossing root sits on the imaginary axis: Delta(i omega) is singular at c_min
        w = r["crossing_frequency"]
        qp = st.linearize(st.system_with_scale(sim1, r["c_min"], scaling))
        sv = np.linalg.svd(qp(1j * w), compute_uv=False)
        assert sv[-1] / sv[0] < 1e-9 and 1.0 < w < 1.5


def test_c_min_is_zero_when_k_d_zero_is_already_stable():
    r = st.c_min(paper_on("paper-tree", 0.5), "degree")
    assert r["c_min"] == 0.0 and np.isnan(r["crossing_frequency"])


# ------------------------------------------------------------------ CLI and bad input

def test_cli_json_fields_and_plot(tmp_path, capsys):
    js, svg = tmp_path / "st.json", tmp_path / "chart.svg"
    argv = ["stability", "--preset", "paper-sim1", "--delays", "1,0.5", "--json", str(js), "--plot", str(svg)]
    assert main(argv) == 0
    rec = json.loads(js.read_text())
    for key in ("spectral_abscissa", "rightmost_roots", "zero_roots", "c_min_degree_scaled", "c_min_uniform",
                "crossing_frequency", "chart", "schema_version", "scenario", "markers"):
        assert key in rec, key
    assert rec["spectral_abscissa"] == pytest.approx(0.0997220287, abs=1e-9) and not rec["locally_stable"]
    assert rec["zero_roots"]["count"] == 3
    assert rec["c_min_degree_scaled"] == pytest.approx(3.0744112, abs=2e-6)
    assert [r["delay"] for r in rec["chart"]] == [0.5, 1.0]
    assert rec["chart"][1]["ratio_degree_scaled"] == pytest.approx(20 / 3.0744112, rel=1e-6)
    assert rec["markers"] and all(m["agrees"] for m in rec["markers"] if m["decisive"])
    assert svg.read_text().startswith("<svg")
    assert "locally unstable" in capsys.readouterr().out


@pytest.mark.parametrize("argv, fragment", [
    (["--delays", "0,1"], "at least 0.001 s"),
    (["--delays", "a,1"], "not a number"),
    (["--delays", "1,,2"], "comma-separated"),
    (["--delays", "1,1"], "duplicate"),
    (["--delays", "inf"], "must be finite"),
    (["--delays", "1,25"], "supported range"),
    (["--plot", "chart.png"], "must end in .svg"),
    (["--json", "/nonexistent-dir/x.json"], "does not exist"),
], ids=["zero-delay", "not-a-number", "empty-item", "duplicate", "inf", "too-long", "plot-suffix", "json-dir"])
def test_cli_bad_input_is_one_line_exit_2(argv, fragment, capsys):
    assert main(["stability", "--preset", "paper-sim2", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err


def test_cli_needs_a_scenario():
    assert main(["stability", "--delays", "1"]) == 2


@pytest.mark.parametrize("call, exc", [
    (lambda s: st.system_with_scale(s, -1.0, "degree"), ConfigError),
    (lambda s: st.system_with_scale(s, float("nan"), "degree"), ConfigError),
    (lambda s: st.system_with_scale(s, 1.0, "sideways"), ConfigError),
    (lambda s: st.c_min(s, "sideways"), ConfigError),
    (lambda _: st.linearize("not a system"), ConfigError),
    (lambda _: st.cheb(0), ConfigError),
    (lambda s: st.modal_amplitude(s, 0.1, np.arange(10) * 0.3, np.zeros((10, 6, 3)), np.zeros((10, 6, 3))),
     ConfigError),
    (lambda _: st.growth_rate(np.arange(3.0), np.ones(3), (10.0, 20.0)), ConfigError),
    (lambda _: cs.replay_linear_case({"kind": "stability.linear"}), ConfigError),
    (lambda s: st.variant(s, K_D=-np.ones((6, 3, 3)) * np.eye(3)), NotSPDError),
    (lambda s: st.variant(s, K_D=np.zeros((5, 3, 3))), ConfigError),
    (lambda s: st.variant(s, delay=0.0), ConfigError),
], ids=["negative-c", "nan-c", "bad-scaling", "c-min-bad-scaling", "not-a-system", "cheb-order",
        "spacing-not-dividing-delay", "empty-window", "case-missing-fields", "variant-negative-K_D",
        "variant-K_D-shape", "variant-zero-delay"])
def test_bad_input_raises_a_named_error(call, exc, sim1):
    with pytest.raises(exc) as info:
        call(sim1)
    assert isinstance(info.value, AttsyncError)


def test_replay_reproduces_a_saved_case(sim1, tmp_path):
    case = cs.linear_case(sim1, claim="test")
    out = cs.replay_linear_case(json.loads(json.dumps(case)))
    assert out["spectral_abscissa"] == pytest.approx(0.0997220287, abs=1e-9) and not out["locally_stable"]
    path = tmp_path / "case.json"
    path.write_text(json.dumps(case))
    assert main(["replay", str(path)]) == 0


# ------------------------------------------------------------------ claims and mutants

@pytest.mark.xdist_group("quick")
def test_claims_on_the_quick_budget(quick_report):
    res = {r["claim"]: r for r in quick_report["ledger"]["claims"]}
    assert res["stability.theorem1_sufficient_local"]["verdict"] == "holds-on-samples"
    assert res["stability.theorem1_sufficient_local"]["worst_margin"] > 0
    assert res["stability.kd0_destabilizes"]["verdict"] == "proved"
    con = res["stability.conservatism"]
    assert con["verdict"] == "holds-on-samples"
    tree = {r["delay"]: r for r in con["details"]["table"] if r["network"] == "paper-tree"}
    assert tree[1.0]["c_min"] == pytest.approx(3.0744112, abs=2e-6)
    assert tree[1.0]["ratio"] == pytest.approx(6.5053, abs=1e-3)


def _run_mutant(claim, name, mutant_run):
    mutant = next(m for m in claim.mutants if m.name == name)
    res = mutant_run(claim, mutant)   # the session's run (tests/test_claim_specs.py checks the same verdict)
    assert res.verdict in mutant.expect, (name, res.verdict, res.message)
    return res


@pytest.mark.xdist_group("quick")
def test_mutant_wrong_sign_on_the_delayed_coupling_changes_the_verdicts(mutant_run):
    """x_j(t-T) entering with the wrong sign (the specs' mutant): no zero roots, other roots; the claims notice."""
    model = cs.LinearModel(delayed_sign=-1.0)
    # on a bipartite graph (every tree, ring:6) the flip is a similarity (x_i -> -x_i on one side):
    # same roots, so the spectrum alone cannot see it there; ring:5 loses its zero roots
    assert model.roots(paper_on("ring:6", 1.0), count=2).zero_roots["count"] == 3
    assert model.roots(paper_on("ring:5", 1.0), count=2).zero_roots["count"] == 0
    res = _run_mutant(cs.SUFFICIENT_LOCAL, "delayed coupling with the wrong sign", mutant_run)
    assert res.verdict == "inconclusive" and "zero roots" in res.message
    kd0 = _run_mutant(cs.KD0, "delayed coupling with the wrong sign", mutant_run)
    assert kd0.verdict == "inconclusive" and not kd0.details["nonlinear_rate_agrees"]


def test_mutant_linear_dde_with_wrong_root_fails_the_growth_rate(sim1):
    """The modal growth rate is not a tautology: a wrong root does not reproduce its own real part."""
    rs = st.rightmost_roots(sim1, count=2)
    wrong = rs.roots[0] + 0.01
    y0 = np.concatenate([1e-4 * np.random.default_rng(1).standard_normal(18), np.zeros(18)])
    t, Y = _linear_dde(st.linearize(sim1), y0, 0.02, 50.0)
    tt, p = st.modal_amplitude(sim1, wrong, t, Y[:, :18].reshape(-1, 6, 3), Y[:, 18:].reshape(-1, 6, 3))
    rate = st.growth_rate(tt, p, (5.0, 50.0))
    assert abs(rate - wrong.real) > 1e-3 * abs(wrong.real)


@pytest.mark.xdist_group("quick")
def test_mutant_negative_damping_is_reported_violated_with_a_replayable_case(mutant_run):
    """M1 -> -M1 (damping with the wrong sign, the spec's mutant): Theorem 1's rule no longer stabilizes the
    (mutant) linear model, and the claim must say `violated` with a case that replays to the same positive
    abscissa (the case names the mutant model)."""
    res = _run_mutant(cs.SUFFICIENT_LOCAL, "damping with the wrong sign", mutant_run)
    assert res.verdict == "violated" and res.worst_margin < 0
    case = res.counterexample
    assert case["kind"] == "stability.linear" and case["linear_model"] == {"delayed_sign": 1.0, "damping_sign": -1.0}
    out = cs.replay_linear_case(json.loads(json.dumps(case)))
    assert out["spectral_abscissa"] > 10 * out["error_estimate"] and not out["locally_stable"]
    assert out["abscissa_order_plus_16"] == pytest.approx(out["spectral_abscissa"], rel=1e-8)


@pytest.mark.xdist_group("quick")
def test_section_schema_at_the_quick_level(quick_report):
    from attsync_verify.ledger.sections import stability as sec

    assert sec.ORDER == 50 and sec.SECTION_ID == "stability"
    row = next(s for s in quick_report["sections"] if s["id"] == "stability")
    assert row["status"] == "ok", row["error"]
    d = row["content"]
    json.dumps(d, allow_nan=False)
    heat = [f for f in d["figures"] if f["kind"] == "heatmap"]
    assert len(heat) == 3
    for f in heat:
        assert len(f["z"]) == len(f["y"]) and all(len(r) == len(f["x"]) for r in f["z"])
        assert f["overlays"][0]["label"].startswith("Theorem 1")
    ratio = d["tables"][0]
    tree_T1 = [r for r in ratio["rows"] if r[0] == "paper-tree" and r[1] == 1.0][0]
    assert tree_T1[3] == pytest.approx(3.074411, abs=1e-6) and tree_T1[5] == pytest.approx(6.505, abs=1e-3)
    assert {v["claim"] for v in d["verdicts"]} == {c.id for c in cs.CLAIMS}


@pytest.mark.thorough
@pytest.mark.parametrize("delay", [8.0, 16.0])
def test_rightmost_roots_converged_at_long_delays(delay):
    system = paper_on("paper-tree", delay)
    a = st.rightmost_roots(system, count=4)
    b = st.rightmost_roots(system, order=2 * a.order + 8, count=4)
    for r1, r2 in zip(a.roots, b.roots, strict=False):
        assert abs(r1 - r2) < 1e-10


@pytest.mark.thorough
@pytest.mark.parametrize("topo", ["ring:5", "ring:6"])
def test_ring_markers_agree_with_the_linear_prediction(topo):
    from attsync_verify.ledger.evidence import gather, registry

    marks = gather(["stability_markers"], Budget(level="thorough"), registry())["stability_markers"].markers[topo]
    assert marks and all(m["agrees"] for m in marks if m["decisive"])
