"""A guarantee rests on enclosures only (issue 20, item 1): the history's delay integrals of W(0).

The case that was certified falsely: a history exactly consistent with (1) in which body 2 makes whole
turns about e_z inside a window shorter than the quadrature's node spacing. Simpson sees w = 0 at every
node, so its estimate is J = 0; the true J_2 is about 1.2e6. Such a start must not be certified: a
callable without a declared bound gives an estimate, and an estimate never makes `certified` true.
"""

from __future__ import annotations

import numpy as np
import pytest

from attsync_verify.analysis import certificates as ac
from attsync_verify.analysis.histories import HistoryBound, SampledHistory
from attsync_verify.analysis.history_integrals import ESTIMATE_ONLY, history_integrals
from attsync_verify.core import so3
from attsync_verify.errors import ConfigError
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate


def spiky_history(R0, *, body=1, start=-1.0 + 37.4 / 128, width=7.8e-4, turns=4):
    """Body ``body`` turns ``turns`` times about e_z inside [start, start + width] (speed c sin^2), at rest
    otherwise; exactly consistent with (1): R_j(s) = R_j(0) exp(theta(s) e_z), theta(s) = -int_s^0 w."""
    c = 4.0 * np.pi * turns / width                        # int c sin^2 = c width / 2 = 2 pi turns

    def theta(s):                                          # -(turn still to come after s)
        if s <= start:
            return -2.0 * np.pi * turns
        if s >= start + width:
            return 0.0
        x = (s - start) / width
        done = c * width * (x / 2.0 - np.sin(2.0 * np.pi * x) / (4.0 * np.pi))
        return done - 2.0 * np.pi * turns

    def speed(s):
        return c * np.sin(np.pi * (s - start) / width) ** 2 if start < s < start + width else 0.0

    def history(s):
        R = R0.copy()
        w = np.zeros((R0.shape[0], 3))
        R[body] = R0[body] @ so3.exp(np.array([0.0, 0.0, theta(s)]))
        w[body, 2] = speed(s)
        return R, w

    history.c = c
    history.J = c * c * width * 3.0 / 8.0                 # int c^2 sin^4 over the window
    return history


def small_start():
    sc = preset("paper-sim2")
    return sc, so3.exp(0.1 * so3.log(sc.R0))


def test_the_spiky_history_of_the_referee_is_not_certified():
    sc, R0 = small_start()
    h = spiky_history(R0)
    hi = history_integrals(h, R0, np.zeros((6, 3)), 1.0)
    assert hi.J[1] == 0.0 and h.J > 1e6          # Simpson saw nothing: the estimate is 0, the truth 1.2e6
    assert not hi.enclosure and hi.missing == ESTIMATE_ONLY
    c = ac.certify(sc.system, R0, np.zeros((6, 3)), h)
    assert not c.certified and not any(e.certified for e in c.entries)
    assert all(e.angle_bound_deg is None for e in c.entries)
    assert "quadrature estimate" in c.reason and "HistoryBound" in c.reason
    d = c.as_dict()
    assert d["W0_terms"]["enclosure"] is False and d["W0_terms"]["W0_upper"] is None


@pytest.mark.parametrize("start", [-1.0 + 0.4 / 64, -1.0 + 37.4 / 128, -0.5 + 1e-4, -3.1e-3, -1.0 + 900.5 / 4096])
@pytest.mark.parametrize("width", [7.8e-4, 1e-5])
@pytest.mark.parametrize("turns", [1, 4])
def test_spike_variants_are_never_certified(start, width, turns):
    sc, R0 = small_start()
    h = spiky_history(R0, start=start, width=width, turns=turns)
    c = ac.certify(sc.system, R0, np.zeros((6, 3)), h)
    assert not c.certified


def test_an_honest_declared_bound_encloses_the_spike_and_refuses_it():
    sc, R0 = small_start()
    h = spiky_history(R0)
    for bound in (HistoryBound(sup=h.c), HistoryBound(lipschitz=h.c * np.pi / 7.8e-4)):
        Wi = ac.initial_W(sc.system, R0, np.zeros((6, 3)), h, history_bound=bound)
        assert Wi.enclosed
        # the bound really bounds the true W(0): J_2 >= 1.2e6 enters with k_v/2 |N_2| = 5 (3 neighbours: 7.5)
        true_W0 = Wi.W0 + 0.5 * sc.system.gains.k_v * sc.system.network.degrees[1] * h.J
        assert Wi.W0_upper >= true_W0
        assert not ac.certify(sc.system, R0, np.zeros((6, 3)), h, history_bound=bound).certified


def test_a_declared_bound_is_checked_where_the_history_is_evaluated():
    sc, R0 = small_start()
    w = np.zeros((6, 3))
    w[0, 2] = 0.5
    moving = lambda s: (R0 @ so3.exp(s * w), w)   # noqa: E731  constant velocity, consistent with (1)
    with pytest.raises(ConfigError, match="declared bound sup"):
        ac.initial_W(sc.system, R0, w, moving, history_bound=HistoryBound(sup=0.25))
    jump = lambda s: (R0, np.where(s > -0.5, 1.0, 0.0) * np.ones((6, 3)))  # noqa: E731
    with pytest.raises(ConfigError, match="Lipschitz"):
        history_integrals(jump, R0, np.ones((6, 3)), 1.0, bound=HistoryBound(lipschitz=1.0))
    ok = ac.initial_W(sc.system, R0, w, moving, history_bound=HistoryBound(sup=0.5))
    exact = ac.initial_W(sc.system, R0, w, "constant-velocity")
    assert ok.enclosed and ok.W0_upper >= exact.W0 and ok.W0 == pytest.approx(exact.W0, rel=1e-9)


def test_the_declared_lipschitz_bound_converges_to_the_truth():
    sc, R0 = small_start()
    a = np.array([0.0, 0.0, 1.0])

    def ramp(s):   # w = (1 + s) e_z on body 1: |w|' = 1, J = 1/3, Q = 1/4
        w = np.zeros((6, 3))
        w[0] = (1.0 + s) * a
        R = R0.copy()
        R[0] = R0[0] @ so3.exp(-(0.5 - 0.5 * (1.0 + s) ** 2) * a)   # theta(s) = -int_s^0 (1 + r) dr
        return R, w

    gaps = []
    for N in (256, 1024):    # the Lipschitz bound is first order: the gap shrinks like the node spacing
        hi = history_integrals(ramp, R0, ramp(0.0)[1], 1.0, bound=HistoryBound(lipschitz=1.0), max_intervals=N)
        assert hi.enclosure and hi.intervals == N and hi.J_upper[0] >= 1.0 / 3.0 and hi.Q_upper[0] >= 0.25
        gaps.append(hi.J_upper[0] - 1.0 / 3.0)
    assert gaps[1] < 1.0 / 1024 and gaps[0] / gaps[1] == pytest.approx(4.0, rel=0.05)


def test_a_sampled_history_is_exact_consistent_and_the_run_uses_the_same_function():
    sc, R0 = small_start()
    rng = np.random.default_rng(0)
    w = 0.2 * rng.normal(size=(8, 6, 3))                    # 8 samples on [-1, 0], held
    h = SampledHistory(R0, w, 1.0)
    J, Q = h.integrals()
    assert J == pytest.approx(np.sum(w * w, axis=-1).sum(axis=0) / 8)
    # consistent with (1): each step is exactly exp of the held velocity, and R(0) = R0
    for k in range(8):
        step = np.swapaxes(h.R_nodes[k], -1, -2) @ h.R_nodes[k + 1]
        np.testing.assert_allclose(so3.log(step), w[k] / 8, atol=1e-12)
    np.testing.assert_allclose(h.R_nodes[-1], R0, atol=0)
    desc = h.description()
    Wi = ac.initial_W(sc.system, R0, w[-1], desc)
    assert Wi.enclosed and Wi.integrals.method == "samples (exact sums)" and Wi.consistent
    assert Wi.W0 == pytest.approx(ac.initial_W(sc.system, R0, w[-1], h).W0)
    # the simulation runs this very function on [-T, 0]
    tr = simulate(sc.system, R0, w[-1], history=h, dt=1 / 16, t_end=0.5, sample_dt=0.0625)
    assert str(tr.status) == "ok"
    R_at, w_at = h(-0.3)
    assert np.allclose(w_at, w[int((1 - 0.3) * 8)])


def test_a_sampled_history_of_the_spike_is_refused_by_its_exact_integral():
    sc, R0 = small_start()
    h = spiky_history(R0, start=-0.5, width=1e-3, turns=1)
    K = 8000                                                   # samples every 1.25e-4 s: the spike is seen
    s = -1.0 + (np.arange(K) + 0.5) / K
    w = np.stack([h(x)[1] for x in s])
    c = ac.certify(sc.system, R0, np.zeros((6, 3)), {"type": "samples", "w": w.tolist()})
    assert c.W.enclosed and not c.certified and c.W.delay_term > 1e3


def test_bad_samples_are_config_errors():
    sc, R0 = small_start()
    with pytest.raises(Exception, match="shape"):
        SampledHistory(R0, np.zeros((4, 5, 3)), 1.0)
    with pytest.raises(ConfigError, match="finite"):
        SampledHistory(R0, np.full((4, 6, 3), np.nan), 1.0)
    with pytest.raises(ConfigError, match="unknown field"):
        ac.initial_W(sc.system, R0, np.zeros((6, 3)), {"type": "samples", "w": [[[0, 0, 0]] * 6], "dt": 1})
    with pytest.raises(ConfigError, match="HistoryBound"):
        HistoryBound()
