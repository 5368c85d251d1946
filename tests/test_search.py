"""The counterexample search: determinism across executors, resume, cases, CLI, and what it finds."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from attsync_verify.analysis.theorem2 import SyncCriteria
from attsync_verify.cli import main
from attsync_verify.errors import ConfigError, GraphError
from attsync_verify.ledger.claims import Budget, replayers, run_claim
from attsync_verify.search import (
    RESULTS_FILE,
    Confirmation,
    FailedRun,
    RunRow,
    SearchConfig,
    classify,
    completed,
    parse_graphs,
    plan_batches,
    row_from_json,
    run_batch,
    run_search,
    sample_spec,
)
from attsync_verify.search.space import build_payload

SMALL = dict(graphs=("ring:5", "wheel:6"), samples=10, seed=11, t_end=20.0, dt=0.05, sample_dt=0.25,
             delays=(0.5, 1.0), batch_size=3, criteria=SyncCriteria(window=5.0))


def _lines(path: Path) -> list[dict]:
    out = [json.loads(x) for x in path.read_text().splitlines()]
    for x in out:
        x.pop("timing")
    return sorted(out, key=lambda x: x["index"])


def test_parse_graphs():
    assert parse_graphs("ring:5-7,wheel:6,random:8:2") == ("ring:5", "ring:6", "ring:7", "wheel:6", "random:8:2")
    assert parse_graphs("ring:5, ring:5") == ("ring:5",)
    for bad in ("", "ring:7-5", "ring:a-b", "bogus:3", "ring:5,,wheel:6"):
        with pytest.raises((ConfigError, GraphError)):
            parse_graphs(bad)


def test_samples_depend_on_seed_and_index_only():
    a = sample_spec(SearchConfig(**SMALL), 7)
    b = sample_spec(SearchConfig(**{**SMALL, "samples": 500, "batch_size": 50}), 7)
    np.testing.assert_array_equal(a["R0"], b["R0"])
    assert a["init"] == b["init"] and a["delay"] == b["delay"]
    c = sample_spec(SearchConfig(**{**SMALL, "seed": 12}), 7)
    assert not np.array_equal(a["R0"], c["R0"])
    batches = plan_batches(SearchConfig(**SMALL))
    assert sorted(k for b in batches for k in b) == list(range(10))
    for b in batches:  # one batch = one (graph, delay)
        assert len({(sample_spec(SearchConfig(**SMALL), k)["graph"], sample_spec(SearchConfig(**SMALL), k)["delay"])
                    for k in b}) == 1


def test_bad_config():
    with pytest.raises(ConfigError, match="does not divide"):
        SearchConfig(**{**SMALL, "delays": (0.33,)})
    with pytest.raises(ConfigError, match="samples"):
        SearchConfig(**{**SMALL, "samples": 0})
    with pytest.raises(ConfigError, match="inits"):
        SearchConfig(**{**SMALL, "inits": ("spiral",)})


def test_same_results_on_every_executor(tmp_path):
    """Same seed -> identical JSONL lines (timing aside): inline, local x2, dask x2. Two workers, not one:
    batches then finish out of order, the case one worker never produces (one worker would run the same
    code in index order: a subset of what two check). A 10 s horizon (window 5 s) is enough: the lines,
    classifications included, are compared whole, whatever they say."""
    from distributed import LocalCluster

    cfg = SearchConfig(**{**SMALL, "t_end": 10.0})
    ref = run_search(cfg, tmp_path / "inline", executor="inline")
    assert len(ref.results) == 10
    want = _lines(tmp_path / "inline" / RESULTS_FILE)
    for workers in (2,):
        run_search(cfg, tmp_path / f"local{workers}", executor="local", workers=workers)
        assert _lines(tmp_path / f"local{workers}" / RESULTS_FILE) == want
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=False, host="127.0.0.1",
                          protocol="tcp", dashboard_address=None) as cluster:
            run_search(cfg, tmp_path / f"dask{workers}", executor="dask", scheduler=cluster.scheduler_address)
        assert _lines(tmp_path / f"dask{workers}" / RESULTS_FILE) == want


def test_interrupted_search_resumes_to_the_same_results(tmp_path):
    cfg = SearchConfig(**SMALL)
    full = run_search(cfg, tmp_path / "full")
    seen = []

    def stop_after_four(line):
        seen.append(line.index)
        if len(seen) == 4:
            raise KeyboardInterrupt

    part = run_search(cfg, tmp_path / "part", on_result=stop_after_four)
    assert part.interrupted and len(part.results) == 4
    res = tmp_path / "part" / RESULTS_FILE
    assert len(res.read_text().splitlines()) == 4
    with res.open("a") as fh:  # a line cut short by the interruption
        fh.write('{"index": 9, "graph": "ri')
    with pytest.raises(ConfigError, match="already holds results"):
        run_search(cfg, tmp_path / "part")
    with pytest.raises(ConfigError, match="different search"):
        run_search(SearchConfig(**{**SMALL, "seed": 12}), tmp_path / "part", resume=True)
    done = run_search(cfg, tmp_path / "part", resume=True)
    assert not done.interrupted and done.new_runs == 6
    assert _lines(res) == _lines(tmp_path / "full" / RESULTS_FILE)
    assert done.summary == full.summary


def test_search_finds_a_ring_equilibrium_and_it_replays(tmp_path, capsys):
    """The search itself (random sampling of its space) finds a settled unsynchronized equilibrium on a ring,
    confirmed at dt/2 over a longer horizon, with the assumption's failure recorded; the case replays."""
    cfg = SearchConfig(graphs=("ring:5", "ring:6"), samples=8, seed=0, t_end=50.0, dt=0.05, delays=(1.0,),
                       below_rule_fraction=0.0, batch_size=4, criteria=SyncCriteria(window=5.0))
    out = run_search(cfg, tmp_path / "s")
    eq = [r for r in completed(out.results) if r.classification.attracting_equilibrium and r.meets_rule]
    assert eq, out.summary
    r = eq[0]
    assert r.confirm is not None and r.confirm.state == "equilibrium" and r.confirm.dt == cfg.dt / 2
    assert r.sync.residual24 < cfg.criteria.eps_residual and r.sync.max_omega < cfg.criteria.eps_omega
    assert min(r.sync.edge_angles_deg_final) > 30.0
    assert not r.assumption.held_throughout and r.assumption.min_margin < 0
    assert r.assumption.worst_pair is not None and len(r.assumption.worst_pair) == 2
    assert r.classification.cell == "failed/no-sync" and not r.classification.counterexample
    cases = sorted((tmp_path / "s" / "cases").glob("*.json"))
    assert len(cases) == sum(x.classification.non_synchronizing for x in completed(out.results))
    case = next(c for c in cases if f"{r.index:06d}" in c.name)
    capsys.readouterr()
    assert main(["replay", str(case), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["matches_saved"] and rep["state"] == "equilibrium" and rep["cell"] == "failed/no-sync"


def _confirmation(**kw) -> Confirmation:
    base = dict(dt=0.025, t_end=30.0, state="equilibrium", synchronized=False, settled_unsynchronized=True,
                assumption_held_throughout=True, max_edge_angle_deg=72.0, residual24=1e-7, max_omega=1e-8,
                edge_angles_deg_final=(72.0,), state_at_t_end_half_step="equilibrium", agrees_at_t_end=True)
    return Confirmation(**{**base, **kw})


def test_classify_counterexample_rule():
    conf = _confirmation()
    assert classify(True, True, False, conf).counterexample
    assert not classify(False, True, False, conf).counterexample  # gains below the rule: control group
    assert not classify(True, True, False, _confirmation(settled_unsynchronized=False)).counterexample  # not confirmed
    assert not classify(True, True, False, _confirmation(assumption_held_throughout=False)).counterexample
    assert not classify(True, True, True, conf).counterexample
    assert not classify(True, True, False, None).counterexample  # no confirmation run
    c = classify(True, True, False, conf, started_at_equilibrium=True)
    assert c.cell == "held/no-sync" and c.confirmed_equilibrium and not c.attracting_equilibrium


def test_rows_are_typed_and_keep_their_json():
    """A results line is a frozen RunRow read by field; to_json / row_from_json round-trip the JSON exactly."""
    cfg = SearchConfig(graphs=("ring:5",), samples=2, seed=4, t_end=20.0, delays=(1.0,),
                       criteria=SyncCriteria(window=5.0))
    out = run_batch(build_payload(cfg, [0, 1]))
    assert len(out.results) == 2
    for r in out.results:
        assert isinstance(r, RunRow)
        line = json.loads(json.dumps(r.to_json()))
        assert row_from_json(line) == r and row_from_json(line).to_json() == r.to_json()
        assert list(line)[:10] == ["index", "graph", "family", "delay", "init", "w_scale", "history", "K_D_factor",
                                   "gain_group", "seed"]
        assert line["sync"]["state"] == r.sync.state and line["status"] == r.status
        with pytest.raises(AttributeError):
            r.index = 7  # frozen
    failed = FailedRun(**{k: getattr(out.results[0], k) for k in ("index", "graph", "family", "delay", "init",
                                                                   "w_scale", "history", "K_D_factor", "gain_group",
                                                                   "seed")}, status="error", message="boom",
                       batch=0, batch_seconds=1.5)
    line = failed.to_json()
    assert line["status"] == "error" and line["timing"] == {"batch_seconds": 1.5} and row_from_json(line) == failed
    with pytest.raises((KeyError, TypeError)):
        row_from_json({"index": 1})


def test_search_cli(tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["search", "--graphs", "ring:5,paper-tree", "--samples", "4", "--seed", "2", "--t-end", "20",
            "--delays", "1", "--window", "5", "--out", str(out), "--executor", "inline"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "held/no-sync" in text and "counterexamples" in text and "ring" in text
    assert len((out / RESULTS_FILE).read_text().splitlines()) == 4
    assert main(args) == 2  # existing results without --resume
    assert main(args + ["--resume"]) == 0
    for bad in (["--graphs", "bogus:3"], ["--samples", "0"], ["--scheduler", "tcp://127.0.0.1:1"],
                ["--delays", "x"], ["--workers", "0"]):
        a = list(args)
        i = a.index(bad[0]) if bad[0] in a else None
        if i is not None:
            a[i + 1] = bad[1]
        else:
            a += bad
        a[a.index("--out") + 1] = str(tmp_path / "bad")
        assert main(a) == 2, bad


@pytest.mark.xdist_group("quick")
def test_claims_quick(quick_report):
    from attsync_verify.ledger.checks.theorem2 import CLAIMS

    rows = {r["claim"]: r for r in quick_report["ledger"]["claims"]}
    res = {c.id: rows[c.id] for c in CLAIMS}
    assert all(r["verdict"] != "error" for r in res.values()), {k: r["message"] for k, r in res.items()}
    w = res["theorem2.without_assumption"]
    assert w["verdict"] == "violated" and w["certificate"] == "exact"
    # the exact counterexample: the ring:4 twisted state, replayed in rational arithmetic
    from attsync_verify.ledger.checks.exact_cases import replay_exact_equilibrium
    from attsync_verify.ledger.checks.theorem2 import ring4_assumption, twisted_ring4_case

    ex = w["counterexample"]
    assert ex["kind"] == "exact-equilibrium" and ex["claim"] == "theorem2.without_assumption"
    rep = replay_exact_equilibrium(ex)
    assert rep["violated"] and rep["all_torques_zero"] and rep["numeric_20s"]["max_attitude_change"] == 0.0
    assert w["details"]["exact_equilibrium_ring4"]["assumption_pair_1_3"]["fails"]
    # mutant: the synchronized ring (every R_k = I) is no counterexample, and keeps the assumption
    synced = {**twisted_ring4_case(), "R": [[["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]]] * 4}
    assert not replay_exact_equilibrium(synced, numeric=False)["violated"]
    assert not ring4_assumption(synced).fails
    # beyond the measure-zero state: the attracting twisted equilibrium of the search, replayable
    table = replayers()
    cx = w["details"]["attracting_counterexample"]
    assert cx["kind"] in table and cx["persistence"]["persists"] and cx["persistence"]["exceeds_10x_error"]
    assert table[cx["kind"]](cx)["matches_saved"]
    assert res["theorem2"]["verdict"] in ("holds-on-samples", "inconclusive", "violated")
    # the optimizer: a sampled verdict that says what was searched, with no 3/N bound (not i.i.d. draws)
    o = res["theorem2.optimizer"]
    assert o["verdict"] == "holds-on-samples" and o["source"] == "finding", o["message"]
    s = o["details"]["sampling"]
    assert s["N"] == o["samples"] == o["details"]["held_throughout"] and s["failure_rate_upper_95"] is None
    assert s["kind"] == "mixed" and {f["kind"] for f in s["families"]} == {"optimized"}
    assert "differential evolution" in s["space"] and "3/N" not in o["message"]
    assert f"N = {o['samples']}" in o["message"]
    assert "targeted runs" in o["message"] and "no pooled failure-rate bound" in o["message"]
    assert set(o["details"]["objectives"]) == {"sync", "margin"}


@pytest.mark.xdist_group("quick")
def test_optimizer_claim_and_its_mutant_share_one_evidence(quick_config, quick_evidence):
    """theorem2.optimizer at the quick level: holds on its runs; the mutant (synchronized only below 0 deg)
    makes every run that kept the assumption an unconfirmed candidate, so the check stops saying holds."""
    from attsync_verify.ledger.checks.theorem2 import OPTIMIZER

    budget = quick_config.budget()
    ev = quick_evidence["theorem2_optimizer"]
    assert ev.sync.nfev == ev.margin.nfev == 72 and ev.sync.generations == 1
    assert all(r.assumption.first_failure_time != 0.0 for o in ev.optimizations for r in o.runs)  # a 44 deg cone
    (mutant,) = OPTIMIZER.mutants
    assert OPTIMIZER.check(budget, theorem2_optimizer=ev).verdict == "holds-on-samples"
    assert OPTIMIZER.check(budget, theorem2_optimizer=ev, **mutant.variant).verdict in mutant.expect


def test_optimizer_strategy_is_seeded_and_drives_its_objective():
    from attsync_verify.search import optimize_search

    cfg = SearchConfig(graphs=("ring:5",), samples=1, seed=3, t_end=20.0, dt=0.05, delays=(1.0,),
                       confirm="candidates", criteria=SyncCriteria(window=5.0))
    a = optimize_search(cfg, "ring:5", objective="margin", generations=2, population=30)
    b = optimize_search(cfg, "ring:5", objective="margin", generations=2, population=30)
    assert a.fun == b.fun and a.best.index == b.best.index and a.nfev == 90
    assert a.best_spec["index"] == a.best.index and len(a.specs) == 90
    runs = completed(a.results)
    # a cone of half-angle 44 deg: the assumption holds at t = 0 in every run
    assert len(runs) == 90 and all(r.assumption.first_failure_time != 0.0 for r in runs)
    assert all(r.strategy == "optimize:margin" for r in runs)
    first_gen = sorted(r.assumption.min_margin for r in runs[:30])
    assert isinstance(a.best, RunRow) and a.best.assumption.min_margin <= first_gen[len(first_gen) // 2]
    c = optimize_search(cfg, "ring:5", objective="margin", generations=2, population=30, rng=5)
    assert c.fun != a.fun  # another stream
    with pytest.raises(ConfigError):
        optimize_search(cfg, "ring:5", objective="speed")


def test_theorem_checks_can_fail(monkeypatch):
    """Mutants: (1) the assumption test replaced by 'always holds' -> the Theorem 2 check must report a
    violation on rings; (2) the generic Theorem 1 check fed a run on a ring from near its twisted state (not a
    tree: a stable unsynchronized equilibrium) must report one, confirmed at dt, dt/2, dt/4, that replays."""
    from dataclasses import replace

    import attsync_verify.analysis.theorem2 as t2
    import attsync_verify.ledger.checks.theorem1 as c1
    import attsync_verify.ledger.checks.theorem2 as ct
    import attsync_verify.ledger.evidence.convergence as cv
    import attsync_verify.ledger.evidence.searches as es
    from attsync_verify.core import so3
    from attsync_verify.core.network import named_topology

    real = t2.assess_assumption

    def always_holds(t, R):
        return replace(real(t, R), held_throughout=True, holds="always", first_failure_time=None)

    rng = np.random.default_rng(0)
    sysm = cv.rule_system(rng, named_topology("ring:5"), 1.0, 0.05)
    R0 = so3.exp(np.outer(2 * np.pi * np.arange(5) / 5, [0.0, 0.0, 1.0])) @ so3.exp(0.05 * rng.normal(size=(5, 3)))
    twisted = cv.run_group("ring:5", [sysm], R0[None], np.zeros((1, 5, 3)), ["rest0"], ["twisted-perturbed"], 1.0,
                           0.05, cv.horizon(1.0), 0.25, extend=False)
    ev = cv.ConvergenceRuns(rule="meets", level="quick", seed=0, space="ring:5 near its twisted state",
                            runs=tuple(twisted))
    g = c1.check_generic(Budget(samples=6, level="quick"), theorem1_random_trees=ev)
    assert g.verdict == "violated" and g.certificate == "numerical", g.message
    assert g.counterexample["kind"] == c1.APART_KIND and c1.replay_apart(g.counterexample)["violated"]
    rings = es.SearchPlan(graphs=("ring:5",), below_rule_fraction=0.0, inits=("twisted-perturbed",),
                          sizes={"quick": (6, 40.0)})
    monkeypatch.setattr(t2, "assess_assumption", always_holds)
    monkeypatch.setitem(es.SEARCHES, "assumption", rings)
    res = run_claim(ct.THEOREM2, Budget(samples=6, level="quick"))
    assert res.verdict == "violated", res.message
    assert res.counterexample["kind"] == "search-case"


def test_replay_bad_case(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"kind": "search-case", "graph": "ring:5"}))
    assert main(["replay", str(bad)]) == 2
    assert "missing field" in capsys.readouterr().err


@pytest.mark.thorough
def test_same_results_on_a_process_dask_cluster(tmp_path):
    from distributed import LocalCluster

    cfg = SearchConfig(**SMALL)
    run_search(cfg, tmp_path / "inline")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        run_search(cfg, tmp_path / "dask", executor="dask", scheduler=cluster.scheduler_address)
    assert _lines(tmp_path / "dask" / RESULTS_FILE) == _lines(tmp_path / "inline" / RESULTS_FILE)


def test_the_line_is_the_commit_record_resume_redoes_a_lost_case_and_reports_orphans(tmp_path):
    """Issue 25: a line whose case file is missing (a kill between case and line cannot leave one, but a
    lost or tampered file can) is re-run on resume and its case rewritten; a case no line commits is
    reported as an orphan and left in place."""
    cfg = SearchConfig(graphs=("ring:5", "ring:6"), samples=8, seed=0, t_end=50.0, dt=0.05, delays=(1.0,),
                       below_rule_fraction=0.0, batch_size=4, criteria=SyncCriteria(window=5.0))
    run_search(cfg, tmp_path / "s")
    cases = sorted((tmp_path / "s" / "cases").glob("*.json"))
    assert cases
    lost = cases[0]
    text = lost.read_text()
    lost.unlink()
    (tmp_path / "s" / "cases" / "stray-ring_5-000999.json").write_text("{}")
    want = _lines(tmp_path / "s" / RESULTS_FILE)
    again = run_search(cfg, tmp_path / "s", resume=True)
    assert len(again.redone) == 1 and again.new_runs == 1
    assert lost.read_text() == text  # the same case, rewritten by the re-run
    assert again.orphans == ("stray-ring_5-000999.json",)
    assert _lines(tmp_path / "s" / RESULTS_FILE) == want  # sorted by index
