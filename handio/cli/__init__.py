"""The ``handio`` command line.

::

    handio hands                         hand specs and backends found
    handio sim SCENE --play FILE         stream a parameter file on a MuJoCo scene
    handio play FILE --hand URL          stream a parameter file to any hand
    handio demo                          the main job on the embedded default
    handio gist ...                      gist tools (extract, rank, segment, synth, state, check)
    handio learn TASK ...                gist-guided babbling learning (PSO, LSRS, CMA-ES)
    handio refine PARAMS --hand URL      refine on a hand with better/worse/equal answers
    handio record --glove URL --out F    record a data-glove into MCAP
    handio glove-emulator                a CyberGlove on a pseudo-terminal
    handio virtual-hand                  the Shadow hand's firmware, emulated on a CAN bus
    handio vcan-server                   a loopback CAN server speaking socketcand

Exit codes (README, "Errors and exit codes"): 0 ok; 1 the job ran and failed; 2 bad input
(a file, option or URL that handio refuses, one line on stderr); 3 hardware or link fault;
70 a bug in handio (the traceback is printed; please report it); 130 interrupted; 141 stdout's
reader went away (``handio hands | head -1``).
``handio --debug COMMAND ...`` (or ``HANDIO_DEBUG=1``) prints the traceback of any error.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import traceback
from pathlib import Path
from typing import NoReturn

import numpy as np

from gist.optional import MissingDependency
from handio.canlog import can_log
from handio.canlog import log_path as can_log_path
from handio.cli_args import non_negative_int
from handio.config import builtin_config_dir, config_path
from handio.config import one_line as config_one_line
from handio.controller import TrialRecord, load_trial_plan, stream_trial
from handio.errors import (
    BackendNotAvailableError,
    ConfigError,
    DeviceTimeout,
    HandInitializationError,
    HandIOError,
    HandOperationError,
)
from handio.files import check_output
from handio.health import LossLimit
from handio.interface import WorldObserver
from handio.registry import available_backends, backend_class, open_hand
from handio.spec import HandSpec, load_hand_spec

DEFAULT_SCENE = "screw_cap"
DEMO_TRIAL = "screw_cap_turn.yaml"

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_FAULT, EXIT_BUG, EXIT_INTERRUPTED = 0, 1, 2, 3, 70, 130
"""The exit codes (module docstring); 70 is sysexits' EX_SOFTWARE, so that a script can tell
a bug in handio from a job that ran and failed (1)."""
EXIT_BROKEN_PIPE = 141
"""stdout's reader closed early: what a shell reports for a writer killed by SIGPIPE (128 + 13)."""

MAX_MESSAGE = 300
"""Longest error line, characters: a message quoting a huge value (a YAML alias bomb, a long
array) is cut, so that the one line stays readable in a terminal and a log."""


def one_line(text: str, limit: int = MAX_MESSAGE) -> str:
    """``text`` on one line of at most ``limit`` characters (:func:`handio.config.one_line`)."""
    return config_one_line(text, limit)


def exit_code(exc: BaseException) -> int:
    """The exit code for an error reaching :func:`main` (module docstring)."""
    if isinstance(exc, (ConfigError, BackendNotAvailableError, MissingDependency)):
        return EXIT_BAD_INPUT
    if isinstance(exc, (HandInitializationError, HandOperationError, DeviceTimeout)):
        return EXIT_FAULT
    if isinstance(exc, HandIOError):
        return EXIT_BAD_INPUT
    return EXIT_BUG


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one-line errors: ``handio sim: error: argument --seed: ... (see --help)``.

    argparse prints the usage (several lines for a long command) above its error; the usage is
    what ``--help`` is for, and a bad option should read as every other bad input does. The
    subparsers inherit the class (``add_subparsers`` uses the parser's own type).
    """

    def error(self, message: str) -> NoReturn:
        """Print one line naming the option and the value, and exit 2."""
        self.exit(EXIT_BAD_INPUT, one_line(f"{self.prog}: error: {message} (see '{self.prog} --help')") + "\n")


def rotation_deg(record: TrialRecord) -> float:
    """How far the object turned over a trial, degrees.

    A jointed object (the screw cap) reports its joint angle; a free body the angle of the
    relative rotation between its first and last orientation.
    """
    if not record.world:
        return float("nan")
    first, last = record.world[0], record.world[-1]
    if first.object_angle is not None and last.object_angle is not None:
        return float(np.degrees(last.object_angle - first.object_angle))
    dot = abs(float(np.dot(first.object_quaternion, last.object_quaternion)))
    return float(np.degrees(2.0 * np.arccos(min(dot, 1.0))))


def summarize(record: TrialRecord, spec: HandSpec) -> str:
    """A few lines on what a trial did: time, object motion, contacts, safety."""
    lines = [f"frames streamed: {record.n_frames} over {record.times[-1] - record.times[0]:.2f} s on the hand's clock"]
    if record.world:
        moved = np.linalg.norm(record.world[-1].object_position - record.world[0].object_position)
        lines.append(f"object rotation: {rotation_deg(record):+.1f} deg, displacement {moved * 100:.1f} cm")
    lines.append("fingertip contact (fraction of frames touching, max level):")
    for finger in spec.finger_names:
        levels = np.array([s.tactile[finger].level for s in record.states if finger in s.tactile])
        if levels.size:
            lines.append(f"  {finger}: {np.mean(levels > 0):4.0%}  max level {levels.max()}")
    clamped = int(np.sum(np.abs(record.sent - record.planned) > 1e-9))
    lines.append(f"safety filter: {clamped} target values limited; watchdog {record.states[-1].watchdog.value}")
    return "\n".join(lines)


def _play(
    scene: str, plan_path: Path, seed: int, adaptive: bool | None, save: str | None = None
) -> tuple[TrialRecord, HandSpec]:
    plan = load_trial_plan(plan_path)
    if adaptive is not None:
        plan = plan.model_copy(update={"adaptive": adaptive})
    # The scene goes in as a keyword, not inside the URL: 'cylinder?friction=0' is then a
    # scene name the backend refuses, not options slipped in by the back door.
    with open_hand("mujoco://", scene=scene, seed=seed) as hand:
        record = stream_trial(hand, plan, observer=hand)  # the MuJoCo hand observes its world
    if save:
        from handio.recording.trials import save_trial

        save_trial(save, record, plan.frames, meta={"scene": scene, "plan": str(plan_path), "seed": seed})
    return record, hand.spec


def _cmd_hands(args: argparse.Namespace) -> int:
    print("hand specs (configs/hands):")
    for path in sorted((builtin_config_dir() / "hands").glob("*.yaml")):
        spec = load_hand_spec(path.stem)
        print(f"  {spec.name:18s} {spec.side:5s} {spec.n_joints} joints, {spec.n_actuators} actuators")
    print("backends (entry-point group handio.backends):")
    for scheme, target in available_backends().items():
        try:
            backend_class(scheme)
            status = "ok"
        except HandIOError as exc:
            status = f"unavailable: {exc}"
        print(f"  {scheme + '://':14s} {target:36s} {status}")
    return 0


def _check_sim_outputs(args: argparse.Namespace) -> None:
    """Refuse --save/--plot paths before the trial runs (input, folder, missing folder)."""
    if args.save:
        check_output(args.save, "--save", inputs=[args.play])
    if args.plot:
        check_output(args.plot, "--plot", inputs=[args.play] + ([args.save] if args.save else []))


def _cmd_sim(args: argparse.Namespace) -> int:
    _check_sim_outputs(args)
    from handio.teleop.view import sim_view_or_video

    if (code := sim_view_or_video(args)) is not None:  # --view / --video, before the plain run
        return code
    record, spec = _play(args.scene, Path(args.play), args.seed, args.adaptive, args.save)
    print(summarize(record, spec))
    if args.save:
        print(f"trial: {args.save} (check it with: handio gist check {args.save} --task TASK)")
    if args.plot:
        from handio.recording.plots import plot_trial

        print(f"plot: {plot_trial(record, spec, Path(args.plot), f'{args.scene}: {args.play}')}")
    return 0


def _loss_limit(text: str) -> LossLimit:
    try:
        return LossLimit.parse(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _cmd_play(args: argparse.Namespace) -> int:
    plan = load_trial_plan(args.file)
    with open_hand(args.hand) as hand, can_log(args.can_log, hand):
        hand.wait_ready()
        observer = hand if isinstance(hand, WorldObserver) else None
        try:
            record = stream_trial(hand, plan, observer=observer)
        except (DeviceTimeout, HandOperationError):
            # The link failed mid-trial: show what it went through, then the one-line error (3).
            health = hand.link_health()
            if health is not None:
                print(health.table(), flush=True)
            raise
        spec = hand.spec
    print(summarize(record, spec))
    last = record.states[-1]
    print(f"lost cycles: {last.lost_cycles}, errors: {last.errors}")
    if record.health is None:
        return 0
    print(record.health.table())
    faults = record.health.faults(args.max_lost, allow_halts=args.allow_halts, allow_flags=args.allow_flags)
    if faults:
        print(f"handio play: link fault: {'; '.join(faults)}", file=sys.stderr)
        return 3
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    out = check_output(args.out, "--out", folder=True)
    began = time.perf_counter()
    print(f"== hand: scripted grasp-and-turn on the {DEFAULT_SCENE} scene (MuJoCo) ==")
    record, spec = _play(DEFAULT_SCENE, config_path("trials", DEMO_TRIAL), seed=0, adaptive=None)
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``handio`` command."""
    parser = ArgumentParser(
        prog="handio",
        description="In-hand manipulation learning from human demonstration, on simulated "
        "and real Shadow hands (one typed hand interface; MuJoCo, CAN, CyberGlove backends).",
    )
    parser.add_argument(
        "--debug", action="store_true", help="print the traceback of an error (also: environment HANDIO_DEBUG=1)"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("hands", help="list hand specs and backends found")
    p.set_defaults(func=_cmd_hands)

    p = sub.add_parser(
        "sim",
        help="stream a parameter file on a MuJoCo scene and print what happened",
        description="Open mujoco://SCENE at its grasp pose, stream the parameter file's "
        "meta-motion commands through the frame-streaming controller (Algorithm 3, Eq. 6.1) "
        "and the safety filter, and print the object's motion and the fingertip contacts.",
    )
    p.add_argument("scene", help="scene name: screw_cap, cylinder, thin_cylinder, star_prism, tea_caddy")
    p.add_argument("--play", required=True, metavar="FILE", help="parameter file (YAML/JSON)")
    p.add_argument("--seed", type=non_negative_int(), default=0, help="simulation seed (default 0)")
    p.add_argument("--plot", metavar="PNG", help="write a chart of the trial (needs handio[viz])")
    p.add_argument("--save", metavar="TRIAL", help="write the trial record (.npz) for 'handio gist check'")
    from handio.teleop.view import add_view_options

    add_view_options(p)
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--adaptive", dest="adaptive", action="store_true", default=None, help="force adaptive grasping control on"
    )
    group.add_argument(
        "--no-adaptive", dest="adaptive", action="store_false", help="force adaptive grasping control off"
    )
    p.set_defaults(func=_cmd_sim)

    p = sub.add_parser(
        "play",
        help="stream a parameter file to any hand (simulated or real) by URL",
        description="The same controller as 'sim', on any backend: e.g. --hand "
        "'shadow-can://?interface=socketcan&channel=can0' for a real hand, or the virtual hand "
        "through 'handio vcan-server'. Runs on the hand's clock (wall time for hardware).",
    )
    p.add_argument("file", help="parameter file (YAML/JSON), e.g. a learned one")
    p.add_argument("--hand", required=True, metavar="URL", help="hand URL (see 'handio hands')")
    p.add_argument(
        "--can-log",
        type=can_log_path,
        metavar="FILE",
        help="log the hand's CAN frames (.log candump, .asc, .blf; shadow-can hands)",
    )
    p.add_argument(
        "--max-lost",
        type=_loss_limit,
        default=LossLimit.parse("0.1%"),
        metavar="N|P%",
        help="exit 3 when more cycles than this were lost or late: a count (5) or a share "
        "of the cycles sent (default 0.1%%); a hand with a link only",
    )
    p.add_argument(
        "--allow-halts",
        action="store_true",
        help="do not exit 3 on watchdog halts (motors the hand stopped while commanded)",
    )
    p.add_argument(
        "--allow-flags",
        action="store_true",
        help="do not exit 3 on motor fault flags (H-bridge fault, over temperature, ...)",
    )
    p.epilog = (
        "After the summary a hand with a link (shadow-can) prints its link health. Exit 3: "
        "the link was lost, more than --max-lost cycles lost or late, a watchdog halt or a "
        "motor flag (unless allowed)."
    )
    p.set_defaults(func=_cmd_play)

    p = sub.add_parser(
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
    p.set_defaults(func=_cmd_demo)

    from backends.cyberglove.cli import add_parsers as add_glove_parsers
    from backends.shadow_can.cli import add_parsers as add_can_parsers
    from handio.cli.gist import add_gist_parser
    from handio.cli.learn import add_learn_parser
    from handio.cli.record import add_parsers as add_record_parsers
    from handio.cli.refine import add_refine_parser
    from handio.cli.state import add_state_parsers

    add_learn_parser(sub)
    add_refine_parser(sub)
    add_record_parsers(sub)
    add_can_parsers(sub)
    add_glove_parsers(sub)
    from handio.cli.teleop import add_parsers as add_teleop_parsers

    add_teleop_parsers(sub)

    gist = add_gist_parser(sub)
    add_state_parsers(next(a for a in gist._actions if isinstance(a, argparse._SubParsersAction)))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``handio`` console script; returns the exit code.

    handio's own errors print one line, ``handio: error: ...`` (at most :data:`MAX_MESSAGE`
    characters), and exit 2 for bad input or 3 for a hardware or link fault; any other
    exception is a bug in handio and prints its traceback with a request to report it (70).
    ``--debug`` prints the traceback of handio's errors too.
    """
    args = build_parser().parse_args(argv)
    debug = args.debug or os.environ.get("HANDIO_DEBUG", "") not in ("", "0")
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's last flush
        return code
    except KeyboardInterrupt:
        print("handio: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader of stdout went away (`handio hands | head -1`): not an error of the job.
        # Point stdout at /dev/null so that the interpreter's last flush does not fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except (HandIOError, MissingDependency) as exc:
        if debug:
            traceback.print_exc()
        print(one_line(f"handio: error: {exc}"), file=sys.stderr)
        return exit_code(exc)
    except Exception as exc:  # a bug: every bad input should have been a HandIOError
        traceback.print_exc()
        print(
            one_line(
                f"handio: internal error ({type(exc).__name__}): this is a bug in handio; please "
                "report it with the command line and the traceback above"
            ),
            file=sys.stderr,
        )
        return EXIT_BUG


if __name__ == "__main__":
    sys.exit(main())
