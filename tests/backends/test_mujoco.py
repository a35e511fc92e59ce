"""MujocoHand: grasp, drop, contact, determinism, limits, variants, name map, conformance."""

from __future__ import annotations

import numpy as np
import pytest

from backends.mujoco import SCENES, MujocoHand
from backends.mujoco.hand import GAP_RANGE
from handio.errors import ConfigError
from handio.registry import open_hand
from handio.spec import load_hand_spec
from handio.testing import check_hand

FINGERS = ("TH", "FF", "MF", "RF", "LF")
FREE_SCENES = ("cylinder", "thin_cylinder", "star_prism", "tea_caddy")


def _hold(hand: MujocoHand, targets: np.ndarray, seconds: float, rate_hz: float = 20.0) -> None:
    """Stream constant targets as the controller would (the slew limit needs a stream)."""
    t = hand.clock.now()
    for _ in range(int(seconds * rate_hz)):
        t += 1.0 / rate_hz
        hand.clock.sleep_until(t)
        hand.command(targets)


@pytest.mark.parametrize("scene", FREE_SCENES)
@pytest.mark.slow
def test_grasp_holds_object_for_two_seconds(scene: str) -> None:
    with MujocoHand(scene) as hand:
        start = hand.observe().object_position
        _hold(hand, hand.read().targets, 2.0)
        end = hand.observe().object_position
        assert np.linalg.norm(end - start) < 0.01, f"{scene}: object moved {end - start} m"


ON_STAND = ("cylinder", "thin_cylinder")


@pytest.mark.parametrize("scene", [s for s in FREE_SCENES if s not in ON_STAND])
def test_open_hand_drops_object_to_table(scene: str) -> None:
    with MujocoHand(scene) as hand:
        start = hand.observe().object_position
        _hold(hand, np.clip(np.zeros(20), hand.spec.actuator_lower, hand.spec.actuator_upper), 2.0)
        end = hand.observe().object_position
        # every object's centre is at least 8 cm above the table in the grasp, at most 6.5 cm
        # above it when it rests there
        assert end[2] < 0.066 and start[2] - end[2] > 0.05, f"{scene}: centre {start} -> {end} m"


@pytest.mark.parametrize("scene", ON_STAND)
def test_open_hand_leaves_the_rod_on_its_stand(scene: str) -> None:
    # the cylinder scenes' rod lies on a stand (its weight is the stand's, not the grasp's)
    with MujocoHand(scene) as hand:
        start = hand.observe().object_position
        _hold(hand, np.clip(np.zeros(20), hand.spec.actuator_lower, hand.spec.actuator_upper), 2.0)
        end = hand.observe().object_position
        assert abs(end[2] - start[2]) < 0.003 and np.linalg.norm(end - start) < 0.03, f"{start} -> {end} m"


# the fingers each scene's grasp keyframe touches with (the cylinder tasks leave LF out, open)
KEYFRAME_FINGERS = {"cylinder": ("TH", "FF", "MF", "RF"), "thin_cylinder": ("TH", "FF", "MF", "RF")}


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_grasp_keyframe_touches_with_every_fingertip(scene: str) -> None:
    with MujocoHand(scene) as hand:
        forces = hand.observe().contact_forces
        assert all(0.05 < forces[f] < 10.0 for f in KEYFRAME_FINGERS.get(scene, FINGERS)), forces


def test_contact_on_touching_fingers_only() -> None:
    with MujocoHand("cylinder") as hand:
        # TH/FF/MF/RF on the rod, LF open
        tactile = hand.read().tactile
        assert set(tactile) == set(FINGERS)
        assert all(tactile[f].level > 0 for f in KEYFRAME_FINGERS["cylinder"]), tactile
        assert tactile["LF"].level == 0, tactile
        forces = hand.observe().contact_forces
        assert all(0.0 < forces[f] < 10.0 for f in KEYFRAME_FINGERS["cylinder"]), forces
        assert forces.get("LF", 0.0) == 0.0, forces
    with MujocoHand("screw_cap") as hand:
        # Open the little finger only: it loses contact, the others keep theirs.
        targets = hand.read().targets.copy()
        lf = [hand.spec.actuator_index(n) for n in ("rh_LFJ3", "rh_LFJ0", "rh_LFJ5")]
        targets[lf] = 0.0
        _hold(hand, targets, 1.5)
        tactile = hand.read().tactile
        assert tactile["LF"].level == 0 and tactile["LF"].pressure == 0.0
        assert tactile["TH"].level > 0 and tactile["FF"].level > 0


def test_fingertip_gaps_grow_as_a_finger_opens() -> None:
    with MujocoHand("screw_cap") as hand:
        sample = hand.observe()
        # touching tips overlap the cap a little (MuJoCo's soft contacts): a signed gap <= 0
        assert all(sample.fingertip_gaps[f] <= 0.0 for f in FINGERS if sample.contact_forces[f] > 0), sample
        targets = hand.read().targets.copy()
        lf = [hand.spec.actuator_index(n) for n in ("rh_LFJ3", "rh_LFJ0", "rh_LFJ5")]
        targets[lf] = 0.0
        _hold(hand, targets, 0.1)  # the slew limit: the tip leaves the cap after about 0.1 s
        gaps = []
        for _ in range(3):
            _hold(hand, targets, 0.05)
            gaps.append(hand.observe().fingertip_gaps["LF"])
        assert 0.0 < gaps[0] < gaps[1] < gaps[2] < GAP_RANGE, gaps
    with MujocoHand("cylinder") as hand:  # the open little finger, beyond the measured range
        assert hand.observe().fingertip_gaps["LF"] == GAP_RANGE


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
            assert (lo, hi) == pytest.approx((spec.actuator_lower[i], spec.actuator_upper[i]), abs=2e-4), name


def test_screw_cap_reports_its_angle() -> None:
    with open_hand("mujoco://screw_cap?seed=1") as hand:
        sample = hand.observe()
        assert sample.object_angle is not None and abs(sample.object_angle) < 0.05
    with open_hand("mujoco://cylinder") as hand:
        assert hand.observe().object_angle is None


@pytest.mark.slow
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


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.slow
def test_conformance_suite(scene: str) -> None:
    check_hand(lambda: MujocoHand(scene))


@pytest.mark.slow
def test_variant_changes_object_size_mass_and_friction() -> None:
    with (
        MujocoHand("cylinder") as base,
        open_hand("mujoco://cylinder?friction=0.6&object_scale=1.1") as variant,
    ):
        assert isinstance(variant, MujocoHand)
        b, v = base.model, variant.model
        assert v.geom("object_geom").size[:2] == pytest.approx(1.1 * b.geom("object_geom").size[:2])
        assert v.geom("object_geom").friction[0] == pytest.approx(0.6)
        assert b.geom("object_geom").friction[0] == pytest.approx(1.0)
        body = "object"
        assert v.body(body).mass[0] == pytest.approx(1.1**3 * b.body(body).mass[0])
        assert v.body(body).inertia == pytest.approx(1.1**5 * b.body(body).inertia)
        # object geoms outrank the fingertips, so the contacts use the variant's coefficient
        assert v.geom("object_geom").priority > v.geom("rh_thtip_geom").priority
    with MujocoHand("screw_cap", friction=0.5) as cap:
        assert all(cap.model.pair_friction[:, :2].ravel() == 0.5)
    with MujocoHand("star_prism", object_scale=1.2) as star, MujocoHand("star_prism") as ref:
        arm, ref_arm = star.model.geom("object_arm0"), ref.model.geom("object_arm0")
        assert arm.pos == pytest.approx(1.2 * ref_arm.pos)


def test_variant_rejects_bad_values() -> None:
    with pytest.raises(ConfigError, match="object_scale"):
        MujocoHand("cylinder", object_scale=0.0)
    with pytest.raises(ConfigError, match="friction"):
        open_hand("mujoco://cylinder?friction=-1")
    with pytest.raises(ConfigError, match="friction"):
        open_hand("mujoco://cylinder?friction=high")


def test_watchdog_limp_zeroes_the_servos() -> None:
    from handio.safety import SafetyConfig
    from handio.types import WatchdogState

    with MujocoHand("cylinder", safety=SafetyConfig(watchdog_action="limp")) as hand:
        _hold(hand, hand.read().targets, 0.2)
        hand.clock.sleep_until(hand.clock.now() + 1.0)
        assert hand.read().watchdog is WatchdogState.LIMP
        assert np.all(hand.model.actuator_gainprm[:, 0] == 0.0)


def test_watchdog_acts_at_the_step_a_per_step_poll_would() -> None:
    # The clock hands MuJoCo many steps per call; going limp must still happen on the first
    # step past the timeout, so one long sleep equals a sleep per step, bit for bit.
    from handio.safety import SafetyConfig
    from handio.types import WatchdogState

    def run(per_step: bool) -> np.ndarray:
        with MujocoHand("cylinder", safety=SafetyConfig(watchdog_action="limp")) as hand:
            hand.command(hand.read().targets)
            end = hand.clock.now() + 0.5 + 0.1
            if per_step:  # the reference: a read (which polls the watchdog) after every step
                while hand.clock.now() < end - hand.clock.timestep / 2:
                    hand.clock.sleep_until(hand.clock.now() + hand.clock.timestep)
                    hand.read()
            else:
                hand.clock.sleep_until(end)
            assert hand.read().watchdog is WatchdogState.LIMP
            return hand.data.qpos.copy()

    assert np.array_equal(run(per_step=True), run(per_step=False))


def test_demo_trial_turns_the_cap_under_control() -> None:
    from handio.config import config_path
    from handio.controller import load_trial_plan, stream_trial

    plan = load_trial_plan(config_path("trials", "screw_cap_turn.yaml"))
    # the fingers' last motion starts where they stop moving
    stop = max(m.start for m in plan.motions)
    with MujocoHand("screw_cap") as hand:
        record = stream_trial(hand, plan, observer=hand)
        angles = np.degrees([w.object_angle for w in record.world])
        forces = np.array([[w.contact_forces[f] for f in FINGERS] for w in record.world])
        at_stop = angles[round(stop * plan.frames) - 1]
        _hold(hand, hand.read().targets, 1.0)
        after = np.degrees(hand.observe().object_angle)
    assert angles[-1] >= 45.0, f"cap turned {angles[-1]:.1f} deg"
    assert abs(angles[-1] - at_stop) < 3.0, f"{at_stop:.1f} deg at the stop, {angles[-1]:.1f} at the end"
    assert abs(after - angles[-1]) < 1.0, f"cap went on turning to {after:.1f} deg"
    assert forces.max() < 10.0, f"peak fingertip forces {forces.max(axis=0)} N"
    touching = (forces > 0.05).mean(axis=0)
    assert np.all(touching >= 0.85), dict(zip(FINGERS, touching.round(2), strict=True))


def test_a_misspelt_url_option_is_refused_not_ignored() -> None:
    # mujoco://cylinder?frcition=0.6 used to run the default scene with its own friction.
    with pytest.raises(ConfigError, match=r"unknown option\(s\) \['frcition'\]; did you mean 'friction'\?"):
        open_hand("mujoco://cylinder?frcition=0.6")


@pytest.mark.parametrize(
    "kwargs, option",
    [
        ({"friction": float("inf")}, "friction"),
        ({"object_scale": float("nan")}, "object_scale"),
        ({"object_scale": 1e9}, "object_scale"),
        ({"seed": -1}, "seed"),
        ({"joint_noise": float("inf")}, "joint_noise"),
    ],
)
def test_constructor_options_meet_the_url_bounds(kwargs: dict, option: str) -> None:
    with pytest.raises(ConfigError, match=rf"^MujocoHand: option {option}="):
        MujocoHand("cylinder", **kwargs)
