"""The committed learned and designed parameter files replay and are checked against their tasks.

The learned cylinder file is incremental CMA-ES's result (seed 0, benchmarks/learning.py, before
the rule that keeps a strategy across a stage without new dimensions; see the file's header); the
hand-designed file, mapped into the learning's parameter space, shows the maximum is reachable
inside the gist's bounds by a second, different solution. The learned thinner cylinder file
is ``pso-close``'s seed 2, started from the learned cylinder file; the learned star prism file is
``cma-close``'s seed 0 (their headers have the commands).
"""

import numpy as np
import pytest

from gist.state import check_trial
from handio.cli.learn import most_popular_gist
from handio.config import config_path
from handio.controller import load_trial_plan, stream_trial
from handio.learning import setup_task
from handio.recording.trials import frame_samples
from handio.registry import open_hand


def _replay(task, demo, plan_file):
    """A committed plan streamed on its scene, sampled per frame and checked against its task
    at every stage (not stopping at a failed one); returns the setup, samples and check."""
    plan = load_trial_plan(config_path("trials", plan_file))
    setup = setup_task(task, most_popular_gist(demo))
    with open_hand(f"mujoco://{plan.scene}?seed=0") as hand:
        record = stream_trial(hand, plan, observer=hand)
    samples = frame_samples(record.states, record.world, plan.frames)
    return setup, samples, check_trial(setup.evaluator.script, samples, stop_at_failure=False)


def test_learned_cylinder_rotation_replays_and_turns_the_rod_as_tab_6_1_says():
    setup, _, check = _replay("cylinder_rotation", "screw_cap", "cylinder_rotation_learned.yaml")
    assert check.first_failed_stage is None and all(stage.passed for stage in check.stages)
    turn = next(c for c in check.stages[1].criteria if c.criterion.kind == "rotation")
    assert abs(turn.value) >= 90.0
    for stage in check.stages:  # held and touched at every sample, not only at the checkpoints
        for c in stage.criteria:
            if c.criterion.kind in ("contact", "position_within"):
                assert c.fraction == 1.0, (stage.index, c.criterion.describe())
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(41.0)


def test_learned_thinner_cylinder_rotation_replays_within_the_force_window():
    setup, samples, check = _replay("thin_cylinder_rotation", "screw_cap", "thin_cylinder_rotation_learned.yaml")
    assert [stage.passed for stage in check.stages] == [True] * 3
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(41.0)
    turn = next(c for c in check.stages[1].criteria if c.criterion.kind == "rotation")
    assert turn.value == pytest.approx(92.2, abs=0.1)  # the file header's figure
    for finger in ("TH", "FF", "MF", "RF"):  # at every frame, not only at the samples
        force = np.asarray(samples.signals[f"force.{finger}"].values, dtype=float)
        assert np.all((force >= 0.05) & (force <= 10.0)), finger


def test_learned_star_prism_gait_replays_and_passes_every_stage():
    setup, samples, check = _replay("star_prism_gaiting", "star_prism", "star_prism_gaiting_learned.yaml")
    assert [stage.passed for stage in check.stages] == [True] * 8
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(200.0)
    angle = np.degrees(np.asarray(samples.signals["object.rotation"].values, dtype=float))
    assert angle[-1] - angle[0] == pytest.approx(-38.6, abs=0.5)  # the file header's figure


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
