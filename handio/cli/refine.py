"""``handio refine``: refine a learned skill on a hand with "better / worse / equal" (Chapter 7).

::

    handio refine PARAMS --hand URL [--task TASK] [--teacher human|oracle] --session DIR

PARAMS is a parameter file (a learned ``best_plan.yaml``, or any file ``handio sim --play``
plays). The refined parameters are written in the same format (``--out``). The session is
resumable: run the same command again after ``q`` or an interruption; a session resumed with
another plan, hand, task or learner settings is refused (``--force`` starts it over).

``--mode repair`` (the default, :mod:`gist.human_reward_repair`) adapts each parameter's step to
the answers, compares every trial with the kept plan and ends by itself; ``--mode thesis`` is
Eq. 7.1-7.6 as written (:mod:`gist.human_reward`). What is refined and how trials are scored:
:mod:`handio.learning.refine_trials`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

from gist.human_reward import HumanRewardLearner
from gist.human_reward_repair import MODES, RepairLearner
from handio.cli_args import fraction, positive_float, positive_int
from handio.controller import TrialPlan, load_trial_plan, plan_frames
from handio.errors import ConfigError
from handio.files import atomic_write, check_output
from handio.learning.refine import (
    ORACLE_CLOSENESS,
    Learner,
    ScriptedTeacher,
    SessionIdentity,
    TerminalTeacher,
    run_session,
    score_text,
)
from handio.learning.refine_trials import (
    MIN_WIDTH_DEG,
    PlanParameters,
    PlanTrials,
    Scoring,
    learning_scoring,
    plan_parameters,
    plan_scoring,
)
from handio.registry import open_hand
from handio.spec import HandSpec


def scoring_for(task: str | None, plan: TrialPlan, spec: HandSpec) -> Scoring | None:
    """The learning's scoring of a learning task's name, else the plan's own for a task file."""
    if task is None:
        return None
    from handio.learning import TASKS

    if task in TASKS:
        from handio.cli.learn import most_popular_gist

        return learning_scoring(task, most_popular_gist(TASKS[task].demo))
    return plan_scoring(task, plan, spec)


def make_learner(args: argparse.Namespace, params: PlanParameters, runner: PlanTrials) -> Learner:
    """The learner of ``--mode`` with the command's settings."""
    min_width = np.radians(args.min_width_deg)
    if args.mode == "thesis":
        return HumanRewardLearner(
            params=params.values,
            lower=params.lower,
            upper=params.upper,
            min_width=min_width,
            score=0.0,
            delta=args.delta,
            selection=args.selection,
            seed=args.seed,
        )
    return RepairLearner(
        params=params.values,
        lower=params.lower,
        upper=params.upper,
        min_width=min_width,
        influence=runner.influence(),
        patience=args.patience,
        max_answers=args.max_answers,
        seed=args.seed,
    )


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
        scoring = scoring_for(args.task, plan, hand.spec)
        runner = PlanTrials(hand, plan, params, scoring, seed=args.seed)
        learner = make_learner(args, params, runner)
        if args.teacher == "human":
            teacher: TerminalTeacher | ScriptedTeacher = TerminalTeacher()
        else:
            sees = ORACLE_CLOSENESS if args.oracle_sees == "closeness" else None
            teacher = ScriptedTeacher(args.error_rate, seed=args.seed, closeness_tolerance=sees)
        settings = (
            {"delta": args.delta, "selection": args.selection}
            if args.mode == "thesis"
            else {"mode": "repair", "patience": args.patience, "max_answers": args.max_answers}
        )
        identity = SessionIdentity.of(
            args.params,
            args.hand,
            args.task,
            len(params.names),
            min_width_deg=args.min_width_deg,
            seed=args.seed,
            **settings,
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
        final = ""
        if scoring is not None and callable(getattr(hand, "reset", None)):  # a simulator: score it once more
            final = score_text(runner(learner.best_params))
            print(f"refined plan: {final}")
    refined = params.apply(plan, learner.best_params)
    header = (
        f"# Refined by handio refine ({len(learner.history)} trials, "
        f"{learner.answers_used} answers) in --mode {args.mode}{': ' + final if final else ''}\n"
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
    p.add_argument(
        "--oracle-sees",
        choices=("closeness", "score"),
        default="closeness",
        help="oracle: on a tie of S_t it sees how near the failing stage came, as a person does (default), or only S_t",
    )
    p.add_argument(
        "--mode",
        choices=MODES,
        default="repair",
        help="repair (default): steps adapted to the answers, compared with the kept plan, ends by itself; "
        "thesis: Eq. 7.1-7.6 as written",
    )
    p.add_argument(
        "--patience",
        type=positive_int(),
        help="repair: end after this many 'equal' answers in a row (default: the parameter count)",
    )
    p.add_argument(
        "--max-answers",
        type=positive_int(),
        help="repair: end after this many answers (default 7 d_m, the thesis's bound)",
    )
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
        help="move a parameter while its bounds (repair: its step) exceed this (default 2)",
    )
    p.add_argument("--delta", type=positive_float(), default=1.0, help="thesis: Delta of Eq. 7.3 (default 1)")
    p.add_argument(
        "--selection",
        choices=("random", "wide"),
        default="random",
        help="thesis: which parameter moves: any movable (default) or the wider than average",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the random choices")
    p.set_defaults(func=_cmd_refine)
