"""``attsync-verify certify``: the printed lines, the JSON keys, exit 0 whatever the verdict, exit 2 on bad input."""

from __future__ import annotations

import json

import pytest

from attsync_verify.cli import main

RING = """
name = "{name}"
[network]
topology = "{topology}"
[gains]
k_v = 5
k_P = 20
P = {P}
K_D = {K_D}
[initial]
seed = 1
max_angle_deg = {angle}
"""


def test_paper_sim2(tmp_path, capsys):
    js = tmp_path / "c.json"
    assert main(["certify", "--preset", "paper-sim2", "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "W(0) = 93.2579" in out and "certified: false" in out and "threshold 40" in out
    rec = json.loads(js.read_text())
    for key in ("W0", "certificates", "certified", "largest_certified_cone_deg", "W0_terms", "rule", "scenario"):
        assert key in rec, key
    assert rec["W0"] == pytest.approx(93.2579, abs=1e-4) == pytest.approx(rec["W0_terms"]["V0"])
    assert rec["certified"] is False and rec["largest_certified_cone_deg"] == pytest.approx(26.5651, abs=1e-4)
    names = [c["name"] for c in rec["certificates"]]
    assert names == ["T1-tree", "T2-diameter", "T2-level", "ball-radius", "ball-level"]
    for c in rec["certificates"]:
        assert set(c) >= {"name", "threshold", "certified", "margin"} and c["certified"] is False and c["margin"] < 0


@pytest.mark.parametrize("topology", ["ring:5", "ring:8", "paper-tree"])
def test_small_angle_starts_certify(tmp_path, capsys, topology):
    cfg = tmp_path / "s.toml"
    cfg.write_text(RING.format(name="small", topology=topology, P=5, K_D='"theorem1"', angle=8))
    js = tmp_path / "s.json"
    assert main(["certify", "--config", str(cfg), "--json", str(js)]) == 0
    rec = json.loads(js.read_text())
    assert rec["certified"] is True and "certified: true" in capsys.readouterr().out


def test_gains_below_the_rule_are_not_an_error(tmp_path, capsys):
    cfg = tmp_path / "below.toml"
    cfg.write_text(RING.format(name="below", topology="ring:5", P=5, K_D=0, angle=5))
    assert main(["certify", "--config", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "certified: false (gains below the W rule" in out and "largest certified cone: none" in out


def test_w_max_shrinks_the_cone(tmp_path):
    import numpy as np

    from attsync_verify.core.system import PAPER_INERTIA

    js = tmp_path / "w.json"
    assert main(["certify", "--preset", "paper-sim2", "--w-max", "0.3", "--json", str(js)]) == 0
    kinetic = 0.5 * 0.3 ** 2 * 6 * np.linalg.eigvalsh(PAPER_INERTIA)[-1]
    expect = np.degrees(0.5 * np.arccos(1 - (40.0 - kinetic) / (20.0 * 5)))
    assert json.loads(js.read_text())["largest_certified_cone_deg"] == pytest.approx(expect, rel=1e-12)


def _bad(tmp):
    disc = tmp / "disc.toml"
    disc.write_text('[network]\nedges = [[1, 2], [3, 4]]\n')
    bad_toml = tmp / "bad.toml"
    bad_toml.write_text("[network\n")
    return {
        "disconnected": (["--config", str(disc)], "disconnected"),
        "malformed-toml": (["--config", str(bad_toml)], ""),
        "missing-config": (["--config", str(tmp / "nope.toml")], ""),
        "unknown-preset": (["--preset", "paper-sim9"], "invalid choice"),
        "both-sources": (["--preset", "paper-sim2", "--config", str(disc)], "not allowed"),
        "negative-w-max": (["--preset", "paper-sim2", "--w-max", "-1"], "--w-max"),
        "nan-w-max": (["--preset", "paper-sim2", "--w-max", "nan"], "--w-max"),
        "json-dir-missing": (["--preset", "paper-sim2", "--json", str(tmp / "no" / "x.json")], "does not exist"),
    }


@pytest.mark.parametrize("name", ["disconnected", "malformed-toml", "missing-config", "unknown-preset", "both-sources",
                                  "negative-w-max", "nan-w-max", "json-dir-missing"])
def test_bad_input_exits_2_with_one_line(name, tmp_path, capsys):
    argv, text = _bad(tmp_path)[name]
    assert main(["certify", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and text in err and "Traceback" not in err
    assert not list(tmp_path.glob("**/*.json"))
