import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gist.learn import Score, active_mask, single_checkpoint_score, staged_score
from gist.learn.evaluation import better
from gist.state import Signal, StageChecker, StateActionGist, StateSamples, frame_progress


def test_staged_score_is_eq_6_3_6_4():
    s = staged_score([True, False], [1.0, 0.25], [3, 3, 3])
    assert (s.basic, s.achievement, s.total, s.passed) == (3, 0.25, 3.25, 1)
    full = staged_score([True, True, True], [1.0, 1.0, 0.9], [3, 3, 3])
    assert full.all_passed and full.total == pytest.approx(9.9)
    assert staged_score([], [], [3, 3]).total == 0.0
    with pytest.raises(ValueError, match="fractions\\[0\\]"):
        staged_score([False], [1.5], [3])


def test_closeness_comes_from_the_stage_that_gives_s_a_and_breaks_only_ties():
    s = staged_score([True, False], [1.0, 0.25], [3, 3, 3], closeness=[1.0, 0.6])
    assert s.closeness == 0.6 and s.total == 3.25
    assert staged_score([True, False], [1.0, 0.25], [3, 3, 3]).closeness == 0.25  # none given: the fractions
    assert staged_score([True] * 3, [1.0, 1.0, 0.9], [3, 3, 3], closeness=[1.0, 1.0, 0.95]).closeness == 0.95
    with pytest.raises(ValueError, match="closeness"):
        staged_score([True, False], [1.0, 0.25], [3, 3, 3], closeness=[1.0])
    near, far, higher = (
        staged_score([True, False], [1.0, f], [3, 3, 3], closeness=[1.0, c])
        for f, c in ((0.25, 0.6), (0.25, 0.3), (0.5, 0.5))
    )
    assert better(near, far, tie_break=True) and not better(far, near, tie_break=True)
    assert not better(near, far) and not better(far, near)  # without tie_break: equal S_t, no change
    assert better(higher, near, tie_break=True) and not better(near, higher, tie_break=True)
    assert better(far, None) and not better(near, near, tie_break=True)


@given(st.integers(2, 3000), st.floats(0, 1), st.floats(0, 1))
def test_closeness_never_reorders_different_s_t(n, near_low, near_high):
    # the closest two S_t of trials of up to 3,000 frames: S_a of 1/n and 1/(n - 1) (neighbours in
    # the Farey sequence, stages of n and n - 1 samples), with any closeness
    low = Score(1 / n, 1 / n, 0, 0, 3, closeness=near_low)
    high = Score(1 / (n - 1), 1 / (n - 1), 0, 0, 3, closeness=near_high)
    assert better(high, low, tie_break=True) and not better(low, high, tie_break=True)


def _script():
    contact = lambda f: {"kind": "contact", "sensor": "test", "finger": f, "touching": True}  # noqa: E731
    return StateActionGist.from_dict(
        {
            "name": "hand-made",
            "stages": [
                {"end": 0.25, "criteria": [contact("TH")]},
                {"end": 0.5, "criteria": [contact("TH"), contact("FF")]},
                {"end": 1.0, "criteria": [contact("FF")]},
            ],
        }
    )


def test_hand_made_trial_stops_at_the_first_failed_stage():
    n = 8
    th = np.ones(n, dtype=bool)
    ff = np.array([1, 1, 1, 0, 0, 0, 0, 0], dtype=bool)  # FF lost at frame 3: stage 2 = frames 2..3
    samples = StateSamples(
        np.arange(n) * 0.05,
        frame_progress(n),
        {"contact.TH": Signal(th, "test", "contact"), "contact.FF": Signal(ff, "test", "contact")},
    )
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
