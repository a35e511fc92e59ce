"""MuJoCo simulation backend: ``mujoco://SCENE`` opens :class:`MujocoHand`."""

from backends.mujoco.hand import MujocoHand
from backends.mujoco.name_map import NameMap, load_name_map
from backends.mujoco.scenes import SCENES, apply_variant, load_scenes, scene_path

__all__ = [
    "SCENES",
    "MujocoHand",
    "NameMap",
    "apply_variant",
    "load_scenes",
    "load_name_map",
    "scene_path",
]
