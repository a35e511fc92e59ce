import numpy as np
import pytest

from gist.action import IDLE, ActionGist, MetaMotion
from gist.params import GloveToRobotMap, build_parameter_space, channel_sign, select_motions
from handio.learning import load_glove_map, robot_joints
from handio.spec import load_hand_spec


def _m(finger, label, start, end, delta=(10.0, 10.0, 5.0, 5.0)):
    return MetaMotion(finger, label, start, end, start / 20, end / 20, delta)


def fig_6_8_gist() -> ActionGist:
    """The structure of the thesis's screw-cap gist (Fig. 6.8): TH 2, FF 2, MF 2, RF 3 motions."""
    motions = {
        "TH": (_m("TH", 6, 0, 29), _m("TH", 7, 30, 99, (20, 20, -8, -8))),
        "FF": (_m("FF", 6, 0, 29), _m("FF", 5, 30, 99)),
        "MF": (_m("MF", 5, 0, 34), _m("MF", 2, 35, 99, (-10, -10, -5, 5))),
        "RF": (_m("RF", 9, 0, 9), _m("RF", 5, 10, 39), _m("RF", 1, 40, 99, (-10, -10, 5, 5))),
        "LF": (_m("LF", 9, 0, 99, (0, 0, 0, 0)),),
    }
    return ActionGist(motions, 100)


@pytest.fixture(scope="module")
def joints():
    spec = load_hand_spec()
    start = (spec.actuator_lower + spec.actuator_upper) / 2
    return robot_joints(spec, start)


def _space(joints, gist=None, fingers=("TH", "FF", "MF", "RF"), ends=(0.4, 1.0)):
    gist = gist or fig_6_8_gist()
    motions = select_motions(gist, fingers, (0, 100))
    return build_parameter_space(motions, load_glove_map(), joints, (0, 100), ends)


def test_screw_cap_gist_gives_the_thesis_40_parameters(joints):
    gist = fig_6_8_gist()
    # RF's leading idle is dropped, so a middle idle is what keeps dummies: add one to RF
    motions = dict(gist.motions)
    motions["RF"] = (_m("RF", 5, 0, 39), _m("RF", 9, 40, 49, (0, 0, 0, 0)), _m("RF", 1, 50, 99))
    space = _space(joints, ActionGist(motions, 100))
    assert space.dim == 2 * 6 + 2 * 4 + 2 * 4 + 3 * 4 == 40
    idle = [i for i, m in enumerate(space.motions) if m.label == IDLE]
    dummies = (np.isin(space.motion_of, idle)) & ~space.is_time
    assert dummies.sum() == 3 and not space.searchable[dummies].any()
    assert np.all(space.x0[dummies] == 0) and np.all(space.gist_upper[dummies] == space.gist_lower[dummies])


def test_eq_6_2_counts_l_joint_per_finger(joints):
    m = load_glove_map()
    assert {f: m.l_joint(f) for f in m.fingers} == {"TH": 5, "FF": 3, "MF": 3, "RF": 3, "LF": 4}
    space = _space(joints, fingers=("TH", "FF", "MF", "RF", "LF"))
    # LF is idle from its first frame: a leading idle, dropped
    assert space.dim == 12 + 8 + 8 + 8


def test_bounds_follow_the_meta_motion_signs(joints):
    space = _space(joints)
    for d, name in enumerate(space.names):
        if space.is_time[d]:
            assert (space.gist_lower[d], space.gist_upper[d]) == (0.0, 1.0)
            continue
        m = space.motions[space.motion_of[d]]
        lo, up = space.gist_lower[d], space.gist_upper[d]
        assert lo <= space.x0[d] <= up
        if not space.searchable[d] or space.actuator[d] == "MFJ4":
            continue
        channel = {"J0": "v2", "J3": "v4", "J4": "v3", "J5": "v3", "J1": "v1", "J2": "v2"}[space.actuator[d][-2:]]
        if m.finger == "TH":
            channel = {"THJ5": "v3", "THJ4": "v4", "THJ3": "v4", "THJ2": "v2", "THJ1": "v1"}[space.actuator[d]]
        if channel_sign(m.label, channel) > 0:
            assert lo == 0.0 and up >= 0.0, name
        else:
            assert up == 0.0 and lo <= 0.0, name
        # the conventional bounds are two-sided and contain the one-sided ones
        assert space.conventional_lower[d] <= lo and space.conventional_upper[d] >= up
        assert space.conventional_lower[d] < 0 < space.conventional_upper[d], name


def test_closing_and_opening_labels(joints):
    space = _space(joints)
    i_closing = next(i for i, m in enumerate(space.motions) if (m.finger, m.label) == ("FF", 5))
    i_opening = next(i for i, m in enumerate(space.motions) if (m.finger, m.label) == ("RF", 1))
    ff0 = space.names.index(f"{i_closing}:FF5.FFJ0")
    rf0 = space.names.index(f"{i_opening}:RF1.RFJ0")
    assert space.gist_lower[ff0] == 0 and space.gist_upper[ff0] > 0
    assert space.gist_upper[rf0] == 0 and space.gist_lower[rf0] < 0


def test_stages_and_decoding(joints):
    space = _space(joints, ends=(0.32, 1.0))
    assert space.stage_dims().sum() == space.dim
    for i, m in enumerate(space.motions):
        assert np.all(space.stage[space.motion_of == i] == (0 if m.start / 100 < 0.32 else 1))
    x = space.x0.copy()
    first, second = [space.names.index(n) for n in space.names if n.endswith("FF6.start") or n.endswith("FF5.start")]
    x[first], x[second] = 0.8, 0.2  # out of gist order: decoding keeps the order
    ff = [m for m in space.decode(x) if m.finger == "FF"]
    assert [m.label for m in ff] == [6, 5] and ff[1].start >= ff[0].start
    with pytest.raises(ValueError, match="shape"):
        space.decode(x[:-1])


def test_encode_is_the_inverse_of_decode(joints):
    space = _space(joints, ends=(0.32, 1.0))
    rng = np.random.default_rng(3)
    x = rng.uniform(space.gist_lower, space.gist_upper)
    x[~space.searchable] = space.x0[~space.searchable]
    motions = space.decode(x)
    y = space.encode(motions)
    assert space.decode(y) == motions
    np.testing.assert_array_equal(space.encode(space.decode(y)), y)


def test_encode_reads_unnamed_actuators_as_no_change_and_names_bad_commands(joints):
    space = _space(joints)
    motions = space.decode(np.random.default_rng(4).uniform(space.gist_lower, space.gist_upper))
    th = next(i for i, m in enumerate(motions) if m.finger == "TH" and m.delta)
    joint, prefixed = [a for a, v in motions[th].delta.items() if v != 0.0][:2]
    del motions[th].delta[joint]
    del motions[th].delta[prefixed]
    motions[th].delta[f"rh_{prefixed}"] = 0.05  # the hand prefix is accepted
    x = space.encode(motions)
    tag = f"{th}:TH{space.motions[th].label}"
    unnamed = space.names.index(f"{tag}.{joint}")
    assert x[unnamed] == 0.0
    assert x[space.names.index(f"{tag}.{prefixed}")] == 0.05
    with pytest.raises(ValueError, match="1 commands"):
        space.encode(motions[:1])
    motions[th].delta["FFJ3"] = 0.1
    with pytest.raises(ValueError, match=r"motions\[\d+\]\.delta: \['FFJ3'\]"):
        space.encode(motions)
    swapped = [motions[1], motions[0], *motions[2:]]
    with pytest.raises(ValueError, match=r"motions\[0\]\.finger"):
        space.encode(swapped)


def test_map_errors_name_the_field():
    with pytest.raises(ValueError, match="FFJ0.channels"):
        GloveToRobotMap.from_dict({"counts_per_degree": 2.8, "fingers": {"FF": {"FFJ0": {"channels": ["v9"]}}}})
    with pytest.raises(ValueError, match="counts_per_degree"):
        GloveToRobotMap.from_dict({"counts_per_degree": -1, "fingers": {}})


def test_synthetic_screw_cap_gist_gives_40_parameters():
    # Fig. 6.8's structure up to the last check of Tab. 6.1 (the thumb and the first finger
    # complete 7 and 5): thumb 6-7, first 6-5, middle 5-2, ring 5-idle-1; the release after it
    # is not learned
    from handio.learning import most_popular_gist, setup_task

    setup = setup_task("cylinder_rotation", most_popular_gist("screw_cap"))
    assert setup.space.dim == 40
    assert [f"{m.finger}{m.label}" for m in setup.space.motions] == [
        "MF5",
        "TH6",
        "FF6",
        "RF5",
        "RF9",
        "RF1",
        "TH7",
        "MF2",
        "FF5",
    ]
    assert setup.evaluator.script.ends[-1] == 1.0 and setup.space.stage_dims().sum() == 40


def test_an_anchor_of_several_motions_ends_with_the_last_and_keeps_the_order():
    from gist.state import StateActionGist

    script = StateActionGist.from_dict(
        {
            "name": "t",
            "stages": [
                {"end": 0.5, "anchor": {"finger": "MF", "label": 2, "edge": "end"}},
                {"end": 1.0, "anchor": [{"finger": "TH", "label": 7}, {"finger": "FF", "label": 5}]},
            ],
        }
    )

    def ends(th7_end: int, ff5_end: int, mf2_end: int) -> list[float]:
        motions = {"TH": (_m("TH", 7, 0, th7_end),), "FF": (_m("FF", 5, 0, ff5_end),), "MF": (_m("MF", 2, 0, mf2_end),)}
        return script.resolve(ActionGist(motions, 100)).ends.tolist()

    assert ends(70, 79, 59) == pytest.approx([0.6, 0.8])  # the later of TH 7 and FF 5
    assert ends(70, 79, 84) == pytest.approx([0.85, 0.86])  # checked in order: a frame later


def test_rotation_samples_keep_pace_with_the_required_turn():
    from gist.state import Rotation, Signal, StateSamples

    crit = Rotation(sensor="m", signal="r", direction="either", min_angle_deg=90)

    def check(turn_deg: np.ndarray):
        t = np.linspace(0.1, 1, turn_deg.size)
        return crit.evaluate(StateSamples(t, t, {"r": Signal(np.radians(turn_deg), "m", "rotation")}), 0, t.size)

    steady = check(np.linspace(0, 90, 11) * 1.1)  # a steady turn that ends past 90
    early = check(np.minimum(np.arange(11) * 20.0, 60))  # quick, but stops at 60
    late = check(np.minimum(np.arange(11) * 20.0, 40))
    assert steady.passed and not early.passed and not late.passed
    assert 0 < late.fraction < early.fraction < 1
