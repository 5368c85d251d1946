"""Lemma 2 (7)-(8), property-based: exact rational arithmetic on polynomial matrices (no
quadrature error), quadrature with an error estimate on smooth ones, equality cases and the
sharpness of the factor t."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from attsync_verify.analysis import lemmas as L
from attsync_verify.analysis.symbolic import lemma2_exact_fractions

rationals = st.builds(Fraction, st.integers(-6, 6), st.integers(1, 5))
t_ends = st.builds(Fraction, st.integers(1, 8), st.integers(1, 3))


@st.composite
def poly_pair(draw):
    """Two polynomial matrices of one shape (1-3 x 1-3), degrees 0-3, rational coefficients."""
    p, q = draw(st.integers(1, 3)), draw(st.integers(1, 3))

    def mat():
        return [[draw(rationals) for _ in range(q)] for _ in range(p)]

    A = [mat() for _ in range(draw(st.integers(1, 4)))]
    B = [mat() for _ in range(draw(st.integers(1, 4)))]
    return A, B


@given(poly_pair(), t_ends)
def test_eq7_exact(AB, t):
    assert lemma2_exact_fractions(*AB, t)["eq7_holds"]


@given(poly_pair(), t_ends)
def test_eq8_exact(AB, t):
    assert lemma2_exact_fractions(*AB, t)["eq8_holds"]


@given(poly_pair(), t_ends, st.builds(Fraction, st.integers(0, 8), st.integers(1, 4)))
def test_eq7_equality_for_B_proportional_to_A(AB, t, c):
    A = AB[0]
    B = [[[c * x for x in row] for row in M] for M in A]
    r = lemma2_exact_fractions(A, B, t)
    assert Fraction(r["eq7_gap"]) == 0 and r["eq7_holds"]


@given(poly_pair(), t_ends)
def test_eq8_equality_for_constant_A(AB, t):
    r = lemma2_exact_fractions(AB[0][:1], AB[1], t)
    assert Fraction(r["eq8_margin_exact"]) == 0


@given(st.lists(st.integers(-5, 5), min_size=1, max_size=6).filter(any), t_ends,
       st.fractions(min_value=0, max_value=1).filter(lambda c: c < 1))
def test_eq8_factor_t_is_sharp(entries, t, c):
    # constant A != 0: c*t in place of t fails for every c < 1
    A = [[entries]]
    assert not lemma2_exact_fractions(A, A, t, factor8=c)["eq8_holds"]


def _smooth(C, nu, p, lam, mu):
    return L.SmoothMatrixFunction(C=np.array(C).reshape(4, 2, 2), nu=nu, p=p, lam=lam, mu=mu)


smooth = st.builds(_smooth,
                   st.lists(st.floats(-2, 2), min_size=16, max_size=16), st.floats(0.2, 3), st.floats(0, 6.3),
                   st.floats(0, 2), st.floats(0.2, 3))


@given(smooth, smooth, st.floats(0.3, 3.0))
def test_eq7_eq8_smooth_within_quadrature_error(A, B, t):
    ms7, ms8 = [], []
    for nodes in (16, 32):
        ints = L.lemma2_integrals(A, B, t, nodes, panels=4)
        ms7.append(L.eq7_margin(ints["IAB"], ints["IAA"], ints["IBB"]))
        ms8.append(L.eq8_margin(ints["intA"], ints["IAA"], t))
    scale = 1 + ints["IAA"] + ints["IBB"]
    assert ms7[1] >= -(abs(ms7[0] - ms7[1]) + 64 * L.EPS * scale)
    assert ms8[1] >= -(abs(ms8[0] - ms8[1]) + 64 * L.EPS * scale)
