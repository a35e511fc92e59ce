"""The safety filter's guarantee as a property over configs, hand specs and command sequences.

For every :class:`SafetyConfig` and :class:`HandSpec` that validates, and any sequence of
targets (finite, NaN, infinite, huge, not numbers at all) at any clock times (equal ones and
ones going back included), each target the filter returns is finite, within the actuator
limits, and at most ``max_velocity * dt`` from the one before (no movement for dt <= 0); a
finger over the force ceiling never closes further; a refused command changes nothing.

Configs and specs are built through their pydantic models from raw values that include
non-finite and out-of-range ones: a raw config that does not validate must contain such a
value, and is then not used (that is the model's half of the guarantee).
"""

from __future__ import annotations

import math

import annotated_types
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel, ValidationError

from handio.errors import SafetyViolation
from handio.safety import SafetyConfig, SafetyFilter
from handio.spec import HandSpec, JointSpec, load_hand_spec
from handio.types import TactileReading

SHADOW = load_hand_spec()

FAST_EXAMPLES = 1_000
SLOW_EXAMPLES = 10_000

weird_float = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-300, 5e-324, 1e300, -1e300])


def field_bounds(model: type[BaseModel], name: str) -> tuple[float, float, bool, bool]:
    """(low, high, low_open, high_open) of a numeric field, read from the model itself.

    The strategies below draw from the bounds the model declares, so the property is about
    whatever the model accepts (were a bound missing, infinity would be drawn and caught).
    """
    low, high, low_open, high_open = -math.inf, math.inf, False, False
    for item in model.model_fields[name].metadata:
        if isinstance(item, annotated_types.Gt):
            low, low_open = float(item.gt), True
        elif isinstance(item, annotated_types.Ge):
            low = float(item.ge)
        elif isinstance(item, annotated_types.Lt):
            high, high_open = float(item.lt), True
        elif isinstance(item, annotated_types.Le):
            high = float(item.le)
    return low, high, low_open, high_open


def in_bounds(model: type[BaseModel], raw: dict[str, object]) -> bool:
    """Every float in ``raw`` is finite and within its field's declared bounds."""
    for key, value in raw.items():
        if not isinstance(value, float):
            continue
        low, high, low_open, high_open = field_bounds(model, key)
        if not math.isfinite(value) or not low <= value <= high:
            return False
        if (low_open and value == low) or (high_open and value == high):
            return False
    return True


@st.composite
def raw_number(draw: st.DrawFn, model: type[BaseModel], name: str) -> float:
    """Mostly within the field's bounds (its closed ends included), one time in eight a value
    the model must refuse."""
    low, high, low_open, high_open = field_bounds(model, name)
    pick = draw(st.integers(0, 7))
    if pick == 0:
        return draw(st.one_of(weird_float, st.floats()))
    if pick == 1:
        return draw(st.sampled_from([x for x, is_open in ((low, low_open), (high, high_open)) if not is_open] or [0.0]))
    return draw(
        st.floats(
            None if math.isinf(low) else low,
            None if math.isinf(high) else high,
            exclude_min=low_open and math.isfinite(low),
            exclude_max=high_open and math.isfinite(high),
        )
    )


@st.composite
def safety_configs(draw: st.DrawFn) -> SafetyConfig | None:
    """A config through the pydantic model; None where the raw values did not validate."""
    raw: dict[str, object] = {"limit_mode": draw(st.sampled_from(["clamp", "reject"]))}
    for name in ("max_velocity", "force_ceiling", "watchdog_timeout"):
        if draw(st.booleans()):
            raw[name] = draw(raw_number(SafetyConfig, name))
    if "max_velocity" not in raw and draw(st.booleans()):
        raw["max_velocity"] = None
    raw["watchdog_action"] = draw(st.sampled_from(["hold", "limp"]))
    try:
        config = SafetyConfig.model_validate(raw)
    except ValidationError:
        assert not in_bounds(SafetyConfig, raw), f"a config with every value in bounds was refused: {raw}"
        return None
    assert in_bounds(SafetyConfig, raw), f"a config with a non-finite or unbounded value validated: {raw}"
    return config


@st.composite
def hand_specs(draw: st.DrawFn) -> HandSpec | None:
    """The Shadow hand, or a small random hand (1 to 5 joints, maybe a coupled pair) through the
    model; None where the raw values did not validate."""
    if draw(st.integers(0, 3)) == 0:
        return SHADOW
    n = draw(st.integers(1, 5))
    joints = []
    for i in range(n):
        a, b = draw(raw_number(JointSpec, "lower")), draw(raw_number(JointSpec, "upper"))
        joints.append(
            {
                "name": f"J{i}",
                "finger": draw(st.sampled_from(["TH", "FF", "WR"])),
                "lower": min(a, b),
                "upper": max(a, b),
                "effort": 1.0,
                "max_velocity": draw(raw_number(JointSpec, "max_velocity")),
            }
        )
    coupled = n >= 2 and draw(st.booleans())
    groups = [["J0", "J1"]] + [[f"J{i}"] for i in range(2, n)] if coupled else [[f"J{i}"] for i in range(n)]
    actuators = [{"name": "A" + "".join(g), "joints": g, "closing": draw(st.sampled_from([-1, 0, 1]))} for g in groups]
    raw = {
        "name": "random",
        "side": "right",
        "prefix": "x_",
        "joints": joints,
        "actuators": actuators,
        "fingers": [{"name": "TH", "tip": "thdistal"}, {"name": "FF", "tip": "ffdistal"}, {"name": "WR", "tip": None}],
    }
    sound = all(in_bounds(JointSpec, j) and j["lower"] < j["upper"] for j in joints)
    try:
        spec = HandSpec.model_validate(raw)
    except ValidationError:
        assert not sound, f"a spec with every value in bounds was refused: {joints}"
        return None
    assert sound, f"a spec with a non-finite or unbounded value validated: {joints}"
    return spec


SPECIAL = np.array([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-300, 5e-324, 1e300, -1e300, 1e6, -1e6])
NOT_A_NUMBER = ["abc", 0.1 + 0.2j, True, None, b"1"]


def target_array(rng: np.random.Generator, spec: HandSpec, pattern: int) -> np.ndarray:
    """Targets from a mixture: near the limits, far beyond them, exactly on them, special values.

    Drawn with numpy from a seed hypothesis chooses: one draw per command instead of one per
    value keeps 10,000 scenarios within seconds.
    """
    n = spec.n_actuators
    lo, hi = spec.actuator_lower, spec.actuator_upper
    if pattern == 0:  # inside the limits
        return rng.uniform(lo, hi)
    if pattern == 1:  # exactly on a limit
        return np.where(rng.random(n) < 0.5, lo, hi)
    values = rng.uniform(-10.0, 10.0, n)
    special = rng.random(n) < (0.05 if pattern == 2 else 0.3)
    values[special] = rng.choice(SPECIAL, int(special.sum()))
    return values


@st.composite
def steps(draw: st.DrawFn, spec: HandSpec) -> tuple[object, float, dict[str, TactileReading] | None]:
    """One command: targets, the clock's advance (may be 0 or negative), tactile readings."""
    n = spec.n_actuators
    kind = draw(st.integers(0, 19))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    targets: object = target_array(rng, spec, kind % 4)
    if kind == 0:  # the wrong number of values
        targets = list(target_array(rng, spec, 2))[: int(rng.integers(0, n))] + [0.0] * int(rng.integers(0, 2)) * (
            n + 1
        )
    elif kind == 1:  # something that is not a real number among them
        values = list(target_array(rng, spec, 0))
        values[int(rng.integers(0, n))] = draw(st.sampled_from(NOT_A_NUMBER))
        targets = values
    dt = draw(st.sampled_from([0.0, 1e-300, 1e-9, 0.001, 0.01, 0.05, 0.2, -0.01, -1.0, 1e6, 1e300]))
    tactile = None
    if draw(st.integers(0, 3)) == 0:
        tactile = {
            finger: TactileReading(
                level=int(rng.integers(0, 6)),
                pressure=0.0,
                force=[None, float(rng.uniform(0.0, 30.0)), math.nan][int(rng.integers(0, 3))],
            )
            for finger in ("TH", "FF", "MF", "WR")
            if rng.random() < 0.5
        }
    return targets, dt, tactile


@st.composite
def scenarios(draw: st.DrawFn):
    config = draw(safety_configs())
    spec = draw(hand_specs())
    if spec is None:
        return None, SHADOW, None, 0.0, []  # refused by the model, as it had to be
    seed = None
    if draw(st.booleans()):
        seed = np.random.default_rng(draw(st.integers(0, 2**32 - 1))).uniform(-10.0, 10.0, spec.n_actuators)
    start = draw(st.sampled_from([0.0, 1.0, -5.0, 1e6, 1e9]))
    sequence = draw(st.lists(steps(spec), min_size=2, max_size=10))
    return config, spec, seed, start, sequence


def check_filter(config: SafetyConfig | None, spec: HandSpec, seed, start: float, sequence) -> None:
    if config is None:
        return  # refused by the model, as it had to be (checked in safety_configs)
    assert spec is not None
    safety = SafetyFilter(spec, config)
    lower, upper = spec.actuator_lower, spec.actuator_upper
    vmax = np.full(spec.n_actuators, config.max_velocity) if config.max_velocity else spec.actuator_max_velocity
    now = start
    if seed is not None:
        safety.seed(seed, now)
        assert np.all(np.isfinite(safety.last_targets))
    for targets, dt, tactile in sequence:
        now += dt
        previous = None if safety.last_targets is None else safety.last_targets.copy()
        previous_time = safety.last_time
        try:
            sent = safety.filter(targets, now, tactile)
        except SafetyViolation:
            _assert_refusal_was_due(targets, spec, config)
            assert (safety.last_targets is None) == (previous is None), "a refused command changed the state"
            if previous is not None:
                np.testing.assert_array_equal(safety.last_targets, previous)
            continue
        wanted = np.asarray(targets, dtype=float)
        assert np.all(np.isfinite(wanted)), "a non-finite target was accepted"
        assert sent.shape == (spec.n_actuators,)
        assert np.all(np.isfinite(sent)), f"non-finite output {sent}"
        assert np.all(sent >= lower) and np.all(sent <= upper), f"output {sent} outside [{lower}, {upper}]"
        if previous is None:
            continue
        assert previous_time is not None
        elapsed = now - previous_time
        if not elapsed > 0:
            np.testing.assert_array_equal(sent, previous, err_msg="moved although no time passed")
        else:
            allowed = vmax * elapsed
            moved = np.abs(sent - previous)
            assert np.all(moved <= allowed * (1 + 1e-9) + 1e-12), f"slew limit broken: moved {moved}, allowed {allowed}"
        for finger, reading in (tactile or {}).items():
            if not safety.dangerous(reading):
                continue
            idx = np.array(spec.finger_actuators(finger), dtype=int)
            if idx.size:
                closing = spec.actuator_closing[idx]
                assert np.all(closing * (sent[idx] - previous[idx]) <= 1e-12), f"{finger} closed past the ceiling"


def _assert_refusal_was_due(targets: object, spec: HandSpec, config: SafetyConfig) -> None:
    if isinstance(targets, np.ndarray) and targets.dtype.kind == "f" and targets.shape == (spec.n_actuators,):
        finite = bool(np.all(np.isfinite(targets)))
        outside = bool(np.any((targets < spec.actuator_lower) | (targets > spec.actuator_upper)))
        assert not finite or (config.limit_mode == "reject" and outside), f"refused a sound command {targets}"
    # Lists with a non-number or the wrong length must be refused: nothing more to check.


_SETTINGS = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large]}


@pytest.mark.slow
@settings(max_examples=FAST_EXAMPLES, **_SETTINGS)
@given(scenarios())
def test_filter_output_is_finite_within_limits_and_slew_limited(scenario):
    check_filter(*scenario)


@pytest.mark.slow
@settings(max_examples=SLOW_EXAMPLES, **_SETTINGS)
@given(scenarios())
def test_filter_guarantee_over_ten_thousand_configs_and_sequences(scenario):
    check_filter(*scenario)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from([1e-300, 5e-324, 1e-20, 1.0]), min_size=2, max_size=6))
def test_the_fastest_config_at_tiny_and_equal_time_steps_stays_finite(dts):
    # The old failure: max_velocity=inf (it validated), two commands at one clock time -> NaN.
    low, high, _, high_open = field_bounds(SafetyConfig, "max_velocity")
    fastest = math.nextafter(high, 0.0) if high_open else high
    try:
        config = SafetyConfig(max_velocity=fastest)
    except ValidationError:
        assert not math.isfinite(fastest)
        return
    safety = SafetyFilter(SHADOW, config)
    now = 0.0
    safety.seed(np.zeros(SHADOW.n_actuators), now)
    for dt in [0.0, *dts]:
        now += dt
        sent = safety.filter(SHADOW.actuator_upper + 1.0, now)
        assert np.all(np.isfinite(sent)), f"max_velocity={fastest}: sent {sent}"
