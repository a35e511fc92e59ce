"""``handio gist state`` and ``handio gist check``: state gists from recordings, trials checked.

::

    handio gist state REC --action GIST.json --out SCRIPT.yaml [--plot PNG]
    handio gist check TRIAL --task TASK [--all] [--json OUT]

``add_state_parsers(gist_subparsers)`` adds both under the ``gist`` group that
:func:`handio.cli_gist.add_gist_parser` creates; each sets ``func(args) -> exit code``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gist.action import ActionGist
from gist.sources import TactileFilter, tactile_contact
from gist.state import (
    ExtractionRules,
    Signal,
    StateSamples,
    TrialCheck,
    check_trial,
    extract_state_gist,
    frame_times,
)
from gist.sync import synchronise
from handio.errors import ConfigError
from handio.trial_io import load_state_recording, load_task, load_trial, save_gist, trial_samples


def _load_action(path: str) -> ActionGist:
    try:
        return ActionGist.from_json(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"action gist {path!r} does not exist") from None
    except ValueError as exc:
        raise ConfigError(f"{path}: not an action gist JSON file ({exc})") from exc


def _cmd_state(args: argparse.Namespace) -> int:
    action = _load_action(args.action)
    rec = load_state_recording(args.rec)
    times = frame_times(action)
    samples = (
        synchronise(rec.streams, times) if rec.streams else StateSamples(times, times * 0.0, {})
    )
    signals = dict(samples.signals)
    settings = TactileFilter(threshold=args.tactile_threshold)
    for finger, frames in rec.tactile.items():
        contact = tactile_contact(rec.tactile_times, frames, times, settings=settings)
        signals[f"contact.{finger}"] = Signal(
            contact, rec.tactile_sensor, "contact", rec.tactile_times, frames
        )
    samples = StateSamples(times, samples.progress, signals)
    rules = ExtractionRules(kept_threshold_m=args.kept_threshold, image_radius=args.image_radius)
    fingers = args.fingers.split(",") if args.fingers else None
    gist = extract_state_gist(
        action,
        samples,
        args.name or Path(args.rec).stem,
        rules,
        fingers=fingers,
        min_stage_frames=args.min_stage_frames,
        times=times,
        description=f"extracted from {Path(args.rec).name} with {Path(args.action).name}",
    )
    save_gist(args.out, gist)
    n = sum(len(s.criteria) for s in gist.stages)
    print(
        f"{len(gist.stages)} stages, {n} criteria from signals {sorted(signals)}; wrote {args.out}"
    )
    if args.plot:
        from gist.state_charts import state_action_gist_chart

        fig = state_action_gist_chart(gist)
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.plot, dpi=110)
        print(f"chart: {args.plot}")
    return 0


def format_check(check: TrialCheck) -> str:
    """A per-stage table of a trial check, the first failed stage and ``S_a``."""
    lines = []
    for r in check.stages:
        verdict = "pass" if r.passed else ("FAIL" if r.complete else "incomplete")
        lines.append(f"stage {r.index}: {verdict:10s} {r.fraction:6.1%} of {r.n_samples} samples")
        for c in r.criteria:
            value = "" if c.value is None else f"  (value {c.value:.3g})"
            mark = "ok " if c.passed else "no "
            label = c.criterion.describe()
            lines.append(f"    {mark} {label:34s} {c.fraction:6.1%}  [{c.sensor}]{value}")
    failed = check.first_failed_stage
    lines.append(
        f"all {check.n_stages} stages passed"
        if failed is None
        else f"first failed stage: {failed}; S_a = {check.achievement:.3f} (Eq. 6.3)"
    )
    return "\n".join(lines)


def _cmd_check(args: argparse.Namespace) -> int:
    trial = load_trial(args.trial)
    task = load_task(args.task)
    check = check_trial(
        task, trial_samples(trial.record, trial.n_frames), stop_at_failure=not args.all
    )
    print(format_check(check))
    if args.json:
        report = {
            "task": task.name,
            "passed": check.passed,
            "first_failed_stage": check.first_failed_stage,
            "achievement": check.achievement,
            "stages": [
                {
                    "index": r.index,
                    "passed": r.passed,
                    "complete": r.complete,
                    "fraction": r.fraction,
                    "n_samples": r.n_samples,
                    "criteria": [
                        {
                            "criterion": c.criterion.describe(),
                            "passed": c.passed,
                            "fraction": c.fraction,
                            "value": c.value,
                            "sensor": c.sensor,
                        }
                        for c in r.criteria
                    ],
                }
                for r in check.stages
            ],
        }
        Path(args.json).write_text(json.dumps(report, indent=2), encoding="utf-8")
    return 0


def add_state_parsers(gist_subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``state`` and ``check`` to the ``gist`` command group's subparsers."""
    p = gist_subparsers.add_parser(
        "state",
        help="extract the state-action gist of a demonstration (thesis Chapter 4)",
        description="REC: a state recording (.npz: tracker/camera streams, tactile arrays); "
        "GIST.json: the demonstration's action gist (handio gist extract --json).",
    )
    p.add_argument("rec", help="state recording (.npz)")
    p.add_argument("--action", required=True, help="action gist JSON of the same demonstration")
    p.add_argument("--out", required=True, help="write the state-action gist here (.yaml or .json)")
    p.add_argument("--plot", help="write the state-action gist chart (PNG) here (needs matplotlib)")
    p.add_argument("--name", help="the script's name (default: the recording's)")
    p.add_argument(
        "--fingers", help="fingers whose motion boundaries make stages, e.g. TH,FF (default all)"
    )
    p.add_argument(
        "--min-stage-frames", type=int, default=1, help="shortest stage, frames (default 1)"
    )
    p.add_argument(
        "--kept-threshold",
        type=float,
        default=ExtractionRules.kept_threshold_m,
        help="Eq. 4.2 threshold for distances, m (default %(default)s)",
    )
    p.add_argument(
        "--image-radius",
        type=float,
        default=ExtractionRules.image_radius,
        help="image position criterion, fraction of the image (default %(default)s)",
    )
    p.add_argument(
        "--tactile-threshold",
        type=float,
        default=TactileFilter.threshold,
        help="tactile array contact threshold, summed cell units (default %(default)s)",
    )
    p.set_defaults(func=_cmd_state)

    p = gist_subparsers.add_parser(
        "check",
        help="check a recorded trial against a task's state-action gist (Eq. 6.3)",
        description="TRIAL: a trial file (.npz, handio.trial_io.save_trial); TASK: a built-in task "
        "(cylinder_rotation, thin_cylinder_rotation, screw_cap, star_prism_gaiting) or a file.",
    )
    p.add_argument("trial", help="trial file (.npz)")
    p.add_argument("--task", required=True, help="task name or state-action gist file")
    p.add_argument(
        "--all", action="store_true", help="check every stage, not only up to the first failure"
    )
    p.add_argument("--json", help="write the result as JSON here")
    p.set_defaults(func=_cmd_check)
