import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handio.errors import ConfigError, SafetyViolation
from handio.safety import SafetyConfig, SafetyFilter
from handio.spec import load_hand_spec
from handio.types import TactileReading

SPEC = load_hand_spec()
N = SPEC.n_actuators

any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
target_arrays = st.lists(any_float, min_size=N, max_size=N).map(np.array)


def within_limits(values):
    return np.all(values >= SPEC.actuator_lower) and np.all(values <= SPEC.actuator_upper)


@settings(max_examples=300, deadline=None)
@given(st.lists(target_arrays, min_size=1, max_size=6), st.sampled_from(["clamp", "reject"]))
@pytest.mark.slow
def test_random_huge_and_nan_targets_never_leave_the_limits(sequence, mode):
    safety = SafetyFilter(SPEC, SafetyConfig(limit_mode=mode))
    for k, wanted in enumerate(sequence):
        try:
            sent = safety.filter(wanted, now=0.05 * k)
        except SafetyViolation:
            assert (not np.isfinite(wanted).all()) or (mode == "reject" and not within_limits(wanted))
            continue
        assert np.isfinite(wanted).all()
        assert within_limits(sent)


@settings(max_examples=200, deadline=None)
@given(target_arrays, st.floats(0.0, 0.2))
def test_slew_limit_bounds_every_step(wanted, dt):
    safety = SafetyFilter(SPEC)
    start = (SPEC.actuator_lower + SPEC.actuator_upper) / 2
    safety.seed(start, now=1.0)
    try:
        sent = safety.filter(wanted, now=1.0 + dt)
    except SafetyViolation:
        assert not np.isfinite(wanted).all()
        return
    assert np.all(np.abs(sent - start) <= SPEC.actuator_max_velocity * dt + 1e-12)
    assert within_limits(sent)


def test_clamp_is_the_default_and_reject_names_the_actuator():
    wanted = np.zeros(N)
    wanted[SPEC.actuator_index("FFJ3")] = 5.0
    sent = SafetyFilter(SPEC).filter(wanted, now=0.0)
    assert sent[SPEC.actuator_index("FFJ3")] == pytest.approx(SPEC.actuator_upper[SPEC.actuator_index("FFJ3")])
    with pytest.raises(SafetyViolation, match=r"rh_FFJ3: 5.0000 rad is outside"):
        SafetyFilter(SPEC, SafetyConfig(limit_mode="reject")).filter(wanted, now=0.0)


def test_nan_is_rejected_with_its_actuator():
    wanted = np.zeros(N)
    wanted[SPEC.actuator_index("THJ4")] = np.inf
    with pytest.raises(SafetyViolation, match="rh_THJ4: inf is not a finite number"):
        SafetyFilter(SPEC).filter(wanted, now=0.0)


def test_wrong_length_is_rejected():
    with pytest.raises(SafetyViolation, match="expected 20 values"):
        SafetyFilter(SPEC).filter(np.zeros(24), now=0.0)


def test_force_ceiling_lets_a_finger_open_but_not_close():
    safety = SafetyFilter(SPEC, SafetyConfig(force_ceiling=10.0))
    start = np.clip(np.full(N, 0.2), SPEC.actuator_lower, SPEC.actuator_upper)
    safety.seed(start, now=0.0)
    ff = np.array(SPEC.finger_actuators("FF"))
    mf = np.array(SPEC.finger_actuators("MF"))
    closer = start.copy()
    closer[ff] += 0.05
    closer[mf] += 0.05
    sent = safety.filter(closer, now=1.0, tactile={"FF": touch(force=12.0), "MF": touch(force=3.0)})
    closing = SPEC.actuator_closing
    # FF (over the ceiling): closing joints stay; its abduction (closing 0) may still move.
    np.testing.assert_allclose(sent[ff][closing[ff] > 0], start[ff][closing[ff] > 0])
    np.testing.assert_allclose(sent[ff][closing[ff] == 0], closer[ff][closing[ff] == 0])
    np.testing.assert_allclose(sent[mf], closer[mf])  # MF under the ceiling: free
    opener = start.copy()
    opener[ff] -= 0.05
    sent = safety.filter(opener, now=2.0, tactile={"FF": touch(force=12.0)})
    np.testing.assert_allclose(sent[ff], opener[ff])


def touch(force=None, level=3, pressure=0.0):
    return TactileReading(level=level, pressure=pressure, force=force)


def test_without_a_force_the_ceiling_uses_level_5_not_raw_pressure():
    safety = SafetyFilter(SPEC)
    # A BioTac reports pressure in raw counts: a large count is not a force above 10 N.
    assert not safety.dangerous(touch(level=3, pressure=500.0))
    assert safety.dangerous(touch(level=5, pressure=500.0))
    assert safety.dangerous(touch(force=10.5, level=4))
    assert not safety.dangerous(touch(force=9.5, level=5))


def test_watchdog_arms_only_after_a_command():
    safety = SafetyFilter(SPEC, SafetyConfig(watchdog_timeout=0.1))
    safety.seed(np.zeros(N), now=0.0)
    assert not safety.watchdog_expired(10.0)
    safety.filter(np.zeros(N), now=10.0)
    assert not safety.watchdog_expired(10.1)
    assert safety.watchdog_expired(10.11)


@pytest.mark.parametrize(
    "field, value",
    [
        ("max_velocity", float("inf")),
        ("max_velocity", float("nan")),
        ("max_velocity", 0.0),
        ("max_velocity", 1e300),
        ("force_ceiling", float("inf")),
        ("force_ceiling", float("nan")),
        ("force_ceiling", -1.0),
        ("watchdog_timeout", float("inf")),
        ("watchdog_timeout", float("nan")),
        ("watchdog_timeout", 1e-300),
        ("watchdog_timeout", 0.0),
    ],
)
def test_safety_config_refuses_non_finite_and_absurd_numbers(field, value):
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match=field):
        SafetyConfig(**{field: value})


def test_two_commands_at_the_same_time_do_not_move_and_are_never_nan():
    # SafetyConfig(max_velocity=inf) with two commands at one clock time sent NaN (inf * 0).
    from pydantic import ValidationError

    for vmax in (float("inf"), 1e300, 1e4):
        try:
            config = SafetyConfig(max_velocity=vmax)
        except ValidationError:
            continue  # refused at the door: fine
        safety = SafetyFilter(SPEC, config)
        start = (SPEC.actuator_lower + SPEC.actuator_upper) / 2
        safety.seed(start, now=1.0)
        sent = safety.filter(SPEC.actuator_upper, now=1.0)
        np.testing.assert_array_equal(sent, start, err_msg=f"max_velocity={vmax}")
        sent = safety.filter(SPEC.actuator_upper, now=0.5)  # a clock that went back: no move either
        np.testing.assert_array_equal(sent, start, err_msg=f"max_velocity={vmax}")


def test_a_nan_position_or_time_is_never_the_base_of_a_command():
    safety = SafetyFilter(SPEC)
    positions = np.zeros(N)
    positions[3] = np.nan
    with pytest.raises(SafetyViolation, match=f"position {SPEC.actuator_names[3]}: nan"):
        safety.seed(positions, now=0.0)
    with pytest.raises(SafetyViolation, match="clock time nan"):
        safety.seed(np.zeros(N), now=float("nan"))
    safety.seed(np.zeros(N), now=0.0)
    with pytest.raises(SafetyViolation, match="clock time inf"):
        safety.filter(np.zeros(N), now=float("inf"))


def test_a_nan_force_counts_as_dangerous():
    assert SafetyFilter(SPEC).dangerous(touch(force=float("nan"), level=0))


def command_hand():
    from handio.testing import FakeHand

    return FakeHand.simulated()


@pytest.mark.parametrize(
    "targets, error, text",
    [
        ("abc", SafetyViolation, "'abc'"),
        (["abc"] * N, SafetyViolation, "rh_WRJ2: 'abc' is a str"),
        ([0.1 + 0.5j] * N, SafetyViolation, r"rh_WRJ2: \(0.1\+0.5j\) is a complex"),
        (np.full(N, 0.1 + 0j), SafetyViolation, r"rh_WRJ2: \(0.1\+0j\) is a complex"),
        ([True] * N, SafetyViolation, "rh_WRJ2: True is a bool"),
        ([None] * N, SafetyViolation, "rh_WRJ2: None is a NoneType"),
        ([[0.0, 1.0], [0.0]], SafetyViolation, "not a flat sequence"),
        (np.zeros(N + 1), SafetyViolation, "expected 20 values"),
        (0.5, SafetyViolation, r"expected 20 values in actuator order, got 0.5"),
        ({1: 0.5}, ConfigError, "key 1 is not an actuator name"),
        ({"rh_FFJ3": "abc"}, SafetyViolation, "rh_FFJ3: 'abc' is a str"),
        ({"rh_FFJ3": 0.2 + 1j}, SafetyViolation, r"rh_FFJ3: \(0.2\+1j\) is a complex"),
        ({"rh_FFJ3": float("nan")}, SafetyViolation, "rh_FFJ3: nan is not a finite number"),
        ({"FFJ9": 0.1}, ConfigError, "'FFJ9' is not on hand"),
    ],
)
@pytest.mark.slow
def test_command_refuses_what_is_not_a_real_target_naming_the_value(targets, error, text):
    # command("abc") raised a bare ValueError, {1: 0.5} an AttributeError, and a complex
    # target was cast with its imaginary part dropped.
    with command_hand() as hand:
        hand.command(np.zeros(N))
        before = hand.read().targets
        with pytest.raises(error, match=text):
            hand.command(targets)
        np.testing.assert_array_equal(hand.read().targets, before)


def test_command_still_takes_lists_ints_and_numpy_scalars():
    with command_hand() as hand:
        hand.command([0] * N)
        hand.clock.sleep_until(hand.clock.now() + 0.1)
        hand.command({"FFJ3": np.float32(0.01), "rh_THJ4": 0})
        assert hand.read().targets[SPEC.actuator_index("FFJ3")] > 0
