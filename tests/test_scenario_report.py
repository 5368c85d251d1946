"""``attsync-verify report --scenario FILE.toml`` (issue 16): a user's own system through the report's
machinery. The ring:7, T = 2 example's stability numbers equal ``attsync-verify stability --config``'s;
the page, schema and exit codes are the paper report's; bad input exits 2 before any work; and each
scenario claim rejects a deliberately wrong variant."""

from __future__ import annotations

import json
import tracemalloc
from dataclasses import replace
from pathlib import Path

import pytest

from attsync_verify.cli import main
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks.scenario import claims_for
from attsync_verify.ledger.claims import run_claim
from attsync_verify.ledger.evidence import gather
from attsync_verify.ledger.evidence.base import freeze
from attsync_verify.ledger.evidence.scenario import (ScenarioInput, draw_starts, scenario_registry, wilson_interval,
                                                     work_estimate)
from attsync_verify.ledger.sections import section_modules
from attsync_verify.report.render import load_report
from attsync_verify.sim.scenario import VerifySpec, load_scenario_file

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "ring7.toml"
STABILITY_KEYS = ("spectral_abscissa", "rightmost_roots", "zero_roots", "collocation_order", "newton_converged",
                  "convergence", "c_min_degree_scaled", "crossing_frequency", "c_min_uniform",
                  "crossing_frequency_uniform", "theorem1_c", "locally_stable", "chart", "markers")

SMALL = """\
name = "small"
[network]
topology = "path:3"
[delay]
T = 0.5
[integration]
dt = 0.05
t_end = 40
"""


@pytest.fixture(scope="module")
def ring7_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("ring7")
    rc = main(["report", "--scenario", str(EXAMPLE), "--quick", "--out", str(out)])
    return rc, out, load_report(out / "report.json")


def _section(doc: dict) -> dict:
    (sec,) = doc["sections"]
    assert sec["id"] == "scenario" and sec["status"] == "ok", sec.get("error")
    return sec["content"]


# ----------------------------------------------------------------------------- the done-criterion

def test_stability_numbers_equal_the_stability_command(ring7_report, tmp_path, capsys):
    rc, out, doc = ring7_report
    assert rc == 0
    f = tmp_path / "stability.json"
    assert main(["stability", "--config", str(EXAMPLE), "--json", str(f)]) == 0
    st = json.loads(f.read_text())
    vals = _section(doc)["values"]["stability"]
    for key in STABILITY_KEYS:
        assert vals[key] == st[key], key
    assert vals["delays"] == st["chart_grid"]["delays"]
    assert st["scenario"]["network"]["name"] == "ring:7" and st["scenario"]["delay"] == 2.0
    # and the page shows them (prose: 6 significant digits)
    page = (out / "index.html").read_text()
    for key in ("spectral_abscissa", "c_min_degree_scaled", "c_min_uniform"):
        assert f"{st[key]:.6g}" in page, key
    heat = next(f for f in _section(doc)["figures"] if f["kind"] == "heatmap")
    assert len(heat["z"]) == len(st["chart_grid"]["c_values"]) and len(heat["x"]) == len(st["chart_grid"]["delays"])


def test_the_page_has_the_report_schema_and_reads_as_a_scenario_report(ring7_report, tmp_path):
    rc, out, doc = ring7_report
    h = doc["header"]
    assert h["title"] == "attsync-verify: scenario report, ring7" and h["exit_code"] == 0
    assert h["scenario"] == {"name": "ring7", "file": str(EXAMPLE)}
    assert h["budget"]["samples"] == 17 and h["jobs"] == 1
    assert [c["claim"] for c in doc["ledger"]["claims"]] == ["scenario.local_stability", "scenario.theorem2",
                                                             "scenario.W_nonincreasing"]
    for c in doc["ledger"]["claims"]:
        assert c["source"] in ("paper", "finding") and c["samples"] >= 1
    assert sum(h["summary"].values()) == 3
    content = _section(doc)
    assert {t["title"].split(":")[0] for t in content["tables"]} >= {"Every run"}
    assert [f["id"] for f in content["figures"]] == ["scenario-stability-chart", "scenario-initial-condition",
                                                     "scenario-random-starts"]
    assert doc["reproducibility"]["scenario_file"]["text"] == EXAMPLE.read_text()
    assert f"attsync-verify report --quick --scenario {EXAMPLE} --out {out}" in doc["reproducibility"]["commands"]
    page = (out / "index.html").read_text()
    assert "<h3>Recommendation</h3>" in page and page.count("Not available in this version:") == 2
    assert "(issue 13)" in page and "(issue 14)" in page
    # the page is rebuilt from its JSON alone, byte for byte
    assert main(["render", str(out / "report.json"), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "index.html").read_text() == page


def test_ring7_content(ring7_report):
    """What the example shows (seed 0): locally stable, c_min against both rules, a basin estimate."""
    _, _, doc = ring7_report
    v = _section(doc)["values"]
    c, r, b = v["conditions"], v["recommendation"], v["basin"]
    assert not c["is_tree"] and c["cycle_rank"] == 1 and c["theorem1_rule_met"] and c["W_rule_met"]
    assert c["initial_assumption_holds"] and c["initial_max_pair_angle_deg"] < 80
    assert r["degree"]["theorem1_c"] == 40.0 and r["degree"]["W_c"] == 37.5 and r["degree"]["current_c"] == 40.0
    assert r["degree"]["c_min"] < r["degree"]["W_c"] < r["degree"]["theorem1_c"]
    assert b["starts"] == 16 and b["synchronized"] + b["twisted"] == 16
    assert b["wilson_lo"] < b["fraction"] < b["wilson_hi"]
    assert v["runs"]["ic_synchronized"]


def test_saved_cases_replay(ring7_report, capsys):
    _, out, doc = ring7_report
    cases = sorted((out / "cases").glob("*.json"))
    assert cases, "the twisted runs are saved as replayable cases"
    capsys.readouterr()
    assert main(["replay", str(cases[0])]) == 0
    text = capsys.readouterr().out
    assert "state: equilibrium" in text and "matches_saved: True" in text


def test_the_paper_report_never_lists_the_scenario_section():
    assert "scenario" not in [m.SECTION_ID for m in section_modules()]
    assert [m.SECTION_ID for m in section_modules("scenario")] == ["scenario"]


def test_quick_and_default_verdicts_agree():
    import attsync_verify as av

    data = {"network": {"topology": "ring:4"}, "delay": {"T": 0.5}, "integration": {"dt": 0.05, "t_end": 40},
            "verify": {"delays": [0.5, 1.0], "starts": 3}}
    q, d = av.verify(data, level="quick"), av.verify(data, level="default")
    assert q.verdicts == d.verdicts
    assert q.values["stability"] == d.values["stability"] and q.values["basin"] == d.values["basin"]


# ----------------------------------------------------------------------------- bad input

BAD = {
    "unknown-verify-key": ("[verify]\nsamples = 3\n", "unknown key 'samples' in [verify]"),
    "starts-negative": ("[verify]\nstarts = -1\n", "[verify] starts must be an integer in 0..1000"),
    "starts-bool": ("[verify]\nstarts = true\n", "[verify] starts must be an integer"),
    "starts-too-many": ("[verify]\nstarts = 1001\n", "[verify] starts must be an integer in 0..1000"),
    "distribution": ("[verify]\ndistribution = \"gauss\"\n", "[verify] distribution must be one of haar, cone"),
    "cone-deg-with-haar": ("[verify]\ncone_deg = 30\n", "cone_deg applies only to distribution = \"cone\""),
    "cone-deg-zero": ("[verify]\ndistribution = \"cone\"\ncone_deg = 0\n", "[verify] cone_deg must be in (0, 180]"),
    "delays-empty": ("[verify]\ndelays = []\n", "[verify] delays must be a non-empty list"),
    "delays-duplicate": ("[verify]\ndelays = [1, 1.0]\n", "[verify] delays: duplicate delay"),
    "delays-too-long": ("[verify]\ndelays = [25]\n", "beyond the supported range"),
    "delays-negative": ("[verify]\ndelays = [-1]\n", "[verify] delays must be positive"),
    "delays-string": ("[verify]\ndelays = \"1,2\"\n", "[verify] delays must be a non-empty list"),
    "verify-not-a-table": ("verify = 3\n", "[verify] must be a table"),
}


def _write(tmp_path: Path, extra: str, base: str = SMALL) -> Path:
    if extra.startswith("verify ="):
        text = extra + base
    else:
        text = base + extra
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_scenario_input_exits_2_before_any_work(name, tmp_path, capsys):
    extra, message = BAD[name]
    f = _write(tmp_path, extra)
    out = tmp_path / "out"
    assert main(["report", "--scenario", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("attsync-verify: error: ") and message in err, err
    assert not out.exists()
    # the same file is bad for simulate too (one file, one validation)
    assert main(["simulate", "--config", str(f), "--t-end", "1"]) == 2


@pytest.mark.parametrize("base, message", [
    (SMALL.replace("dt = 0.05", "dt = 0.5"), "must be at most T/2"),
    (SMALL.replace("t_end = 40", "t_end = 40000") + "[verify]\nstarts = 1000\n", "GB"),
    (SMALL.replace("topology = \"path:3\"", "topology = \"ring:1\""), "[network]"),
], ids=["dt-equals-T", "memory", "bad-network"])
def test_what_a_report_needs_beyond_a_valid_scenario(base, message, tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(base)
    assert main(["report", "--scenario", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_missing_file_and_paper_selection_are_refused(tmp_path, capsys):
    assert main(["report", "--scenario", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o")]) == 2
    f = tmp_path / "s.toml"
    f.write_text(SMALL)
    cfg = tmp_path / "cfg.toml"
    cfg.write_text("[run]\nclaims = [\"lemma1\"]\n")
    capsys.readouterr()
    assert main(["report", "--scenario", str(f), "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    assert "--scenario: [run] claims and sections" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_valid_verify_table_leaves_simulate_unchanged(tmp_path, capsys):
    plain, with_verify = tmp_path / "a.toml", tmp_path / "b.toml"
    plain.write_text(SMALL)
    with_verify.write_text(SMALL + "[verify]\nstarts = 3\ndistribution = \"cone\"\ncone_deg = 30\ndelays = [0.5]\n")
    ja, jb = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["simulate", "--config", str(plain), "--t-end", "2", "--json", str(ja)]) == 0
    assert main(["simulate", "--config", str(with_verify), "--t-end", "2", "--json", str(jb)]) == 0
    a, b = json.loads(ja.read_text()), json.loads(jb.read_text())
    a["scenario"].pop("name"), b["scenario"].pop("name")
    assert a == b
    sc, spec = load_scenario_file(with_verify)
    assert spec == VerifySpec(delays=(0.5,), starts=3, distribution="cone", cone_deg=30.0)


# ----------------------------------------------------------------------------- the parts

def test_starts_are_seeded_per_index_and_respect_the_cone():
    import numpy as np

    from attsync_verify.analysis.theorem2 import pair_margins

    a = draw_starts(5, VerifySpec(starts=4), seed=3)
    b = draw_starts(5, VerifySpec(starts=6), seed=3)
    np.testing.assert_array_equal(a, b[:4])  # adding starts never changes the earlier ones
    assert not np.allclose(draw_starts(5, VerifySpec(starts=4), seed=4), a)
    cone = draw_starts(6, VerifySpec(starts=20, distribution="cone", cone_deg=30.0), seed=0)
    M = pair_margins(cone)  # every pair within 2 x 30 deg: 2 cos(60 deg) = 1
    assert M.min() >= 1.0 - 1e-12


@pytest.mark.parametrize("k, n, lo, hi", [(0, 10, 0.0, 0.2775), (10, 10, 0.7225, 1.0), (5, 10, 0.2366, 0.7634),
                                          (1, 1, 0.2065, 1.0)])
def test_wilson_interval_known_values(k, n, lo, hi):
    a, b = wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=1e-4) and b == pytest.approx(hi, abs=1e-4)


def test_work_estimate_bounds_the_measured_peak(ring7_evidence):
    """The refusal is by an estimate made before any allocation: it must bound what the runs
    really allocate (numpy's traced peak), without being wildly pessimistic."""
    inp, _, _, peak = ring7_evidence
    est = work_estimate(inp.scenario, inp.spec)
    assert peak <= est <= 3 * peak, (peak, est)
    assert work_estimate(inp.scenario, replace(inp.spec, starts=160)) > 3 * est


# ----------------------------------------------------------------------------- mutants: each claim can fail

@pytest.fixture(scope="module")
def ring7_evidence():
    sc, spec = load_scenario_file(EXAMPLE)
    inp = ScenarioInput.build(sc, spec, path=str(EXAMPLE))
    budget = Budget(samples=17, seed=0, level="quick")
    reg = scenario_registry(inp)
    ev = gather(["scenario_conditions"], budget, reg)
    gather(["scenario_input"], budget, reg)
    tracemalloc.start()
    try:
        ev = gather(["scenario_runs"], budget, reg, have=ev)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return inp, budget, ev, peak


def _claim(inp, cid):
    return next(c for c in claims_for(inp) if c.id == cid)


def test_theorem2_check_flags_a_twisted_run_whose_assumption_is_said_to_hold(ring7_evidence):
    """Mutant: a twisted run relabelled as keeping Theorem 2's assumption is a counterexample to
    Theorem 2; the check must confirm it at dt, dt/2, dt/4 and say violated (with a replayable case)."""
    inp, budget, ev, _ = ring7_evidence
    claim = _claim(inp, "scenario.theorem2")
    assert run_claim(claim, budget, ev).verdict == "holds-on-samples"
    runs = ev["scenario_runs"]
    recs = [dict(r) for r in runs.records]
    k = next(i for i, r in enumerate(recs) if r["twisted_q"] == 1)
    recs[k]["assumption"] = {**recs[k]["assumption"], "held_throughout": True}
    bad = {**ev, "scenario_runs": replace(runs, records=freeze(recs))}
    res = run_claim(claim, budget, bad)
    assert res.verdict == "violated" and res.certificate == "numerical"
    ce = res.counterexample
    assert ce["kind"] == "search-case" and ce["persistence"]["persists"] and ce["persistence"]["exceeds_10x_error"]
    assert all(abs(a - 360 / 7) < 0.1 for a in ce["persistence"]["edge_angles_deg_final"])


def test_theorem2_check_does_not_call_an_unconfirmed_failure_a_violation(ring7_evidence):
    """Mutant: a synchronizing run mislabelled as a settled equilibrium: the confirmation reruns find
    synchronization, so the verdict is inconclusive, never holds and never violated."""
    inp, budget, ev, _ = ring7_evidence
    runs = ev["scenario_runs"]
    recs = [dict(r) for r in runs.records]
    recs[0]["sync"] = {**recs[0]["sync"], "synchronized": False, "settled_unsynchronized": True,
                       "state": "equilibrium"}
    bad = {**ev, "scenario_runs": replace(runs, records=freeze(recs))}
    res = run_claim(_claim(inp, "scenario.theorem2"), budget, bad)
    assert res.verdict == "inconclusive" and "had not synchronized" in res.message


def test_gains_below_c_min_are_locally_unstable_and_W_increases(tmp_path, capsys):
    """K_D,i = 8 |N_i| I on the example (c_min = 12.09): local stability is violated with a
    stability.linear counterexample and W increases (the W rule fails): both replay."""
    import tomllib

    import attsync_verify as av

    data = tomllib.loads(EXAMPLE.read_text())
    data["gains"]["K_D"] = 16.0
    r = av.verify(data, verify_table={"delays": [2.0], "starts": 0})
    local, thm, w = r.claims
    assert local["verdict"] == "violated" and local["counterexample"]["kind"] == "stability.linear"
    assert thm["verdict"] == "not-checked" and "does not apply" in thm["message"]
    assert w["verdict"] == "violated" and w["counterexample"]["kind"] == "functional-case"
    assert "miss the W rule" in w["message"]
    page = r.save(tmp_path / "low")
    capsys.readouterr()
    assert main(["replay", str(page.parent / "cases" / "scenario.local_stability.json")]) == 0
    assert "locally_stable: False" in capsys.readouterr().out


def test_theorem1_on_a_tree(tmp_path):
    import attsync_verify as av

    met = av.verify({"network": {"edges": [[1, 2], [2, 3], [2, 4]]}, "delay": {"T": 0.5},
                     "integration": {"dt": 0.05, "t_end": 80}, "verify": {"delays": [0.5], "starts": 3}})
    assert met.verdicts == {"scenario.local_stability": "holds-on-samples", "scenario.theorem1": "holds-on-samples",
                            "scenario.W_nonincreasing": "holds-on-samples"}
    assert met.claims[1]["samples"] == 4 and "3/N = 0.75" in met.claims[1]["message"]
    below = av.verify({"network": {"topology": "path:3"}, "delay": {"T": 0.5}, "gains": {"K_D": 1.0},
                       "integration": {"dt": 0.05, "t_end": 40}, "verify": {"delays": [0.5], "starts": 0}})
    assert below.verdicts["scenario.theorem1"] == "not-checked"
    assert "Theorem 1 does not apply" in below.claims[1]["message"]
    assert below.values["basin"]["starts"] == 0 and below.values["basin"]["fraction"] is None


def test_an_edge_list_network_gives_replayable_cases():
    """A scenario whose [network] is an edge list (name "edges") still saves cases that replay."""
    from attsync_verify.ledger.checks.scenario import run_case
    from attsync_verify.ledger.checks.theorem2 import replay_case
    from attsync_verify.sim.scenario import scenario_from_dict

    sc = scenario_from_dict({"network": {"edges": [[1, 2], [2, 3], [3, 1]]}, "delay": {"T": 0.5},
                             "integration": {"dt": 0.05, "t_end": 20}}, name="triangle")
    inp = ScenarioInput.build(sc, VerifySpec(starts=0))
    assert sc.system.network.name == "edges"
    ev = gather(["scenario_runs"], Budget(samples=1, level="quick"), scenario_registry(inp))
    rec = ev["scenario_runs"].records[0]
    out = replay_case(run_case(inp, ev["scenario_runs"], rec, meets_rule=True, label="check"))
    assert out["matches_saved"] and out["graph"] == "edges"


def test_default_chart_delays_are_the_stability_commands():
    from attsync_verify.analysis.stability_chart import DEFAULT_DELAYS

    sc, _ = load_scenario_file(EXAMPLE)
    assert ScenarioInput.build(sc).delays == tuple(DEFAULT_DELAYS)
    assert ScenarioInput.build(sc, VerifySpec(delays=(3.0,))).delays == (3.0,)
