"""The ``handio gist`` command group and the gist part of ``handio demo``.

``add_gist_parser(subparsers)`` adds ``gist extract | rank | segment | synth``; the main CLI
(``handio/cli/__init__.py``) wires it in. ``run_gist_demo(out_dir)`` is the main job's gist
section: synthetic screw-cap demonstrations -> action gists -> the most popular -> its chart,
and a periodic demonstration -> its segmentation table.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import math
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from gist.action import FINGERS, ActionGist, GistParams, extract_action_gist
from gist.popularity import rank_gists
from gist.segmentation import (
    evaluate_segmentation,
    fuse_with_tactile,
    segment_periodic,
    tactile_segmentations,
)
from gist.segmentation_scale import NoRepetition, segment_self_scaling
from gist.synth import SCENARIOS, SENSORS_22, SyntheticDemo, generate
from gist.units import GistSettings, resolve
from handio.cli_args import finite_float, non_negative_int
from handio.config import read_text, short_repr
from handio.errors import BackendNotAvailableError, ConfigError
from handio.files import atomic_write, check_output
from handio.gloves import GloveLayout, load_glove_layout
from handio.recording.glove_files import GloveRecording, load_glove_recording, save_glove_recording_csv

MAX_SIGMA_S = 10.0
"""Largest ``--sigma``, s: longer than any one meta motion."""

FIGURE_FORMATS = ("", ".png", ".pdf", ".svg")
"""Suffixes a chart may be written as (none: PNG)."""


def _settings(args: argparse.Namespace) -> GistSettings:
    """The options as :class:`GistSettings` (seconds, degrees); unset options keep the defaults."""
    given = {"idle_method": args.idle}
    if args.sigma is not None:
        given["sigma_s"] = args.sigma
    return GistSettings.best(**given) if args.best else GistSettings(**given)


def min_frames(params: GistParams) -> int:
    """Fewest frames a recording needs to hold one meta motion: ``sigma`` (the shortest
    motion, Eq. 3.2, in frames once resolved for the recording's rate) plus the frame it
    starts from.
    """
    # rounded first: 0.2 s at a measured 15.0001 Hz is 3.00001 frames, which is 3, not 4
    return max(2, math.ceil(round(params.sigma, 3)) + 1)


def _extract_with_report(
    path: str, layout: GloveLayout, settings: GistSettings
) -> tuple[GloveRecording, ActionGist, dict[str, object]]:
    rec = load_glove_recording(path, layout)
    if len(rec.times) < 2:
        raise ConfigError(f"{path}: {len(rec.times)} frame(s); an action gist needs at least 2")
    params, report = resolve(settings, rec.times, rec.raw, layout.channel_map(), layout.raw_bits)
    need = min_frames(params)
    if len(rec.times) < need:
        raise ConfigError(
            f"{path}: {len(rec.times)} frame(s); an action gist needs at least {need} "
            f"(the shortest motion, sigma {settings.sigma_s:g} s = {params.sigma:g} frames, plus one)"
        )
    try:
        gist = extract_action_gist(rec.raw, rec.times, layout.channel_map(), params, layout.raw_bits)
    except ValueError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    return rec, gist, report


def _extract(path: str, layout: GloveLayout, settings: GistSettings) -> tuple[GloveRecording, ActionGist]:
    rec, gist, _ = _extract_with_report(path, layout, settings)
    return rec, gist


def glove_inputs(glove: str) -> list[str]:
    """The glove layout argument as an input file, where it names one."""
    return [glove] if Path(glove).suffix in (".yaml", ".yml") else []


def check_figure(path: str, option: str, inputs: Iterable[str]) -> Path:
    """:func:`handio.files.check_output` for a chart, whose suffix must be an image format."""
    out = check_output(path, option, inputs=inputs)
    if out.suffix.lower() not in FIGURE_FORMATS:
        raise ConfigError(f"{option} {path!r}: unknown image format {out.suffix!r}; use .png, .pdf or .svg")
    return out


@contextlib.contextmanager
def writing(option: str, path: str | Path) -> Iterator[None]:
    """Turn an OS error while writing an output (a full disk, a place that refuses files
    though :func:`handio.files.check_output` found it writable) into one ConfigError line.
    """
    try:
        yield
    except OSError as exc:
        raise ConfigError(f"{option} {str(path)!r}: cannot be written ({exc.strerror or exc})") from None


def save_figure(fig: Any, path: str | Path, dpi: int = 120) -> Path:
    """Write a matplotlib figure whole (:func:`handio.files.atomic_write`) and close it."""
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lower().lstrip(".") or "png", dpi=dpi)
    try:
        import matplotlib.pyplot as plt

        plt.close(fig)
    except ImportError:  # pragma: no cover - the figure came from matplotlib
        pass
    return atomic_write(path, buf.getvalue())


def _describe(gist: ActionGist, times: np.ndarray) -> str:
    lines = []
    for f in FINGERS:
        ms = [m for m in gist.motions.get(f, ()) if m.label != 9]
        lines.append(f"{f}: " + " ".join(f"{m.label}[{m.start_time:.2f}-{m.end_time:.2f}s]" for m in ms))
    return "\n".join(lines)


def _save_chart(gist: ActionGist, path: str, boundaries: tuple[int, ...] = (), title: str = "") -> str:
    from gist.charts import action_gist_chart

    fig = action_gist_chart(gist, boundaries, title)
    save_figure(fig, path, dpi=120)
    return path


def _cmd_extract(args: argparse.Namespace) -> int:
    inputs = [args.rec, *glove_inputs(args.glove)]
    if args.json:
        check_output(args.json, "--json", inputs=inputs)
    if args.plot:
        check_figure(args.plot, "--plot", [*inputs, *([args.json] if args.json else [])])
    layout = load_glove_layout(args.glove)
    rec, gist, report = _extract_with_report(args.rec, layout, _settings(args))
    print(_describe(gist, rec.times))
    if not gist.sequence(include_idle=False):
        print(f"note: no kinetic motion found in {args.rec}: every finger is idle throughout")
    if args.json:
        # the gist, plus what the defaults resolved to for this recording (rate, noise,
        # every setting in seconds and in frames); the gist file's reader ignores "settings"
        with writing("--json", args.json):
            atomic_write(args.json, json.dumps({**gist.to_dict(), "settings": report}))
    if args.plot:
        with writing("--plot", args.plot):
            _save_chart(gist, args.plot, title=Path(args.rec).name)
    return 0


def _cmd_rank(args: argparse.Namespace) -> int:
    layout = load_glove_layout(args.glove)
    gists = [_extract(p, layout, _settings(args))[1].sequence(include_idle=False) for p in args.rec]
    try:
        ranking = rank_gists(gists)
    except ValueError as exc:
        raise ConfigError(f"gist rank: {exc}") from None
    for place, r in enumerate(ranking, 1):
        print(f"{place}. {args.rec[r.index]}  score {r.score:.1f}")
    return 0


def _contact_from_csv(path: str, n_frames: int) -> dict[str, np.ndarray]:
    """Contact per finger from a CSV ``time,TH,FF,...`` (contact: a value above 0.5), one row
    per glove frame.
    """
    try:
        rows = [r for r in csv.reader(io.StringIO(read_text(path, "tactile file"), newline="")) if r]
    except csv.Error as exc:
        raise ConfigError(f"{path}: not valid CSV: {exc}") from None
    if not rows:
        raise ConfigError(f"{path}: empty file, expected a header row 'time,TH,FF,MF,RF,LF'")
    header = [h.strip() for h in rows[0]]
    unknown = [f for f in header if f != "time" and f not in FINGERS]
    if unknown or len(set(header)) != len(header):
        raise ConfigError(
            f"{path}: row 1: unknown or repeated columns {short_repr(unknown or header)}; use time and {list(FINGERS)}"
        )
    body = rows[1:]
    if len(body) != n_frames:
        raise ConfigError(f"{path}: {len(body)} rows, the glove recording has {n_frames} frames")
    out: dict[str, list[bool]] = {f: [] for f in header if f in FINGERS}
    for i, row in enumerate(body):
        if len(row) != len(header):
            raise ConfigError(f"{path}: row {i + 2}: {len(row)} columns, header has {len(header)}")
        for name, cell in zip(header, row):
            if name in out:
                try:
                    value = float(cell)
                except ValueError:
                    value = math.nan
                if not math.isfinite(value):
                    raise ConfigError(f"{path}: row {i + 2}, column {name!r}: not a finite number: {short_repr(cell)}")
                out[name].append(value > 0.5)
    return {f: np.array(v, dtype=bool) for f, v in out.items()}


def _cmd_segment(args: argparse.Namespace) -> int:
    inputs = [args.rec, *glove_inputs(args.glove), *([args.tactile] if args.tactile else [])]
    if args.json:
        check_output(args.json, "--json", inputs=inputs)
    if args.plot:
        check_figure(args.plot, "--plot", [*inputs, *([args.json] if args.json else [])])
    layout = load_glove_layout(args.glove)
    rec = load_glove_recording(args.rec, layout)
    # Every input is read before the work: a bad tactile file is named, not hidden behind a
    # segmentation that failed first.
    contact = _contact_from_csv(args.tactile, len(rec.times)) if args.tactile else None
    # without --sigma the scale is chosen from the data (gist.segmentation_scale)
    scales = (args.sigma,) if args.sigma is not None else None
    try:
        auto = segment_self_scaling(
            rec.raw,
            rec.times,
            layout.channel_map(),
            _settings(args),
            layout.raw_bits,
            **({"scales_s": scales} if scales else {}),
        )
    except NoRepetition as exc:
        raise ConfigError(f"{args.rec}: no periodic segmentation: {exc}") from None
    gist = auto.gist
    try:
        seg = segment_periodic(gist, min_segments=2)
    except ValueError as exc:
        raise ConfigError(f"{args.rec}: {exc}") from None
    boundaries = auto.boundaries
    print(
        f"winner: finger {auto.finger}, meta motion {auto.label}, {len(boundaries)} segments, "
        f"period {auto.period_s:.2f} s, sigma {auto.sigma_s:.2f} s"
    )
    if contact is not None:
        fused = fuse_with_tactile(seg.candidates, tactile_segmentations(contact))
        boundaries = fused.boundaries
        print(f"fused with tactile {fused.tactile}")
    print("segment starts (s): " + ", ".join(f"{rec.times[b]:.2f}" for b in boundaries))
    print("candidates: " + ", ".join(f"{c.finger}{c.label}={c.norm:.1f}" for c in seg.candidates[:5]))
    if args.json:
        out = auto.to_dict()
        out["boundaries_frames"] = list(boundaries)
        out["boundaries_s"] = [round(float(rec.times[b]), 6) for b in boundaries]
        out["segments"] = len(boundaries)
        out["fused_with_tactile"] = bool(args.tactile)
        with writing("--json", args.json):
            atomic_write(args.json, json.dumps(out, indent=1))
    if args.plot:
        with writing("--plot", args.plot):
            _save_chart(gist, args.plot, boundaries, Path(args.rec).name)
    return 0


def _cmd_synth(args: argparse.Namespace) -> int:
    out = check_output(args.out, "--out", folder=True)
    demos = generate(args.scenario, args.seed)
    with writing("--out", out):
        _write_demos(out, demos)
    print(f"wrote {len(demos)} demonstrations of {args.scenario!r} to {out}")
    return 0


def _write_demos(out: Path, demos: list[SyntheticDemo]) -> None:
    for i, d in enumerate(demos):
        stem = out / f"{d.name}_{i:02d}"
        save_glove_recording_csv(f"{stem}.csv", GloveRecording(d.times, d.raw, SENSORS_22, d.name))
        truth = {
            "labels": {f: d.truth[f].tolist() for f in FINGERS},
            "cycle_starts_s": d.cycle_starts.tolist(),
            "rate_hz": d.rate,
        }
        atomic_write(f"{stem}.truth.json", json.dumps(truth))
        contact = np.column_stack([d.times] + [d.contact[f].astype(int) for f in FINGERS])
        table = io.StringIO()
        np.savetxt(
            table,
            contact,
            delimiter=",",
            header="time," + ",".join(FINGERS),
            comments="",
            fmt=["%.6f"] + ["%d"] * len(FINGERS),
        )
        atomic_write(f"{stem}.tactile.csv", table.getvalue())


def add_gist_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:  # type: ignore[type-arg]
    """Add the ``gist`` command group; each subcommand sets ``func(args) -> exit code``."""
    gist = subparsers.add_parser(
        "gist",
        help="action gists from data-glove recordings (thesis Chapters 3 and 5)",
        description="Extract, rank and segment action gists; generate synthetic demonstrations.",
    )
    sub = gist.add_subparsers(dest="gist_command", required=True)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--glove",
            default="cyberglove_22",
            help="glove layout: built-in name (cyberglove_18, cyberglove_22, "
            "cyberglove3_22) or a YAML file (default: %(default)s)",
        )
        p.add_argument(
            "--sigma",
            type=finite_float(0.0, MAX_SIGMA_S, low_open=True),
            default=None,
            help="Gaussian MRF sigma in SECONDS, the shortest motion (Eq. 3.2; default "
            f"{GistSettings().sigma_s} s at any frame rate; 'gist segment' chooses "
            "its own scale unless this is given)",
        )
        p.add_argument(
            "--idle",
            type=int,
            choices=(1, 2, 3),
            default=2,
            help="idle method: 1 sliding window, 2 neighbourhood ratio, 3 small amplitude (thesis §3.3.3; default 2)",
        )
        p.add_argument(
            "--best",
            action="store_true",
            help="method 3 at 1.5 degrees instead of 0.5 (GistSettings.best): "
            "never worse than the defaults on the generators of "
            "benchmarks/gist_accuracy.py",
        )

    p = sub.add_parser(
        "extract",
        help="extract the action gist of one recording",
        description="REC: CSV with a 'time' column (s) and one column per glove sensor.",
    )
    p.add_argument("rec", help="recording (CSV of raw glove values)")
    common(p)
    p.add_argument("--json", help="write the action gist as JSON here")
    p.add_argument("--plot", help="write the action gist chart (PNG) here (needs matplotlib)")
    p.set_defaults(func=_cmd_extract)

    p = sub.add_parser("rank", help="rank demonstrations by popularity (Eq. 5.3)")
    p.add_argument("rec", nargs="+", help="recordings of the same task")
    common(p)
    p.set_defaults(func=_cmd_rank)

    p = sub.add_parser("segment", help="segment a periodic demonstration (Algorithm 1, 2)")
    p.add_argument("rec", help="recording of a periodic manipulation")
    common(p)
    p.add_argument(
        "--tactile",
        help="CSV of contact per finger (time,TH,FF,MF,RF,LF; 0/1), one row "
        "per glove frame, to fuse with (Algorithm 2)",
    )
    p.add_argument("--plot", help="write the chart with segment lines (PNG) here")
    p.add_argument(
        "--json",
        help="write the segmentation as JSON here: every boundary in frames "
        "and seconds, the period, the scale and the winning pattern",
    )
    p.set_defaults(func=_cmd_segment)

    p = sub.add_parser("synth", help="write synthetic demonstrations with ground truth")
    p.add_argument("scenario", choices=sorted(SCENARIOS), help="thesis scenario")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--seed", type=non_negative_int(2**32 - 1), default=0, help="random seed, 0 to 2**32 - 1 (default 0)"
    )
    p.set_defaults(func=_cmd_synth)
    return gist


def _gist_of(d: SyntheticDemo, params: GistParams) -> ActionGist:
    layout = load_glove_layout("cyberglove_22")
    return extract_action_gist(d.raw, d.times, layout.channel_map(), params, d.raw_bits)


def run_gist_demo(out_dir: Path) -> str:
    """The gist part of the main job; returns a printable summary.

    Synthetic screw-cap demonstrations (four cap sizes) -> action gists -> ranked by popularity
    -> chart of the most popular; a periodic screwdriver demonstration -> Algorithm 1 and 2 ->
    its Tab. 5.1 row. Charts go to ``out_dir`` when matplotlib is installed.

    Args:
        out_dir: where the charts are written (created if needed).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # The settings the learning stage reads the demonstrations with (handio.cli.learn).
    params = GistParams.best(sigma=5.0)
    demos = generate("screw_cap", seed=0)
    gists = [_gist_of(d, params) for d in demos]
    ranking = rank_gists([g.sequence(include_idle=False) for g in gists])
    best = gists[ranking[0].index]
    lines = ["Action gist: screw cap unscrewing, synthetic, four cap sizes"]
    for place, r in enumerate(ranking, 1):
        lines.append(f"  {place}. {demos[r.index].name} #{r.index}: score {r.score:.1f}")
    lines.append("Most popular gist (kinetic motions per finger):")
    lines += ["  " + s for s in _describe(best, demos[ranking[0].index].times).splitlines()]
    periodic = generate("screwdriver", seed=1)[0]
    # Algorithm 1's best setting on the synthetic periodic set (benchmarks/gist_accuracy.py).
    pg = _gist_of(periodic, GistParams(sigma=3.0, idle_method=1))
    seg = segment_periodic(pg)
    fused = fuse_with_tactile(seg.candidates, tactile_segmentations(periodic.contact))
    lines.append(f"Periodic segmentation: screwdriver, {periodic.rate:.0f} fps, winner {seg.finger} {seg.label}")
    lines.append("  method    repeat  miss  exceed  median error (s)")
    for name, b in (("glove", seg.boundaries), ("fusion", fused.boundaries)):
        s = evaluate_segmentation(periodic.times[list(b)], periodic.cycle_starts)
        med = f"{np.median(s.errors_s):.2f}" if s.errors_s else "-"
        lines.append(f"  {name:8s}  {s.repeat:6d}  {s.miss:4d}  {s.exceed:6d}  {med}")
    try:
        chart = _save_chart(best, str(out_dir / "gist_most_popular.png"), title="most popular screw-cap gist")
        seg_chart = _save_chart(pg, str(out_dir / "gist_segmentation.png"), seg.boundaries, "screwdriver")
        lines.append(f"Charts: {chart}, {seg_chart}")
    except BackendNotAvailableError as exc:
        lines.append(f"Charts skipped: {exc}")
    return "\n".join(lines)
