"""Shared test configuration: deterministic hypothesis runs in CI."""

import os

from hypothesis import settings

# CI replays the same examples every run (a failure found locally is added to the
# tests explicitly); local runs keep exploring new examples.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
