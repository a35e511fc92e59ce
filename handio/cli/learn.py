"""``handio learn`` and the learning part of ``handio demo`` (thesis Chapter 6).

``add_learn_parser(subparsers)`` adds ``learn TASK``; ``run_learning_demo(out_dir, quick)`` is
the main job's learning section: synthetic screw-cap demonstrations -> action gists -> the most
popular -> parameters (Eq. 6.2) -> incremental PSO in MuJoCo -> a learned cylinder rotation,
with Fig. 6.10's curves and the playable parameter file in ``out_dir``.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gist.action import ActionGist, GistParams, extract_action_gist
from gist.learn import make_optimizer
from gist.optional import MissingDependency
from gist.popularity import rank_gists
from gist.synth import generate
from handio.cli_args import positive_float, positive_int
from handio.controller import load_trial_plan
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.learning import (
    TASKS,
    LearningSetup,
    make_executor,
    plot_learning_curves,
    read_log,
    run_learning,
    setup_task,
)
from handio.learning.checkpoint import check_run_folder
from handio.recording.gist_files import load_action_gist
from handio.recording.glove_files import load_glove_recording


@dataclass(frozen=True)
class Method:
    """A learning method of ``handio learn --algo``: an optimiser and its settings.

    Attributes:
        optimizer: the registered optimiser (:func:`gist.learn.make_optimizer`).
        settings: its keyword settings.
        title: a line for summaries and charts.
    """

    optimizer: str
    settings: dict[str, object]
    title: str


_LOCAL: dict[str, object] = {
    "n_particles": 50,
    "n_iter": None,
    "w": 0.7298,
    "phi_p": 1.4962,
    "phi_c": 1.4962,
    "cluster_size": 5,
    "demo_particles": 0,
    "start_spread": 0.05,
    "batch": 2,
    "rejoin": 0.05,
}

METHODS: dict[str, Method] = {
    # The thesis's settings (§6.3.2, §6.4.1); LSRS uses the same particle count, so its line
    # search alone far exceeds a 4,000-trial budget, as it would have in the thesis. The PSO
    # methods search until the trial budget is spent: the thesis's 4,000 trials are 20 iterations
    # of 200 particles (80 of 50 for the local PSO), and a larger --budget runs more.
    "pso": Method("pso", {"n_particles": 200, "n_iter": None}, "PSO (the thesis's settings)"),
    "lsrs": Method("lsrs", {"n_particles": 200, "n_iter": 20, "n_iter_ls": 5}, "LSRS (the thesis's)"),
    # The same 4,000 trials, searched locally: started around the demonstration and the null
    # motion, asynchronous as Alg. 5 (two particles at a time, one per worker of a 2-core
    # machine; 8 passed fewer seeds), constriction coefficients, and particles that lag a stage
    # behind and stopped rising rejoin the leaders (gist/learn/pso.py; README).
    "pso-local": Method("pso", _LOCAL, "PSO local (started at the demonstration, asynchronous, laggards rejoin)"),
    # The same, with trials of the same S_t ranked by how near their failed stage came (of two
    # that miss only the checkpoint's 90 degrees, the one that turned the rod further): it passes
    # more thinner-cylinder seeds (5 of 20 against 1) and fewer cylinder seeds (10 of 20 against 16;
    # README).
    "pso-close": Method(
        "pso", {**_LOCAL, "tie_break": True}, "PSO local, ties of S_t broken by how near the failed stage came"
    ),
    "cma": Method("cma", {}, "CMA-ES (beyond the thesis)"),
    # The same tie-break for CMA-ES's ranking: 10 of 10 cylinder seeds against 8, 6 of 10
    # thinner-cylinder seeds against 2, and the star prism's eight stages (README).
    "cma-close": Method("cma", {"tie_break": True}, "CMA-ES, ties of S_t broken by how near the failed stage came"),
    # cma-close until its best stalls, then BIPOP restarts at the best (gist/learn/restarts.py, docs/learning.md)
    "cma-restarts": Method(
        "cma-restarts", {"regime": "bipop", "tie_break": True}, "CMA-ES, BIPOP restarts at the best"
    ),
}


GIST_PARAMS = GistParams.best(sigma=5.0)
"""Extraction settings for the demonstrations the learning stage reads: the best setting of
:class:`~gist.action.GistParams` (a sensor flickering between two counts is still, the
CyberGlove's between-finger abduction sensors do not keep a finger from idling) at sigma 5
frames, which gives the popular screw-cap gist the structure of Fig. 6.8 (thumb 6-7, first
6-5, middle 5-2, ring 5-idle-1 up to the last check of Tab. 6.1: ``d_m = 40``)."""


def most_popular_gist(scenario: str) -> ActionGist:
    """The most popular action gist (Eq. 5.3) of a scenario's synthetic demonstration set (its
    default seed, the one the task files' stage ends were resolved on; under 1 s).
    """
    layout = load_glove_layout("cyberglove_22")
    params = GIST_PARAMS
    demos = generate(scenario)
    gists = [extract_action_gist(d.raw, d.times, layout.channel_map(), params, d.raw_bits) for d in demos]
    ranking = rank_gists([g.sequence(include_idle=False) for g in gists])
    return gists[ranking[0].index]


def _action_gist(args: argparse.Namespace) -> ActionGist:
    if args.gist:
        return load_action_gist(args.gist)
    if args.demo:
        layout = load_glove_layout(args.glove)
        recs = [load_glove_recording(p, layout) for p in args.demo]
        params = dataclasses.replace(GIST_PARAMS, sigma=args.sigma)
        gists = [extract_action_gist(r.raw, r.times, layout.channel_map(), params, layout.raw_bits) for r in recs]
        return gists[rank_gists([g.sequence(include_idle=False) for g in gists])[0].index]
    return most_popular_gist(TASKS[args.task].demo)


def learn(
    setup: LearningSetup,
    algo: str,
    out_dir: Path,
    *,
    conventional: bool = False,
    workers: int = 2,
    budget: int = 4000,
    seed: int = 0,
    resume: bool = False,
    force: bool = False,
    stop_when_passed: bool = False,
    settings: dict[str, object] | None = None,
    start: Path | str | None = None,
) -> dict[str, object]:
    """One learning run on a local process pool; returns a summary (JSON-ready).

    ``algo`` is a :data:`METHODS` name; ``settings``, if given, replace its settings; ``start``
    is a plan file learned with the same gist to start from (:meth:`LearningSetup.problem`);
    ``resume`` and ``force`` are :func:`~handio.learning.run_learning`'s.

    Raises:
        ConfigError: unknown algorithm, a start plan that does not fit the gist, or a run folder
            that may not be started or resumed (:func:`~handio.learning.checkpoint.check_run_folder`).
    """
    if algo not in METHODS:
        raise ConfigError(f"algo: unknown {algo!r}; known: {list(METHODS)}")
    method = METHODS[algo]
    plan = None if start is None else load_trial_plan(start)
    try:
        problem = setup.problem(conventional=conventional, start=plan)
    except ConfigError as exc:  # raised only for a start plan that does not fit
        raise ConfigError(f"{start}: {exc}") from exc
    opt = make_optimizer(method.optimizer, problem, np.random.default_rng(seed), **(settings or method.settings))
    label = algo if start is None else f"{algo}, started from {start}"
    check_run_folder(out_dir, resume=resume, force=force)  # before any worker starts
    with make_executor(workers) as executor:
        state = run_learning(
            setup,
            opt,
            executor,
            out_dir,
            budget=budget,
            workers=workers,
            resume=resume,
            force=force,
            stop_when_passed=stop_when_passed,
            method=label,
        )
    best = state.optimizer.best_score
    if best is None:
        raise ConfigError(f"{algo}: the search ended before its first trial")
    return {
        "algo": algo + (" conventional" if conventional else " incremental"),
        "method": algo,
        "conventional": conventional,
        "seed": seed,
        "start": None if start is None else str(start),
        "d_m": setup.space.dim,
        "best_total": best.total,
        "max_score": setup.space.dim + 1,
        "best_achievement": best.achievement,
        "passed": f"{best.passed}/{best.n_stages}",
        "trials": state.optimizer.trials,
        "wall_s": state.wall_s,
        "first_pass_trials": state.first_pass_trials,
        "first_pass_wall_s": state.first_pass_wall_s,
        "trials_per_s": state.optimizer.trials / state.wall_s if state.wall_s else None,
    }


def _cmd_learn(args: argparse.Namespace) -> int:
    # The folder first: a refused run is refused at once, before a simulator opens.
    check_run_folder(args.out, resume=args.resume, force=args.force)
    gist = _action_gist(args)
    setup = setup_task(args.task, gist, frames=args.frames, adaptive=args.adaptive)
    out = Path(args.out)
    print(
        f"task {args.task}: d_m = {setup.space.dim} parameters (Eq. 6.2), "
        f"{setup.space.n_stages} stages, max S_t = {setup.space.dim + 1}"
    )
    summary = learn(
        setup,
        args.algo,
        out,
        conventional=args.conventional,
        workers=args.workers,
        budget=args.budget,
        seed=args.seed,
        resume=args.resume,
        force=args.force,
        start=args.start,
    )
    print(
        f"best S_t {summary['best_total']:.3f} of {summary['max_score']} (S_a "
        f"{summary['best_achievement']:.2f}, stages {summary['passed']}) after {summary['trials']} trials, "
        f"{summary['wall_s']:.1f} s"
    )
    try:
        chart = plot_learning_curves({args.algo: read_log(out)}, out / "learning_curves.png", args.task)
        print(f"curves: {chart}")
    except MissingDependency as exc:
        print(f"(no curves: {exc})")
    print(f"replay: handio sim {setup.task.scene} --play {out / 'best_plan.yaml'}")
    return 0


def add_learn_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:  # type: ignore[type-arg]
    """Add ``handio learn TASK``; it sets ``func(args) -> exit code``."""
    p = subparsers.add_parser(
        "learn",
        help="learn an in-hand skill from a demonstration (gist-guided babbling, Chapter 6)",
        description="Parameters from the action gist (Eq. 6.2, bounds 1*), trials in MuJoCo checked "
        "stage by stage against the task's state-action gist (Eq. 6.3-6.4), PSO/LSRS/CMA-ES. Without "
        "--demo or --gist the task's synthetic demonstrations give the most popular gist.",
    )
    p.add_argument("task", choices=sorted(TASKS), help="task (scene + state-action gist script)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--demo", nargs="+", metavar="REC", help="glove recordings (CSV) of the task")
    src.add_argument("--gist", metavar="GIST.json", help="an action gist (handio gist extract --json)")
    p.add_argument("--glove", default="cyberglove_22", help="glove layout for --demo (default %(default)s)")
    p.add_argument("--sigma", type=positive_float(), default=5.0, help="GMRF sigma for --demo, frames (default 5)")
    p.add_argument(
        "--algo",
        choices=list(METHODS),
        default="pso",
        help="method: " + "; ".join(f"{k}: {m.title}" for k, m in METHODS.items()) + " (default pso)",
    )
    p.add_argument(
        "--conventional",
        action="store_true",
        help="two-sided bounds, all dimensions active (Alg. 4/6) instead of 1* and 2*",
    )
    p.add_argument("--workers", type=positive_int(), default=2, help="trial processes (default 2)")
    p.add_argument(
        "--budget",
        type=positive_int(),
        default=4000,
        help="most trials (default 4000, the thesis's); PSO and CMA-ES search until it is spent",
    )
    p.add_argument(
        "--start",
        metavar="PLAN.yaml",
        help="start from a plan learned with the same gist for another object (e.g. the cylinder's "
        "for the thinner cylinder) instead of the demonstration: the local PSO and CMA-ES search around "
        "it in every stage; pso and lsrs start one particle there, as they do at the demonstration",
    )
    p.add_argument("--frames", type=positive_int(), help="frames per trial (default: the task's)")
    p.add_argument(
        "--no-adaptive",
        dest="adaptive",
        action="store_false",
        help="switch adaptive grasping control (§6.2) off (on by default, as the thesis's first attempts)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="the search's random seed (default 0); the synthetic demonstrations keep theirs, so a "
        "seed's run is benchmarks/learning.py's run of that seed",
    )
    again = p.add_mutually_exclusive_group()
    again.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in RUN_DIR from its checkpoint.json (to the result it would have had)",
    )
    again.add_argument(
        "--force",
        action="store_true",
        help="start over in a RUN_DIR that holds a run (its log, checkpoint and results are removed)",
    )
    p.add_argument("--out", required=True, metavar="RUN_DIR", help="run folder (log, checkpoint, best plan)")
    p.set_defaults(func=_cmd_learn)
    return p


def run_learning_demo(out_dir: Path | str, quick: bool) -> str:
    """The learning part of the main job; returns a printable summary.

    Synthetic screw-cap demonstrations -> most popular action gist -> cylinder rotation
    parameters -> incremental PSO on 2 local workers: the thesis's 20 x 200 trials (``quick``:
    5 x 40), then the local PSO and incremental CMA-ES (each up to 4,000 trials, ending when
    every stage passes; ``quick``: 200) -> ``out_dir/learn/<algo>/best_plan.yaml`` and
    ``out_dir/learn/learning_curves.png``.
    """
    out = Path(out_dir) / "learn"
    began = time.perf_counter()
    gist = most_popular_gist("screw_cap")
    setup = setup_task("cylinder_rotation", gist)
    quick_settings = {"pso": {"n_particles": 40, "n_iter": 5}} if quick else {}
    lines = [
        "Learning: cylinder rotation from the most popular screw-cap gist (MuJoCo)",
        f"  parameters d_m = {setup.space.dim} (Eq. 6.2), stages {setup.space.n_stages}, "
        f"searched {int(setup.space.searchable.sum())}",
    ]
    curves = {}
    for algo in ("pso", "pso-local", "cma"):
        title = f"{METHODS[algo].title}, incremental"
        # The demo's run folders are its own output: a second demo starts them over.
        summary = learn(
            setup,
            algo,
            out / algo,
            workers=2,
            budget=200 if quick else 4000,
            force=True,
            settings=quick_settings.get(algo),
            stop_when_passed=algo != "pso",
        )
        lines += [
            f"  {title}: best S_t {summary['best_total']:.2f} of {summary['max_score']}  "
            f"S_a {summary['best_achievement']:.2f}  stages passed {summary['passed']}",
            f"    {summary['trials']} trials in {summary['wall_s']:.0f} s "
            f"({summary['trials_per_s']:.1f} trials/s, 2 workers)"
            + ("" if summary["first_pass_trials"] is None else "; every stage passed"),
            f"    replay: handio sim cylinder --play {out / algo / 'best_plan.yaml'}",
        ]
        curves[algo] = read_log(out / algo)
    try:
        chart = plot_learning_curves(curves, out / "learning_curves.png", "cylinder rotation (Fig. 6.10)")
        lines.append(f"  curves: {chart}")
    except MissingDependency as exc:
        lines.append(f"  curves skipped: {exc}")
    lines.append(f"  ({time.perf_counter() - began:.0f} s)")
    return "\n".join(lines)
