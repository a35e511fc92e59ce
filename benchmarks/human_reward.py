"""Human-reward refinement (thesis Chapter 7) across a sim-to-real gap, with a scripted teacher.

The cylinder rotation learned on the default scene is refined on a changed scene (lower
friction, larger cylinder) that stands in for "the real hand". A scripted teacher answers from
the task's ``S_t`` (on a tie, from how near the failing stage came, as a person watching sees;
``--oracle-sees score`` for ``S_t`` alone) with a share of wrong answers. Each mode runs once per
seed and error rate: ``repair`` (the default of ``handio refine``) until it ends by itself,
``thesis`` (Eq. 7.1-7.6) until its bounds are narrow or ``7 d_m`` answers. Printed as JSON: per
run ``S_t`` before and after on the learning's scale, whether the refined plan passes every
stage, the answers used against the thesis's ``7 d_m`` bound, whether the session ended by
itself, and the wall time; per mode and error rate the tallies.

    python benchmarks/human_reward.py [--scene friction=0.6,object_scale=1.1] [--seeds 0 1 ...]
        [--error-rates 0.1] [--modes repair thesis] [--workers 2]
"""

from __future__ import annotations

import argparse
import io
import json
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from backends.mujoco import MujocoHand
from gist.human_reward import HumanRewardLearner
from gist.human_reward_repair import RepairLearner
from handio.config import config_path
from handio.controller import TrialPlan, load_trial_plan
from handio.learning.refine import ORACLE_CLOSENESS, Learner, ScriptedTeacher, run_session
from handio.learning.refine_trials import MIN_WIDTH_DEG, PlanTrials, Scoring, learning_scoring, plan_parameters

TASK = "cylinder_rotation"
# The repairing mode's settings printed with each run (the defaults, then --repair's changes).
REPAIR_KNOBS = ("step0", "grow", "shrink", "pattern", "guard", "retries")
CHANGED = "friction=0.6,object_scale=1.1"


def scene_options(text: str) -> dict[str, Any]:
    """``friction=0.6,object_scale=1.1`` as keyword arguments (of :class:`MujocoHand`, or of
    :class:`RepairLearner` for ``--repair``)."""
    return {k: json.loads(v) for k, v in (item.split("=") for item in text.split(",") if item)}


_HAND: dict[str, Any] = {}


def _runner(plan: TrialPlan, scoring: Scoring, scene: str) -> PlanTrials:
    """This process's trial runner on ``scene`` (one MuJoCo hand per process)."""
    if scene not in _HAND:
        _HAND[scene] = MujocoHand("cylinder", **scene_options(scene))
    hand = _HAND[scene]
    params = plan_parameters(plan, hand.spec, hand.reset(0).targets)
    return PlanTrials(hand, plan, params, scoring, 0)


def one_run(job: dict[str, Any]) -> dict[str, Any]:
    """One session: a mode, an error rate and a seed on the changed scene."""
    runner = _runner(job["plan"], job["scoring"], job["scene"])
    p = runner.parameters
    d = len(p.names)
    min_width = np.radians(MIN_WIDTH_DEG)
    learner: Learner
    if job["mode"] == "repair":
        learner = RepairLearner(
            p.values, p.lower, p.upper, min_width, influence=runner.influence(), seed=job["seed"], **job["repair"]
        )
    else:
        learner = HumanRewardLearner(p.values, p.lower, p.upper, min_width, score=0.0, seed=job["seed"])
    sees = ORACLE_CLOSENESS if job["oracle_sees"] == "closeness" else None
    teacher = ScriptedTeacher(job["error_rate"], seed=job["seed"], closeness_tolerance=sees)
    began = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        learner = run_session(learner, runner, teacher, Path(folder), max_trials=7 * d, out=io.StringIO())
    wall = time.perf_counter() - began
    before, after = runner(p.values), runner(learner.best_params)
    assert before.hidden is not None and after.hidden is not None
    return {
        "mode": job["mode"],
        "error_rate": job["error_rate"],
        "seed": job["seed"],
        "S_t_before": round(before.hidden, 4),
        "S_t_after": round(after.hidden, 4),
        "passes_all_stages": after.passed,
        "stages_after": after.details["stages"],
        "answers_used": learner.answers_used,
        "trials": len(learner.history),
        "wrong_answers": teacher.wrong,
        "equal_answers": sum(1 for s in learner.history if s.answer == "equal"),
        "ended_by_itself": learner.done,
        "stop_reason": learner.stop_reason if isinstance(learner, RepairLearner) else None,
        "wall_s": round(wall, 1),
    }


def tally(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Per mode and error rate: passes, sessions that ended by themselves, answers, S_t change."""
    out = {}
    for key in dict.fromkeys((r["mode"], r["error_rate"]) for r in runs):
        rs = [r for r in runs if (r["mode"], r["error_rate"]) == key]
        out[f"{key[0]} at {key[1]:.0%} wrong"] = {
            "runs": len(rs),
            "pass_all_stages": sum(r["passes_all_stages"] for r in rs),
            "ended_by_itself": sum(r["ended_by_itself"] for r in rs),
            "median_answers": statistics.median(r["answers_used"] for r in rs),
            "max_answers": max(r["answers_used"] for r in rs),
            "worse_than_start": sum(r["S_t_after"] < r["S_t_before"] for r in rs),
            "min_S_t_change": round(min(r["S_t_after"] - r["S_t_before"] for r in rs), 4),
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--plan",
        default="cylinder_rotation_learned.yaml",
        help="parameter file, or a name under configs/trials (default: the learned one)",
    )
    parser.add_argument("--scene", default=CHANGED, help=f"the changed cylinder scene's options (default {CHANGED})")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)), help="learner and teacher seeds")
    parser.add_argument("--error-rates", type=float, nargs="+", default=[0.1])
    parser.add_argument("--modes", nargs="+", choices=("repair", "thesis"), default=["repair", "thesis"])
    parser.add_argument("--oracle-sees", choices=("closeness", "score"), default="closeness")
    parser.add_argument("--workers", type=int, default=2, help="processes, one MuJoCo hand each")
    parser.add_argument(
        "--repair",
        default="",
        metavar="KEY=VALUE,...",
        help="repair mode settings other than the defaults, e.g. step0=0.1,grow=2 (for choosing them on another scene)",
    )
    args = parser.parse_args()

    from handio.learning import most_popular_gist

    path = Path(args.plan) if Path(args.plan).exists() else config_path("trials", args.plan)
    plan = load_trial_plan(path)
    scoring = learning_scoring(TASK, most_popular_gist("screw_cap"))
    on_default = _runner(plan, scoring, "")
    default_score = on_default(on_default.parameters.values).hidden
    jobs = [
        {
            "plan": plan,
            "scoring": scoring,
            "scene": args.scene,
            "mode": mode,
            "error_rate": rate,
            "seed": seed,
            "oracle_sees": args.oracle_sees,
            "repair": scene_options(args.repair),
        }
        for mode in args.modes
        for rate in args.error_rates
        for seed in args.seeds
    ]
    began = time.perf_counter()
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as pool:
            runs = list(pool.map(one_run, jobs))
    else:
        runs = [one_run(job) for job in jobs]
    d = len(on_default.parameters.names)
    print(
        json.dumps(
            {
                "task": TASK,
                "plan": args.plan,
                "changed_scene": scene_options(args.scene),
                "oracle_sees": args.oracle_sees,
                "repair_settings": {k: getattr(RepairLearner, k) for k in REPAIR_KNOBS} | scene_options(args.repair),
                "d_m_angles": d,
                "bound_7_d_m": 7 * d,
                "max_S_t": scoring.max_score,
                "stage_dims": list(scoring.dims),
                "S_t_on_default_scene": default_score,
                "summary": tally(runs),
                "runs": runs,
                "wall_s": round(time.perf_counter() - began, 1),
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
