"""The trial evaluator: a parameter vector becomes a trial on a hand, checked stage by stage and scored.

3* of Alg. 5 and 7: :func:`plan_from_params` turns a vector (Eq. 6.2) into a
:class:`~handio.controller.TrialPlan`; :class:`TrialEvaluator` streams it on the hand at its
``hand_url`` (any :class:`~handio.interface.HandInterface` URL: ``mujoco://cylinder`` by default,
the same code on ``shadow-can://...``), checks each stage against the task's state-action gist
while the trial runs, stops at the first failed stage (:class:`gist.state.StageChecker`) and
scores it (Eq. 6.3-6.4).

The hands a process's trials run on are held by a :class:`HandCache`: opened on a URL's first
trial, then reused (a trial costs only a reset). An evaluator sent to a worker process (a process
pool, a Dask worker) carries no hands: its cache arrives as that worker thread's own
(:func:`process_hands`), so each worker opens its hand once.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from gist.learn import Score, single_checkpoint_score, staged_score
from gist.params import ParameterSpace
from gist.state import StageChecker, StateActionGist
from handio.controller import MotionCommand, TrialPlan, TrialRecord, stream_trial
from handio.interface import HandInterface, WorldObserver
from handio.recording.trials import frame_samples
from handio.registry import open_hand
from handio.types import HandState, WorldSample


@runtime_checkable
class Resettable(Protocol):
    """A hand that can put itself and the object back at the start (a simulator)."""

    def reset(self, seed: int | None = None) -> HandState: ...  # noqa: D102


class HandCache:
    """Open hands by URL: opened on first use, reused across trials, closed by :meth:`close`.

    A cache that is pickled (sent to a pool or Dask worker with its evaluator) arrives as the
    receiving thread's own cache (:func:`process_hands`): open hands never travel, and the
    worker keeps its hand across the evaluator's many deliveries. Hands are not thread-safe, so
    each thread has its own.
    """

    def __init__(self) -> None:
        self._hands: dict[str, HandInterface] = {}

    def get(self, url: str) -> HandInterface:
        """The hand at ``url``, opened on first use.

        Raises:
            ConfigError: a bad URL; the backend's errors when the hand cannot open.
        """
        hand = self._hands.get(url)
        if hand is None:
            hand = self._hands[url] = open_hand(url)
        return hand

    def close(self) -> None:
        """Close every hand (a later :meth:`get` opens it again)."""
        hands, self._hands = list(self._hands.values()), {}
        for hand in hands:
            hand.close()

    def __enter__(self) -> HandCache:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __reduce__(self) -> tuple[Any, tuple[()]]:
        return process_hands, ()


_THREAD = threading.local()


def process_hands() -> HandCache:
    """This thread's shared hand cache (the default of every evaluator, and what a pickled
    cache becomes in a worker).
    """
    cache = getattr(_THREAD, "hands", None)
    if cache is None:
        cache = _THREAD.hands = HandCache()
    return cache


@dataclass(frozen=True)
class TrialSettings:
    """How a parameter vector becomes a trial.

    Attributes:
        hand_url: where the hand is (``mujoco://cylinder``; a hardware URL on a real hand).
        frames: ``N_frame`` of the trial.
        rate_hz: frames per second (the thesis: 20).
        adaptive: adaptive grasping control (§6.2) during the trial.
        seed: the simulator's reset seed (the same for every trial: a run is deterministic).
        hold_radius: for the single-checkpoint evaluation, the object counts as held while within
            this distance of its start, m.
    """

    hand_url: str
    frames: int = 60
    rate_hz: float = 20.0
    adaptive: bool = False
    seed: int = 0
    hold_radius: float = 0.05


def wanted_contact(script: StateActionGist, finger: str, t: float) -> bool | None:
    """The contact a finger's motion starting at normalised time ``t`` wants (for §6.2).

    Read from the stage that holds ``t``: a ``contact`` criterion on the finger wants its
    ``touching``; a ``contact_force`` one with a lower bound above 0 wants touching; otherwise
    (no criterion, or a contact change, whose direction adaptive grasping cannot follow) the
    motion does not care.
    """
    k = min(int(np.searchsorted(script.ends, t, side="right")), len(script.stages) - 1)
    for c in script.stages[k].criteria:
        if getattr(c, "finger", None) != finger:
            continue
        if c.kind == "contact":
            return bool(c.touching)
        if c.kind == "contact_force" and c.lower > 0:
            return True
    return None


def plan_from_params(
    space: ParameterSpace, x: np.ndarray, settings: TrialSettings, scene: str | None, script: StateActionGist
) -> TrialPlan:
    """The parameter file of a vector: what the trial streams and ``handio sim --play`` replays.

    Each motion carries the contact its stage wants (:func:`wanted_contact`), which adaptive
    grasping follows when ``settings.adaptive`` is on.
    """
    motions = tuple(
        MotionCommand(
            finger=m.finger,  # type: ignore[arg-type]  # a finger code of the hand's (gist.params checks it)
            start=m.start,
            delta=m.delta,  # type: ignore[arg-type]
            contact=wanted_contact(script, m.finger, m.start),
        )
        for m in space.decode(x)
    )
    return TrialPlan(
        scene=scene, frames=settings.frames, rate_hz=settings.rate_hz, adaptive=settings.adaptive, motions=motions
    )


@dataclass(frozen=True)
class TrialEvaluator:
    """3* of Alg. 5 and 7: run one trial of a parameter vector and score it (picklable).

    Attributes:
        space: the parameter vector's meaning.
        script: the task's state-action gist, its stage ends on the trial's [0, 1].
        settings: trial settings, the hand's URL among them.
        scene: scene name written into parameter files.
        stop_at_failure: stop the trial at the first failed stage (the thesis does).
        hands: where the hand is opened and kept (default: this thread's :func:`process_hands`).
    """

    space: ParameterSpace
    script: StateActionGist
    settings: TrialSettings
    scene: str | None = None
    stop_at_failure: bool = True
    hands: HandCache = field(default_factory=process_hands, compare=False, repr=False)

    @property
    def hand(self) -> HandInterface:
        """The hand the trials run on (opened on first use)."""
        return self.hands.get(self.settings.hand_url)

    def __call__(self, x: np.ndarray) -> Score:
        """``S_t`` of one trial (Eq. 6.3-6.4)."""
        return self.run(x)[0]

    def _start(self, x: np.ndarray) -> tuple[HandInterface, TrialPlan]:
        hand = self.hand
        if isinstance(hand, Resettable):
            hand.reset(self.settings.seed)
        return hand, plan_from_params(self.space, x, self.settings, self.scene, self.script)

    def run(self, x: np.ndarray) -> tuple[Score, TrialRecord]:
        """Run a trial; return its score and its record."""
        hand, plan = self._start(x)
        checker = StageChecker(self.script, stop_at_failure=self.stop_at_failure)
        observer = hand if isinstance(hand, WorldObserver) else None
        n = plan.frames
        ends = self.script.ends
        states: list[HandState] = []
        world: list[WorldSample] = []
        checked = 0

        def on_frame(j: int, state: HandState, sample: WorldSample | None) -> bool:
            nonlocal checked
            states.append(state)
            if sample is not None:
                world.append(sample)
            # build the samples only at checking moments: per frame would cost O(N^2)
            if checked < len(ends) and (j + 1) / n >= ends[checked] - 1e-9:
                checked += len(checker.update(frame_samples(states, world, n)))
            return not (checker.done and checker.failed)

        record = stream_trial(hand, plan, observer=observer, on_frame=on_frame)
        if not checker.done:
            checker.update(frame_samples(states, world, n))
        check = checker.result()
        score = staged_score(
            [r.passed for r in check.stages],
            [r.fraction for r in check.stages],
            self.space.stage_dims().tolist(),
            frames=record.n_frames,
            closeness=[r.closeness for r in check.stages],
        )
        return score, record

    def held_score(self, x: np.ndarray) -> float:
        """The thesis's single-checkpoint evaluation: the share of the trial before the object
        left ``hold_radius`` of its start (§6.3.2, "how long the object is stably kept in hand").
        """
        hand, plan = self._start(x)
        record = stream_trial(hand, plan, observer=hand if isinstance(hand, WorldObserver) else None)
        pos = np.array([w.object_position for w in record.world])
        held = np.linalg.norm(pos - pos[0], axis=1) <= self.settings.hold_radius
        return single_checkpoint_score(held)
