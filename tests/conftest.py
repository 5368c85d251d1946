"""Shared fixtures. The expensive ones are built ONCE per test session and shared by every test that reads
them (issue 21: a faster suite, same coverage): the quick level's evidence, and the quick report built from
it and written to disk. Tests that use them carry ``@pytest.mark.xdist_group("quick")`` so that xdist
(``--dist loadgroup``) runs them on one worker, which builds the fixtures once."""

import json
import os
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

import pytest

from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate

QUICK_DATE = "2000-01-01T00:00:00+00:00"


def pytest_addoption(parser):
    parser.addoption("--thorough", action="store_true", default=False, help="run tests marked thorough")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--thorough") or os.environ.get("ATTSYNC_THOROUGH") == "1":
        return
    skip = pytest.mark.skip(reason="thorough-only (use --thorough or ATTSYNC_THOROUGH=1)")
    for item in items:
        if "thorough" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def paper_sim2_run():
    sc = preset("paper-sim2")
    return sc, simulate(sc.system, sc.R0, sc.w0, dt=0.01, t_end=80.0, sample_dt=0.1)


@pytest.fixture(scope="session")
def paper_sim1_run():
    sc = preset("paper-sim1")
    return sc, simulate(sc.system, sc.R0, sc.w0, dt=0.01, t_end=80.0, sample_dt=0.1)


@pytest.fixture(scope="session")
def quick_config():
    from attsync_verify.report.config import resolve_config

    return resolve_config(level="quick", seed=0, jobs=1)


@pytest.fixture(scope="session")
def quick_evidence(quick_config):
    """Every evidence kind at the quick level, seed 0: name -> frozen evidence object."""
    from attsync_verify.ledger.evidence import gather, registry

    reg = registry()
    return gather(sorted(reg), quick_config.budget(), reg)


@pytest.fixture(scope="session")
def quick_site(quick_config, quick_evidence, tmp_path_factory):
    """The quick report (seed 0, fixed date) built from the session's evidence and written as the ``report``
    command writes it: ``(out_dir, report)``."""
    from attsync_verify.report.assemble import build_report
    from attsync_verify.report.render import write_site

    report = build_report(quick_config, date=QUICK_DATE, progress=False, evidence=quick_evidence,
                          argv=["--quick"], out_dir="reports/latest")
    out = tmp_path_factory.mktemp("quick-report") / "latest"
    out.mkdir()
    write_site(report, out, report_json=True)
    return out, json.loads((out / "report.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="session")
def quick_report(quick_site):
    """The quick report document (plain JSON data)."""
    return quick_site[1]


class MutantRuns:
    """Every declared mutant's result, computed once per session on the session's quick evidence and kept:
    tests/test_claim_specs.py checks each verdict, the claim's own test module its counterexample."""

    def __init__(self, budget, evidence):
        self.budget, self.evidence, self.done = budget, evidence, {}

    def __call__(self, claim, mutant):
        key = (claim.id, mutant.name)
        if key not in self.done:
            ev = {n: self.evidence[n] for n in claim.requires}
            self.done[key] = claim.check(self.budget, **ev, **mutant.variant)
        return self.done[key]


@pytest.fixture(scope="session")
def mutant_run(quick_config, quick_evidence):
    """``mutant_run(claim, mutant)``: the claim's check on the session's quick evidence with the mutant's variant."""
    return MutantRuns(quick_config.budget(), quick_evidence)


# ------------------------------------------------------------------ ring7 with a small [verify] table, once

#: examples/ring7.toml with a smaller [verify] table: its own delay T = 2 as the chart's one column instead of six
#: delays, and the first 4 of its 16 random starts (seed 0: starts 1-3 synchronize, start 4 settles at twisted:1, as
#: starts 12 and 16 do in the full table), so every kind of outcome the report shows is still there. Everything else
#: is the example's. tests/test_scenario_report.py and tests/test_verdict_box.py read it (xdist group "scenario").
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "ring7.toml"
RING7 = EXAMPLE.read_text(encoding="utf-8").split("[verify]")[0] + "[verify]\ndelays = [2]\nstarts = 4\n"
RING7_STARTS = 4


class Ring7(NamedTuple):
    file: Path         # the small ring7 file
    input: object      # its ScenarioInput at the quick level
    budget: object     # the quick budget
    evidence: dict     # every scenario evidence kind, by name
    peak: int          # tracemalloc's peak over the random-start runs (bytes)


@pytest.fixture(scope="session")
def ring7_small(tmp_path_factory) -> Ring7:
    """Every kind of the small ring7's evidence at the quick level (the report command's input and budget),
    computed once per session; the runs under tracemalloc, for test_scenario_report's work-estimate test."""
    import tracemalloc

    import numpy as np

    from attsync_verify.ledger.evidence import gather
    from attsync_verify.ledger.evidence.scenario import ScenarioInput, scenario_registry
    from attsync_verify.report.config import resolve_config
    from attsync_verify.sim.scenario import load_scenario_file

    f = tmp_path_factory.mktemp("ring7-file") / "ring7.toml"
    f.write_text(RING7, encoding="utf-8")
    sc, spec = load_scenario_file(f)
    inp = ScenarioInput.build(sc, spec.at_level("quick"), path=str(f), text=f.read_text(encoding="utf-8"))
    budget = resolve_config(level="quick", seed=0, jobs=1).budget()
    reg = scenario_registry(inp)
    ev = gather(["scenario_conditions"], budget, reg)
    # the compiled loop first, untraced: on a fresh clone its JIT compile (about 200 MB traced) happens in the
    # first run and is not what the estimate bounds, the runs' own arrays
    B = 2
    simulate([sc.system] * B, np.stack([sc.R0] * B), np.stack([sc.w0] * B), history=[sc.history] * B, dt=sc.dt,
             t_end=4 * sc.dt, sample_dt=sc.dt)
    tracemalloc.start()
    try:
        ev = gather(["scenario_runs"], budget, reg, have=ev)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return Ring7(f, inp, budget, gather(sorted(reg), budget, reg, have=ev), peak)


@contextmanager
def handed(ev: dict):
    """Report builds (``report --scenario`` and :func:`attsync_verify.verify`) handed the evidence ``ev``
    (``build_report(..., evidence=)``): they run the claims, the section and the page on it instead of computing
    it again. Only for the input ``ev`` was computed for: the build's own ``scenario_input`` must equal it."""
    import numpy as np

    from attsync_verify.io import dumps
    from attsync_verify.report import assemble

    build = assemble.build_report
    mine = ev["scenario_input"]

    def build_report(config, **kw):
        theirs = kw["registry"]["scenario_input"].compute(config.budget(), lambda _f: None)
        assert (theirs.spec, theirs.path, theirs.text) == (mine.spec, mine.path, mine.text)
        assert dumps(theirs.scenario.describe()) == dumps(mine.scenario.describe())
        assert np.array_equal(theirs.scenario.R0, mine.scenario.R0)
        assert np.array_equal(theirs.scenario.w0, mine.scenario.w0)
        return build(config, evidence=ev, **kw)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(assemble, "build_report", build_report)
        yield


@pytest.fixture(scope="session")
def hand_over():
    """``with hand_over(ev): main([...])``: the report build inside uses the evidence ``ev`` (:func:`handed`)."""
    return handed
