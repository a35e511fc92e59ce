"""Human-reward refinement (thesis Chapter 7) across a sim-to-real gap, with a scripted teacher.

The cylinder rotation learned on the default scene is refined on a changed scene (lower
friction, larger cylinder) that stands in for "the real hand". A scripted teacher answers from
the task's hidden ``S_t`` with 0 %, 10 % and 20 % wrong answers. Printed as JSON: ``S_t`` on the
default scene, on the changed scene before and after refining, the answers used against the
thesis's ``7 d_m`` bound, and the wall time.

    python benchmarks/human_reward.py [--plan FILE] [--max-trials N] [--seeds S ...]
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
from handio.cli.refine import MIN_WIDTH_DEG, PlanTrials, plan_parameters
from handio.config import config_path
from handio.controller import load_trial_plan
from handio.learning.refine import ScriptedTeacher, run_session

TASK = "cylinder_rotation"
CHANGED = {"friction": 0.6, "object_scale": 1.1}


def learning_stage_dims() -> list[int]:
    """Parameters per stage as the learning run counted them (Eq. 6.4's S_b)."""
    from handio.learning import most_popular_gist, setup_task

    return setup_task(TASK, most_popular_gist("screw_cap")).space.stage_dims().tolist()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--plan",
        default="cylinder_rotation_learned.yaml",
        help="parameter file, or a name under configs/trials (default: the learned one)",
    )
    parser.add_argument(
        "--max-trials",
        type=int,
        default=None,
        help="trials per error rate (default: until every bound is narrow, at most 7 d_m)",
    )
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[0, 1, 2], help="learner and teacher seeds, one run each per error rate"
    )
    parser.add_argument("--error-rates", type=float, nargs="+", default=[0.0, 0.1, 0.2])
    args = parser.parse_args()

    path = Path(args.plan) if Path(args.plan).exists() else config_path("trials", args.plan)
    plan = load_trial_plan(path)
    dims = learning_stage_dims()
    with MujocoHand("cylinder") as default_hand:
        start = default_hand.read().targets
        params = plan_parameters(plan, default_hand.spec, start)
        on_default = PlanTrials(default_hand, plan, params, TASK, 0, dims)(params.values).hidden
    d = len(params.names)
    budget = args.max_trials or 7 * d
    results = []
    with MujocoHand("cylinder", **CHANGED) as hand:
        before = PlanTrials(hand, plan, params, TASK, 0, dims)(params.values).hidden
        for rate in args.error_rates:
            for seed in args.seeds:
                learner = HumanRewardLearner(
                    params=params.values,
                    lower=params.lower,
                    upper=params.upper,
                    min_width=np.radians(MIN_WIDTH_DEG),
                    score=0.0,
                    seed=seed,
                )
                teacher = ScriptedTeacher(rate, seed=seed)
                runner = PlanTrials(hand, plan, params, TASK, 0, dims)
                began = time.perf_counter()
                with tempfile.TemporaryDirectory() as folder:
                    learner = run_session(learner, runner, teacher, Path(folder), max_trials=budget, out=io.StringIO())
                wall = time.perf_counter() - began
                after = runner(learner.best_params).hidden
                results.append(
                    {
                        "error_rate": rate,
                        "seed": seed,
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
                    }
                )
    print(
        json.dumps(
            {
                "task": TASK,
                "plan": args.plan,
                "changed_scene": CHANGED,
                "d_m_angles": d,
                "max_S_t": sum(dims) + 1,
                "stage_dims": dims,
                "S_t_on_default_scene": on_default,
                "runs": results,
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
