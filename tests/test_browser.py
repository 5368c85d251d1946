"""The report page in a real browser: headless Chromium (Debian's ``chromium``, installed by ``.ci/run``)
opens it from file://, with no console messages (the page has no scripts, so any message is an error:
a CSP violation, a failed load, a parse problem), every figure present, and a PNG screenshot.

Layout is measured on a copy of the page with one inline measuring script added (and the CSP of
that copy relaxed to allow it; the page itself stays script-free): every ``<math>`` element has a
non-zero rendered size, every figure is at least 640 px wide and its plot area (the widest axes
of its SVG) is at least half the figure's width.

Chromium is driven from the command line: ``--dump-dom`` for the DOM after load (with ``--screenshot`` in
the same start, for the PNG) and ``--enable-logging=stderr --v=0`` for the console (each console message is an
``INFO:CONSOLE`` line).
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

from attsync_verify.report.assemble import build_report
from attsync_verify.report.config import resolve_config
from attsync_verify.report.render import write_site

CHROMIUM = Path("/usr/bin/chromium")
FIXTURE = Path(__file__).parent / "data" / "report_fixture.json"

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium not installed at /usr/bin/chromium "
                                                                 "(apt-get install chromium; .ci/run installs it)")]


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
           f"--user-data-dir={tmp / 'chromium-profile'}", "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def open_page(page: Path, tmp: Path, *, screenshot: Path | None = None) -> tuple[str, list[str]]:
    """The DOM after load and the console messages of ``page`` opened from file://; with ``screenshot``, the
    same load also writes a PNG of a 1280 x 3000 px window there (one Chromium start for both)."""
    shot = [f"--screenshot={screenshot}", "--window-size=1280,3000"] if screenshot is not None else []
    res = _chromium(tmp, "--dump-dom", *shot, page.resolve().as_uri())
    assert res.returncode == 0, res.stderr[-2000:]
    console = [line for line in res.stderr.splitlines() if ":CONSOLE" in line]
    return res.stdout, console


def expected_figures(report: dict) -> int:
    """Figures the page must show: every section figure, plus cases and counterexamples with time series."""
    from attsync_verify.report.figures import has_figure_data

    n = 0
    for s in report["sections"]:
        content = s.get("content") or {}
        n += len(content.get("figures", []))
        n += sum(1 for c in content.get("cases", []) if has_figure_data(c.get("json")))
    n += sum(1 for c in report["ledger"]["claims"] if has_figure_data(c.get("counterexample")))
    return n


#: runs in the measuring copy only: sizes of every <math> and, per figure, the SVG's width and the width
#: of its widest axes background (matplotlib's ``axes_N`` group opens with its ``patch_M`` rectangle)
MEASURE = """<script>
(function () {
  var out = {math: [], figures: []};
  document.querySelectorAll("math").forEach(function (m) {
    var r = m.getBoundingClientRect(); out.math.push([r.width, r.height]);
  });
  document.querySelectorAll("figure.fig").forEach(function (f) {
    var svg = f.querySelector("svg"); var rec = {id: f.getAttribute("data-figure-id"), width: 0, plot: 0};
    if (svg) {
      rec.width = svg.getBoundingClientRect().width;
      svg.querySelectorAll("g[id]").forEach(function (g) {
        if (!/axes_[0-9]+$/.test(g.id)) return;
        var patch = g.querySelector("g[id] > path");
        if (patch) rec.plot = Math.max(rec.plot, patch.getBoundingClientRect().width);
      });
    }
    out.figures.push(rec);
  });
  var pre = document.createElement("pre"); pre.id = "measured"; pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
})();
</script>"""
WINDOW = "--window-size=1280,2000"


def measure(page: Path, tmp: Path) -> dict:
    """Rendered sizes of the page's math and figures (see :data:`MEASURE`), at a 1280 px wide window."""
    html = page.read_text(encoding="utf-8")
    html = html.replace("default-src 'none';", "default-src 'none'; script-src 'unsafe-inline';", 1)
    copy = page.with_name("measure.html")
    copy.write_text(html.replace("</body>", MEASURE + "\n</body>", 1), encoding="utf-8")
    res = _chromium(tmp, WINDOW, "--dump-dom", copy.resolve().as_uri())
    copy.unlink()
    assert res.returncode == 0, res.stderr[-2000:]
    found = re.search(r'<pre id="measured">(.*?)</pre>', res.stdout, flags=re.S)
    assert found, "the measuring script did not run"
    return json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))


def check_layout(page: Path, tmp: Path) -> dict:
    sizes = measure(page, tmp)
    assert sizes["math"], "no <math> element on the page"
    flat = [s for s in sizes["math"] if not (s[0] > 0 and s[1] > 0)]
    assert not flat, f"{len(flat)} of {len(sizes['math'])} <math> elements render with zero size"
    for f in sizes["figures"]:
        assert f["width"] >= 640, f"figure {f['id']} is {f['width']:.0f} px wide (< 640)"
        assert f["plot"] >= 0.5 * f["width"], f"figure {f['id']}: plot area {f['plot']:.0f} px of {f['width']:.0f} px"
    return sizes


def check_page(page: Path, report: dict, tmp: Path) -> None:
    png = tmp / f"{page.parent.name}.png"
    dom, console = open_page(page, tmp, screenshot=png)
    assert console == [], "console messages:\n" + "\n".join(console)
    figures = re.findall(r'<figure class="fig"[^>]*>(.*?)</figure>', dom, flags=re.S)
    with_svg = [f for f in figures if "<svg" in f]
    want = expected_figures(report)
    assert want > 0
    assert len(figures) == len(with_svg) == want
    assert f'data-figures="{want}"' in dom
    assert "figure could not be drawn" not in dom
    sizes = check_layout(page, tmp)
    assert len(sizes["figures"]) == want
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


@pytest.fixture(scope="module")
def fixture_site(tmp_path_factory) -> tuple[Path, dict]:
    """The fixture report rendered once for the module: (its page, the report). Tests read it, never write it."""
    report = json.loads(FIXTURE.read_text())
    return write_site(report, tmp_path_factory.mktemp("fixture") / "fixture"), report


def test_fixture_page_in_chromium(tmp_path, fixture_site):
    page, report = fixture_site
    check_page(page, report, tmp_path)


def test_generated_simulation_page_in_chromium(tmp_path):
    """A real (reduced) report: the simulation section and its claims at the quick level."""
    cfg_file = tmp_path / "reduced.toml"
    cfg_file.write_text('[budget]\nlevel = "quick"\n[run]\njobs = 1\nsections = ["simulation"]\n'
                        'claims = ["simulation"]\n')
    report = build_report(resolve_config(config_file=cfg_file), progress=False)
    page = write_site(report, tmp_path / "generated", report_json=True)
    sim = next(s for s in report["sections"] if s["id"] == "simulation")
    assert sim["status"] == "ok", sim["error"]
    check_page(page, report, tmp_path)


def test_layout_checks_can_fail(tmp_path, fixture_site):
    """The size checks can fail (mutants of the fixture page): a <math> element with no size, a figure
    whose plot is a fifth of its width (what a legend widening the canvas did), a figure shown 300 px wide.
    The page is self-contained (inline SVG, no other file), so a mutant is a copy of its text anywhere."""
    good = fixture_site[0].read_text()
    page = tmp_path / "page" / "index.html"
    page.parent.mkdir()
    mutants = {"zero size": good.replace("<math ", '<math style="display: none" ', 1),
               "plot area": good.replace('<g id="', '<g transform="scale(0.2)" id="', 1),
               "px wide": good.replace("<svg ", '<svg style="width: 300px" ', 1)}
    for message, html in mutants.items():
        page.write_text(html)
        with pytest.raises(AssertionError, match=message):
            check_layout(page, tmp_path)


def test_console_errors_are_detected(tmp_path):
    """The check can fail: a page that logs an error and fetches from the network is caught."""
    page = tmp_path / "bad" / "index.html"
    page.parent.mkdir()
    page.write_text('<!DOCTYPE html><html><head><meta charset="utf-8"><meta http-equiv="Content-Security-Policy" '
                    "content=\"default-src 'none'\"></head><body><img src=\"https://example.invalid/x.png\">"
                    "</body></html>")
    _, console = open_page(page, tmp_path)
    assert console and "Content Security Policy" in console[0]
