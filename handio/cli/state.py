"""``handio gist state`` and ``handio gist check``: state gists from recordings, trials checked.

::

    handio gist state REC.npz|REC.mcap --action GIST.json --out SCRIPT.yaml [--plot PNG]
    handio gist check TRIAL --task TASK [--all] [--json OUT]

``add_state_parsers(gist_subparsers)`` adds both under the ``gist`` group that
:func:`handio.cli.gist.add_gist_parser` creates; each sets ``func(args) -> exit code``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gist.fingers import FINGERS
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
from handio.cli.gist import check_figure, save_figure, writing
from handio.cli_args import finite_float, positive_float, positive_int
from handio.errors import ConfigError
from handio.files import atomic_write, check_output
from handio.recording.gist_files import load_action_gist
from handio.recording.read import read_mcap
from handio.recording.state_recordings import StateRecording, load_state_recording
from handio.recording.trials import load_task, load_trial, save_gist, trial_samples

SCRIPT_SUFFIXES = (".yaml", ".yml", ".json")


def _task_inputs(task: str) -> list[str]:
    return [task] if Path(task).suffix in SCRIPT_SUFFIXES else []


def _fingers(text: str | None) -> list[str] | None:
    if not text:
        return None
    names = [f.strip() for f in text.split(",")]
    bad = [f for f in names if f not in FINGERS]
    if bad or not names:
        raise ConfigError(f"--fingers {text!r}: unknown finger(s) {bad}; use some of {','.join(FINGERS)}")
    return names


def _cmd_state(args: argparse.Namespace) -> int:
    inputs = [args.rec, args.action]
    out = check_output(args.out, "--out", inputs=inputs)
    if out.suffix not in SCRIPT_SUFFIXES:
        raise ConfigError(f"--out {args.out!r}: unknown script format {out.suffix!r}; use .yaml, .yml or .json")
    if args.plot:
        check_figure(args.plot, "--plot", [*inputs, args.out])
    fingers = _fingers(args.fingers)
    action = load_action_gist(args.action)
    if Path(args.rec).suffix == ".mcap":
        # A recording of `handio record`: its tactile contact levels are the state signals,
        # on the time axis `gist extract` gave the action gist of the same file.
        rec = StateRecording(read_mcap(args.rec).state_streams(), tactile_sensor="")
    else:
        rec = load_state_recording(args.rec)
    times = frame_times(action)
    try:
        samples = synchronise(rec.streams, times) if rec.streams else StateSamples(times, times * 0.0, {})
        signals = dict(samples.signals)
        settings = TactileFilter(threshold=args.tactile_threshold)
        for finger, frames in rec.tactile.items():
            contact = tactile_contact(rec.tactile_times, frames, times, settings=settings)
            signals[f"contact.{finger}"] = Signal(contact, rec.tactile_sensor, "contact", rec.tactile_times, frames)
    except ValueError as exc:
        raise ConfigError(f"{args.rec} with {args.action}: {exc}") from None
    samples = StateSamples(times, samples.progress, signals)
    rules = ExtractionRules(kept_threshold_m=args.kept_threshold, image_radius=args.image_radius)
    try:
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
    except ValueError as exc:
        raise ConfigError(f"{args.rec} with {args.action}: {exc}") from None
    with writing("--out", args.out):
        save_gist(args.out, gist)
    n = sum(len(s.criteria) for s in gist.stages)
    print(f"{len(gist.stages)} stages, {n} criteria from signals {sorted(signals)}; wrote {args.out}")
    if args.plot:
        from gist.state_charts import state_action_gist_chart

        with writing("--plot", args.plot):
            save_figure(state_action_gist_chart(gist), args.plot, dpi=110)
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
    if args.json:
        check_output(args.json, "--json", inputs=[args.trial, *_task_inputs(args.task)])
    trial = load_trial(args.trial)
    task = load_task(args.task)
    try:
        check = check_trial(task, trial_samples(trial.record, trial.n_frames), stop_at_failure=not args.all)
    except (KeyError, ValueError) as exc:
        reason = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        raise ConfigError(f"{args.trial} checked against {args.task}: {reason}") from None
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
        with writing("--json", args.json):
            atomic_write(args.json, json.dumps(report, indent=2))
    # 1: the check ran and the trial fails its task (README, "Errors and exit codes"), so that
    # a lab script can branch on it without parsing the report.
    return 0 if check.passed else 1


def add_state_parsers(gist_subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``state`` and ``check`` to the ``gist`` command group's subparsers."""
    p = gist_subparsers.add_parser(
        "state",
        help="extract the state-action gist of a demonstration (thesis Chapter 4)",
        description="REC: a state recording (.npz: tracker/camera streams, tactile arrays) or a "
        "recording of handio record (.mcap: its tactile contact levels); "
        "GIST.json: the demonstration's action gist (handio gist extract --json).",
    )
    p.add_argument("rec", help="state recording (.npz) or handio record's recording (.mcap)")
    p.add_argument("--action", required=True, help="action gist JSON of the same demonstration")
    p.add_argument("--out", required=True, help="write the state-action gist here (.yaml or .json)")
    p.add_argument("--plot", help="write the state-action gist chart (PNG) here (needs matplotlib)")
    p.add_argument("--name", help="the script's name (default: the recording's)")
    p.add_argument("--fingers", help="fingers whose motion boundaries make stages, e.g. TH,FF (default all)")
    p.add_argument("--min-stage-frames", type=positive_int(), default=1, help="shortest stage, frames (default 1)")
    p.add_argument(
        "--kept-threshold",
        type=positive_float(),
        default=ExtractionRules.kept_threshold_m,
        help="Eq. 4.2 threshold for distances, m (default %(default)s)",
    )
    p.add_argument(
        "--image-radius",
        type=finite_float(0.0, 1.0, low_open=True),
        default=ExtractionRules.image_radius,
        help="image position criterion, fraction of the image (default %(default)s)",
    )
    p.add_argument(
        "--tactile-threshold",
        type=positive_float(),
        default=TactileFilter.threshold,
        help="tactile array contact threshold, summed cell units (default %(default)s)",
    )
    p.set_defaults(func=_cmd_state)

    p = gist_subparsers.add_parser(
        "check",
        help="check a recorded trial against a task's state-action gist (Eq. 6.3)",
        description="TRIAL: a trial file (.npz, handio.recording.trials.save_trial); TASK: a built-in task "
        "(cylinder_rotation, thin_cylinder_rotation, screw_cap, star_prism_gaiting) or a file.",
    )
    p.add_argument("trial", help="trial file (.npz)")
    p.add_argument("--task", required=True, help="task name or state-action gist file")
    p.add_argument("--all", action="store_true", help="check every stage, not only up to the first failure")
    p.add_argument("--json", help="write the result as JSON here")
    p.set_defaults(func=_cmd_check)
