"""``handio refine``: refine a learned skill on a hand with "better / worse / equal" (Chapter 7).

::

    handio refine PARAMS --hand URL [--task TASK] [--teacher human|oracle] --session DIR

PARAMS is a parameter file (a learned ``best_plan.yaml``, or any file ``handio sim --play``
plays). The refined parameters are written in the same format (``--out``). The session is
resumable: run the same command again after ``q`` or an interruption; a session resumed with
another plan, hand, task or learner settings is refused (``--force`` starts it over).

What is refined: the joint-angle change of every motion (the thesis changes one finger's
opening or closing movement per trial, Sec. 7.2.5); start times stay as learned. Bounds are the
one-sided bounds a motion's direction implies (guide §4.5): ``[0, J_up - J_now]`` for a joint
that the motion increases, ``[J_lo - J_now, 0]`` for one it decreases, with ``J_now`` the
actuator's planned value at the motion's start; a zero change gets the two-sided range.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from gist.human_reward import HumanRewardLearner
from handio.cli_args import fraction, positive_float, positive_int
from handio.controller import MotionCommand, TrialPlan, load_trial_plan, plan_frames, stream_trial
from handio.errors import ConfigError
from handio.files import atomic_write, check_output
from handio.interface import HandInterface, WorldObserver
from handio.learning.refine import (
    ScriptedTeacher,
    SessionIdentity,
    TerminalTeacher,
    TrialOutcome,
    run_session,
    tactile_score,
)
from handio.registry import open_hand
from handio.spec import HandSpec

MIN_WIDTH_DEG = 2.0
"""Sec. 7.2.1: a parameter is moved while its bounds are wider than this."""


@dataclass(frozen=True)
class PlanParameters:
    """The angle parameters of a parameter file, with their bounds.

    Attributes:
        keys: (motion index, actuator name) of each parameter.
        values: the changes, rad.
        lower, upper: their bounds, rad.
        names: labels such as ``m3 FF rh_FFJ3``.
    """

    keys: tuple[tuple[int, str], ...]
    values: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    names: tuple[str, ...]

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
    keys, values, lower, upper, names = [], [], [], [], []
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
            now[a] += values[-1]
    return PlanParameters(tuple(keys), np.array(values), np.array(lower), np.array(upper), tuple(names))


def stage_dims(plan: TrialPlan, ends: np.ndarray, spec: HandSpec) -> list[int]:
    """Parameters per stage of a parameter file, for ``S_b`` of Eq. 6.4.

    A motion carries ``1 + L_joint(finger)`` parameters (Eq. 6.2) and belongs to the first
    stage whose checkpoint lies after its start, as in :mod:`gist.params`.
    """
    dims = [0] * len(ends)
    for motion in plan.motions:
        k = min(int(np.searchsorted(ends, motion.start, side="right")), len(ends) - 1)
        dims[k] += 1 + len(spec.finger_actuators(motion.finger))
    return dims


class PlanTrials:
    """Runs a parameter vector on a hand: a :data:`handio.learning.refine.TrialRunner`.

    Args:
        hand: any backend.
        plan: the parameter file whose angle changes are replaced.
        parameters: which values the vector holds.
        task: a state-action gist to score trials with (for the scripted teacher and the log);
            needs a hand that observes its world (the simulator).
        seed: the simulator's reset seed between trials (a real hand is reset by a person).
        dims: parameters per stage for ``S_b`` (Eq. 6.4); default :func:`stage_dims` of the
            plan. A learning run assigns parameters to stages by the demonstration's start
            times, which its search may have moved: pass its ``ParameterSpace.stage_dims()``
            to score exactly as it did.
    """

    def __init__(
        self,
        hand: HandInterface,
        plan: TrialPlan,
        parameters: PlanParameters,
        task: str | None,
        seed: int = 0,
        dims: list[int] | None = None,
    ) -> None:
        self.hand, self.plan, self.parameters, self.seed = hand, plan, parameters, seed
        self.observer = hand if isinstance(hand, WorldObserver) else None
        self.task = None
        self.dims = dims
        if task is not None:
            from handio.recording.trials import load_task

            self.task = load_task(task)
            if self.dims is None:
                self.dims = stage_dims(plan, self.task.ends, hand.spec)

    def __call__(self, x: np.ndarray) -> TrialOutcome:
        """Run one trial and score it."""
        reset = getattr(self.hand, "reset", None)
        if callable(reset):
            reset(self.seed)
        plan = self.parameters.apply(self.plan, x)
        record = stream_trial(self.hand, plan, observer=self.observer)
        hidden, details = None, {}
        if self.task is not None and record.world:
            from gist.state import check_trial
            from handio.recording.trials import trial_samples

            check = check_trial(self.task, trial_samples(record, plan.frames))
            assert self.dims is not None
            hidden = float(sum(self.dims[: check.n_passed]) + check.achievement)  # S_t, Eq. 6.4
            details = {"stages": f"{check.n_passed}/{check.n_stages}", "S_t": round(hidden, 3)}
        return TrialOutcome(tactile=tactile_score(record), hidden=hidden, details=details)


def _cmd_refine(args: argparse.Namespace) -> int:
    plan = load_trial_plan(args.params)
    if args.teacher == "oracle" and args.task is None:
        raise ConfigError("--teacher oracle needs --task (the hidden score it answers from)")
    session = Path(args.session)
    if session.exists() and not session.is_dir():
        raise ConfigError(f"--session {str(session)!r}: is a file, not a folder")
    out = Path(args.out) if args.out else session / "refined_plan.yaml"
    if args.out:
        check_output(out, "--out", inputs=[args.params])
    elif out.exists() and out.resolve() == Path(args.params).resolve():
        raise ConfigError(f"--session {str(session)!r}: its refined_plan.yaml is the input {args.params!r}; give --out")
    check_output(session, "--session", folder=True)
    with open_hand(args.hand) as hand:
        hand.wait_ready()  # with the fingertips free: BioTacs tare here
        state = hand.read()
        start = state.targets if state.targets is not None else hand.spec.actuator_positions(state.positions)
        # Check the plan against this hand before anything moves.
        plan_frames(hand.spec, plan.motions, plan.frames, start)
        params = plan_parameters(plan, hand.spec, start)
        learner = HumanRewardLearner(
            params=params.values,
            lower=params.lower,
            upper=params.upper,
            min_width=np.radians(args.min_width_deg),
            score=0.0,
            delta=args.delta,
            selection=args.selection,
            seed=args.seed,
        )
        teacher = TerminalTeacher() if args.teacher == "human" else ScriptedTeacher(args.error_rate, seed=args.seed)
        runner = PlanTrials(hand, plan, params, args.task, seed=args.seed)
        identity = SessionIdentity.of(
            args.params,
            args.hand,
            args.task,
            len(params.names),
            min_width_deg=args.min_width_deg,
            delta=args.delta,
            selection=args.selection,
            seed=args.seed,
        )
        learner = run_session(
            learner,
            runner,
            teacher,
            session,
            names=params.names,
            angle=[True] * len(params.names),
            max_trials=args.max_trials,
            identity=identity,
            force=args.force,
        )
    refined = params.apply(plan, learner.best_params)
    header = (
        f"# Refined by handio refine ({len(learner.history)} trials, "
        f"{learner.answers_used} answers): score {learner.best_score:.1f}\n"
    )
    atomic_write(out, header + yaml.safe_dump(refined.model_dump(mode="json"), sort_keys=False))
    print(
        f"refined parameters: {out} ({len(learner.history)} trials, {learner.answers_used} answers, "
        f"{len(params.names)} parameters: the thesis's bound is about 7 d_m = {7 * len(params.names)})"
    )
    return 0


def add_refine_parser(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``handio refine``."""
    p = subparsers.add_parser(
        "refine",
        help="refine learned parameters on a hand with better/worse/equal answers (Chapter 7)",
        description="One joint-angle change moves per trial; after each trial answer with one key: "
        "b better, w worse, e equal, s skip (the tactile score decides), r repeat the trial, "
        "q stop (run the same command again to resume). Eq. 7.1-7.6.",
    )
    p.add_argument("params", help="parameter file (e.g. a learned best_plan.yaml)")
    p.add_argument(
        "--hand", required=True, metavar="URL", help="hand URL: mujoco://cylinder?friction=0.6, shadow-can://?..., ..."
    )
    p.add_argument("--task", help="task whose state-action gist scores trials (needed by --teacher oracle)")
    p.add_argument(
        "--teacher",
        choices=("human", "oracle"),
        default="human",
        help="who answers: the person at the terminal (default) or a scripted oracle",
    )
    p.add_argument("--error-rate", type=fraction(), default=0.0, help="oracle: share of wrong answers (0..1)")
    p.add_argument("--session", required=True, metavar="DIR", help="folder for the log and resume state")
    p.add_argument(
        "--force", action="store_true", help="start the session in DIR over (its saved state and log are discarded)"
    )
    p.add_argument("--out", metavar="FILE", help="refined parameter file (default DIR/refined_plan.yaml)")
    p.add_argument("--max-trials", type=positive_int(), help="stop after this many trials (resume later)")
    p.add_argument(
        "--min-width-deg",
        type=positive_float(),
        default=MIN_WIDTH_DEG,
        help="move a parameter while its bounds are wider than this (default 2)",
    )
    p.add_argument("--delta", type=positive_float(), default=1.0, help="Delta of Eq. 7.3 (default 1)")
    p.add_argument(
        "--selection",
        choices=("random", "wide"),
        default="random",
        help="which parameter moves: any movable (default) or the wider than average",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the random choices")
    p.set_defaults(func=_cmd_refine)
