"""`attsync-verify check` for the lemma and proof-step claims, in-process: JSON fields,
--list, replay of a saved counterexample, bad input."""

from __future__ import annotations

import json

import pytest

from attsync_verify.cli import main

MINE = {"model.eq3", "model.eq4", "model.trace_kinetic", "model.trace_hat", "lemma1.eq5", "lemma1.passivity",
        "lemma2.eq7", "lemma2.eq8", "proof.eq15", "proof.eq17", "proof.eq24.tree", "proof.eq25", "proof.eq26",
        "proof.eq27", "proof.eq28"}
FIELDS = ("claim", "equation", "statement", "method", "verdict", "samples", "seed", "worst_margin", "tolerance",
          "counterexample")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    path = tmp_path_factory.mktemp("check") / "out.json"
    rc = main(["check", "lemma1", "lemma2", "proof-steps", "--budget", "6", "--level", "quick", "--seed", "3",
               "--json", str(path)])
    assert rc == 0
    return {r["claim"]: r for r in json.loads(path.read_text())}


def test_json_has_every_claim_with_fields(results):
    assert MINE <= set(results)
    for r in results.values():
        for f in FIELDS:
            assert f in r, (r["claim"], f)
        assert r["verdict"] in ("proved", "holds-on-samples", "violated", "conditional", "inconclusive"), r
        assert r["seed"] == 3
    for cid in MINE:
        assert results[cid]["verdict"] != "violated", results[cid]["message"]


def test_expected_verdicts(results):
    for cid in ("model.eq3", "model.eq4", "model.trace_kinetic", "model.trace_hat", "proof.eq15", "proof.eq17",
                "proof.eq25", "proof.eq26", "proof.eq27", "lemma2.eq8_sharp", "proof.eq24.tree",
                "proof.eq24.tree.enumerated", "proof.eq28", "proof.eq28.conclusion"):
        assert results[cid]["verdict"] == "proved", cid
    for cid in ("lemma1.eq5", "lemma1.passivity", "lemma2.eq7", "lemma2.eq8"):
        assert results[cid]["verdict"] == "holds-on-samples", cid
    assert "proof.eq25.reading_b" not in results          # the print's sums rule the term-by-term reading out
    assert results["proof.eq27.reading_c"]["verdict"] == "violated"


def test_violated_counterexample_replays(results, tmp_path, capsys):
    ce = results["proof.eq27.reading_c"]["counterexample"]
    assert ce["kind"] == "exact-eq27" and results["proof.eq27.reading_c"]["certificate"] == "exact"
    f = tmp_path / "ce.json"
    f.write_text(json.dumps(ce))
    capsys.readouterr()
    assert main(["replay", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["violated"] is True and out["certificate"] == "exact"
    assert out["value"] == ce["value"] != "0"          # the same exact rational


def test_list(capsys):
    assert main(["check", "--list"]) == 0
    out = capsys.readouterr().out
    for cid in MINE | {"lemma2.eq8_sharp", "proof.eq27.reading_c", "proof.eq28.conclusion"}:
        assert cid in out
    assert all("(not checked)" not in line for line in out.splitlines() if line.split()[0] in MINE)


@pytest.mark.parametrize("argv", [["check", "lemma9"], ["check", "lemma1", "--budget", "0"], ["check", "--seed", "-1"]],
                         ids=["unknown-group", "zero-budget", "negative-seed"])
def test_bad_input_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err


@pytest.mark.parametrize("case", [{"kind": "algebraic-identity", "claim": "proof.eq26"},
                                  {"kind": "lemma2-exact", "A": [[["x"]]], "B": [[["1"]]], "t_end": "1"},
                                  {"kind": "lemma1-kinematics", "claim": "lemma1.eq5"}],
                         ids=["missing-network", "bad-rational", "missing-signals"])
def test_malformed_case_replay_exit_2(case, tmp_path, capsys):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(case))
    assert main(["replay", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and case["kind"] in err
