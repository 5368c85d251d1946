"""The notebook API (issue 16): ``attsync_verify.verify(scenario)`` returns a ``Report`` with
``.verdicts``, ``.to_json()``, ``.save(dir)`` and ``_repr_html_`` (the same page), from a path, a
Scenario or a dict; bad input is refused before any work; importing the package stays light."""

from __future__ import annotations

import html
import json
import re
import subprocess
import sys
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import attsync_verify as av
from attsync_verify.errors import AttsyncError, ConfigError
from attsync_verify.sim.presets import preset
from attsync_verify.sim.scenario import scenario_from_dict

SMALL = {"name": "small", "network": {"topology": "path:3"}, "delay": {"T": 0.5},
         "integration": {"dt": 0.05, "t_end": 40}, "verify": {"delays": [0.5], "starts": 2}}


@pytest.fixture(scope="module")
def report():
    return av.verify(SMALL)


def test_verify_returns_a_report(report):
    assert isinstance(report, av.Report)
    assert report.verdicts == {"scenario.local_stability": "proved", "scenario.theorem1": "holds-on-samples",
                               "scenario.W_nonincreasing": "holds-on-samples",
                               "scenario.certificate": "holds-on-samples"}
    assert report.exit_code == 0
    assert report.document["header"]["level"] == "default"   # the CLI's default level (issue 23)
    assert report.values["name"] == "small" and report.values["basin"]["starts"] == 2
    assert report.figure("scenario-initial-condition")["kind"] == "lines"
    with pytest.raises(KeyError, match="no figure"):
        report.figure("nope")
    with pytest.raises(KeyError, match="no section"):
        report.section("stability")
    assert repr(report) == "<Report 'attsync-verify: scenario report, small': proved 1, holds-on-samples 3>"
    assert report.values["stability"]["locally_stable"]  # (the example of verify's docstring)


@pytest.fixture(scope="module")
def saved(report, tmp_path_factory):
    return report.save(tmp_path_factory.mktemp("saved") / "a" / "b")  # parents are created


def test_to_json_save_and_load_round_trip(report, saved, tmp_path):
    doc = json.loads(report.to_json())
    assert doc == report.document
    assert saved.name == "index.html" and saved.parent.name == "b"
    assert json.loads((saved.parent / "report.json").read_text()) == doc
    again = av.Report.load(saved.parent / "report.json")
    assert again.verdicts == report.verdicts and again.document == report.document
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="not a directory"):
        report.save(tmp_path / "file")


def test_repr_html_is_the_same_page_in_a_frame(report, saved):
    frame = report._repr_html_()
    m = re.fullmatch(r'<iframe srcdoc="(.*)" style="[^"]*" title="[^"]*"></iframe>', frame, re.S)
    assert m, frame[:200]
    assert html.unescape(m.group(1)) == saved.read_text()
    assert '"' not in m.group(1)  # the page is fully escaped inside the attribute


@contextmanager
def _inputs(stand_in: dict):
    """Record what :func:`attsync_verify.verify` hands its builder (``build_scenario_report(config, input)``)
    instead of building: the list of (config, ScenarioInput), one per call; each returns ``stand_in``."""
    from attsync_verify.report import assemble

    seen: list = []

    def record(config, scenario_input, **_kw):
        seen.append((config, scenario_input))
        return stand_in

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(assemble, "build_scenario_report", record)
        yield seen


def _same_system(a, b) -> bool:
    """Two ScenarioInputs describe the same system, arrays and [verify] table."""
    from attsync_verify.io import dumps

    return (a.spec == b.spec and dumps(a.scenario.describe()) == dumps(b.scenario.describe())
            and np.array_equal(a.scenario.R0, b.scenario.R0) and np.array_equal(a.scenario.w0, b.scenario.w0))


def test_verify_takes_a_path_a_scenario_or_a_dict(report, tmp_path):
    """A path, a str path, a Scenario with a [verify] table and the dict hand verify's builder the same system and
    table under the same config (the report is a function of them: the fixture builds it from the dict), the two
    paths with the file and its text, the Scenario and the dict with none (so the header names no file, and the
    reproducibility commands say the scenario was built in Python: the fixture's)."""
    toml = tmp_path / "small.toml"
    toml.write_text('name = "small"\n[network]\ntopology = "path:3"\n[delay]\nT = 0.5\n[integration]\ndt = 0.05\n'
                    't_end = 40\n[verify]\ndelays = [0.5]\nstarts = 2\n')
    sc = scenario_from_dict(SMALL, name="small")
    with _inputs(report.document) as seen:
        reports = [av.verify(toml), av.verify(str(toml), seed=0), av.verify(sc, verify_table={"delays": [0.5],
                                                                                                   "starts": 2}),
                   av.verify(SMALL)]
    assert all(isinstance(r, av.Report) for r in reports)
    (c_path, i_path), (c_str, i_str), (c_sc, i_sc), (c_dict, i_dict) = seen
    assert c_path == c_str == c_sc == c_dict
    assert all(_same_system(i, i_dict) for i in (i_path, i_str, i_sc))
    assert (i_path.path, i_path.text) == (i_str.path, i_str.text) == (str(toml), toml.read_text())
    assert (i_sc.path, i_sc.text) == (i_dict.path, i_dict.text) == (None, None)
    assert report.document["header"]["scenario"] == {"name": "small", "file": None}
    assert any("built in Python" in c for c in report.document["reproducibility"]["commands"])


def test_the_certificate_is_the_certify_commands(report):
    """The notebook's certificate numbers are ``certify_record`` of the same scenario (what ``attsync-verify
    certify --config`` prints): here the tree's T1-tree certificate certifies the initial condition."""
    from attsync_verify.cli.certify import certify_record
    from attsync_verify.io import dumps

    rec = json.loads(dumps(certify_record(scenario_from_dict(SMALL, name="small"))))
    cert = report.values["certificate"]
    for key in ("W0", "W0_terms", "certificates", "certified", "largest_certified_cone_deg", "cone", "rule", "graph"):
        assert cert[key] == rec[key], key
    assert cert["certified"] and cert["best_certificate"] == "T1-tree"
    assert report.claims[3]["message"].startswith("the initial condition is certified (W(0) = ")
    assert report.values["twisted_stability"] == {**report.values["twisted_stability"], "applies": False, "rows": []}


def test_a_preset_scenario_with_a_verify_table(report):
    """A preset Scenario with a [verify] table: the table replaces the preset's, and the ledger's two first claims
    (run on the input verify builds) say what K_D = 0 does."""
    from attsync_verify.ledger.checks.scenario import claims_for
    from attsync_verify.ledger.claims import run_claim
    from attsync_verify.ledger.evidence import gather
    from attsync_verify.ledger.evidence.scenario import scenario_registry

    with _inputs(report.document) as seen:
        av.verify(replace(preset("paper-sim1"), t_end=20.0), verify_table={"delays": [1.0], "starts": 0})
    ((config, inp),) = seen
    assert inp.spec.delays == (1.0,) and inp.spec.starts == 0 and inp.scenario.t_end == 20.0
    budget = config.budget()
    local, thm = claims_for(inp)[:2]
    ev = gather(sorted({*local.requires, *thm.requires}), budget, scenario_registry(inp))
    # K_D = 0 on the paper's tree at T = 1: locally unstable, Theorem 1 does not apply
    assert (local.id, run_claim(local, budget, ev).verdict) == ("scenario.local_stability", "violated")
    assert (thm.id, run_claim(thm, budget, ev).verdict) == ("scenario.theorem1", "not-checked")


@pytest.mark.parametrize("bad, error", [
    (42, "scenario must be a path to a TOML file, a Scenario or a dict"),
    ({**SMALL, "verify": {"starts": -3}}, "[verify] starts"),
    ({**SMALL, "gains": {"k_P": -1}}, "[gains] k_P must be positive"),
    ({**SMALL, "extra": {}}, "unknown section or key 'extra'"),
], ids=["type", "verify", "gain", "unknown"])
def test_bad_input_is_refused(bad, error):
    with pytest.raises(AttsyncError) as exc:
        av.verify(bad)
    assert error in str(exc.value)


def test_a_missing_file_is_file_not_found():
    """A missing scenario file is the builtin FileNotFoundError (issue 23), naming the path."""
    with pytest.raises(FileNotFoundError, match="scenario.toml"):
        av.verify("/nonexistent/scenario.toml")


def test_bad_level_and_table_are_refused():
    with pytest.raises(ConfigError, match="level must be one of"):
        av.verify(SMALL, level="fast")
    with pytest.raises(ConfigError, match="unknown key 'n' in"):
        av.verify(SMALL, verify_table={"n": 3})


def test_importing_the_package_does_not_import_the_report_machinery():
    code = ("import sys, attsync_verify; print(sorted(m for m in ('attsync_verify.report.assemble', "
            "'attsync_verify.report.render', 'attsync_verify.ledger.planner', 'jinja2', 'matplotlib', 'sympy') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[1])
    assert out.stdout.strip() == "[]"
    assert av.verify.__module__ == "attsync_verify.api" and "verify" in av.__all__ and "Report" in av.__all__
