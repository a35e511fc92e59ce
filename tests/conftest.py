"""Settings for the whole suite: the fast subset's hypothesis profile and the tests/ helpers.

``pytest -m "not slow"`` is the fast subset a contributor runs (under a minute on an idle
2-core machine); plain ``pytest`` runs everything. Property tests run a handful of examples in
the fast subset (the ``fast`` profile) and hypothesis's full count otherwise; a test's own
``@settings(max_examples=...)`` still wins over either.
"""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import settings

# --import-mode=importlib does not put test folders on sys.path; tests/golden.py lives here.
sys.path.insert(0, str(Path(__file__).parent))

settings.register_profile("fast", max_examples=10, deadline=None)
settings.register_profile("full", deadline=None)


def pytest_configure(config) -> None:
    """Pick the hypothesis profile: ``fast`` when the run deselects the slow tests."""
    if config.getoption("hypothesis_profile", None):
        return  # an explicit --hypothesis-profile wins
    markexpr = config.getoption("markexpr", "") or ""
    settings.load_profile("fast" if "not slow" in markexpr.replace("  ", " ") else "full")
