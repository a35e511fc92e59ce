"""The golden values' MuJoCo version is the installed one (tests/golden.py)."""

from __future__ import annotations

import mujoco
import pytest
from golden import MUJOCO_GOLDEN, mismatch


def test_golden_values_were_measured_with_the_installed_mujoco():
    message = mismatch(mujoco.__version__)
    assert message is None, message


def test_a_different_minor_release_names_the_command_that_regenerates():
    major, minor, *_ = MUJOCO_GOLDEN.split(".")
    message = mismatch(f"{major}.{int(minor) + 1}.0")
    assert message is not None and "python benchmarks/shipped_plans.py" in message
    assert f"measured with MuJoCo {MUJOCO_GOLDEN}" in message
    assert mismatch(f"{major}.{minor}.99") is None  # a patch release keeps them


@pytest.mark.parametrize("path", ["tests/learn/test_learned_replay.py"])
def test_every_pinned_golden_value_is_labelled(path):
    from pathlib import Path

    from golden import REGENERATE

    text = (Path(__file__).parent.parent / path).read_text(encoding="utf-8")
    assert path in REGENERATE and "# golden: MuJoCo MUJOCO_GOLDEN" in text, path
