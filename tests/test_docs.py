"""The scripts the docs give a new user run as printed."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _python_blocks(page: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", (DOCS / page).read_text(), flags=re.S)


def test_the_readme_shows_the_lab_script_the_docs_explain():
    readme = re.findall(r"```python\n(.*?)```", (DOCS.parent / "README.md").read_text(), flags=re.S)
    assert _python_blocks("lab_script.md") == readme[:1]


@pytest.mark.slow
def test_the_lab_script_turns_the_rod_and_exits_0(tmp_path):
    (script,) = _python_blocks("lab_script.md")
    path = tmp_path / "turn.py"
    path.write_text(script)
    # -I: the installed package, as a user runs it, not the checkout on sys.path.
    result = subprocess.run([sys.executable, "-I", str(path)], cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert re.search(r"(\d+) of \1 stages passed", result.stdout), result.stdout
    assert (tmp_path / "trial.npz").stat().st_size > 0


@pytest.mark.slow
def test_the_lab_script_exits_1_when_the_trial_fails_its_task(tmp_path):
    (script,) = _python_blocks("lab_script.md")
    # The same script on a rod it cannot hold (no friction): the trial fails its task.
    path = tmp_path / "turn.py"
    path.write_text(script)
    result = subprocess.run(
        [sys.executable, "-I", str(path), "mujoco://cylinder?friction=0.05"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 1, result.stdout + result.stderr
