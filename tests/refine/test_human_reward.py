import json

import numpy as np
import pytest

from gist.human_reward import HumanRewardLearner, cut_bounds, new_score, reward, step


@pytest.mark.parametrize(
    "previous, tactile, answer, expected",
    [
        (10.0, 12.0, "better", 12.0),  # better, S_c > S: S_c
        (10.0, 8.0, "better", 10.5),  # better, S_c <= S: S + Delta
        (10.0, 10.0, "better", 10.5),
        (10.0, 8.0, "worse", 8.0),  # worse, S_c < S: S_c
        (10.0, 12.0, "worse", 9.5),  # worse, S_c >= S: S - Delta
        (10.0, 10.0, "worse", 9.5),
        (10.0, 3.0, "equal", 10.0),  # equal: S
        (10.0, 3.0, None, 3.0),  # nobody answered: S_c
    ],
)
def test_eq_7_3_every_case(previous, tactile, answer, expected):
    assert new_score(previous, tactile, answer, delta=0.5) == expected


def test_eq_7_3_rejects_other_answers():
    with pytest.raises(ValueError, match="'maybe'"):
        new_score(1.0, 1.0, "maybe", 0.5)


def test_eq_7_4_reward():
    assert reward(0.2, 0.5, 10.0, 12.0) == pytest.approx(0.6)
    assert reward(0.5, 0.2, 10.0, 12.0) == pytest.approx(-0.6)


@pytest.mark.parametrize(
    "p_old, p_new, answer, expected",
    [
        (0.4, 0.6, "better", (0.4, 1.0)),  # Eq. 7.5, p' > p: [p, U]
        (0.4, 0.2, "better", (0.0, 0.4)),  # Eq. 7.5, p' < p: [L, p]
        (0.4, 0.2, "worse", (0.2, 1.0)),  # Eq. 7.6, p' < p: [p', U]
        (0.4, 0.6, "worse", (0.0, 0.6)),  # Eq. 7.6, p' > p: [L, p']
        (0.4, 0.6, "equal", (0.0, 1.0)),
        (0.4, 0.6, None, (0.0, 1.0)),
    ],
)
def test_eq_7_5_and_7_6_bounds(p_old, p_new, answer, expected):
    assert cut_bounds(0.0, 1.0, p_old, p_new, answer) == pytest.approx(expected)


def test_eq_7_2_step_direction_follows_the_reward_sign():
    rng = np.random.default_rng(0)
    ups = [step(0.5, 0.0, 1.0, +2.0, rng) for _ in range(200)]
    downs = [step(0.5, 0.0, 1.0, -2.0, rng) for _ in range(200)]
    assert min(ups) >= 0.5 and max(ups) <= 1.0
    assert max(downs) <= 0.5 and min(downs) >= 0.0
    both = [step(0.5, 0.0, 1.0, 0.0, rng) for _ in range(200)]
    assert min(both) < 0.5 < max(both)  # R = 0: a random direction, not a repeat


def make_learner(**kw):
    d = 6
    defaults = dict(
        params=np.full(d, 0.5),
        lower=np.zeros(d),
        upper=np.ones(d),
        min_width=np.radians(2.0),
        score=0.0,
        delta=1.0,
        seed=3,
    )
    return HumanRewardLearner(**(defaults | kw))


def test_only_one_parameter_moves_per_trial_and_no_answer_takes_the_tactile_score():
    learner = make_learner()
    for k in range(30):
        before = learner.params.copy()
        proposal = learner.propose()
        changed = np.flatnonzero(proposal.params != before)
        assert changed.size <= 1 and (changed.size == 0 or changed[0] == proposal.index)
        record = learner.update(proposal, tactile=float(k), answer=None)
        assert record.score_after == float(k)
        assert np.count_nonzero(learner.params != before) <= 1


def test_the_loop_ends_when_every_bound_is_narrow_and_keeps_the_best():
    hidden = np.array([0.9, 0.1, 0.3, 0.7, 0.5, 0.2])
    quality = lambda p: -float(np.sum((p - hidden) ** 2))  # noqa: E731
    learner = make_learner(score=quality(np.full(6, 0.5)))
    previous = learner.score
    while not learner.done:
        proposal = learner.propose()
        current = quality(proposal.params)
        answer = "better" if current > previous else "worse" if current < previous else "equal"
        learner.update(proposal, tactile=current, answer=answer)
        previous = current
        assert len(learner.history) < 2000
    assert learner.done
    assert quality(learner.best_params) > quality(np.full(6, 0.5))
    assert learner.best_score == max([learner.history[0].score_before] + [s.score_after for s in learner.history])
    with pytest.raises(StopIteration):
        learner.propose()


def test_resume_continues_exactly():
    a = make_learner()
    for k in range(5):
        a.update(a.propose(), tactile=float(k % 3), answer=("better", "worse", None)[k % 3])
    b = HumanRewardLearner.from_dict(json.loads(a.to_json()))
    for k in range(10):
        pa, pb = a.propose(), b.propose()
        np.testing.assert_array_equal(pa.params, pb.params)
        a.update(pa, tactile=float(k), answer="better")
        b.update(pb, tactile=float(k), answer="better")
    assert a.to_dict() == b.to_dict()


def test_bad_start_names_the_parameter():
    with pytest.raises(ValueError, match=r"params\[2\] = 1.5 is outside"):
        make_learner(params=np.array([0.5, 0.5, 1.5, 0.5, 0.5, 0.5]))
