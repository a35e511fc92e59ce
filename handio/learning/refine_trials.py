"""What a refinement session refines and how its trials are scored (thesis Chapter 7).

A parameter file's refinable values are the joint-angle changes of its motions (the thesis
changes one finger's opening or closing movement per trial, Sec. 7.2.5); start times stay as
learned. Bounds are the one-sided bounds a motion's direction implies (1* of Alg. 5):
``[0, J_up - J_now]`` for a joint that the motion increases, ``[J_lo - J_now, 0]`` for one it
decreases, with ``J_now`` the actuator's planned value at the motion's start; a zero change
gets the two-sided range.

Trials are scored as learning scores them (Eq. 6.3-6.4, :func:`gist.learn.staged_score`): the
same script on the trial's [0, 1] and the same parameters per stage, so a refinement's ``S_t``
and a learning run's are one scale. A learning run assigns its parameters to stages by the
demonstration's start times (:mod:`gist.params`), which a parameter file no longer holds:
:func:`learning_scoring` rebuilds them from the task's gist; :func:`plan_scoring` falls back to
the plan's own start times for a task file that no learning task names.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gist.action import ActionGist
from gist.human_reward_repair import stage_influence
from gist.learn import staged_score
from gist.state import StateActionGist, check_trial
from handio.controller import MotionCommand, TrialPlan, stream_trial
from handio.interface import HandInterface, WorldObserver
from handio.learning.refine import TrialOutcome, tactile_score
from handio.spec import HandSpec

MIN_WIDTH_DEG = 2.0
"""Sec. 7.2.1: a parameter is moved while its bounds (or, repairing, its step) exceed this."""


@dataclass(frozen=True)
class PlanParameters:
    """The angle parameters of a parameter file, with their bounds.

    Attributes:
        keys: (motion index, actuator name) of each parameter.
        values: the changes, rad.
        lower, upper: their bounds, rad.
        names: labels such as ``m3 FF rh_FFJ3``.
        starts: each parameter's motion start, normalised trial time.
    """

    keys: tuple[tuple[int, str], ...]
    values: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    names: tuple[str, ...]
    starts: np.ndarray

    def apply(self, plan: TrialPlan, x: np.ndarray) -> TrialPlan:
        """The plan with its angle changes replaced by ``x``."""
        motions = [dict(m.delta) for m in plan.motions]
        for (i, name), value in zip(self.keys, x):
            motions[i][name] = float(value)
        return plan.model_copy(
            update={"motions": tuple(m.model_copy(update={"delta": d}) for m, d in zip(plan.motions, motions))}
        )


def plan_parameters(plan: TrialPlan, spec: HandSpec, start: np.ndarray) -> PlanParameters:
    """The refinable parameters of a plan and their one-sided bounds (module docstring).

    Args:
        plan: the parameter file.
        spec: the hand (actuator limits).
        start: the actuator targets the trial starts from, rad.
    """
    keys, values, lower, upper, names, starts = [], [], [], [], [], []
    order = sorted(range(len(plan.motions)), key=lambda i: plan.motions[i].start)
    # A measured pose can sit a hair outside a limit (sensor noise); plan from inside them.
    now = np.clip(np.asarray(start, dtype=float), spec.actuator_lower, spec.actuator_upper)
    for i in order:
        motion: MotionCommand = plan.motions[i]
        for name, delta in motion.delta.items():
            a = spec.actuator_index(name)
            room_up = spec.actuator_upper[a] - now[a]
            room_down = spec.actuator_lower[a] - now[a]
            lo, up = (0.0, room_up) if delta > 0 else (room_down, 0.0) if delta < 0 else (room_down, room_up)
            keys.append((i, name))
            values.append(float(np.clip(delta, lo, up)))
            lower.append(min(lo, 0.0))
            upper.append(max(up, 0.0))
            names.append(f"m{i} {motion.finger} {spec.actuator_names[a]}")
            starts.append(motion.start)
            now[a] += values[-1]
    return PlanParameters(
        tuple(keys), np.array(values), np.array(lower), np.array(upper), tuple(names), np.array(starts)
    )


def stage_dims(plan: TrialPlan, ends: np.ndarray, spec: HandSpec) -> list[int]:
    """Parameters per stage of a parameter file by its own start times, for ``S_b`` of Eq. 6.4.

    A motion carries ``1 + L_joint(finger)`` parameters (Eq. 6.2) and belongs to the first
    stage whose checkpoint lies after its start. A learning run counted them by the
    demonstration's start times instead (:func:`learning_scoring`).
    """
    dims = [0] * len(ends)
    for motion in plan.motions:
        k = min(int(np.searchsorted(ends, motion.start, side="right")), len(ends) - 1)
        dims[k] += 1 + len(spec.finger_actuators(motion.finger))
    return dims


@dataclass(frozen=True)
class Scoring:
    """How trials are scored: the script and ``S_b``'s parameters per stage (Eq. 6.4).

    Attributes:
        script: the state-action gist, its stage ends on the trial's [0, 1].
        dims: parameters per stage.
        scale: where ``dims`` come from, for messages (``learning`` or ``plan``).
    """

    script: StateActionGist
    dims: tuple[int, ...]
    scale: str

    @property
    def max_score(self) -> float:
        """``S_t`` of a trial that passes every stage with every sample."""
        return float(sum(self.dims) + 1)


def learning_scoring(task: str, action: ActionGist) -> Scoring:
    """The scoring of the learning run of ``task`` (a :data:`handio.learning.TASKS` name) on
    ``action``, its gist: the same script and stage parameters as :class:`handio.learning.TrialEvaluator`.

    Raises:
        ConfigError: unknown task, or a gist that does not fit it.
    """
    from handio.learning import setup_task

    setup = setup_task(task, action)
    return Scoring(setup.evaluator.script, tuple(int(n) for n in setup.space.stage_dims()), "learning")


def plan_scoring(task: str, plan: TrialPlan, spec: HandSpec) -> Scoring:
    """Scoring for a task file by the plan's own start times (:func:`stage_dims`).

    Raises:
        ConfigError: the task file cannot be read.
    """
    from handio.recording.trials import load_task

    script = load_task(task)
    return Scoring(script, tuple(stage_dims(plan, script.ends, spec)), "plan")


class PlanTrials:
    """Runs a parameter vector on a hand: a :data:`handio.learning.refine.TrialRunner`.

    Args:
        hand: any backend.
        plan: the parameter file whose angle changes are replaced.
        parameters: which values the vector holds.
        scoring: how trials are scored (needs a hand that observes its world, the simulator);
            None on a hand that cannot: only the tactile score.
        seed: the simulator's reset seed between trials (a real hand is reset by a person).
    """

    def __init__(
        self,
        hand: HandInterface,
        plan: TrialPlan,
        parameters: PlanParameters,
        scoring: Scoring | None,
        seed: int = 0,
    ) -> None:
        self.hand, self.plan, self.parameters, self.scoring, self.seed = hand, plan, parameters, scoring, seed
        self.observer = hand if isinstance(hand, WorldObserver) else None

    def influence(self) -> np.ndarray | None:
        """Each parameter's share of each stage (:func:`gist.human_reward_repair.stage_influence`)."""
        if self.scoring is None:
            return None
        return stage_influence(self.parameters.starts, self.scoring.script.ends)

    def __call__(self, x: np.ndarray) -> TrialOutcome:
        """Run one trial and score it."""
        reset = getattr(self.hand, "reset", None)
        if callable(reset):
            reset(self.seed)
        plan = self.parameters.apply(self.plan, x)
        record = stream_trial(self.hand, plan, observer=self.observer)
        tactile = tactile_score(record)
        if self.scoring is None or not record.world:
            return TrialOutcome(tactile=tactile)
        from handio.recording.trials import trial_samples

        check = check_trial(self.scoring.script, trial_samples(record, plan.frames))
        score = staged_score(
            [r.passed for r in check.stages],
            [r.fraction for r in check.stages],
            self.scoring.dims,
            frames=record.n_frames,
            closeness=[r.closeness for r in check.stages],
        )
        return TrialOutcome(
            tactile=tactile,
            hidden=score.total,
            details={"stages": f"{check.n_passed}/{check.n_stages}", "S_t": round(score.total, 3)},
            closeness=score.closeness,
            stage=check.first_failed_stage,
            passed=check.passed,
            max_score=self.scoring.max_score,
        )
