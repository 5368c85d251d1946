"""Local stability with per-link delays (issue 22, step 3): Delta(s) with one exponential per ordered pair.

The independent computation here shares nothing with the collocation: ``Delta(s)`` is written out
again per ordered pair, a root is refined by Newton on ``det Delta`` (``s <- s - 1 / tr(Delta^-1 Delta')``)
from a 2-digit rounding of the collocation estimate, and the argument principle in plain floats
(unwrapped phase of ``det Delta`` on a rectangle up to a root bound) shows that no other root lies to
the right: the count in ``Re s >= Re s* + 1e-5`` is the 3 zero roots and in ``Re s >= Re s* - 1e-5``
it is those plus the pair ``s*, conj(s*)``. So the abscissa is ``Re s*`` to Newton's accuracy.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from attsync_verify.analysis.certified import ball_blocks, certify_stable
from attsync_verify.analysis.linearize import characteristic_blocks, linearize
from attsync_verify.analysis.stability import cheb, cheb_interpolation_row, rightmost_roots, variant
from attsync_verify.analysis.stability_chart import common_step
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import paper_system
from attsync_verify.sim.scenario import scenario_from_dict

TREE = {"T": 1.0, "links": [[1, 2, 0.5], [1, 5, 1.0], [5, 6, 2.0], [2, 3, 0.25], [2, 4, 1.5]]}
RING5 = {"T": 1.0, "directed": [[1, 2, 0.5], [2, 1, 2.0], [2, 3, 0.5], [3, 2, 1.5], [4, 5, 0.25]]}  # asymmetric


def _system(topology, delay, K_D=0.0):
    return scenario_from_dict({"network": {"topology": topology}, "delay": delay, "gains": {"K_D": K_D}}).system


# --------------------------------------------------------------------------- the independent computation
def _parts(system):
    n, g, net = system.n, system.gains, system.network
    M2, M1, M0 = (np.zeros((3 * n, 3 * n)) for _ in range(3))
    for i in range(n):
        b = slice(3 * i, 3 * i + 3)
        M2[b, b] = system.inertia[i]
        M1[b, b] = g.K_D[i] + g.P[i] + net.degrees[i] * g.k_v * np.eye(3)
        M0[b, b] = net.degrees[i] * g.k_P * np.eye(3)
    D = system.delay_matrix()
    pairs = [(int(i), int(j), float(D[i, j])) for i, j in zip(net.src, net.dst, strict=True)]
    return M2, M1, M0, pairs, g.k_v, g.k_P


def _delta(system, s, derivative=False):
    M2, M1, M0, pairs, kv, kP = _parts(system)
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    S = s[:, None, None]
    out = ((2 * S * M2 + M1 + 0 * S) if derivative else (S * S * M2 + S * M1 + M0)).astype(complex)
    for i, j, T in pairs:
        e = np.exp(-s * T)
        val = e * (kv - T * (kv * s + kP)) if derivative else e * (kv * s + kP)
        for r in range(3):
            out[:, 3 * i + r, 3 * j + r] -= val
    return out


def _newton(system, s):
    for _ in range(60):
        ds = -1.0 / np.trace(np.linalg.solve(_delta(system, s)[0], _delta(system, s, True)[0]))
        s += ds
        if abs(ds) < 1e-14 * max(1.0, abs(s)):
            break
    return s


def _rho(system, shift):
    M2, M1, M0, pairs, kv, kP = _parts(system)
    grow = np.exp(max(shift, 0.0) * max(T for *_, T in pairs))
    inv = np.linalg.norm(np.linalg.inv(M2), 2)
    nA = np.linalg.norm(system.network.adjacency.toarray(), 2)
    a = inv * (np.linalg.norm(M1, 2) + grow * kv * nA)
    b = inv * (np.linalg.norm(M0, 2) + grow * kP * nA)
    return 1.01 * (a + np.sqrt(a * a + 4 * b)) / 2


def _zeros_right_of(system, x0, h=2e-3):
    rho = _rho(system, -x0)
    c = [complex(x0, -rho), complex(rho, -rho), complex(rho, rho), complex(x0, rho), complex(x0, -rho)]
    pts = np.concatenate([np.linspace(a, b, int(abs(b - a) / h) + 2)[:-1] for a, b in zip(c, c[1:], strict=False)]
                         + [c[:1]])
    sign = np.linalg.slogdet(_delta(system, pts))[0]
    for _ in range(30):  # bisect every step whose phase change is not small (near a root), so unwrapping is safe
        dph = np.abs(np.angle(sign[1:] / sign[:-1]))
        bad = np.flatnonzero(dph > 0.3)
        if not bad.size:
            break
        mid = 0.5 * (pts[bad] + pts[bad + 1])
        pts = np.insert(pts, bad + 1, mid)
        sign = np.insert(sign, bad + 1, np.linalg.slogdet(_delta(system, mid))[0])
    else:
        raise AssertionError("the contour passes through a root")
    ph = np.unwrap(np.angle(sign))
    w = (ph[-1] - ph[0]) / (2 * np.pi)
    assert abs(w - round(w)) < 1e-6
    return int(round(w))


@pytest.mark.parametrize("topology, delay, K_D", [
    ("paper-tree", TREE, 0.0), ("paper-tree", TREE, "theorem1"), ("ring:5", RING5, 0.0)],
    ids=["paper-tree-per-link-KD0", "paper-tree-per-link-theorem1", "ring5-asymmetric-KD0"])
def test_abscissa_matches_an_independent_computation(topology, delay, K_D):
    """Measured: the collocation root and the independent Newton root agree to ~1e-16 (paper tree, K_D = 0:
    abscissa -0.0078185 (stable although K_D = 0 and T_max = 2 s); K_D = Theorem 1 at T_max: -0.0705939, three
    real roots within 1.5e-3; asymmetric ring:5, K_D = 0); 1-4 s a case."""
    s = _system(topology, delay, K_D)
    rs = rightmost_roots(s, count=3)
    r0 = rs.roots[0]
    r = _newton(s, complex(round(r0.real, 2), round(r0.imag, 2)))
    assert abs(r - r0) < 1e-9 and abs(r.real - rs.abscissa) < 1e-6, (r, r0)
    assert np.abs(np.linalg.svd(_delta(s, r)[0], compute_uv=False)[-1]) < 1e-8
    pair = 2 if abs(r.imag) > 0 else 1

    def expected(x):  # the 3 zero roots (right of a negative x) and the rightmost pair, nothing else
        return 3 * (x < 0) + pair * (r.real > x)

    for x in (r.real + 1e-5, r.real - 1e-5):
        assert _zeros_right_of(s, x) == expected(x), x
    assert rs.zero_roots["count"] == 3 and rs.zero_roots["algebraically_simple"]


def test_split_and_unsplit_agree_and_uniform_links_reproduce_todays_numbers():
    s = _system("paper-tree", TREE)
    a, b = rightmost_roots(s, count=3), rightmost_roots(s, count=3, split=False)
    assert abs(a.abscissa - b.abscissa) < 1e-10
    assert [blk.size for blk in characteristic_blocks(s)] == [6, 6, 6]
    assert len(linearize(s).extra) == 4  # delays 2, 1.5, 1, 0.5, 0.25: the largest in B1, B0, four extra
    # uniform delays written per link are the uniform system: the same roots, bitwise
    uni = paper_system(named_topology("ring:5"), K_D=0.0)
    per = _system("ring:5", {"T": 1.0, "links": [[1, 2, 1.0], [3, 4, 1.0]]})
    assert per.uniform_delay
    assert rightmost_roots(per, count=3).roots == rightmost_roots(uni, count=3).roots


def test_interpolation_row_is_exact_on_polynomials():
    xs, _ = cheb(10)
    for x in (0.37, -0.9, xs[3]):
        row = cheb_interpolation_row(10, x)
        assert abs(row @ xs ** 7 - x ** 7) < 1e-13 and abs(row.sum() - 1) < 1e-14


def test_certified_count_on_per_link_blocks():
    """The ball-arithmetic argument principle on Delta(s) with per-link exponentials (theorem1 gains at T_max:
    stable): every root in Re s >= alpha/2 is one of the 3 at the origin."""
    s = _system("paper-tree", TREE, "theorem1")
    alpha = rightmost_roots(s, count=1).abscissa
    assert alpha < 0
    out = certify_stable(ball_blocks(s), delta=-alpha / 2)
    assert out["certified"] and out["zeros_in_half_plane"] == 3 == out["zeros_at_origin"], out
    assert [len(b.extra) for b in ball_blocks(s)] == [4, 4, 4]  # every delay's exponential is in the count


def test_chart_scales_every_delay_by_one_factor():
    s = _system("paper-tree", TREE)
    half = variant(s, delay=1.0)
    assert np.allclose(half.pair_delays, s.pair_delays / 2) and half.delay == 1.0
    assert common_step(s) == 0.25 and common_step(half) == 0.125


def test_stability_command_on_per_link_delays(tmp_path, capsys):
    from attsync_verify.cli import main

    f = tmp_path / "ring.toml"
    f.write_text('[network]\ntopology = "ring:5"\n[gains]\nK_D = 0.0\n[delay]\nT = 1.0\n'
                 'directed = [[1, 2, 0.5], [2, 1, 2.0], [2, 3, 0.5], [3, 2, 1.5], [4, 5, 0.25]]\n'
                 '[integration]\ndt = 0.05\n')
    out = tmp_path / "st.json"
    assert main(["stability", "--config", str(f), "--delays", "2", "--json", str(out)]) == 0
    rec = json.loads(out.read_text())
    for key in ("spectral_abscissa", "rightmost_roots", "zero_roots", "c_min_degree_scaled", "c_min_uniform"):
        assert key in rec
    assert rec["scenario"]["link_delays"][0] == [1, 2, 0.5]
    assert abs(rec["spectral_abscissa"] - rightmost_roots(_system("ring:5", RING5), count=2).abscissa) < 1e-12
    capsys.readouterr()


def test_nonlinear_decay_rate_matches_the_abscissa():
    """Paper tree with per-link delays, K_D = 5 I (abscissa -0.0579, next root -0.0774): a run from attitudes
    1e-4 off synchronization, at rest; the modal amplitude of the rightmost root (one integral per delay)
    decays at the abscissa's rate to 1e-3 (relative). Measured: relative error 6.6e-5 over (5, 20) s (9.4e-6
    over (5, 40) s); ~1.2 s CPU for the 20 s run (the numpy per-link loop), half of the 40 s one."""
    from attsync_verify.analysis.stability import growth_rate, modal_amplitude
    from attsync_verify.core import so3
    from attsync_verify.sim.simulate import simulate

    s = _system("paper-tree", TREE, 5.0)
    rs = rightmost_roots(s, count=2)
    x0 = np.random.default_rng(2).standard_normal((6, 3))
    x0 *= 1e-4 / np.abs(x0).max()
    run = simulate(s, so3.exp(x0), np.zeros((6, 3)), dt=0.05, t_end=20.0, sample_dt=0.05)
    t, p = modal_amplitude(s, rs.roots[0], run.t, so3.log(run.R), run.w, qp=linearize(s))
    rate = growth_rate(t, p, (5.0, 20.0))
    assert rate == pytest.approx(rs.abscissa, rel=1e-3), (rate, rs.abscissa)
