"""Hand specifications: joints, actuators (with the J1+J2 coupling), fingers and fingertips.

A :class:`HandSpec` is data loaded from ``configs/hands/*.yaml`` and frozen. Everything that
orders arrays in handio (positions, targets, limits) follows the spec: joint arrays have one
entry per joint in ``spec.joint_names`` order, target arrays one per actuator in
``spec.actuator_names`` order.
"""

from __future__ import annotations

import math
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from handio.config import load_model, load_yaml, resolve_config
from handio.errors import ConfigError

FingerName = Literal["TH", "FF", "MF", "RF", "LF", "WR"]

# NaN and infinities are refused in every spec field: an infinite velocity or limit loads as a
# number but turns the safety filter's arithmetic into NaN (inf * 0, inf - inf).
_FROZEN = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

JOINT_LIMIT_BOUND = 2 * math.pi
"""|limit| of any joint, rad: one full turn; a hand joint beyond it is a typo (or degrees)."""
MAX_JOINT_VELOCITY = 100.0
"""Upper bound of a joint's ``max_velocity``, rad/s (Shadow's are 2 rad/s)."""
MAX_EFFORT = 1000.0
"""Upper bound of a joint's nominal effort (URDF units; Shadow's are 2 to 30)."""


class JointSpec(BaseModel):
    """One physical joint (without the hand prefix, e.g. ``FFJ3``)."""

    model_config = _FROZEN

    name: str
    finger: FingerName
    lower: float = Field(ge=-JOINT_LIMIT_BOUND, le=JOINT_LIMIT_BOUND, description="lower limit, rad")
    upper: float = Field(ge=-JOINT_LIMIT_BOUND, le=JOINT_LIMIT_BOUND, description="upper limit, rad")
    effort: float = Field(gt=0, le=MAX_EFFORT, description="nominal effort (URDF units)")
    max_velocity: float = Field(
        gt=0, le=MAX_JOINT_VELOCITY, description="rad/s; the safety filter's default slew limit"
    )

    @model_validator(mode="after")
    def _limits_ordered(self) -> JointSpec:
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name}: lower limit {self.lower} must be below upper {self.upper}")
        return self


class ActuatorSpec(BaseModel):
    """One motor. A coupled actuator (``FFJ0``) drives the sum of its joints (J1 + J2)."""

    model_config = _FROZEN

    name: str
    joints: tuple[str, ...] = Field(min_length=1, max_length=2)
    closing: Literal[-1, 0, 1] = Field(
        description="+1 if a larger value closes the finger, -1 if it opens it, 0 if neither"
    )


class FingerSpec(BaseModel):
    """A finger and the link carrying its fingertip sensor (None for the wrist)."""

    model_config = _FROZEN

    name: FingerName
    tip: str | None


class HandSpec(BaseModel):
    """A robot hand: joint limits, actuators with couplings, fingers, fingertip sensors.

    Names in the file carry no prefix; the properties below add ``prefix`` (``rh_``/``lh_``),
    giving Shadow's joint IDs such as ``rh_FFJ3``.
    """

    model_config = _FROZEN

    name: str
    side: Literal["right", "left"]
    prefix: str
    # Non-empty is checked in _consistent, not with min_length: pydantic adds a min_length error
    # quoting the whole list whenever one joint fails, which buries the field that is wrong.
    joints: tuple[JointSpec, ...]
    actuators: tuple[ActuatorSpec, ...]
    fingers: tuple[FingerSpec, ...]

    @model_validator(mode="after")
    def _consistent(self) -> HandSpec:
        if not self.joints or not self.actuators:
            raise ValueError("a hand needs at least one joint and one actuator")
        names = [j.name for j in self.joints]
        dupes = {n for n in names if names.count(n) > 1}
        if dupes:
            raise ValueError(f"joints: duplicate names {sorted(dupes)}")
        driven: list[str] = []
        for act in self.actuators:
            for joint in act.joints:
                if joint not in names:
                    raise ValueError(f"actuator {act.name}: unknown joint {joint!r}")
                driven.append(joint)
        twice = {n for n in driven if driven.count(n) > 1}
        if twice:
            raise ValueError(f"actuators: joints driven by two actuators {sorted(twice)}")
        return self

    # -- names -------------------------------------------------------------------------------
    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Prefixed joint names in array order."""
        return tuple(self.prefix + j.name for j in self.joints)

    @cached_property
    def actuator_names(self) -> tuple[str, ...]:
        """Prefixed actuator names in target-array order."""
        return tuple(self.prefix + a.name for a in self.actuators)

    @property
    def n_joints(self) -> int:
        """Number of joints (24 on a Shadow E hand)."""
        return len(self.joints)

    @property
    def n_actuators(self) -> int:
        """Number of actuators (20 on a Shadow E hand)."""
        return len(self.actuators)

    @cached_property
    def finger_names(self) -> tuple[str, ...]:
        """Fingers that carry a fingertip sensor, in spec order (TH, FF, MF, RF, LF)."""
        return tuple(f.name for f in self.fingers if f.tip is not None)

    def actuator_index(self, name: str) -> int:
        """Index of an actuator in target arrays; accepts names with or without the prefix.

        Raises:
            ConfigError: no actuator of that name.
        """
        return self._index("actuator", name, [a.name for a in self.actuators], self.actuator_names)

    def joint_index(self, name: str) -> int:
        """Index of a joint in state arrays; accepts names with or without the prefix.

        Raises:
            ConfigError: no joint of that name.
        """
        return self._index("joint", name, [j.name for j in self.joints], self.joint_names)

    def _index(self, kind: str, name: str, bare_names: list[str], known: tuple[str, ...]) -> int:
        """Where ``name`` (prefixed or not) stands among ``bare_names``; ConfigError naming ``known`` if nowhere."""
        bare = name.removeprefix(self.prefix)
        if bare in bare_names:
            return bare_names.index(bare)
        raise ConfigError(f"{kind} {name!r} is not on hand {self.name!r}; known: {list(known)}")

    def finger_actuators(self, finger: str) -> tuple[int, ...]:
        """Target-array indices of a finger's actuators (e.g. FF: J4, J3, J0)."""
        by_joint = {j.name: j.finger for j in self.joints}
        return tuple(i for i, a in enumerate(self.actuators) if by_joint[a.joints[0]] == finger)

    # -- limits ------------------------------------------------------------------------------
    @cached_property
    def lower(self) -> np.ndarray:
        """Joint lower limits, rad (read-only)."""
        return _frozen_array([j.lower for j in self.joints])

    @cached_property
    def upper(self) -> np.ndarray:
        """Joint upper limits, rad (read-only)."""
        return _frozen_array([j.upper for j in self.joints])

    @cached_property
    def _coupling(self) -> np.ndarray:
        """Actuator-from-joint matrix C (n_actuators x n_joints): actuator value = C @ q."""
        index = {j.name: i for i, j in enumerate(self.joints)}
        c = np.zeros((self.n_actuators, self.n_joints))
        for a, act in enumerate(self.actuators):
            for joint in act.joints:
                c[a, index[joint]] = 1.0
        return c

    @cached_property
    def actuator_lower(self) -> np.ndarray:
        """Actuator lower limits, rad: the sum of the driven joints' limits (J0: 0)."""
        return _frozen_array(self._coupling @ self.lower)

    @cached_property
    def actuator_upper(self) -> np.ndarray:
        """Actuator upper limits, rad (J0: pi)."""
        return _frozen_array(self._coupling @ self.upper)

    @cached_property
    def actuator_max_velocity(self) -> np.ndarray:
        """Actuator slew limits, rad/s: a coupled J0 moves as fast as both its joints together."""
        return _frozen_array(self._coupling @ np.array([j.max_velocity for j in self.joints]))

    @cached_property
    def actuator_closing(self) -> np.ndarray:
        """+1/-1/0 per actuator: the direction that closes the finger."""
        return _frozen_array([a.closing for a in self.actuators])

    @cached_property
    def actuator_fingers(self) -> tuple[str, ...]:
        """The finger each actuator belongs to."""
        by_joint = {j.name: j.finger for j in self.joints}
        return tuple(by_joint[a.joints[0]] for a in self.actuators)

    def actuator_positions(self, joint_positions: np.ndarray) -> np.ndarray:
        """Map joint positions (rad, spec order) to actuator positions (J0 = J1 + J2)."""
        return self._coupling @ np.asarray(joint_positions, dtype=float)

    def mirrored(self, *, name: str, prefix: str) -> HandSpec:
        """The other hand: same joints and limits, the other side and prefix."""
        side = "left" if self.side == "right" else "right"
        return self.model_copy(update={"name": name, "side": side, "prefix": prefix})


class _MirrorFile(BaseModel):
    model_config = _FROZEN

    name: str
    mirror_of: str
    side: Literal["right", "left"]
    prefix: str


def _frozen_array(values: object) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.flags.writeable = False
    return array


def load_hand_spec(name_or_path: str | Path = "shadow_e_right") -> HandSpec:
    """Load a hand spec by name (``configs/hands/<name>.yaml``) or by file path.

    A file with ``mirror_of`` builds the other hand from the named spec.

    Raises:
        ConfigError: missing file or a bad field (the message names it).
    """
    path = resolve_config(name_or_path, "hands")
    data = load_yaml(path)
    if isinstance(data, dict) and "mirror_of" in data:
        mirror = load_model(_MirrorFile, path)
        base = load_hand_spec(mirror.mirror_of)
        if base.side == mirror.side:
            raise ConfigError(f"{path}: side {mirror.side!r} equals that of {mirror.mirror_of!r}")
        return base.mirrored(name=mirror.name, prefix=mirror.prefix)
    return load_model(HandSpec, path)
