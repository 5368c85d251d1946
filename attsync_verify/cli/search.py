"""``attsync-verify search``: the counterexample search for Theorem 2 (see :mod:`attsync_verify.search.space`)."""

from __future__ import annotations

import argparse
import os

from ..analysis.theorem2 import SyncCriteria
from ..errors import ConfigError
from ..search import (
    EXECUTORS,
    OBJECTIVES,
    RESULTS_FILE,
    RunRow,
    SearchConfig,
    completed,
    format_summary,
    parse_graphs,
    run_optimize,
    run_search,
)
from .common import add_memory_limit
from .progress import ProgressBar

NAME = "search"
HELP = "search cyclic graphs for runs that do not synchronize (Theorem 2 counterexamples); JSONL results"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--graphs", required=True, metavar="LIST",
                   help="comma-separated topologies, ranges allowed: ring:5-8,wheel:6,random:8:2,paper-tree")
    p.add_argument("--samples", type=int, required=True, metavar="N", help="number of runs")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the search (default 0)")
    p.add_argument("--t-end", type=float, default=200.0, metavar="S", help="horizon of each run [s] (default 200)")
    p.add_argument("--dt", type=float, default=0.05, metavar="S",
                   help="step [s] (default 0.05); must divide every delay (halved per batch when the gains are stiff)")
    p.add_argument("--sample-dt", type=float, default=0.25, metavar="S",
                   help="sampling interval of the margin and verdicts [s] (default 0.25)")
    p.add_argument("--delays", default="0.5,1,2", metavar="LIST", help="delays T to sample from (default 0.5,1,2)")
    p.add_argument("--batch-size", type=int, default=32, metavar="B",
                   help="runs per batched simulate call (default 32)")
    p.add_argument("--confirm", choices=("non-sync", "candidates"), default="non-sync",
                   help="which unsynchronized runs get the dt/2, longer-horizon confirmation (default non-sync)")
    p.add_argument("--window", type=float, default=10.0, metavar="S", help="final window of the sync verdict [s]")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (results.jsonl, cases/)")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="where batches run (default local processes)")
    p.add_argument("--scheduler", metavar="ADDR", help="address of a Dask scheduler (with --executor dask)")
    p.add_argument("--workers", type=int, default=1, metavar="K", help="worker processes (default 1)")
    p.add_argument("--resume", action="store_true", help="continue the search in DIR from its results.jsonl")
    p.add_argument("--strategy", choices=("random", "optimize"), default="random",
                   help="random sampling of the search space (default), or differential evolution over initial "
                        "attitudes in a cone and initial velocities (then --samples is the population size)")
    p.add_argument("--objective", choices=OBJECTIVES, default="sync",
                   help="optimize: 'sync' maximizes the final edge angle among runs keeping the assumption; "
                        "'margin' minimizes the assumption's margin along the run")
    p.add_argument("--generations", type=int, default=4, metavar="G", help="optimize: generations (default 4)")
    p.add_argument("--alpha", type=float, default=44.0, metavar="DEG",
                   help="optimize: cone half-angle of the initial attitudes (default 44: assumption holds at t = 0)")
    add_memory_limit(p)


def _delays(text: str) -> tuple[float, ...]:
    try:
        out = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise ConfigError(f"--delays must be comma-separated numbers, got {text!r}") from None
    return out


def run(args: argparse.Namespace) -> int:
    # validate everything before any work
    if args.samples is None or args.samples < 1:
        raise ConfigError(f"--samples must be a positive integer, got {args.samples}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be non-negative, got {args.seed}")
    if args.workers < 1:
        raise ConfigError(f"--workers must be a positive integer, got {args.workers}")
    cores = os.cpu_count() or 1
    if args.executor == "local" and args.workers > 4 * cores:
        raise ConfigError(f"--workers {args.workers}: more than 4 per core on this machine ({cores} cores); "
                          f"use --workers {cores}")
    if args.scheduler is not None and args.executor != "dask":
        raise ConfigError(f"--scheduler needs --executor dask (got --executor {args.executor})")
    config = SearchConfig(graphs=parse_graphs(args.graphs), samples=args.samples, seed=args.seed, t_end=args.t_end,
                          dt=args.dt, sample_dt=args.sample_dt, delays=_delays(args.delays),
                          batch_size=args.batch_size, confirm=args.confirm, criteria=SyncCriteria(window=args.window))
    # the memory pre-flight comes before anything is written or drawn (run_search / run_optimize)
    if args.strategy == "optimize" and args.resume:
        raise ConfigError("--resume works with --strategy random only (rerun an optimization with the same seed)")
    if args.generations < 1:
        raise ConfigError(f"--generations must be a positive integer, got {args.generations}")
    from ..core.network import named_topology
    from ..limits import check_run_time
    from ..search.space import check_search_memory

    if args.executor != "dask":  # memory first, then the time (run_search checks the memory again, cheaply)
        check_search_memory(config, workers=args.workers, memory_limit=args.memory_limit)

    n, steps = max(named_topology(g).n for g in config.graphs), int(round(config.t_end / config.dt))
    runs = config.samples * (args.generations if args.strategy == "optimize" else 1)
    check_run_time(runs * n * steps, threads=min(args.workers, os.cpu_count() or 1),
                   what=f"search ({runs} runs x {steps} steps x up to {n} bodies)")
    with ProgressBar(f"search ({args.strategy})") as bar:
        if args.strategy == "random":
            outcome = run_search(config, args.out, executor=args.executor, workers=args.workers,
                                 scheduler=args.scheduler, resume=args.resume, progress=bar,
                                 memory_limit=args.memory_limit)
        else:
            outcome = run_optimize(config, args.out, objective=args.objective, generations=args.generations,
                                   population=args.samples, alpha_deg=args.alpha, executor=args.executor,
                                   workers=args.workers, scheduler=args.scheduler, progress=bar,
                                   memory_limit=args.memory_limit)
    if outcome.best:
        for graph, b in outcome.best.items():
            r = next(x for x in outcome.results if x.index == b.index)
            if not isinstance(r, RunRow):
                print(f"optimize ({args.objective}) on {graph}: {b.evaluations} runs; best #{b.index}: {r.message}")
                continue
            print(f"optimize ({args.objective}) on {graph}: {b.evaluations} runs; best #{b.index}: "
                  f"{r.classification.cell}, final max edge angle {r.sync.max_edge_angle_deg:.3g} deg, "
                  f"assumption min margin {r.assumption.min_margin:.3g} ({r.assumption.holds}, "
                  f"first failure {r.assumption.first_failure_time})")
    if outcome.redone:
        print(f"resume: {len(outcome.redone)} line(s) had no matching case file and were re-run: "
              f"{', '.join(map(str, outcome.redone[:10]))}")
    if outcome.orphans:
        print(f"resume: {len(outcome.orphans)} case file(s) in cases/ are committed by no line (orphans of a "
              f"crash, left in place): {', '.join(outcome.orphans[:5])}")
    if outcome.interrupted:
        print(f"interrupted: {len(outcome.results)} of {config.samples} runs done "
              f"(continue with --resume --out {args.out})")
    print(f"search seed {config.seed} ({args.strategy}): {len(outcome.results)} runs ({outcome.new_runs} new) in "
          f"{outcome.seconds:.1f} s on {args.executor} x{args.workers}; t_end {config.t_end:g} s, dt {config.dt:g} s")
    print(format_summary(outcome.summary))
    cx = [r for r in completed(outcome.results) if r.classification.counterexample]
    print(f"counterexamples to Theorem 2 (rule gains, assumption held throughout, confirmed unsynchronized "
          f"equilibrium): {len(cx)}")
    print(f"results: {outcome.out_dir}/{RESULTS_FILE}; cases written: {len(outcome.cases)}")
    return 130 if outcome.interrupted else 0
