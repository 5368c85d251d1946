"""The counterexample search for Theorem 2: the search space and its samples (:mod:`.space`),
one batch run and classified (:mod:`.runs`), the optimizer strategy (:mod:`.optimize`) and the
executors with the resumable driver (:mod:`.executors`)."""

from __future__ import annotations

from .executors import EXECUTORS, run_optimize, run_search
from .optimize import OBJECTIVES, optimize_search
from .runs import CASE_KIND, RESULTS_FILE, SUMMARY_COLUMNS, classify, format_summary, make_case, run_batch, summarize
from .space import SearchConfig, build_system, family_of, parse_graphs, plan_batches, sample_spec

__all__ = ["EXECUTORS", "run_search", "run_optimize", "OBJECTIVES", "optimize_search", "CASE_KIND", "RESULTS_FILE",
           "SUMMARY_COLUMNS", "classify", "format_summary", "make_case", "run_batch", "summarize", "SearchConfig",
           "build_system", "family_of", "parse_graphs", "plan_batches", "sample_spec"]
