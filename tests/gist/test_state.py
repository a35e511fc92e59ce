"""Meta criteria, the state-action gist script and the checker (gist.state), on known truth."""

import numpy as np
import pytest
from pydantic import ValidationError

from gist.action import ActionGist, MetaMotion
from gist.state import (
    Contact,
    ContactChange,
    ContactForce,
    OrientationKept,
    PositionKept,
    PositionVaries,
    PositionWithin,
    Rotation,
    Signal,
    Stage,
    StageChecker,
    StateActionGist,
    StateSamples,
    accumulated_variation,
    check_trial,
    direction_labels,
    extract_state_gist,
    frame_progress,
    motions_while,
    stage_bounds,
    stage_ends,
)


def samples(n=100, **signals):
    """StateSamples of n frames; signals given as name=(values, kind)."""
    sig = {name.replace("__", "."): Signal(np.asarray(v), "test", kind) for name, (v, kind) in signals.items()}
    return StateSamples(np.arange(n) / 20.0, frame_progress(n), sig)


def one_stage(*criteria, end=1.0):
    return StateActionGist(name="t", stages=(Stage(end=end, criteria=criteria),))


# -- Eq. 4.2 -----------------------------------------------------------------------------------


def test_eq_4_2_is_the_sum_of_absolute_steps():
    d = np.array([1.0, 1.5, 1.2, 1.2, 2.0])
    assert accumulated_variation(d)[-1] == pytest.approx(0.5 + 0.3 + 0.0 + 0.8)
    p = np.array([[0, 0], [3, 4], [3, 4]])
    assert accumulated_variation(p).tolist() == [0, 5, 5]


def test_position_kept_on_a_kept_and_a_drifting_distance():
    rng = np.random.default_rng(0)
    t = np.arange(100)
    kept = 0.11 + rng.normal(0, 0.0005, 100)
    drifting = 0.11 + 0.001 * t + rng.normal(0, 0.0005, 100)
    c = PositionKept(sensor="polhemus", signal="d", threshold=0.02, smooth_sigma=2)
    s = samples(d=(kept, "distance"))
    r = check_trial(one_stage(c), s)
    assert r.passed and r.stages[0].criteria[0].value < 0.02
    r = check_trial(one_stage(c), samples(d=(drifting, "distance")))
    res = r.stages[0].criteria[0]
    assert not r.passed and res.value == pytest.approx(0.099, abs=0.01)
    # q_i: the running sum stays below the threshold for the first ~20 samples only
    assert 15 <= res.satisfied.sum() <= 25 and res.satisfied[0] and not res.satisfied[-1]


def test_orientation_kept_unwraps_the_angle():
    a = np.radians(np.concatenate([np.full(50, 179.5), np.full(50, -179.5)]))  # 1 degree step
    c = OrientationKept(sensor="polhemus", signal="pitch", threshold_deg=2)
    r = check_trial(one_stage(c), samples(pitch=(a, "angle")))
    assert r.passed and r.stages[0].criteria[0].value == pytest.approx(1.0)


def test_position_within_trial_start_and_stage_start():
    x = np.zeros((100, 3))
    x[60:, 0] = 0.06  # 6 cm away from the start after frame 60
    c = PositionWithin(sensor="mujoco", signal="p", radius=0.05)
    r = check_trial(one_stage(c), samples(p=(x, "position")), stop_at_failure=False)
    assert not r.passed and r.achievement == pytest.approx(0.6)
    # stage-start reference: the second stage starts after the jump, so it passes
    gist = StateActionGist(
        name="t",
        stages=(
            Stage(
                end=0.61,
                criteria=(PositionWithin(sensor="m", signal="p", radius=0.05, reference="stage_start"),),
            ),
            Stage(
                end=1.0,
                criteria=(PositionWithin(sensor="m", signal="p", radius=0.05, reference="stage_start"),),
            ),
        ),
    )
    r = check_trial(gist, samples(p=(x, "position")), stop_at_failure=False)
    assert [s.passed for s in r.stages] == [False, True]
    # image position with the max norm: 4 % along x passes 5 %, 6 % does not
    img = np.tile([0.5, 0.5], (100, 1)) + np.linspace(0, 1, 100)[:, None] * [0.04, 0.0]
    c = PositionWithin(sensor="camera", signal="c", radius=0.05, norm="max")
    assert check_trial(one_stage(c), samples(c=(img, "image_position"))).passed


# -- 1-D Gaussian MRF --------------------------------------------------------------------------


def test_direction_labels_follow_the_sign_of_change_through_noise():
    rng = np.random.default_rng(1)
    truth = np.concatenate([np.ones(40, int), np.full(60, 2)])  # down, then up
    x = np.concatenate([np.linspace(1, 0, 40), np.linspace(0, 1.5, 60)]) + rng.normal(0, 0.004, 100)
    labels = direction_labels(x, sigma=5)
    assert np.mean(labels == truth) > 0.9
    assert direction_labels(np.zeros(20)).tolist() == [0] * 20


def test_position_varies_per_stage():
    x = np.concatenate([np.linspace(1, 0, 50), np.linspace(0, 1, 50)])
    gist = StateActionGist(
        name="t",
        stages=(
            Stage(end=0.5, criteria=(PositionVaries(sensor="p", signal="d", pattern=1),)),
            Stage(end=1.0, criteria=(PositionVaries(sensor="p", signal="d", pattern=2),)),
        ),
    )
    assert check_trial(gist, samples(d=(x, "distance"))).passed
    wrong = gist.model_copy(update={"stages": gist.stages[::-1]})
    with pytest.raises(ValidationError):
        StateActionGist.model_validate(wrong.model_dump())  # ends no longer increase
    c = PositionVaries(sensor="p", signal="xyz", component=0, pattern=2)
    v = np.stack([np.linspace(0, 1, 100), np.zeros(100), np.zeros(100)], axis=1)
    assert check_trial(one_stage(c), samples(xyz=(v, "position"))).passed


# -- rotation ----------------------------------------------------------------------------------


@pytest.mark.parametrize("direction,sign", [("anticlockwise", 1), ("clockwise", -1)])
def test_rotation_direction_and_amount(direction, sign):
    a = sign * np.radians(np.linspace(0, 120, 100))
    s = samples(r=(a, "rotation"))
    ok = Rotation(sensor="m", signal="r", direction=direction, min_angle_deg=90)
    other = Rotation(sensor="m", signal="r", direction="clockwise" if sign > 0 else "anticlockwise")
    too_much = Rotation(sensor="m", signal="r", direction="either", min_angle_deg=150)
    assert check_trial(one_stage(ok), s).passed
    assert check_trial(one_stage(Rotation(sensor="m", signal="r", direction="either", min_angle_deg=90)), s).passed
    r = check_trial(one_stage(other), s)
    assert not r.passed and r.achievement == 0.0
    r = check_trial(one_stage(too_much), s)
    assert not r.passed and r.stages[0].criteria[0].value == pytest.approx(sign * 120)


def test_continuous_criteria_measure_from_the_previous_stage_end():
    a = np.radians(np.concatenate([np.zeros(50), np.full(50, 95.0)]))  # a step at sample 50
    gist = StateActionGist(
        name="t",
        stages=(
            Stage(end=0.5),
            Stage(
                end=1.0,
                criteria=(Rotation(sensor="m", signal="r", direction="anticlockwise", min_angle_deg=90),),
            ),
        ),
    )
    assert check_trial(gist, samples(r=(a, "rotation"))).passed


def test_closeness_grades_the_samples_that_miss():
    # 87 of the 90 degrees due, at an even pace: the last sample misses by 3 degrees
    a = np.radians(np.linspace(0, 87, 100))
    rot = Rotation(sensor="m", signal="r", direction="either", min_angle_deg=90)
    contact = Contact(sensor="m", finger="TH")
    th = np.r_[np.ones(90, bool), np.zeros(10, bool)]
    stage = check_trial(one_stage(rot, contact), samples(r=(a, "rotation"), contact__TH=(th, "contact"))).stages[0]
    r, c = stage.criteria
    so_far, pace = np.degrees(a[1:] - a[0]), 90 * np.arange(2, 101) / 100
    assert np.array_equal(r.closeness[r.satisfied], np.ones(r.satisfied.sum()))
    assert r.closeness[~r.satisfied] == pytest.approx(np.r_[0.0, so_far / pace][~r.satisfied])
    assert r.closeness[-1] == pytest.approx(87 / 90)
    assert np.array_equal(c.closeness, th.astype(float))  # contact reads only yes or no
    assert stage.closeness == pytest.approx((r.closeness.sum() + 90) / 200)
    assert stage.fraction < stage.closeness < 1.0
    # a turn in the wrong direction comes no nearer than not turning
    ccw = Rotation(sensor="m", signal="r", direction="anticlockwise", min_angle_deg=90)
    back = check_trial(one_stage(ccw), samples(r=(-a, "rotation"))).stages[0]
    assert np.array_equal(back.criteria[0].closeness, np.zeros(100))


def test_closeness_of_forces_and_positions_outside_their_bounds():
    f = np.r_[np.full(50, 0.025), np.full(25, 2.0), np.full(25, 20.0)]
    c = (
        check_trial(
            one_stage(ContactForce(sensor="m", finger="FF", lower=0.05, upper=10.0)), samples(force__FF=(f, "force"))
        )
        .stages[0]
        .criteria[0]
    )
    assert c.closeness.tolist() == [0.5] * 50 + [1.0] * 25 + [0.5] * 25
    pos = np.c_[np.r_[np.zeros(50), np.full(50, 0.1)], np.zeros((100, 2))]
    p = (
        check_trial(one_stage(PositionWithin(sensor="m", signal="p", radius=0.05)), samples(p=(pos, "position")))
        .stages[0]
        .criteria[0]
    )
    assert p.closeness[:50].tolist() == [1.0] * 50 and p.closeness[50:] == pytest.approx(np.full(50, 0.5))


def test_closeness_of_a_lost_contact_follows_the_fingertip_gap():
    # FF loses the object for the last 40 samples, drifting from 0.01 mm to 3 cm away;
    # GAP_SCALE (1 cm) counts half-way
    gap = np.r_[np.full(60, -0.0002), np.linspace(1e-5, 0.03, 40)]
    on = gap <= 0
    force = np.where(on, 1.0, 0.0)
    both = dict(contact__FF=(on, "contact"), force__FF=(force, "force"), gap__FF=(gap, "distance"))
    c = check_trial(one_stage(Contact(sensor="m", finger="FF")), samples(**both)).stages[0].criteria[0]
    assert c.closeness[:60].tolist() == [1.0] * 60
    assert 0.999 < c.closeness[60] < 1.0  # all but touching, yet not met
    assert c.closeness[-1] == pytest.approx(0.01 / 0.04)
    assert np.all(np.diff(c.closeness[60:]) < 0)  # the farther, the less near
    # without a gap reading a lost contact has no distance: 0, as before
    no_gap = dict(contact__FF=(on, "contact"))
    c0 = check_trial(one_stage(Contact(sensor="m", finger="FF")), samples(**no_gap)).stages[0].criteria[0]
    assert c0.closeness.tolist() == on.astype(float).tolist()
    # "not touching" has no gap to read: a touch it does not want counts 0
    off = check_trial(one_stage(Contact(sensor="m", finger="FF", touching=False)), samples(**both)).stages[0]
    assert off.criteria[0].closeness.tolist() == (~on).astype(float).tolist()
    # a force window: a light touch (below the lower bound) ranks above no touch, a near
    # fingertip above a far one
    light = np.r_[np.full(50, 0.025), np.zeros(50)]
    g = np.r_[np.zeros(50), np.full(25, 0.01), np.full(25, 0.03)]
    w = (
        check_trial(
            one_stage(ContactForce(sensor="m", finger="FF", lower=0.05, upper=10.0)),
            samples(force__FF=(light, "force"), gap__FF=(g, "distance")),
        )
        .stages[0]
        .criteria[0]
    )
    assert w.closeness.tolist() == pytest.approx([0.75] * 50 + [0.25] * 25 + [0.125] * 25)


@pytest.mark.parametrize(("to", "reading", "near"), [("touch", "gap", 0.5), ("leave", "force", 0.5)])
def test_closeness_of_a_contact_change_that_never_comes(to, reading, near):
    # the change is due by the last sample; how near it came there: a 1 cm gap to touch, a 1 N
    # force to let go (both count half-way)
    on = np.full(100, to == "leave")
    values = np.full(100, 0.01 if reading == "gap" else 1.0)
    kind = "distance" if reading == "gap" else "force"
    s = samples(contact__RF=(on, "contact"), **{f"{reading}__RF": (values, kind)})
    c = check_trial(one_stage(ContactChange(sensor="m", finger="RF", to=to)), s).stages[0].criteria[0]
    assert c.closeness[:-1].tolist() == [1.0] * 99 and c.closeness[-1] == pytest.approx(near)


# -- contact -----------------------------------------------------------------------------------


def test_contact_from_bool_levels_and_forces():
    on = np.r_[np.ones(80, bool), np.zeros(20, bool)]
    for values, kind in ((on, "contact"), (on * 3, "level"), (on * 2.5, "force")):
        r = check_trial(one_stage(Contact(sensor="s", finger="TH", signal="x")), samples(x=(values, kind)))
        assert not r.passed and r.achievement == pytest.approx(0.8)
    off = Contact(sensor="s", finger="TH", touching=False)
    assert check_trial(one_stage(off), samples(contact__TH=(np.zeros(100, bool), "contact"))).passed


def test_contact_force_bounds():
    f = np.r_[np.full(50, 2.0), np.full(50, 12.0)]  # the thesis's invalid > 10 N contacts
    c = ContactForce(sensor="mujoco", finger="FF", lower=0.05, upper=10.0)
    r = check_trial(one_stage(c), samples(force__FF=(f, "force")))
    assert not r.passed and r.achievement == 0.5 and r.stages[0].criteria[0].value == 12.0
    with pytest.raises(ValidationError, match="lower"):
        ContactForce(sensor="m", finger="FF", lower=5, upper=1)


def test_contact_change_touch_and_leave():
    touch = np.r_[np.zeros(30, bool), np.ones(70, bool)]
    s = samples(contact__RF=(touch, "contact"))
    assert check_trial(one_stage(ContactChange(sensor="t", finger="RF", to="touch")), s).passed
    assert not check_trial(one_stage(ContactChange(sensor="t", finger="RF", to="leave")), s).passed
    bounce = touch.copy()
    bounce[60:70] = False  # touches, lets go, touches again: not one clean transition
    r = check_trial(
        one_stage(ContactChange(sensor="t", finger="RF", to="touch")),
        samples(contact__RF=(bounce, "contact")),
    )
    assert not r.passed and r.achievement == pytest.approx(0.6)


@pytest.mark.parametrize("to", ["touch", "leave"])
def test_contact_change_due_by_the_end_misses_only_the_last_sample_when_it_never_comes(to):
    before = np.full(100, to == "leave")  # the finger stays as it began
    change = one_stage(ContactChange(sensor="t", finger="RF", to=to))
    r = check_trial(change, samples(contact__RF=(before, "contact")))
    assert not r.passed and r.achievement == pytest.approx(0.99)
    late = before.copy()
    late[-1] = not late[-1]  # the change comes at the checking moment itself
    r = check_trial(change, samples(contact__RF=(late, "contact")))
    assert r.passed and r.achievement == 1.0


def test_a_criterion_refuses_a_signal_of_the_wrong_kind():
    with pytest.raises(ValueError, match="kind 'contact'"):
        check_trial(
            one_stage(Rotation(sensor="m", signal="x", direction="either")),
            samples(x=(np.zeros(100), "contact")),
        )
    with pytest.raises(KeyError, match="object.rotation"):
        check_trial(one_stage(Rotation(sensor="m", signal="object.rotation", direction="either")), samples())


# -- the script and the checker ----------------------------------------------------------------


def test_stage_bounds_follow_frame_progress():
    assert stage_bounds(np.array([0.3, 0.7, 1.0]), frame_progress(10)) == [(0, 3), (3, 7), (7, 10)]


def _three_stage_gist():
    return StateActionGist(
        name="t",
        stages=(
            Stage(end=0.3, criteria=(Contact(sensor="s", finger="TH"),)),
            Stage(
                end=0.7,
                criteria=(
                    Contact(sensor="s", finger="TH"),
                    Rotation(sensor="s", signal="r", direction="clockwise"),
                ),
            ),
            Stage(end=1.0, criteria=(Contact(sensor="s", finger="TH"),)),
        ),
    )


def test_first_failed_stage_achievement_and_score():
    c = np.ones(100, bool)
    c[50:60] = False  # lost contact in stage 1 for 10 of its 40 samples
    r = -np.radians(np.linspace(0, 90, 100))
    res = check_trial(_three_stage_gist(), samples(contact__TH=(c, "contact"), r=(r, "rotation")))
    assert [s.passed for s in res.stages] == [True, False]  # stopped at the failure
    assert res.first_failed_stage == 1 and res.achievement == pytest.approx(0.75)
    assert res.score([3, 3, 4]) == pytest.approx(3.75)  # Eq. 6.4: S_b of stage 0 + S_a
    full = check_trial(_three_stage_gist(), samples(contact__TH=(np.ones(100, bool), "contact"), r=(r, "rotation")))
    assert full.passed and full.score([3, 3, 4]) == 11  # the maximum d_m + 1


def test_incremental_checking_equals_the_whole_trial_and_stops_early():
    rng = np.random.default_rng(3)
    c = rng.random(100) > 0.02
    r = -np.radians(np.cumsum(rng.uniform(0, 2, 100)))
    whole = samples(contact__TH=(c, "contact"), r=(r, "rotation"))
    checker = StageChecker(_three_stage_gist())
    seen = []
    for n in range(1, 101):
        seen += checker.update(whole.head(n))
        if checker.failed:
            break
    batch = check_trial(_three_stage_gist(), whole)
    inc = checker.result()
    assert [(s.index, s.passed, s.fraction) for s in inc.stages] == [
        (s.index, s.passed, s.fraction) for s in batch.stages
    ]
    assert n == batch.stages[-1].stop  # stopped right at the failed stage's checking moment


def test_a_trial_stopped_inside_a_stage_scores_what_it_got():
    s = samples(contact__TH=(np.ones(100, bool), "contact"), r=(-np.radians(np.arange(100.0)), "rotation"))
    res = check_trial(_three_stage_gist(), s.head(50))
    assert res.first_failed_stage == 1 and not res.stages[1].complete
    assert res.achievement == 1.0 and res.n_passed == 1


def test_a_stage_without_samples_is_an_error():
    with pytest.raises(ValueError, match="no sample"):
        check_trial(StateActionGist(name="t", stages=(Stage(end=0.01), Stage(end=1.0))), samples(n=10))


def test_yaml_and_json_round_trip_and_errors_name_the_field():
    g = _three_stage_gist()
    assert StateActionGist.from_yaml(g.to_yaml()) == g
    assert StateActionGist.from_yaml(g.to_json()) == g
    assert g.to_dict()["stages"][1]["criteria"][1]["kind"] == "rotation"
    with pytest.raises(ValidationError, match=r"stages\.0\.criteria\.0\.rotation\.direction"):
        StateActionGist.from_yaml(
            "name: x\nstages: [{end: 1, criteria: [{kind: rotation, sensor: s, signal: r, direction: left}]}]"
        )
    with pytest.raises(ValidationError, match="radius"):
        StateActionGist.from_yaml(
            "name: x\nstages: [{end: 1, criteria: [{kind: position_within, sensor: s, signal: p, radius: -1}]}]"
        )


def _action():
    mk = lambda f, lab, s, e: MetaMotion(f, lab, s, e, s / 20, e / 20, (0.0, 0.0, 0.0, 0.0))  # noqa: E731
    return ActionGist(
        {
            "TH": (
                mk("TH", 9, 0, 19),
                mk("TH", 7, 20, 49),
                mk("TH", 6, 50, 69),
                mk("TH", 4, 70, 89),
                mk("TH", 9, 90, 99),
            ),
            "RF": (mk("RF", 5, 0, 29), mk("RF", 1, 30, 99)),
        },
        100,
    )


def test_stage_ends_anchors_and_motions_while():
    a = _action()
    assert stage_ends(a).tolist() == [0.2, 0.3, 0.5, 0.7, 0.9, 1.0]
    assert stage_ends(a, fingers=["RF"]).tolist() == [0.3, 1.0]
    g = StateActionGist.from_yaml(
        "name: x\nstages:\n- {end: 0.5, anchor: {finger: RF, label: 1, edge: start}}\n"
        "- {end: 0.9, anchor: {finger: TH, label: 6, edge: end}}\n- {end: 1.0}\n"
    ).resolve(a)
    assert g.ends.tolist() == [0.3, 0.7, 1.0] and g.action_gist() == a
    with pytest.raises(ValueError, match="occurrence 1"):
        StateActionGist.from_yaml("name: x\nstages: [{end: 1, anchor: {finger: TH, label: 7, occurrence: 1}}]").resolve(
            a
        )
    contact = np.zeros(100, bool)
    contact[22:88] = True
    assert motions_while(a, "TH", contact) == [(7, 6, 4)]


def test_extraction_reads_the_criteria_at_the_boundaries():
    a = _action()
    c = np.zeros(100, bool)
    c[20:90] = True  # the thumb touches from its motion 7 to the end of 4
    rot = -np.radians(np.r_[np.zeros(20), np.linspace(0, 60, 50), np.full(30, 60.0)])
    s = samples(contact__TH=(c, "contact"), r=(rot, "rotation"), d=(np.full(100, 0.1), "distance"))
    g = extract_state_gist(a, s, "demo")
    kinds = [
        {
            (
                type(x).__name__,
                getattr(x, "touching", getattr(x, "to", getattr(x, "direction", None))),
            )
            for x in st.criteria
        }
        for st in g.stages
    ]
    assert ("Contact", False) in kinds[0] and ("ContactChange", "touch") in kinds[1]  # frames 0-19, 20-29
    assert ("Rotation", "clockwise") in kinds[1] and ("Rotation", "clockwise") in kinds[2]
    assert ("Contact", True) in kinds[3] and ("ContactChange", "leave") in kinds[5]
    assert all(("PositionKept", None) in k for k in kinds)
    assert check_trial(g, s).passed  # a demonstration meets its own state gist
    assert StateActionGist.from_yaml(g.to_yaml()) == g
