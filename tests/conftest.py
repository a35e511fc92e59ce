"""Settings for the whole suite: the fast subset's hypothesis profile and the tests/ helpers.

``pytest -m "not slow"`` is the fast subset a contributor runs (under a minute on an idle
2-core machine); plain ``pytest`` runs everything. Property tests run a handful of examples in
the fast subset (the ``fast`` profile) and hypothesis's full count otherwise; a test's own
``@settings(max_examples=...)`` still wins over either.

What is slow (``@pytest.mark.slow`` on the test, or this file's rule for table rows): a test that
starts a ``handio`` subprocess (about 1 s of CPU for its imports alone), CAN across processes,
MuJoCo runs of whole trials or learning, hypothesis runs of many examples, long soaks. Every test
module keeps at least one fast test of its main behaviour where it can.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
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


@pytest.hookimpl(tryfirst=True)  # before pytest's own hook deselects by -m
def pytest_collection_modifyitems(config, items) -> None:
    """Mark slow every table row that runs the installed script in a subprocess (``sub=True``).

    tests/cli/test_bad_inputs.py's rows say so themselves; a subprocess costs about a second of
    imports, which is what the fast subset leaves out.
    """
    for item in items:
        callspec = getattr(item, "callspec", None)
        if callspec is not None and any(getattr(v, "sub", False) is True for v in callspec.params.values()):
            item.add_marker(pytest.mark.slow)
