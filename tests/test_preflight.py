"""Pre-flight memory estimates (issue 15): oversized work is refused before any allocation, with
one line that names the size and the remedy; from the API a MemoryLimitError, from the CLI exit 2."""

import tracemalloc

import numpy as np
import pytest

from attsync_verify import limits
from attsync_verify.cli import main
from attsync_verify.errors import ConfigError, MemoryLimitError
from attsync_verify.search import SearchConfig, run_search
from attsync_verify.sim import resources
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate

REMEDY = "use a larger sample_dt, a shorter t_end or a smaller batch"


@pytest.fixture
def sixteen_gb(monkeypatch):
    """A machine with 16 GB available, whatever this one has: the default limit is 12.8 GB."""
    monkeypatch.setattr(limits, "available_memory", lambda: 16 * 10**9)


def _one_line_exit_2(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.usefixtures("sixteen_gb")
def test_cli_refuses_a_large_ring_at_the_default_limit(tmp_path, capsys):
    # 20000 bodies x 8001 samples need what 200000 x 801 need (~85 GB); the CLI builds the scenario's system
    # and its step limit before it refuses, in time linear in the bodies, so the smaller ring is 10x faster
    cfg = tmp_path / "big.toml"
    cfg.write_text('[network]\ntopology = "ring:20000"\n')
    out = tmp_path / "out.json"
    err = _one_line_exit_2(capsys, ["simulate", "--config", str(cfg), "--t-end", "800", "--json", str(out)])
    assert "20000 bodies" in err and "8001 samples" in err and "80% of the 16 GB available" in err and REMEDY in err
    assert not out.exists()


@pytest.mark.usefixtures("sixteen_gb")
def test_cli_refuses_t_end_1e12(capsys):
    err = _one_line_exit_2(capsys, ["simulate", "--preset", "paper-sim2", "--t-end", "1e12"])
    assert "10000000000001 samples" in err and "PB" in err and REMEDY in err


@pytest.mark.usefixtures("sixteen_gb")
def test_cli_refuses_a_batch_of_a_million(tmp_path, capsys):
    out = tmp_path / "search"
    err = _one_line_exit_2(capsys, ["search", "--graphs", "ring:6", "--samples", "1000000", "--batch-size",
                                    "1000000", "--out", str(out)])
    assert "batches of 1000000 runs" in err and "TB" in err and REMEDY in err
    assert not out.exists()  # refused before anything is written


def test_the_memory_limit_flag_changes_the_verdict(capsys):
    assert main(["simulate", "--preset", "paper-sim2", "--t-end", "1", "--memory-limit", "4G"]) == 0
    err = _one_line_exit_2(capsys, ["simulate", "--preset", "paper-sim2", "--t-end", "1", "--memory-limit", "10k"])
    assert "the limit 10 kB" in err
    err = _one_line_exit_2(capsys, ["simulate", "--preset", "paper-sim2", "--memory-limit", "lots"])
    assert "--memory-limit must be a size" in err


def _refused_without_allocating(call):
    tracemalloc.start()
    try:
        with pytest.raises(MemoryLimitError) as info:
            call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5e6, peak  # nothing sized by the work was allocated
    msg = str(info.value)
    assert "\n" not in msg and "needs about" in msg
    return msg


@pytest.mark.usefixtures("sixteen_gb")
def test_api_refuses_before_any_allocation():
    sc = preset("paper-sim2")
    R_million = np.broadcast_to(sc.R0, (10**6, 6, 3, 3))  # a view: no memory
    msg = _refused_without_allocating(lambda: simulate(sc.system, R_million, sc.w0, dt=0.01, t_end=80.0))
    assert "1000000 runs x 801 samples x 6 bodies" in msg and REMEDY in msg
    msg = _refused_without_allocating(lambda: simulate(sc.system, sc.R0, sc.w0, dt=0.01, t_end=1e12))
    assert "10000000000001 samples" in msg
    from attsync_verify.core.network import named_topology
    from attsync_verify.core.system import PAPER_INERTIA, System

    big = System.build(named_topology("ring:200000"), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0,
                       K_D="theorem1", delay=1.0)
    R0 = np.broadcast_to(np.eye(3), (200000, 3, 3))
    msg = _refused_without_allocating(lambda: simulate(big, R0, np.zeros(3), dt=0.01, t_end=80.0))
    assert "200000 bodies" in msg
    with pytest.raises(MemoryLimitError, match="search needs about"):
        run_search(SearchConfig(graphs=("ring:6",), samples=10**6, batch_size=10**6))


def test_a_run_dominated_by_its_delay_buffers_gets_the_matching_remedy():
    sc = preset("paper-sim2")
    with pytest.raises(MemoryLimitError, match="larger dt"):
        simulate(sc.system, sc.R0, sc.w0, dt=0.0001, t_end=0.001, sample_dt=0.001, memory_limit=1e5)


@pytest.mark.parametrize("text, value", [("4G", 4 * 10**9), ("512M", 512 * 10**6), ("1.5GB", 1.5e9),
                                         ("2GiB", 2 * 1024**3), ("1e9", 10**9), ("100", 100)])
def test_memory_sizes(text, value):
    assert resources.parse_memory_size(text) == int(value)


@pytest.mark.usefixtures("sixteen_gb")
def test_memory_percentages_are_of_the_available_memory():
    assert resources.parse_memory_size("50%") == 8 * 10**9
    assert resources.memory_limit(None)[0] == int(0.8 * 16 * 10**9)


@pytest.mark.parametrize("text", ["", "4X", "-1G", "G", "0"])
def test_bad_memory_sizes(text):
    with pytest.raises(ConfigError, match="memory-limit"):
        resources.parse_memory_size(text)


def test_estimates_grow_linearly_in_bodies_samples_and_runs():
    base = resources.simulation_bytes(n=100, runs=2, samples=50, m=20)["total"]
    for key, factor in (("n", 10), ("runs", 10), ("samples", 10)):
        args = dict(n=100, runs=2, samples=50, m=20)
        args[key] *= factor
        ratio = resources.simulation_bytes(**args)["total"] / base
        assert 1.5 < ratio <= factor + 1e-9, (key, ratio)
