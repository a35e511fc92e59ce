"""The frame-streaming controller: Algorithm 3 with the linear joint variation of Eq. 6.1.

A trial is a list of meta-motion commands (finger, normalised start time, the change of each
of that finger's actuators). Frame ``j`` of ``N`` sits at normalised time ``T = j / N``; every
motion active at ``T`` sets its finger's actuators to

    q = q_start(m) + (T - t_start(m)) / (t_end(m) - t_start(m)) * delta(m)        (Eq. 6.1)

where ``t_end(m)`` is the start of the same finger's next motion (or 1) and ``q_start(m)`` is the
hand's pose at the trial start (its current targets where it has them, else its measured pose)
plus the deltas of that finger's earlier motions. Frames go out at a
fixed rate (the thesis: 20 Hz) on the backend's clock and through the hand's safety filter, so the
same code runs a simulated hand faster than real time and a real hand at wall rate.

Interpretation: Algorithm 3 updates a joint only while ``t_start < T < t_end`` (strict), which
leaves a frame that falls exactly on a boundary at the previous frame's value. Here such a frame
takes the value the motion reaches at its end (the limit of Eq. 6.1), so the planned trajectory is
continuous and a finger's last motion completes at ``T = 1``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from handio.config import load_model, resolve_config
from handio.errors import ConfigError
from handio.health import LinkHealth
from handio.interface import HandInterface, WorldObserver
from handio.spec import JOINT_LIMIT_BOUND, FingerName, HandSpec
from handio.types import HandState, WorldSample

# Every numeric field is finite (no NaN, no infinities) and bounded: a trial file's typo is
# refused at load, naming the file, field and value, instead of reaching the hand.
_CHECKED = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

MAX_DELTA = 4 * JOINT_LIMIT_BOUND
"""|delta| bound of one motion, rad: wider than any actuator's range (a coupled J0 spans two
joints, each within +-JOINT_LIMIT_BOUND)."""
MIN_RATE_HZ = 0.01
"""Lowest frame rate, Hz (one frame per 100 s)."""
MAX_RATE_HZ = 10_000.0
"""Highest frame rate, Hz (ten times a 1 kHz control loop)."""
MAX_FRAMES = 1_000_000
"""Most frames in one trial."""
MAX_DURATION = 3600.0
"""Longest trial, s (frames / rate_hz); the thesis's trials last a few seconds."""


class MotionCommand(BaseModel):
    """One meta motion as the controller executes it.

    Attributes:
        finger: ``TH``, ``FF``, ``MF``, ``RF``, ``LF`` (or ``WR``).
        start: normalised start time in [0, 1).
        delta: change of each named actuator over the motion, rad (unnamed: 0). Names with or
            without the hand prefix (``rh_FFJ3`` or ``FFJ3``).
        contact: the fingertip contact wanted during the motion, for adaptive grasping
            (True: touching, False: free, None: don't care). Before a finger's first motion
            starts, adaptive grasping leaves the finger alone (wanting the first motion's
            contact from the trial's start passed fewer cylinder seeds; benchmarks/LEARNING.md).
    """

    model_config = _CHECKED

    finger: FingerName
    start: float = Field(ge=0.0, lt=1.0)
    delta: dict[str, Annotated[float, Field(ge=-MAX_DELTA, le=MAX_DELTA)]] = Field(default_factory=dict)
    contact: bool | None = None


class AdaptiveGrasping(BaseModel):
    """Adaptive grasping control (thesis §6.2, guide §4.4), corrections per frame.

    Contact levels: 0 none, 1-2 touching, 3 medium, ``high_level`` and above high. If a motion
    wants contact and there is none, the finger's closing actuators advance by ``step``; if it
    wants contact and the level is high, or wants none and there is some, they back off by
    ``step``. Corrections accumulate over the trial. Known blind spot (documented by the
    thesis): a finger that must *extend* to reach the object is driven the wrong way.
    """

    model_config = _CHECKED

    step: float = Field(default=0.01, gt=0, le=1.0, description="rad per frame")
    high_level: int = Field(default=4, ge=1, le=5)
    max_correction: float = Field(default=0.5, gt=0, le=MAX_DELTA, description="rad, per actuator")


class TrialPlan(BaseModel):
    """A parameter file: what ``handio sim SCENE --play FILE`` streams."""

    model_config = _CHECKED

    scene: str | None = None
    frames: int = Field(default=100, gt=0, le=MAX_FRAMES, description="N_frame")
    rate_hz: float = Field(default=20.0, ge=MIN_RATE_HZ, le=MAX_RATE_HZ, description="frames per second")
    adaptive: bool = False
    # Non-empty is checked by a validator, not min_length: pydantic adds a min_length error
    # quoting every motion whenever one of them fails, which buries the field that is wrong.
    motions: tuple[MotionCommand, ...]

    @field_validator("rate_hz")
    @classmethod
    def _duration_bounded(cls, rate_hz: float, info: ValidationInfo) -> float:
        # A field validator (not a model one) so that the message names rate_hz and its value.
        frames = info.data.get("frames")
        if frames is not None and frames / rate_hz > MAX_DURATION:
            raise ValueError(
                f"{frames} frames at {rate_hz} Hz last {frames / rate_hz:.0f} s, more than {MAX_DURATION:.0f} s"
            )
        return rate_hz

    @field_validator("motions")
    @classmethod
    def _some_motion(cls, motions: tuple[MotionCommand, ...]) -> tuple[MotionCommand, ...]:
        if not motions:
            raise ValueError("a trial needs at least one motion")
        return motions

    @property
    def duration(self) -> float:
        """Seconds the trial streams for."""
        return self.frames / self.rate_hz


def load_trial_plan(name_or_path: Path | str) -> TrialPlan:
    """Load a parameter file (YAML or JSON): a shipped plan's name (``cylinder_rotation_learned``,
    from ``configs/trials/``) or a file's path.
    """
    return load_model(TrialPlan, resolve_config(name_or_path, "trials", (".yaml", ".yml", ".json")))


@dataclass
class TrialRecord:
    """What happened during a trial, for the learning stage to score.

    Attributes:
        times: time of each frame on the hand's clock, s, shape (F,).
        planned: targets from Eq. 6.1 (plus adaptive corrections), rad, (F, n_actuators).
        sent: targets after the safety filter, rad, (F, n_actuators).
        states: the hand state read after each frame.
        world: the observer's sample after each frame (empty without an observer).
        start_state: the state the trial started from.
        stopped_early: a frame callback asked to stop before the last frame.
        health: the link's health over the trial (None for a hand without a link); while a
            trial runs, ``hand.link_health()`` gives it live.
    """

    times: np.ndarray
    planned: np.ndarray
    sent: np.ndarray
    states: list[HandState]
    world: list[WorldSample] = field(default_factory=list)
    start_state: HandState | None = None
    stopped_early: bool = False
    health: LinkHealth | None = None

    @property
    def n_frames(self) -> int:
        """Frames streamed."""
        return len(self.times)


def _finger_schedule(motions: Sequence[MotionCommand]) -> dict[str, list[tuple[float, float, MotionCommand]]]:
    by_finger: dict[str, list[MotionCommand]] = {}
    for m in sorted(motions, key=lambda m: m.start):
        by_finger.setdefault(m.finger, []).append(m)
    schedule = {}
    for finger, ms in by_finger.items():
        ends = [m.start for m in ms[1:]] + [1.0]
        schedule[finger] = [(m.start, end, m) for m, end in zip(ms, ends)]
    return schedule


def plan_frames(spec: HandSpec, motions: Sequence[MotionCommand], n_frames: int, start: np.ndarray) -> np.ndarray:
    """Targets of frames ``j = 1..n_frames`` by Eq. 6.1 (pure; no hand needed).

    Args:
        spec: the hand (actuator order and finger membership).
        motions: the meta-motion commands.
        n_frames: ``N_frame``.
        start: actuator positions at the trial start, rad.

    Returns:
        Array (n_frames, n_actuators) of targets, rad, before the safety filter.

    Raises:
        ConfigError: a motion names an actuator that is not on its finger.
    """
    t = np.arange(1, n_frames + 1) / n_frames
    frames = np.tile(np.asarray(start, dtype=float), (n_frames, 1))
    fingers = spec.actuator_fingers
    for finger, entries in _finger_schedule(motions).items():
        for t_start, t_end, motion in entries:
            if t_end > t_start:
                progress = np.clip((t - t_start) / (t_end - t_start), 0.0, 1.0)
            else:  # zero-length motion: a step, which the slew limit smooths
                progress = (t >= t_start).astype(float)
            for name, delta in motion.delta.items():
                i = spec.actuator_index(name)
                if fingers[i] != finger:
                    raise ConfigError(
                        f"motion of finger {finger} at start {motion.start}: actuator {name!r} "
                        f"belongs to finger {fingers[i]}"
                    )
                frames[:, i] += progress * delta
    return frames


def _active_contact(schedule: dict[str, list[tuple[float, float, MotionCommand]]], t: float) -> dict[str, bool]:
    wanted = {}
    for finger, entries in schedule.items():
        for t_start, t_end, motion in entries:
            if t_start < t <= t_end and motion.contact is not None:
                wanted[finger] = motion.contact
    return wanted


FrameCallback = Callable[[int, HandState, WorldSample | None], bool]
"""Called after every frame with (frame index, state, world sample); return False to stop."""


def stream_trial(
    hand: HandInterface,
    plan: TrialPlan,
    *,
    observer: WorldObserver | None = None,
    adaptive: AdaptiveGrasping | None = None,
    on_frame: FrameCallback | None = None,
    read_timeout: float = 1.0,
) -> TrialRecord:
    """Stream a trial to a hand on the hand's clock and record what happened.

    Args:
        hand: any backend (MuJoCo, the virtual CAN hand, a real Shadow hand).
        plan: motions, number of frames and frame rate.
        observer: where object pose and contacts come from (the MuJoCo hand is its own).
        adaptive: adaptive grasping settings; used when ``plan.adaptive`` is set (defaults
            apply if None).
        on_frame: called after each frame; returning False ends the trial early (the
            learning stage stops at the first failed stage this way).
        read_timeout: seconds each state read may wait.

    Raises:
        SafetyViolation: a planned target is NaN/inf (or beyond a limit in reject mode).
        DeviceTimeout: the hand stopped answering (``hand.link_health()`` then holds the
            trial's health up to the fault).
    """
    spec = hand.spec
    hand.link_health(reset=True)  # the trial's window starts here, after any warm-up
    start_state = hand.read(read_timeout)
    # A position-controlled grasp is held by targets squeezed beyond the contact pose; starting
    # Eq. 6.1 from the measured pose would relax the grip on the first frame.
    start = start_state.targets if start_state.targets is not None else spec.actuator_positions(start_state.positions)
    planned = plan_frames(spec, plan.motions, plan.frames, start)
    schedule = _finger_schedule(plan.motions)
    settings = (adaptive or AdaptiveGrasping()) if plan.adaptive else None
    correction = np.zeros(spec.n_actuators)
    closing = spec.actuator_closing
    fingers = np.array(spec.actuator_fingers)

    times, wanted_rows, sent_rows, states, world = [], [], [], [], []
    t0 = hand.clock.now()
    period = 1.0 / plan.rate_hz
    state = start_state
    stopped = False
    for j in range(plan.frames):
        hand.clock.sleep_until(t0 + (j + 1) * period)
        if settings is not None:
            t_norm = (j + 1) / plan.frames
            for finger, want in _active_contact(schedule, t_norm).items():
                reading = state.tactile.get(finger)
                if reading is None:
                    continue
                if want and reading.level == 0:
                    direction = 1.0
                elif (want and reading.level >= settings.high_level) or (not want and reading.level > 0):
                    direction = -1.0
                else:
                    continue
                mask = fingers == finger
                correction[mask] += direction * settings.step * closing[mask]
            np.clip(correction, -settings.max_correction, settings.max_correction, out=correction)
        wanted = planned[j] + correction
        sent = hand.command(wanted)
        state = hand.read(read_timeout)
        sample = observer.observe() if observer is not None else None
        times.append(state.time)
        wanted_rows.append(wanted)
        sent_rows.append(sent)
        states.append(state)
        if sample is not None:
            world.append(sample)
        if on_frame is not None and not on_frame(j, state, sample):
            stopped = j < plan.frames - 1
            break
    return TrialRecord(
        times=np.array(times),
        planned=np.array(wanted_rows),
        sent=np.array(sent_rows),
        states=states,
        world=world,
        start_state=start_state,
        stopped_early=stopped,
        health=hand.link_health(),
    )
