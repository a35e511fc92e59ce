"""``handio learn`` and the learning part of ``handio demo`` (thesis Chapter 6).

``add_learn_parser(subparsers)`` adds ``learn TASK``; ``run_learning_demo(out_dir, quick)`` is
the main job's learning section: synthetic screw-cap demonstrations -> action gists -> the most
popular -> parameters (Eq. 6.2) -> incremental PSO in MuJoCo -> a learned cylinder rotation,
with Fig. 6.10's curves and the playable parameter file in ``out_dir``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from gist.action import ActionGist
from gist.optional import MissingDependency
from handio.cli_args import positive_float, positive_int
from handio.learning import (
    DEFAULT_METHOD,
    METHODS,
    TASKS,
    learn,
    most_popular_gist,
    plot_learning_curves,
    read_log,
    recordings_gist,
    setup_task,
)
from handio.learning.checkpoint import check_run_folder
from handio.learning.pool import DASK_INSTALL, require_distributed
from handio.recording.gist_files import load_action_gist


def _action_gist(args: argparse.Namespace) -> ActionGist:
    if args.gist:
        return load_action_gist(args.gist)
    if args.demo:
        return recordings_gist(args.demo, args.glove, sigma_s=args.sigma)
    return most_popular_gist(TASKS[args.task].demo)


def _cmd_learn(args: argparse.Namespace) -> int:
    # The folder first: a refused run is refused at once, before a simulator opens; so is a
    # Dask run without dask installed (MissingDependency: exit 2 with the pip line).
    check_run_folder(args.out, resume=args.resume, force=args.force)
    if args.dask is not None:
        require_distributed()
    algo = args.algo or DEFAULT_METHOD
    gist = _action_gist(args)
    setup = setup_task(args.task, gist, frames=args.frames, adaptive=args.adaptive, hand_url=args.hand)
    out = Path(args.out)
    print(
        f"task {args.task} ({algo}): d_m = {setup.space.dim} parameters (Eq. 6.2), "
        f"{setup.space.n_stages} stages, max S_t = {setup.space.dim + 1}"
    )
    summary = learn(
        setup,
        algo,
        out,
        conventional=args.conventional,
        workers=args.workers,
        budget=args.budget,
        seed=args.seed,
        resume=args.resume,
        force=args.force,
        start=args.start,
        dask=args.dask,
    )
    print(
        f"best S_t {summary['best_total']:.3f} of {summary['max_score']} (S_a "
        f"{summary['best_achievement']:.2f}, stages {summary['passed']}) after {summary['trials']} trials, "
        f"{summary['wall_s']:.1f} s"
    )
    try:
        chart = plot_learning_curves({algo: read_log(out)}, out / "learning_curves.png", args.task)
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
    p.add_argument(
        "--sigma",
        type=positive_float(),
        default=None,
        metavar="SECONDS",
        help="GMRF sigma for --demo, seconds, resolved for each recording's rate as in 'handio gist extract' "
        "(default: 5 frames, the setting the tasks were built on)",
    )
    p.add_argument(
        "--algo",
        choices=list(METHODS),
        default=None,
        help="method: "
        + "; ".join(f"{k}: {m.title}" for k, m in METHODS.items())
        + f" (default {DEFAULT_METHOD}, the one that passes the tasks; the thesis's are pso and lsrs)",
    )
    p.add_argument(
        "--conventional",
        action="store_true",
        help="two-sided bounds, all dimensions active (Alg. 4/6) instead of 1* and 2*",
    )
    p.add_argument(
        "--workers", type=positive_int(), default=2, help="trial processes (default 2; with --dask local, its workers)"
    )
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run the trials on a Dask cluster: a scheduler's tcp://HOST:PORT, or 'local' for a LocalCluster "
        f"of --workers processes on 127.0.0.1 (needs {DASK_INSTALL})",
    )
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
        "--hand",
        metavar="URL",
        help="the hand the trials run on (default mujoco://SCENE of the task; e.g. "
        "mujoco://cylinder?friction=0.6&object_scale=1.1, or a shadow-can:// URL)",
    )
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
    quick_settings: dict[str, dict[str, object]] = {"pso": {"n_particles": 40, "n_iter": 5}} if quick else {}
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
