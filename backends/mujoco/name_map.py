"""Third-party hand models described in our names (``configs/hands/name_maps/*.yaml``)."""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

from backends.mujoco.model_files import resolve_model_file
from handio.config import load_model, resolve_config


class JointMap(BaseModel):
    """Where one of our joints lives in a foreign model: ``theirs = offset + sign * ours``."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    sign: float = Field(default=1.0, description="+1 or -1: their axis against ours")
    offset: float = Field(default=0.0, description="their angle at our zero, rad")


class ActuatorMap(BaseModel):
    """Where one of our actuators lives: ``their ctrl = offset + scale * our target``."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    scale: float = 1.0
    offset: float = 0.0


class NameMap(BaseModel):
    """A third-party hand model described in our names (``configs/hands/name_maps/*.yaml``).

    Attributes:
        model: the MJCF file, either a path or ``package:relative/path`` inside a package's
            folder, found without importing it (e.g. ``gymnasium_robotics:envs/assets/hand/robot.xml``).
        joints: our joint name (with prefix) -> their joint.
        actuators: our actuator name (with prefix) -> their actuator.
        tips: finger (``TH``, ``FF`` ...) -> their fingertip geom names.
        object_body: the manipulated object's body, if the model has one.
        object_joint: that object's joint (hinge: reported as ``object_angle``).
        keyframe: the keyframe a reset goes to (None: the model's default pose).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    model: str
    joints: dict[str, JointMap]
    actuators: dict[str, ActuatorMap]
    tips: dict[str, list[str]] = Field(default_factory=dict)
    object_body: str | None = None
    object_joint: str | None = None
    keyframe: str | None = None


def load_name_map(name_or_path: str | Path) -> NameMap:
    """Load a name map from ``configs/hands/name_maps/NAME.yaml`` or a path.

    The map is data: its ``model`` is resolved without importing anything and must stay inside
    the allowed folders (:mod:`backends.mujoco.model_files`); the map comes back with ``model``
    replaced by that absolute file path.

    Raises:
        ConfigError: missing file, a bad field, or a model path that is refused.
        BackendNotAvailableError: the model's package is not installed.
    """
    path = resolve_config(name_or_path, "hands/name_maps")
    name_map: NameMap = load_model(NameMap, path)
    model = resolve_model_file(name_map.model, data_file=path)
    return name_map.model_copy(update={"model": str(model)})
