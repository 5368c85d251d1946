"""``attsync-verify report --scenario FILE.toml`` (issue 16): a user's own system through the report's
machinery. The ring:7, T = 2 example's stability numbers equal ``attsync-verify stability --config``'s,
its certificate numbers ``attsync-verify certify --config``'s and its twisted states' numbers
``attsync-verify stability --config --equilibrium twisted:Q``'s; the page, schema and exit codes are the
paper report's; bad input exits 2 before any work; and each scenario claim rejects a deliberately
wrong variant."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from attsync_verify.cli import main
from attsync_verify.io import dumps
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks.scenario import REFERENCE_SCENARIO, SPECS, claims_for
from attsync_verify.ledger.claims import run_claim
from attsync_verify.ledger.evidence import gather
from attsync_verify.ledger.evidence.cyclic import wilson as wilson_interval
from attsync_verify.ledger.evidence.scenario import ScenarioInput, scenario_registry, work_estimate
from attsync_verify.ledger.evidence.scenario_runs import draw_starts
from attsync_verify.ledger.sections import section_modules
from attsync_verify.report.config import resolve_config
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


pytestmark = pytest.mark.xdist_group("scenario")   # one worker builds each module fixture once


STARTS = 4   # the small ring7's random starts (tests/conftest.py: ring7_small)


@pytest.fixture(scope="module")
def ring7_file(ring7_small):
    return ring7_small.file


@pytest.fixture(scope="module")
def ring7_evidence(ring7_small):
    """The session's small-ring7 evidence (tests/conftest.py): (input, budget, evidence, traced peak)."""
    return ring7_small.input, ring7_small.budget, ring7_small.evidence, ring7_small.peak


@pytest.fixture(scope="module")
def ring7_report(ring7_file, ring7_evidence, tmp_path_factory, hand_over):
    """``attsync-verify report --scenario ring7.toml --quick``, on the session's evidence."""
    out = tmp_path_factory.mktemp("ring7")
    with hand_over(ring7_evidence[2]):
        rc = main(["report", "--scenario", str(ring7_file), "--quick", "--out", str(out)])
    return rc, out, load_report(out / "report.json")


@pytest.fixture(scope="module")
def commands(ring7_file, tmp_path_factory):
    """``commands(*args)``: the JSON of ``attsync-verify ARGS --config ring7.toml --json F``, run once per args."""
    done: dict = {}
    tmp = tmp_path_factory.mktemp("commands")

    def run(*args: str) -> dict:
        if args not in done:
            f = tmp / f"{len(done)}.json"
            assert main([args[0], "--config", str(ring7_file), *args[1:], "--json", str(f)]) == 0
            done[args] = json.loads(f.read_text())
        return done[args]

    return run


def _section(doc: dict) -> dict:
    (sec,) = doc["sections"]
    assert sec["id"] == "scenario" and sec["status"] == "ok", sec.get("error")
    return sec["content"]


# ----------------------------------------------------------------------------- the done-criterion

def test_stability_numbers_equal_the_stability_command(ring7_report, commands):
    rc, out, doc = ring7_report
    assert rc == 0
    st = commands("stability")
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
    # issue 23: raw values on true log axes, a diverging scale centred on 0, the user's gains and T* marked
    assert heat["x"] == pytest.approx(st["chart_grid"]["delays"], rel=1e-5)
    assert heat["y"] == pytest.approx(st["chart_grid"]["c_values"], rel=1e-5)
    assert (heat["xscale"], heat["yscale"], heat["cmap"], heat["center"]) == ("log", "symlog", "RdBu_r", 0.0)
    assert all("[" in heat[k] for k in ("xlabel", "ylabel", "zlabel"))
    labels = {o["label"].split(" (")[0]: o for o in heat["overlays"]}
    assert labels["ring7's gains"]["x"] == [2.0]
    margin = _section(doc)["values"]["margins"]["delay"]["delay_star"]
    stars = [o for o in heat["overlays"] if o["label"].startswith("delay margin T*")]
    if margin is None:  # ring7 at its gains: no crossing on the scan (tests/test_scenario_targets.py has one)
        assert stars == []
    else:
        assert stars[0]["x"] == [pytest.approx(margin, rel=1e-5)] * 2 and f"{margin:.6g}" in stars[0]["label"]


CERTIFY_KEYS = ("W0", "W0_terms", "rule", "certificates", "certified", "reason", "largest_certified_cone_deg", "cone",
                "graph")


def test_certificate_numbers_equal_the_certify_command(ring7_report, commands):
    """Done-criterion of the wiring: the scenario section's a-priori certificate is the one that
    ``attsync-verify certify --config FILE`` prints for the same file, field for field."""
    _, out, doc = ring7_report
    ce = commands("certify")
    vals = _section(doc)["values"]["certificate"]
    for key in CERTIFY_KEYS:
        assert vals[key] == ce[key], key
    assert ce["scenario"]["network"]["name"] == "ring:7"
    page = (out / "index.html").read_text()
    assert f"W(0) = {ce['W0']:.6g}" in page and f"{ce['largest_certified_cone_deg']:.4g} deg" in page
    for e in ce["certificates"]:
        if e["threshold"] is not None:
            assert f"{e['threshold']:.7g}" in json.dumps(_section(doc)["tables"]), e["name"]


@pytest.mark.parametrize("q", [1, 2, 3])
def test_twisted_numbers_equal_the_stability_command(ring7_report, q, commands):
    """Every twisted state of the section is the one of ``attsync-verify stability --config FILE
    --equilibrium twisted:Q``: the same spectrum, zero roots and verdict."""
    _, out, doc = ring7_report
    st = commands("stability", "--equilibrium", f"twisted:{q}")
    tw = _section(doc)["values"]["twisted_stability"]
    (row,) = [r for r in tw["rows"] if r["q"] == q]
    for key in ("spectral_abscissa", "rightmost_roots", "zero_roots", "verdict", "error_estimate", "split"):
        assert row[key] == st[key], key
    assert tw["axis"] == st["equilibrium"]["twisted"]["axis"] and tw["axis_note"] == st["axis_note"]
    assert (row["verdict"] == "stable") == st["locally_stable"]
    assert f"{st['spectral_abscissa']:.6g}" in (out / "index.html").read_text()


def test_the_evidence_spectrum_is_the_stability_commands_in_full(ring7_evidence, commands):
    """The evidence keeps the whole spectrum record: every field the command prints from it."""
    _, _, ev, _ = ring7_evidence
    eq = ev["scenario_equilibria"]
    st = commands("stability", "--equilibrium", "twisted:1")
    spectrum = json.loads(dumps(eq.twisted[0].spectrum.as_dict()))
    assert spectrum == {k: v for k, v in st.items()
                        if k not in ("schema_version", "version", "scenario", "equilibrium", "locally_stable")}
    # the equilibria reached are those of the runs that settled unsynchronized, in run order
    runs = ev["scenario_runs"].runs
    assert [r.index for r in eq.reached] == [r.index for r in runs if r.sync.settled_unsynchronized]


def test_the_page_has_the_report_schema_and_reads_as_a_scenario_report(ring7_report, ring7_file, tmp_path):
    rc, out, doc = ring7_report
    h = doc["header"]
    assert h["title"] == "attsync-verify: scenario report, ring7" and h["exit_code"] == 0
    assert h["scenario"] == {"name": "ring7", "file": str(ring7_file)}
    assert h["budget"]["samples"] == STARTS + 1 and h["jobs"] == 1
    assert [c["claim"] for c in doc["ledger"]["claims"]] == ["scenario.local_stability", "scenario.theorem2",
                                                             "scenario.W_nonincreasing", "scenario.certificate",
                                                             "scenario.no_stable_twisted"]
    for c in doc["ledger"]["claims"]:
        assert c["source"] in ("paper", "finding")
        assert c["verdict"] == "not-checked" or c["samples"] >= 1
    assert sum(h["summary"].values()) == 5
    content = _section(doc)
    assert {t["title"].split(":")[0] for t in content["tables"]} >= {"Every run"}
    assert [f["id"] for f in content["figures"]] == ["scenario-stability-chart", "scenario-initial-condition",
                                                     "scenario-random-starts"]
    assert {t["title"].split(":")[0] for t in content["tables"]} >= {
        "A-priori certificates of the initial condition", "Twisted states R_i = exp(2 pi q i / n S(e_z)), w = 0",
        f"Basin estimate per final state of the {STARTS} random starts (Wilson 95% intervals)"}
    assert doc["reproducibility"]["scenario_file"]["text"] == ring7_file.read_text()
    assert f"attsync-verify report --quick --scenario {ring7_file} --out {out}" in doc["reproducibility"]["commands"]
    page = (out / "index.html").read_text()
    assert "<h3>Recommendation</h3>" in page and "Not available" not in page and "not available" not in page
    assert "not a single cycle" not in page  # a ring is one: its twisted states apply
    assert "<h3>A-priori certificate of the initial condition</h3>" in page
    assert "<h3>Twisted equilibria and the basin of each final state</h3>" in page
    # the page is rebuilt from its JSON alone, byte for byte
    assert main(["render", str(out / "report.json"), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "index.html").read_text() == page


def test_ring7_content(ring7_report):
    """What the example shows (seed 0, its first STARTS random starts): locally stable, c_min against both rules, a
    basin estimate."""
    _, _, doc = ring7_report
    v = _section(doc)["values"]
    c, r, b = v["conditions"], v["recommendation"], v["basin"]
    assert not c["is_tree"] and c["cycle_rank"] == 1 and c["theorem1_rule_met"] and c["W_rule_met"]
    assert c["initial_assumption_holds"] and c["initial_max_pair_angle_deg"] < 80
    assert r["degree"]["theorem1_c"] == 40.0 and r["degree"]["W_c"] == 37.5 and r["degree"]["current_c"] == 40.0
    assert r["degree"]["c_min"] < r["degree"]["W_c"] < r["degree"]["theorem1_c"]
    assert b["starts"] == STARTS and b["synchronized"] + b["twisted"] == STARTS
    assert b["wilson_lo"] < b["fraction"] < b["wilson_hi"]
    assert v["runs"]["ic_synchronized"]
    # the a-priori certificate: W(0) = V(0) at rest, above every threshold; the cone by the level set
    cert = v["certificate"]
    assert cert["W0"] == pytest.approx(v["runs"]["ic_V0"], rel=1e-12) and not cert["certified"]
    assert cert["rule"]["status"] == "strict" and cert["runs_certified"] == 0
    assert cert["best_certificate"] == "T2-level" and cert["W0"] > cert["best_threshold"]
    assert cert["cone"]["certificate"] == "T2-level" and 0 < cert["largest_certified_cone_deg"] < 90
    assert r["certified_cone_deg"] == cert["largest_certified_cone_deg"] and not r["initial_condition_certified"]
    # the twisted states: q = 1 stable, q = 2, 3 unstable, each certified in ball arithmetic
    tw = v["twisted_stability"]
    assert tw["applies"] and tw["label_order"]
    assert [(t["q"], t["verdict"], t["certificate"]["kind"], t["certificate"]["certified"]) for t in tw["rows"]] == [
        (1, "stable", "argument principle", True), (2, "unstable", "krawczyk", True),
        (3, "unstable", "krawczyk", True)]
    assert tw["stable"] == [1] and all(t["zero_roots"]["count"] == 5 for t in tw["rows"])
    # where the starts went: the basin per final state adds up, and the twisted starts reached twisted:1
    eq = v["equilibria"]
    counts = {row["key"]: row["count"] for row in eq["rows"]}
    assert sum(counts.values()) == STARTS and counts["synchronized"] == b["synchronized"]
    assert counts["twisted:1"] == b["twisted"] and counts["unsettled"] == 0
    t1 = next(row for row in eq["rows"] if row["key"] == "twisted:1")
    assert t1["wilson_lo"] < t1["fraction"] < t1["wilson_hi"] and t1["verdicts"] == ["stable"]
    assert t1["abscissa_max"] < 0 and eq["initial_condition"] == "synchronized"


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


def test_quick_and_default_verdicts_agree(hand_over):
    """The scenario's evidence reads only the budget's seed (never its level or samples: watched here while it is
    computed), so it is computed once; the report is then built at quick and at default from it, and what
    depends on the level (the [verify] starts, the checks, the section) must agree."""
    import attsync_verify as av
    from attsync_verify.api import resolve

    data = {"network": {"topology": "ring:4"}, "delay": {"T": 0.5}, "integration": {"dt": 0.05, "t_end": 40},
            "verify": {"delays": [0.5], "starts": 3}}
    sc, spec, _, _ = resolve(data)
    inp = ScenarioInput.build(sc, spec.at_level("quick"))
    assert spec.at_level("default") == inp.spec  # the table sets the starts
    read: set = set()

    class Watched(Budget):
        def __getattribute__(self, name):
            read.add(name)
            return super().__getattribute__(name)

    budget = Watched(samples=10, seed=0, level="quick")
    read.clear()
    reg = scenario_registry(inp)
    ev = gather(sorted(reg), budget, reg)
    assert {x for x in read if not x.startswith("__")} <= {"seed", "rng"}, read
    with hand_over(ev):
        q, d = av.verify(data, level="quick"), av.verify(data, level="default")
    assert (q.document["header"]["level"], d.document["header"]["level"]) == ("quick", "default")
    assert q.verdicts == d.verdicts
    assert q.values["stability"] == d.values["stability"] and q.values["basin"] == d.values["basin"]
    for key in ("certificate", "twisted_stability", "equilibria"):
        assert q.values[key] == d.values[key], key
    # ring:4: the one twisted state has 90 deg edges, degenerate (exact rank of Delta(0)): undecided
    assert q.verdicts["scenario.no_stable_twisted"] == "inconclusive"
    (row,) = q.values["twisted_stability"]["rows"]
    assert row["verdict"] == "degenerate" and row["certificate"]["kind"] == "exact rank of Delta(0)"
    assert row["certificate"]["certified"] and row["certificate"]["nullity"] == 8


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


def test_a_valid_verify_table_leaves_simulate_unchanged(tmp_path):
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

    from attsync_verify.analysis.theorem2 import pair_margins

    a = draw_starts(5, VerifySpec(starts=4), Budget(seed=3))
    b = draw_starts(5, VerifySpec(starts=6), Budget(seed=3))
    np.testing.assert_array_equal(a, b[:4])  # adding starts never changes the earlier ones
    assert not np.allclose(draw_starts(5, VerifySpec(starts=4), Budget(seed=4)), a)
    cone = draw_starts(6, VerifySpec(starts=20, distribution="cone", cone_deg=30.0), Budget(seed=0))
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

def _claim(inp, cid):
    return next(c for c in claims_for(inp) if c.id == cid)


def _ledger(scenario, *kinds: str, verify_table: dict | None = None, first: int | None = None):
    """What :func:`attsync_verify.verify` (default level, seed 0) puts in the ledger, without the section and the
    page: the input it builds, the evidence its claims require (plus ``kinds``) and each claim's result, by id, in
    ledger order (``first``: the first claims only). The other kinds (margins, what to change) feed the section
    only."""
    from attsync_verify.api import resolve
    from attsync_verify.ledger.evidence.scenario import validate_for_report
    from attsync_verify.sim.scenario import verify_spec_from_dict

    sc, spec, path, text = resolve(scenario)
    if verify_table is not None:
        spec = verify_spec_from_dict(verify_table)
    spec = spec.at_level("default")
    validate_for_report(sc, spec)
    inp = ScenarioInput.build(sc, spec, path=path, text=text)
    budget = resolve_config(level="default", seed=0, jobs=1).budget()
    claims = claims_for(inp)[:first]
    ev = gather(sorted({n for c in claims for n in c.requires} | set(kinds)), budget, scenario_registry(inp))
    return inp, ev, {c.id: run_claim(c, budget, ev) for c in claims}


MUTANTS = [(c.id, m.name) for c in SPECS for m in c.mutants]


@pytest.fixture(scope="module")
def mutant_results(ring7_evidence):
    """Each declared mutant's result on the reference scenario, computed once (claim id, mutant name) -> result."""
    inp, budget, ev, _ = ring7_evidence
    out = {}
    for c in claims_for(inp):
        for m in c.mutants:
            out[c.id, m.name] = c.check(budget, **{n: ev[n] for n in c.requires}, **m.variant)
    return out


def test_the_mutants_are_stated_for_the_example():
    assert (ROOT / REFERENCE_SCENARIO) == EXAMPLE
    ids = {c.id for c in claims_for(ScenarioInput.build(load_scenario_file(EXAMPLE)[0]))}
    assert {cid for cid, _ in MUTANTS} <= ids


@pytest.mark.parametrize("cid, name", MUTANTS, ids=[f"{c}/{n}" for c, n in MUTANTS])
def test_every_declared_mutant_gives_its_verdict(cid, name, mutant_results):
    """Every mutant a scenario spec declares makes its check give the verdict it expects (DESIGN.md: a check
    that cannot fail is a defect), on the reference scenario."""
    spec = next(c for c in SPECS if c.id == cid)
    mutant = next(m for m in spec.mutants if m.name == name)
    res = mutant_results[cid, name]
    assert res.verdict in mutant.expect, f"{cid} with {name!r} ({mutant.why}) gave {res.verdict}: {res.message}"


def test_every_proved_claim_of_the_example_has_a_mutant_that_breaks_it(ring7_report, mutant_results):
    _, _, doc = ring7_report
    for row in doc["ledger"]["claims"]:
        if row["verdict"] == "proved":
            assert any(mutant_results[row["claim"], m.name].verdict != "proved"
                       for m in next(c for c in SPECS if c.id == row["claim"]).mutants), row["claim"]


def test_theorem2_check_flags_a_twisted_run_whose_assumption_is_said_to_hold(ring7_evidence, mutant_results):
    """Mutant: a twisted run relabelled as keeping Theorem 2's assumption is a counterexample to
    Theorem 2; the check must confirm it at dt, dt/2, dt/4 and say violated (with a replayable case)."""
    inp, budget, ev, _ = ring7_evidence
    claim = _claim(inp, "scenario.theorem2")
    assert run_claim(claim, budget, ev).verdict == "holds-on-samples"
    res = mutant_results["scenario.theorem2", "a run that settled at a twisted state said to keep the assumption"]
    assert res.verdict == "violated" and res.certificate == "numerical"
    ce = res.counterexample
    assert ce["kind"] == "search-case" and ce["persistence"]["persists"] and ce["persistence"]["exceeds_10x_error"]
    assert all(abs(a - 360 / 7) < 0.1 for a in ce["persistence"]["edge_angles_deg_final"])


def test_theorem2_check_does_not_call_an_unconfirmed_failure_a_violation(mutant_results):
    """Mutant: a synchronizing run mislabelled as a settled equilibrium: the confirmation reruns find
    synchronization, so the verdict is inconclusive, never holds and never violated."""
    res = mutant_results["scenario.theorem2", "the initial condition said to settle unsynchronized"]
    assert res.verdict == "inconclusive" and "had not synchronized" in res.message


def test_gains_below_c_min_are_locally_unstable_and_W_increases(tmp_path, capsys):
    """K_D,i = 8 |N_i| I on the example (c_min = 12.09): local stability is violated with a
    stability.linear counterexample and W increases (the W rule fails): the saved case replays.
    (40 s of the example's 120: W rises within it.)"""
    data = _ring7_data()
    data["gains"]["K_D"] = 16.0
    data["integration"]["t_end"] = 40
    _, ev, res = _ledger(data, "scenario_recommendation", verify_table={"delays": [2.0], "starts": 0}, first=4)
    local, thm, w, cert = res.values()  # in ledger order; on a ring the second is Theorem 2's
    assert local.verdict == "violated" and local.counterexample["kind"] == "stability.linear"
    assert thm.verdict == "not-checked" and "does not apply" in thm.message
    assert w.verdict == "violated" and w.counterexample["kind"] == "functional-case"
    assert "miss the W rule" in w.message
    # gains below the W rule are not an error: no certificate applies, and the report says why
    assert cert.verdict == "not-checked" and "gains below the W rule" in cert.message
    c = ev["scenario_certificate"].initial
    assert c.rule_status == "below" and not c.certified and c.largest_certified_cone_deg is None
    assert "gains below the W rule" in c.reason and ev["scenario_recommendation"].certified_cone_deg is None
    case = tmp_path / "scenario.local_stability.json"  # what the report saves as cases/scenario.local_stability.json
    case.write_text(dumps(local.counterexample))
    capsys.readouterr()
    assert main(["replay", str(case)]) == 0
    assert "locally_stable: False" in capsys.readouterr().out


def _ring7_data(**initial):
    """The example's tables (``initial`` replacing its seed and cone)."""
    import tomllib

    data = tomllib.loads(EXAMPLE.read_text())
    if initial:
        kept = {k: v for k, v in data["initial"].items() if k not in ("seed", "max_angle_deg")}
        data["initial"] = {**kept, **initial}
    return data


def test_twisted_claim_is_violated_by_the_stable_twisted_state_and_replays(ring7_report, capsys):
    """ring7's twisted:1 is a locally stable equilibrium: an exact object (the sympy-proved twisted state)
    whose root count is certified in ball arithmetic, so the claim is violated with certificate exact;
    the saved case replays to the same verdict."""
    _, out, doc = ring7_report
    row = next(c for c in doc["ledger"]["claims"] if c["claim"] == "scenario.no_stable_twisted")
    assert row["verdict"] == "violated" and row["certificate"] == "exact"
    ce = row["counterexample"]
    assert ce["kind"] == "scenario.twisted" and ce["q"] == 1 and ce["axis"] == [0.0, 0.0, 1.0]
    assert ce["expected"]["certificate"]["kind"] == "argument principle"
    capsys.readouterr()
    assert main(["replay", str(out / "cases" / "scenario.no_stable_twisted.json")]) == 0
    text = capsys.readouterr().out
    assert "verdict: stable" in text and "certified: True" in text and "matches_saved: True" in text


def test_twisted_check_mutants(mutant_results):
    """Mutants: a stable twisted state relabelled unstable must not pass (its abscissa is negative), and
    a stable state without its ball-arithmetic certificate is violated numerically, not exactly."""
    res = mutant_results["scenario.no_stable_twisted", "the stable winding said unstable"]
    assert res.verdict == "inconclusive" and "twisted:1" in res.message
    res = mutant_results["scenario.no_stable_twisted", "the stable winding without its enclosure"]
    assert res.verdict == "violated" and res.certificate == "numerical"
    # only the unstable ones: every one certified by a Krawczyk root, so the claim is proved
    res = mutant_results["scenario.no_stable_twisted", "the stable winding left out"]
    assert res.verdict == "proved" and res.certificate == "exact" and "anisotropic" in res.message


def test_local_stability_mutant_is_not_certified(ring7_evidence, mutant_results):
    """The ball-arithmetic count can fail: asked to confirm an abscissa 3x further left than the spectrum's, it
    counts the six rightmost roots too and the claim is not proved."""
    inp, budget, ev, _ = ring7_evidence
    assert run_claim(_claim(inp, "scenario.local_stability"), budget, ev).verdict == "proved"
    res = mutant_results["scenario.local_stability", "the abscissa claimed 3x further left"]
    assert res.verdict == "holds-on-samples" and "not certified in ball arithmetic" in res.message
    assert res.details["ball_arithmetic"]["zeros_in_half_plane"] == 9


def test_twisted_claim_holds_on_a_ring_without_a_stable_twisted_state():
    """ring:3's one twisted state is unstable, certified: the claim is proved, and a triangle is a single cycle (the
    page's twisted part applies; the ring7 page shows that the page follows ``applies``)."""
    _, ev, res = _ledger({"network": {"topology": "ring:3"}, "delay": {"T": 1.0},
                          "integration": {"dt": 0.05, "t_end": 20}, "verify": {"delays": [1.0], "starts": 0}})
    assert res["scenario.no_stable_twisted"].verdict == "proved"
    eq = ev["scenario_equilibria"]
    (row,) = eq.twisted
    assert row.spectrum.verdict == "unstable" and row.certificate.certified
    assert eq.order is not None  # the section's "applies"


def test_a_certified_initial_condition_holds():
    """Every body within 10 deg of the identity: W(0) is below the level-set threshold, the initial
    condition is certified, and its run keeps the assumption and synchronizes."""
    _, ev, res = _ledger(_ring7_data(seed=0, max_angle_deg=10), "scenario_recommendation",
                         verify_table={"delays": [2.0], "starts": 0}, first=4)
    cert = res["scenario.certificate"]
    assert cert.verdict == "holds-on-samples" and cert.samples == 1
    assert cert.message.startswith("the initial condition is certified")
    c = ev["scenario_certificate"]
    assert c.initial.certified and c.initial.W0 < c.initial.best.threshold and c.runs_certified == 1
    assert ev["scenario_recommendation"].initial_condition_certified


def _near_threshold_scenario():
    """ring7 at rest with every attitude about e_z: bodies 0 and 3 at 95 deg (Theorem 2's assumption broken
    at t = 0), the rest spread evenly along both arcs, so W(0) = k_P U is just above the level-set threshold
    k_P U_A and below twice it."""

    p = np.radians([0.0, 95 / 3, 190 / 3, 95.0, 71.25, 47.5, 23.75])
    data = _ring7_data(rotation_vectors=[[0.0, 0.0, float(x)] for x in p], history="rest")
    data["integration"] = {"dt": 0.05, "t_end": 10.0, "sample_dt": 0.5}
    from attsync_verify.sim.scenario import scenario_from_dict

    return ScenarioInput.build(scenario_from_dict(data, name="near"), VerifySpec(delays=(2.0,), starts=0))


def test_certificate_check_catches_a_threshold_twice_too_large():
    """Mutant (issue 13's): every threshold 2x too large certifies a start that breaks Theorem 2's assumption
    at t = 0; the check must say violated with a replayable certificate case. With the true thresholds the
    start is not certified and nothing is claimed."""
    inp = _near_threshold_scenario()
    budget = Budget(samples=1, seed=0, level="quick")
    ev = gather(["scenario_certificate"], budget, scenario_registry(inp))
    c = ev["scenario_certificate"].initial
    level = next(e for e in c.entries if e.name == "T2-level")
    assert level.threshold < c.W0 < 2 * level.threshold and not c.certified
    claim = _claim(inp, "scenario.certificate")
    assert run_claim(claim, budget, ev).verdict == "not-checked"
    res = claim.check(budget, **{n: ev[n] for n in claim.requires}, threshold_factor=2.0)
    assert res.verdict == "violated" and res.certificate == "numerical"
    ce = res.counterexample
    assert ce["kind"] == "certificate-case" and ce["threshold_factor"] == 2.0
    assert ce["confirmation"]["guarantee_broken"] and ce["guarantee_key"] == "assumption"


def test_theorem1_on_a_tree():
    _, ev, res = _ledger({"network": {"edges": [[1, 2], [2, 3], [2, 4]]}, "delay": {"T": 0.5},
                          "integration": {"dt": 0.05, "t_end": 80}, "verify": {"delays": [0.5], "starts": 3}},
                         "scenario_equilibria")
    assert {k: r.verdict for k, r in res.items()} == {
        "scenario.local_stability": "proved", "scenario.theorem1": "holds-on-samples",
        "scenario.W_nonincreasing": "holds-on-samples", "scenario.certificate": "not-checked"}
    # a tree has no twisted states; its certificate is T1-tree's 2 k_P, which W(0) = 44.7 exceeds
    c = ev["scenario_certificate"].initial
    assert c.best.name == "T1-tree" and c.best.threshold == 40.0 and c.W0 > 40.0
    assert ev["scenario_equilibria"].order is None and ev["scenario_equilibria"].twisted == ()
    # the initial condition is one fixed point, the 3 random starts i.i.d. draws: a 3/N for those only
    thm = res["scenario.theorem1"]
    msg = thm.message
    assert thm.samples == 4 and thm.details["sampling"]["kind"] == "mixed"
    assert "initial condition: 1 grid points" in msg and "3 random draws (3/N = 1)" in msg and "no pooled" in msg
    _, ev, res = _ledger({"network": {"topology": "path:3"}, "delay": {"T": 0.5}, "gains": {"K_D": 1.0},
                          "integration": {"dt": 0.05, "t_end": 40}, "verify": {"delays": [0.5], "starts": 0}})
    assert res["scenario.theorem1"].verdict == "not-checked"
    assert "Theorem 1 does not apply" in res["scenario.theorem1"].message
    assert ev["scenario_runs"].basin.starts == 0 and ev["scenario_runs"].basin.fraction is None


def test_an_edge_list_network_gives_replayable_cases():
    """A scenario whose [network] is an edge list (name "edges") still saves cases that replay."""
    from attsync_verify.ledger.checks.theorem2 import replay_case
    from attsync_verify.ledger.evidence.scenario_runs import search_case
    from attsync_verify.sim.scenario import scenario_from_dict

    sc = scenario_from_dict({"network": {"edges": [[1, 2], [2, 3], [3, 1]]}, "delay": {"T": 0.5},
                             "integration": {"dt": 0.05, "t_end": 20}}, name="triangle")
    inp = ScenarioInput.build(sc, VerifySpec(starts=0))
    assert sc.system.network.name == "edges"
    ev = gather(["scenario_runs"], Budget(samples=1, level="quick"), scenario_registry(inp))
    run = ev["scenario_runs"].runs[0]
    out = replay_case(search_case(inp.scenario, ev["scenario_runs"], run, meets_rule=True, label="check"))
    assert out["matches_saved"] and out["graph"] == "edges"


def test_default_chart_delays_are_the_stability_commands():
    from attsync_verify.analysis.stability_chart import DEFAULT_DELAYS

    sc, _ = load_scenario_file(EXAMPLE)
    assert ScenarioInput.build(sc).delays == tuple(DEFAULT_DELAYS)
    assert ScenarioInput.build(sc, VerifySpec(delays=(3.0,))).delays == (3.0,)


def test_a_cycle_in_another_labelling_has_the_rings_twisted_states():
    """A 5-cycle given by a scrambled edge list is ring:5 relabelled: its twisted states (read in ring order,
    linearized unsplit) have the spectra of ring:5's (exact Fourier split); only the ball-arithmetic
    certificate needs the label order, and says so."""
    from attsync_verify.ledger.evidence.scenario_equilibria import twisted_rows
    from attsync_verify.sim.scenario import scenario_from_dict

    base = {"delay": {"T": 1.0}, "integration": {"dt": 0.05, "t_end": 10}}
    ring = scenario_from_dict({**base, "network": {"topology": "ring:5"}}).system
    scrambled = scenario_from_dict({**base, "network": {"edges": [[1, 3], [3, 5], [5, 2], [2, 4], [4, 1]]}}).system
    a, b = twisted_rows(ring), twisted_rows(scrambled)
    assert [r.q for r in a] == [r.q for r in b] == [1, 2]
    for x, y in zip(a, b, strict=True):
        assert y.spectrum.verdict == x.spectrum.verdict
        assert y.spectrum.spectral_abscissa == pytest.approx(x.spectrum.spectral_abscissa, abs=1e-8)
        assert y.spectrum.zero_roots.count == x.spectrum.zero_roots.count == 5
        assert x.certificate.certified and not y.certificate.certified
        assert "label order" in y.certificate.reason


def test_an_equilibrium_that_is_not_twisted_is_classified_and_linearized():
    """On a tree the antipodal state (the middle body turned by 180 deg) is an equilibrium: a settled run near
    it is polished onto it, classified by its edge angles and linearized unsplit (a saddle: unstable)."""

    from attsync_verify.core import so3
    from attsync_verify.ledger.evidence.scenario_equilibria import SettledRun, equilibrium_classes, reached_equilibria
    from attsync_verify.sim.scenario import scenario_from_dict

    system = scenario_from_dict({"network": {"topology": "path:3"}, "delay": {"T": 0.5}}).system
    end = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi - 1e-4], [1e-4, 0.0, 0.0]]))
    (r,) = reached_equilibria(system, [SettledRun(1, "start 1", end)])
    assert r.converged and r.residual < 1e-12 and r.q is None
    assert r.key == "other:180.0,180.0" and "edge angles 180.0, 180.0 deg" in r.kind
    (c,) = equilibrium_classes(system, [r])
    assert c.runs == (1,) and c.spectra[0].verdict == "unstable"


# ----------------------------------------------------------------------------- the specs and their parts

def test_the_scenario_specs_are_one_spec_each_in_the_one_notation():
    from attsync_verify.ledger.notation import FORBIDDEN
    from attsync_verify.ledger.schema import SOURCES

    assert len({c.id for c in SPECS}) == len(SPECS)
    for c in SPECS:
        assert c.source in SOURCES and c.check is not None and "scenario_input" in c.requires and c.replayers
        assert c.latex and not any(f in c.latex for f in FORBIDDEN), c.id
    sc, spec = load_scenario_file(EXAMPLE)
    for c in claims_for(ScenarioInput.build(sc, spec)):
        assert "ring7" in c.statement and "{" not in c.statement, c.statement


def test_conditions_of_the_papers_second_simulation():
    from attsync_verify.ledger.evidence.scenario import conditions
    from attsync_verify.sim.presets import preset

    c = conditions(preset("paper-sim2"))
    assert (c.is_tree, c.theorem1_rule_met, c.W_rule_met, round(c.W_c_degree, 4)) == (True, True, True, 18.3333)
    assert c.as_dict()["edges"] == preset("paper-sim2").system.network.edge_labels()


def test_twisted_rows_and_the_replay_of_a_twisted_case():
    from attsync_verify.analysis.equilibrium_stability import twisted_spectrum
    from attsync_verify.ledger.checks.scenario import replay_twisted_case, twisted_case
    from attsync_verify.ledger.evidence.scenario_equilibria import SpectrumSummary, spectrum_of, twisted_rows
    from attsync_verify.ledger.evidence.stability import paper_on

    s = paper_on("ring:5", 1.0, K_D="theorem1")
    assert SpectrumSummary.of("r", None, spectrum_of(twisted_spectrum(s, 1, count=1))).verdict == "stable"
    rows = twisted_rows(s)
    assert [(r.q, r.spectrum.verdict, r.certificate.certified) for r in rows] == [(1, "stable", True),
                                                                                 (2, "unstable", True)]
    case = twisted_case(s, rows[0], claim="c")
    assert (case["kind"], case["q"], case["expected"]["verdict"]) == ("scenario.twisted", 1, "stable")
    assert replay_twisted_case(case)["matches_saved"]


def test_a_run_near_a_twisted_state_is_classified_as_it():

    from attsync_verify.analysis.equilibria import twisted_state
    from attsync_verify.core import so3
    from attsync_verify.ledger.evidence.scenario_equilibria import SettledRun, equilibrium_classes, reached_equilibria
    from attsync_verify.ledger.evidence.stability import paper_on

    s = paper_on("ring:5", 1.0, K_D="theorem1")
    end = twisted_state(5, 1) @ so3.exp(np.full((5, 3), 1e-4))
    assert [(r.key, r.q) for r in reached_equilibria(s, [SettledRun(1, "start 1", end)])] == [("twisted:1", 1)]
    classes = equilibrium_classes(s, reached_equilibria(s, [SettledRun(1, "start 1", twisted_state(5, 1))]))
    assert [(c.key, c.runs, c.spectra[0].verdict) for c in classes] == [("twisted:1", (1,), "stable")]


def test_the_twisted_check_proves_a_ring_without_a_stable_twisted_state():
    from attsync_verify.ledger.evidence.scenario import EquilibriumBasins, ScenarioEquilibria
    from attsync_verify.ledger.evidence.scenario_equilibria import twisted_rows, twisted_summary
    from attsync_verify.sim.scenario import scenario_from_dict

    inp = ScenarioInput.build(scenario_from_dict({"network": {"topology": "ring:3"}, "delay": {"T": 1.0}}))
    claim = claims_for(inp)[-1]
    rows = tuple(twisted_rows(inp.scenario.system))
    eq = ScenarioEquilibria(order=(0, 1, 2), label_order=True, twisted=rows, twisted_summary=twisted_summary(rows),
                            reached=(), classes=(), basins=EquilibriumBasins(0, (), "synchronized", 0, 0))
    res = claim.check(Budget(samples=1, level="quick"), scenario_input=inp, scenario_equilibria=eq)
    assert claim.id == "scenario.no_stable_twisted" and res.verdict == "proved"


def test_the_certificate_twisted_states_and_basins_of_a_short_ring_run():
    from attsync_verify.sim.scenario import scenario_from_dict

    sc = scenario_from_dict({"network": {"topology": "ring:5"}, "delay": {"T": 0.5},
                             "integration": {"dt": 0.05, "t_end": 5}})
    ev = gather(["scenario_certificate", "scenario_equilibria", "scenario_conditions"],
                Budget(samples=1, level="quick"),
                scenario_registry(ScenarioInput.build(sc, VerifySpec(delays=(0.5,), starts=2))))
    c = ev["scenario_certificate"]
    assert (c.initial.certified, c.initial.best.name, c.runs.N) == (False, "T2-level", 3)
    eq = ev["scenario_equilibria"]
    assert [(r.q, r.spectrum.verdict, r.certificate.certified) for r in eq.twisted] == [(1, "stable", True),
                                                                                       (2, "unstable", True)]
    # 5 s is too short for the starts to settle
    assert [(r.key, r.count) for r in eq.basins.rows] == [("synchronized", 0), ("unsettled", 2)]
