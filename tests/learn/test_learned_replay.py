"""The committed learned and designed parameter files replay and are checked against their tasks.

The learned cylinder file is incremental CMA-ES's result (seed 0, benchmarks/learning.py, before
the rule that keeps a strategy across a stage without new dimensions; see the file's header); the
hand-designed file, mapped into the learning's parameter space, shows the maximum is reachable
inside the gist's bounds by a second, different solution. The learned thinner cylinder file
is ``pso-close``'s seed 2, started from the learned cylinder file; the learned star prism file is
``cma-close``'s seed 0 (their headers have the commands).

Every figure is read from the SAVED trial (replayed, written with ``save_trial`` and read back),
never from a learner's log: the twist about the object's own axis, its tilt, the fingertips on it
and their forces. The degrees and newtons are golden values of the MuJoCo version in the lock
(``benchmarks/shipped_plans.py`` prints them all; rerun it after a MuJoCo upgrade).
"""

import numpy as np
import pytest

from gist.state import check_trial, stage_bounds
from handio.config import config_path
from handio.controller import load_trial_plan, stream_trial
from handio.learning import most_popular_gist, setup_task
from handio.recording.trials import load_trial, save_trial, trial_object_motion, trial_samples
from handio.registry import open_hand

FINGERS = ("TH", "FF", "MF", "RF", "LF")


def _replay(task, demo, plan_file, tmp_path):
    """A committed plan streamed on its scene, saved, read back, sampled per frame and checked
    against its task at every stage (not stopping at a failed one).

    Returns the setup, the saved trial's samples, its check, its object motion and its stage bounds.
    """
    plan = load_trial_plan(config_path("trials", plan_file))
    setup = setup_task(task, most_popular_gist(demo))
    with open_hand(f"mujoco://{plan.scene}?seed=0") as hand:
        record = stream_trial(hand, plan, observer=hand)
    saved = load_trial(save_trial(tmp_path / "trial.npz", record, plan.frames))
    samples = trial_samples(saved.record, saved.n_frames)
    script = setup.evaluator.script
    check = check_trial(script, samples, stop_at_failure=False)
    return setup, samples, check, trial_object_motion(saved), stage_bounds(script.ends, samples.progress)


def _fingertips(samples):
    """(frames, 5) contact forces, N, of the saved trial (0 where a finger has no signal)."""
    n = len(samples)
    return np.stack(
        [
            np.asarray(samples.signals[f"force.{f}"].values) if f"force.{f}" in samples.signals else np.zeros(n)
            for f in FINGERS
        ],
        axis=1,
    )


def test_learned_cylinder_rotation_replays_and_turns_the_rod_as_tab_6_1_says(tmp_path):
    setup, samples, check, motion, bounds = _replay(
        "cylinder_rotation", "screw_cap", "cylinder_rotation_learned.yaml", tmp_path
    )
    assert check.first_failed_stage is None and all(stage.passed for stage in check.stages)
    # the twist about the rod's own axis, from its saved quaternions: anticlockwise, as the demo
    # golden: MuJoCo MUJOCO_GOLDEN = 4.2.0 (tests/golden.py); regenerate: python benchmarks/shipped_plans.py
    assert motion.turns(bounds)[1] == pytest.approx(95.7, abs=0.5)
    assert motion.twist == pytest.approx(100.5, abs=0.5) and motion.max_tilt == pytest.approx(18.5, abs=0.5)
    forces = _fingertips(samples)
    assert np.all((forces[:, :4] > 0).all(axis=1))  # four fingertips on it at every frame
    assert forces.max() < 10.0  # never past the thesis's invalid-contact level
    for stage in check.stages:  # held and touched at every sample, not only at the checkpoints
        for c in stage.criteria:
            if c.criterion.kind in ("contact", "position_within"):
                assert c.fraction == 1.0, (stage.index, c.criterion.describe())
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(41.0)


def test_learned_thinner_cylinder_rotation_replays_within_the_force_window(tmp_path):
    setup, samples, check, motion, bounds = _replay(
        "thin_cylinder_rotation", "screw_cap", "thin_cylinder_rotation_learned.yaml", tmp_path
    )
    assert [stage.passed for stage in check.stages] == [True] * 3
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(41.0)
    turn = next(c for c in check.stages[1].criteria if c.criterion.kind == "rotation")
    # golden: MuJoCo MUJOCO_GOLDEN = 4.2.0 (tests/golden.py); regenerate: python benchmarks/shipped_plans.py
    assert turn.value == pytest.approx(92.2, abs=0.1)  # the file header's figure
    assert motion.turns(bounds)[1] == pytest.approx(92.2, abs=0.1)  # the same, from the quaternions
    assert motion.max_tilt == pytest.approx(16.2, abs=0.5)
    forces = _fingertips(samples)
    for k, finger in enumerate(FINGERS[:4]):  # at every frame, not only at the samples
        assert np.all((forces[:, k] >= 0.05) & (forces[:, k] <= 10.0)), finger


# golden: MuJoCo MUJOCO_GOLDEN = 4.2.0 (tests/golden.py); regenerate: python benchmarks/shipped_plans.py
@pytest.mark.xfail(
    strict=True,
    reason="the shipped star-prism plan predates the gait task: replayed and read from its saved trial it "
    "turns the prism -14.8 deg by cycle 1's end and -38.6 by the end (the task asks 60..84 and 132..156 "
    "clockwise; stage twists -0.5 -3.1 -11.2 +11.4 -0.5 -2.5 -9.2 -23.0), tilts its axis to 52.3 deg, "
    "leaves it with no fingertip on it, presses 14.5 N; it is being relearned",
)
def test_learned_star_prism_gait_turns_one_indent_per_cycle_upright_held_and_below_10_n(tmp_path):
    setup, samples, check, motion, bounds = _replay(
        "star_prism_gaiting", "star_prism", "star_prism_gaiting_learned.yaml", tmp_path
    )
    assert [stage.passed for stage in check.stages] == [True] * 8
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(setup.space.dim + 1.0)
    ends = [hi - 1 for _, hi in bounds]
    cycle_1, cycle_2 = motion.twist_deg[ends[3]], motion.twist_deg[ends[7]] - motion.twist_deg[ends[3]]
    assert -84 <= cycle_1 <= -60 and -96 <= cycle_2 <= -48  # one indent each, clockwise
    assert motion.max_tilt <= 20.0
    forces = _fingertips(samples)
    assert (forces > 0).sum(axis=1).min() >= 2 and forces.max() <= 10.0


def test_designed_cylinder_rotation_encodes_into_the_gist_space_and_scores_the_maximum():
    setup = setup_task("cylinder_rotation", most_popular_gist("screw_cap"))
    space = setup.space
    plan = load_trial_plan(config_path("trials", "cylinder_rotation_designed.yaml"))
    x = space.encode(plan.motions)
    assert np.all((x >= space.gist_lower) & (x <= space.gist_upper))
    score = setup.evaluator(x)
    assert score.all_passed and score.total == space.dim + 1 == 41 and score.closeness == 1.0
    # 80 % of its second stage's joint changes: that stage fails at every sample, yet comes near
    problem = setup.problem()
    smaller = np.where((problem.stage == 1) & problem.searchable & ~problem.is_time, 0.8 * x, x)
    short = setup.evaluator(smaller)
    assert short.passed == 1 and short.achievement == 0.0 and 0.5 < short.closeness < 1.0


def test_gist_check_exits_0_on_a_trial_that_passes_its_task_and_1_on_one_that_fails(tmp_path, capsys):
    from handio.cli import main

    plan = config_path("trials", "cylinder_rotation_learned.yaml")
    assert main(["sim", "cylinder", "--play", str(plan), "--save", str(tmp_path / "t.npz")]) == 0
    assert main(["gist", "check", str(tmp_path / "t.npz"), "--task", "cylinder_rotation"]) == 0
    assert "all 3 stages passed" in capsys.readouterr().out
    # the same trial against a task it was not learned for: the check runs, the trial fails it
    assert main(["gist", "check", str(tmp_path / "t.npz"), "--task", "star_prism_gaiting"]) == 1
