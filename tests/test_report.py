"""The verification report: computation (report.json), rendering (HTML) and the two commands.

Gold file: ``tests/data/gold_report.html`` is the page rendered from ``tests/data/report_fixture.json``
after scrubbing the timestamp and the bodies of the inline SVG figures (their bytes depend on the
matplotlib version; the page around them must not change). Regenerate with
``ATTSYNC_UPDATE_GOLD=1 python -m pytest tests/test_report.py -k gold``.
"""

from __future__ import annotations

import json
import os
import re
import stat
import subprocess
import sys
import time
import types
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attsync_verify.cli import main
from attsync_verify.ledger.claims import Claim
from attsync_verify.ledger.schema import REPORT_SCHEMA_VERSION
from attsync_verify.report.assemble import build_report
from attsync_verify.report.config import ReportConfig, resolve_config
from attsync_verify.report.render import render_html, validate_report, write_site

DATA = Path(__file__).parent / "data"
FIXTURE = DATA / "report_fixture.json"
GOLD = DATA / "gold_report.html"


def fixture_report() -> dict:
    return json.loads(FIXTURE.read_text(encoding="utf-8"))


def small_report(*, case: bool = True) -> dict:
    """A document without figures (cheap to render), with one violated claim and its case when ``case``."""
    row = {"claim": "demo.violated", "verdict": "violated", "statement": "s", "certificate": "exact",
           "counterexample": {"kind": "demo.case"}} if case else {"claim": "a", "verdict": "proved", "statement": "s"}
    return {"schema_version": REPORT_SCHEMA_VERSION, "kind": "attsync-verify-report",
            "header": {"citation": "c", "toolkit_version": "0", "date": "d", "summary": {}, "budget": {},
                       "machine": {}},
            "ledger": {"claims": [row]}, "sections": [], "reproducibility": {}}


def scrub(html: str) -> str:
    html = re.sub(r'(<time class="timestamp">)[^<]*(</time>)', r"\1TIMESTAMP\2", html)
    return re.sub(r"<svg\b.*?</svg>", "<svg>FIGURE</svg>", html, flags=re.S)


# -- rendering from a fixed report.json -----------------------------------------------------------

@pytest.fixture(scope="module")
def fixture_html() -> str:
    """The page rendered from the fixed report.json, once for every test of the module that reads it (each render
    draws the fixture's five figures); a test that needs a render of its own (determinism, a patched renderer)
    makes it."""
    return render_html(fixture_report())


def test_gold_page_from_fixed_json(fixture_html):
    html = scrub(fixture_html)
    if os.environ.get("ATTSYNC_UPDATE_GOLD") == "1":
        GOLD.write_text(html, encoding="utf-8")
    assert html == GOLD.read_text(encoding="utf-8")


def test_render_is_deterministic_and_figures_are_wellformed_svg(fixture_html):
    a, b = fixture_html, render_html(fixture_report())
    assert a == b
    svgs = re.findall(r"<svg\b.*?</svg>", a, flags=re.S)
    assert len(svgs) == 5  # lines, heatmap, the case and counterexample trajectories, a refinement figure
    for s in svgs:
        ET.fromstring(s)  # well-formed XML
    ids = re.findall(r'(?<![\w-])id="([^"]+)"', a)
    assert len(ids) == len(set(ids)), "element ids must be unique across the page"


def test_script_in_a_claim_name_renders_escaped(fixture_html):
    html = fixture_html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "<script" not in html.lower()
    assert "<b>not bold</b>" not in html and "&lt;b&gt;not bold&lt;/b&gt;" in html
    assert "Content-Security-Policy" in html  # no fetches, no scripts
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", html)


def test_error_rows_and_badges(fixture_html):
    html = fixture_html
    assert 'class="badge v-violated"' in html and 'class="badge v-error"' in html
    assert 'class="error-row section-error"' in html
    assert "RuntimeError: this section crashes on purpose" in html
    assert "NOT clean" in html
    assert "attsync-verify replay cases/demo.violated.json" in html
    assert "attsync-verify replay cases/demo-1.json" in html


def test_write_site_writes_page_and_cases(tmp_path):
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "mine.json").write_text("{}")  # a user's own file: never removed
    (tmp_path / "notes.txt").write_text("mine")
    page = write_site(fixture_report(), tmp_path)
    assert (tmp_path / "cases" / "mine.json").read_text() == "{}" and (tmp_path / "notes.txt").exists()
    assert page == tmp_path / "index.html"
    case = json.loads((tmp_path / "cases" / "demo.violated.json").read_text())
    assert case["kind"] == "demo.case"
    assert not list(tmp_path.rglob("*.tmp"))
    manifest = json.loads((tmp_path / ".attsync-manifest.json").read_text())
    assert "index.html" in manifest["files"] and "cases/demo.violated.json" in manifest["files"]
    assert "cases/mine.json" not in manifest["files"]


def test_write_site_removes_only_what_its_own_manifest_lists(tmp_path):
    """A case the previous run wrote and this run does not is removed; a user's file is not, even when
    a tampered manifest names it outside the directory or it sits behind a symlinked cases/."""
    write_site(small_report(), tmp_path)
    (tmp_path / "cases" / "mine.json").write_text("{}")
    manifest = tmp_path / ".attsync-manifest.json"
    data = json.loads(manifest.read_text())
    outside = tmp_path.parent / f"{tmp_path.name}-outside.json"
    outside.write_text("keep")
    data["files"] += ["cases/old-run.json", f"../{outside.name}", str(outside)]
    (tmp_path / "cases" / "old-run.json").write_text("{}")
    manifest.write_text(json.dumps(data))
    write_site(small_report(), tmp_path)
    assert not (tmp_path / "cases" / "old-run.json").exists()       # ours, listed, not written again
    assert (tmp_path / "cases" / "mine.json").exists() and outside.read_text() == "keep"
    # a symlinked cases/ holding the user's files: they survive a report into it
    other = tmp_path.parent / f"{tmp_path.name}-cases"
    other.mkdir()
    (other / "theirs.json").write_text("{}")
    linked = tmp_path.parent / f"{tmp_path.name}-linked"
    linked.mkdir()
    (linked / "cases").symlink_to(other)
    write_site(small_report(), linked)
    write_site(small_report(), linked)
    assert (other / "theirs.json").exists()


def test_output_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_site(small_report(), tmp_path, report_json=True)
    finally:
        os.umask(old)
    for name in ("index.html", "report.json", "cases/demo.violated.json"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o640, name


def test_renderer_imports_no_simulator_search_or_sympy():
    code = ("import json, sys; from attsync_verify.report.render import render_html; "
            f"render_html(json.load(open({str(FIXTURE)!r}))); "
            "bad = [m for m in sys.modules if m == 'sympy' or m.startswith(('attsync_verify.search.space', "
            "'attsync_verify.ledger.checks', 'attsync_verify.ledger.sections', "
            "'attsync_verify.analysis.symbolic'))]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


# -- computation with injected sections and claims ------------------------------------------------

def _claim(cid, fn=None):
    # a sampled row says how it was sampled (issue 20): the demo claims' samples are random draws
    return Claim(cid, "demo", "(1)", f"statement of {cid}", "demo", fn, sampling="random")


def _ok_section(budget, progress, *, verdicts):
    progress(1.0)
    return {"values": {"level": budget.level}, "tables": [], "figures": []}


def _raising_section(budget, progress, *, verdicts):
    raise ZeroDivisionError("boom")


SECTIONS = [types.SimpleNamespace(SECTION_ID="fine", TITLE="Fine", ORDER=20, compute=_ok_section),
            types.SimpleNamespace(SECTION_ID="broken", TITLE="Broken", ORDER=30, compute=_raising_section),
            types.SimpleNamespace(SECTION_ID="invalid", TITLE="Invalid", ORDER=40,
                                  compute=lambda b, p, *, verdicts: {"figures": "not a list"})]


def test_build_report_error_rows_and_not_checked():
    C = _claim("c.ok", lambda b: C.result("holds-on-samples", samples=b.samples, seed=b.seed))
    rep = build_report(ReportConfig(level="quick", jobs=1), date="2000-01-01T00:00:00+00:00",
                       section_modules=SECTIONS, claims=[C, _claim("c.stub")], progress=False)
    assert rep["schema_version"] == REPORT_SCHEMA_VERSION
    validate_report(rep)
    st = {s["id"]: s for s in rep["sections"]}
    assert st["fine"]["status"] == "ok" and st["fine"]["content"]["values"] == {"level": "quick"}
    assert st["broken"]["status"] == "error" and "ZeroDivisionError: boom" in st["broken"]["error"]
    assert st["invalid"]["status"] == "error" and "invalid section data" in st["invalid"]["error"]
    verdicts = {c["claim"]: c["verdict"] for c in rep["ledger"]["claims"]}
    assert verdicts == {"c.ok": "holds-on-samples", "c.stub": "not-checked"}
    assert rep["header"]["exit_code"] == 1
    assert rep["header"]["budget"] == {"samples": 10, "seed": 0, "level": "quick"}
    assert rep["header"]["date"] == "2000-01-01T00:00:00+00:00"
    assert set(rep["reproducibility"]["versions"]) >= {"python", "numpy", "scipy", "sympy", "hypothesis", "networkx"}
    assert all(isinstance(v, float) for v in rep["timings"]["sections"].values())


def test_raising_section_exits_1_with_an_error_row(tmp_path, monkeypatch):
    import attsync_verify.report.assemble as R

    monkeypatch.setattr(R, "default_sections", lambda: SECTIONS[:2])
    monkeypatch.setattr(R, "all_claims", lambda: [_claim("c.stub")])
    out = tmp_path / "r"
    assert main(["report", "--quick", "--jobs", "1", "--out", str(out)]) == 1
    rep = json.loads((out / "report.json").read_text())
    assert [s["status"] for s in rep["sections"]] == ["ok", "error"]
    assert 'class="error-row section-error"' in (out / "index.html").read_text()


def test_config_precedence_and_validation(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[budget]\nlevel = "quick"\nsamples = 7\nseed = 3\n[run]\njobs = 1\n')
    c = resolve_config(config_file=cfg)
    assert (c.level, c.budget().samples, c.seed, c.jobs) == ("quick", 7, 3, 1)
    c = resolve_config(config_file=cfg, level="thorough", seed=5)  # flags beat the file
    assert (c.level, c.budget().samples, c.seed) == ("thorough", 7, 5)
    assert resolve_config().budget().samples == 50


BAD_CONFIGS = {
    "unknown-table": '[budgets]\nlevel = "quick"\n',
    "unknown-key": '[budget]\nlvl = "quick"\n',
    "bad-level": '[budget]\nlevel = "fast"\n',
    "bad-samples": "[budget]\nsamples = 0\n",
    "bool-seed": "[budget]\nseed = true\n",
    "bad-jobs": "[run]\njobs = 0\n",
    "unknown-claim": '[run]\nclaims = ["no.such.claim"]\n',
    "unknown-section": '[run]\nsections = ["nope"]\n',
    "malformed": "[budget\n",
}


@pytest.mark.parametrize("name", sorted(BAD_CONFIGS))
def test_bad_config_exits_2_before_any_work(name, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(BAD_CONFIGS[name])
    out = tmp_path / "out"
    assert main(["report", "--config", str(cfg), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("attsync-verify: error:") and len(err.strip().splitlines()) == 1
    assert not out.exists()


def _bad_cli_cases(tmp):
    (tmp / "file").write_text("x")
    (tmp / "bad.json").write_text("{not json")
    (tmp / "old.json").write_text(json.dumps({**fixture_report(), "schema_version": 999}))
    (tmp / "list.json").write_text("[1, 2]")
    (tmp / "ok.json").write_text(FIXTURE.read_text())
    return {
        "out-is-a-file": ["report", "--quick", "--out", str(tmp / "file")],
        "out-parent-missing": ["report", "--quick", "--out", str(tmp / "no" / "such" / "dir")],
        "missing-config": ["report", "--config", str(tmp / "missing.toml"), "--out", str(tmp / "o")],
        "negative-seed": ["report", "--seed", "-1", "--out", str(tmp / "o")],
        "zero-jobs": ["report", "--jobs", "0", "--out", str(tmp / "o")],
        "quick-and-thorough": ["report", "--quick", "--thorough"],
        "render-missing": ["render", str(tmp / "missing.json"), "--out", str(tmp / "o")],
        "render-malformed": ["render", str(tmp / "bad.json"), "--out", str(tmp / "o")],
        "render-schema-version": ["render", str(tmp / "old.json"), "--out", str(tmp / "o")],
        "render-not-an-object": ["render", str(tmp / "list.json"), "--out", str(tmp / "o")],
        "render-out-parent-missing": ["render", str(tmp / "ok.json"), "--out", str(tmp / "no" / "dir")],
    }


BAD_CLI = ["out-is-a-file", "out-parent-missing", "missing-config", "negative-seed", "zero-jobs",
           "quick-and-thorough", "render-missing", "render-malformed", "render-schema-version",
           "render-not-an-object", "render-out-parent-missing"]


@pytest.mark.parametrize("name", BAD_CLI)
def test_bad_input_exits_2(name, tmp_path, capsys):
    argv = _bad_cli_cases(tmp_path)[name]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_render_command_rebuilds_the_fixture_page(tmp_path, fixture_html):
    src = tmp_path / "report.json"
    src.write_text(FIXTURE.read_text())
    assert main(["render", str(src)]) == 0  # default --out: the JSON's directory
    assert (tmp_path / "index.html").read_text() == fixture_html


# -- the real report: the session's quick report (tests/conftest.py), built once ---------------------------

@pytest.mark.xdist_group("quick")
def test_quick_report_runs_every_claim_and_section(quick_site):
    out, rep = quick_site
    from attsync_verify.ledger.claims import all_claims
    from attsync_verify.ledger.sections import section_modules

    code = rep["header"]["exit_code"]
    assert code == (1 if rep["header"]["summary"]["error"] or rep["header"]["sections_summary"]["error"] else 0)
    assert code == 0, [c["claim"] for c in rep["ledger"]["claims"] if c["verdict"] == "error"]
    assert [c["claim"] for c in rep["ledger"]["claims"]] == [c.id for c in all_claims()]
    assert {s["id"] for s in rep["sections"]} == {m.SECTION_ID for m in section_modules()}
    for c in rep["ledger"]["claims"]:
        if c["verdict"] != "not-checked":
            assert c["runtime_s"] is not None
    assert (out / "index.html").stat().st_size > 10_000


#: a figure of a page and its inline SVG: ``(key, svg)`` (report.html puts each in a ``data-figure-id`` element)
_PAGE_SVG = re.compile(r'data-figure-id="([^"]+)">(?:(?!data-figure-id=).)*?'
                       r'<div class="svg">(<svg\b.*?</svg>\n?)</div>', flags=re.S)


@pytest.mark.xdist_group("quick")
def test_render_equals_report_output(quick_site, tmp_path, monkeypatch):
    """``render report.json`` rebuilds the report command's page byte for byte, and its case files.

    Drawing is nearly all of a render's cost (the quick page has 37 figures), and drawing the same data twice is
    shown to give the same SVG, so: the render is asked for every figure of the page by its key (the same keys,
    each once) and is handed the SVG the report command drew for it, every byte around the figures is compared;
    and one figure of each drawing path (section lines, section heatmap, a case's time series, a step refinement)
    is drawn again from the render's own data (report.json) and compared with the report page's SVG."""
    import attsync_verify.report.figures as F

    out, _ = quick_site
    page = (out / "index.html").read_text(encoding="utf-8")
    svgs = dict(_PAGE_SVG.findall(page))
    assert len(svgs) == page.count("<svg") >= 30
    real = {"section": F.figure_svg, "case": F.case_figure}
    asked: dict[str, tuple[str, Any]] = {}

    def from_page(kind):
        def draw(data, *, salt):
            key = salt.removeprefix("attsync-")
            assert key not in asked, key
            asked[key] = (kind, data)
            return svgs.get(key, "" if kind == "section" else None)
        return draw

    monkeypatch.setattr(F, "figure_svg", from_page("section"))
    monkeypatch.setattr(F, "case_figure", from_page("case"))
    assert main(["render", str(out / "report.json"), "--out", str(tmp_path)]) == 0
    monkeypatch.undo()
    assert (tmp_path / "index.html").read_bytes() == (out / "index.html").read_bytes()
    assert sorted(p.name for p in (tmp_path / "cases").iterdir()) == sorted(p.name for p in (out / "cases").iterdir())
    assert set(svgs) <= set(asked)   # every figure of the page was asked for (the render's own figure tasks)
    first: dict[tuple[str, str], str] = {}
    for key, (kind, data) in asked.items():
        path = data.kind if kind == "section" else "trajectory" if F.has_trajectory(data) else "refinement"
        first.setdefault((kind, path), key)
    assert set(first) == {("section", "lines"), ("section", "heatmap"), ("case", "trajectory"), ("case", "refinement")}
    for (kind, _), key in first.items():
        assert real[kind](asked[key][1], salt=f"attsync-{key}") == svgs[key], key


@pytest.mark.xdist_group("quick")
def test_simulation_section_and_claims(quick_report):
    rep = quick_report
    sec = next(s for s in rep["sections"] if s["id"] == "simulation")
    assert sec["status"] == "ok", sec["error"]
    content = sec["content"]
    assert [f["id"] for f in content["figures"]] == ["sim-paper-sim1", "sim-paper-sim2", "robust-sim1", "robust-sim2"]
    sim2 = content["figures"][1]
    assert [p["ylabel"] for p in sim2["panels"]] == ["sk_x (dimensionless)", "sk_y (dimensionless)",
                                                     "sk_z (dimensionless)", "sync error (dimensionless)"]
    assert sim2["panels"][3]["yscale"] == "log" and len(sim2["panels"][0]["series"]) == 6
    trees = content["tables"][1]["rows"]
    assert len(trees) == 6 and sum(r[3] == "yes" for r in trees) == 1  # every 6-node tree, our reading once
    ledger = {c["claim"]: c for c in rep["ledger"]["claims"]}
    s1, s2 = ledger["simulation.sim1"], ledger["simulation.sim2"]
    assert s2["verdict"] == "holds-on-samples"
    assert s2["details"]["sync_error_at_80s"] < 1e-3 < s1["details"]["sync_error_at_80s"]
    assert s1["details"]["error_estimate"]["sync_error_final"] < 1e-3
    assert s1["verdict"] in ("holds-on-samples", "conditional")
    assert s1["details"]["robustness"]["trees"] == 6


def test_classification_detects_both_outcomes():
    from attsync_verify.ledger.evidence.simulation import classify

    t = np.linspace(0, 80, 801)
    assert classify(t, 60 * np.exp(-t / 5)) == "synchronized"
    assert classify(t, 30 + 20 * np.sin(t)) == "not synchronized"
    assert classify(t, np.full_like(t, 3.0)) == "undecided"
    assert classify(t, 60 * np.exp(-t / 5), status="diverged") == "not synchronized"
    # a mutant that ignores the tail would call a late departure synchronized
    late = np.where(t > 75, 20.0, 0.1)
    assert classify(t, late) != "synchronized"


def test_tree_case_replays():
    from attsync_verify.ledger.checks.simulation import replay_tree_run
    from attsync_verify.ledger.evidence.simulation import tree_case

    case = tree_case([[1, 2], [1, 3], [1, 4], [1, 5], [1, 6]], "sim2", seed=3, dt=0.1)
    res = replay_tree_run(json.loads(json.dumps(case)))
    assert res["classification"] == "synchronized" and res["status"] == "ok"


def _strip_times(obj):
    if isinstance(obj, dict):
        return {k: _strip_times(v) for k, v in obj.items() if k not in ("runtime_s", "date", "timings", "jobs")}
    if isinstance(obj, list):
        return [_strip_times(v) for v in obj]
    return obj


@pytest.mark.xdist_group("quick")
def test_worker_processes_do_not_change_results(quick_report, tmp_path):
    """The session's quick report ran in one process from precomputed evidence; the simulation section and
    the simulation and lemma2 claims (several units), run on 2 spawned worker processes, are the same (up to
    timings)."""
    cfg = tmp_path / "parallel.toml"
    cfg.write_text('[budget]\nlevel = "quick"\n[run]\njobs = 2\nsections = ["simulation"]\n'
                   'claims = ["simulation", "lemma2"]\n')
    parallel = build_report(resolve_config(config_file=cfg), progress=False)
    serial = quick_report
    pick = lambda rep: _strip_times([s for s in rep["sections"] if s["id"] == "simulation"])  # noqa: E731
    assert pick(serial) == pick(parallel)
    claims = lambda rep: _strip_times([c for c in rep["ledger"]["claims"]  # noqa: E731
                                       if c["group"] in ("simulation", "lemma2")])
    assert len(claims(parallel)) >= 5 and claims(serial) == claims(parallel)
    skipped = [c for c in parallel["ledger"]["claims"] if "skipped by the report config" in c["message"]]
    assert skipped and all(c["verdict"] == "not-checked" for c in skipped)
    assert [s["status"] for s in parallel["sections"] if s["id"] != "simulation"] == \
        ["skipped"] * (len(parallel["sections"]) - 1)


def test_a_malformed_figure_is_refused_naming_its_field(tmp_path, capsys):
    """The schema's validator (the same one the producer uses) refuses a figure whose data has the wrong
    shape before anything is drawn or written: exit 2, one line naming the field path."""
    rep = fixture_report()
    demo = next(s for s in rep["sections"] if s["id"] == "demo")
    demo["content"]["figures"][0]["panels"][0]["series"][0]["x"] = 5  # not a list
    src = tmp_path / "report.json"
    src.write_text(json.dumps(rep))
    assert main(["render", str(src), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sections[0].content.figures[0].panels[0].series[0].x: must be a list" in err
    assert not (tmp_path / "o").exists()


def test_a_figure_that_cannot_be_drawn_is_shown_and_exits_1(tmp_path, monkeypatch):
    import attsync_verify.report.figures as F

    def broken(spec, *, salt=None):
        raise RuntimeError("matplotlib gave up")

    monkeypatch.setattr(F, "heatmap_figure", broken)
    src = tmp_path / "report.json"
    src.write_text(FIXTURE.read_text())
    assert main(["render", str(src), "--out", str(tmp_path / "o")]) == 1
    html = (tmp_path / "o" / "index.html").read_text()
    assert "figure could not be drawn: RuntimeError: matplotlib gave up" in html
    assert html.count("<svg") == 4  # the other figures are drawn


def test_status_line_shows_jobs_and_running_sections():
    """The report's status line (tqdm): jobs done, each running section's percentage, a line per finished
    section; nothing at all when stderr is not a terminal."""
    import io

    from attsync_verify.ledger.planner import StatusLine as _Status

    buf = io.StringIO()
    st = _Status(3, stream=buf, enabled=True)
    st.update("section", "simulation", 0.5)
    st.update("claim", "c1", 0.0)
    st.update("claim", "c1", 1.0)
    st.update("section", "simulation", 1.0)
    st.close()
    out = buf.getvalue()
    assert "simulation 50%" in out and "section simulation     done" in out and "2/3 jobs" in out
    quiet = io.StringIO()
    q = _Status(1, stream=quiet)  # a StringIO is not a terminal
    q.update("section", "x", 0.5)
    q.update("section", "x", 1.0)
    q.close()
    assert quiet.getvalue() == ""


def test_progress_bar_is_tqdm_and_quiet_off_a_terminal():
    import io

    from attsync_verify.cli.progress import ProgressBar

    buf = io.StringIO()
    with ProgressBar("check", stream=buf, enabled=True) as bar:
        bar(0.5, "lemma1.eq5")
        bar(1.0, "lemma2.eq7")
    assert "check" in buf.getvalue() and "100%" in buf.getvalue() and "lemma2.eq7" in buf.getvalue()
    quiet = io.StringIO()
    with ProgressBar("check", stream=quiet) as bar:
        bar(0.5)
    assert quiet.getvalue() == ""


def test_version_flag(capsys):
    from attsync_verify import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"attsync-verify {__version__}"


def test_git_revision_falls_back_outside_a_checkout(tmp_path):
    from attsync_verify.report.assemble import git_revision

    assert git_revision(tmp_path)["revision"] is None
    here = git_revision()
    assert here["revision"] is None or re.fullmatch(r"[0-9a-f]{40}", here["revision"])


def test_a_minimal_document_renders():
    """Only the fields validate_report requires: every optional field has a default in the template."""
    doc = {"schema_version": REPORT_SCHEMA_VERSION, "kind": "attsync-verify-report",
           "header": {"citation": "c", "toolkit_version": "0", "date": "d", "summary": {}, "budget": {}, "machine": {}},
           "ledger": {"claims": [{"claim": "a", "verdict": "proved", "statement": "s"}]},
           "sections": [{"id": "x", "title": "X", "status": "ok",
                         "content": {"figures": [{"kind": "lines", "xlabel": "t [s]", "panels": []}],
                                     "cases": [{"json": {"kind": "k"}}],
                                     "tables": [{"columns": ["a"], "rows": [[1.5e-9]]}]}},
                        {"id": "y", "title": "Y", "status": "error"}],
           "reproducibility": {}}
    html = render_html(doc)
    assert "1.500e-09" in html and 'class="badge s-error"' in html


def test_section_prose_comes_from_its_template(tmp_path, monkeypatch):
    """A section's ``values`` are rendered through report/templates/sections/<id>.html (rewording the
    template needs no recompute); a section without a template shows no prose of its own."""
    import shutil

    import attsync_verify.report.render as R

    tpl = tmp_path / "templates"
    shutil.copytree(R.TEMPLATES, tpl)
    (tpl / "sections").mkdir(exist_ok=True)
    (tpl / "sections" / "x.html").write_text("<p class='prose'>rate {{ content['values']['rate']|sig(3) }} per s</p>\n")
    monkeypatch.setattr(R, "TEMPLATES", tpl)
    doc = {"schema_version": REPORT_SCHEMA_VERSION, "kind": "attsync-verify-report",
           "header": {"citation": "c", "toolkit_version": "0", "date": "d", "summary": {}, "budget": {}, "machine": {}},
           "ledger": {"claims": []},
           "sections": [{"id": "x", "title": "X", "status": "ok", "content": {"values": {"rate": 0.0997220287}}},
                        {"id": "y", "title": "Y", "status": "ok", "content": {"values": {"rate": 1.0}}}],
           "reproducibility": {}}
    html = R.render_html(doc)
    assert "<p class='prose'>rate 0.0997 per s</p>" in html
    assert html.count("class='prose'") == 1


@pytest.mark.xdist_group("quick")
def test_figure_captions_come_from_their_section_templates(quick_site):
    """The sections' figures carry an empty caption in report.json; the page captions each one with its section
    template's ``figure_caption`` macro, over the section's ``values`` (the numbers and names it needs)."""
    import html as htmlmod

    out, rep = quick_site
    page = (out / "index.html").read_text(encoding="utf-8")
    sections = {s["id"]: s["content"] for s in rep["sections"]}
    captions = {}
    for sid in ("simulation", "functional", "theorem2", "cyclic", "stability"):
        figures = sections[sid]["figures"]
        assert figures and all(f["caption"] == "" for f in figures), sid
        for k, f in enumerate(figures):
            m = re.search(rf'data-figure-id="{sid}-fig-{k + 1}">.*?<figcaption>(.*?)</figcaption>', page, re.S)
            assert m, (sid, k)
            captions[f["id"]] = " ".join(htmlmod.unescape(m.group(1)).split())
            assert captions[f["id"]], f["id"]
    assert captions["cyclic-twisted-chart"].startswith("Largest real part of the non-zero characteristic roots")
    assert "synchronization on ring:5, paper's bodies" in captions["stability-chart-ring5"]  # values.chart_networks
    sim = sections["simulation"]["values"]
    assert f"{sim['n_trees']} non-isomorphic trees x {sim['n_seeds']} seeded" in captions["robust-sim1"]
    for c in sections["functional"]["values"]["case_figures"]:
        assert captions[c["id"]].startswith(f"Smallest confirmed case of {c['claim']}: dV/dt = {c['dVdt']:.3g} at")
    t2 = sections["theorem2"]["values"]
    assert all(f"{r['label']}: {r['run']}" in captions["theorem2-margin"] for r in t2["margin_runs"])
    for c in t2["case_figures"]:
        assert captions[c["id"]].endswith(f"worst pair {c['worst_pair']} with margin {c['min_margin']:.3f}")


# -- the typed schema (ledger/schema.py): one validator for the producer and the renderer ----------

from attsync_verify.ledger.schema import LedgerRow, ReportDocument, SchemaError, SectionContent  # noqa: E402

_LINES = {"kind": "lines", "xlabel": "t [s]", "panels": [{"ylabel": "angle [deg]", "series": [
    {"label": "a", "x": [0, 1], "y": [1.0, None]}]}]}

BAD_CONTENT = {
    "paragraphs-are-gone": ({"paragraphs": ["text with 3.2 inside"]}, "paragraphs: unknown key"),
    "not-an-object": ([1, 2], "must be an object"),
    "figure-kind": ({"figures": [{"kind": "pie"}]}, "figures[0]: must be an object with kind"),
    "missing-xlabel": ({"figures": [{**_LINES, "xlabel": ""}]}, "figures[0].xlabel: must not be empty"),
    "missing-ylabel": ({"figures": [{**_LINES, "panels": [{"series": []}]}]}, "figures[0].panels[0].ylabel: missing"),
    "series-length": ({"figures": [{**_LINES, "panels": [{"ylabel": "y", "series": [{"x": [0, 1], "y": [1.0]}]}]}]},
                      "figures[0].panels[0].series[0]: x has 2 values and y 1"),
    "series-text-y": ({"figures": [{**_LINES, "panels": [{"ylabel": "y", "series": [{"x": [0], "y": ["a"]}]}]}]},
                      "figures[0].panels[0].series[0].y[0]: must be a number or null, got a string"),
    "bad-style": ({"figures": [{**_LINES, "panels": [{"ylabel": "y",
                                                      "series": [{"x": [], "y": [], "style": "dots"}]}]}]},
                  "series[0].style: 'dots' is not one of line, dashed, markers"),
    "heatmap-shape": ({"figures": [{"kind": "heatmap", "x": [1, 2], "y": [1], "z": [[1.0]], "xlabel": "T [s]",
                                    "ylabel": "c", "zlabel": "a [1/s]"}]}, "figures[0].z[0]: has 1 values for 2 x"),
    "heatmap-cmap": ({"figures": [{"kind": "heatmap", "x": [1], "y": [1], "z": [[1.0]], "xlabel": "T [s]",
                                   "ylabel": "c", "zlabel": "a [1/s]", "cmap": "jet"}]},
                     "figures[0].cmap: 'jet' is not one of viridis, RdBu_r"),
    "heatmap-center": ({"figures": [{"kind": "heatmap", "x": [1], "y": [1], "z": [[1.0]], "xlabel": "T [s]",
                                     "ylabel": "c", "zlabel": "a [1/s]", "center": "0"}]},
                       "figures[0].center: must be a number or null, got a string"),
    "heatmap-scale": ({"figures": [{"kind": "heatmap", "x": [1], "y": [1], "z": [[1.0]], "xlabel": "T [s]",
                                    "ylabel": "c", "zlabel": "a [1/s]", "xscale": "log10"}]},
                      "figures[0].xscale: 'log10' is not one of linear, log, symlog"),
    "table-row-length": ({"tables": [{"columns": ["a", "b"], "rows": [[1]]}]}, "tables[0].rows[0]: has 1 cells for 2"),
    "table-cell": ({"tables": [{"columns": ["a"], "rows": [[[1, 2]]]}]}, "tables[0].rows[0][0]: must be a number"),
    "verdict": ({"verdicts": [{"claim": "x", "verdict": "maybe"}]}, "verdicts[0].verdict: 'maybe' is not one of"),
    "case-json": ({"cases": [{"title": "c"}]}, "cases[0].json: missing"),
    "values-key": ({"values": {"not an identifier": 1}}, "values: key 'not an identifier' is not an identifier"),
}


@pytest.mark.parametrize("name", sorted(BAD_CONTENT))
def test_schema_errors_name_the_field(name):
    data, message = BAD_CONTENT[name]
    with pytest.raises(SchemaError) as exc:
        SectionContent.from_dict(data)
    assert message in str(exc.value)


def test_schema_lists_every_problem_and_accepts_good_content():
    with pytest.raises(SchemaError) as exc:
        SectionContent.from_dict({"tables": [{"columns": ["a"], "rows": [[1, 2]]}], "verdicts": [{"verdict": "x"}]})
    assert len(exc.value.problems) == 3  # the row, the verdict's claim, the verdict
    good = SectionContent.from_dict({"values": {"n": 3, "pairs": [[0, 1]]}, "figures": [_LINES]})
    assert good.figures[0].panels[0].series[0].style == "line" and good.values["pairs"] == [[0, 1]]


def test_document_round_trip_and_producer_renderer_agree(fixture_html):
    doc = ReportDocument.from_dict(fixture_report())
    again = ReportDocument.from_dict(json.loads(json.dumps(doc.as_dict())))
    assert again == doc and again.as_dict() == doc.as_dict()
    assert render_html(doc) == fixture_html


def test_foreign_and_old_schema_versions_are_refused():
    for version in (1, 999, None):
        with pytest.raises(SchemaError, match="schema_version"):
            validate_report({**fixture_report(), "schema_version": version})


def test_findings_must_point_at_the_ledger():
    rep = fixture_report()
    rep["findings"].append({"claim": "no.such.claim", "question": "?", "section": "nowhere"})
    with pytest.raises(SchemaError) as exc:
        validate_report(rep)
    assert "'no.such.claim' is not a claim of the ledger" in str(exc.value)
    assert "'nowhere' is not a section of the report" in str(exc.value)


def test_ledger_row_has_the_fields_of_a_claim_result():
    from dataclasses import fields

    from attsync_verify.ledger.claims import ClaimResult

    assert [f.name for f in fields(LedgerRow)][:3] == ["claim", "verdict", "statement"]
    assert {f.name for f in fields(LedgerRow)} == {f.name for f in fields(ClaimResult)} | {"runtime_s"}
    from attsync_verify.ledger import claims, schema

    assert (schema.SOURCES, schema.VERDICTS) == (claims.SOURCES, claims.VERDICTS)


def test_schema_module_imports_nothing_heavy():
    """ledger/schema.py (with its reader, ledger/schema_reader.py) is the seam both sides import: the
    standard library and errors only."""
    import ast

    import attsync_verify.ledger.schema as S
    import attsync_verify.ledger.schema_reader as SR

    mods = set()
    for mod in (S, SR):
        tree = ast.parse(Path(mod.__file__).read_text())
        mods |= {(n.module or "", n.level) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        mods |= {(a.name, 0) for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    mods.discard(("schema_reader", 1))  # the seam's own two halves
    assert {m for m, level in mods if level} == {"errors"}
    assert {m.split(".")[0] for m, level in mods if not level} <= {"__future__", "json", "math", "dataclasses", "types",
                                                                    "typing", "collections"}


# -- typeset mathematics ---------------------------------------------------------------------------

def test_every_claim_has_latex_that_converts_to_mathml():
    from latex2mathml.converter import convert

    from attsync_verify.ledger.claims import all_claims
    from attsync_verify.report.mathml import latex_to_mathml

    claims = all_claims()
    missing = [c.id for c in claims if not c.latex]
    assert missing == []
    for c in claims:
        raw = convert(c.latex)
        assert "\\" not in raw, f"{c.id}: latex2mathml left an unknown command: {raw}"
        assert str(latex_to_mathml(c.latex, c.statement)).startswith('<math xmlns="http://www.w3.org/1998/Math/MathML"')


def test_mathml_is_rewritten_through_a_whitelist():
    from attsync_verify.report.mathml import latex_to_mathml, safe_mathml

    # latex2mathml copies \text{...} verbatim: a <script> there must not reach the page
    assert "<script" not in str(latex_to_mathml(r"\text{<script>alert(1)</script>}", "alt"))
    assert str(safe_mathml('<math><mi onclick="x()">x</mi></math>', "x")) == '<code class="math-fallback">x</code>'
    assert str(safe_mathml("<div>x</div>", "x")) == '<code class="math-fallback">x</code>'
    ok = str(safe_mathml("<math><mo>&dd;</mo><mtext>a &lt; b</mtext></math>", "d"))
    assert ok == ('<math xmlns="http://www.w3.org/1998/Math/MathML" alttext="d"><mo>\u2146</mo>'
                  "<mtext>a &lt; b</mtext></math>")


def test_sympy_mathml_is_well_formed_and_passes_the_whitelist():
    from attsync_verify.analysis.symbolic.mathml import characteristic_matrix_mathml
    from attsync_verify.report.mathml import safe_mathml

    m = characteristic_matrix_mathml()
    ET.fromstring(m)
    out = str(safe_mathml(m, "Delta(s)"))
    assert out.startswith("<math") and "\u0394" in out and "math-fallback" not in out


# -- findings first ---------------------------------------------------------------------------------

def test_the_headline_table_names_existing_claims_and_sections():
    from attsync_verify.ledger.claims import all_claims
    from attsync_verify.ledger.headlines import HEADLINES, MAX_FINDINGS, MIN_FINDINGS, findings
    from attsync_verify.ledger.sections import section_modules

    ids = {c.id for c in all_claims()}
    secs = {m.SECTION_ID for m in section_modules()}
    assert [h.claim for h in HEADLINES if h.claim not in ids] == []
    assert [h.section for h in HEADLINES if h.section is not None and h.section not in secs] == []
    assert MIN_FINDINGS <= len(findings(ids, secs)) <= MAX_FINDINGS
    sim1 = next(h for h in HEADLINES if h.claim == "simulation.sim1")
    assert findings({"simulation.sim1"}, set()) == [{"claim": "simulation.sim1", "question": sim1.question,
                                                     "section": None}]


@pytest.mark.xdist_group("quick")
def test_quick_page_opens_with_findings_whose_verdicts_are_the_ledgers(quick_site):
    out, rep = quick_site
    html = (out / "index.html").read_text()
    assert html.index('id="findings"') < html.index('id="ledger"') < html.index('id="section-')
    ledger = {c["claim"]: c for c in rep["ledger"]["claims"]}
    assert 5 <= len(rep["findings"]) <= 10
    found = re.findall(r'<li class="finding" id="finding-([^"]+)">\n<div class="finding-head"><span class="badge '
                       r'v-([a-z-]+)">', html)
    assert [cid for cid, _ in found] == [f["claim"] for f in rep["findings"]]
    assert all(ledger[cid]["verdict"] == v for cid, v in found)
    ids = set(re.findall(r'\bid="([^"]+)"', html))
    for href in re.findall(r'<p class="finding-links">.*?</p>', html, flags=re.S):
        for target in re.findall(r'href="([^"]+)"', href):
            assert (target[1:] in ids) if target.startswith("#") else (out / target).is_file(), target
    sources = [c["source"] for c in rep["ledger"]["claims"]]
    rows = re.findall(r'<tr id="claim-([^"]+)" class="claim-row', html)
    order = {"paper": 0, "reading": 1, "finding": 2}
    by_id = {c["claim"]: c for c in rep["ledger"]["claims"]}
    assert [order[by_id[r]["source"]] for r in rows] == sorted(order[s] for s in sources)  # paper first


@pytest.mark.xdist_group("quick")
def test_quick_page_shows_mathml_and_wide_figures(quick_site):
    out, rep = quick_site
    html = (out / "index.html").read_text()
    assert html.count('<math xmlns="http://www.w3.org/1998/Math/MathML"') >= len(rep["ledger"]["claims"])
    assert 'class="math-fallback"' not in html
    widths = [float(w) for w in re.findall(r'<svg\b[^>]*?\bwidth="([0-9.]+)pt"', html)]
    assert widths and min(widths) * 4 / 3 >= 640  # CSS px: 1 pt = 4/3 px


@pytest.mark.xdist_group("quick")
def test_section_prose_is_rendered_from_values(quick_site):
    out, rep = quick_site
    html = (out / "index.html").read_text()
    for s in rep["sections"]:
        assert "paragraphs" not in s["content"] and s["content"]["values"]
        assert (Path(render_html.__globals__["TEMPLATES"]) / "sections" / f"{s['id']}.html").is_file()
    sim = next(s for s in rep["sections"] if s["id"] == "simulation")["content"]["values"]
    assert f"They are integrated with RKMK4 at dt = {sim['dt']:g} s" in html
    st = next(s for s in rep["sections"] if s["id"] == "stability")["content"]["values"]
    assert f"by a factor between {st['min_ratio']:.3g} and {st['max_ratio']:.3g} where" in html


def test_check_draws_no_progress_off_a_terminal(capsys):
    assert main(["check", "model.trace_hat", "--level", "quick"]) == 0
    out, err = capsys.readouterr()
    assert "model.trace_hat" in out and err == ""


# -- a report is replaced as a whole (issue 25) -------------------------------------------------------

def _kill_mid_write(tmp_path, *, at: int, commit: bool) -> None:
    """A second report run into ``tmp_path`` that is killed with SIGKILL (kill -9, no cleanup of any kind) at its
    ``at``-th staged file or, with ``commit``, during the renames after the journal. The run is a forked child of
    this process (it has the package imported already: a fresh interpreter would spend its time importing); the
    child never returns into pytest: it dies by the signal or leaves with ``os._exit``."""
    import signal
    import traceback

    from attsync_verify.report import render

    pid = os.fork()
    if pid == 0:  # the child
        code = 0
        try:
            calls = [0]
            real = render._stage_file

            def stage(staging, rel, data):
                calls[0] += 1
                if calls[0] == at:
                    os.kill(os.getpid(), signal.SIGKILL)  # kill -9 mid-write
                real(staging, rel, data)

            render._stage_file = stage
            if commit:
                real_replace = os.replace

                def replace(a, b):
                    if str(b).endswith("index.html") and ".attsync-staging" not in str(b):
                        os.kill(os.getpid(), signal.SIGKILL)  # kill -9 during the renames, after the journal
                    real_replace(a, b)

                os.replace = replace
            report = small_report()
            report["header"]["level"] = "second-run"
            render.write_site(report, tmp_path, report_json=True)
        except BaseException:  # noqa: BLE001 (shown to the parent's assertion through stderr and the exit code)
            traceback.print_exc()
            code = 1
        finally:
            os._exit(code)  # reached only when the kill did not come
    deadline = time.monotonic() + 300
    while (done := os.waitpid(pid, os.WNOHANG))[0] == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    if done[0] == 0:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        pytest.fail("the killed report run hung")
    status = done[1]
    assert os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL, f"wait status {status}"


@pytest.mark.parametrize("at", [1, 2, 3])
def test_kill_9_while_staging_leaves_the_old_report_whole(tmp_path, at):
    write_site(small_report(), tmp_path, report_json=True)
    before = {p.relative_to(tmp_path): p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()
              and ".attsync-staging" not in p.parts}
    _kill_mid_write(tmp_path, at=at, commit=False)
    after = {p.relative_to(tmp_path): p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()
             and ".attsync-staging" not in p.parts}
    assert after == before  # the old report, byte for byte
    write_site(small_report(), tmp_path, report_json=True)  # the next run drops the dead run's staging
    assert not (tmp_path / ".attsync-staging").exists() and not list(tmp_path.rglob("*.tmp"))


def test_kill_9_during_the_renames_is_finished_by_the_next_run(tmp_path):
    write_site(small_report(), tmp_path, report_json=True)
    _kill_mid_write(tmp_path, at=10**9, commit=True)
    assert (tmp_path / ".attsync-commit.json").exists()  # the journal of the interrupted commit
    from attsync_verify.report.render import _roll_forward

    _roll_forward(tmp_path)  # what the next run does first, under the lock
    data = json.loads((tmp_path / "report.json").read_text())
    assert data["header"]["level"] == "second-run"  # the new report, whole: page, cases, json, manifest
    manifest = json.loads((tmp_path / ".attsync-manifest.json").read_text())
    assert all((tmp_path / f).is_file() for f in manifest["files"])
    assert not (tmp_path / ".attsync-commit.json").exists() and not (tmp_path / ".attsync-staging").exists()


def test_two_reports_into_one_out_do_not_interleave(tmp_path):
    """Four threads, two report runs each, into one OUT. Without the lock (fcntl.flock made a no-op) one run per
    thread already leaves a broken OUT every time; two make each thread's second run meet the others' runs."""
    import threading

    errors: list[BaseException] = []

    def run() -> None:
        try:
            for _ in range(2):
                write_site(small_report(), tmp_path, report_json=True)
        except BaseException as exc:  # noqa: BLE001 (reported below)
            errors.append(exc)

    threads = [threading.Thread(target=run) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    manifest = json.loads((tmp_path / ".attsync-manifest.json").read_text())
    assert all((tmp_path / f).is_file() for f in manifest["files"])
    assert not (tmp_path / ".attsync-staging").exists() and not list(tmp_path.rglob("*.tmp"))


def test_heatmap_true_log_axes_and_a_norm_centred_on_zero():
    """A stability-chart-like heatmap (issue 23): raw values on a log x and a symlog y axis (c = 0 keeps its row),
    RdBu_r on a norm centred on 0 reaching as far both sides, the zero contour drawn and named in the legend."""
    from matplotlib.colors import TwoSlopeNorm

    from attsync_verify.report.figures import draw_heatmap

    x, y = [0.1, 0.5, 1.0, 2.0, 4.0], [0.0, 1.0, 4.0, 16.0]
    z = [[round(0.3 * T - 0.1 * c - 0.5, 6) for T in x] for c in y]
    spec = {"kind": "heatmap", "x": x, "y": y, "z": z, "xlabel": "delay T [s]", "ylabel": "c [N m s/rad]",
            "zlabel": "spectral abscissa [1/s]", "xscale": "log", "yscale": "symlog", "cmap": "RdBu_r", "center": 0.0,
            "overlays": [{"label": "your gains", "x": [1.0], "y": [4.0], "style": "markers"}]}
    ax = draw_heatmap(spec).axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "symlog"
    mesh = ax.collections[0]
    assert isinstance(mesh.norm, TwoSlopeNorm) and mesh.norm.vcenter == 0.0
    assert mesh.norm.vmax == pytest.approx(-mesh.norm.vmin) and mesh.cmap.name == "RdBu_r"
    assert any(type(c).__name__ == "QuadContourSet" for c in ax.collections)
    labels = ax.get_legend_handles_labels()[1]
    assert labels[0] == "boundary: spectral abscissa [1/s] = 0" and "your gains" in labels
    lo, hi = ax.get_ylim()
    assert lo < 0.0 < 1.0 < hi  # c = 0 is on the axis
    # the defaults draw as before: linear axes, viridis, no boundary
    plain = draw_heatmap({k: v for k, v in spec.items() if k not in ("xscale", "yscale", "cmap", "center")}).axes[0]
    assert plain.get_xscale() == "linear" and plain.collections[0].cmap.name == "viridis"
    assert not any(type(c).__name__ == "QuadContourSet" for c in plain.collections)


def test_log_axis_tick_labels_are_plain_text_with_matplotlibs_choice_of_ticks():
    """Log and symlog tick labels are written as text (``10⁻²``), not mathtext, on the same ticks matplotlib
    labels: the labels of a page figure equal matplotlib's own labels passed through plain_log_label, and the
    SVG holds no mathtext. Mutant: a formatter that labels every tick (minor ones too) fails the comparison."""
    from matplotlib.ticker import LogFormatterSciNotation

    from attsync_verify.report import figures as F

    def labels(fig):
        fig.canvas.draw()
        return [[t.get_text() for t in ax.get_yticklabels(which="both")] for ax in fig.axes]

    spec = {"kind": "lines", "id": "log", "title": "", "xlabel": "t", "caption": "",
            "panels": [{"ylabel": "a", "yscale": "log", "series": [
                {"label": "e", "x": [0.0, 1.0, 2.0, 3.0], "y": [1e-6, 3e-4, 2e-2, 0.5]}]},
                {"ylabel": "b", "yscale": "symlog", "series": [
                    {"label": "d", "x": [0.0, 1.0, 2.0, 3.0], "y": [-10.0, -1e-3, 1e-2, 100.0]}]}]}
    typed = F._typed(spec)
    want = [[F.plain_log_label(s) for s in ax] for ax in labels(F.draw_lines(typed))]
    assert any("$" in s for ax in labels(F.draw_lines(typed)) for s in ax), "matplotlib's own labels are mathtext"
    fig = F.draw_lines(typed)
    F._plain_log_labels(fig)
    got = labels(fig)
    assert got == want and any(s for ax in got for s in ax)
    assert "10⁻²" in sum(got, []) and "−10¹" in sum(got, [])
    svg = F.svg_from_figure(F.draw_lines(typed), salt="t", tight=False)
    assert "mathdefault" not in svg and "10⁻²" in svg

    class EveryTick(LogFormatterSciNotation):  # the mutant: minor ticks labelled as well
        def __call__(self, x, pos=None):
            return F.plain_log_label(LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(1e9, 1e9))(x, pos))

    bad = F.draw_lines(typed)
    for ax in bad.axes:
        ax.yaxis.set_minor_formatter(EveryTick())
    assert labels(bad) != want
