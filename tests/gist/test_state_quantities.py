"""Criteria with amounts (issue 32 item 1): turned by at least / at most, per stage and from the
trial's start; axis tilt at most; at least N fingertips holding; fingertip forces within bounds;
and the object's twist, tilt and displacement from its quaternions (gist.state.object_motion)."""

import numpy as np
import pytest
from pydantic import ValidationError

from gist.state import (
    FingertipsHolding,
    ForcesWithin,
    Rotation,
    Signal,
    Stage,
    StateActionGist,
    StateSamples,
    TiltWithin,
    check_trial,
    frame_progress,
    object_motion,
    stage_bounds,
)

FINGERS = ("TH", "FF", "MF", "RF", "LF")


def samples(n, **signals):
    """StateSamples of n frames; signals given as name=(values, kind), ``__`` for ``.``."""
    sig = {name.replace("__", "."): Signal(np.asarray(v), "test", kind) for name, (v, kind) in signals.items()}
    return StateSamples(np.arange(n) / 20.0, frame_progress(n), sig)


def two_stages(first, second):
    """A script of two equal stages with the given criteria."""
    return StateActionGist(
        name="t", stages=(Stage(end=0.5, criteria=tuple(first)), Stage(end=1.0, criteria=tuple(second)))
    )


def turn(degrees_per_stage, n=40):
    """A rotation signal, rad, turning steadily by each amount over its half of n samples."""
    half = n // 2
    a = np.concatenate(
        [np.linspace(0, degrees_per_stage[0], half), degrees_per_stage[0] + np.linspace(0, degrees_per_stage[1], half)]
    )
    return np.radians(a)


# -- turned by at least / at most --------------------------------------------------------------


def cumulative(lo, hi):
    return Rotation(
        sensor="test",
        signal="r",
        direction="clockwise",
        min_angle_deg=lo,
        max_angle_deg=hi,
        reference="trial_start",
    )


@pytest.mark.parametrize(
    "per_stage, passes",
    [
        ((-40.0, -32.0), True),  # 72 by the end of the second stage, from the trial's start
        ((-40.0, -10.0), False),  # 50: short of 60
        ((-40.0, -60.0), False),  # 100: past 84
        ((40.0, 32.0), False),  # the wrong way
    ],
)
def test_a_cumulative_turn_is_measured_from_the_trials_start(per_stage, passes):
    s = samples(40, r=(turn(per_stage), "rotation"))
    check = check_trial(two_stages([], [cumulative(60, 84)]), s)
    r = check.stages[1].criteria[0]
    assert r.passed is passes and check.passed is passes
    assert r.value == pytest.approx(sum(per_stage), abs=1e-6)  # signed, degrees, from the start


def test_a_stage_turn_is_the_stages_own():
    # 40 then 32 degrees clockwise: the second stage alone turned 32, from the start 72
    s = samples(40, r=(turn((-40.0, -32.0)), "rotation"))
    own = Rotation(sensor="test", signal="r", direction="clockwise", min_angle_deg=30, max_angle_deg=35)
    r = check_trial(two_stages([], [own]), s).stages[1].criteria[0]
    assert r.passed and r.value == pytest.approx(-32.0, abs=1e-6)
    assert not check_trial(two_stages([], [cumulative(30, 35)]), s).stages[1].criteria[0].passed


def test_turning_closeness_grows_towards_the_amount_and_falls_past_the_upper_bound():
    # Eq. 6.4's learner reads the closeness: a trial nearer to one indent must score nearer
    def closeness(total):
        s = samples(40, r=(turn((-total / 2, -total / 2)), "rotation"))
        return check_trial(two_stages([], [cumulative(60, 84)]), s).stages[1].closeness

    assert closeness(10) < closeness(30) < closeness(50) < closeness(72) and closeness(72) > 0.99
    assert closeness(150) < closeness(110) < closeness(90) < 1.0
    assert closeness(-30) == 0.0  # the wrong way is not nearer than no turn


def test_a_sample_past_the_upper_bound_does_not_meet_it():
    # overshoot to 100 and come back to 72: the stage ends in bounds, its overshooting samples fail
    a = np.radians(-np.concatenate([np.linspace(0, 100, 30), np.linspace(100, 72, 10)]))
    s = samples(40, r=(a, "rotation"))
    c = Rotation(sensor="test", signal="r", direction="clockwise", min_angle_deg=60, max_angle_deg=84)
    r = check_trial(StateActionGist(name="t", stages=(Stage(end=1.0, criteria=(c,)),)), s).stages[0].criteria[0]
    past = np.degrees(-a) > 84
    assert r.passed and not r.satisfied[past].any() and r.fraction < 1.0


def test_rotation_without_the_new_fields_is_the_stage_turn_of_before():
    c = Rotation(sensor="test", signal="r", direction="either", min_angle_deg=90)
    assert c.max_angle_deg is None and c.reference == "stage_start"
    s = samples(40, r=(turn((0.0, 95.0)), "rotation"))
    assert check_trial(two_stages([], [c]), s).passed


# -- axis tilt, fingertips holding, forces ------------------------------------------------------


def test_tilt_within_bounds_every_sample_and_grades_a_tipping_object():
    tilt = np.radians(np.concatenate([np.linspace(0, 10, 20), np.linspace(10, 50, 20)]))
    s = samples(40, tilt=(tilt, "angle"))
    c = TiltWithin(sensor="test", signal="tilt", max_deg=20)
    first, second = check_trial(two_stages([c], [c]), s, stop_at_failure=False).stages
    assert first.passed and not second.passed
    assert second.criteria[0].value == pytest.approx(50.0)
    near = second.criteria[0].closeness
    assert near[-1] == pytest.approx(20 / 50) and np.all(np.diff(near[near < 1]) <= 0)


def contacts(counts, gaps=None):
    """contact.<F> signals with the first ``counts[j]`` fingers touching at sample j."""
    n = len(counts)
    on = np.arange(5)[None, :] < np.asarray(counts)[:, None]
    sig = {f"contact__{f}": (on[:, k], "contact") for k, f in enumerate(FINGERS)}
    if gaps is not None:
        sig.update({f"gap__{f}": (np.where(on[:, k], 0.0, gaps), "distance") for k, f in enumerate(FINGERS)})
    return samples(n, **sig)


def test_fingertips_holding_counts_the_fingertips_on_at_every_sample():
    hold = FingertipsHolding(sensor="test", min_fingertips=2)
    r = check_trial(two_stages([hold], [hold]), contacts([4] * 20 + [2] * 10 + [1] * 10), stop_at_failure=False)
    assert r.stages[0].passed and not r.stages[1].passed
    assert r.stages[1].criteria[0].value == 1.0 and r.stages[1].fraction == 0.5
    three = FingertipsHolding(sensor="test", fingers=("TH", "FF", "MF"), min_fingertips=3)
    assert check_trial(two_stages([three], [three]), contacts([3] * 40)).passed


def test_a_fingertip_nearer_the_object_is_nearer_to_holding_it():
    hold = FingertipsHolding(sensor="test", min_fingertips=2)

    def closeness(gap):
        return check_trial(two_stages([hold], [hold]), contacts([1] * 40, gaps=gap)).stages[0].closeness

    assert 0.5 < closeness(0.05) < closeness(0.01) < closeness(0.001) < 1.0


def test_forces_within_bounds_every_fingertip_and_grades_the_hardest_press():
    f = np.full((40, 5), 3.0)
    f[25:30, 2] = 14.5  # the middle finger presses past the thesis's 10 N
    sig = {f"force__{name}": (f[:, k], "force") for k, name in enumerate(FINGERS)}
    limit = ForcesWithin(sensor="test", upper_n=10)
    first, second = check_trial(two_stages([limit], [limit]), samples(40, **sig), stop_at_failure=False).stages
    assert first.passed and not second.passed and second.criteria[0].value == pytest.approx(14.5)
    assert second.criteria[0].closeness[5] == pytest.approx(10 / 14.5)
    light = ForcesWithin(sensor="test", upper_n=10, lower_n=5)  # every touch at least 5 N
    assert not check_trial(two_stages([light], []), samples(40, **sig)).passed
    f[:, 4] = 0.0  # a finger that does not touch meets a lower bound
    sig = {f"force__{name}": (np.maximum(f[:, k], 6.0 * (f[:, k] > 0)), "force") for k, name in enumerate(FINGERS)}
    assert check_trial(two_stages([light], []), samples(40, **sig)).passed


@pytest.mark.parametrize(
    "model, fields, match",
    [
        (Rotation, {"signal": "r", "direction": "clockwise", "min_angle_deg": 84, "max_angle_deg": 60}, "above"),
        (Rotation, {"signal": "r", "direction": "clockwise", "max_angle_deg": float("inf")}, "finite"),
        (Rotation, {"signal": "r", "direction": "clockwise", "reference": "cycle_start"}, "reference"),
        (TiltWithin, {"signal": "t", "max_deg": float("nan")}, "finite"),
        (TiltWithin, {"signal": "t", "max_deg": 20, "max_tilt": 3}, "max_tilt"),
        (FingertipsHolding, {"min_fingertips": 3, "fingers": ["TH", "FF"]}, "more than the 2 fingers"),
        (FingertipsHolding, {"min_fingertips": 2, "fingers": ["TH", "TH"]}, "twice"),
        (FingertipsHolding, {"min_fingertips": 2, "fingers": ["TH", "XX"]}, "fingers"),
        (ForcesWithin, {"upper_n": 5, "lower_n": 5}, "below upper_n"),
        (ForcesWithin, {"upper_n": float("inf")}, "finite"),
    ],
)
def test_bad_amounts_are_refused_naming_the_field(model, fields, match):
    with pytest.raises(ValidationError, match=match):
        model(sensor="test", **fields)


def test_a_script_names_every_fingertip_signal_a_whole_hand_criterion_reads():
    known = {f"contact.{f}": "contact" for f in ("TH", "FF", "MF", "RF")}  # no little finger
    stage = {"end": 1.0, "criteria": [{"kind": "fingertips_holding", "sensor": "s", "min_fingertips": 2}]}
    with pytest.raises(ValidationError, match="'contact.LF' is unknown"):
        StateActionGist.model_validate({"name": "t", "stages": [stage]}, context={"signals": known})
    stage["criteria"][0]["fingers"] = ["TH", "FF", "MF", "RF"]
    assert StateActionGist.model_validate({"name": "t", "stages": [stage]}, context={"signals": known})


def test_new_criteria_round_trip_through_yaml():
    gist = two_stages(
        [TiltWithin(sensor="s", signal="object.tilt", max_deg=20), FingertipsHolding(sensor="s", min_fingertips=2)],
        [ForcesWithin(sensor="s", upper_n=10), cumulative(60, 84)],
    )
    assert StateActionGist.from_yaml(gist.to_yaml()) == gist


# -- the object's motion ------------------------------------------------------------------------


def quat(axis, degrees):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = np.radians(degrees) / 2
    return np.array([np.cos(half), *(np.sin(half) * axis)])


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def test_object_motion_separates_the_twist_about_the_axis_from_a_tilt_of_the_axis():
    # a prism turned -72 degrees about its own (body z) axis, then tipped 30 degrees about world x
    twist = np.linspace(0, -72, 30)
    tipped = np.linspace(0, 30, 10)
    q = [quat((0, 0, 1), a) for a in twist] + [qmul(quat((1, 0, 0), t), quat((0, 0, 1), -72)) for t in tipped]
    p = np.zeros((40, 3))
    p[30:, 2] = np.linspace(0, 0.024, 10)  # 2.4 cm up while it tips
    m = object_motion(np.array(q), p)
    assert m.twist == pytest.approx(-72.0, abs=1e-6)  # the tip adds no twist
    assert m.max_tilt == pytest.approx(30.0, abs=1e-6) and m.tilt_deg[29] == pytest.approx(0.0, abs=1e-6)
    assert m.max_displacement == pytest.approx(0.024)
    bounds = stage_bounds(np.array([0.5, 1.0]), frame_progress(40))
    assert m.turns(bounds) == pytest.approx([twist[19], -72.0 - twist[19]], abs=1e-6)


def test_object_motion_takes_a_joint_angle_for_a_jointed_object():
    angles = np.radians(np.linspace(170, 190, 5))
    angles = (angles + np.pi) % (2 * np.pi) - np.pi  # wraps past 180 degrees
    m = object_motion(np.tile([1.0, 0, 0, 0], (5, 1)), np.zeros((5, 3)), angles=angles)
    assert m.twist == pytest.approx(20.0) and m.max_tilt == 0.0


@pytest.mark.parametrize(
    "q, p, axis, match",
    [
        (np.ones((3, 4)), np.zeros((2, 3)), (0, 0, 1), "positions: 2 samples"),
        (np.ones((2, 4)), np.zeros((2, 3)), (0, 0, 0), "axis"),
        (np.full((2, 4), np.nan), np.zeros((2, 3)), (0, 0, 1), "not finite"),
    ],
)
def test_object_motion_refuses_arrays_that_do_not_fit(q, p, axis, match):
    with pytest.raises(ValueError, match=match):
        object_motion(q, p, axis)
