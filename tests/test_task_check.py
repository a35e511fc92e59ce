"""Recorded MuJoCo trials checked against the cylinder task (Tab. 6.1), as `handio gist check` does;
the task files' stored checking moments against the ones the learner resolves."""

import numpy as np
import pytest

from backends.mujoco import MujocoHand
from gist.state import check_trial, stage_bounds
from handio.config import config_path
from handio.controller import MotionCommand, TrialPlan, load_trial_plan, stream_trial
from handio.learning import TASKS, most_popular_gist, trial_script
from handio.recording.trials import load_task, load_trial, save_trial, trial_samples

TASK = load_task("cylinder_rotation")


def record(plan: TrialPlan, tmp_path):
    with MujocoHand("cylinder") as hand:
        trial = stream_trial(hand, plan, observer=hand)
    path = save_trial(tmp_path / "trial.npz", trial, plan.frames)
    return trial, load_trial(path)


def test_the_designed_rotation_passes_every_stage(tmp_path):
    plan = load_trial_plan(config_path("trials", "cylinder_rotation_designed.yaml"))
    trial, _ = record(plan, tmp_path)
    check = check_trial(TASK, trial_samples(trial, plan.frames), stop_at_failure=False)
    assert check.passed and check.n_passed == 3 and check.achievement == 1.0
    rotation = next(c for c in check.stages[1].criteria if c.criterion.kind == "rotation")
    assert abs(rotation.value) >= 90.0


def test_a_dropped_rod_fails_the_first_stage_with_its_fraction(tmp_path):
    opening = {"FFJ3": -0.8, "FFJ0": -1.2, "MFJ3": -0.8, "MFJ0": -1.2, "RFJ3": -0.8, "RFJ0": -1.2}
    motions = tuple(
        MotionCommand(finger=f, start=0.0, delta={k: v for k, v in opening.items() if k.startswith(f)})
        for f in ("FF", "MF", "RF")
    )
    plan = TrialPlan(
        frames=60, rate_hz=20.0, motions=motions + (MotionCommand(finger="TH", start=0.0, delta={"THJ4": -0.6}),)
    )
    trial, saved = record(plan, tmp_path)
    check = check_trial(TASK, trial_samples(trial, plan.frames))
    assert check.first_failed_stage == 0 and not check.passed
    assert 0.0 < check.achievement < 1.0  # S_a (Eq. 6.3): the samples before contact was lost
    # The saved file checks the same.
    again = check_trial(TASK, trial_samples(saved.record, saved.n_frames))
    assert again.first_failed_stage == 0 and again.achievement == pytest.approx(check.achievement)


@pytest.mark.parametrize("name", sorted(TASKS))
def test_the_task_files_ends_split_a_trial_as_the_learner_does(name):
    # `handio gist check --task` and `handio refine --task` read the file's stored ends; the
    # learner resolves the anchors on the chosen gist. A replay is only checked as it was
    # learned if both put every sample of the trial in the same stage.
    task = TASKS[name]
    stored = load_task(task.script)
    learned = trial_script(stored, most_popular_gist(task.demo))[0]
    progress = np.arange(1, task.frames + 1) / task.frames
    assert stage_bounds(stored.ends, progress) == stage_bounds(learned.ends, progress)


def _contact_states(stage) -> tuple[dict[str, bool], dict[str, bool]]:
    """Per finger, the contact a stage's criteria need at its first sample and leave at its last."""
    first, last = {}, {}
    for c in stage.criteria:
        if c.kind in ("contact", "contact_force"):
            first[c.finger] = last[c.finger] = getattr(c, "touching", True)
        elif c.kind == "contact_change":
            # measured from the sample before the stage, which must not yet be in the target state
            first[c.finger], last[c.finger] = c.to == "leave", c.to == "touch"
    return first, last


@pytest.mark.parametrize("name", sorted(TASKS))
def test_each_stage_starts_in_the_contact_the_stage_before_leaves(name):
    # A finger that let go at the last sample of one stage cannot be asked to touch at the first
    # sample of the next (one frame later), nor the other way round: such a task is passed only
    # by a fingertip that chatters on the object.
    stages = load_task(TASKS[name].script).stages
    for k in range(1, len(stages)):
        before, now = _contact_states(stages[k - 1])[1], _contact_states(stages[k])[0]
        for finger in before.keys() & now.keys():
            assert before[finger] == now[finger], (name, k, finger)
