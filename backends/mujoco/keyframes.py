r"""Settle a scene's ``grasp`` keyframe: close the hand on the pinned object, then let it go.

A keyframe written by hand never sits at equilibrium; this finds one. The object is held at
its model pose (velocity zeroed every step) while the position servos close the hand on it
with the given targets, then it is released and the grasp settles. The printed ``<key>``
element goes into the scene file::

    python -m backends.mujoco.keyframes configs/models/scene_thin_cylinder.xml \
        --ctrl "0 0 0.3 1.2 0 0.3 0.5 0 1 1.4 0 1 1.4 0 1 1.4 0.3 0 1 1.4"

It also reports whether the released object stayed put, and each fingertip's force (N).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np

from handio.errors import ConfigError


def settle_grasp(
    path: Path | str,
    ctrl: np.ndarray,
    *,
    close_s: float = 1.5,
    settle_s: float = 1.0,
    start_key: str | None = None,
) -> tuple[mujoco.MjModel, mujoco.MjData, float]:
    """Close the hand on the pinned object, release it and let the grasp settle.

    Args:
        path: the scene MJCF.
        ctrl: actuator targets in the model's actuator order, rad.
        close_s: seconds the hand closes on the pinned object.
        settle_s: seconds after the release.
        start_key: keyframe to start from (None: the model's default pose, hand open).

    Returns:
        The model, the settled state, and how far the object moved after the release, m.

    Raises:
        ConfigError: the model has no ``object_joint``, or ``ctrl`` has the wrong length.
    """
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    ctrl = np.asarray(ctrl, dtype=float)
    if ctrl.shape != (model.nu,):
        raise ConfigError(f"ctrl: expected {model.nu} values, got {ctrl.size}")
    joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "object_joint")
    if joint < 0:
        raise ConfigError(f"{path}: no joint 'object_joint' to pin")
    if start_key is None:
        mujoco.mj_resetData(model, data)
    else:
        key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, start_key)
        if key < 0:
            raise ConfigError(f"{path}: no keyframe {start_key!r}")
        mujoco.mj_resetDataKeyframe(model, data, key)
    qadr, dadr = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
    kind = int(model.jnt_type[joint])
    nq = {int(mujoco.mjtJoint.mjJNT_FREE): 7, int(mujoco.mjtJoint.mjJNT_BALL): 4}.get(kind, 1)
    nv = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}.get(kind, 1)
    pinned = data.qpos[qadr : qadr + nq].copy()
    data.ctrl[:] = ctrl
    for _ in range(round(close_s / model.opt.timestep)):
        data.qpos[qadr : qadr + nq] = pinned
        data.qvel[dadr : dadr + nv] = 0.0
        mujoco.mj_step(model, data)
    body = model.jnt_bodyid[joint]
    mujoco.mj_forward(model, data)
    released = data.xpos[body].copy()
    for _ in range(round(settle_s / model.opt.timestep)):
        mujoco.mj_step(model, data)
    moved = float(np.linalg.norm(data.xpos[body] - released))
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    return model, data, moved


def tip_forces(model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, float]:
    """Normal force on each ``rh_xxtip_geom`` from geoms outside the hand, N."""
    forces: dict[str, float] = {}
    wrench = np.zeros(6)
    for i in range(data.ncon):
        for a, b in (
            (data.contact.geom1[i], data.contact.geom2[i]),
            (data.contact.geom2[i], data.contact.geom1[i]),
        ):
            name, other = model.geom(a).name, model.geom(b).name
            if name.endswith("tip_geom") and not other.startswith("rh_"):
                mujoco.mj_contactForce(model, data, i, wrench)
                finger = name.removeprefix("rh_").removesuffix("tip_geom").upper()
                forces[finger] = forces.get(finger, 0.0) + float(wrench[0])
    return forces


def key_xml(data: mujoco.MjData, name: str = "grasp") -> str:
    """The ``<key>`` element of a state (qpos to 5 significant digits, ctrl as set)."""
    qpos = " ".join(f"{v:.5g}" for v in data.qpos)
    ctrl = " ".join(f"{v:.5g}" for v in data.ctrl)
    return f'<key name="{name}"\n     qpos="{qpos}"\n     ctrl="{ctrl}"/>'


def main() -> None:
    """The command line: settle a scene's grasp and print the keyframe."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", type=Path, help="scene MJCF")
    parser.add_argument("--ctrl", required=True, help="actuator targets, rad, space-separated")
    parser.add_argument("--close", type=float, default=1.5, help="s closing on the pinned object")
    parser.add_argument("--settle", type=float, default=1.0, help="s after the release")
    parser.add_argument("--start-key", default=None, help="keyframe to start from")
    args = parser.parse_args()
    ctrl = np.array([float(v) for v in args.ctrl.split()])
    model, data, moved = settle_grasp(
        args.scene, ctrl, close_s=args.close, settle_s=args.settle, start_key=args.start_key
    )
    # printing is this command's whole job
    print(key_xml(data))
    print(f"object moved {moved * 1000:.1f} mm after the release")
    forces = {f: round(v, 2) for f, v in tip_forces(model, data).items()}
    print("tip forces, N:", forces)


if __name__ == "__main__":
    main()
