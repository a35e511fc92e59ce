"""MujocoHand: grasp hold, drop, contact, determinism, limits, the name map, conformance."""

from __future__ import annotations

import numpy as np
import pytest

from backends.mujoco import MujocoHand
from handio.registry import open_hand
from handio.spec import load_hand_spec
from handio.testing import check_hand

FINGERS = ("TH", "FF", "MF", "RF", "LF")


def _hold(hand: MujocoHand, targets: np.ndarray, seconds: float, rate_hz: float = 20.0) -> None:
    """Stream constant targets as the controller would (the slew limit needs a stream)."""
    t = hand.clock.now()
    for _ in range(int(seconds * rate_hz)):
        t += 1.0 / rate_hz
        hand.clock.sleep_until(t)
        hand.command(targets)


def test_grasp_holds_cylinder_for_two_seconds() -> None:
    with MujocoHand("cylinder") as hand:
        start = hand.observe().object_position
        _hold(hand, hand.read().targets, 2.0)
        end = hand.observe().object_position
        assert np.linalg.norm(end - start) < 0.01, f"object moved {end - start} m"
        assert end[2] > 0.12


def test_open_hand_drops_cylinder_to_table() -> None:
    with MujocoHand("cylinder") as hand:
        _hold(hand, np.clip(np.zeros(20), hand.spec.actuator_lower, hand.spec.actuator_upper), 2.0)
        position = hand.observe().object_position
        assert position[2] < 0.06, f"cylinder centre at {position[2]:.3f} m, not on the table"


def test_contact_on_touching_fingers_only() -> None:
    with MujocoHand("cylinder") as hand:
        tactile = hand.read().tactile
        assert set(tactile) == set(FINGERS)
        assert all(tactile[f].level > 0 for f in FINGERS), tactile
        forces = hand.observe().contact_forces
        assert all(0.0 < forces[f] < 10.0 for f in FINGERS), forces
    with MujocoHand("screw_cap") as hand:
        # Open the little finger only: it loses contact, the others keep theirs.
        targets = hand.read().targets.copy()
        lf = [hand.spec.actuator_index(n) for n in ("rh_LFJ3", "rh_LFJ0", "rh_LFJ5")]
        targets[lf] = 0.0
        _hold(hand, targets, 1.5)
        tactile = hand.read().tactile
        assert tactile["LF"].level == 0 and tactile["LF"].pressure == 0.0
        assert tactile["TH"].level > 0 and tactile["FF"].level > 0


def test_deterministic_for_a_seed() -> None:
    def run(seed: int) -> np.ndarray:
        with MujocoHand("cylinder", seed=seed, joint_noise=0.01) as hand:
            _hold(hand, hand.read().targets, 0.5)
            return np.concatenate([hand.read().positions, hand.observe().object_position])

    a, b, c = run(3), run(3), run(4)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_joint_limits_equal_the_spec() -> None:
    spec = load_hand_spec("shadow_e_right")
    with MujocoHand("screw_cap") as hand:
        m = hand.model
        for i, name in enumerate(spec.joint_names):
            lo, hi = m.joint(name).range
            assert (lo, hi) == pytest.approx((spec.lower[i], spec.upper[i]), abs=1e-6), name
        for i, name in enumerate(spec.actuator_names):
            lo, hi = m.actuator(name).ctrlrange
            assert (lo, hi) == pytest.approx(
                (spec.actuator_lower[i], spec.actuator_upper[i]), abs=2e-4
            ), name


def test_screw_cap_reports_its_angle() -> None:
    with open_hand("mujoco://screw_cap?seed=1") as hand:
        sample = hand.observe()
        assert sample.object_angle is not None and abs(sample.object_angle) < 0.05
    with open_hand("mujoco://cylinder") as hand:
        assert hand.observe().object_angle is None


def test_gymnasium_robotics_model_through_name_map() -> None:
    pytest.importorskip("gymnasium_robotics")
    with MujocoHand(name_map="gymnasium_robotics_shadow") as hand:
        spec = hand.spec
        target = np.clip(np.full(spec.n_actuators, 0.4), spec.actuator_lower, spec.actuator_upper)
        target[spec.actuator_index("rh_FFJ0")] = 1.2
        _hold(hand, target, 1.0)
        q = hand.read().positions
        # Our FFJ3 is their FFJ2; our J0 = J1 + J2 reaches its target through the scale.
        assert q[spec.joint_index("rh_FFJ3")] == pytest.approx(0.4, abs=0.1)
        j0 = q[spec.joint_index("rh_FFJ1")] + q[spec.joint_index("rh_FFJ2")]
        assert j0 == pytest.approx(1.2, abs=0.2)
        assert np.isfinite(hand.observe().object_position).all()


def test_conformance_suite() -> None:
    check_hand(lambda: MujocoHand("screw_cap"))


def test_watchdog_limp_zeroes_the_servos() -> None:
    from handio.safety import SafetyConfig
    from handio.types import WatchdogState

    with MujocoHand("cylinder", safety=SafetyConfig(watchdog_action="limp")) as hand:
        _hold(hand, hand.read().targets, 0.2)
        hand.clock.sleep_until(hand.clock.now() + 1.0)
        assert hand.read().watchdog is WatchdogState.LIMP
        assert np.all(hand.model.actuator_gainprm[:, 0] == 0.0)
