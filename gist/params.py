"""Control parameters from an action gist: Eq. 6.2, the glove-to-robot map and the bounds 1*.

The meta motions of a gist, sorted by start time, each give ``1 + L_joint(finger)``
parameters (thesis §6.3.1): a normalised start time in [0, 1] and one joint change per robot
actuator of the finger (``L_joint = {TH: 5, FF: 3, MF: 3, RF: 3, LF: 4}`` on a Shadow hand,
whose J0 drives the coupled J1 + J2), so

    d_m = sum_i (1 + L_joint(finger_i))                                             (Eq. 6.2)

Idle motions (label 9) keep their angle parameters in the vector as dummies (always 0), and
only their start time is searched.

Initial values come from the demonstration's channel changes through a
:class:`GloveToRobotMap` (thesis §6.3.1, four rules, kept as configuration in
``configs/glove_to_hand/glove_to_shadow.yaml``): uncalibrated raw counts scaled by a nominal gain, since
only a good start is needed.

Bounds (guide §4.5): a meta motion fixes the sign of each joint change, so an angle parameter
lives in ``[0, J_up - J_now]`` (joint increases) or ``[J_lo - J_now, 0]`` (decreases), the
one-sided bounds 1* of Alg. 5 and 7; the conventional bounds of Alg. 4 and 6 are the two-sided
``[J_lo - J_now, J_up - J_now]``. A parameter is always the *signed* change, so one decoder
serves both bound kinds (the thesis writes the one-sided box as ``[0, A_lim]`` on the magnitude;
the two are the same set).

Interpretations (the thesis is silent or ambiguous):

* ``J_now`` of a motion is the start pose plus the initial changes of that finger's earlier
  motions, each clipped to its own bounds: fixed boxes are needed for the optimisers, and the
  parameters that would define ``J_now`` exactly are themselves being searched.
* A parameter's *stage* is the first stage whose checkpoint lies after the motion's start in
  the demonstration (its influence begins there, so that checkpoint is the first that can
  prove it). The assignment is fixed by the demonstration, not moved by the searched start
  times, so the active dimensions of 2* depend only on how many stages passed.
* The gist's order of motions is kept (§6.3.1 "we assume the order of meta motions to be
  correct"): decoding makes each finger's start times non-decreasing in gist order.
* Leading idle motions (a finger that has not begun) are dropped: the controller holds a
  finger without an active motion anyway, so they would only add dummy parameters.

Everything here is pure: the robot's joints and the map arrive as plain data.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from gist.action import FINGERS, IDLE, ActionGist, MetaMotion

CHANNELS: tuple[str, ...] = ("v1", "v2", "v3", "v4")
"""The glove channels of a finger (guide §1.1): DIP, PIP, abduction (thumb rotation), MCP."""

# Required sign of v3 (abduction) and v4 (MCP) per kinetic label (Fig. 3.4, guide §1.2), and
# the open/close sign that v1 and v2 follow. Zero satisfies both signs, so 0 is in every box.
_V3_SIGN = {1: 1, 2: -1, 3: -1, 4: 1, 5: 1, 6: -1, 7: -1, 8: 1}
_V4_SIGN = {1: 1, 2: 1, 3: -1, 4: -1, 5: 1, 6: 1, 7: -1, 8: -1}
_CLOSING = {1: -1, 2: -1, 3: -1, 4: -1, 5: 1, 6: 1, 7: 1, 8: 1}

BoundKind = Literal["signed", "two_sided", "fixed"]


def channel_sign(label: int, channel: str) -> int:
    """The sign meta motion ``label`` (1..8) requires of a glove channel (+1 or -1).

    Raises:
        ValueError: idle or unknown label, or unknown channel.
    """
    if label not in _CLOSING:
        raise ValueError(f"label: {label!r} is not a kinetic meta motion 1..8")
    if channel in ("v1", "v2"):
        return _CLOSING[label]
    if channel == "v3":
        return _V3_SIGN[label]
    if channel == "v4":
        return _V4_SIGN[label]
    raise ValueError(f"channel: {channel!r} is not one of {CHANNELS}")


@dataclass(frozen=True)
class ActuatorSource:
    """Where one robot actuator's change comes from (one row of the §6.3.1 map).

    Attributes:
        actuator: robot actuator without hand prefix, e.g. ``FFJ0``.
        channels: glove channels of the same finger whose changes add up to this actuator's
            change (``FFJ0 = J1 + J2`` takes DIP ``v1`` and PIP ``v2``); empty: initial 0.
        sign: +1 if the robot joint increases when the glove channels increase, else -1.
        bound: ``signed`` takes the sign the meta motion implies for the first channel
            (1*), ``two_sided`` searches both directions, ``fixed`` keeps 0 and is not searched
            (rule 4: LFJ5).
    """

    actuator: str
    channels: tuple[str, ...] = ()
    sign: int = 1
    bound: BoundKind = "signed"

    def __post_init__(self) -> None:
        for c in self.channels:
            if c not in CHANNELS:
                raise ValueError(f"map {self.actuator}.channels: {c!r} is not one of {CHANNELS}")
        if self.sign not in (1, -1):
            raise ValueError(f"map {self.actuator}.sign: {self.sign!r} is not +1 or -1")
        if self.bound not in ("signed", "two_sided", "fixed"):
            raise ValueError(f"map {self.actuator}.bound: {self.bound!r} is not signed|two_sided|fixed")
        if self.bound == "signed" and not self.channels:
            raise ValueError(f"map {self.actuator}.bound: 'signed' needs at least one channel")


@dataclass(frozen=True)
class GloveToRobotMap:
    """The glove-to-robot joint map of §6.3.1 (guide §4.2).

    Attributes:
        counts_per_degree: raw glove counts per degree, the nominal uncalibrated gain.
        fingers: finger -> the sources of its actuators, in the robot's actuator order.
    """

    counts_per_degree: float
    fingers: Mapping[str, tuple[ActuatorSource, ...]]

    def __post_init__(self) -> None:
        if not self.counts_per_degree > 0:
            raise ValueError(f"map counts_per_degree: {self.counts_per_degree!r} must be > 0")
        for finger in self.fingers:
            if finger not in FINGERS:
                raise ValueError(f"map fingers: {finger!r} is not one of {FINGERS}")

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> GloveToRobotMap:
        """Build from plain data (the YAML file's content).

        Raises:
            ValueError: a missing or bad field (named in the message).
        """
        try:
            fingers = {
                str(f): tuple(
                    ActuatorSource(
                        actuator=str(name),
                        channels=tuple(entry.get("channels", ())),
                        sign=int(entry.get("sign", 1)),
                        bound=entry.get("bound", "signed"),
                    )
                    for name, entry in acts.items()
                )
                for f, acts in data["fingers"].items()  # type: ignore[attr-defined]
            }
            return cls(float(data["counts_per_degree"]), fingers)  # type: ignore[arg-type]
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"glove-to-robot map: bad or missing field: {exc!r}") from exc

    def l_joint(self, finger: str) -> int:
        """``L_joint(finger)`` of Eq. 6.2: the number of robot actuators of the finger."""
        return len(self.fingers[finger])


@dataclass(frozen=True)
class RobotJoints:
    """The robot actuators the parameters address, as plain data.

    Attributes:
        lower: actuator name (no prefix) -> lower limit, rad.
        upper: actuator name -> upper limit, rad.
        start: actuator name -> position at the trial start (the grasp), rad.
    """

    lower: Mapping[str, float]
    upper: Mapping[str, float]
    start: Mapping[str, float]


class MotionLike(Protocol):
    """What :meth:`ParameterSpace.encode` reads of a motion command (a parameter file's motions,
    a :class:`MotionParams`): its finger, normalised start and actuator deltas, rad.
    """

    @property
    def finger(self) -> str: ...  # noqa: D102

    @property
    def start(self) -> float: ...  # noqa: D102

    @property
    def delta(self) -> Mapping[str, float]: ...  # noqa: D102


@dataclass(frozen=True)
class MotionParams:
    """One decoded meta motion, ready for the frame-streaming controller.

    Attributes:
        finger: finger code.
        label: meta motion label (9: idle).
        start: normalised start time in [0, 1).
        delta: actuator (no prefix) -> change over the motion, rad.
    """

    finger: str
    label: int
    start: float
    delta: dict[str, float]


@dataclass(frozen=True)
class ParameterSpace:
    """The parameter vector of Eq. 6.2 with its bounds, initial values and stages.

    Attributes:
        motions: the gist's meta motions the vector encodes, in order (sorted by start).
        names: one name per dimension, ``"3:RF1.start"``, ``"3:RF1.RFJ0"``.
        motion_of: per dimension, the index of its motion.
        actuator: per dimension, the actuator name ('' for a start time).
        is_time: per dimension, True for a start time.
        searchable: per dimension, False for the dummies of idle motions and fixed joints.
        stage: per dimension, the stage (0-based) whose checkpoint first proves it.
        x0: initial values from the demonstration (start times normalised, angles rad).
        gist_lower, gist_upper: the one-sided bounds 1* the meta motions imply.
        conventional_lower, conventional_upper: the two-sided bounds of Alg. 4 and 6.
        n_stages: number of stages.
    """

    motions: tuple[MetaMotion, ...]
    names: tuple[str, ...]
    motion_of: np.ndarray
    actuator: tuple[str, ...]
    is_time: np.ndarray
    searchable: np.ndarray
    stage: np.ndarray
    x0: np.ndarray
    gist_lower: np.ndarray
    gist_upper: np.ndarray
    conventional_lower: np.ndarray
    conventional_upper: np.ndarray
    n_stages: int

    @property
    def dim(self) -> int:
        """``d_m`` of Eq. 6.2, dummies included."""
        return len(self.names)

    def bounds(self, kind: Literal["gist", "conventional"]) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of one kind (``gist``: 1*; ``conventional``: Alg. 4).

        Raises:
            ValueError: unknown kind.
        """
        if kind == "gist":
            return self.gist_lower, self.gist_upper
        if kind == "conventional":
            return self.conventional_lower, self.conventional_upper
        raise ValueError(f"bounds kind: {kind!r} is not 'gist' or 'conventional'")

    def stage_dims(self) -> np.ndarray:
        """Parameters per stage (dummies included): the increments of ``S_b`` (Eq. 6.4)."""
        return np.bincount(self.stage, minlength=self.n_stages)

    def decode(self, x: np.ndarray) -> list[MotionParams]:
        """The meta-motion commands a parameter vector stands for.

        Start times are clipped to [0, 1) and made non-decreasing per finger in gist order,
        so the controller runs the motions in the demonstrated order.

        Raises:
            ValueError: ``x`` has the wrong length or is not finite.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.dim,):
            raise ValueError(f"x: shape {x.shape}, expected ({self.dim},)")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"x: not finite at dimensions {np.flatnonzero(~np.isfinite(x)).tolist()}")
        latest = dict.fromkeys(FINGERS, 0.0)
        out = []
        for i, m in enumerate(self.motions):
            dims = np.flatnonzero(self.motion_of == i)
            t = float(np.clip(x[dims[0]], 0.0, np.nextafter(1.0, 0.0)))
            t = max(t, latest[m.finger])
            latest[m.finger] = t
            delta = {self.actuator[d]: float(x[d]) for d in dims[1:] if m.label != IDLE}
            out.append(MotionParams(m.finger, m.label, t, delta))
        return out

    def encode(self, motions: Sequence[MotionLike]) -> np.ndarray:
        """The parameter vector of meta-motion commands, one per motion of the space in its
        order (the inverse of :meth:`decode`; a parameter file's ``motions`` qualify).

        An actuator a command does not name changes by 0, as the controller reads it; idle
        motions keep their dummies. Actuator names may carry the hand prefix (``rh_FFJ3``).

        Raises:
            ValueError: a different number of motions, a motion on another finger than the
                space's, or an actuator that is not a parameter of its motion.
        """
        if len(motions) != len(self.motions):
            raise ValueError(f"motions: {len(motions)} commands for a space of {len(self.motions)} motions")
        x = self.x0.copy()
        for i, (m, cmd) in enumerate(zip(self.motions, motions)):
            if cmd.finger != m.finger:
                raise ValueError(f"motions[{i}].finger: {cmd.finger!r}, but motion {i} of the gist is on {m.finger}")
            dims = np.flatnonzero(self.motion_of == i)
            x[dims[0]] = cmd.start
            if m.label == IDLE:
                continue
            delta = {name.split("_", 1)[-1]: float(v) for name, v in cmd.delta.items()}
            unknown = sorted(set(delta) - {self.actuator[d] for d in dims[1:]})
            if unknown:
                raise ValueError(f"motions[{i}].delta: {unknown} are not actuators of the {m.finger} motion")
            for d in dims[1:]:
                x[d] = delta.get(self.actuator[d], 0.0)
        return x


def select_motions(gist: ActionGist, fingers: Sequence[str], window: tuple[int, int]) -> list[MetaMotion]:
    """The meta motions a task learns: the task's fingers, completed inside the window.

    Interpretation: a motion counts when it starts at or after ``f0`` and completes by the
    last checking moment ``f1`` (its last frame is before ``f1``). A motion still running at
    the last check (the release that follows the twist) could not be proved by any
    checkpoint (§6.3.2: parameters are proved by the criteria after them), and Fig. 6.8
    counts the thumb's motions "up to" a moment defined by the thumb completing meta motion 7.

    Args:
        gist: the chosen (most popular) action gist.
        fingers: fingers taking part (the cylinder task leaves the little finger out, §6.4.1).
        window: glove frames ``(f0, f1)``: motions with ``f0 <= start`` and ``end < f1``.

    Returns:
        Motions sorted by start (then finger order), leading idle motions dropped.

    Raises:
        ValueError: an unknown finger or an empty window.
    """
    t0, t1 = window
    if not t1 > t0:
        raise ValueError(f"window: end {t1} must be after start {t0}")
    chosen: list[MetaMotion] = []
    for f in fingers:
        if f not in FINGERS:
            raise ValueError(f"fingers: {f!r} is not one of {FINGERS}")
        ms = [m for m in gist.motions.get(f, ()) if t0 <= m.start and m.end < t1]
        while ms and ms[0].label == IDLE:
            ms.pop(0)
        chosen += ms
    return sorted(chosen, key=lambda m: (m.start, FINGERS.index(m.finger)))


def build_parameter_space(
    motions: Sequence[MetaMotion],
    glove_map: GloveToRobotMap,
    joints: RobotJoints,
    window: tuple[int, int],
    stage_ends: Sequence[float],
) -> ParameterSpace:
    """Eq. 6.2 vector, initial values (§6.3.1 map) and bounds (1* and Alg. 4) of a gist.

    Args:
        motions: the motions to encode (:func:`select_motions`), sorted by start.
        glove_map: glove-to-robot map.
        joints: robot actuator limits and start pose, rad.
        window: glove frames ``(f0, f1)`` mapped onto the trial's normalised [0, 1]: a motion
            starting at frame ``f`` starts at ``(f - f0) / (f1 - f0)``, the progress of
            :class:`gist.state.MotionAnchor`.
        stage_ends: normalised demonstration time of each stage checkpoint, increasing; the
            last stage also takes every motion after the last checkpoint.

    Raises:
        ValueError: a finger missing from the map, an actuator missing from ``joints``, or
            bad stage ends.
    """
    t0, t1 = window
    ends = np.asarray(stage_ends, dtype=float)
    if ends.size == 0 or np.any(np.diff(ends) < 0):
        raise ValueError(f"stage_ends: {list(ends)} must be a non-empty increasing sequence")
    scale_rad = np.radians(1.0 / glove_map.counts_per_degree)
    names, motion_of, actuator, is_time, searchable, stage = [], [], [], [], [], []
    x0: list[float] = []
    glo: list[float] = []
    gup: list[float] = []
    clo: list[float] = []
    cup: list[float] = []
    now: dict[str, float] = {}
    for i, m in enumerate(motions):
        if m.finger not in glove_map.fingers:
            raise ValueError(f"motion {i} ({m.finger}{m.label}): finger {m.finger!r} is not in the map")
        t_norm = float(np.clip((m.start - t0) / (t1 - t0), 0.0, 1.0))
        k = min(int(np.searchsorted(ends, t_norm, side="right")), ends.size - 1)
        tag = f"{i}:{m.finger}{m.label}"
        names.append(f"{tag}.start")
        motion_of.append(i)
        actuator.append("")
        is_time.append(True)
        searchable.append(True)
        stage.append(k)
        x0.append(t_norm)
        for column, value in ((glo, 0.0), (gup, 1.0), (clo, 0.0), (cup, 1.0)):
            column.append(value)
        for src in glove_map.fingers[m.finger]:
            a = src.actuator
            if a not in joints.lower or a not in joints.upper or a not in joints.start:
                raise ValueError(f"map actuator {a!r} (finger {m.finger}) is not among the robot joints")
            j_now = now.get(a, joints.start[a])
            lo, up = joints.lower[a] - j_now, joints.upper[a] - j_now
            idle = m.label == IDLE
            if idle or src.bound == "fixed":
                b_lo = b_up = c_lo = c_up = 0.0
            else:
                c_lo, c_up = lo, up
                if src.bound == "signed":
                    s = src.sign * channel_sign(m.label, src.channels[0])
                    b_lo, b_up = (0.0, max(up, 0.0)) if s > 0 else (min(lo, 0.0), 0.0)
                else:
                    b_lo, b_up = lo, up
            change = sum(m.delta[CHANNELS.index(c)] for c in src.channels) * src.sign * scale_rad
            init = float(np.clip(change, b_lo, b_up))
            now[a] = j_now + init
            names.append(f"{tag}.{a}")
            motion_of.append(i)
            actuator.append(a)
            is_time.append(False)
            searchable.append(not idle and src.bound != "fixed")
            stage.append(k)
            x0.append(init)
            for column, value in ((glo, b_lo), (gup, b_up), (clo, c_lo), (cup, c_up)):
                column.append(value)
    return ParameterSpace(
        motions=tuple(motions),
        names=tuple(names),
        motion_of=np.array(motion_of, dtype=int),
        actuator=tuple(actuator),
        is_time=np.array(is_time, dtype=bool),
        searchable=np.array(searchable, dtype=bool),
        stage=np.array(stage, dtype=int),
        x0=np.array(x0),
        gist_lower=np.array(glo),
        gist_upper=np.array(gup),
        conventional_lower=np.array(clo),
        conventional_upper=np.array(cup),
        n_stages=int(ends.size),
    )
