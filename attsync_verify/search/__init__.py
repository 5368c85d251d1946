"""The counterexample search for Theorem 2: the search space and its samples (:mod:`.space`),
one batch run and classified into typed rows (:mod:`.runs`), the replayable cases (:mod:`.cases`), the
optimizer strategy (:mod:`.optimize`) and the executors with the resumable driver (:mod:`.executors`)."""

from __future__ import annotations

from .cases import CASE_KIND, Persistence, SearchCase, case_label, case_system, make_case, persistence_of, replay_case
from .executors import EXECUTORS, BestRun, SearchOutcome, run_optimize, run_search
from .optimize import OBJECTIVES, OptimizerResult, optimize_search
from .runs import (
    RESULTS_FILE,
    SUMMARY_COLUMNS,
    Assumption,
    BatchResult,
    Classification,
    Confirmation,
    FailedRun,
    FamilyCounts,
    InitialState,
    Row,
    RunRow,
    SyncVerdict,
    classify,
    completed,
    format_summary,
    row_from_json,
    run_batch,
    summarize,
)
from .space import SearchConfig, build_system, family_of, parse_graphs, plan_batches, sample_spec

__all__ = ["EXECUTORS", "run_search", "run_optimize", "SearchOutcome", "BestRun", "OBJECTIVES", "optimize_search",
           "OptimizerResult", "CASE_KIND", "make_case", "case_label", "case_system", "SearchCase", "replay_case",
           "Persistence", "persistence_of", "RESULTS_FILE", "SUMMARY_COLUMNS", "InitialState", "Assumption",
           "SyncVerdict", "Confirmation", "Classification", "RunRow", "FailedRun", "Row", "BatchResult",
           "FamilyCounts", "row_from_json", "completed", "classify", "format_summary", "run_batch", "summarize",
           "SearchConfig", "build_system", "family_of", "parse_graphs", "plan_batches", "sample_spec"]
