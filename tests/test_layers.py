"""The floors: ``gist`` is pure and imports nothing from ``handio`` or ``backends``."""

import pkgutil
import subprocess
import sys

import pytest

import gist


@pytest.mark.slow
def test_no_gist_module_loads_handio_or_backends():
    names = sorted(m.name for m in pkgutil.walk_packages(gist.__path__, "gist."))
    code = (
        "import importlib, sys\n"
        f"for name in {names!r}:\n"
        "    importlib.import_module(name)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('handio', 'backends')))\n"
    )
    # -I: a fresh interpreter that does not put the current folder on sys.path (the checkout
    # would shadow the installed package); what it imports is what gist's modules pull in.
    done = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert len(names) > 10 and done.stdout.strip() == "[]", done.stdout


@pytest.mark.parametrize("module", ["gist", "gist.charts", "gist.state"])
def test_importing_a_gist_entry_point_loads_no_handio_or_backends_module(module):
    # One fresh interpreter per module: an import another module did first cannot hide one of this one's.
    code = f"import sys, {module}\nprint(sorted(m for m in sys.modules if m.split('.')[0] in ('handio', 'backends')))\n"
    done = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]", done.stdout
