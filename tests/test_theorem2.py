"""Theorem 2's assumption margin, the synchronization verdict and the settled-equilibrium detector."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attsync_verify.analysis.theorem2 import (
    AssumptionReport,
    SyncCriteria,
    SyncReport,
    analyse_arrays,
    analyse_run,
    assess_assumption,
    assumption_report,
    pair_margins,
    pair_margins_eig,
    residual24,
    sync_report,
)
from attsync_verify.cli import main
from attsync_verify.core import so3
from attsync_verify.core.metrics import sync_error
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import PAPER_INERTIA, System
from attsync_verify.errors import ConfigError, ShapeError
from attsync_verify.sim.simulate import simulate


def twisted(n: int, q: int = 1, axis=(0.0, 0.0, 1.0)) -> np.ndarray:
    k = np.arange(n)
    return so3.exp(np.outer(2 * np.pi * q * k / n, np.asarray(axis)))


@pytest.mark.parametrize("kind", ["haar", "near-identity", "near-pi", "right-angle"])
def test_closed_form_margin_matches_eigvalsh(kind):
    rng = np.random.default_rng(7)
    if kind == "haar":
        R = so3.random_rotations(rng, (5, 6))
    else:
        angle = {"near-identity": 1e-7, "near-pi": np.pi - 1e-7, "right-angle": np.pi / 2}[kind]
        base = so3.random_rotations(rng, (5, 1))
        ax = rng.normal(size=(5, 6, 3))
        ax /= np.linalg.norm(ax, axis=-1, keepdims=True)
        R = base @ so3.exp(ax * angle / 2 * np.array([1, -1, 1, -1, 1, -1])[:, None])
    M, E = pair_margins(R), pair_margins_eig(R)
    assert M.shape == (5, 6, 6)
    np.testing.assert_allclose(M, E, atol=1e-12)
    # and equals 2 cos(theta_il) of the relative rotation
    Q = np.swapaxes(R[:, None], -1, -2) @ R[:, :, None]
    np.testing.assert_allclose(M, 2 * np.cos(so3.angle(Q)), atol=1e-12)


def test_all_pairs_not_only_edges():
    """Twisted ring:5: every EDGE is at 72 deg (2 cos 72 > 0) but bodies two apart are at 144 deg.
    A margin over edges only (a mutant) would call the assumption satisfied."""
    R = twisted(5)
    net = named_topology("ring:5")
    rep = assumption_report(np.array([0.0, 1.0]), np.stack([R, R]))
    assert not rep["held_throughout"] and rep["holds"] == "never"
    assert rep["min_margin"] == pytest.approx(2 * np.cos(np.radians(144.0)), abs=1e-12)
    assert abs(rep["worst_pair"][0] - rep["worst_pair"][1]) in (2, 3)
    edges_only = pair_margins(R)[net.edges[:, 0], net.edges[:, 1]].min()  # the mutant
    assert edges_only == pytest.approx(2 * np.cos(np.radians(72.0)))
    assert edges_only > 0


def _ramp(angles_deg):
    """Two bodies whose relative angle follows ``angles_deg`` over t = 0, 1, 2, ..."""
    a = np.radians(np.asarray(angles_deg, dtype=float))
    R1 = so3.exp(np.outer(a, [0.0, 0.0, 1.0]))
    R = np.stack([np.broadcast_to(np.eye(3), R1.shape), R1], axis=1)
    return np.arange(a.size, dtype=float), R


@pytest.mark.parametrize("angles, holds, first, duration", [
    ([10, 30, 60, 80], "always", None, 0.0),
    ([120, 100, 60, 10], "eventually", 0.0, 2.0),
    ([10, 100, 120, 170], "fails-at-end", 1.0, 2.0),
    ([100, 120, 150, 179], "never", 0.0, 3.0),
])
def test_assumption_report_timing(angles, holds, first, duration):
    t, R = _ramp(angles)
    rep = assumption_report(t, R)
    assert rep["holds"] == holds
    assert rep["first_failure_time"] == first
    assert rep["failure_duration"] == pytest.approx(duration)
    assert rep["worst_pair"] == [1, 2]
    assert rep["worst_angle_deg"] == pytest.approx(max(angles), abs=1e-6)


def test_angle_pi_is_not_synchronized():
    """skew_vee vanishes at pi: sync_error ~ 0 while the edge angle is 180 deg (an equilibrium)."""
    net = named_topology("path:2")
    R = np.stack([np.eye(3), so3.exp(np.array([np.pi, 0.0, 0.0]))])
    t = np.arange(11.0)
    Rs = np.broadcast_to(R, (11, 2, 3, 3))
    w = np.zeros((11, 2, 3))
    assert sync_error(R, net) < 1e-12
    rep = sync_report(t, Rs, w, net, criteria=SyncCriteria(window=5.0))
    assert not rep["synchronized"]
    assert rep["settled_unsynchronized"] and rep["state"] == "equilibrium"
    assert rep["edge_angles_deg_final"][0] == pytest.approx(180.0)


def test_typed_reports_and_their_dict_form_agree():
    """The typed results (read by field) and the dict API (assumption_report, sync_report, analyse_arrays) carry
    the same values, with the same keys in the same order as before the typed form existed."""
    net = named_topology("ring:5")
    t, R = np.arange(3.0), np.stack([twisted(5)] * 3)
    w = np.zeros((3, 5, 3))
    a = assess_assumption(t, R)
    assert isinstance(a, AssumptionReport) and a.worst_pair is not None and a.holds == "never"
    d = assumption_report(t, R)
    assert list(d) == ["min_margin", "worst_pair", "worst_time", "worst_angle_deg", "held_throughout",
                       "first_failure_time", "last_failure_time", "failure_duration", "margin_final", "holds",
                       "samples"]
    assert d == a.as_dict() and d["worst_pair"] == list(a.worst_pair)
    run = analyse_run(t, R, w, net, criteria=SyncCriteria(window=1.0))
    assert isinstance(run.sync, SyncReport) and run.sync.state == "equilibrium"
    sd = sync_report(t, R, w, net, criteria=SyncCriteria(window=1.0))
    assert list(sd)[:2] == ["edges", "definition"] and sd == run.sync.as_dict()
    assert sd["edges"] == net.edge_labels() and len(sd["edge_angles_deg_final"]) == net.n_edges
    assert analyse_arrays(t, R, w, net, criteria=SyncCriteria(window=1.0)) == run.as_dict()
    empty = assess_assumption(np.arange(2.0), np.full((2, 3, 3, 3), np.nan))
    assert empty.samples == 0 and empty.min_margin is None and not empty.held_throughout


def test_residual24():
    net = named_topology("ring:6")
    assert residual24(twisted(6), net) < 1e-14
    assert residual24(so3.random_rotations(1, (6,)), net) > 1e-3


def test_twisted_ring_settles_unsynchronized():
    net = named_topology("ring:5")
    system = System.build(net, inertia=PAPER_INERTIA, k_v=5, k_P=20, P=5, K_D="theorem1", delay=1.0)
    R0 = twisted(5) @ so3.exp(0.1 * np.random.default_rng(3).normal(size=(5, 3)))
    tr = simulate(system, R0, np.zeros((5, 3)), dt=0.05, t_end=60.0, sample_dt=0.25)
    rep = sync_report(tr.t, tr.R, tr.w, net)
    assert rep["state"] == "equilibrium"
    np.testing.assert_allclose(rep["edge_angles_deg_final"], 72.0, atol=1e-2)
    assert rep["residual24"] < 1e-3
    assert rep["max_omega"] < 1e-3  # at rest: a verdict on velocities alone would call it synchronized


def test_bad_input():
    with pytest.raises(ShapeError):
        pair_margins(np.zeros((4, 3)))
    with pytest.raises(ConfigError, match="eps_angle_deg"):
        SyncCriteria(eps_angle_deg=-1.0)
    with pytest.raises(ConfigError, match="window"):
        SyncCriteria(window=float("nan"))


def test_simulate_json_has_theorem2(tmp_path):
    out = tmp_path / "s.json"
    assert main(["simulate", "--preset", "paper-sim2", "--t-end", "20", "--dt", "0.05", "--json", str(out)]) == 0
    t2 = json.loads(out.read_text())["theorem2"]
    for key in ("assumption_min_margin", "worst_pair", "assumption_held_throughout", "first_failure_time",
                "synchronized", "settled_unsynchronized", "edge_angles_deg_final"):
        assert key in t2
    assert len(t2["edge_angles_deg_final"]) == 5
    assert t2["assumption_held_throughout"] is False  # the paper presets start at up to 120 deg apart


def test_theorem2_row_is_random_per_graph_and_says_its_distribution():
    from attsync_verify.ledger.budget import Budget
    from attsync_verify.ledger.checks import theorem2 as T2
    from attsync_verify.ledger.evidence.searches import SEARCHES, bounded_search
    assert SEARCHES["assumption"].sizes["default"][0] >= 160      # ~70% keep the assumption: N >= 100 held
    budget = Budget(samples=10, seed=0, level="quick")
    search = bounded_search("assumption", budget)
    r = T2.check_theorem2(budget, search_assumption=search)
    assert r.verdict == "holds-on-samples"
    d = r.details
    assert d["sampling_kind"] == "mixed" and sum(f["N"] for f in d["families"]) == r.samples
    assert all(f["kind"] == "random" and f["N"] > 0 for f in d["families"])
    assert {f["family"] for f in d["families"]} <= set(SEARCHES["assumption"].graphs)
    assert "i.i.d." in d["space"] and "conditioned" in d["space"]
    assert T2.check_theorem2(budget, search_assumption=search, sync_tolerance_deg=0.0).verdict == "inconclusive"
