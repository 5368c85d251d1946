import os

import pytest

from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate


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
