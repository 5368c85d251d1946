"""Per-link delays (issue 22): the delay argument, the ``[delay]`` table, and the simulator.

The accuracy reference here is independent of the simulator's numerics (as tests/test_reference.py
is for one delay): unit quaternions, Euler's equations, the law (6) written out per ordered pair with
its own delay ``T_ij``, and the method of steps with scipy's DOP853 on segments of the delays' common
step (0.5 s), so every breakpoint of the solution (sums of delays) is a segment end.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from attsync_verify.core import so3
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import System, paper_system, require_uniform_delay
from attsync_verify.errors import ConfigError, ShapeError
from attsync_verify.sim.scenario import scenario_from_dict
from attsync_verify.sim.simulate import simulate

# the paper tree 1-2, 1-5, 5-6, 2-3, 2-4 with the delays, asymmetric on 1-2
PAPER_TREE_DELAYS = {"T": 1.0, "links": [[1, 2, 0.5], [1, 5, 1.0], [5, 6, 2.0], [2, 3, 0.5], [2, 4, 1.5]],
                     "directed": [[2, 1, 1.5]]}


def _scenario(delay: dict, **extra):
    return scenario_from_dict({"network": {"topology": "paper-tree"}, "delay": delay, **extra})


# --------------------------------------------------------------------------- the delay argument
def test_per_link_delays_are_stored_per_ordered_pair():
    sc = _scenario(PAPER_TREE_DELAYS)
    s = sc.system
    D = s.delay_matrix()
    assert D[0, 1] == 0.5 and D[1, 0] == 1.5 and D[4, 5] == D[5, 4] == 2.0 and D[1, 3] == 1.5
    assert s.delay == 2.0 and not s.uniform_delay
    # K_D = "theorem1" with per-link delays is Theorem 1's rule at T = T_max
    assert s.gains.K_D[1, 0, 0] == 2.0 * 20.0 * 3
    assert s.describe()["link_delays"][0] == [1, 2, 0.5]
    with pytest.raises(ConfigError, match="per-link delays"):
        require_uniform_delay(s, "x")


def test_uniform_delay_written_per_link_is_the_uniform_system():
    net = named_topology("ring:4")
    u = paper_system(net, delay=1.0)
    D = np.zeros((4, 4))
    D[net.src, net.dst] = 1.0
    p = paper_system(net, delay=D)
    assert p.link_delays is None and p.delay == 1.0 and np.array_equal(p.gains.K_D, u.gains.K_D)
    sc = scenario_from_dict({"network": {"topology": "ring:4"}, "delay": {"T": 0.5, "links": [[1, 2, 0.5]]}})
    assert sc.system.uniform_delay and sc.system.describe() == scenario_from_dict(
        {"network": {"topology": "ring:4"}, "delay": {"T": 0.5}}).system.describe()


@pytest.mark.parametrize("delay, error, match", [
    ({(0, 1): 1.0}, ConfigError, "no entry for the pair"),
    ({(0, 2): 1.0, (0, 1): 1.0, (1, 0): 1.0, (1, 2): 1.0, (2, 1): 1.0}, ConfigError, "not an ordered pair"),
    ({(0, 1): -1.0, (1, 0): 1.0, (1, 2): 1.0, (2, 1): 1.0}, ConfigError, "positive"),
    (np.ones((3, 3)), ConfigError, "not an ordered pair"),
    (np.ones((2, 2)), ShapeError, "shape"),
    ([[0, 1, 0], [1, 0, 0], [0, 1, 0]], ConfigError, "must be positive"),
    ([[0, 1, 0], [1, 0, np.nan], [0, 1, 0]], ConfigError, "NaN"),
    ("soon", ConfigError, "must be a number"),
], ids=["missing-pair", "not-an-edge", "negative", "off-edge-entry", "shape", "zero-on-a-pair", "nan", "string"])
def test_bad_delay_arguments(delay, error, match):
    with pytest.raises(error, match=match):
        paper_system(named_topology("path:3"), K_D=0.0, delay=delay)


# --------------------------------------------------------------------------- the [delay] table
@pytest.mark.parametrize("delay, match", [
    ({"T": 1.0, "links": [[1, 3, 0.5]]}, r"links entry \[1, 3, 0.5\]: 1-3 is not an edge"),
    ({"T": 1.0, "links": [[1, 2, 0.5], [2, 1, 0.5]]}, "repeats the earlier entry for 1-2"),
    ({"T": 1.0, "links": [[1, 2, 0.5], [2, 1, 1.0]]}, "conflicts with the earlier entry for 1-2"),
    ({"T": 1.0, "directed": [[2, 1, 0.5], [2, 1, 1.0]]}, "conflicts with the earlier entry for 2-1"),
    ({"T": 1.0, "links": [[1, 2, 0.333]]}, r"links entry \[1, 2, 0.333\]: dt=0.01 does not divide"),
    ({"T": 1.0, "links": [[1, 2, 0.0]]}, "must be positive"),
    ({"T": 1.0, "directed": [[2, 1, -1.0]]}, "must be positive"),
    ({"T": 1.0, "links": [[1, 2]]}, r"expected \[i, j, T\]"),
    ({"T": 1.0, "links": [[1, 2, "1 + 0.1 sin(t)"]]}, "time-varying delays are not supported"),
    ({"T": "1 + 0.5 sin(t)"}, r"\[delay\] T must be a constant number of seconds.*time-varying"),
    ({"T": [1.0, 2.0]}, "time-varying delays are not supported"),
    ({"T": 1.0, "varying": True}, "unknown key 'varying' in \\[delay\\].*time-varying delays are not supported"),
    ({"T": 1.0, "links": {"1-2": 0.5}}, "must be a list"),
    ({"T": 0.333}, r"\[delay\] T: dt=0.01 does not divide"),
], ids=["not-an-edge", "duplicate", "conflict", "directed-conflict", "dt-does-not-divide", "zero", "negative",
        "short-entry", "time-varying-entry", "time-varying-T", "T-list", "unknown-key", "links-table", "T-dt"])
def test_bad_delay_tables(delay, match):
    with pytest.raises(ConfigError, match=match):
        scenario_from_dict({"network": {"topology": "path:3"}, "delay": delay})


def test_directed_takes_precedence_over_links():
    sc = scenario_from_dict({"network": {"topology": "path:3"},
                             "delay": {"T": 1.0, "links": [[1, 2, 0.5]], "directed": [[2, 1, 1.5]]}})
    D = sc.system.delay_matrix()
    assert (D[0, 1], D[1, 0], D[1, 2], D[2, 1]) == (0.5, 1.5, 1.0, 1.0)


def test_dt_override_must_divide_every_link():
    data = {"network": {"topology": "path:3"}, "delay": {"T": 1.0, "links": [[1, 2, 0.3]]}}
    with pytest.raises(ConfigError, match="links entry"):
        scenario_from_dict(data, overrides={"dt": 0.25})
    with pytest.raises(ConfigError, match="link 1 <- 2"):
        simulate(scenario_from_dict(data).system, np.broadcast_to(np.eye(3), (3, 3, 3)), np.zeros((3, 3)),
                 dt=0.25, t_end=1.0, sample_dt=0.25, backend="numpy")


# --------------------------------------------------------------------------- the simulator
def _rv(n, seed):
    return so3.exp(0.6 * np.random.default_rng(seed).standard_normal((n, 3)))


@pytest.mark.parametrize("history", ["rest", "constant-velocity"])
def test_per_link_path_with_equal_delays_matches_the_uniform_loop(history):
    """The per-link gather (forced with every T_ij = T) against the uniform loop: bitwise here (the same
    additions in the same CSR order); the contract is 1e-12. Rest history with w0 != 0 exercises the
    left limit at t = T."""
    s = paper_system(named_topology("paper-tree"), K_D=0.0)
    forced = System(network=s.network, inertia=s.inertia, gains=s.gains, delay=s.delay,
                    link_delays=np.full(s.network.src.size, s.delay))
    R0, w0 = _rv(6, 1), 0.2 * np.random.default_rng(2).standard_normal((6, 3))
    kw = dict(history=history, dt=0.05, t_end=3.0, sample_dt=0.05, backend="numpy")
    a, b = simulate(s, R0, w0, **kw), simulate(forced, R0, w0, **kw)
    for k in ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral"):
        assert np.abs(getattr(a, k) - getattr(b, k)).max() <= 1e-12, k


def test_per_link_delays_refuse_the_compiled_loop_and_batch_mixing():
    sc = _scenario(PAPER_TREE_DELAYS)
    with pytest.raises(ConfigError, match="backend='numba' takes one delay"):
        simulate(sc.system, sc.R0, sc.w0, dt=0.05, t_end=1.0, backend="numba")
    with pytest.raises(ConfigError, match="per-link delays differ"):
        simulate([sc.system, sc.system.with_gains(delay=2.0)], np.stack([sc.R0] * 2), sc.w0, dt=0.05, t_end=1.0)


def test_per_link_batch_equals_stacked_singles():
    sc = _scenario(PAPER_TREE_DELAYS)
    R0 = np.stack([sc.R0, _rv(6, 3)])
    batch = simulate([sc.system, sc.system.with_gains(K_D=0.0)], R0, np.full(3, 0.1), dt=0.05, t_end=2.0)
    one = simulate(sc.system.with_gains(K_D=0.0), R0[1], np.full(3, 0.1), dt=0.05, t_end=2.0)
    assert np.array_equal(batch[1].R, one.R) and np.array_equal(batch[1].w, one.w)


# ----------------------------------------------------------- an independent per-link reference (order 4)
def _quat_mul(p, q):
    p0, p1, p2, p3 = np.moveaxis(p, -1, 0)
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    return np.stack([p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3, p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
                     p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1, p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0], axis=-1)


def _quat_to_rot(q):
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    a, b, c, d = np.moveaxis(q, -1, 0)
    return np.stack([np.stack([a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)], -1),
                     np.stack([2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)], -1),
                     np.stack([2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d], -1)], -2)


class PerLinkReference:
    """Quaternion closed loop with per-pair delays, method of steps on segments of length ``seg``."""

    def __init__(self, system, R0, w0, seg):
        net = system.network
        self.n, self.seg = net.n, seg
        self.pairs = [(int(i), int(j), float(T)) for i, j, T in zip(net.src, net.dst, system.pair_delays,
                                                                             strict=True)]
        self.H = np.array(system.inertia)
        g = system.gains
        self.k_v, self.k_P, self.KDP = g.k_v, g.k_P, np.array(g.K_D + g.P)
        self.q0, self.w0 = so3.as_quaternion(R0), np.array(w0, float)
        self.segments = []

    def past(self, s):  # rest history
        if s <= 0.0:
            return self.q0, np.zeros_like(self.w0)
        y = self.segments[min(int(s // self.seg + 1e-9), len(self.segments) - 1)](s)
        return y[:4 * self.n].reshape(self.n, 4), y[4 * self.n:].reshape(self.n, 3)

    def rhs(self, t, y):
        n = self.n
        q, w = y[:4 * n].reshape(n, 4), y[4 * n:].reshape(n, 3)
        R = _quat_to_rot(q)
        tau = -np.einsum("nij,nj->ni", self.KDP, w)
        for i, j, T in self.pairs:
            qd, wd = self.past(t - T)
            Rj = _quat_to_rot(qd[j])
            tau[i] -= self.k_v * (w[i] - R[i].T @ (Rj @ wd[j]))
            A = Rj.T @ R[i]
            tau[i] -= self.k_P * 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])
        Hw = np.einsum("nij,nj->ni", self.H, w)
        dw = np.linalg.solve(self.H, (np.cross(Hw, w) + tau)[..., None])[..., 0]
        dq = 0.5 * _quat_mul(q, np.concatenate([np.zeros((n, 1)), w], axis=1))
        return np.concatenate([dq.ravel(), dw.ravel()])

    def solve(self, t_end, t_eval):
        y = np.concatenate([self.q0.ravel(), self.w0.ravel()])
        for k in range(int(round(t_end / self.seg))):
            sol = solve_ivp(self.rhs, (k * self.seg, (k + 1) * self.seg), y, method="DOP853", rtol=1e-11,
                            atol=1e-12, dense_output=True)
            assert sol.success
            self.segments.append(sol.sol)
            y = sol.y[:, -1]
        out = np.array([self.segments[min(int(t // self.seg + 1e-9), len(self.segments) - 1)](t) for t in t_eval])
        return _quat_to_rot(out[:, :4 * self.n].reshape(-1, self.n, 4)), out[:, 4 * self.n:].reshape(-1, self.n, 3)


T_REF = 3.0  # past the largest delay (2 s): every link's delayed values, and the jump at 0 echoed by each


@pytest.fixture(scope="module")
def reference():
    sc = _scenario(PAPER_TREE_DELAYS)
    s = sc.system.with_gains(K_D=0.0)  # simulation 1's gains: a lively run
    w0 = 0.3 * np.random.default_rng(7).standard_normal((6, 3))  # rest history: w jumps at 0
    t = np.arange(0, T_REF + 1e-9, 0.1)
    R_ref, w_ref = PerLinkReference(s, sc.R0, w0, 0.5).solve(T_REF, t)
    return s, sc.R0, w0, R_ref, w_ref


@pytest.mark.xdist_group("per_link_reference")
def test_per_link_simulation_matches_the_independent_reference_at_order_4(reference):
    """Paper tree, delays 0.5/1.5 (1-2 asymmetric), 1, 2, 0.5, 1.5 s, rest history with w0 != 0, 0-3 s:
    the error against the reference shrinks ~16x when dt halves (RKMK4 with per-link delays stays order 4).
    Measured: max errors (R, w) 1.2e-8, 2.3e-8 at dt = 0.02 and 8.0e-10, 1.5e-9 at dt = 0.01 (ratios 15.4,
    15.6), the same maxima over 0-3 s as over 0-6 s (they arise early); ~6 s CPU, mostly the reference's
    per-pair Python loop.
    """
    s, R0, w0, R_ref, w_ref = reference
    err = []
    for dt in (0.02, 0.01):
        tr = simulate(s, R0, w0, dt=dt, t_end=T_REF, sample_dt=0.1)
        err.append((np.abs(tr.R - R_ref).max(), np.abs(tr.w - w_ref).max()))
    print(f"\nper-link errors (R, w): dt=0.02 {err[0]}, dt=0.01 {err[1]}")
    assert err[1][0] < 1e-7 and err[1][1] < 1e-7, err
    rR, rw = err[0][0] / err[1][0], err[0][1] / err[1][1]
    assert 12 < rR < 20 and 12 < rw < 20, (rR, rw)


# --------------------------------------------------------------------------- the commands
_FILE = """
[network]
topology = "path:3"
[delay]
{delay}
[integration]
dt = 0.05
t_end = 1.0
sample_dt = 0.5
"""


@pytest.mark.parametrize("delay, code, words", [
    ("T = 1.0\nlinks = [[1, 2, 0.5]]\ndirected = [[3, 2, 1.5]]", 0, None),
    ('T = "1 + 0.5 sin(t)"', 2, "time-varying delays are not supported"),
    ("T = 1.0\nlinks = [[1, 3, 0.5]]", 2, "1-3 is not an edge"),
    ("T = 1.0\nlinks = [[1, 2, 0.33]]", 2, "does not divide"),
], ids=["per-link", "time-varying", "not-an-edge", "dt"])
def test_simulate_reads_per_link_delays(tmp_path, capsys, delay, code, words):
    from attsync_verify.cli import main

    f = tmp_path / "s.toml"
    f.write_text(_FILE.format(delay=delay))
    assert main(["simulate", "--config", str(f)]) == code
    err = capsys.readouterr().err
    if words is not None:
        assert words in err and len(err.strip().splitlines()) == 1, err


def test_simulate_functional_takes_per_link_delays(tmp_path, capsys):
    """stability, certify, the scenario report (tests/test_per_link_stability.py, tests/test_per_link_rules.py,
    tests/test_per_link_scenario.py) and simulate --functional take per-link delays: V and W with one window per
    ordered pair; a step the per-pair windows cannot take is refused in one line before any work."""
    from attsync_verify.cli import main

    f = tmp_path / "s.toml"
    f.write_text(_FILE.format(delay="T = 1.0\nlinks = [[1, 2, 0.5]]"))
    out = tmp_path / "s.json"
    assert main(["simulate", "--functional", "--config", str(f), "--json", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert len(rec["W"]) == len(rec["t"]) and rec["functional_summary"]["note"].startswith("per-link delays")
    assert rec["functional_summary"]["max_dWdt_t_gt_0"] <= 1e-9
    capsys.readouterr()
    f.write_text(_FILE.format(delay="T = 1.0\nlinks = [[1, 2, 0.15]]"))     # 3 and 20 steps: common divisor 1
    assert main(["simulate", "--functional", "--config", str(f), "--json", str(tmp_path / "t.json")]) == 2
    assert not (tmp_path / "t.json").exists()
    err = capsys.readouterr().err
    assert "common divisor" in err and len(err.strip().splitlines()) == 1, err
