import numpy as np
import pytest

from gist.learn import active_mask, single_checkpoint_score, staged_score
from gist.state import Signal, StageChecker, StateActionGist, StateSamples, frame_progress


def test_staged_score_is_eq_6_3_6_4():
    s = staged_score([True, False], [1.0, 0.25], [3, 3, 3])
    assert (s.basic, s.achievement, s.total, s.passed) == (3, 0.25, 3.25, 1)
    full = staged_score([True, True, True], [1.0, 1.0, 0.9], [3, 3, 3])
    assert full.all_passed and full.total == pytest.approx(9.9)
    assert staged_score([], [], [3, 3]).total == 0.0
    with pytest.raises(ValueError, match="fractions\\[0\\]"):
        staged_score([False], [1.5], [3])


def _script():
    contact = lambda f: {"kind": "contact", "sensor": "test", "finger": f, "touching": True}  # noqa: E731
    return StateActionGist.from_dict({"name": "hand-made", "stages": [
        {"end": 0.25, "criteria": [contact("TH")]},
        {"end": 0.5, "criteria": [contact("TH"), contact("FF")]},
        {"end": 1.0, "criteria": [contact("FF")]},
    ]})  # fmt: skip


def test_hand_made_trial_stops_at_the_first_failed_stage():
    n = 8
    th = np.ones(n, dtype=bool)
    ff = np.array([1, 1, 1, 0, 0, 0, 0, 0], dtype=bool)  # FF lost at frame 3: stage 2 = frames 2..3
    samples = StateSamples(np.arange(n) * 0.05, frame_progress(n), {
        "contact.TH": Signal(th, "test", "contact"), "contact.FF": Signal(ff, "test", "contact")})  # fmt: skip
    checker = StageChecker(_script())
    seen = 0
    for j in range(n):
        checker.update(samples.head(j + 1))
        seen = j + 1
        if checker.failed:
            break
    assert seen == 4  # the trial stops at the second checking moment
    check = checker.result()
    assert [r.passed for r in check.stages] == [True, False]
    stage_dims = [3, 5, 4]
    score = staged_score([r.passed for r in check.stages], [r.fraction for r in check.stages], stage_dims)
    assert score.basic == 3 and score.achievement == 0.5 and score.total == 3.5


def test_active_dimensions_are_passed_stages_plus_the_current():
    stage = np.array([0, 0, 1, 1, 2, 2])
    searchable = np.array([1, 1, 1, 0, 1, 1], dtype=bool)
    assert active_mask(stage, searchable, 0, True).tolist() == [1, 1, 0, 0, 0, 0]
    assert active_mask(stage, searchable, 1, True).tolist() == [1, 1, 1, 0, 0, 0]
    assert active_mask(stage, searchable, 0, False).tolist() == searchable.tolist()


def test_single_checkpoint_score():
    assert single_checkpoint_score([True] * 4) == 1.0
    assert single_checkpoint_score([True, True, False, True]) == 0.5
