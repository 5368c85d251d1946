"""Shared fixtures. The expensive ones are built ONCE per test session and shared by every test that reads
them (issue 21: a faster suite, same coverage): the quick level's evidence, and the quick report built from
it and written to disk. Tests that use them carry ``@pytest.mark.xdist_group("quick")`` so that xdist
(``--dist loadgroup``) runs them on one worker, which builds the fixtures once."""

import json
import os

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
