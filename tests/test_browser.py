"""The report page in a real browser: headless Chromium (Debian's ``chromium``, installed by ``.ci/run``)
opens it from file://, with no console messages (the page has no scripts, so any message is an error:
a CSP violation, a failed load, a parse problem), every figure present, and a PNG screenshot.

Chromium is driven from the command line: ``--dump-dom`` for the DOM after load and
``--enable-logging=stderr --v=0`` for the console (each console message is an ``INFO:CONSOLE`` line).
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest

from attsync_verify.report.render import write_site
from attsync_verify.report.assemble import build_report
from attsync_verify.report.config import resolve_config

CHROMIUM = Path("/usr/bin/chromium")
FIXTURE = Path(__file__).parent / "data" / "report_fixture.json"

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium not installed at /usr/bin/chromium "
                                                                 "(apt-get install chromium; .ci/run installs it)")]


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
           f"--user-data-dir={tmp / 'chromium-profile'}", "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def open_page(page: Path, tmp: Path) -> tuple[str, list[str]]:
    """The DOM after load and the console messages of ``page`` opened from file://."""
    res = _chromium(tmp, "--dump-dom", page.resolve().as_uri())
    assert res.returncode == 0, res.stderr[-2000:]
    console = [line for line in res.stderr.splitlines() if ":CONSOLE" in line]
    return res.stdout, console


def screenshot(page: Path, tmp: Path) -> Path:
    png = tmp / f"{page.parent.name}.png"
    res = _chromium(tmp, f"--screenshot={png}", "--window-size=1280,3000", page.resolve().as_uri())
    assert res.returncode == 0, res.stderr[-2000:]
    return png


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


def check_page(page: Path, report: dict, tmp: Path) -> None:
    dom, console = open_page(page, tmp)
    assert console == [], "console messages:\n" + "\n".join(console)
    figures = re.findall(r'<figure class="fig"[^>]*>(.*?)</figure>', dom, flags=re.S)
    with_svg = [f for f in figures if "<svg" in f]
    want = expected_figures(report)
    assert want > 0
    assert len(figures) == len(with_svg) == want
    assert f'data-figures="{want}"' in dom
    assert "figure could not be drawn" not in dom
    png = screenshot(page, tmp)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_fixture_page_in_chromium(tmp_path):
    report = json.loads(FIXTURE.read_text())
    page = write_site(report, tmp_path / "fixture")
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


def test_console_errors_are_detected(tmp_path):
    """The check can fail: a page that logs an error and fetches from the network is caught."""
    page = tmp_path / "bad" / "index.html"
    page.parent.mkdir()
    page.write_text('<!DOCTYPE html><html><head><meta charset="utf-8"><meta http-equiv="Content-Security-Policy" '
                    "content=\"default-src 'none'\"></head><body><img src=\"https://example.invalid/x.png\">"
                    "</body></html>")
    _, console = open_page(page, tmp_path)
    assert console and "Content Security Policy" in console[0]
