"""The CLI, in-process: JSON fields, plots, and one-line errors with exit code 2."""

import json

import numpy as np
import pytest

from attsync_verify.cli import main


def test_simulate_json_and_plot(tmp_path, capsys):
    js, svg = tmp_path / "out.json", tmp_path / "fig.svg"
    rc = main(["simulate", "--preset", "paper-sim2", "--t-end", "2", "--dt", "0.05", "--sample-dt", "0.5",
               "--json", str(js), "--plot", str(svg), "--error-estimate"])
    assert rc == 0
    rec = json.loads(js.read_text())
    for key in ("scenario", "status", "t", "sync_error", "max_edge_angle_deg", "max_omega", "orthogonality_error",
                "error_estimate", "schema_version"):
        assert key in rec, key
    assert rec["status"] == "ok" and rec["t"] == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert len(rec["sync_error"]) == 5 and rec["orthogonality_error"] < 1e-12
    assert rec["scenario"]["network"]["edges"] == [[1, 2], [1, 5], [5, 6], [2, 3], [2, 4]]
    assert rec["scenario"]["gains"]["K_D"][1] == [[60.0, 0, 0], [0, 60.0, 0], [0, 0, 60.0]]
    assert set(rec["error_estimate"]) == {"R", "w", "sync_error"}
    text = svg.read_text()
    assert text.startswith("<svg") and text.count("<path") > 10
    assert "paper-sim2: status ok" in capsys.readouterr().out


def test_simulate_config_file(tmp_path):
    cfg = tmp_path / "ring.toml"
    cfg.write_text("""
name = "ring5"
[network]
topology = "ring:5"
[gains]
k_v = 5
k_P = 20
P = 5
K_D = "theorem1"
[delay]
T = 0.5
[initial]
seed = 3
max_angle_deg = 60
omega = [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1], [0, 0, 0], [0, 0, 0]]
history = "constant-velocity"
[integration]
dt = 0.05
t_end = 2.0
sample_dt = 0.5
""")
    js = tmp_path / "r.json"
    assert main(["simulate", "--config", str(cfg), "--json", str(js)]) == 0
    rec = json.loads(js.read_text())
    assert rec["scenario"]["name"] == "ring5" and rec["scenario"]["delay"] == 0.5
    assert rec["scenario"]["initial"]["history"] == "constant-velocity"
    np.testing.assert_allclose(rec["scenario"]["gains"]["K_D"][0], 0.5 * 20 * 2 * np.eye(3))


BAD_CONFIGS = {
    "unknown-section": ("[network]\ntopology='ring:4'\n[extra]\nx=1\n", "unknown section or key 'extra'"),
    "unknown-key": ("[network]\ntopology='ring:4'\n[gains]\nkv=1\n", "unknown key 'kv' in \\[gains\\]"),
    "malformed-toml": ("[network\ntopology='ring:4'\n", "malformed TOML"),
    "no-network": ("[delay]\nT=1\n", "\\[network\\] is required"),
    "disconnected": ("[network]\nedges=[[1,2],[3,4]]\n", "disconnected"),
    "self-loop": ("[network]\nedges=[[1,2],[2,2]]\n", "self-loop"),
    "dt-not-dividing": ("[network]\ntopology='ring:4'\n[integration]\ndt=0.3\n", "does not divide the delay"),
    "delay-negative": ("[network]\ntopology='ring:4'\n[delay]\nT=-1\n", "T must be positive"),
    "inertia-not-spd": ("[network]\ntopology='ring:4'\n[bodies]\ninertia=[[1,0,0],[0,-1,0],[0,0,1]]\n",
                        "not positive definite"),
    "kd-negative": ("[network]\ntopology='ring:4'\n[gains]\nK_D=-2\n", "semidefinite"),
    "rotation-vectors-count": ("[network]\ntopology='ring:4'\n[initial]\nrotation_vectors=[[0,0,0]]\n",
                               "rotation_vectors must be 4"),
    "history-unknown": ("[network]\ntopology='ring:4'\n[initial]\nhistory='frozen'\n", "history must be one of"),
    "nan-gain": ("[network]\ntopology='ring:4'\n[gains]\nk_v=nan\n", "k_v must be finite"),
    "both-edges-and-topology": ("[network]\ntopology='ring:4'\nedges=[[1,2]]\n", "exactly one of"),
}


@pytest.mark.parametrize("name", sorted(BAD_CONFIGS))
def test_bad_config_is_one_line_exit_2(name, tmp_path, capsys):
    text, match = BAD_CONFIGS[name]
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "out.json"
    rc = main(["simulate", "--config", str(cfg), "--json", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    import re

    assert re.search(match, err), err
    assert not out.exists()


@pytest.mark.parametrize("argv, match", [
    pytest.param(["simulate", "--preset", "paper-sim2", "--dt", "0.3"], "does not divide", id="dt"),
    pytest.param(["simulate", "--preset", "paper-sim2", "--dt", "-0.01"], "dt must be positive", id="dt-negative"),
    pytest.param(["simulate", "--preset", "nope"], "invalid choice", id="preset"),
    pytest.param(["simulate"], "one of the arguments --preset --scenario/--config is required", id="no-source"),
    pytest.param(["simulate", "--preset", "paper-sim2", "--plot", "x.png"], "must end in .svg", id="plot-suffix"),
    pytest.param(["simulate", "--preset", "paper-sim2", "--json", "/nonexistent/dir/x.json"], "does not exist",
                 id="json-dir"),
    pytest.param(["simulate", "--config", "/nonexistent.toml"], "cannot read config", id="config-missing"),
])
def test_bad_cli_input(argv, match, capsys):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2 and match in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_existing_output_survives_a_bad_run(tmp_path):
    out = tmp_path / "keep.json"
    out.write_text("precious")
    assert main(["simulate", "--preset", "paper-sim2", "--dt", "0.3", "--json", str(out)]) == 2
    assert out.read_text() == "precious"


def test_console_script_entry_point():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "attsync_verify.cli", "simulate", "--help"], capture_output=True,
                         text=True, check=True)
    assert "--preset" in out.stdout and "--error-estimate" in out.stdout


@pytest.mark.parametrize("content, match", [
    pytest.param("{not json", "malformed JSON", id="malformed"),
    pytest.param("[1, 2]", "no 'kind'", id="no-kind"),
    pytest.param('{"kind": "no-such-kind"}', "unknown case kind", id="unknown-kind"),
])
def test_replay_bad_case_file(content, match, tmp_path, capsys):
    case = tmp_path / "case.json"
    case.write_text(content)
    assert main(["replay", str(case)]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1


def test_check_unknown_claim_is_bad_input(capsys):
    assert main(["check", "no.such.claim"]) == 2
    assert "unknown claim or group" in capsys.readouterr().err


def test_simulate_warns_on_a_step_beyond_rk4_stability(tmp_path, capsys):
    """A step beyond RK4's sharp limit on the undelayed modes (issue 23) is refused before any run, with the
    bound; a step below it but beyond the simulator's sufficient bound (``core.system.fastest_rate``) runs and
    warns, one line."""
    cfg = tmp_path / "stiff.toml"
    body = "[network]\ntopology='star:4'\n[bodies]\ninertia=3\n[gains]\nK_D=400\n[integration]\n"
    cfg.write_text(body + "dt=0.1\nt_end=1\nsample_dt=0.1\n")
    js = tmp_path / "s.json"
    assert main(["simulate", "--config", str(cfg), "--json", str(js)]) == 2
    err = capsys.readouterr().err
    assert "dt = 0.1 is beyond RK4's stability limit" in err and "need dt <= 0.01991 s" in err and not js.exists()
    cfg.write_text(body + f"dt={1 / 52!r}\nt_end=1\nsample_dt={1 / 52!r}\n")
    assert main(["simulate", "--config", str(cfg), "--json", str(js)]) == 0
    err = capsys.readouterr().err
    assert "warning: dt=0.0192308 is beyond RK4's stability limit" in err
    assert json.loads(js.read_text())["step_ratio"] > 2.785
