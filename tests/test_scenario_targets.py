"""Issue 23: "what to change" for a target decay rate or delay margin (``[verify] target_decay``,
``delay_margin``), each checked by recomputation on the changed system, and the scenario's budget following
``--quick``/``--thorough``."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pytest

from attsync_verify.analysis import stability as st
from attsync_verify.analysis.stability import rightmost_roots, variant
from attsync_verify.cli import main
from attsync_verify.errors import ConfigError
from attsync_verify.ledger.evidence.scenario_changes import kd_for_target
from attsync_verify.ledger.evidence.scenario_margins import delay_margin, gain_margin
from attsync_verify.sim.presets import preset
from attsync_verify.sim.scenario import LEVEL_STARTS, scenario_from_dict, verify_spec_from_dict

pytestmark = pytest.mark.xdist_group("scenario-targets")   # one worker builds the module's tree evidence once


def _scaled(system, c):
    """K_D,i = c |N_i| I, built here (not the module's helper)."""
    deg = np.asarray(system.network.degrees, dtype=float)
    return variant(system, K_D=np.einsum("i,jk->ijk", c * deg, np.eye(3)))


def _decay(system) -> float:
    return -float(rightmost_roots(system, count=1).abscissa)


# ----------------------------------------------------------------------------- the [verify] keys

def test_target_keys_are_read_and_validated():
    spec = verify_spec_from_dict({"target_decay": 0.1, "delay_margin": 2})
    assert (spec.target_decay, spec.delay_margin) == (0.1, 2.0)
    assert spec.as_dict()["target_decay"] == 0.1 and spec.as_dict()["delay_margin"] == 2.0
    assert verify_spec_from_dict({}).target_decay is None
    for table, words in (({"target_decay": 0}, "target_decay"), ({"target_decay": -1.0}, "target_decay"),
                         ({"target_decay": "fast"}, "target_decay"), ({"delay_margin": 0.0}, "delay_margin"),
                         ({"delay_margin": 25.0}, "delay_margin"), ({"delay_margin": True}, "delay_margin")):
        with pytest.raises(ConfigError, match=words):
            verify_spec_from_dict(table)


# ----------------------------------------------------------------------------- the paper's tree, once

TREE = {"network": {"topology": "paper-tree"}, "gains": {"K_D": "theorem1"}, "delay": {"T": 1.0},
        "integration": {"dt": 0.05, "t_end": 30}}
#: Two chart delays (the chart's cost grows with the delay; the property read here is that the figure carries the
#: raw delays), no random starts (the targets and margins are of the linearization), both targets.
VERIFY = {"delays": [0.5, 1.0], "starts": 0, "target_decay": 0.1, "delay_margin": 1.2}


class Tree(NamedTuple):
    input: Any       # ScenarioInput
    evidence: dict   # every scenario evidence kind, by name
    report: Any      # attsync_verify.Report built by build_scenario_report from that evidence


@pytest.fixture(scope="module")
def tree_case(hand_over) -> Tree:
    """The paper's tree at T = 1 s with Theorem 1's K_D,i = T k_P |N_i| I (c = 20): its scenario evidence, computed
    ONCE for the module, and the scenario report assembled from it by ``build_scenario_report`` (what
    ``av.verify`` and ``report --scenario`` run). The K_D targets, the delay and gain margins and the sensitivity
    are read from the evidence the report is built from (each is the function's own result: ``kd_for_target``,
    ``delay_margin``, ``gain_margin``, ``sensitivity`` on this system), and each is checked by recomputation."""
    import attsync_verify as av
    from attsync_verify.ledger.evidence import gather
    from attsync_verify.ledger.evidence.scenario import ScenarioInput, scenario_registry
    from attsync_verify.report import assemble
    from attsync_verify.report.config import resolve_config

    config = resolve_config(level="quick", seed=0, jobs=1)
    inp = ScenarioInput.build(scenario_from_dict(TREE), verify_spec_from_dict(VERIFY).at_level(config.level))
    paper = preset("paper-sim2").system   # the same system as the paper's second simulation
    system = inp.scenario.system
    assert system.network.edge_labels() == paper.network.edge_labels() and system.delay == paper.delay
    for name in ("k_v", "k_P", "P", "K_D"):
        assert np.array_equal(getattr(system.gains, name), getattr(paper.gains, name)), name
    assert np.array_equal(system.inertia, paper.inertia)
    registry = scenario_registry(inp)
    evidence = gather(sorted(registry), config.budget(), registry)
    with hand_over(evidence):   # the real composition, with the module's evidence handed in (tests/conftest.py)
        doc = assemble.build_scenario_report(config, inp, progress=False)
    return Tree(inp, evidence, av.Report(doc))


@pytest.fixture(scope="module")
def tree(tree_case):
    return tree_case.input.scenario.system


def _targets(tree_case) -> dict:
    return {t.target: t for t in tree_case.evidence["scenario_changes"].targets}


# ----------------------------------------------------------------------------- the smallest K_D, recomputed

def test_smallest_kd_for_a_decay_rate_is_checked_on_the_changed_system(tree_case, tree):
    r = _targets(tree_case)["decay"]   # kd_for_target(tree, "decay", 0.1, yours=20.0)
    assert r.wanted == 0.1 and r.yours == 20.0
    assert r.status == "reached" and r.checked and r.yours_reach
    assert r.c == pytest.approx(8.1204, rel=1e-3)  # far below Theorem 1's c = T k_P = 20
    # independently: just above reaches 0.1 1/s, just below does not
    assert _decay(_scaled(tree, r.c * 1.001)) >= 0.1 > _decay(_scaled(tree, r.c * 0.999))
    # out of reach of K_D alone on this system: said so, with the best the scan saw
    far = kd_for_target(tree, "decay", 0.2, yours=20.0)
    assert far.status == "not reached" and far.c is None and not far.checked
    assert 0.1 < far.best_scanned < 0.2


def test_smallest_kd_for_a_delay_margin_is_checked_by_the_delay_margin(tree_case, tree):
    r = _targets(tree_case)["delay_margin"]   # kd_for_target(tree, "delay_margin", 1.2, yours=20.0)
    assert r.wanted == 1.2 and r.yours == 20.0
    assert r.status == "reached" and r.checked and r.c == pytest.approx(5.2011, rel=1e-3)
    above = delay_margin(_scaled(tree, r.c * 1.001), span=3.0)
    assert above.delay_star is not None and above.delay_star >= 1.2
    below = delay_margin(_scaled(tree, r.c * 0.999), span=3.0)
    assert below.delay_star is not None and below.delay_star < 1.2


def test_an_unknown_target_is_refused(tree):
    with pytest.raises(ValueError, match="target"):
        kd_for_target(tree, "settling", 1.0, yours=None)


# ----------------------------------------------------------------------------- the margins of the paper's tree

def test_delay_margin_of_the_paper_tree_is_the_charts_crossing(tree_case, tree):
    """At the paper's gains (K_D,i = 20 |N_i| I, k_P = 20, k_v = 5) the delay margin T* (``delay_margin`` of the
    system, read from the margins evidence) is where the chart's c_min(T) passes the user's c = 20 (to 1e-6),
    stable at T* - 1e-3 and unstable at T* + 1e-3, and both sides are certified in ball arithmetic."""
    d = tree_case.evidence["scenario_margins"].delay
    assert d.status == "crossing" and d.delay_star == pytest.approx(4.1839, abs=1e-4)
    cm = st.c_min(st.variant(tree, delay=d.delay_star), tol=1e-8)
    assert abs(cm["c_min"] - 20.0) < 1e-6
    assert st.spectral_abscissa(st.variant(tree, delay=d.delay_star - 1e-3)) < 0
    assert st.spectral_abscissa(st.variant(tree, delay=d.delay_star + 1e-3)) > 0
    assert d.certified_below and d.certified_above and d.certified and d.reason is None
    assert d.margin == pytest.approx(d.delay_star - 1.0) and d.crossing_frequency == pytest.approx(0.5616, abs=1e-3)


def test_gain_margin_lower_end_is_c_min_and_an_unstable_gain_has_none(tree_case, tree):
    g = tree_case.evidence["scenario_margins"].gain   # gain_margin(tree)
    assert g.shape == "c |N_i| I" and g.c == 20.0 and g.stable
    assert g.c_low == pytest.approx(st.c_min(tree, tol=1e-7)["c_min"], abs=1e-5)
    assert g.c_high is None and g.searched_up_to == pytest.approx(2000.0)
    low = gain_margin(st.system_with_scale(tree, 1.0, "degree"))
    assert not low.stable and low.c_low is None and low.c_high is None


def test_sensitivity_agrees_with_the_margins(tree_case, tree):
    """On the paper's tree the K_D range's lower end is the gain margin's and the delay's upper end is the
    delay margin: two searches, one boundary; each boundary recomputed stable inside, unstable outside."""
    margins = tree_case.evidence["scenario_margins"]
    rows = {g.name: g for g in tree_case.evidence["scenario_changes"].sensitivity}   # sensitivity(tree)
    assert set(rows) == {"k_v", "k_P", "K_D", "P", "delay"} and all(g.checked for g in rows.values())
    assert rows["K_D"].low == pytest.approx(margins.gain.low_ratio, abs=1e-6)
    assert rows["delay"].high == pytest.approx(margins.delay.delay_star / tree.delay, abs=1e-6)
    for g in rows.values():
        for inside, outside in ((g.inside_low, g.outside_low), (g.inside_high, g.outside_high)):
            assert (inside is None) == (outside is None)
            if inside is not None:
                assert inside < 0 <= outside


# ----------------------------------------------------------------------------- --quick / --thorough

SCENARIO = """name = "lvl"
[network]
topology = "path:3"
[delay]
T = 0.5
[integration]
dt = 0.05
t_end = 20
"""


@pytest.mark.parametrize(("flag", "table", "starts"), [
    ("--quick", "", LEVEL_STARTS["quick"]), (None, "", LEVEL_STARTS["default"]),
    ("--thorough", "", LEVEL_STARTS["thorough"]), ("--thorough", "[verify]\nstarts = 3\n", 3),
    ("--quick", "[verify]\nstarts = 30\n", 30)])
def test_level_flags_set_the_scenario_budget(tmp_path, monkeypatch, flag, table, starts):
    """``report --scenario F --quick/--thorough``: the random starts follow the level unless the file sets them."""
    from attsync_verify.report import assemble

    seen = {}

    class Stop(Exception):
        pass

    def fake(config, inp, **_kw):
        seen["starts"], seen["level"] = inp.spec.starts, config.level
        raise Stop

    monkeypatch.setattr(assemble, "build_scenario_report", fake)
    f = tmp_path / "lvl.toml"
    f.write_text(SCENARIO + table)
    argv = ["report", "--scenario", str(f), "--out", str(tmp_path / "out"), *([flag] if flag else [])]
    assert main(argv) != 0  # stopped (an internal error line) once the input is seen: no report is computed
    assert seen == {"starts": starts, "level": (flag or "--default")[2:]}


def test_the_level_is_applied_once_and_an_explicit_starts_wins():
    spec = verify_spec_from_dict({})
    assert spec.at_level("quick").starts == 8 and spec.at_level("quick").at_level("thorough").starts == 64
    assert verify_spec_from_dict({"starts": 5}).at_level("quick").starts == 5


# ----------------------------------------------------------------------------- the report, end to end

def _content(report) -> dict:
    (sec,) = report.document["sections"]
    return sec["content"]


def test_the_report_gives_both_targets_and_marks_the_delay_margin(tree_case):
    report = tree_case.report
    content = _content(report)
    targets = content["values"]["changes"]["targets"]
    assert [t["target"] for t in targets] == ["decay", "delay_margin"]
    assert all(t["checked"] and t["status"] == "reached" for t in targets)
    assert targets[0]["c"] == pytest.approx(8.1204, rel=1e-3) and targets[1]["c"] == pytest.approx(5.2011, rel=1e-3)
    box = report.verdict
    assert "c >= 8.12" in box.item("target-decay").text and box.item("target-decay").tone == "sampled"
    assert "c >= 5.20" in box.item("target-delay-margin").text
    assert any(t["title"].startswith("What to change: the smallest K_D") for t in content["tables"])
    # the chart: raw delays on a log axis, the user's gain point and the certified delay margin T*
    heat = next(f for f in content["figures"] if f["id"] == "scenario-stability-chart")
    assert heat["x"] == [0.5, 1.0] and (heat["xscale"], heat["center"]) == ("log", 0.0)
    star = content["values"]["margins"]["delay"]["delay_star"]
    assert star == pytest.approx(4.1839, rel=1e-3)  # the paper's gains: T* = 4.18 s (the line is the margin's)
    line = next(o for o in heat["overlays"] if o["label"].startswith("delay margin T*"))
    assert line["x"] == [pytest.approx(star, rel=1e-5)] * 2
    gains = next(o for o in heat["overlays"] if "'s gains" in o["label"])
    assert gains["x"] == [1.0] and gains["y"] == [pytest.approx(20.0)]
