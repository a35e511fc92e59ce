"""Babbling learning benchmark: per run, whether and when every stage passed, and how far the
object turned (twist about its own axis per stage and per gait cycle, from a replay of the best).

    python benchmarks/learning.py [--task cylinder_rotation] [--seeds 0-29] [--budget N]
        [--algos cma-close] [--workers 2] [--out bench_runs] [--json FILE]
        [--no-stop-when-passed] [--start PLAN.yaml] [--fresh] [--repeat-cycle]
        [--algos portfolio --members cma-restarts pso-close] [--replay PLAN.yaml ...]

The default learner is ``handio learn``'s default (``cma-close``: CMA-ES with ties of S_t broken
by closeness); ``--algos cma-restarts`` adds BIPOP restarts at the best (``gist.learn.restarts``).
The default budget is the issue's for the task: 4,000 trials for the cylinder tasks, 24,000 for
the star prism. ``--seeds`` takes numbers and ranges (``0-9``, ``0-4 7``, ``3,5``).
``--algos portfolio`` runs the ``--members`` as one portfolio on each run's budget
(``gist.learn.portfolio``); ``--repeat-cycle`` searches the first gait cycle and repeats it in
the later ones (``gist.learn.cycles``).

Resumable: each run's folder (OUT/TASK/ALGO_seedN) keeps the learner's checkpoint, and a run
that finished keeps ``bench_result.json``; running the same command again reuses every finished
run with the same settings, resumes every run that was cut off from its checkpoint, and starts
the rest. ``--fresh`` starts every run of the command over. So a long benchmark can be split over
sessions or machines by seeds (``--seeds 0-9``, then ``--seeds 10-19``) and summarised at the end
with the whole range, which then only reads the results.

Progress goes to stderr (the learner's line per batch, one line per finished run); the JSON goes
to stdout, or to ``--json FILE`` (written atomically after every run, so a killed benchmark
leaves the runs it finished). It records the software versions, the worker count and, per
method, the runs that passed every stage within the budget against the task's target.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gist.learn import make_optimizer
from gist.learn.cycles import cycle_ties
from handio.controller import load_trial_plan
from handio.errors import ConfigError
from handio.files import atomic_write_json
from handio.learning import (
    DEFAULT_METHOD,
    METHODS,
    TASKS,
    LearningSetup,
    learn,
    make_executor,
    most_popular_gist,
    plot_learning_curves,
    read_log,
    run_learning,
    setup_task,
    software_versions,
    stalls,
)
from handio.recording.trials import trial_samples

DEFAULT_ALGO = DEFAULT_METHOD  # handio learn's default: the benchmark measures what a user gets
BUDGETS = {"cylinder_rotation": 4000, "thin_cylinder_rotation": 4000, "star_prism_gaiting": 24000}
TARGETS: dict[str, dict[str, Any]] = {
    # issue 32's "Done when": seeds, runs that must pass every stage, within the task's budget
    "cylinder_rotation": {"seeds": "0-29", "pass_at_least": 30},
    "thin_cylinder_rotation": {"seeds": "0-29", "pass_at_least": 27},
    "star_prism_gaiting": {"seeds": "0-4", "pass_at_least": 3},
}
RESULT = "bench_result.json"


def seed_list(text: list[str]) -> list[int]:
    """``["0-4", "7", "9,10"]`` -> ``[0, 1, 2, 3, 4, 7, 9, 10]`` (order kept, no repeats).

    Raises:
        argparse.ArgumentTypeError: a part that is not a number or ``A-B`` with ``A <= B``.
    """
    seeds: list[int] = []
    for part in (p for t in text for p in t.split(",") if p):
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part.strip())
        if m is None or (m.group(2) is not None and int(m.group(2)) < int(m.group(1))):
            raise argparse.ArgumentTypeError(f"--seeds: {part!r} is not a seed or a range A-B")
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        seeds += [s for s in range(lo, hi + 1) if s not in seeds]
    return seeds


def cycles(setup: LearningSetup) -> list[list[int]]:
    """The task's gait cycles as lists of stage indices: stages whose checkpoint names
    ``cycle N`` form cycle N; a task without cycles is one cycle of every stage."""
    stages = setup.evaluator.script.stages
    found: dict[int, list[int]] = {}
    for k, stage in enumerate(stages):
        m = re.search(r"cycle (\d+)", stage.checkpoint)
        if m:
            found.setdefault(int(m.group(1)), []).append(k)
    if not found:
        return [list(range(len(stages)))]
    # a stage after the last named one (the demonstration's end) closes the last cycle
    last = max(found)
    named = {k for ks in found.values() for k in ks}
    found[last] += [k for k in range(len(stages)) if k not in named and k > max(named)]
    return [found[c] for c in sorted(found)]


def replay_motion(setup: LearningSetup, x: np.ndarray) -> dict[str, Any]:
    """Replay a vector to the end (no stop at a failed stage) and read how the object moved.

    Returns:
        Twist about the object's own axis (anticlockwise positive, degrees) at each stage's
        end, per stage and per gait cycle (:func:`cycles`), the largest tilt of the axis
        (degrees) and displacement (cm), the frames streamed, and the replay's ``S_t`` and
        stages passed under the task as it is now.
    """
    evaluator = dataclasses.replace(setup.evaluator, stop_at_failure=False)
    score, record = evaluator.run(x)
    n = evaluator.settings.frames
    samples = trial_samples(record, n)
    twist = np.degrees(samples.signals["object.rotation"].values)
    tilt = np.degrees(samples.signals["object.tilt"].values)
    pos = samples.signals["object.position"].values
    progress = samples.progress
    ends = setup.evaluator.script.ends
    at = [int(min(len(twist) - 1, max(0, np.searchsorted(progress, e + 1e-9) - 1))) for e in ends]
    at_end = [0.0] + [float(twist[i]) for i in at]
    per_stage = np.diff(at_end)
    per_cycle = [float(per_stage[ks].sum()) for ks in cycles(setup)]
    return {
        "series": {"progress": progress.tolist(), "twist_deg": twist.tolist(), "tilt_deg": tilt.tolist()},
        "twist_deg_at_stage_ends": [round(v, 2) for v in at_end[1:]],
        "twist_deg_per_stage": [round(float(v), 2) for v in per_stage],
        "twist_deg_per_cycle": [round(v, 2) for v in per_cycle],
        "twist_deg_total": round(float(twist[-1]), 2),
        "tilt_deg_max": round(float(tilt.max()), 2),
        "displacement_cm_max": round(float(np.linalg.norm(pos - pos[0], axis=1).max() * 100), 2),
        "frames": int(record.n_frames),
        "replayed_score": round(score.total, 3),
        "replayed_stages_passed": f"{score.passed}/{score.n_stages}",
    }


def plot_twist(motions: dict[str, dict[str, Any]], ends: Sequence[float], path: Path, title: str) -> Path:
    """The object's twist about its own axis (and its tilt) over the trial, one line per run.

    Raises:
        MissingDependency: matplotlib is not installed.
    """
    from gist.optional import require_matplotlib

    plt = require_matplotlib()
    fig, (ax_w, ax_t) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for label, m in motions.items():
        ax_w.plot(m["series"]["progress"], m["series"]["twist_deg"], label=label)
        ax_t.plot(m["series"]["progress"], m["series"]["tilt_deg"], label=label)
    for ax in (ax_w, ax_t):
        for e in ends:
            ax.axvline(e, color="0.8", lw=0.8)
    ax_w.set(ylabel="twist about the object's axis (deg)", title=title)
    ax_t.set(xlabel="normalised trial time (stage ends: grey)", ylabel="tilt of the axis (deg)")
    ax_w.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def replay_plans(setup: LearningSetup, plans: list[str], chart: Path) -> dict[str, Any]:
    """``--replay``: how each plan file moves the object (no learning), and the chart."""
    motions = {}
    for plan in plans:
        x = setup.space.encode(load_trial_plan(plan).motions)  # type: ignore[arg-type] # MotionCommand has its fields
        motions[plan] = replay_motion(setup, x)
        print(f"[bench] {plan}: twist per cycle {motions[plan]['twist_deg_per_cycle']} deg", file=sys.stderr)
    plot_twist(motions, setup.evaluator.script.ends.tolist(), chart, f"{setup.task.name}: replayed plans")
    return {"task": setup.task.name, "chart": str(chart), "plans": motions}


def learn_with(
    setup: LearningSetup,
    optimizer: str,
    settings: dict[str, Any],
    out: Path,
    *,
    label: str,
    repeat_cycle: bool,
    seed: int,
    **common: Any,
) -> dict[str, Any]:
    """:func:`handio.learning.learn` for an optimiser that is no ``handio learn`` method: a
    ``portfolio`` of methods, or any of them wrapped in :class:`gist.learn.cycles.Cycled` (the
    first gait cycle searched, the later ones its copies; ``--repeat-cycle``)."""
    problem = setup.problem()
    s = setup.space
    ties: list[list[float]] = []
    if repeat_cycle:
        ties = cycle_ties(s.names, s.stage, problem.searchable, problem.x0, cycles(setup))
        optimizer, settings = "cycled", {"inner": optimizer, "inner_settings": settings, "ties": ties}
    opt = make_optimizer(optimizer, problem, np.random.default_rng(seed), **settings)
    workers = common["workers"]
    with make_executor(workers) as executor:
        state = run_learning(
            setup,
            opt,
            executor,
            out,
            budget=common["budget"],
            workers=workers,
            resume=common["resume"],
            force=common["force"],
            stop_when_passed=common["stop_when_passed"],
            method=label,
        )
    best = state.optimizer.best_score
    assert best is not None
    return {
        "algo": label,
        "method": label,
        "conventional": False,
        "seed": seed,
        "start": None,
        "d_m": s.dim,
        "tied": len(ties),
        "best_total": best.total,
        "max_score": s.dim + 1,
        "best_achievement": best.achievement,
        "passed": f"{best.passed}/{best.n_stages}",
        "trials": state.optimizer.trials,
        "wall_s": state.wall_s,
        "first_pass_trials": state.first_pass_trials,
        "first_pass_wall_s": state.first_pass_wall_s,
        "trials_per_s": state.optimizer.trials / state.wall_s if state.wall_s else None,
    }


def run_one(setup: LearningSetup, args: argparse.Namespace, algo: str, seed: int) -> dict[str, Any]:
    """One (method, seed) run: reused if finished with the same settings, else resumed or started."""
    name, conventional = algo.removesuffix("-conventional"), algo.endswith("-conventional")
    settings: dict[str, Any]
    if name == "portfolio":
        members = [{"optimizer": METHODS[m].optimizer, "settings": dict(METHODS[m].settings)} for m in args.members]
        optimizer, settings = "portfolio", {"members": members}
    else:
        optimizer, settings = METHODS[name].optimizer, dict(METHODS[name].settings)
    if name == "lsrs" and args.lsrs_particles is not None:
        settings["n_particles"] = args.lsrs_particles
    identity = {
        "task": args.task,
        "algo": algo,
        "settings": settings,
        "seed": seed,
        "budget": args.budget,
        "stop_when_passed": args.stop_when_passed,
        "start": args.start,
        "repeat_cycle": args.repeat_cycle,
    }
    label = algo + ("-repeat-cycle" if args.repeat_cycle else "")
    out = Path(args.out) / args.task / f"{label}_seed{seed}"
    done = out / RESULT
    if done.exists() and not args.fresh:
        saved = json.loads(done.read_text(encoding="utf-8"))
        if saved.get("identity") == json.loads(json.dumps(identity)):
            print(f"[bench] {label} seed {seed}: finished before, reused ({done})", file=sys.stderr, flush=True)
            return dict(saved)
    resume = (out / "checkpoint.json").exists() and not args.fresh and not done.exists()
    common: dict[str, Any] = {
        "workers": args.workers,
        "budget": args.budget,
        "seed": seed,
        "stop_when_passed": args.stop_when_passed,
    }
    wrapped = args.repeat_cycle or name == "portfolio"
    if wrapped and (conventional or args.start):
        raise ConfigError(f"{label}: a portfolio or --repeat-cycle takes no -conventional and no --start")

    def go(resume: bool) -> dict[str, Any]:
        if wrapped:
            return learn_with(
                setup,
                optimizer,
                settings,
                out,
                label=label,
                repeat_cycle=args.repeat_cycle,
                resume=resume,
                force=not resume,
                **common,
            )
        return learn(  # type: ignore[arg-type]
            setup,
            name,
            out,
            resume=resume,
            force=not resume,
            conventional=conventional,
            settings=settings,
            start=args.start,
            **common,
        )

    try:
        summary = go(resume)
    except ConfigError as exc:
        if not resume:
            raise
        # a checkpoint of other settings (another budget or method): this command's run starts over
        print(f"[bench] {label} seed {seed}: not resumed ({exc}); started over", file=sys.stderr, flush=True)
        summary = go(False)
    log = read_log(out)
    best = json.loads((out / "best.json").read_text(encoding="utf-8"))
    result: dict[str, Any] = {
        "identity": identity,
        **summary,
        "folder": str(out),
        "resumed": resume,
        "passed_all": summary["first_pass_trials"] is not None,
        **stalls(log),
        "motion": replay_motion(setup, np.array(best["best_x"], dtype=float)),
        "versions": software_versions(),
    }
    atomic_write_json(done, result)
    m = result["motion"]
    print(
        f"[bench] {label} seed {seed}: S_t {summary['best_total']:.2f}/{summary['max_score']} stages "
        f"{summary['passed']}, first pass {summary['first_pass_trials']}, {summary['trials']} trials; twist per "
        f"cycle {m['twist_deg_per_cycle']} deg, tilt max {m['tilt_deg_max']} deg",
        file=sys.stderr,
        flush=True,
    )
    return result


def summarise(runs: list[dict[str, Any]], task: str, budget: int) -> dict[str, Any]:
    """Per method: runs passing within the budget, trials to pass, twist per cycle, the target."""
    out: dict[str, Any] = {}
    for algo in dict.fromkeys(r["algo"] for r in runs):
        mine = [r for r in runs if r["algo"] == algo]
        passing = [r for r in mine if r["passed_all"] and r["first_pass_trials"] <= budget]
        trials = [r["first_pass_trials"] for r in passing]
        per_cycle = [c for r in mine for c in r["motion"]["twist_deg_per_cycle"]]
        target = TARGETS.get(task)
        seeds = sorted(r["seed"] for r in mine)
        entry: dict[str, Any] = {
            "seeds": seeds,
            "runs_passing_all": f"{len(passing)}/{len(mine)}",
            "failing_seeds": [r["seed"] for r in mine if r not in passing],
            "trials_to_pass_mean": float(np.mean(trials)) if trials else None,
            "trials_to_pass_max": max(trials, default=None),
            "best_total_mean": float(np.mean([r["best_total"] for r in mine])),
            "max_score": mine[0]["max_score"],
            "twist_deg_per_cycle_best": max(per_cycle, key=abs, default=None),
            "trials_per_s_mean": float(np.mean([r["trials_per_s"] for r in mine if r["trials_per_s"]])),
            "longest_stall_of_passing_runs": max((r["longest_stall_trials"] for r in passing), default=None),
        }
        if target is not None:
            wanted = seed_list([target["seeds"]])
            entry["target"] = {**target, "within_trials": BUDGETS[task]}
            entry["target_met"] = (
                len(passing) >= target["pass_at_least"] and budget <= BUDGETS[task]
                if set(wanted) <= set(seeds)
                else None  # not every seed of the target ran: no verdict
            )
        out[algo] = entry
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="cylinder_rotation", choices=sorted(TASKS), help="the learning task")
    p.add_argument("--seeds", nargs="+", default=["0-2"], help="seeds and ranges: 0-29, 0 1 2, 3,5 (default 0-2)")
    p.add_argument("--budget", type=int, help="trials per run (default: the task's target, 4,000 or 24,000)")
    p.add_argument("--workers", type=int, default=2, help="processes that run trials")
    p.add_argument(
        "--algos",
        nargs="+",
        default=[DEFAULT_ALGO],
        help=f"methods of handio learn --algo (default {DEFAULT_ALGO}), or portfolio (of --members); suffix "
        "-conventional: two-sided bounds, all dimensions active",
    )
    p.add_argument(
        "--members",
        nargs="+",
        default=["cma-restarts", "pso-close"],
        help="the methods of --algos portfolio, equal shares of each run's trials (default %(default)s)",
    )
    p.add_argument("--lsrs-particles", type=int, help="LSRS's particle count (default: the thesis's 200)")
    p.add_argument("--out", default="bench_runs", help="run folders go to OUT/TASK/ALGO_seedN, the chart to OUT/TASK")
    p.add_argument("--json", metavar="FILE", help="write the JSON here (after every run) instead of stdout")
    p.add_argument(
        "--stop-when-passed",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="end a run at the first trial that passes every stage (default on)",
    )
    p.add_argument("--start", metavar="PLAN.yaml", help="start every run from this plan (handio learn --start)")
    p.add_argument("--fresh", action="store_true", help="start every run over (no reuse, no resume)")
    p.add_argument(
        "--repeat-cycle",
        action="store_true",
        help="search the first gait cycle and repeat it in the later ones (gist.learn.cycles.Cycled)",
    )
    p.add_argument(
        "--replay",
        nargs="+",
        metavar="PLAN.yaml",
        help="learn nothing: replay these plan files, print how they move the object, chart it to OUT/TASK/twist.png",
    )
    args = p.parse_args()
    try:
        seeds = seed_list(args.seeds)
    except argparse.ArgumentTypeError as exc:
        p.error(str(exc))
    for algo in args.algos:
        if algo.removesuffix("-conventional") not in [*METHODS, "portfolio"]:
            p.error(f"--algos: unknown {algo!r}; known: {sorted(METHODS)} and portfolio")
    for algo in args.members:
        if algo not in METHODS:
            p.error(f"--members: unknown {algo!r}; known: {sorted(METHODS)}")
    args.budget = args.budget or BUDGETS.get(args.task, 4000)
    setup = setup_task(args.task, most_popular_gist(TASKS[args.task].demo))
    if args.replay:
        replayed = replay_plans(setup, args.replay, Path(args.out) / args.task / "twist.png")
        if args.json:
            atomic_write_json(Path(args.json), replayed)
        else:
            print(json.dumps(replayed, indent=1))
        return
    began = time.perf_counter()
    runs: list[dict[str, Any]] = []

    def report() -> dict[str, Any]:
        return {
            "task": args.task,
            "d_m": setup.space.dim,
            "workers": args.workers,
            "budget": args.budget,
            "stop_when_passed": args.stop_when_passed,
            "start": args.start,
            "versions": software_versions(),
            "wall_s_this_command": time.perf_counter() - began,
            "summary": summarise(runs, args.task, args.budget) if runs else {},
            "runs": runs,
        }

    for algo in args.algos:
        for seed in seeds:
            runs.append(run_one(setup, args, algo, seed))
            if args.json:
                atomic_write_json(Path(args.json), report())
    result = report()
    try:
        curves: dict[str, Sequence[dict[str, Any]]] = {f"{r['algo']} s{r['seed']}": read_log(r["folder"]) for r in runs}
        plot_learning_curves(curves, Path(args.out) / args.task / "learning_curves.png", args.task)
        twists = {f"{r['algo']} s{r['seed']}": r["motion"] for r in runs}
        plot_twist(twists, setup.evaluator.script.ends.tolist(), Path(args.out) / args.task / "twist.png", args.task)
    except Exception as exc:  # noqa: BLE001 - the chart is optional, the JSON is the result
        result["chart_error"] = str(exc)
    if args.json:
        atomic_write_json(Path(args.json), result)
    else:
        print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
