"""The MuJoCo version the tests' golden values were measured with, and how to measure them again.

A golden value is a number measured from a simulation and pinned in a test (a shipped plan's twist
in degrees, its tilt, a fingertip force). Contact dynamics change between MuJoCo releases, so each
such number holds for the release it was measured with; each is labelled
``# golden: MuJoCo MUJOCO_GOLDEN; regenerate: <command>`` where it is pinned, and
``tests/test_golden.py`` fails, naming the commands below, when the installed MuJoCo's
major.minor differs from :data:`MUJOCO_GOLDEN`.
"""

from __future__ import annotations

MUJOCO_GOLDEN = "4.2.0"
"""``mujoco.__version__`` when the golden values were last measured."""

REGENERATE = {
    "tests/learn/test_learned_replay.py": "python benchmarks/shipped_plans.py",
}
"""Test file -> the command that prints its golden values (paste them in, then bump MUJOCO_GOLDEN)."""


def major_minor(version: str) -> tuple[int, int]:
    """``"4.2.0"`` -> ``(4, 2)``; patch releases keep the golden values."""
    major, minor, *_ = version.split(".")
    return int(major), int(minor)


def mismatch(installed: str) -> str | None:
    """A one-paragraph message saying how to regenerate, or None when ``installed`` matches."""
    if major_minor(installed) == major_minor(MUJOCO_GOLDEN):
        return None
    steps = "; ".join(f"{test}: {command}" for test, command in REGENERATE.items())
    return (
        f"MuJoCo {installed} is installed, the golden values were measured with MuJoCo {MUJOCO_GOLDEN} "
        f"(tests/golden.py): rerun {steps}, paste the printed figures over the lines marked "
        f"'# golden: MuJoCo MUJOCO_GOLDEN', then set MUJOCO_GOLDEN = {installed!r}"
    )
