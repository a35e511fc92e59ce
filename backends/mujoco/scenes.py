"""The MuJoCo scenes by name (``configs/models/scenes.yaml``) and their sim-to-real variants.

:func:`scene_path` resolves ``mujoco://NAME``'s scene to its MJCF file; :func:`apply_variant`
edits a model spec into a variant (the object's friction and size) before it is compiled.
"""

from __future__ import annotations

import math
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

from handio.config import config_path, load_model
from handio.errors import BackendNotAvailableError, ConfigError

try:
    import mujoco
except ImportError as exc:  # pragma: no cover - mujoco is a core dependency today
    raise BackendNotAvailableError("the MuJoCo backend needs the 'mujoco' package: pip install mujoco") from exc


class Scene(BaseModel):
    """One scene of ``configs/models/scenes.yaml``: its MJCF file there and a line about it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    file: str = Field(min_length=1, pattern=r"^[\w.-]+\.xml$")
    description: str = ""


class SceneCatalogue(BaseModel):
    """``configs/models/scenes.yaml``: scene name (as in ``mujoco://NAME``) -> its scene."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    scenes: dict[str, Scene] = Field(min_length=1)


def load_scenes(path: Path | str | None = None) -> dict[str, str]:
    """Scene name -> MJCF file name under ``configs/models`` (default ``configs/models/scenes.yaml``).

    Raises:
        ConfigError: a missing file, or a bad or unknown field (named in the message).
    """
    catalogue: SceneCatalogue = load_model(SceneCatalogue, path or config_path("models", "scenes.yaml"))
    return {name: scene.file for name, scene in catalogue.scenes.items()}


SCENES: dict[str, str] = load_scenes()
"""Scene name (as in ``mujoco://NAME``) -> file under ``configs/models`` (``scenes.yaml``)."""


def scene_path(scene: str) -> Path:
    """Resolve a scene name (``screw_cap``) or an MJCF path to a file.

    Raises:
        ConfigError: neither a known scene nor an existing file.
    """
    if scene in SCENES:
        return config_path("models", SCENES[scene])
    path = Path(scene)
    if path.suffix == ".xml" and path.exists():
        return path
    raise ConfigError(
        f"scene {scene!r} is neither a known scene ({', '.join(sorted(SCENES))}) nor an existing .xml file"
    )


def _object_geoms(body: mujoco.MjsBody) -> list[mujoco.MjsGeom]:
    return list(body.find_all(mujoco.mjtObj.mjOBJ_GEOM))


def apply_variant(spec: mujoco.MjSpec, object_body: str, *, friction: float | None, object_scale: float) -> None:
    """Edit a model spec into a sim-to-real variant (before it is compiled).

    Args:
        spec: the model, changed in place.
        object_body: the manipulated object's body; it and its child bodies are edited.
        friction: sliding friction coefficient of every contact of an object geom (None:
            unchanged). Object geoms outrank the hand's in ``priority``, so this is the
            coefficient the contacts use; explicit ``<pair>`` contacts get it too.
        object_scale: factor on the object's size (geom sizes, geom and child body
            positions); its density stays, so mass scales by the cube and inertia by the
            fifth power.

    Raises:
        ConfigError: a bad value, no such body, or a mesh geom to scale.
    """
    if friction is not None and not friction > 0:
        raise ConfigError(f"friction: {friction!r} must be a positive coefficient")
    if not object_scale > 0:
        raise ConfigError(f"object_scale: {object_scale!r} must be a positive factor")
    body = spec.body(object_body)
    if body is None:
        raise ConfigError(f"friction/object_scale: the model has no object body {object_body!r} to edit")
    geoms = _object_geoms(body)
    if friction is not None:
        names = set()
        for geom in geoms:
            geom.friction[0] = friction
            names.add(geom.name)
        for pair in spec.pairs:
            if pair.geomname1 in names or pair.geomname2 in names:
                pair.friction[0] = pair.friction[1] = friction
    if object_scale != 1.0:
        s = object_scale
        for geom in geoms:
            if geom.type in (
                mujoco.mjtGeom.mjGEOM_MESH,
                mujoco.mjtGeom.mjGEOM_HFIELD,
                mujoco.mjtGeom.mjGEOM_SDF,
            ):
                raise ConfigError(
                    f"object_scale: geom {geom.name!r} is a mesh/height field; only primitive geoms scale"
                )
            geom.size = geom.size * s
            geom.pos = geom.pos * s
            if not math.isnan(geom.fromto[0]):
                geom.fromto = geom.fromto * s
            if not math.isnan(geom.mass):
                geom.mass = geom.mass * s**3
        for child in body.find_all(mujoco.mjtObj.mjOBJ_BODY):
            child.pos = child.pos * s
        for b in [body, *body.find_all(mujoco.mjtObj.mjOBJ_BODY)]:
            if b.explicitinertial:
                b.mass, b.ipos = b.mass * s**3, b.ipos * s
                b.inertia = b.inertia * s**5
