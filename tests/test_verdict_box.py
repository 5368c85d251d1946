"""The engineer's answer (issue 23): the verdict box that opens a scenario page and ends the terminal output,
the ``--require`` CI gate, the delay and gain margins behind it, the settling-time estimate and the RK4 step
limit refused before any run."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from attsync_verify.analysis import stability as st
from attsync_verify.analysis.convergence import settle_time
from attsync_verify.analysis.step_limit import RK4_REAL_LIMIT, check_step, local_eigenvalues, rk4_dt_bound, rk4_growth
from attsync_verify.cli import main
from attsync_verify.cli.report import gate, verdict_lines
from attsync_verify.errors import ConfigError
from attsync_verify.ledger.verdict_box import REQUIRABLE, TONES, VerdictBox, VerdictItem
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "ring7.toml"

pytestmark = pytest.mark.xdist_group("scenario")   # one worker builds the module fixture once


# ----------------------------------------------------------------------------- settle_time

@pytest.mark.parametrize("abscissa, gap, tol, expected", [
    (-0.5, 10.0, 1.0, math.log(10.0) / 0.5),
    (-0.034, 30.0, 1.0, math.log(30.0) / 0.034),
    (-1.0, 0.5, 1.0, 0.0),               # already within tol
    (0.0, 10.0, 1.0, math.inf),
    (0.2, 10.0, 1.0, math.inf),
])
def test_settle_time_known_values(abscissa, gap, tol, expected):
    assert settle_time(abscissa, gap, tol) == pytest.approx(expected, rel=1e-15)


# ----------------------------------------------------------------------------- the RK4 step limit

def test_rk4_limit_is_the_real_stability_interval_of_rk4():
    z = -RK4_REAL_LIMIT
    assert abs(1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("name", ["paper-sim1", "paper-sim2"])
def test_the_bound_is_sharp_a_step_above_it_blows_up_and_one_below_does_not(name):
    """Within the first delay (rest history at the identity) the local modes decay at 0.97 x the bound and
    grow at 1.03 x: the bound is RK4's limit, not a conservative estimate."""
    import warnings

    import numpy as np

    system = preset(name).system
    bound = rk4_dt_bound(system)
    R0 = np.broadcast_to(np.eye(3), (system.n, 3, 3)).copy()
    w0 = 1e-4 * np.random.default_rng(0).standard_normal((system.n, 3))
    growth = {}
    for f in (0.97, 1.03):
        dt = f * bound
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the simulator's own (sufficient, smaller) bound warns at both
            traj = simulate(system.with_gains(delay=400 * dt), R0, w0, history="rest", dt=dt, t_end=300 * dt,
                            sample_dt=dt)
        growth[f] = float(np.abs(traj.w[-1]).max() / np.abs(w0).max())
    assert growth[0.97] < 1e-6
    assert not growth[1.03] < 1e3   # grows (or diverges: nan)


def test_rk4_limit_is_checked_on_every_eigenvalue():
    system = preset("paper-sim2").system
    lam = local_eigenvalues(system)
    assert lam.shape == (system.n, 6) and np.all(lam.real < 0)
    b = rk4_dt_bound(system)
    assert np.all(rk4_growth(lam * b) <= 1 + 1e-9) and np.any(rk4_growth(lam * b * (1 + 1e-9)) > 1 - 1e-9)


def test_check_step_refuses_a_step_above_the_bound_with_the_bound():
    system = preset("paper-sim2").system
    check_step(system, 0.69)
    with pytest.raises(ConfigError, match=r"dt = 1 is beyond RK4's stability limit.*need dt <= 0\.6914 s"):
        check_step(system, 1.0)


UNITS_MISTAKE = """\
name = "ms-typo"
[network]
topology = "ring:6"
[gains]
k_v = 4
k_P = 15
K_D = "theorem1"
[delay]
T = 1000
[integration]
dt = 1
t_end = 4000
"""


@pytest.mark.parametrize("command", [["report", "--scenario"], ["simulate", "--config"]])
def test_a_delay_in_milliseconds_is_refused_before_any_run_with_the_bound(command, tmp_path, capsys):
    f = tmp_path / "ms.toml"
    f.write_text(UNITS_MISTAKE)
    rc = main([*command, str(f), "--out" if command[0] == "report" else "--json", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "beyond RK4's stability limit" in err and "need dt <= " in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


# ----------------------------------------------------------------------------- the verdict box

def test_a_verdict_item_refuses_an_unknown_tone_and_the_box_round_trips():
    with pytest.raises(ValueError, match="tone"):
        VerdictItem("x", "X", "text", "green", True)
    box = VerdictBox("h", "fails", (VerdictItem("synchronized", "Synchronizes", "t", "fails", False, "3 of 16"),))
    assert VerdictBox.from_dict(json.loads(json.dumps(box.as_dict()))) == box
    assert gate(box, ("synchronized",)) == ["required item 'synchronized' failed: 3 of 16"]
    assert "[FAIL] Synchronizes: t" in verdict_lines(box)


#: ring7's system as shipped, with a smaller [verify] table (tests/conftest.py: ring7_small, whose evidence this
#: module shares with tests/test_scenario_report.py): the chart at ring7's own delay only, and the first
#: RING7_STARTS random starts (start 4 is the first that ends at twisted q = 1). The verdicts, margins and the link
#: trials read below are of the system; the shipped file runs end to end in tests/test_tutorial.py.
RING7_STARTS = 4


@pytest.fixture(scope="module")
def ring7_gated(tmp_path_factory, ring7_small, hand_over):
    """``report --scenario ring7.toml --quick --require synchronized,locally-stable`` on the session's evidence."""
    import contextlib
    import io

    assert ring7_small.input.spec.starts == RING7_STARTS
    out = tmp_path_factory.mktemp("ring7-gate")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), hand_over(ring7_small.evidence):
        rc = main(["report", "--scenario", str(ring7_small.file), "--quick", "--out", str(out),
                   "--require", "synchronized,locally-stable"])
    return rc, buf.getvalue(), out


def test_ring7_verdict_box_answers_the_users_question(ring7_gated):
    _rc, _text, out = ring7_gated
    doc = json.loads((out / "report.json").read_text())
    (sec,) = doc["sections"]
    box = VerdictBox.from_dict(sec["content"]["values"]["verdict"])
    assert [it.key for it in box.items] == ["synchronized", "locally-stable", "delay-margin", "gain-margin",
                                            "certified", "cone", "no-stable-unsynchronized", "what-to-change"]
    assert {it.tone for it in box.items} <= set(TONES)
    assert {k for k in REQUIRABLE} <= {it.key for it in box.items}
    sync = box.item("synchronized")
    assert sync.tone == "fails" and not sync.passed and "random starts" in sync.text and "Wilson 95%" in sync.text
    local = box.item("locally-stable")
    assert local.passed and "decay rate 0.107 1/s" in local.text and "settles to 2% in 37.5 s" in local.text
    twisted = box.item("no-stable-unsynchronized")
    assert twisted.tone == "fails" and "twisted q = 1" in twisted.text and "basin" in twisted.text
    cert = box.item("certified")
    assert cert.tone == "not-applicable" and cert.text.startswith("the guarantee does not apply")
    m = sec["content"]["values"]["margins"]
    assert m["settling_time_2pct"] == pytest.approx(4.0 / abs(m["abscissa"]))


def test_ring7_link_recommendation_is_a_rerun_that_synchronizes_every_start(ring7_gated):
    """Each trial is the recomputation: the starts rerun on the changed graph; the recommended set is the first
    whose rerun synchronizes every start, keeps synchronization locally stable and breaks the twisted states."""
    _rc, _text, out = ring7_gated
    doc = json.loads((out / "report.json").read_text())
    (sec,) = doc["sections"]
    ch = sec["content"]["values"]["changes"]
    assert ch["links"] and ch["link"] == ch["links"][-1]
    t = ch["link"]
    assert t["works"] and t["synchronized"] == t["starts"] == RING7_STARTS and t["initial_synchronized"]
    assert t["abscissa"] < 0 and all(r > 1e-6 for _, r in t["twisted_residuals"])
    assert all(not x["works"] for x in ch["links"][:-1])
    item = VerdictBox.from_dict(sec["content"]["values"]["verdict"]).item("what-to-change")
    assert f"every start synchronizes ({RING7_STARTS} of {RING7_STARTS}" in item.text


def test_the_page_opens_with_the_verdict_box(ring7_gated):
    _rc, _text, out = ring7_gated
    page = (out / "index.html").read_text()
    assert page.index('id="verdict"') < page.index('id="ledger"') < page.index('id="section-scenario"')
    assert 'data-item="synchronized"' in page and "tone-fails" in page


def test_require_exits_3_and_says_which_item_failed_and_by_how_much(ring7_gated):
    rc, text, _out = ring7_gated
    lines = text.splitlines()
    assert any(line.startswith("verdict: ") for line in lines)
    failed = [line for line in lines if line.startswith("required item")]
    assert len(failed) == 1 and failed[0].startswith("required item 'synchronized' failed: ")
    assert "random starts did not synchronize" in failed[0]
    # exit 3 for a failed requirement (1 wins if a check crashed: the report is then not clean)
    doc = json.loads((_out / "report.json").read_text())
    assert rc == (3 if doc["header"]["exit_code"] == 0 else 1)


@pytest.mark.parametrize("items, hint", [("synchronised", "did you mean 'synchronized'?"),
                                         ("locally-stabel", "did you mean 'locally-stable'?"), (",", "at least one")])
def test_require_refuses_an_unknown_item_with_a_hint(items, hint, tmp_path, capsys):
    try:
        rc = main(["report", "--scenario", str(EXAMPLE), "--out", str(tmp_path / "o"), "--require", items])
    except SystemExit as exc:
        rc = exc.code
    assert rc == 2 and hint in capsys.readouterr().err


def test_require_needs_a_scenario(tmp_path, capsys):
    assert main(["report", "--quick", "--out", str(tmp_path / "o"), "--require", "synchronized"]) == 2
    assert "--require gates on the verdict box" in capsys.readouterr().err


# ----------------------------------------------------------------------------- runs approaching an equilibrium

RING12 = """\
name = "ring12-short"
[network]
topology = "ring:12"
[bodies]
inertia = [[30, 8, 9], [8, 21, 6], [9, 6, 25]]
[gains]
k_v = 4
k_P = 15
P = 5
K_D = "theorem1"
[delay]
T = 2.0
[initial]
seed = 0
max_angle_deg = 40
[integration]
dt = 0.05
t_end = 80
sample_dt = 0.5
[verify]
starts = 6
delays = [2]
"""


@pytest.fixture(scope="module")
def ring12_evidence(tmp_path_factory):
    from attsync_verify.ledger.budget import Budget
    from attsync_verify.ledger.evidence import gather
    from attsync_verify.ledger.evidence.scenario import ScenarioInput, scenario_registry
    from attsync_verify.sim.scenario import load_scenario_file

    f = tmp_path_factory.mktemp("ring12") / "ring12.toml"
    f.write_text(RING12)
    sc, spec = load_scenario_file(f)
    inp = ScenarioInput.build(sc, spec)
    return inp, gather(["scenario_equilibria"], Budget(samples=7, seed=0, level="quick"), scenario_registry(inp))


def test_unsettled_runs_heading_to_the_twisted_state_are_approaching_it(ring12_evidence):
    """ring:12 at T = 2 s, t_end = 80 s: the starts that end within a few degrees of twisted q = 1 (30 deg per
    edge) and closer than 10 s earlier are 'approaching twisted q = 1', with t_end from the twisted state's
    abscissa (settle_time of the final |w| and residual of (24) down to the criteria's 1e-3)."""
    from attsync_verify.ledger.evidence.scenario import APPROACH_DEG

    _inp, ev = ring12_evidence
    eq, runs = ev["scenario_equilibria"], ev["scenario_runs"]
    moving = [a for a in eq.approaching if a.target == "twisted q = 1"]
    assert len(moving) >= 3
    q1 = next(t for t in eq.twisted if t.q == 1)
    for a in moving:
        run = runs.runs[a.run]
        assert not run.sync.synchronized and not run.sync.settled_unsynchronized
        assert a.distance_deg <= APPROACH_DEG and a.distance_deg < a.distance_before_deg
        assert a.abscissa == q1.spectrum.spectral_abscissa < 0
        assert a.settle_s == pytest.approx(max(settle_time(a.abscissa, run.sync.max_omega, 1e-3),
                                               settle_time(a.abscissa, run.sync.residual24, 1e-3)))
        assert a.suggested_t_end is not None and a.suggested_t_end >= 80 + a.settle_s
    keys = {r.key: r.count for r in eq.basins.rows}
    assert keys["approaching twisted q = 1"] == sum(1 for a in moving if a.run > 0)


def test_a_rerun_at_the_suggested_t_end_settles_at_the_twisted_state(ring12_evidence):
    """Every suggestion checked: each run approaching twisted q = 1, rerun to its suggested t_end, settles there."""
    from attsync_verify.analysis.theorem2 import DEFAULT_CRITERIA, sync_report

    inp, ev = ring12_evidence
    eq, runs = ev["scenario_equilibria"], ev["scenario_runs"]
    sc = inp.scenario
    for a in (a for a in eq.approaching if a.target == "twisted q = 1"):
        run = runs.runs[a.run]
        traj = simulate(sc.system, run.R0, run.w0, history="rest", dt=sc.dt, t_end=a.suggested_t_end,
                        sample_dt=sc.dt)
        rep = sync_report(traj.t, traj.R, traj.w, sc.system.network, criteria=DEFAULT_CRITERIA,
                          status=str(traj.status))
        assert rep["settled_unsynchronized"], (a, rep["max_omega"], rep["residual24"])
        assert max(rep["edge_angles_deg_final"]) == pytest.approx(30.0, abs=1.0)


# ----------------------------------------------------------------------------- one interface

SMALL = """\
name = "small"
[network]
topology = "path:3"
[delay]
T = 0.5
[integration]
dt = 0.05
t_end = 10
[verify]
delays = [0.5, 1]
"""


@pytest.fixture(scope="module")
def small_stability(tmp_path_factory):
    """``stability --scenario small.toml --json`` once for the module: (the file, its JSON record)."""
    d = tmp_path_factory.mktemp("small-stability")
    f = d / "small.toml"
    f.write_text(SMALL)
    js = d / "s.json"
    assert main(["stability", "--scenario", str(f), "--json", str(js)]) == 0
    return f, json.loads(js.read_text())


def test_stability_honours_the_verify_delays_and_takes_scenario(small_stability, tmp_path, capsys):
    f, rec = small_stability
    assert [r["delay"] for r in rec["chart"]] == [0.5, 1.0]
    js2 = tmp_path / "s2.json"
    assert main(["stability", "--config", str(f), "--delays", "0.5", "--json", str(js2)]) == 0  # alias; flag wins
    assert [r["delay"] for r in json.loads(js2.read_text())["chart"]] == [0.5]


@pytest.mark.parametrize("command", ["simulate", "certify"])
def test_scenario_is_accepted_by_every_command_that_reads_one(command, tmp_path, capsys):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    a = tmp_path / "a.json"
    b = tmp_path / "b.json"
    assert main([command, "--scenario", str(f), "--json", str(a)]) == 0
    assert main([command, "--config", str(f), "--json", str(b)]) == 0
    strip = {"runtime_s", "created", "date", "elapsed_s"}
    da, db = json.loads(a.read_text()), json.loads(b.read_text())
    assert {k: v for k, v in da.items() if k not in strip}.keys() == {k: v for k, v in db.items()
                                                                      if k not in strip}.keys()


def test_report_config_given_a_scenario_file_says_use_scenario(tmp_path, capsys):
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    assert main(["report", "--config", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "is a scenario file" in err and f"use --scenario {f}" in err and "Traceback" not in err


def test_a_misspelt_report_config_table_gets_a_hint(tmp_path, capsys):
    f = tmp_path / "cfg.toml"
    f.write_text("[budgte]\nseed = 1\n")
    assert main(["report", "--config", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "unknown table 'budgte'" in (err := capsys.readouterr().err) and "did you mean [budget]?" in err


# ----------------------------------------------------------------------------- what to change

def test_candidate_links_and_the_twisted_residual():
    from attsync_verify.analysis.equilibria import twisted_state
    from attsync_verify.core.network import named_topology, network_from
    from attsync_verify.ledger.evidence.scenario_changes import candidate_links, twisted_residual

    ring = named_topology("ring:6")
    links = candidate_links(ring, list(range(6)))
    assert links == [(0, 2), (0, 4), (1, 3), (1, 5), (2, 4), (3, 5), (0, 3), (1, 4), (2, 5)]  # shortest first
    R = twisted_state(6, 1)
    assert twisted_residual(ring, R) < 1e-12
    chord = network_from([tuple(e) for e in ring.edge_labels()] + [(1, 3)], n=6)
    assert twisted_residual(chord, R) == pytest.approx(math.sin(math.radians(120)))  # no longer an equilibrium
    diameter = network_from([tuple(e) for e in ring.edge_labels()] + [(1, 4)], n=6)
    assert twisted_residual(diameter, R) < 1e-12   # a half turn has no skew part: still an equilibrium


# ----------------------------------------------------------------------------- the typed API

def test_typed_stability_result_has_complex_roots_and_raw_chart_data(small_stability):
    import attsync_verify as av

    f, cli = small_stability   # the command's JSON for the same file
    r = av.stability(str(f))
    assert isinstance(r, av.StabilityResult) and r.roots.dtype == np.complex128 and r.roots.ndim == 1
    assert r.spectral_abscissa == pytest.approx(float(r.roots.real.max()))
    assert list(r.delays) == [0.5, 1.0] and r.abscissa.shape == (r.c_values.size, r.delays.size)
    assert r.c_values[0] == 0.0    # raw gains, not log10(0.1 + c)
    mine = json.loads(r.to_json())
    assert {k: v for k, v in mine.items() if k != "version"} == {k: v for k, v in cli.items() if k != "version"}
    ax = r.plot()
    assert ax.get_xscale() == "log" and ax.get_yscale() == "symlog"
    assert any("your gains" in t.get_text() for t in ax.get_legend().get_texts())


def test_typed_certify_simulate_and_missing_files(tmp_path):
    import attsync_verify as av

    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    c = av.certify(str(f))
    js = tmp_path / "c.json"
    assert main(["certify", "--scenario", str(f), "--json", str(js)]) == 0
    assert c.W0 == pytest.approx(json.loads(js.read_text())["W0"], rel=1e-12)
    assert c.thresholds.shape == c.certified_each.shape == (len(c.names),)
    c.plot()
    sc = preset("paper-sim2")
    tr = av.simulate(sc, t_end=2.0)
    ref = simulate(sc.system, sc.R0, sc.w0, history=sc.history, dt=sc.dt, t_end=2.0)
    assert np.array_equal(tr.R, ref.R)
    assert np.array_equal(av.simulate(sc.system, sc.R0, sc.w0, dt=sc.dt, t_end=2.0).R, ref.R)
    with pytest.raises(FileNotFoundError):
        av.stability(str(tmp_path / "missing.toml"))
    with pytest.raises(FileNotFoundError):
        av.verify(str(tmp_path / "missing.toml"))
    with pytest.raises(ConfigError, match=r"need dt <= "):
        av.simulate(sc, dt=1.0)


def test_typed_margins_and_the_reports_verdict_object(ring7_gated, tmp_path):
    """``av.margins`` on path:3 at T = 0.5 s (Theorem 1's K_D, c = T k_P = 10): the typed fields of a certified
    crossing, T* recomputed (stable 1e-3 below, unstable 1e-3 above); the paper tree's T* = 4.18 s is checked in
    tests/test_scenario_targets.py."""
    import attsync_verify as av
    from attsync_verify.sim.scenario import load_scenario_file

    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    m = av.margins(str(f))
    system = load_scenario_file(f)[0].system
    assert m.delay_status == "crossing" and m.delay_star is not None and m.delay_certified
    assert st.spectral_abscissa(st.variant(system, delay=m.delay_star - 1e-3)) < 0
    assert st.spectral_abscissa(st.variant(system, delay=m.delay_star + 1e-3)) > 0
    assert m.settling_time_2pct == pytest.approx(4 / abs(m.abscissa)) and m.c == 10.0
    m.plot()
    _rc, _text, out = ring7_gated
    box = av.Report.load(out / "report.json").verdict
    assert isinstance(box, VerdictBox) and box.item("locally-stable").passed


# ----------------------------------------------------------------------------- JSON Schema of report.json

def test_the_shipped_report_schema_is_the_generated_one_and_validates_reports(ring7_gated):
    import jsonschema

    from attsync_verify.report.json_schema import SHIPPED, dumps_schema, report_schema

    assert SHIPPED.read_text() == dumps_schema(), "regenerate: python -m attsync_verify.report.json_schema"
    schema = report_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    v = jsonschema.Draft202012Validator(schema)
    _rc, _text, out = ring7_gated
    doc = json.loads((out / "report.json").read_text())
    assert list(v.iter_errors(doc)) == []
    box = doc["sections"][0]["content"]["values"]["verdict"]
    box_schema = {"$defs": schema["$defs"], "$ref": "#/$defs/VerdictBox"}
    assert list(jsonschema.Draft202012Validator(box_schema).iter_errors(box)) == []
    # the schema can fail: a verdict outside the vocabulary, a missing field, an unknown key
    bad = json.loads(json.dumps(doc))
    bad["ledger"]["claims"][0]["verdict"] = "maybe"
    del bad["header"]["citation"]
    bad["sections"][0]["content"]["surprise"] = 1
    paths = {tuple(e.absolute_path)[:4] for e in v.iter_errors(bad)}
    assert ("ledger", "claims", 0, "verdict") in paths and ("header",) in paths
    assert any(p[:3] == ("sections", 0, "content") for p in paths)


# ----------------------------------------------------------------------------- the first screen, in Chromium

CHROMIUM = Path("/usr/bin/chromium")
BOX_MEASURE = """<script>
(function () {
  var b = document.getElementById("verdict").getBoundingClientRect();
  var pre = document.createElement("pre"); pre.id = "measured";
  pre.textContent = JSON.stringify({top: b.top, bottom: b.bottom, width: b.width, height: window.innerHeight});
  document.body.appendChild(pre);
})();
</script>"""


@pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium not installed at /usr/bin/chromium")
def test_the_verdict_box_is_in_the_first_screen_at_1280_by_800(ring7_gated, tmp_path):
    import re
    import subprocess

    _rc, _text, out = ring7_gated
    html = (out / "index.html").read_text(encoding="utf-8")
    html = html.replace("default-src 'none';", "default-src 'none'; script-src 'unsafe-inline';", 1)
    copy = tmp_path / "measure.html"
    copy.write_text(html.replace("</body>", BOX_MEASURE + "\n</body>", 1), encoding="utf-8")
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
           f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1280,800", "--dump-dom", copy.as_uri()]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    found = re.search(r'<pre id="measured">(.*?)</pre>', res.stdout, flags=re.S)
    assert found, "the measuring script did not run"
    box = json.loads(found.group(1).replace("&quot;", '"'))
    assert 0 < box["top"] and box["bottom"] <= min(800, box["height"]), box   # inside the viewport Chromium gives


def test_the_shipped_stability_schema_is_generated_and_validates_the_commands_json(tmp_path):
    import jsonschema

    from attsync_verify.report.json_schema import SHIPPED_STABILITY, dumps_schema, stability_schema

    assert SHIPPED_STABILITY.read_text() == dumps_schema("stability")
    schema = stability_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    js = tmp_path / "s.json"
    assert main(["stability", "--preset", "paper-sim1", "--delays", "0.5", "--json", str(js)]) == 0
    doc = json.loads(js.read_text())
    v = jsonschema.Draft202012Validator(schema)
    assert list(v.iter_errors(doc)) == []
    doc["rightmost_roots"][0]["re"] = {"re": 1}          # a root must be numbers, not a dict
    doc["surprise"] = 1
    assert {tuple(e.absolute_path)[:3] for e in v.iter_errors(doc)} == {("rightmost_roots", 0, "re"), ()}


def test_docs_list_every_key_of_a_scenario_reports_values(ring7_gated):
    """docs/api.md's table of ``Report.values`` names exactly the keys a scenario report writes (issue 23:
    the docs list every key of ``values``); a key added or dropped without the docs fails here."""
    import re
    from pathlib import Path

    _rc, _text, out = ring7_gated
    doc = json.loads((out / "report.json").read_text())
    (sec,) = doc["sections"]
    api = (Path(__file__).resolve().parents[1] / "docs" / "api.md").read_text(encoding="utf-8")
    table = api.split("### `Report.values` of a scenario report", 1)[1].split("\n## ", 1)[0]
    documented = {k for row in table.splitlines() if row.startswith("| `")
                  for k in re.findall(r"`([a-z_0-9]+)`", row.split("|")[1])}
    assert documented == set(sec["content"]["values"])


def test_the_change_item_names_old_twisted_states_that_stay_unstable_equilibria():
    """A link set works when each old twisted state is no equilibrium of the new graph or a linearly unstable one:
    the box says which of the two it is, not "no equilibrium" for both."""
    from attsync_verify.ledger.evidence.scenario import ScenarioChanges
    from attsync_verify.ledger.evidence.scenario_changes import LinkTrial
    from attsync_verify.ledger.verdict_box import _change_item

    def text(still, residuals):
        t = LinkTrial(links=((1, 4),), abscissa=-0.05, twisted_residuals=residuals, starts=4, synchronized=4,
                      initial_synchronized=True, wilson_lo=0.5, wilson_hi=1.0, t_end=80.0, works=True,
                      still_equilibria=still)
        item = _change_item(ScenarioChanges(sensitivity=(), links=(t,), links_t_end=80.0))
        assert item is not None
        return item.text

    assert text((), ((1, 0.3),)).endswith("and no twisted state of the old ring is an equilibrium")
    said = text(((1, "unstable", 0.02),), ((1, 1e-15),))
    assert "q = 1 are still equilibria, linearly unstable on the new graph" in said
    assert "no twisted state of the old ring is an equilibrium" not in said
