"""MuJoCo simulation of a Shadow hand: :class:`MujocoHand`.

The hand runs on a :class:`handio.clock.SimClock`: ``sleep_until`` advances the physics
with ``mj_step`` in batches and runs the watchdog check at the step where it falls due, so
the frame-streaming controller drives it exactly as it drives a real hand, only faster than
real time. The same class runs the
project's primitive-geom model (``configs/models/scene_*.xml``) and third-party models through a
name map (``configs/hands/name_maps/*.yaml``), e.g. the gymnasium-robotics (OpenAI) Shadow hand.

Fingertip contact is read from the solver: the normal forces (``mj_contactForce``) of every
contact between a fingertip geom and a geom outside the hand are summed per finger and mapped to
the thesis's levels 0..5 with :func:`handio.tactile.contact_level`. This costs nothing per step
(only per read), unlike touch sensors. :meth:`MujocoHand.observe` also measures each fingertip's
gap to the object (``mj_geomDistance``), which a real hand would get from a camera or a tracker.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import Field

from backends.mujoco.model_files import resolve_model_file
from backends.mujoco.name_map import ActuatorMap, JointMap, NameMap, load_name_map
from backends.mujoco.scenes import apply_variant, scene_path
from handio.clock import SimClock
from handio.errors import BackendNotAvailableError, ConfigError, HandInitializationError
from handio.interface import HandInterface, WorldObserver
from handio.registry import BackendURL, URLOptions, check_options
from handio.safety import SafetyConfig
from handio.spec import HandSpec, load_hand_spec
from handio.tactile import DEFAULT_LEVEL_THRESHOLDS_N
from handio.types import HandState, TactileReading, WorldSample

try:
    import mujoco
except ImportError as exc:  # pragma: no cover - mujoco is a core dependency today
    raise BackendNotAvailableError("the MuJoCo backend needs the 'mujoco' package: pip install mujoco") from exc


DEFAULT_SCENE = "screw_cap"
GRASP_KEY = "grasp"
OBJECT_BODY = "object"
OBJECT_JOINT = "object_joint"
GAP_RANGE = 0.05
"""Fingertip gaps are measured up to this distance, m (MuJoCo's ``distmax``)."""
_LEVEL_THRESHOLDS = np.asarray(DEFAULT_LEVEL_THRESHOLDS_N)


class MujocoOptions(URLOptions):
    """``mujoco://SCENE?...`` options, and the bounds the constructor's arguments meet too."""

    seed: int = Field(default=0, ge=0, le=2**32 - 1, description="seed of the reset perturbation")
    joint_noise: float = Field(default=0.0, ge=0.0, le=0.5, description="half-width of the reset perturbation, rad")
    friction: float | None = Field(
        default=None, gt=0.0, le=10.0, description="sliding friction coefficient of the object (None: the scene's)"
    )
    object_scale: float = Field(default=1.0, ge=0.1, le=10.0, description="size factor of the object")
    map: str | None = Field(default=None, min_length=1, description="name map of a third-party model")


def _resolve_model_file(model: str) -> Path:
    """A model named by the program (a :class:`NameMap` built in code), importing nothing.

    See :func:`backends.mujoco.model_files.resolve_model_file`.
    """
    return resolve_model_file(model)


class MujocoHand(HandInterface, WorldObserver):
    """A simulated Shadow hand in a MuJoCo scene, headless and deterministic.

    Scenes (``configs/models/scene_*.xml``, each with a ``grasp`` keyframe that holds the
    object): ``cylinder`` (a 14 x 70 mm rod lying on a stand), ``thin_cylinder`` (the same with
    a 12 mm rod), ``screw_cap`` (a cap on a fixed bottle, hinged: ``object_angle`` is its angle),
    ``star_prism`` (five-pointed, 7 cm across) and ``tea_caddy`` (7 x 7 x 10 cm box).

    Sim-to-real variant: ``friction`` and ``object_scale`` edit the model (through
    :class:`mujoco.MjSpec`, before it is compiled) so that a scene can stand in for the real
    hand with a world that differs from the one a policy was learned in, e.g.
    ``mujoco://cylinder?friction=0.6&object_scale=1.1``. ``friction`` becomes the sliding
    friction coefficient of every contact of the object (hand and table); ``object_scale``
    scales the object's geoms at constant density (mass x scale^3, inertia x scale^5). The
    keyframe is not re-settled: a larger object starts pressed into the fingers, a smaller
    one short of them, and the position servos take up the difference.

    Args:
        scene: scene name (``cylinder``, ``thin_cylinder``, ``screw_cap``, ``star_prism``,
            ``tea_caddy``) or an MJCF path; ignored when ``name_map`` gives a model.
        seed: seed of the reset perturbation (with ``joint_noise`` > 0).
        model_path: an MJCF file to load instead of the scene (names as ours unless mapped).
        name_map: a :class:`NameMap`, or the name/path of one, for a third-party model.
        spec: the hand spec (default ``shadow_e_right``).
        safety: safety filter settings.
        joint_noise: half-width of the uniform perturbation added to the hand's joints on
            reset, rad (0: start exactly at the grasp keyframe).
        friction: sliding friction coefficient of the object's contacts (None: the scene's).
        object_scale: size factor of the object (1: the scene's).

    Raises:
        ConfigError: unknown scene, bad name map, a spec name missing from the model, or a bad
            variant value (the message names the option).
        HandInitializationError: MuJoCo could not compile the model.
    """

    def __init__(
        self,
        scene: str = DEFAULT_SCENE,
        *,
        seed: int = 0,
        model_path: str | Path | None = None,
        name_map: NameMap | str | Path | None = None,
        spec: HandSpec | None = None,
        safety: SafetyConfig | None = None,
        joint_noise: float = 0.0,
        friction: float | None = None,
        object_scale: float = 1.0,
    ) -> None:
        check_options(
            MujocoOptions,
            {"seed": seed, "joint_noise": joint_noise, "friction": friction, "object_scale": object_scale},
            type(self).__name__,
        )
        spec = spec or load_hand_spec("shadow_e_right")
        if name_map is not None and not isinstance(name_map, NameMap):
            name_map = load_name_map(name_map)
        if name_map is not None and model_path is None:
            model_path = _resolve_model_file(name_map.model)
        path = Path(model_path) if model_path is not None else scene_path(scene)
        self.scene = scene if model_path is None else str(path)
        self.friction = friction
        self.object_scale = object_scale
        try:
            model_spec = mujoco.MjSpec.from_file(str(path))
        except ValueError as exc:
            raise HandInitializationError(f"MuJoCo could not load {str(path)!r}: {exc}") from exc
        if friction is not None or object_scale != 1.0:
            body = (name_map.object_body if name_map is not None else OBJECT_BODY) or OBJECT_BODY
            apply_variant(model_spec, body, friction=friction, object_scale=object_scale)
        try:
            self._model = model_spec.compile()
        except ValueError as exc:
            raise HandInitializationError(f"MuJoCo could not compile {str(path)!r}: {exc}") from exc
        self._data = mujoco.MjData(self._model)
        self.seed = seed
        self.joint_noise = joint_noise
        self._bind(spec, name_map)
        self._clock = SimClock(
            float(self._model.opt.timestep),
            lambda n: mujoco.mj_step(self._model, self._data, n),
            due=self._watchdog_due_step,
            check=self._poll_watchdog,
        )
        super().__init__(spec, self._clock, safety)
        self._limp = False
        self.observe_gaps = True
        """Measure the fingertip gaps in :meth:`observe` (a distance query per fingertip and
        object geom, every frame); a learner whose task reads no ``gap.*`` signal turns it off."""
        self._mark_open()
        self.reset(seed)

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_url(cls, url: BackendURL, **overrides: object) -> MujocoHand:
        """``mujoco://screw_cap?seed=3&joint_noise=0.01&friction=0.6&object_scale=1.1``.

        ``map=gymnasium_robotics_shadow`` loads a third-party model through a name map. Options
        and their bounds: :class:`MujocoOptions`; an unknown one is refused ("did you mean").
        """
        parsed = url.options(MujocoOptions)
        options: dict[str, object] = {
            "scene": url.target.strip("/") or DEFAULT_SCENE,
            "seed": parsed.seed,
            "joint_noise": parsed.joint_noise,
            "object_scale": parsed.object_scale,
            "friction": parsed.friction,
        }
        if parsed.map is not None:
            options["name_map"] = parsed.map
        options.update(overrides)
        return cls(**options)  # type: ignore[arg-type]

    def _id(self, kind: mujoco.mjtObj, name: str, what: str) -> int:
        index = mujoco.mj_name2id(self._model, kind, name)
        if index < 0:
            raise ConfigError(f"{what} {name!r} is not in the MuJoCo model {self.scene!r}")
        return index

    def _bind(self, spec: HandSpec, name_map: NameMap | None) -> None:
        """Index our joints, actuators and fingertips in the model (by name map or by name)."""
        m = self._model
        joint_maps = {n: JointMap(name=n) for n in spec.joint_names}
        act_maps = {n: ActuatorMap(name=n) for n in spec.actuator_names}
        tips: dict[str, list[str]] = {
            f.name: [f"{spec.prefix}{f.tip.removesuffix('distal')}tip_geom"] for f in spec.fingers if f.tip is not None
        }
        object_body: str | None = OBJECT_BODY
        object_joint: str | None = OBJECT_JOINT
        self._key: str | None = GRASP_KEY
        if name_map is not None:
            for mapping, names, what in (
                (name_map.joints, spec.joint_names, "joint"),
                (name_map.actuators, spec.actuator_names, "actuator"),
            ):
                missing = [n for n in names if n not in mapping]
                if missing:
                    raise ConfigError(f"name map: {what}s {missing} are not mapped")
            joint_maps, act_maps = dict(name_map.joints), dict(name_map.actuators)
            tips = dict(name_map.tips)
            object_body, object_joint = name_map.object_body, name_map.object_joint
            self._key = name_map.keyframe

        jids = [self._id(mujoco.mjtObj.mjOBJ_JOINT, joint_maps[n].name, "joint") for n in spec.joint_names]
        self._qadr = m.jnt_qposadr[jids].copy()
        self._dadr = m.jnt_dofadr[jids].copy()
        self._jsign = np.array([joint_maps[n].sign for n in spec.joint_names])
        self._joffset = np.array([joint_maps[n].offset for n in spec.joint_names])
        self._aid = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, act_maps[n].name, "actuator") for n in spec.actuator_names]
        )
        self._ascale = np.array([act_maps[n].scale for n in spec.actuator_names])
        self._aoffset = np.array([act_maps[n].offset for n in spec.actuator_names])
        self._gain0 = m.actuator_gainprm[self._aid].copy()
        self._bias0 = m.actuator_biasprm[self._aid].copy()

        # A geom belongs to the hand when its body hangs from the same root as a hand joint;
        # contacts between two hand geoms (thumb on finger) are not object contact.
        hand_roots = set(m.body_rootid[m.jnt_bodyid[jids]].tolist())
        self._hand_geom = np.isin(m.body_rootid[m.geom_bodyid], list(hand_roots))
        self._fingers: tuple[str, ...] = tuple(tips)
        # geom id -> index into self._fingers, -1 for a geom that is no fingertip
        self._tip_index = np.full(m.ngeom, -1)
        for k, geoms in enumerate(tips.values()):
            for g in geoms:
                self._tip_index[self._id(mujoco.mjtObj.mjOBJ_GEOM, g, "fingertip geom")] = k
        self._forces_at: int | None = None
        self._forces = np.zeros(len(self._fingers))

        self._object_body = (
            self._id(mujoco.mjtObj.mjOBJ_BODY, object_body, "object body")
            if object_body and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, object_body) >= 0
            else None
        )
        # geoms of the object's body and the bodies below it, for the fingertip gaps
        below = np.zeros(m.nbody, dtype=bool)
        if self._object_body is not None:
            below[self._object_body] = True
            for b in range(self._object_body + 1, m.nbody):  # a parent's id precedes its child's
                below[b] = below[m.body_parentid[b]]
        self._object_geom_ids = np.flatnonzero(below[m.geom_bodyid] & ~self._hand_geom)
        self._object_hinge: int | None = None
        if object_joint and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, object_joint) >= 0:
            j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, object_joint)
            if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                self._object_hinge = int(m.jnt_qposadr[j])
        self._key_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, self._key) if self._key else -1
        if self._key and self._key_id < 0:
            raise ConfigError(f"keyframe {self._key!r} is not in the MuJoCo model {self.scene!r}")

    # -- simulation --------------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model (for power users; changing it changes the simulation)."""
        return self._model

    @property
    def data(self) -> mujoco.MjData:
        """The MuJoCo state (for power users)."""
        return self._data

    @property
    def fingers(self) -> tuple[str, ...]:
        """Fingers with a fingertip contact reading, e.g. ``("TH", "FF", "MF", "RF", "LF")``."""
        return self._fingers

    def reset(self, seed: int | None = None) -> HandState:
        """Go back to the grasp keyframe (or the model's default pose) at sim time 0.

        Args:
            seed: seed of the joint perturbation (``joint_noise``); default the constructor's.

        Returns:
            The state after the reset.
        """
        self._check_open("reset")
        m, d = self._model, self._data
        if self._key_id >= 0:
            mujoco.mj_resetDataKeyframe(m, d, self._key_id)
        else:
            mujoco.mj_resetData(m, d)
        self.seed = self.seed if seed is None else seed
        if self.joint_noise > 0:
            rng = np.random.default_rng(self.seed)
            noise = rng.uniform(-self.joint_noise, self.joint_noise, self._qadr.size)
            d.qpos[self._qadr] += self._jsign * noise
        self._restore_gains()
        mujoco.mj_forward(m, d)
        self._clock.reset()
        self._forces_at = None
        # The keyframe's ctrl is what the actuators hold (a grasp squeezes past the contact
        # pose), so the safety filter starts from it, not from the measured positions.
        ctrl = (d.ctrl[self._aid] - self._aoffset) / self._ascale
        self.safety.seed(ctrl, 0.0)
        self.safety.last_command_time = None
        return self.read()

    def _restore_gains(self) -> None:
        self._model.actuator_gainprm[self._aid] = self._gain0
        self._model.actuator_biasprm[self._aid] = self._bias0
        self._limp = False

    # -- HandInterface hooks -----------------------------------------------------------------
    def _read_state(self, timeout: float | None) -> HandState:
        d = self._data
        positions = (d.qpos[self._qadr] - self._joffset) * self._jsign
        velocities = d.qvel[self._dadr] * self._jsign
        efforts = d.qfrc_actuator[self._dadr] * self._jsign
        totals = self._tip_force_array()
        # contact_level for every finger at once (the same searchsorted, one call per frame)
        levels = np.searchsorted(_LEVEL_THRESHOLDS, totals, side="right").tolist()
        forces = totals.tolist()
        tactile = {
            f: TactileReading(level=levels[k], pressure=forces[k], force=forces[k]) for k, f in enumerate(self._fingers)
        }
        return HandState(
            time=self.clock.now(),
            positions=positions,
            velocities=velocities,
            efforts=efforts,
            tactile=tactile,
        )

    def _write_targets(self, targets: np.ndarray) -> None:
        if self._limp:
            self._restore_gains()
        self._data.ctrl[self._aid] = self._aoffset + self._ascale * targets

    def _go_limp(self) -> None:
        # Zero stiffness and damping of the position servos: the joints keep only their
        # passive damping, as a real hand whose motors stopped.
        self._model.actuator_gainprm[self._aid, 0] = 0.0
        self._model.actuator_biasprm[self._aid, 1:3] = 0.0
        self._limp = True

    # -- WorldObserver -----------------------------------------------------------------------
    def _tip_force_array(self) -> np.ndarray:
        """Normal force per finger (``fingers`` order), N, summed over its tip's contacts with
        non-hand geoms; read-only, computed once per simulation step.
        """
        # read() and observe() both ask once a frame; the contacts change only with a step.
        if self._forces_at == self._clock.steps:
            return self._forces
        m, d = self._model, self._data
        totals = np.zeros(len(self._fingers))
        if d.ncon:
            g1, g2 = d.contact.geom1, d.contact.geom2
            k1, k2 = self._tip_index[g1], self._tip_index[g2]
            wrench = np.zeros(6)
            for i in np.flatnonzero(((k1 >= 0) & ~self._hand_geom[g2]) | ((k2 >= 0) & ~self._hand_geom[g1])).tolist():
                mujoco.mj_contactForce(m, d, i, wrench)
                totals[k1[i] if k1[i] >= 0 else k2[i]] += wrench[0]
        totals.flags.writeable = False
        self._forces_at, self._forces = self._clock.steps, totals
        return totals

    def _tip_forces(self) -> dict[str, float]:
        """Normal force per finger, N, summed over its tip's contacts with non-hand geoms."""
        return dict(zip(self._fingers, self._tip_force_array().tolist(), strict=True))

    def _tip_gaps(self) -> dict[str, float]:
        """Per finger, the smallest distance from its tip geoms to the object's geoms, m, capped
        at :data:`GAP_RANGE` (MuJoCo's signed distance: below 0 where they overlap).
        """
        if not self._object_geom_ids.size:
            return {}
        m, d = self._model, self._data
        gaps: dict[str, float] = dict.fromkeys(self._fingers, GAP_RANGE)
        for g in np.flatnonzero(self._tip_index >= 0):
            f = self._fingers[self._tip_index[g]]
            for o in self._object_geom_ids:
                gaps[f] = min(gaps[f], mujoco.mj_geomDistance(m, d, int(g), int(o), GAP_RANGE, None))
        return gaps

    def observe(self) -> WorldSample:
        """The object's pose (m, world frame; quaternion w, x, y, z), fingertip forces (N) and
        fingertip gaps to the object (m, up to :data:`GAP_RANGE`; none while :attr:`observe_gaps`
        is off).

        Raises:
            HandOperationError: the hand is closed.
        """
        self._check_open("observe")
        d = self._data
        if self._object_body is None:
            position, quaternion = np.full(3, np.nan), np.array([1.0, 0.0, 0.0, 0.0])
        else:
            position = d.xpos[self._object_body].copy()
            quaternion = d.xquat[self._object_body].copy()
        angle = None if self._object_hinge is None else float(d.qpos[self._object_hinge])
        return WorldSample(
            time=self.clock.now(),
            object_position=position,
            object_quaternion=quaternion,
            contact_forces=self._tip_forces(),
            object_angle=angle,
            fingertip_gaps=self._tip_gaps() if self.observe_gaps else {},
        )
