"""Star prism gaiting (thesis §6.4.2): the parameter count and the stages on the synthetic gist."""

from collections import Counter

import numpy as np

from gist.state import StateActionGist
from handio.learning import TASKS, load_task, most_popular_gist, setup_task, trial_script


def test_star_prism_parameters_and_stages_resolve_on_the_synthetic_gist():
    # The synthetic demonstration is two cycles of the four-phase gait; its scripted motions
    # alone give 2 * (3 * 6 + 3 * 4 * 4) = 132 parameters, the extraction adds idle segments,
    # short twitch motions and the little finger's (coupled) motions: d_m = 199, not the
    # thesis's 137 (whose demonstration differs).
    gist = most_popular_gist("star_prism")
    task = TASKS["star_prism_gaiting"]
    setup = setup_task(task, gist)
    space = setup.space
    assert space.dim == 199
    assert Counter(m.finger for m in space.motions) == {"TH": 11, "FF": 9, "MF": 8, "RF": 10, "LF": 5}
    assert space.stage_dims().tolist() == [36, 20, 35, 24, 14, 14, 18, 38]

    # every anchor names a motion of the gist, the checkpoints increase, the last is the end
    script = load_task(task.script)
    resolved = script.resolve(gist)
    ends = np.asarray(resolved.ends)
    assert len(ends) == space.n_stages == 8
    assert np.all(np.diff(ends) > 0) and ends[-1] == 1.0
    for stage, end in zip(script.stages, ends):
        if stage.anchor is not None:
            assert end == stage.anchored_end(gist)
    trial, window = trial_script(script, gist)
    assert isinstance(trial, StateActionGist) and window == (0, gist.n_frames)
    assert np.allclose(setup.evaluator.script.ends, ends)

    # the trial starts from the grasp with the thumb touching: the first stage must not ask it
    # to be "going to touch"
    first = {(c.kind, getattr(c, "finger", None)) for c in script.stages[0].criteria}
    assert ("contact_change", "TH") not in first and ("contact", "TH") in first
