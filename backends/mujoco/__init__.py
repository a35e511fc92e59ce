"""MuJoCo simulation backend: ``mujoco://SCENE`` opens :class:`MujocoHand`."""

from backends.mujoco.hand import (
    SCENES,
    MujocoHand,
    NameMap,
    apply_variant,
    load_name_map,
    scene_path,
)

__all__ = [
    "SCENES",
    "MujocoHand",
    "NameMap",
    "apply_variant",
    "load_name_map",
    "scene_path",
]
