"""The link recommendation on rings (issue 23): dissections with the fewest chords, the face rule from the
shortest ring with a stable twisted state, and the ring:12 case of the issue (T = 2 s, k_v 4, k_P 15, rule K_D):
four links after which the old twisted states are no equilibria and every start, rerun, synchronizes."""

import math

import numpy as np
import pytest

from attsync_verify.analysis.equilibria import twisted_state
from attsync_verify.analysis.equilibrium_stability import equilibrium_spectrum
from attsync_verify.analysis.theorem2 import DEFAULT_CRITERIA, sync_report
from attsync_verify.core import so3
from attsync_verify.core.network import network_from
from attsync_verify.core.system import System
from attsync_verify.ledger.evidence.scenario_changes import (
    all_dissections,
    dissection,
    dissections,
    face_limit,
    link_recommendation,
    twisted_residual,
)
from attsync_verify.sim.simulate import simulate

E_Z = np.array([0.0, 0.0, 1.0])


def _faces(poly: list[int], chords: set[tuple[int, int]]) -> list[list[int]]:
    """The faces of the polygon ``poly`` (nodes in order) cut by non-crossing ``chords``: split at any chord
    joining two non-adjacent nodes of ``poly``, recursively."""
    m = len(poly)
    for a in range(m):
        for b in range(a + 2, m):
            if (a, b) == (0, m - 1):
                continue
            if tuple(sorted((poly[a], poly[b]))) in chords:
                return _faces(poly[a:b + 1], chords) + _faces(poly[b:] + poly[:a + 1], chords)
    return [poly]


def _crossing(c1: tuple[int, int], c2: tuple[int, int]) -> bool:
    (a, b), (c, d) = c1, c2
    return a < c < b < d or c < a < d < b


@pytest.mark.parametrize("max_face", [3, 4, 5, 6])
def test_a_dissection_has_the_fewest_chords_and_no_face_too_long(max_face):
    """Every n-gon up to 20 nodes: non-crossing chords, every face at most max_face nodes, and Euler's count
    ceil((n - L) / (L - 2)); removing any chord leaves a face too long (the mutant: one chord fewer fails)."""
    for n in range(max_face + 1, 21):
        ch = dissection(n, max_face)
        assert len(ch) == math.ceil((n - max_face) / (max_face - 2)), (n, max_face)
        assert not any(_crossing(x, y) for x in ch for y in ch if x < y)
        faces = _faces(list(range(n)), set(ch))
        assert len(faces) == len(ch) + 1 and max(map(len, faces)) <= max_face
        for drop in ch:
            assert max(map(len, _faces(list(range(n)), set(ch) - {drop}))) > max_face
    assert dissection(max_face, max_face) == []


def test_all_dissections_are_the_known_counts_least_distance_first():
    """Triangulations of an n-gon are Catalan C_{n-2}; quadrangulations of a (2m+2)-gon C(3m, m)/(2m+1);
    pentagulations of a (3m+2)-gon C(4m, m)/(3m+1): independent formulas for the enumeration."""
    for n in range(4, 11):
        assert len(all_dissections(n, 3)) == math.comb(2 * (n - 2), n - 2) // (n - 1)
    for m in range(1, 6):
        assert len(all_dissections(2 * m + 2, 4)) == math.comb(3 * m, m) // (2 * m + 1)
    for m in range(1, 4):
        assert len(all_dissections(3 * m + 2, 5)) == math.comb(4 * m, m) // (3 * m + 1)
    sets = all_dissections(12, 4)
    dist = [sum(min(j - i, 12 - (j - i)) for i, j in ch) for ch in sets]
    assert dist == sorted(dist) and sets[0] == tuple(dissection(12, 4))
    assert all(len(ch) == 4 for ch in sets)
    # on a ring in another labelling the pairs are its nodes
    order = [3, 0, 7, 1, 5, 2, 6, 4]
    for ch in dissections(order, 4):
        pos = {v: k for k, v in enumerate(order)}
        back = {tuple(sorted((pos[i], pos[j]))) for i, j in ch}
        assert max(map(len, _faces(list(range(8)), back))) <= 4


@pytest.fixture(scope="module")
def ring12():
    """ring:12 at T = 2 s, k_v 4, k_P 15, P 5, K_D = T k_P |N_i| I = 60 I, the paper's inertia (the issue)."""
    from attsync_verify.core.network import named_topology
    from attsync_verify.core.system import PAPER_INERTIA

    s = System.build(named_topology("ring:12"), inertia=PAPER_INERTIA, k_v=4.0, k_P=15.0, P=5.0, K_D="theorem1",
                     delay=2.0)
    return s, float(s.gains.K_D[0][0, 0]) / 2.0


def test_the_face_rule_comes_from_the_shortest_ring_with_a_stable_twisted_state(ring12):
    """ring:3's twisted state is unstable, ring:4's has negative non-zero roots but 4q nodes (the linearization does
    not decide; cyclic.ring4_twisted_unstable), ring:5's q = 1 is stable: faces of at most 4 nodes."""
    s, c = ring12
    f = face_limit(s, list(range(12)), shape="degree", c=c)
    rows = {(m, q): a for m, q, a in f.abscissas}
    assert rows[(3, 1)] > 0 and rows[(4, 1)] < 0 and rows[(5, 1)] < 0
    assert f.stable_ring == 5 and f.max_face == 4
    assert set(rows) == {(3, 1), (4, 1), (5, 1), (5, 2)}  # the scan stops at the first stable ring


def test_a_square_inside_ring12_keeps_a_stable_twisted_state_so_it_is_not_enough(ring12):
    """The mutant of the screen: the symmetric square 1-4-7-10 has the fewest chords, but every twisted state stays
    an equilibrium (the chords across three edges cancel) and q = 1 stays locally stable on the new graph."""
    s, _c = ring12
    edges = [tuple(e) for e in s.network.edge_labels()] + [(1, 4), (4, 7), (7, 10), (1, 10)]
    sq = System.build(network_from(edges, n=12), inertia=s.inertia, k_v=4.0, k_P=15.0, P=5.0, K_D=s.gains.K_D,
                      delay=2.0)
    R = twisted_state(12, 1, E_Z)
    assert twisted_residual(sq.network, R) < 1e-12
    assert equilibrium_spectrum(sq, R, count=6, tol=1e-6)["verdict"] == "stable"
    assert [(0, 3), (0, 9), (3, 6), (6, 9)] in dissections(list(range(12)), 4)


def test_ring12_gets_four_links_that_a_rerun_confirms(ring12):
    """The issue's ring:12: starts near the stable twisted states q = 1 and 2 (and the identity-near initial
    condition). The first dissection tried that breaks every twisted state works: 4 links (Euler's fewest for
    faces of 4 nodes), synchronization stays locally stable, and a rerun on an independently built graph at half
    the step synchronizes every start."""
    s, c = ring12
    rng = np.random.default_rng(1)
    tw = {q: twisted_state(12, q, E_Z) for q in range(1, 6)}

    def near(R):
        return np.einsum("nij,njk->nik", R, so3.exp(0.05 * rng.normal(size=(12, 3))))

    R0 = np.stack([near(np.broadcast_to(np.eye(3), (12, 3, 3))), near(tw[1]), near(tw[2])])
    w0 = np.zeros((3, 12, 3))
    f = face_limit(s, list(range(12)), shape="degree", c=c)
    trials = link_recommendation(s, R0, w0, history="rest", dt=0.01, t_end=120.0, order=list(range(12)), twisted=tw,
                                 K_D_degree_c=c, faces=f)
    t = trials[-1]
    assert t.works and t.method == "dissection" and len(t.links) == 4 and t.synchronized == t.starts == 2
    assert t.abscissa < 0 and not t.still_equilibria and all(r > 1e-6 for _, r in t.twisted_residuals)
    # the rerun, independently: the graph built from the recommended labels, K_D = c |N_i| I, dt halved
    edges = [tuple(e) for e in s.network.edge_labels()] + list(t.links)
    net = network_from(edges, n=12)
    new = System.build(net, inertia=s.inertia, k_v=4.0, k_P=15.0, P=5.0,
                       K_D=(c * net.degrees.astype(float))[:, None, None] * np.eye(3), delay=2.0)
    traj = simulate([new] * 2, R0[1:], w0[1:], history=["rest"] * 2, dt=0.005, t_end=2 * 120.0, sample_dt=0.5)
    for b in range(2):
        rep = sync_report(traj.t, traj.R[b], traj.w[b], net, criteria=DEFAULT_CRITERIA, status=str(traj.status[b]))
        assert rep["synchronized"], rep
    # and on the old ring those starts do not synchronize: they stay at the twisted states
    old = simulate([s] * 2, R0[1:], w0[1:], history=["rest"] * 2, dt=0.01, t_end=120.0, sample_dt=0.5)
    for b in range(2):
        rep = sync_report(old.t, old.R[b], old.w[b], s.network, criteria=DEFAULT_CRITERIA, status=str(old.status[b]))
        assert not rep["synchronized"]


RING12 = """\
name = "ring12"
[network]
topology = "ring:12"
[gains]
k_v = 4
k_P = 15
K_D = "theorem1"
[delay]
T = 2.0
"""


@pytest.mark.thorough
def test_the_ring12_verdict_box_of_the_issue(tmp_path):
    """Issue 23's done-when, end to end (`report --scenario`, default level, 16 random starts, about 45 s of CPU):
    the box shows the random-start share with its interval, the decay rate, the settling time, the delay-margin
    line, the stable twisted state, and a link recommendation that the rerun confirms."""
    import contextlib
    import io
    import json

    from attsync_verify.cli import main
    from attsync_verify.ledger.verdict_box import VerdictBox

    f = tmp_path / "ring12.toml"
    f.write_text(RING12)
    with contextlib.redirect_stdout(io.StringIO()):
        main(["report", "--scenario", str(f), "--out", str(tmp_path / "out")])
    doc = json.loads((tmp_path / "out" / "report.json").read_text())
    values = doc["sections"][0]["content"]["values"]
    box = VerdictBox.from_dict(values["verdict"])
    assert "random starts" in box.item("synchronized").text and "Wilson 95%" in box.item("synchronized").text
    local = box.item("locally-stable").text
    assert "decay rate" in local and "settles to 2%" in local
    assert box.item("delay-margin").text
    twisted = box.item("no-stable-unsynchronized")
    assert twisted.tone == "fails" and "twisted q = 1" in twisted.text
    link = values["changes"]["link"]
    assert link is not None and link["works"] and link["method"] == "dissection" and len(link["links"]) == 4
    assert link["synchronized"] == link["starts"] == 16 and link["initial_synchronized"]
    assert "add link(s)" in box.item("what-to-change").text and "16 of 16" in box.item("what-to-change").text
