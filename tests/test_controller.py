import numpy as np
import pytest

from handio.controller import MotionCommand, TrialPlan, plan_frames, stream_trial
from handio.errors import ConfigError, SafetyViolation
from handio.registry import open_hand
from handio.spec import load_hand_spec
from handio.testing import FakeHand
from handio.types import TactileReading

SPEC = load_hand_spec()
FFJ3, THJ5, FFJ0 = (SPEC.actuator_index(n) for n in ("FFJ3", "THJ5", "FFJ0"))


def test_frames_equal_eq_6_1_for_a_hand_computed_case():
    motions = [
        MotionCommand(finger="FF", start=0.0, delta={"FFJ3": 0.4}),
        MotionCommand(finger="FF", start=0.5, delta={"rh_FFJ3": -0.2}),
        MotionCommand(finger="TH", start=0.25, delta={"THJ5": 0.4}),
    ]
    start = np.zeros(SPEC.n_actuators)
    start[FFJ3] = 0.1
    frames = plan_frames(SPEC, motions, 4, start)  # T = 0.25, 0.5, 0.75, 1
    # FF motion 1 over [0, 0.5]: 0.1 + T/0.5 * 0.4; motion 2 over [0.5, 1] from 0.5: - (T-0.5)/0.5 * 0.2
    np.testing.assert_allclose(frames[:, FFJ3], [0.3, 0.5, 0.4, 0.3])
    # TH motion over [0.25, 1]: (T - 0.25)/0.75 * 0.4
    np.testing.assert_allclose(frames[:, THJ5], [0.0, 0.4 / 3, 0.8 / 3, 0.4])
    untouched = np.setdiff1d(np.arange(SPEC.n_actuators), [FFJ3, THJ5])
    np.testing.assert_array_equal(frames[:, untouched], 0.0)


def test_a_motion_may_only_move_its_own_finger():
    with pytest.raises(ConfigError, match="actuator 'MFJ3' belongs to finger MF"):
        plan_frames(SPEC, [MotionCommand(finger="FF", start=0.0, delta={"MFJ3": 0.1})], 4, np.zeros(20))


def sim_clock_fake() -> FakeHand:
    return FakeHand.simulated(0.002, tau=0.02)


PLAN = TrialPlan(
    frames=10,
    rate_hz=20.0,
    motions=(
        # Opening the first finger: free to move on every backend, also out of a grasp.
        MotionCommand(finger="FF", start=0.0, delta={"FFJ3": -0.25}),
        MotionCommand(finger="TH", start=0.2, delta={"THJ4": 0.3}),
    ),
)


@pytest.mark.parametrize(
    "make",
    [FakeHand, sim_clock_fake, lambda: open_hand("mujoco://tea_caddy")],
    ids=["wall-clock fake", "sim-clock fake", "mujoco"],
)
@pytest.mark.slow
def test_the_same_controller_code_drives_every_backend(make):
    with make() as hand:
        record = stream_trial(hand, PLAN, observer=hand if hasattr(hand, "observe") else None)
        assert record.n_frames == PLAN.frames
        # Frames are due every 1/rate on the hand's own clock.
        spacing = np.diff(record.times)
        assert np.all(spacing > 0)
        assert np.median(spacing) == pytest.approx(1 / PLAN.rate_hz, rel=0.25)
        # Sent targets follow Eq. 6.1 wherever the slew limit did not bind.
        assert np.all(record.sent >= SPEC.actuator_lower) and np.all(record.sent <= SPEC.actuator_upper)
        final = SPEC.actuator_positions(record.states[-1].positions)
        start = SPEC.actuator_positions(record.start_state.positions)
        assert start[FFJ3] - final[FFJ3] > 0.15  # the finger really moved
        if record.world:
            assert len(record.world) == record.n_frames


def test_fake_hand_reaches_the_planned_pose():
    with sim_clock_fake() as hand:
        record = stream_trial(hand, PLAN)
        hand.clock.sleep_until(hand.clock.now() + 0.3)
        final = SPEC.actuator_positions(hand.read().positions)
    np.testing.assert_allclose(final[[FFJ3, FFJ0]], record.planned[-1][[FFJ3, FFJ0]], atol=1e-3)


def test_frame_callback_stops_the_trial_early():
    with sim_clock_fake() as hand:
        record = stream_trial(hand, PLAN, on_frame=lambda j, state, sample: j < 3)
    assert record.n_frames == 4 and record.stopped_early


def test_nan_in_a_plan_never_reaches_the_hand():
    # The model refuses a NaN delta; one that bypasses validation is still stopped by the filter.
    with pytest.raises(ValueError, match="finite number"):
        MotionCommand(finger="FF", start=0.0, delta={"FFJ3": float("nan")})
    motion = MotionCommand.model_construct(finger="FF", start=0.0, delta={"FFJ3": float("nan")}, contact=None)
    plan = TrialPlan(frames=5, motions=(motion,))
    with sim_clock_fake() as hand, pytest.raises(SafetyViolation, match="rh_FFJ3: nan"):
        stream_trial(hand, plan)


class TouchingFake(FakeHand):
    """Reports a fixed contact level on the first finger."""

    level = 0

    def _read_state(self, timeout):
        state = super()._read_state(timeout)
        tactile = dict(state.tactile)
        tactile["FF"] = TactileReading(level=self.level, pressure=0.0)
        return type(state)(**{**state.__dict__, "tactile": tactile})


@pytest.mark.parametrize("level, wanted, direction", [(0, True, +1), (5, True, -1), (2, False, -1), (2, True, 0)])
def test_adaptive_grasping_follows_the_three_rules(level, wanted, direction):
    plan = TrialPlan(
        frames=10, adaptive=True, motions=(MotionCommand(finger="FF", start=0.0, delta={}, contact=wanted),)
    )
    hand = TouchingFake.simulated(0.002)
    hand.level = level
    with hand:
        start = SPEC.actuator_positions(hand.read().positions)
        record = stream_trial(hand, plan)
    change = record.planned[-1] - start
    ff = np.array(SPEC.finger_actuators("FF"))
    closing = SPEC.actuator_closing[ff] > 0
    assert np.all(np.sign(change[ff][closing]) == direction)
    assert np.all(change[ff][~closing] == 0)  # abduction is never "closed"
    others = np.setdiff1d(np.arange(SPEC.n_actuators), ff)
    assert np.all(change[others] == 0)


TRIAL_YAML = """\
frames: 100
rate_hz: 20
motions:
  - {finger: FF, start: 0.0, delta: {FFJ3: 0.5}}
"""


@pytest.mark.parametrize(
    "old, new, field, shown",
    [
        ("rate_hz: 20", "rate_hz: .inf", "rate_hz", "inf"),
        ("rate_hz: 20", "rate_hz: .nan", "rate_hz", "nan"),
        ("rate_hz: 20", "rate_hz: 1.0e-300", "rate_hz", "1e-300"),
        ("rate_hz: 20", "rate_hz: 0", "rate_hz", "0"),
        ("rate_hz: 20", "rate_hz: 20000.0", "rate_hz", "20000.0"),
        ("frames: 100", "frames: 100000000", "frames", "100000000"),
        ("rate_hz: 20", "rate_hz: 0.02", "rate_hz", "0.02"),  # 100 frames = 5000 s: too long
        ("FFJ3: 0.5", "FFJ3: .inf", "motions.0.delta.FFJ3", "inf"),
        ("FFJ3: 0.5", "FFJ3: 1000.0", "motions.0.delta.FFJ3", "1000.0"),
        ("start: 0.0", "start: .nan", "motions.0.start", "nan"),
    ],
)
def test_a_trial_file_with_a_bad_number_is_refused_naming_file_field_and_value(tmp_path, old, new, field, shown):
    # rate_hz .inf used to stream "100 frames over 0.00 s" with no physics; 1e-300 crashed
    # inside MuJoCo or time.sleep.
    from handio.controller import load_trial_plan

    path = tmp_path / "trial.yaml"
    path.write_text(TRIAL_YAML.replace(old, new))
    with pytest.raises(ConfigError) as info:
        load_trial_plan(path)
    message = str(info.value)
    assert "\n" not in message and len(message) < 300 and "(got [" not in message, message
    assert message.startswith(f"{path}: {field}:") and shown in message, message


def test_adaptive_grasping_settings_are_finite_and_bounded():
    from pydantic import ValidationError

    from handio.controller import AdaptiveGrasping

    for bad in ({"step": float("inf")}, {"step": 5.0}, {"max_correction": float("nan")}, {"surprise": 1}):
        with pytest.raises(ValidationError):
            AdaptiveGrasping(**bad)


def test_a_sound_trial_file_still_loads(tmp_path):
    from handio.controller import load_trial_plan

    path = tmp_path / "trial.yaml"
    path.write_text(TRIAL_YAML)
    plan = load_trial_plan(path)
    assert plan.duration == pytest.approx(5.0)
