"""Babbling learning benchmark: best S_t, trials and wall time to pass all stages, per algorithm.

    python benchmarks/learning.py [--task cylinder_rotation] [--seeds 0 1 2] [--budget 4000]
        [--workers 2] [--algos pso pso-local lsrs cma pso-conventional] [--out bench_runs]
        [--stop-when-passed] [--start PLAN.yaml]

Prints one JSON object: per run (algorithm, seed) the summary of handio.cli.learn.learn with
where its best S_t stalled (handio.learning.stalls), and per algorithm the mean best S_t against
its maximum d_m + 1 and the longest stall a passing run sat through. Timings depend on the
machine's load; the JSON records the worker count. A run's trials depend on the versions of
MuJoCo, cma and NumPy as well as on the code and the seed; the JSON records them.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from handio.cli.learn import METHODS, learn, most_popular_gist
from handio.learning import TASKS, plot_learning_curves, read_log, setup_task, software_versions, stalls


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="cylinder_rotation", choices=sorted(TASKS), help="the learning task")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="one run per seed and method")
    p.add_argument("--budget", type=int, default=4000, help="trials per run (the thesis's 4,000)")
    p.add_argument("--workers", type=int, default=2, help="processes that run trials")
    p.add_argument(
        "--algos",
        nargs="+",
        default=["pso", "pso-local", "lsrs", "cma", "pso-conventional"],
        help="methods of handio learn --algo; suffix -conventional: two-sided bounds, all dimensions active",
    )
    p.add_argument(
        "--lsrs-particles",
        type=int,
        default=METHODS["lsrs"].settings["n_particles"],
        help="LSRS's particle count (default: the thesis's 200)",
    )
    p.add_argument(
        "--out",
        default="bench_runs",
        help="run folders go to OUT/TASK/ALGO_seedN (started over), the chart to OUT/TASK",
    )
    p.add_argument(
        "--stop-when-passed", action="store_true", help="end a run at the first trial that passes every stage"
    )
    p.add_argument(
        "--start",
        metavar="PLAN.yaml",
        help="start every run from this plan, learned with the same gist (handio learn --start)",
    )
    args = p.parse_args()
    setup = setup_task(args.task, most_popular_gist(TASKS[args.task].demo))
    runs, curves = [], {}
    began = time.perf_counter()
    for algo in args.algos:
        name, conventional = algo.removesuffix("-conventional"), algo.endswith("-conventional")
        settings = dict(METHODS[name].settings)
        if name == "lsrs":
            settings["n_particles"] = args.lsrs_particles
        for seed in args.seeds:
            out = Path(args.out) / args.task / f"{algo}_seed{seed}"
            runs.append(
                learn(
                    setup,
                    name,
                    out,
                    conventional=conventional,
                    workers=args.workers,
                    budget=args.budget,
                    seed=seed,
                    settings=settings,
                    force=True,
                    stop_when_passed=args.stop_when_passed,
                    start=args.start,
                )
            )
            curves[f"{algo} s{seed}"] = read_log(out)
            runs[-1].update(stalls(curves[f"{algo} s{seed}"]))
    summary = {}
    for algo in args.algos:
        mine = [
            r
            for r in runs
            if (r["method"], r["conventional"]) == (algo.removesuffix("-conventional"), algo.endswith("-conventional"))
        ]
        passing = [r for r in mine if r["first_pass_trials"] is not None]
        summary[algo] = {
            "best_total_mean": float(np.mean([r["best_total"] for r in mine])),
            "best_total_max": float(np.max([r["best_total"] for r in mine])),
            "max_score": setup.space.dim + 1,
            "runs_passing_all": f"{len(passing)}/{len(mine)}",
            "trials_to_pass_mean": float(np.mean([r["first_pass_trials"] for r in passing])) if passing else None,
            "trials_per_s_mean": float(np.mean([r["trials_per_s"] for r in mine])),
            "longest_stall_of_passing_runs": max((r["longest_stall_trials"] for r in passing), default=None),
        }
    try:
        plot_learning_curves(curves, Path(args.out) / args.task / "learning_curves.png", args.task)
    except Exception as exc:  # noqa: BLE001 - the chart is optional, the JSON is the result
        summary["chart_error"] = str(exc)
    print(
        json.dumps(
            {
                "task": args.task,
                "d_m": setup.space.dim,
                "workers": args.workers,
                "budget": args.budget,
                "start": args.start,
                "versions": software_versions(),
                "wall_s": time.perf_counter() - began,
                "summary": summary,
                "runs": runs,
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
