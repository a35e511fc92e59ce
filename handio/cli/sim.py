"""``handio sim`` and ``handio play``: stream a parameter file to a hand and say what happened.

::

    handio sim cylinder --play plan.yaml --save trial.npz             # a scene name: mujoco://cylinder
    handio sim 'mujoco://cylinder?friction=0.6&object_scale=1.1' --play plan.yaml --save t.npz
    handio play plan.yaml --hand 'shadow-can://?interface=socketcan&channel=can0' --save t.npz

Both run the frame-streaming controller (Algorithm 3, Eq. 6.1) through the safety filter and
print the object's motion (a hand that observes its world), the fingertip contacts and the
filter's work; ``--save`` writes the trial for ``handio gist check``. ``sim`` adds a seed, the
adaptive-grasping switch, a chart, the viewer and a video; ``play`` the link health of a hand
behind a link, and exit 3 when the link failed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any
from urllib.parse import parse_qsl, urlsplit

import numpy as np

from handio.canlog import can_log
from handio.canlog import log_path as can_log_path
from handio.cli_args import non_negative_int
from handio.controller import TrialPlan, TrialRecord, load_trial_plan, stream_trial
from handio.errors import ConfigError, DeviceTimeout, HandOperationError
from handio.files import check_output
from handio.health import LossLimit
from handio.interface import HandInterface, WorldObserver
from handio.recording.trials import object_motion_line
from handio.registry import open_hand
from handio.spec import HandSpec

DEFAULT_SCENE = "screw_cap"
"""The MuJoCo scene of ``handio demo``'s scripted turn."""


def summarize(record: TrialRecord, spec: HandSpec) -> str:
    """A few lines on what a trial did: time, object motion, contacts, safety."""
    lines = [f"frames streamed: {record.n_frames} over {record.times[-1] - record.times[0]:.2f} s on the hand's clock"]
    if record.world:
        # The twist about the object's own axis, not the whole rotation: a prism that tips over
        # has not turned (§6.4.2's gait is judged by the twist).
        lines.append(object_motion_line(record))
    lines.append("fingertip contact (fraction of frames touching, max level):")
    for finger in spec.finger_names:
        levels = np.array([s.tactile[finger].level for s in record.states if finger in s.tactile])
        if levels.size:
            lines.append(f"  {finger}: {np.mean(levels > 0):4.0%}  max level {levels.max()}")
    clamped = int(np.sum(np.abs(record.sent - record.planned) > 1e-9))
    lines.append(f"safety filter: {clamped} target values limited; watchdog {record.states[-1].watchdog.value}")
    return "\n".join(lines)


def sim_hand(text: str, seed: int | None) -> tuple[str, dict[str, Any]]:
    """The hand ``handio sim TEXT`` opens: ``(url, keyword overrides)`` for :func:`open_hand`.

    A scene name (or an MJCF file) is the shorthand for ``mujoco://``: it goes in as a keyword,
    not inside the URL, so ``cylinder?friction=0`` is a scene name the backend refuses, not
    options slipped in by the back door. Anything with ``://`` is a hand URL, used as given.

    Args:
        text: a scene name, an MJCF file, or a hand URL.
        seed: ``--seed`` (None: the URL's, else 0); for a URL it joins the URL's options, so a
            backend without a seed refuses it as it refuses any unknown option.

    Raises:
        ConfigError: ``--seed`` given for a URL that has its own ``seed``.
    """
    if "://" not in text:
        return "mujoco://", {"scene": text, "seed": 0 if seed is None else seed}
    if seed is None:
        return text, {}
    query = urlsplit(text).query
    if "seed" in dict(parse_qsl(query)):
        raise ConfigError(f"--seed {seed}: the hand URL {text!r} has a seed of its own; give it once")
    joint = "&" if query else ("" if text.endswith("?") else "?")
    return f"{text}{joint}seed={seed}", {}


def open_and_stream(
    url: str, plan: TrialPlan, overrides: dict[str, Any] | None = None, can_log_file: Path | None = None
) -> tuple[TrialRecord, HandSpec]:
    """Open the hand, stream ``plan`` and close it; the world is observed where the hand can.

    A hand behind a link (shadow-can) whose link fails mid-trial prints its link health, then
    the error goes on to the door (exit 3).
    """
    with open_hand(url, **(overrides or {})) as hand, can_log(can_log_file, hand):
        hand.wait_ready()
        observer = hand if isinstance(hand, WorldObserver) else None
        try:
            record = stream_trial(hand, plan, observer=observer)
        except (DeviceTimeout, HandOperationError):
            _print_health(hand)
            raise
        return record, hand.spec


def _print_health(hand: HandInterface) -> None:
    health = hand.link_health()
    if health is not None:
        print(health.table(), flush=True)


def _save(path: str, record: TrialRecord, plan: TrialPlan, meta: dict[str, Any]) -> None:
    from handio.recording.trials import save_trial

    save_trial(path, record, plan.frames, meta=meta)
    print(f"trial: {path} (check it with: handio gist check {path} --task TASK)")


def _add_save(p: argparse.ArgumentParser) -> None:
    p.add_argument("--save", metavar="TRIAL", help="write the trial record (.npz) for 'handio gist check'")


def add_sim_parser(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``sim``."""
    p = subparsers.add_parser(
        "sim",
        help="stream a parameter file on a MuJoCo scene (or any hand URL) and print what happened",
        description="Open the hand (a scene name stands for mujoco://SCENE) at its grasp pose, stream "
        "the parameter file's meta-motion commands through the frame-streaming controller (Algorithm 3, "
        "Eq. 6.1) and the safety filter, and print the object's motion and the fingertip contacts.",
    )
    p.add_argument(
        "hand",
        metavar="SCENE|URL",
        help="a scene (screw_cap, cylinder, thin_cylinder, star_prism, tea_caddy) or an MJCF file, or a "
        "hand URL such as 'mujoco://cylinder?friction=0.6&object_scale=1.1'",
    )
    p.add_argument("--play", required=True, metavar="FILE", help="parameter file (YAML/JSON)")
    p.add_argument("--seed", type=non_negative_int(), default=None, help="simulation seed (default: the URL's, else 0)")
    p.add_argument("--plot", metavar="PNG", help="write a chart of the trial (needs handio[viz])")
    _add_save(p)
    from handio.teleop.view import add_view_options

    add_view_options(p)
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--adaptive", dest="adaptive", action="store_true", default=None, help="force adaptive grasping control on"
    )
    group.add_argument(
        "--no-adaptive", dest="adaptive", action="store_false", help="force adaptive grasping control off"
    )
    p.set_defaults(func=cmd_sim)


def cmd_sim(args: argparse.Namespace) -> int:
    """Run ``handio sim``; returns the exit status."""
    url, overrides = sim_hand(args.hand, args.seed)
    if args.save:  # refused before the trial runs (the input, a folder, a missing folder)
        check_output(args.save, "--save", inputs=[args.play])
    if args.plot:
        check_output(args.plot, "--plot", inputs=[args.play] + ([args.save] if args.save else []))
    from handio.teleop.view import sim_view_or_video

    if (args.view or args.video) and urlsplit(url).scheme != "mujoco":
        raise ConfigError(f"--view/--video show a MuJoCo hand; {args.hand!r} is not a mujoco:// hand")
    if (code := sim_view_or_video(args, url, overrides)) is not None:  # --view / --video, before the plain run
        return code
    plan = load_trial_plan(Path(args.play))
    if args.adaptive is not None:
        plan = plan.model_copy(update={"adaptive": args.adaptive})
    record, spec = open_and_stream(url, plan, overrides)
    print(summarize(record, spec))
    if args.save:
        meta = {"hand": args.hand, "plan": str(args.play), "seed": overrides.get("seed", args.seed)}
        if "scene" in overrides:
            meta["scene"] = overrides["scene"]
        _save(args.save, record, plan, meta)
    if args.plot:
        from handio.recording.plots import plot_trial

        print(f"plot: {plot_trial(record, spec, Path(args.plot), f'{args.hand}: {args.play}')}")
    return 0


def _loss_limit(text: str) -> LossLimit:
    try:
        return LossLimit.parse(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_play_parser(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``play``."""
    p = subparsers.add_parser(
        "play",
        help="stream a parameter file to any hand (simulated or real) by URL",
        description="The same controller as 'sim', on any backend: e.g. --hand "
        "'shadow-can://?interface=socketcan&channel=can0' for a real hand, or the virtual hand "
        "through 'handio vcan-server'. Runs on the hand's clock (wall time for hardware).",
    )
    p.add_argument("file", help="parameter file (YAML/JSON), e.g. a learned one")
    p.add_argument("--hand", required=True, metavar="URL", help="hand URL (see 'handio hands')")
    _add_save(p)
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
    p.set_defaults(func=cmd_play)


def cmd_play(args: argparse.Namespace) -> int:
    """Run ``handio play``; returns the exit status (3: a link fault, see the epilog)."""
    if args.save:
        check_output(args.save, "--save", inputs=[args.file])
    plan = load_trial_plan(args.file)
    record, spec = open_and_stream(args.hand, plan, can_log_file=args.can_log)
    print(summarize(record, spec))
    last = record.states[-1]
    print(f"lost cycles: {last.lost_cycles}, errors: {last.errors}")
    if args.save:  # before the health verdict: a trial with a link fault is worth keeping
        _save(args.save, record, plan, {"hand": args.hand, "plan": str(args.file)})
    if record.health is None:
        return 0
    print(record.health.table())
    faults = record.health.faults(args.max_lost, allow_halts=args.allow_halts, allow_flags=args.allow_flags)
    if faults:
        print(f"handio play: link fault: {'; '.join(faults)}", file=sys.stderr)
        return 3
    return 0
