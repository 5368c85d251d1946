"""Hypothesis profiles for the property suite.

Every profile sets derandomize, database, deadline and print_blob explicitly: under CI=true
hypothesis loads its own CI profile and inherited values would leak (hypothesis #4118).
Select with HYPOTHESIS_PROFILE=dev|ci|thorough; the default is ``ci`` (fast and reproducible).

- ``dev``: random examples, at least 100 per test, a local example database (failures found on
  this machine are replayed first next time);
- ``ci``: derandomized (the same examples every run), no database, ``print_blob`` so a failure
  prints the blob to reproduce it with ``@reproduce_failure``;
- ``thorough``: random, 500 examples, the local database and ``print_blob``.
"""

import os
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

_DB = DirectoryBasedExampleDatabase(str(Path(__file__).resolve().parents[1] / ".hypothesis" / "examples"))
_common = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=100, derandomize=False, database=_DB, print_blob=False, **_common)
settings.register_profile("ci", max_examples=25, derandomize=True, database=None, print_blob=True, **_common)
settings.register_profile("thorough", max_examples=500, derandomize=False, database=_DB, print_blob=True, **_common)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
