"""Hypothesis profiles for the property suite.

Every profile sets derandomize, database and deadline explicitly: under CI=true
hypothesis loads its own CI profile and inherited values would leak (hypothesis #4118).
Select with HYPOTHESIS_PROFILE=dev|ci|thorough; the default is ``ci``.
"""

import os

from hypothesis import HealthCheck, settings

_common = dict(database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=10, derandomize=True, **_common)
settings.register_profile("ci", max_examples=25, derandomize=True, print_blob=True, **_common)
settings.register_profile("thorough", max_examples=500, derandomize=False, **_common)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
