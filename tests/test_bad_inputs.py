"""Every bad input is one line, exit 2, before any work (issue 25): absurd option values, absurd scenario
fields, special and oversized input files, misspelled names (with a "did you mean")."""

from __future__ import annotations

import os

import numpy as np
import pytest

from attsync_verify.cli import main

SIM = ["simulate", "--preset", "paper-sim1"]
SEARCH = ["search", "--graphs", "ring:5", "--samples", "4"]


def _one_line_exit_2(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err and "internal error" not in err, err
    assert len(err) < 400, err
    return err


OPTIONS = [
    # (id, argv, a substring of the message)
    ("dt-subnormal", SIM + ["--dt", "5e-324"], "T/dt = inf steps"),
    ("dt-nan", SIM + ["--dt", "nan"], "--dt must be finite"),
    ("dt-inf", SIM + ["--dt", "1e400"], "--dt must be finite"),
    ("dt-zero", SIM + ["--dt", "0"], "--dt must be positive"),
    ("t-end-1e308", SIM + ["--t-end", "1e308"], "t_end/dt"),
    ("t-end-below-a-step", SIM + ["--t-end", "5e-324"], "shorter than one step"),
    ("t-end-negative", SIM + ["--t-end", "-1"], "--t-end must be positive"),
    ("sample-dt-1e308", SIM + ["--sample-dt", "1e308"], "sample_dt/dt"),
    ("memory-limit-1e400", SIM + ["--memory-limit", "1e400"], "--memory-limit must be between"),
    ("memory-limit-subnormal", SIM + ["--memory-limit", "5e-324"], "--memory-limit must be between"),
    ("memory-limit-200%", SIM + ["--memory-limit", "200%"], "percentage"),
    ("t-end-1e7-long", SIM + ["--t-end", "1e7", "--sample-dt", "1e5", "--memory-limit", "1000G"],
     "give --yes"),
    ("w-max-1e308", ["certify", "--preset", "paper-sim1", "--w-max", "1e308"], "in [0, 1e+06]"),
    ("w-max-nan", ["certify", "--preset", "paper-sim1", "--w-max", "nan"], "--w-max"),
    ("delays-subnormal", ["stability", "--preset", "paper-sim1", "--delays", "5e-324"], "at least 0.001 s"),
    ("budget-huge", ["check", "lemma1", "--budget", "9" * 30], "--budget must be an integer in 1..10000000"),
    ("seed-huge", ["check", "lemma1", "--seed", "9" * 30], "--seed must be an integer in 0..9223372036854775807"),
    ("seed-negative", ["check", "lemma1", "--seed", "-1"], "--seed"),
    ("samples-huge", ["search", "--graphs", "ring:5", "--samples", "9" * 30], "--samples must be an integer"),
    ("workers-200", SEARCH + ["--workers", "200"], "more than 4 per core"),
    ("workers-huge", SEARCH + ["--workers", "9" * 30], "--workers must be an integer"),
    ("search-t-end-1e308", SEARCH + ["--t-end", "1e308"], "steps"),
    ("search-dt-subnormal", SEARCH + ["--dt", "5e-324"], "T/dt = inf steps"),
    ("search-delays-1e308", SEARCH + ["--delays", "1e308"], "steps"),
    ("search-alpha-nan", SEARCH + ["--strategy", "optimize", "--alpha", "nan"], "--alpha must be in (0, 180)"),
    ("search-long", SEARCH[:3] + ["--samples", "100000", "--t-end", "2000"], "give --yes"),
    ("typo-option", SIM + ["--t-ned", "3"], "did you mean '--t-end'?"),
    ("typo-command", ["serch"], "did you mean 'search'?"),
    ("typo-preset", ["simulate", "--preset", "paper-sm1"], "did you mean 'paper-sim1'?"),
    ("typo-topology", ["search", "--graphs", "rng:5", "--samples", "4"], "did you mean 'ring'?"),
]


@pytest.mark.parametrize("argv, text", [pytest.param(a, t, id=i) for i, a, t in OPTIONS])
def test_bad_option_is_one_line_exit_2(tmp_path, capsys, argv, text):
    if argv[0] == "search":
        argv = argv + ["--out", str(tmp_path / "s")]
    err = _one_line_exit_2(capsys, argv)
    assert text in err, err
    assert not (tmp_path / "s").exists()  # refused before anything was written


HUGE_TOPOLOGIES = ["ring:50000000", "complete:100000", "complete:20000", "star:20000000", "wheel:30000000",
                   "ring:99999999999999999999", "random:100000:4999850000", "random:2000000000:1", "ring:5-200000",
                   "ring:" + "9" * 100]


@pytest.mark.parametrize("topology", HUGE_TOPOLOGIES, ids=lambda t: t[:24])
def test_huge_topologies_are_refused_before_the_graph_is_built(tmp_path, capsys, topology):
    import resource
    import time

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    err = _one_line_exit_2(capsys, ["search", "--graphs", topology, "--samples", "4", "--out", str(tmp_path / "s")])
    assert time.perf_counter() - t0 < 5.0
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown_mb < 300, grown_mb
    assert "9" * 81 not in err  # the echo is cut


def _toml(tmp_path, text: str | bytes) -> str:
    p = tmp_path / "s.toml"
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(p)


RING = '[network]\ntopology = "ring:5"\n'
SCENARIOS = [
    ("dt-subnormal", RING + "[integration]\ndt = 5e-324\n", "T/dt = inf steps"),
    ("dt-huge-int", RING + "[integration]\ndt = " + "9" * 400 + "\n", "dt must be finite"),
    ("edges-inf", "[network]\nedges = [[1, inf]]\n", "labels must be integers"),
    ("edges-float", "[network]\nedges = [[1, 2.5], [2, 3], [3, 1]]\n", "edge 1 [1, 2.5]: labels must be integers"),
    ("edges-bool", "[network]\nedges = [[true, 2], [2, 3], [3, 1]]\n", "must be a number or a list of numbers"),
    ("edges-string", '[network]\nedges = [["1", 2], [2, 3]]\n', "labels must be integers"),
    ("edges-1e9", "[network]\nedges = [[1, 1000000000], [1, 2]]\n", "beyond the supported"),
    ("edges-2**62", "[network]\nedges = [[1, 4611686018427387904]]\n", "beyond the supported"),
    ("edges-2**63-1", "[network]\nedges = [[1, 9223372036854775807]]\n", "beyond the supported"),
    ("edges-duplicate", "[network]\nedges = [[1, 2], [2, 1], [2, 3]]\n", "duplicate edge [1, 2]"),
    ("edges-disconnected", "[network]\nedges = [[1, 2], [3, 4]]\n", "labels are 1..n"),
    ("edges-triple", "[network]\nedges = [[1, 2, 3]]\n", "must be an [i, j] pair"),
    ("k_P-1e308-rule", RING + "[gains]\nk_P = 1e308\n", "[gains]"),
    ("k_v-subnormal", RING + "[gains]\nk_v = 5e-324\n", "outside the supported range"),
    ("K_D-typo", RING + '[gains]\nK_D = "theorm1"\n', "did you mean 'theorem1'?"),
    ("topolgy", '[network]\ntopolgy = "ring:5"\n', "did you mean 'topology'?"),
    ("netwrk", '[netwrk]\ntopology = "ring:5"\n', "did you mean 'network'?"),
    ("inertia-true", RING + "[bodies]\ninertia = true\n", "[bodies] inertia must be a number"),
    ("inertia-nested", RING + "[bodies]\ninertia = " + "[" * 3000 + "1" + "]" * 3000 + "\n", "nested too deeply"),
    ("inertia-condition", RING + "[bodies]\ninertia = [[1e9, 0, 0], [0, 1e-3, 0], [0, 0, 1]]\n", "condition number"),
    ("P-inf", RING + "[gains]\nP = inf\n", "overflow float64"),
    ("max-angle-minus-zero-ok", None, None),
    ("rotation-vectors-1e300", '[network]\ntopology = "ring:3"\n[initial]\n'
     "rotation_vectors = [[1e300, 0, 0], [0, 0, 0], [0, 0, 0]]\n", "rotation_vectors: a norm"),
    ("omega-1e300", '[network]\ntopology = "ring:3"\n[initial]\nomega = [[1e300, 0, 0], [0, 0, 0], [0, 0, 0]]\n',
     "omega: a norm"),
    ("ring-huge", '[network]\ntopology = "ring:50000000"\n', "bodies"),
    ("seed-2**64", RING + "[initial]\nseed = 18446744073709551616\n", "seed"),
    ("verify-delays-subnormal", RING + "[verify]\ndelays = [5e-324, 1]\n", "at least 0.001 s"),
    ("verify-delays-tiny", RING + "[verify]\ndelays = [0.0009]\n", "at least 0.001 s"),
    ("allow-long-int", RING + "[integration]\nallow_long = 1\n", "allow_long must be true or false"),
    ("allow-long-string", RING + '[integration]\nallow_long = "yes"\n', "allow_long must be true or false"),
    ("empty", "", "[network] is required"),
    ("binary", bytes(range(256)) * 4, "malformed TOML"),
]


@pytest.mark.parametrize("text, message", [pytest.param(t, m, id=i) for i, t, m in SCENARIOS if t is not None])
def test_bad_scenario_is_one_line_exit_2(tmp_path, capsys, recwarn, text, message):
    err = _one_line_exit_2(capsys, ["simulate", "--config", _toml(tmp_path, text)])
    assert message in err, err
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]  # no raw numpy warning


def test_verify_delays_have_the_floor_of_the_delays_option(tmp_path):
    """[verify] delays and stability --delays accept the same delays: 0.001 s is the floor of both."""
    from attsync_verify.cli.stability import parse_delays
    from attsync_verify.sim.scenario import MIN_CHART_DELAY, load_scenario_file

    assert MIN_CHART_DELAY == 1e-3
    _, verify = load_scenario_file(_toml(tmp_path, RING + "[verify]\ndelays = [0.001, 0.5]\n"))
    assert verify.delays == (0.001, 0.5) and parse_delays("0.001,0.5") == [0.001, 0.5]


def test_allow_long_in_the_file_is_its_yes(tmp_path, capsys):
    """[integration] allow_long = true lets a run estimated above the long-run limit go ahead, as --yes does;
    without it (or with false) the same file is refused with the estimate."""
    from attsync_verify.cli.simulate import preflight
    from attsync_verify.errors import ConfigError
    from attsync_verify.sim.scenario import load_scenario

    long = RING + "[integration]\nt_end = 1e7\nsample_dt = 1e5\n"
    for flag in ("", "allow_long = false\n"):
        with pytest.raises(ConfigError, match="give --yes"):
            preflight(load_scenario(_toml(tmp_path, long + flag)), error_estimate=False, functional=False,
                      json=False, memory_limit="1000G")
    sc = load_scenario(_toml(tmp_path, long + "allow_long = true\n"))
    assert sc.allow_long is True
    assert preflight(sc, error_estimate=False, functional=False, json=False, memory_limit="1000G") > 0
    assert "give --yes" in _one_line_exit_2(capsys, ["simulate", "--config", _toml(tmp_path, long),
                                                     "--memory-limit", "1000G"])


def test_max_angle_minus_zero_is_zero(tmp_path):
    from attsync_verify.sim.scenario import load_scenario

    sc = load_scenario(_toml(tmp_path, RING + "[initial]\nmax_angle_deg = -0.0\n"))
    assert sc.R0.shape == (5, 3, 3)


@pytest.mark.parametrize("command", ["simulate --config", "render", "replay", "report --config"])
@pytest.mark.parametrize("path", ["/dev/zero", "/dev/null", "DIR", "FIFO", "BIG", "/nonexistent/x"])
def test_special_and_oversized_input_files_are_refused_before_reading(tmp_path, capsys, monkeypatch, command, path):
    if path == "DIR":
        path = str(tmp_path)
    elif path == "FIFO":  # a FIFO with no writer would hang a plain read
        path = str(tmp_path / "fifo")
        os.mkfifo(path)
    elif path == "BIG":
        monkeypatch.setenv("ATTSYNC_MAX_INPUT", "1000")
        big = tmp_path / "big"
        with open(big, "wb") as fh:  # sparse: 3 GB of holes cost nothing
            fh.truncate(3 * 10**9)
        path = str(big)
    argv = command.split() + [path]
    if command == "render":
        argv += ["--out", str(tmp_path / "o")]
    err = _one_line_exit_2(capsys, argv)
    assert "Traceback" not in err


def test_deep_json_case_is_one_line(tmp_path, capsys):
    p = tmp_path / "case.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    err = _one_line_exit_2(capsys, ["replay", str(p)])
    assert "nested too deeply" in err or "no 'kind'" in err


def test_case_kind_as_a_list_is_one_line(tmp_path, capsys):
    p = tmp_path / "case.json"
    p.write_text('{"kind": ["search"]}')
    assert "'kind' must be a string" in _one_line_exit_2(capsys, ["replay", str(p)])


@pytest.mark.parametrize("case", [
    {"kind": "search-case"},
    {"kind": "search-case", "graph": 5, "dt": "x"},
    {"kind": "serch-case"},
], ids=["missing-fields", "retyped-fields", "typo-kind"])
def test_a_tampered_case_is_one_line(tmp_path, capsys, case):
    import json

    p = tmp_path / "case.json"
    p.write_text(json.dumps(case))
    err = _one_line_exit_2(capsys, ["replay", str(p)])
    assert "not a valid 'search-case' case" in err or "did you mean 'search-case'?" in err, err


TREE = [[1, 2], [1, 3], [1, 4], [1, 5], [1, 6]]


def test_a_tree_run_case_replays_with_its_own_t_end_sample_dt_and_history():
    """The tree-run replayer honours every field the case stores (it used to run 80 s, rest, w = 0
    whatever the case said): the replay of a tampered field equals a direct run with that field."""
    from attsync_verify.core.network import network_from
    from attsync_verify.ledger.checks.simulation import replay_tree_run
    from attsync_verify.ledger.evidence.simulation import MAX_ANGLE_DEG, gain_system, run_batch, run_summary, tree_case
    from attsync_verify.sim.scenario import random_initial_attitudes

    base = tree_case(TREE, "sim2", seed=3, dt=0.1)
    net = network_from(TREE)
    R0 = random_initial_attitudes(6, seed=3, max_angle_deg=MAX_ANGLE_DEG)[None]
    for change, kw in [({"t_end": 6.0, "sample_dt": 0.5}, dict(t_end=6.0, sample_dt=0.5)),
                       ({"t_end": 6.0, "history": "constant-velocity", "omega0": 0.3},
                        dict(t_end=6.0, history="constant-velocity", w0=np.full((1, 6, 3), 0.3)))]:
        res = replay_tree_run({**base, **change})
        s = run_summary(run_batch(net, [gain_system(net, "sim2")], R0, dt=0.1, **kw), net, 0)
        assert res["final_sync_error"] == s.final_sync_error and res["t_end"] == kw["t_end"]
        assert res["final_sync_error"] != replay_tree_run(base)["final_sync_error"]


@pytest.mark.parametrize("change, text", [
    ({"t_end": -1}, "'t_end' must be a positive finite number"),
    ({"t_end": "80"}, "'t_end' must be a positive finite number"),
    ({"sample_dt": True}, "'sample_dt' must be a positive finite number"),
    ({"sample_dt": 90.0}, "longer than t_end"),
    ({"history": "rets"}, "did you mean 'rest'?"),
    ({"t_end": 1e9}, "give --yes"),
    ({"omega0": [1.0, 2.0]}, "not a valid 'simulation.tree-run' case"),
], ids=["t_end-negative", "t_end-string", "sample_dt-bool", "sample_dt-long", "history-typo", "t_end-long",
        "omega0-ragged"])
def test_a_tampered_tree_run_case_is_one_line(tmp_path, capsys, change, text):
    import json

    from attsync_verify.ledger.evidence.simulation import tree_case

    p = tmp_path / "case.json"
    p.write_text(json.dumps({**tree_case(TREE, "sim2", seed=3, dt=0.1), **change}))
    assert text in _one_line_exit_2(capsys, ["replay", str(p)])


def test_a_full_disk_is_one_line_exit_1_and_the_old_file_is_intact(tmp_path, capsys, monkeypatch):
    import errno

    import attsync_verify.io as aio

    out = tmp_path / "r.json"
    out.write_text("old")
    real = aio.os.fsync

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(aio.os, "fsync", full)
    try:
        code = main(["stability", "--preset", "paper-sim1", "--delays", "1", "--json", str(out)])
    finally:
        monkeypatch.setattr(aio.os, "fsync", real)
    err = capsys.readouterr().err.strip()
    assert code == 1 and len(err.splitlines()) == 1 and "No space left" in err, err
    assert out.read_text() == "old" and not list(tmp_path.glob("*.tmp"))
