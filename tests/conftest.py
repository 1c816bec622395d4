"""Shared test configuration: deterministic hypothesis runs in CI."""

import os

from hypothesis import settings

# The README's test command replays the same examples every run, on CI and
# everywhere else, so that a run's verdict does not depend on luck (a failure
# found while exploring is added to the tests with @example). Exploring new
# examples: ANIGEO_EXPLORE=1 python -m pytest (benchmarks/fuzz.py goes wider).
settings.register_profile("fixed", derandomize=True, print_blob=True)
settings.register_profile("explore", print_blob=True)
settings.load_profile("explore" if os.environ.get("ANIGEO_EXPLORE") else "fixed")
