"""Files of the state side, and trials as the state gist checker sees them.

* trials: :func:`save_trial` / :func:`load_trial` keep a :class:`~handio.controller.TrialRecord`
  in one ``.npz`` (arrays plus a JSON header), so ``handio gist check TRIAL`` can read it;
* samples: :func:`trial_samples` turns a trial (or the frames seen so far, for
  :class:`TrialMonitor`) into the :class:`~gist.state.StateSamples` the criteria read;
* state recordings: :func:`save_state_recording` / :func:`load_state_recording` keep tracker,
  camera and tactile-array streams of a demonstration (``handio gist state REC``);
* scripts: :func:`load_task` / :func:`save_gist` for state-action gists (``configs/tasks``);
* object motion: :func:`trial_object_motion` and :func:`object_motion_line`, the twist about the
  object's own axis, its tilt and displacement over a trial (:func:`gist.state.object_motion`).

Every file is written to a temporary name and renamed, so a crash never leaves a half file.

Signals of a trial (``sensor`` names the observer, ``mujoco`` by default):

=====================  ========  ===========================================================
signal                 kind      from
=====================  ========  ===========================================================
object.position        position  ``WorldSample.object_position``, m
object.rotation        rotation  the object's joint angle (a screw cap), else its twist about
                                 its own ``axis`` from the quaternions, rad, from 0
object.tilt            angle     angle of the object's axis from its first direction, rad
force.<F>              force     ``WorldSample.contact_forces``, N
contact.<F>            contact   force above 0
gap.<F>                distance  ``WorldSample.fingertip_gaps``, m (where the observer has them)
level.<F>              level     the hand's own tactile levels (``HandState.tactile``), 0..5
=====================  ========  ===========================================================
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gist.action import FINGERS
from gist.sources import tilt, twist_rotation
from gist.state import (
    ObjectMotion,
    Signal,
    StageChecker,
    StateActionGist,
    StateSamples,
    TrialCheck,
    frame_progress,
    object_motion,
)
from gist.sync import Stream
from handio.config import config_path, load_model, one_line
from handio.controller import TrialRecord
from handio.errors import ConfigError
from handio.files import atomic_write
from handio.recording.npz_files import (
    STATE_FORMAT,
    TRIAL_FORMAT,
    array,
    finite_times,
    npz_bytes,
    open_npz,
    state_header,
    trial_header,
)
from handio.types import HandState, TactileReading, WorldSample

# ---------------------------------------------------------------------------------------------
# Trials


@dataclass(frozen=True)
class SavedTrial:
    """A trial read back from a file.

    Attributes:
        record: the trial.
        n_frames: frames the trial was planned with (more than streamed if it stopped early).
        meta: free metadata saved with it (scene, plan file, seed, ...).
    """

    record: TrialRecord
    n_frames: int
    meta: dict[str, Any] = field(default_factory=dict)


def save_trial(
    path: str | Path,
    record: TrialRecord,
    n_frames: int | None = None,
    meta: Mapping[str, Any] | None = None,
) -> Path:
    """Write a trial to ``path`` (``.npz``).

    Args:
        path: the file.
        record: the trial.
        n_frames: frames planned (default: those streamed).
        meta: JSON-serialisable metadata to keep with it.

    Raises:
        ValueError: ``n_frames`` is below the frames streamed.
    """
    path = Path(path)
    n = record.n_frames
    planned = n if n_frames is None else int(n_frames)
    if planned < n:
        raise ValueError(f"n_frames: {planned} is below the {n} frames streamed")
    states = list(record.states) + ([record.start_state] if record.start_state is not None else [])
    tactile_fingers = sorted({f for s in states for f in s.tactile})
    world_fingers = sorted({f for w in record.world for f in w.contact_forces})
    gap_fingers = sorted({f for w in record.world for f in w.fingertip_gaps})
    arrays: dict[str, np.ndarray] = {
        "times": record.times,
        "planned": record.planned,
        "sent": record.sent,
        "state.time": np.array([s.time for s in states]),
        "state.positions": np.array([s.positions for s in states]),
        "state.velocities": np.array([s.velocities for s in states]),
        "state.efforts": np.array([s.efforts for s in states]),
        "state.level": np.array(
            [[s.tactile[f].level if f in s.tactile else -1 for f in tactile_fingers] for s in states],
            dtype=int,
        ).reshape(len(states), len(tactile_fingers)),
        "state.pressure": np.array(
            [[s.tactile[f].pressure if f in s.tactile else np.nan for f in tactile_fingers] for s in states],
            dtype=float,
        ).reshape(len(states), len(tactile_fingers)),
        "state.targets": np.array(
            [
                np.full(record.sent.shape[1] if record.sent.ndim == 2 else 0, np.nan)
                if s.targets is None
                else s.targets
                for s in states
            ]
        ),
        "world.time": np.array([w.time for w in record.world]),
        "world.position": np.array([w.object_position for w in record.world]).reshape(-1, 3),
        "world.quaternion": np.array([w.object_quaternion for w in record.world]).reshape(-1, 4),
        "world.force": np.array(
            [[w.contact_forces.get(f, np.nan) for f in world_fingers] for w in record.world]
        ).reshape(len(record.world), len(world_fingers)),
        "world.angle": np.array([np.nan if w.object_angle is None else w.object_angle for w in record.world]),
        "world.gap": np.array([[w.fingertip_gaps.get(f, np.nan) for f in gap_fingers] for w in record.world]).reshape(
            len(record.world), len(gap_fingers)
        ),
    }
    header = {
        "format": TRIAL_FORMAT,
        "n_frames": planned,
        "has_start_state": record.start_state is not None,
        "stopped_early": record.stopped_early,
        "tactile_fingers": tactile_fingers,
        "world_fingers": world_fingers,
        "gap_fingers": gap_fingers,
        "watchdog": [s.watchdog.value for s in states],
        "flags": [list(s.flags) for s in states],
        "lost_cycles": [s.lost_cycles for s in states],
        "errors": [s.errors for s in states],
        "meta": dict(meta or {}),
    }
    atomic_write(path, npz_bytes(arrays, header))
    return path


def load_trial(path: str | Path) -> SavedTrial:
    """Read a trial written by :func:`save_trial`.

    Raises:
        ConfigError: no such file, or not a trial file.
    """
    path = Path(path)
    data, header = open_npz(path, TRIAL_FORMAT, "trial file")
    h = trial_header(header, path)
    tf, wf, gf = h.tactile_fingers, h.world_fingers, h.gap_fingers
    n_states = len(finite_times(array(data, "state.time", path, (None,)), "state.time", path))
    n_world = len(finite_times(array(data, "world.time", path, (None,)), "world.time", path))
    n = len(finite_times(array(data, "times", path, (None,)), "times", path))
    positions = array(data, "state.positions", path, (n_states, None))
    joints = positions.shape[1]
    velocities = array(data, "state.velocities", path, (n_states, joints))
    efforts = array(data, "state.efforts", path, (n_states, joints))
    level = array(data, "state.level", path, (n_states, len(tf)))
    pressure = array(data, "state.pressure", path, (n_states, len(tf)))
    planned = array(data, "planned", path, (n, None))
    sent = array(data, "sent", path, (n, planned.shape[1]))
    targets_all = data.get("state.targets")
    if targets_all is None or (targets_all.size and targets_all.shape[0] != n_states):
        raise ConfigError(f"{path}: array 'state.targets' is missing or not one row per state")
    position = array(data, "world.position", path, (n_world, 3))
    quaternion = array(data, "world.quaternion", path, (n_world, 4))
    force = array(data, "world.force", path, (n_world, len(wf)))
    angle = array(data, "world.angle", path, (n_world,))
    gaps = data.get("world.gap", np.zeros((n_world, 0)))
    if gaps.shape != (n_world, len(gf)):
        raise ConfigError(f"{path}: array 'world.gap' has shape {gaps.shape}, expected {n_world}x{len(gf)}")
    header_lists: dict[str, Sequence[Any]] = {
        "watchdog": h.watchdog,
        "flags": h.flags,
        "lost_cycles": h.lost_cycles,
        "errors": h.errors,
    }
    for name, items in header_lists.items():
        if len(items) != n_states:
            raise ConfigError(f"{path}: header {name!r} has {len(items)} entries for {n_states} states")
    expected_states = n + int(h.has_start_state)
    if n_states != expected_states or n_world not in (0, n):
        raise ConfigError(
            f"{path}: {n_states} states and {n_world} world samples for {n} frames "
            f"(expected {expected_states} and 0 or {n})"
        )
    if h.n_frames < n:
        raise ConfigError(f"{path}: header n_frames {h.n_frames} is below the {n} frames streamed")
    states = []
    for i in range(n_states):
        tactile = {
            f: TactileReading(int(level[i, k]), float(pressure[i, k])) for k, f in enumerate(tf) if level[i, k] >= 0
        }
        targets = targets_all[i] if targets_all.size else None
        states.append(
            HandState(
                time=float(data["state.time"][i]),
                positions=positions[i],
                velocities=velocities[i],
                efforts=efforts[i],
                tactile=tactile,
                targets=None if targets is None or np.isnan(targets).all() else targets,
                watchdog=h.watchdog[i],
                lost_cycles=h.lost_cycles[i],
                errors=h.errors[i],
                flags=tuple(h.flags[i]),
            )
        )
    world = [
        WorldSample(
            time=float(t),
            object_position=position[i],
            object_quaternion=quaternion[i],
            contact_forces={f: float(force[i, k]) for k, f in enumerate(wf) if not np.isnan(force[i, k])},
            object_angle=None if np.isnan(angle[i]) else float(angle[i]),
            fingertip_gaps={f: float(gaps[i, k]) for k, f in enumerate(gf) if not np.isnan(gaps[i, k])},
        )
        for i, t in enumerate(data["world.time"])
    ]
    start = states.pop() if h.has_start_state else None
    record = TrialRecord(
        times=data["times"],
        planned=planned,
        sent=sent,
        states=states,
        world=world,
        start_state=start,
        stopped_early=h.stopped_early,
    )
    return SavedTrial(record, h.n_frames, h.meta)


def frame_samples(
    states: Sequence[HandState],
    world: Sequence[WorldSample],
    n_frames: int,
    *,
    axis: Sequence[float] = (0.0, 0.0, 1.0),
    sensor: str = "mujoco",
) -> StateSamples:
    """The state samples of a trial's frames so far (see the module docstring for the signals).

    Args:
        states: the hand state after each frame.
        world: the observer's sample after each frame (may be empty).
        n_frames: frames the trial is planned with (sample ``j`` has progress
            ``(j + 1) / n_frames``).
        axis: the object's own axis in its body frame, for ``object.rotation`` and ``object.tilt``.
        sensor: the observer's name, recorded on the world signals.

    Raises:
        ValueError: world samples present but not one per frame.
    """
    n = len(states)
    if world and len(world) != n:
        raise ValueError(f"world: {len(world)} samples for {n} frames")
    times = np.array([s.time for s in states], dtype=float)
    signals: dict[str, Signal] = {}
    if world:
        quats = np.array([w.object_quaternion for w in world], dtype=float)
        angles = [w.object_angle for w in world]
        if all(a is not None for a in angles):
            rotation = np.unwrap(np.array(angles, dtype=float))
            rotation = rotation - rotation[0]
        else:
            rotation = twist_rotation(quats, np.asarray(axis, dtype=float))
        signals["object.position"] = Signal(
            np.array([w.object_position for w in world], dtype=float), sensor, "position"
        )
        signals["object.rotation"] = Signal(rotation, sensor, "rotation")
        signals["object.tilt"] = Signal(tilt(quats, np.asarray(axis, dtype=float)), sensor, "angle")
        for f in sorted({f for w in world for f in w.contact_forces}):
            force = np.array([w.contact_forces.get(f, 0.0) for w in world], dtype=float)
            signals[f"force.{f}"] = Signal(force, sensor, "force")
            signals[f"contact.{f}"] = Signal(force > 0.0, sensor, "contact")
        for f in sorted({f for w in world for f in w.fingertip_gaps}):
            gap = np.array([w.fingertip_gaps.get(f, np.inf) for w in world], dtype=float)
            signals[f"gap.{f}"] = Signal(gap, sensor, "distance")
    for f in sorted({f for s in states for f in s.tactile}):
        levels = np.array([s.tactile[f].level if f in s.tactile else 0 for s in states], dtype=int)
        signals[f"level.{f}"] = Signal(levels, "tactile", "level")
    return StateSamples(times, frame_progress(n, n_frames), signals)


def trial_samples(record: TrialRecord, n_frames: int | None = None, **kwargs: Any) -> StateSamples:
    """The state samples of a whole trial (``n_frames`` default: the frames streamed).

    Keyword arguments go to :func:`frame_samples`.
    """
    return frame_samples(record.states, record.world, record.n_frames if n_frames is None else n_frames, **kwargs)


class TrialMonitor:
    """Checks a trial stage by stage while the controller streams it; stops it at a failure.

    Pass it as ``on_frame`` to :func:`handio.controller.stream_trial`::

        monitor = TrialMonitor(task, plan.frames)
        record = stream_trial(hand, plan, observer=hand, on_frame=monitor)
        monitor.result().achievement

    Args:
        gist: the script to check against.
        n_frames: the plan's frames.
        stop_at_failure: return False (stop the trial) at the first failed stage.
        **kwargs: passed to :func:`frame_samples` (``axis``, ``sensor``).
    """

    def __init__(self, gist: StateActionGist, n_frames: int, stop_at_failure: bool = True, **kwargs: Any) -> None:
        self.checker = StageChecker(gist, stop_at_failure)
        self.n_frames = n_frames
        self._kwargs = kwargs
        self._states: list[HandState] = []
        self._world: list[WorldSample] = []

    def __call__(self, j: int, state: HandState, sample: WorldSample | None) -> bool:
        """The controller's frame callback; False asks it to stop."""
        self._states.append(state)
        if sample is not None:
            self._world.append(sample)
        self.checker.update(frame_samples(self._states, self._world, self.n_frames, **self._kwargs))
        return not (self.checker.stop_at_failure and self.checker.failed)

    def result(self) -> TrialCheck:
        """The check of the frames seen so far."""
        return self.checker.result()


def trial_object_motion(trial: SavedTrial | TrialRecord, axis: Sequence[float] = (0.0, 0.0, 1.0)) -> ObjectMotion:
    """The object's twist about its own ``axis``, tilt and displacement over a trial's frames.

    Computed from the observer's samples as saved (the object's quaternions and positions; a
    jointed object's joint angle is its twist), not from a learner's log: what ``object.rotation``
    and ``object.tilt`` of :func:`frame_samples` read, in degrees.

    Args:
        trial: a trial read back with :func:`load_trial`, or a record.
        axis: the object's own axis in its body frame (every built-in scene's is z).

    Raises:
        ValueError: the observer's samples hold a non-finite pose.
    """
    record = trial.record if isinstance(trial, SavedTrial) else trial
    world = record.world
    angles = [w.object_angle for w in world]
    return object_motion(
        np.array([w.object_quaternion for w in world], dtype=float).reshape(-1, 4),
        np.array([w.object_position for w in world], dtype=float).reshape(-1, 3),
        axis,
        angles=np.array(angles, dtype=float) if world and all(a is not None for a in angles) else None,
    )


def object_motion_line(trial: SavedTrial | TrialRecord, axis: Sequence[float] = (0.0, 0.0, 1.0)) -> str:
    """One line on how the object moved over a trial (``handio sim``'s summary).

    ``object: twisted -38.6 deg about its axis, tilted up to 52.1 deg (51.3 at the end), moved up
    to 2.6 cm (2.4 at the end)``; ``object: not observed`` without observer samples.
    """
    record = trial.record if isinstance(trial, SavedTrial) else trial
    if not record.world:
        return "object: not observed"
    m = trial_object_motion(record, axis)
    return (
        f"object: twisted {m.twist:+.1f} deg about its axis, tilted up to {m.max_tilt:.1f} deg "
        f"({m.tilt_deg[-1]:.1f} at the end), moved up to {m.max_displacement * 100:.1f} cm "
        f"({m.displacement_m[-1] * 100:.1f} at the end)"
    )


# ---------------------------------------------------------------------------------------------
# State recordings (demonstration sensors)


@dataclass(frozen=True)
class StateRecording:
    """A demonstration's state sensors.

    Attributes:
        streams: signal name -> stream (trackers, camera tracks, ...).
        tactile_times: tactile array sample times, s (empty without arrays).
        tactile: finger -> (N, cells) raw fingertip array values, NaN for lost frames.
        tactile_sensor: the arrays' sensor name.
        meta: free metadata.
    """

    streams: dict[str, Stream]
    tactile_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tactile: dict[str, np.ndarray] = field(default_factory=dict)
    tactile_sensor: str = "tekscan"
    meta: dict[str, Any] = field(default_factory=dict)


def save_state_recording(path: str | Path, recording: StateRecording) -> Path:
    """Write a state recording (``.npz``)."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {}
    for k, s in enumerate(recording.streams.values()):
        arrays[f"stream{k}.times"], arrays[f"stream{k}.values"] = s.times, np.asarray(s.values)
    for f, frames in recording.tactile.items():
        arrays[f"tactile.{f}"] = frames
    arrays["tactile.times"] = recording.tactile_times
    header = {
        "format": STATE_FORMAT,
        "streams": [{"name": n, "sensor": s.sensor, "kind": s.kind} for n, s in recording.streams.items()],
        "tactile": sorted(recording.tactile),
        "tactile_sensor": recording.tactile_sensor,
        "meta": recording.meta,
    }
    atomic_write(path, npz_bytes(arrays, header))
    return path


def load_state_recording(path: str | Path) -> StateRecording:
    """Read a state recording written by :func:`save_state_recording`.

    Raises:
        ConfigError: no such file, not a state recording, or a stream with bad times.
    """
    path = Path(path)
    data, header = open_npz(path, STATE_FORMAT, "state recording")
    h = state_header(header, path)
    streams = {}
    for k, entry in enumerate(h.streams):
        key = f"stream{k}.times"
        times = finite_times(array(data, key, path, (None,)), key, path)
        values = data.get(f"stream{k}.values")
        if values is None or values.ndim not in (1, 2) or len(values) != len(times):
            raise ConfigError(
                f"{path}: stream {entry.name!r}: array 'stream{k}.values' is missing or not one row per time"
            )
        try:
            streams[entry.name] = Stream(times, values, entry.sensor, entry.kind)
        except ValueError as exc:
            raise ConfigError(one_line(f"{path}: stream {entry.name!r}: {exc}")) from None
    tactile_times = finite_times(array(data, "tactile.times", path, (None,)), "tactile.times", path)
    tactile = {f: array(data, f"tactile.{f}", path, (len(tactile_times), None)) for f in h.tactile}
    if tactile and np.any(np.diff(tactile_times) <= 0):
        raise ConfigError(f"{path}: tactile.times does not increase")
    return StateRecording(streams, tactile_times, tactile, h.tactile_sensor, h.meta)


# ---------------------------------------------------------------------------------------------
# Scripts


TRIAL_SIGNALS: dict[str, str] = {
    "object.position": "position",
    "object.rotation": "rotation",
    "object.tilt": "angle",
    **{
        f"{prefix}.{f}": kind
        for prefix, kind in (("force", "force"), ("contact", "contact"), ("gap", "distance"), ("level", "level"))
        for f in FINGERS
    },
}
"""The signals a trial has (the table of the module docstring), name -> kind."""


def load_task(name_or_path: str | Path, *, signals: Mapping[str, str] | None = TRIAL_SIGNALS) -> StateActionGist:
    """Load a state-action gist: a built-in task name (``cylinder_rotation``) or a file.

    A task is checked against trials, so a criterion on a signal no trial has (a typo such as
    ``object.positon``), or on a signal of the wrong kind, is refused here rather than when the
    first trial is checked.

    Args:
        name_or_path: a built-in task name or a ``.yaml``/``.yml``/``.json`` file.
        signals: the signals the criteria may read, name -> kind (default
            :data:`TRIAL_SIGNALS`); None accepts any.

    Raises:
        ConfigError: no such task or file, or a bad field (the message names its path and value).
    """
    text = str(name_or_path)
    p = Path(text)
    if p.suffix in (".yaml", ".yml", ".json") and (p.is_absolute() or p.exists()):
        path = config_path(text)
    else:
        path = config_path("tasks", text if p.suffix in (".yaml", ".yml", ".json") else f"{text}.yaml")
    context = None if signals is None else {"signals": dict(signals)}
    return load_model(StateActionGist, path, context=context)


def save_gist(path: str | Path, gist: StateActionGist) -> Path:
    """Write a state-action gist as YAML (``.yaml``/``.yml``) or JSON (``.json``).

    Raises:
        ConfigError: another suffix.
    """
    path = Path(path)
    if path.suffix in (".yaml", ".yml"):
        text = gist.to_yaml()
    elif path.suffix == ".json":
        text = gist.to_json()
    else:
        raise ConfigError(f"{path}: unknown script format {path.suffix!r}; use .yaml, .yml or .json")
    atomic_write(path, text.encode("utf-8"))
    return path
