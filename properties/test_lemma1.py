"""Lemma 1 (5) and its passivity inequality, property-based (hypothesis; profile from conftest).

The predicates are :func:`attsync_verify.analysis.lemmas.lemma1_levels` and
:func:`~attsync_verify.analysis.lemmas.lemma1_constant_sides`, the same the ledger's checks use.
"""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, target
from hypothesis import strategies as st

from attsync_verify.analysis import lemmas as L
from attsync_verify.core import so3
from attsync_verify.testing import strategies

times = st.floats(0.2, 2.5)


@given(strategies.rotations(), strategies.rotations(), strategies.vectors(3.0), strategies.vectors(3.0), times)
@example(np.eye(3), np.eye(3), np.zeros(3), np.zeros(3), 1.0)
@example(np.eye(3), so3.exp([np.pi, 0, 0]), np.array([0.0, 0.0, 1.0]), np.zeros(3), 2.0)
def test_eq5_constant_velocity_closed_form(R_i0, R_j0, w_i, w_j, t):
    d = L.lemma1_constant_sides(R_i0, R_j0, w_i, w_j, t)
    assert abs(d["residual"]) <= 1e-12


@given(strategies.rotations(), strategies.rotations(), strategies.trig_signals(max_order=2),
       strategies.trig_signals(max_order=2), times)
def test_eq5_smooth_signals_within_integrator_error(R_i0, R_j0, sig_i, sig_j, t):
    lv = L.lemma1_levels(R_i0, R_j0, sig_i, sig_j, t, 16)
    assert abs(lv["r"][2]) <= lv["tol_r"]


@given(strategies.rotations(), strategies.rotations(near_pi=False), strategies.trig_signals(max_order=2),
       strategies.trig_signals(max_order=2), times)
def test_passivity_inequality(R_i0, E, sig_i, sig_j, t):
    # R_j(0) = R_i(0) E with E often near the identity: phi(0) small, the bound is tight
    lv = L.lemma1_levels(R_i0, R_i0 @ E, sig_i, sig_j, t, 16)
    target(-float(lv["p"][2]), label="passivity margin (smaller is closer to failing)")
    assert lv["p"][2] >= -lv["tol_p"]


@given(strategies.rotations(), strategies.rotations(), strategies.vectors(3.0), strategies.vectors(3.0))
def test_integrand_is_the_derivative_of_phi(R_i, R_j, w_i, w_j):
    # d/dt phi(R_j^T R_i) = -(1/2) tr(d/dt R_j^T R_i) with (3); equals the integrand of (5)
    Q = R_j.T @ R_i
    dQ = Q @ so3.hat(L.relative_velocity(R_i, R_j, w_i, w_j))
    lhs = -0.5 * np.trace(dQ)
    rhs = L.passivity_integrand(R_i, R_j, w_i, w_j)
    assert abs(lhs - rhs) <= 64 * L.EPS * (1 + np.abs(w_i).sum() + np.abs(w_j).sum())
