import math

import numpy as np
import pytest

from handio.errors import ConfigError
from handio.spec import HandSpec, load_hand_spec

# Shadow's joint ranges (sr_description URDF, the hand's user guide), degrees.
SHADOW_LIMITS_DEG = {
    "WRJ2": (-30, 10),
    "WRJ1": (-40, 28),
    "FFJ4": (-20, 20),
    "FFJ3": (-15, 90),
    "FFJ2": (0, 90),
    "FFJ1": (0, 90),
    "LFJ5": (0, 45),
    "THJ5": (-60, 60),
    "THJ4": (0, 70),
    "THJ3": (-12, 12),
    "THJ2": (-40, 40),
    "THJ1": (-15, 90),
}


@pytest.fixture(scope="module")
def spec() -> HandSpec:
    return load_hand_spec()


def test_shadow_e_has_24_joints_20_actuators_in_menagerie_order(spec):
    assert spec.n_joints == 24 and spec.n_actuators == 20
    assert spec.joint_names[0] == "rh_WRJ2" and spec.joint_names[-1] == "rh_THJ1"
    assert spec.joint_names[2:6] == ("rh_FFJ4", "rh_FFJ3", "rh_FFJ2", "rh_FFJ1")
    assert spec.actuator_names[:7] == (
        "rh_WRJ2",
        "rh_WRJ1",
        "rh_THJ5",
        "rh_THJ4",
        "rh_THJ3",
        "rh_THJ2",
        "rh_THJ1",
    )
    assert spec.finger_names == ("TH", "FF", "MF", "RF", "LF")


@pytest.mark.parametrize("joint", sorted(SHADOW_LIMITS_DEG))
def test_joint_limits_are_shadows(spec, joint):
    lo, hi = SHADOW_LIMITS_DEG[joint]
    i = spec.joint_index(joint)
    assert math.degrees(spec.lower[i]) == pytest.approx(lo, abs=0.01)
    assert math.degrees(spec.upper[i]) == pytest.approx(hi, abs=0.01)


def test_coupled_j0_spans_zero_to_pi_and_sums_j1_j2(spec):
    for finger in ("FF", "MF", "RF", "LF"):
        a = spec.actuator_index(f"{finger}J0")
        assert spec.actuator_lower[a] == 0.0
        assert spec.actuator_upper[a] == pytest.approx(math.pi, abs=1e-3)
    q = np.zeros(spec.n_joints)
    q[spec.joint_index("FFJ1")], q[spec.joint_index("FFJ2")] = 0.3, 0.5
    assert spec.actuator_positions(q)[spec.actuator_index("rh_FFJ0")] == pytest.approx(0.8)


def test_finger_actuators_follow_l_joint(spec):
    # Thesis Eq. 6.2: L_joint = {TH 5, FF 3, MF 3, RF 3, LF 4}.
    counts = {f: len(spec.finger_actuators(f)) for f in spec.finger_names}
    assert counts == {"TH": 5, "FF": 3, "MF": 3, "RF": 3, "LF": 4}


def test_left_hand_is_the_mirror(spec):
    left = load_hand_spec("shadow_e_left")
    assert left.side == "left" and left.joint_names[0] == "lh_WRJ2"
    np.testing.assert_array_equal(left.lower, spec.lower)
    np.testing.assert_array_equal(left.upper, spec.upper)


def test_spec_arrays_are_read_only(spec):
    with pytest.raises(ValueError):
        spec.lower[0] = 1.0


def test_unknown_names_are_reported_with_the_known_ones(spec):
    with pytest.raises(ConfigError, match="rh_FFJ9.*known"):
        spec.actuator_index("rh_FFJ9")


def test_bad_spec_file_names_the_field_and_value(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: x\nside: right\nprefix: rh_\n"
        "joints:\n  - {name: J, finger: FF, lower: 0.5, upper: 0.1, effort: 1, max_velocity: 1}\n"
        "actuators:\n  - {name: J, joints: [J], closing: 1}\nfingers: []\n"
    )
    with pytest.raises(ConfigError, match="lower limit 0.5 must be below upper 0.1"):
        load_hand_spec(bad)
    bad.write_text(bad.read_text().replace("side: right", "side: up"))
    with pytest.raises(ConfigError, match=r"side.*'up'"):
        load_hand_spec(bad)
    bad.write_text("name: x\nside: right\nprefix: rh_\njoints: []\nactuators: []\nfingers: []\ncolour: red\n")
    with pytest.raises(ConfigError, match="colour"):
        load_hand_spec(bad)


def test_missing_spec_is_a_config_error():
    with pytest.raises(ConfigError, match="not found"):
        load_hand_spec("no_such_hand")


ONE_JOINT = (
    "name: x\nside: right\nprefix: rh_\n"
    "joints:\n  - {name: J, finger: FF, lower: 0.0, upper: 1.5, effort: 2, max_velocity: 2.0}\n"
    "actuators:\n  - {name: J, joints: [J], closing: 1}\nfingers: [{name: FF, tip: ffdistal}]\n"
)


@pytest.mark.parametrize(
    "old, new, field, shown",
    [
        ("max_velocity: 2.0", "max_velocity: .inf", "joints.0.max_velocity", "inf"),
        ("max_velocity: 2.0", "max_velocity: .nan", "joints.0.max_velocity", "nan"),
        ("max_velocity: 2.0", "max_velocity: 0", "joints.0.max_velocity", "0"),
        ("max_velocity: 2.0", "max_velocity: 1000000.0", "joints.0.max_velocity", "1000000.0"),
        ("lower: 0.0, upper: 1.5", "lower: -.inf, upper: .inf", "joints.0.lower", "-inf"),
        ("upper: 1.5", "upper: .inf", "joints.0.upper", "inf"),
        ("upper: 1.5", "upper: 90.0", "joints.0.upper", "90.0"),  # degrees by mistake
        ("effort: 2", "effort: .nan", "joints.0.effort", "nan"),
        ("effort: 2", "effort: -1", "joints.0.effort", "-1"),
    ],
)
def test_a_spec_with_a_non_finite_or_absurd_number_is_refused_at_load(tmp_path, old, new, field, shown):
    # max_velocity .inf (or infinite limits) used to load, and the filter then sent NaN to
    # every actuator.
    path = tmp_path / "hand.yaml"
    path.write_text(ONE_JOINT.replace(old, new))
    with pytest.raises(ConfigError) as info:
        load_hand_spec(path)
    message = str(info.value)
    assert "\n" not in message and len(message) < 300 and "(got [" not in message, message
    assert message.startswith(f"{path}: {field}:") and f"(got {shown})" in message, message


def test_the_one_joint_spec_used_above_loads(tmp_path):
    path = tmp_path / "hand.yaml"
    path.write_text(ONE_JOINT)
    assert load_hand_spec(path).actuator_max_velocity.tolist() == [2.0]
