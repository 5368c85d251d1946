"""The scenario report and verify() with per-link delays (issue 22): the per-link stability, W and rule, and the
page's per-link table."""

from __future__ import annotations

import json

import numpy as np
import pytest

import attsync_verify as av
from attsync_verify.errors import ConfigError
from attsync_verify.ledger.evidence.scenario import conditions, validate_for_report
from attsync_verify.sim.scenario import VerifySpec, scenario_from_dict

pytestmark = pytest.mark.xdist_group("per-link")   # one worker builds the module's report once (xdist loadgroup)

#: dt = 0.125 (half the links' common divisor 0.25, the largest the per-link W takes) and t_end = 30 s: every run
#: settles within it, so no slow run is re-run longer (per-link delays run on the numpy loop); the chart at 0.5 s.
PER_LINK = {"name": "small-per-link", "network": {"topology": "path:3"},
            "delay": {"T": 0.5, "links": [[1, 2, 0.25]], "directed": [[3, 2, 1.0]]},
            "integration": {"dt": 0.125, "t_end": 30}, "verify": {"delays": [0.5], "starts": 2}}


@pytest.fixture(scope="module")
def report():
    return av.verify(PER_LINK)


@pytest.fixture(scope="module")
def page(report, tmp_path_factory):
    """The page ``report.save`` writes (rendered once for the module: Report.html() is the same renderer, and
    tests/test_api.py holds the two pages equal)."""
    out = report.save(tmp_path_factory.mktemp("per-link") / "r")
    return (out / "index.html").read_text(encoding="utf-8") if out.is_dir() else out.read_text(encoding="utf-8")


def test_verify_takes_per_link_delays(report, page):
    v = report.verdicts
    assert v["scenario.local_stability"] == "proved"          # the per-link roots, certified
    assert v["scenario.W_nonincreasing"] == "holds-on-samples"  # the per-link W along the runs
    assert v["scenario.certificate"] == "holds-on-samples"
    c = report.values["conditions"]
    # c_i = (k_P/2) sum_j (T_ij + T_ji): body 2 receives with 0.25 and 1.0 and sends with 0.25 and 0.5
    assert c["rule_required"] == [5.0, 20.0, 15.0]
    assert c["link_delays"] == [[1, 2, 0.25], [2, 1, 0.25], [2, 3, 0.5], [3, 2, 1.0]]
    assert c["delay"] == 1.0 and c["W_margin"] == [20.0, 25.0, 10.0]   # K_D = Theorem 1 at T_max, P = 5
    assert "Per-link delays" in page and "rule_required" in page


def test_scenario_page_shows_the_per_link_table(page):
    assert "Per-link delays" in page and 'class="per-link-delays"' in page
    assert "<td>20</td>" in page          # body 2's rule_required


def test_per_link_local_case_replays_with_its_delays():
    from attsync_verify.ledger.checks.stability import linear_case, replay_linear_case

    sc = scenario_from_dict({k: v for k, v in PER_LINK.items() if k != "verify"})
    case = json.loads(json.dumps(linear_case(sc.system, claim="x")))
    assert case["link_delays"] == [[1, 2, 0.25], [2, 1, 0.25], [2, 3, 0.5], [3, 2, 1.0]]
    from attsync_verify.analysis.stability import spectral_abscissa

    assert abs(replay_linear_case(case)["spectral_abscissa"] - spectral_abscissa(sc.system)) < 1e-9
    uni = scenario_from_dict({"network": {"topology": "path:3"}, "delay": {"T": 0.5}})
    assert "link_delays" not in linear_case(uni.system, claim="x")
    assert "rule_required" not in conditions(uni).as_dict()     # one delay: the record as before


def test_per_link_scenario_report_refuses_what_W_cannot_take():
    bad = dict(PER_LINK, integration={"dt": 0.125, "t_end": 20})   # the 0.25 s link: two steps, ok; 0.5: 4
    sc = scenario_from_dict({k: v for k, v in bad.items() if k != "verify"})
    validate_for_report(sc, VerifySpec())
    worse = dict(PER_LINK, delay={"T": 0.5, "links": [[1, 2, 0.3]]}, integration={"dt": 0.1, "t_end": 20})
    sc2 = scenario_from_dict({k: v for k, v in worse.items() if k != "verify"})
    with pytest.raises(ConfigError, match="common divisor"):
        validate_for_report(sc2, VerifySpec())
    assert np.isfinite(conditions(sc).W_c_at(2.0))
