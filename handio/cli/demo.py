"""``handio demo``: the main job on embedded data, headless, in one command."""

from __future__ import annotations

import argparse
import time

from gist.optional import MissingDependency
from handio.cli.sim import DEFAULT_SCENE, open_and_stream, summarize
from handio.config import config_path
from handio.controller import load_trial_plan
from handio.files import check_output

DEMO_TRIAL = "screw_cap_turn.yaml"
"""The scripted grasp-and-turn (``configs/trials``) the demo plays first."""


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the demo: a scripted turn, the action gists, learning; returns 0."""
    out = check_output(args.out, "--out", folder=True)
    began = time.perf_counter()
    print(f"== hand: scripted grasp-and-turn on the {DEFAULT_SCENE} scene (MuJoCo) ==")
    plan = load_trial_plan(config_path("trials", DEMO_TRIAL))
    record, spec = open_and_stream("mujoco://", plan, {"scene": DEFAULT_SCENE, "seed": 0})
    print(summarize(record, spec))
    try:
        from handio.recording.plots import plot_trial

        print(f"plot: {plot_trial(record, spec, out / 'screw_cap_trial.png', 'screw cap: scripted turn')}")
    except MissingDependency as exc:
        print(f"(no plot: {exc})")
    from handio.cli.gist import run_gist_demo

    print("\n== action gist: synthetic screw-cap demonstrations ==")
    print(run_gist_demo(out))
    from handio.cli.learn import run_learning_demo

    print("\n== learning: cylinder rotation from the most popular screw-cap gist (MuJoCo) ==")
    print(run_learning_demo(out, quick=args.quick))
    print(f"\ndemo finished in {time.perf_counter() - began:.1f} s; files in {out}/")
    return 0


def add_parsers(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``demo``."""
    p = subparsers.add_parser(
        "demo",
        help="run the main job on the embedded default (headless)",
        description="The main job on embedded data: a scripted grasp-and-turn on the screw-cap "
        "scene; action gists of synthetic screw-cap demonstrations, the most popular one, and a "
        "periodic segmentation; then incremental PSO (the thesis's settings, then the local PSO) and "
        "CMA-ES learn a cylinder rotation from that gist in MuJoCo. Charts go to --out when matplotlib is installed.",
    )
    p.add_argument("--out", default="handio_demo", help="folder for charts (default ./handio_demo)")
    p.add_argument(
        "--quick",
        action="store_true",
        help="smaller learning budgets (the thesis's PSO 5 x 40 trials instead of 20 x 200, "
        "the local PSO and CMA-ES 200 instead of up to 4,000)",
    )
    p.set_defaults(func=cmd_demo)
