"""The committed cylinder-rotation parameter files replay and are checked against Tab. 6.1.

Learning did not pass the 90-degree stage on the pencil-roll scene (see the file's header: a
designed trial passes all stages, PSO's 4,000 trials did not find one), so the replay asserts
what was achieved: stage 1 passed; in stage 2 the rod is pushed off its stand (it leaves the
5 cm radius and the four contacts are lost), with the share of samples the learning scored
(S_t 22.29 = 22 + S_a 0.29). The hand-designed file, mapped into the learning's parameter
space, is the proof that the maximum is reachable inside the gist's bounds.
"""

import numpy as np
import pytest

from gist.state import check_trial
from handio.cli_learn import most_popular_gist
from handio.config import config_path
from handio.controller import load_trial_plan, stream_trial
from handio.learning import setup_task
from handio.registry import open_hand
from handio.trial_io import frame_samples


def test_learned_cylinder_rotation_replays_as_scored():
    plan = load_trial_plan(config_path("trials", "cylinder_rotation_learned.yaml"))
    setup = setup_task("cylinder_rotation", most_popular_gist("screw_cap"))
    script = setup.evaluator.script
    with open_hand("mujoco://cylinder?seed=0") as hand:
        record = stream_trial(hand, plan, observer=hand)
    samples = frame_samples(record.states, record.world, plan.frames)
    check = check_trial(script, samples, stop_at_failure=False)
    assert check.stages[0].passed and check.first_failed_stage == 1
    contacts = [c for c in check.stages[1].criteria if c.criterion.kind == "contact"]
    assert not all(c.passed for c in contacts)
    held = [c for c in check.stages[1].criteria if c.criterion.kind == "position_within"]
    assert not held[0].passed
    assert check.score(setup.space.stage_dims().tolist()) == pytest.approx(22.29, abs=0.01)


def test_designed_cylinder_rotation_encodes_into_the_gist_space_and_scores_the_maximum():
    setup = setup_task("cylinder_rotation", most_popular_gist("screw_cap"))
    space = setup.space
    plan = load_trial_plan(config_path("trials", "cylinder_rotation_designed.yaml"))
    x = space.encode(plan.motions)
    assert np.all((x >= space.gist_lower) & (x <= space.gist_upper))
    score = setup.evaluator(x)
    assert score.all_passed and score.total == space.dim + 1 == 41
