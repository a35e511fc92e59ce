"""How large is the set of parameters that pass a task? Probes around a trial.

    python benchmarks/task_feasibility.py [--task cylinder_rotation]
        [--reference configs/trials/cylinder_rotation_designed.yaml] [--scales 0.01 0.03 0.1]
        [--trials 40] [--random 200] [--workers 2] [--seed 0]

Runs the learning's own trial evaluator (the S_t the optimisers see, Eq. 6.3-6.4) on

* the reference parameter file, mapped into the task's parameter space: a trial that passes
  (the task's designed one by default), or a learner's near miss (is anything better close to it?);
* Gaussian perturbations of it: sigma is a fraction (``--scales``) of each searchable
  dimension's gist-bound width, clipped into the bounds;
* for each stage after the first, vectors whose dimensions of that stage are drawn uniformly
  in their gist bounds, the rest kept from the reference: how often a draw in the stage's box
  passes, which is what an optimiser faces once the earlier stages pass.

Prints one JSON object: per probe set the trials, how many passed every stage, and which
criteria failed in the failing stage (counts). A learner's target is only as reachable as
these rates let it be.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np

from gist.state import check_trial
from handio.config import config_path
from handio.controller import load_trial_plan
from handio.learning import TASKS, TrialEvaluator, most_popular_gist, setup_task
from handio.recording.trials import trial_samples


def probe(evaluator: TrialEvaluator, x: np.ndarray) -> tuple[float, bool, list[str]]:
    """``S_t``, whether every stage passed, and the failing criteria of the first failed stage."""
    # the whole trial, so the failing stage's criteria are all measured (same S_t as the learning's)
    score, record = dataclasses.replace(evaluator, stop_at_failure=False).run(x)
    if score.all_passed:
        return score.total, True, []
    check = check_trial(evaluator.script, trial_samples(record, evaluator.settings.frames))
    failed = check.first_failed_stage
    stage = next(s for s in check.stages if s.index == failed)
    return score.total, False, [c.criterion.describe() for c in stage.criteria if not c.passed]


def summarise(results: list[tuple[float, bool, list[str]]]) -> dict[str, object]:
    """Pass count and failure modes of one probe set."""
    totals = np.array([r[0] for r in results])
    return {
        "trials": len(results),
        "passed_all": int(sum(r[1] for r in results)),
        "best_total": float(totals.max()),
        "mean_total": float(totals.mean()),
        "failed_criteria": dict(Counter(c for r in results for c in r[2]).most_common()),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", default="cylinder_rotation", choices=sorted(TASKS))
    p.add_argument("--reference", help="the parameter file to probe around (default: the task's designed trial)")
    p.add_argument("--scales", type=float, nargs="+", default=[0.01, 0.03, 0.1])
    p.add_argument("--trials", type=int, default=40, help="perturbations per scale")
    p.add_argument("--random", type=int, default=200, help="uniform draws per later stage (0: none)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    if args.trials < 1:
        p.error(f"--trials: {args.trials} must be at least 1")
    if args.random < 0:
        p.error(f"--random: {args.random} must be 0 or more")
    reference = args.reference or config_path("trials", f"{args.task}_designed.yaml")
    setup = setup_task(args.task, most_popular_gist(TASKS[args.task].demo))
    space, evaluator = setup.space, setup.evaluator
    x = space.encode(load_trial_plan(reference).motions)
    lower, upper = space.gist_lower, space.gist_upper
    rng = np.random.default_rng(args.seed)
    sets: dict[str, list[np.ndarray]] = {"reference": [x]}
    for scale in args.scales:
        noise = rng.normal(0.0, scale, (args.trials, space.dim)) * (upper - lower) * space.searchable
        sets[f"perturbed {scale:g}"] = list(np.clip(x + noise, lower, upper))
    for stage in range(1, space.n_stages):
        dims = (space.stage == stage) & space.searchable
        if dims.any() and args.random:
            xs = np.repeat(x[None], args.random, axis=0)
            xs[:, dims] = rng.uniform(lower[dims], upper[dims], (args.random, int(dims.sum())))
            sets[f"stage {stage} uniform ({int(dims.sum())} dims)"] = list(xs)
    began = time.perf_counter()
    out: dict[str, object] = {
        "task": args.task,
        "reference": str(reference),
        "d_m": space.dim,
        "max_score": space.dim + 1,
        "workers": args.workers,
    }
    with ProcessPoolExecutor(args.workers) as pool:
        for name, xs in sets.items():
            out[name] = summarise(list(pool.map(partial(probe, evaluator), xs, chunksize=8)))
    out["wall_s"] = round(time.perf_counter() - began, 1)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
