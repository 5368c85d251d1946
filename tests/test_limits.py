"""Limits before allocation (issue 25): the memory limit is the smallest of the available memory,
RLIMIT_AS and the cgroup's memory.max, and says which; networks are sized from their names; a long run
is refused with its estimate unless --yes; input files are capped."""

from __future__ import annotations

import resource

import pytest

from attsync_verify import limits
from attsync_verify.cli import main
from attsync_verify.errors import ConfigError, MemoryLimitError


@pytest.fixture
def sixteen_gb(monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 16 * 10**9)
    monkeypatch.setattr(limits, "_read_int", lambda path: None)  # no cgroup limit
    monkeypatch.setattr(resource, "getrlimit", lambda which: (resource.RLIM_INFINITY, resource.RLIM_INFINITY))


def test_headroom_is_the_available_memory_without_other_limits(sixteen_gb):
    assert limits.memory_headroom() == (16 * 10**9, "available")
    lim, how = limits.default_memory_limit()
    assert lim == int(0.8 * 16e9) and how == "80% of the 16 GB available"


def test_rlimit_as_below_the_available_memory_is_the_limit(sixteen_gb, monkeypatch):
    monkeypatch.setattr(resource, "getrlimit", lambda which: (2 * 10**9, resource.RLIM_INFINITY))
    monkeypatch.setattr(limits, "_vm_size", lambda: 5 * 10**8)
    b, name = limits.memory_headroom()
    assert (b, name) == (15 * 10**8, "RLIMIT_AS")
    assert "left under RLIMIT_AS" in limits.default_memory_limit()[1]


def test_cgroup_memory_max_is_read(sixteen_gb, monkeypatch):
    values = {"/sys/fs/cgroup/memory.max": 10**9, "/sys/fs/cgroup/memory.current": 4 * 10**8}
    monkeypatch.setattr(limits, "_read_int", values.get)
    assert limits.memory_headroom() == (6 * 10**8, "cgroup memory.max")


def test_a_ring_under_a_small_rlimit_is_refused_naming_it(sixteen_gb, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(resource, "getrlimit", lambda which: (10**9, resource.RLIM_INFINITY))
    monkeypatch.setattr(limits, "_vm_size", lambda: 0)
    cfg = tmp_path / "big.toml"
    cfg.write_text('[network]\ntopology = "ring:20000"\n')
    assert main(["simulate", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "RLIMIT_AS" in err, err


@pytest.mark.parametrize("spec, size", [("ring:7", (7, 7)), ("path:4", (4, 3)), ("star:5", (5, 4)),
                                        ("complete:6", (6, 15)), ("wheel:6", (6, 10)), ("random:9:3", (9, 11)),
                                        ("random:9:3:4", (9, 11)), ("paper-tree", (6, 5))])
def test_topology_size_matches_the_built_graph(spec, size):
    from attsync_verify.core.network import named_topology

    net = named_topology(spec)
    assert limits.topology_size(spec) == size == (net.n, net.n_edges)


def test_network_memory_estimate_is_an_upper_bound_of_the_build():
    import tracemalloc

    from attsync_verify.core.network import named_topology

    # the estimate and the build are both linear in the size (measured peak/estimate ratio 1.28 at 20000,
    # 1.30 at 200000 bodies), so 20000 bodies test the same bound as a ring ten times larger, 10x faster
    tracemalloc.start()
    named_topology("ring:20000")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    need = limits.network_bytes(20000, 20000)
    assert peak <= need <= 4 * peak, (peak, need)


def test_huge_network_under_a_small_limit_is_a_memory_error(sixteen_gb):
    from attsync_verify.core.network import named_topology

    token = limits.MEMORY_LIMIT.set("100M")
    try:
        with pytest.raises(MemoryLimitError, match=r"topology ring:1000000 needs about .* to build"):
            named_topology("ring:1000000")
    finally:
        limits.MEMORY_LIMIT.reset(token)


def test_run_time_estimate_refuses_and_yes_proceeds(monkeypatch):
    with pytest.raises(ConfigError, match="give --yes"):
        limits.check_run_time(1e12, what="x")
    assert limits.check_run_time(1e12, what="x", allow_long=True) == 1e12 / limits.KERNEL_RATE
    token = limits.ALLOW_LONG.set(True)
    try:
        limits.check_run_time(1e12, what="x")
    finally:
        limits.ALLOW_LONG.reset(token)


def test_yes_passes_the_time_check_and_the_memory_check_still_applies(capsys):
    argv = ["simulate", "--preset", "paper-sim1", "--t-end", "1e7", "--sample-dt", "1e5"]
    assert main(argv + ["--memory-limit", "1000G"]) == 2
    assert "give --yes" in capsys.readouterr().err
    assert main(argv + ["--memory-limit", "1K", "--yes"]) == 2  # memory comes first; --yes does not bypass it
    assert "more than the limit 1 kB" in capsys.readouterr().err


def test_input_cap_from_the_environment(tmp_path, monkeypatch):
    p = tmp_path / "f.toml"
    p.write_text("x = 1\n" * 100)
    assert limits.read_input(p, what="config") == p.read_bytes()
    monkeypatch.setenv("ATTSYNC_MAX_INPUT", "10")
    with pytest.raises(ConfigError, match="more than the 10 read"):
        limits.read_input(p, what="config")


def test_clip_cuts_and_survives_unprintable_values():
    assert len(limits.clip("x" * 1000)) == limits.ECHO
    big = 10 ** 5000
    assert limits.clip(big) == "<int>"  # beyond int's str digit limit: never a ValueError
