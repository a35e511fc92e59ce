"""Human-reward refinement (thesis Chapter 7) across a sim-to-real gap, with a scripted teacher.

The cylinder rotation learned on the default scene is refined on a changed scene (lower
friction, larger cylinder) that stands in for "the real hand". A scripted teacher answers from
the task's hidden ``S_t`` with 0 %, 10 % and 20 % wrong answers. Printed as JSON: ``S_t`` on the
default scene, on the changed scene before and after refining, the answers used against the
thesis's ``7 d_m`` bound, and the wall time.

    python benchmarks/human_reward.py [--plan FILE] [--max-trials N] [--seed S]
"""

from __future__ import annotations

import argparse
import io
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from backends.mujoco import MujocoHand
from gist.human_reward import HumanRewardLearner
from handio.cli_refine import MIN_WIDTH_DEG, PlanTrials, plan_parameters, stage_dims
from handio.config import config_path
from handio.controller import load_trial_plan
from handio.refine import ScriptedTeacher, run_session
from handio.trial_io import load_task

TASK = "cylinder_rotation"
CHANGED = {"friction": 0.6, "object_scale": 1.1}


def hidden_score(hand: MujocoHand, plan, params, x: np.ndarray, seed: int) -> float:
    return PlanTrials(hand, plan, params, TASK, seed=seed)(x).hidden


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plan", default="cylinder_rotation_learned.yaml",
                        help="parameter file, or a name under configs/trials (default: the learned one)")
    parser.add_argument("--max-trials", type=int, default=None,
                        help="trials per error rate (default: until every bound is narrow, at most 7 d_m)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--error-rates", type=float, nargs="+", default=[0.0, 0.1, 0.2])
    args = parser.parse_args()

    path = Path(args.plan) if Path(args.plan).exists() else config_path("trials", args.plan)
    plan = load_trial_plan(path)
    with MujocoHand("cylinder") as default_hand:
        start = default_hand.read().targets
        params = plan_parameters(plan, default_hand.spec, start)
        on_default = hidden_score(default_hand, plan, params, params.values, args.seed)
        max_score = sum(stage_dims(plan, load_task(TASK).ends, default_hand.spec)) + 1
    d = len(params.names)
    budget = args.max_trials or 7 * d
    results = []
    with MujocoHand("cylinder", **CHANGED) as hand:
        before = hidden_score(hand, plan, params, params.values, args.seed)
        for rate in args.error_rates:
            learner = HumanRewardLearner(
                params=params.values, lower=params.lower, upper=params.upper,
                min_width=np.radians(MIN_WIDTH_DEG), score=0.0, seed=args.seed,
            )  # fmt: skip
            teacher = ScriptedTeacher(rate, seed=args.seed)
            runner = PlanTrials(hand, plan, params, TASK, seed=args.seed)
            began = time.perf_counter()
            with tempfile.TemporaryDirectory() as folder:
                learner = run_session(learner, runner, teacher, Path(folder),
                                      max_trials=budget, out=io.StringIO())  # fmt: skip
            wall = time.perf_counter() - began
            after = runner(learner.best_params).hidden
            results.append({
                "error_rate": rate,
                "S_t_before": before,
                "S_t_after": after,
                "improvement": after - before,
                "trials": len(learner.history),
                "answers_used": learner.answers_used,
                "wrong_answers": teacher.wrong,
                "converged": learner.done,
                "bound_7_d_m": 7 * d,
                "wall_s": round(wall, 1),
                "trials_per_s": round(len(learner.history) / wall, 2),
            })  # fmt: skip
    print(json.dumps({
        "task": TASK, "plan": args.plan, "changed_scene": CHANGED,
        "d_m_angles": d, "max_S_t": max_score, "S_t_on_default_scene": on_default, "runs": results,
    }, indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
