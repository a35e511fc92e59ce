"""What moves behind the emulated firmware (:class:`Plant`: a first-order lag or a MuJoCo hand),
and the motor firmware's demand interpolation (:class:`DemandRamp`).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from handio.safety import SafetyConfig
from handio.spec import HandSpec, load_hand_spec


class Plant(Protocol):
    """What moves behind the firmware: advanced to a time with per-actuator goals."""

    def advance(self, now: float, goals: np.ndarray, enabled: np.ndarray) -> None:
        """Move to time ``now`` (s) towards ``goals`` (rad, actuator order); disabled actuators
        are off.
        """
        ...

    def positions(self) -> np.ndarray:
        """Joint angles, rad, spec order."""
        ...

    def efforts(self) -> np.ndarray:
        """Actuator efforts, raw motor units (int16 range), actuator order."""
        ...

    def tip_forces(self) -> dict[str, float]:
        """Normal contact force per fingertip, N."""
        ...


class FirstOrderPlant:
    """Joints follow their goals with a first-order lag; an actuator that is off stays put.

    Args:
        spec: the hand.
        tau: time constant, s.
        start: initial joint angles, rad (default: zero clipped into the limits).
    """

    def __init__(self, spec: HandSpec, tau: float = 0.05, start: np.ndarray | None = None) -> None:
        self.spec = spec
        self.tau = tau
        self._q = np.clip(
            np.zeros(spec.n_joints) if start is None else np.asarray(start, float), spec.lower, spec.upper
        )
        self._t: float | None = None
        self._effort = np.zeros(spec.n_actuators)
        self._actuator_of = np.zeros(spec.n_joints, dtype=int)
        for a, act in enumerate(spec.actuators):
            for j in act.joints:
                self._actuator_of[spec.joint_index(j)] = a
        self._share = np.bincount(self._actuator_of, minlength=spec.n_actuators)[self._actuator_of]

    def advance(self, now: float, goals: np.ndarray, enabled: np.ndarray) -> None:
        """Integrate exactly over ``now - last`` (the lag is linear, so no step-size error)."""
        dt = 0.0 if self._t is None else max(now - self._t, 0.0)
        self._t = now
        alpha = 1.0 - np.exp(-dt / self.tau) if dt > 0 else 0.0
        goal = np.clip(goals[self._actuator_of] / self._share, self.spec.lower, self.spec.upper)
        on = enabled[self._actuator_of]
        error = np.where(on, goal - self._q, 0.0)
        self._effort = np.clip(2000.0 * np.bincount(self._actuator_of, error, self.spec.n_actuators), -32768, 32767)
        self._q += alpha * error

    def positions(self) -> np.ndarray:
        """Joint angles, rad."""
        return self._q.copy()

    def efforts(self) -> np.ndarray:
        """Proportional to the tracking error: a stand-in for the strain-gauge torque."""
        return self._effort.copy()

    def tip_forces(self) -> dict[str, float]:
        """No world: nothing to touch."""
        return {}


class MujocoPlant:
    """A MuJoCo hand behind the firmware (``backends.mujoco.MujocoHand``), stepped to the hand's
    clock.

    An actuator that is off is commanded to hold where it is (MuJoCo's position servos cannot be
    switched off one by one through the HandInterface), which differs from a real motor that goes
    slack; the flags and the watchdog behave as on the real hand.

    Args:
        scene: MuJoCo scene (``cylinder``, ``screw_cap``, ...).
        spec: the hand.
        seed: the scene's reset seed.
    """

    def __init__(self, scene: str = "cylinder", spec: HandSpec | None = None, seed: int = 0) -> None:
        from backends.mujoco import MujocoHand  # heavy, and only this plant needs it

        self.spec = spec or load_hand_spec()
        # The firmware's own checks stand in front: the inner filter must not slew-limit or
        # time out a second time.
        self.hand = MujocoHand(
            scene, seed=seed, spec=self.spec, safety=SafetyConfig(max_velocity=1e3, watchdog_timeout=1e9)
        )
        self._t0: float | None = None
        self._state = self.hand.read()

    def advance(self, now: float, goals: np.ndarray, enabled: np.ndarray) -> None:
        """Command the goals (or hold, for actuators that are off) and step to ``now``."""
        if self._t0 is None:
            self._t0 = now
        hold = self.spec.actuator_positions(self._state.positions)
        self.hand.command(np.where(enabled, goals, hold))
        self.hand.clock.sleep_until(now - self._t0)
        self._state = self.hand.read()

    def positions(self) -> np.ndarray:
        """Joint angles, rad."""
        return self._state.positions.copy()

    def efforts(self) -> np.ndarray:
        """Actuator forces (N m, from MuJoCo) x 1000, as raw int16-range units."""
        per_joint = self._state.efforts
        effort = np.zeros(self.spec.n_actuators)
        for a, act in enumerate(self.spec.actuators):
            effort[a] = sum(per_joint[self.spec.joint_index(j)] for j in act.joints)
        return np.clip(1000.0 * effort, -32768, 32767)

    def tip_forces(self) -> dict[str, float]:
        """Fingertip normal forces from MuJoCo's contacts, N (read with the state after the
        last step: the status cycle needs no object pose or fingertip gaps).
        """
        return {f: r.force for f, r in self._state.tactile.items() if r.force is not None}

    def close(self) -> None:
        """Release the simulation."""
        self.hand.close()


class DemandRamp:
    """The motor firmware's setpoint between host demands: a straight line from where the
    setpoint was when a demand came to the demand itself, over the time since the motor's
    previous demand (the host's period, as the motor sees it).

    A host cycling slower than the motor's control loop (250 Hz against the emulator's 1 kHz,
    or a host that skipped slots) would otherwise give the motor a step every host cycle:
    the setpoint jumps, and the joint's velocity with it. Ramping over one host period makes the
    setpoint continuous at the price of one host period of delay, which is what smooths the
    motion at the firmware's rate. The ramp is at most ``longest`` long, so a demand after a
    long pause (the first one, or after the watchdog halted the motor) is reached in that time.

    Args:
        goals: the initial setpoint (and goal), rad, actuator order.
        longest: the longest ramp, s.
    """

    def __init__(self, goals: np.ndarray, longest: float) -> None:
        self.goals = np.array(goals, dtype=float)
        """The demanded targets, rad (the ramps' ends)."""
        self._from = self.goals.copy()
        self._start = np.zeros(self.goals.size)
        self._length = np.zeros(self.goals.size)
        self.longest = longest

    def setpoint(self, now: float) -> np.ndarray:
        """The setpoint at hand-clock time ``now``, s (rad, actuator order)."""
        frac = np.ones(self.goals.size)
        ramping = self._length > 0
        frac[ramping] = np.clip((now - self._start[ramping]) / self._length[ramping], 0.0, 1.0)
        return self._from + frac * (self.goals - self._from)

    def ramp_end(self) -> float:
        """The hand-clock time the last ramp ends, s (the setpoint is constant after it)."""
        return float(np.max(self._start + self._length))

    def demand(self, actuators: np.ndarray, values: np.ndarray, now: float, since: np.ndarray) -> None:
        """New demands for ``actuators`` at ``now``, s, each ramped over ``now - since`` s.

        Args:
            actuators: actuator indices.
            values: their new goals, rad.
            now: the demand's hand-clock time, s.
            since: each actuator's previous demand time, s.
        """
        self._from[actuators] = self.setpoint(now)[actuators]
        self._start[actuators] = now
        self._length[actuators] = np.clip(now - since, 0.0, self.longest)
        self.goals[actuators] = values
