"""``handio sim`` and ``handio play`` on any hand URL, ``--save``, and ``gist check``'s exit code.

Issue 32's scene: the shipped cylinder plan replayed on ``mujoco://cylinder?friction=0.6&
object_scale=1.1`` turns the rod about half as far and fails stage 1; ``gist check`` exits 1.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from handio.cli import main
from handio.config import config_path
from handio.recording.trials import load_trial

LEARNED = str(config_path("trials", "cylinder_rotation_learned.yaml"))
CHANGED = "mujoco://cylinder?friction=0.6&object_scale=1.1"
PLAN = "frames: 5\nrate_hz: 20\nmotions:\n  - {finger: FF, start: 0.0, delta: {FFJ3: -0.3}}\n"


def rotation(out: str) -> float:
    return float(re.search(r"object: twisted ([-+\d.]+) deg about its axis", out).group(1))


@pytest.fixture
def plan(tmp_path: Path) -> str:
    path = tmp_path / "p.yaml"
    path.write_text(PLAN, encoding="utf-8")
    return str(path)


@pytest.mark.slow
def test_sim_replays_on_a_changed_scene_by_url_and_check_fails_the_trial(tmp_path, capsys):
    same, changed = tmp_path / "same.npz", tmp_path / "changed.npz"
    assert main(["sim", "cylinder", "--play", LEARNED, "--save", str(same)]) == 0
    turned = rotation(capsys.readouterr().out)
    assert main(["sim", CHANGED, "--play", LEARNED, "--save", str(changed)]) == 0
    out = capsys.readouterr().out
    assert f"trial: {changed}" in out
    assert turned - rotation(out) > 20.0  # the URL's friction and size reached the scene
    assert load_trial(changed).meta == {"hand": CHANGED, "plan": LEARNED, "seed": None}
    assert load_trial(same).meta["scene"] == "cylinder"
    # 0: the trial passes its task; 1: the check ran and the trial fails it
    assert main(["gist", "check", str(same), "--task", "cylinder_rotation"]) == 0
    assert "all 3 stages passed" in capsys.readouterr().out
    assert main(["gist", "check", str(changed), "--task", "cylinder_rotation"]) == 1
    assert "first failed stage: 1" in capsys.readouterr().out


def test_sim_seed_joins_a_url_once(tmp_path, capsys, plan):
    save = tmp_path / "t.npz"
    assert main(["sim", "mujoco://cylinder", "--play", plan, "--seed", "3", "--save", str(save)]) == 0
    assert load_trial(save).meta["hand"] == "mujoco://cylinder"
    assert load_trial(save).meta["seed"] == 3
    capsys.readouterr()
    assert main(["sim", "mujoco://cylinder?seed=1", "--play", plan, "--seed", "2"]) == 2
    assert capsys.readouterr().err == (
        "handio: error: --seed 2: the hand URL 'mujoco://cylinder?seed=1' has a seed of its own; give it once\n"
    )


def test_sim_on_a_hand_that_does_not_observe_a_world(tmp_path, capsys, plan):
    assert main(["sim", "fake://", "--play", plan]) == 0
    out = capsys.readouterr().out
    assert "frames streamed: 5" in out and "object:" not in out
    assert main(["sim", "fake://", "--play", plan, "--seed", "1"]) == 2  # the fake hand has no seed
    assert "seed" in capsys.readouterr().err
    assert main(["sim", "fake://", "--play", plan, "--view"]) == 2
    assert "not a mujoco:// hand" in capsys.readouterr().err


@pytest.mark.slow
def test_play_saves_a_trial_that_gist_check_reads(tmp_path, capsys, plan):
    save = tmp_path / "t.npz"
    assert main(["play", plan, "--hand", "mujoco://cylinder", "--save", str(save)]) == 0
    assert f"trial: {save}" in capsys.readouterr().out
    trial = load_trial(save)
    assert trial.n_frames == 5 and trial.record.n_frames == 5 and trial.record.world
    assert trial.meta == {"hand": "mujoco://cylinder", "plan": plan}
    assert main(["gist", "check", str(save), "--task", "cylinder_rotation"]) == 1  # a finger bend turns nothing
    capsys.readouterr()
    fake = tmp_path / "fake.npz"
    assert main(["play", plan, "--hand", "fake://", "--save", str(fake)]) == 0
    assert load_trial(fake).record.n_frames == 5


def test_play_save_is_refused_before_the_hand_opens(tmp_path, capsys, plan):
    assert main(["play", plan, "--hand", "shadow-can://?channel=nobody-listens", "--save", plan]) == 2
    err = capsys.readouterr().err
    assert err.startswith("handio: error: --save") and "p.yaml" in err
    assert Path(plan).read_text(encoding="utf-8") == PLAN
