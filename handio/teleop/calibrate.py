"""``handio calibrate``: the guided glove calibration, its fit and its quality report.

The procedure glove users know from Shadow's sr_cyberglove and CyberGlove's own software: a
sequence of named poses (``configs/gloves/calibration/poses.yaml``: flat hand, fist, thumb
across the palm, fingers spread, the wrist's extremes), each reached during a settle time and
then held while the tool shows the live readings and a progress bar. Per sensor, a line
``normalised raw = offset + gain x degrees`` is fitted by least squares through the held
poses' mean readings and written as two points of Shadow's calibration format
(:mod:`backends.cyberglove.calibration`), so ``handio teleop --cal`` and sr_cyberglove read it.

Timing counts glove records, not wall time, when the glove knows its rate (a settle of 1.5 s at
100 Hz is 150 records): the records are the glove's clock, and a pose sequence played by the
emulator stays aligned with the procedure whatever the host's scheduling.

The quality report gives per sensor the raw range seen, the noise while held (standard
deviation, counts), saturation (readings stuck at a rail), the fit's residual, and a warning
for a sensor that did not move (a dead sensor, or one that slipped off its joint): such a
sensor keeps its entry from the fallback calibration (default ``nominal``), so the file is
complete, and the warning says so.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from backends.cyberglove.calibration import (
    GloveCalibration,
    LinearFit,
    calibration_entry,
    calibration_yaml,
    fit_line,
    load_calibration,
    points_of,
)
from handio.config import config_path, load_yaml
from handio.errors import ConfigError, DeviceTimeout, HandIOError, ProtocolError

DEFAULT_SETTLE_S = 1.5
"""Seconds to reach each pose before it is measured."""
DEFAULT_HOLD_S = 2.0
"""Seconds each pose is held and measured."""
DEAD_COUNTS = 3
"""A sensor whose held readings span fewer raw counts than this over all poses did not move."""
SATURATED_FRACTION = 0.05
"""A pose in which more than this fraction of a sensor's readings sit on a rail saturates it."""
_SPAN = {8: 254.0, 12: 4094.0}


@dataclass(frozen=True)
class Pose:
    """One pose of the procedure.

    Attributes:
        name: short name (``fist``).
        prompt: what the wearer is asked to do.
        angles: sensor name -> the angle it reads in this pose, degrees (others read 0).
    """

    name: str
    prompt: str
    angles: dict[str, float] = field(default_factory=dict)

    def angle(self, sensor: str) -> float:
        """The angle ``sensor`` reads in this pose, degrees."""
        return float(self.angles.get(sensor, 0.0))


def load_poses(path: str | Path | None = None) -> tuple[Pose, ...]:
    """Read a pose sequence (default ``configs/gloves/calibration/poses.yaml``).

    Raises:
        ConfigError: a missing file or a malformed pose (the message names it).
    """
    where = config_path(str(path)) if path else config_path("gloves", "calibration", "poses.yaml")
    data = load_yaml(where)
    items = data.get("poses") if isinstance(data, dict) else None
    if not isinstance(items, list) or len(items) < 2:
        raise ConfigError(f"{where}: expected 'poses:' with at least two poses")
    out = []
    for i, item in enumerate(items):
        if not isinstance(item, dict) or not isinstance(item.get("name"), str):
            raise ConfigError(f"{where}: poses[{i}]: expected a mapping with a name, got {item!r}")
        angles = item.get("angles") or {}
        if not isinstance(angles, dict):
            raise ConfigError(f"{where}: poses[{i}] ({item['name']}): angles must be a mapping")
        try:
            values = {str(k): float(v) for k, v in angles.items()}
        except (TypeError, ValueError):
            raise ConfigError(f"{where}: poses[{i}] ({item['name']}): angles {angles!r} are not numbers") from None
        if not all(np.isfinite(list(values.values()))):
            raise ConfigError(f"{where}: poses[{i}] ({item['name']}): angles must be finite")
        out.append(Pose(item["name"], str(item.get("prompt", item["name"])), values))
    return tuple(out)


# -- the emulated glove -----------------------------------------------------------------------
@dataclass(frozen=True)
class EmulatedPoses:
    """A pose sequence for :class:`~backends.cyberglove.emulator.GloveEmulator`, with its truth.

    Attributes:
        source: the emulator's :class:`~backends.cyberglove.emulator.FrameSource`.
        gains: sensor name -> gain, normalised raw per degree.
        offsets: sensor name -> normalised raw at 0 degrees.
        dead: the sensors that never move.
    """

    source: Any
    gains: dict[str, float]
    offsets: dict[str, float]
    dead: tuple[str, ...]


def emulated_poses(
    *,
    seed: int = 0,
    dead: tuple[str, ...] = (),
    rate: float = 100.0,
    settle_s: float = DEFAULT_SETTLE_S,
    hold_s: float = DEFAULT_HOLD_S,
    poses: tuple[Pose, ...] | None = None,
    noise: float = 0.002,
) -> EmulatedPoses:
    """The calibration sequence as an emulated glove plays it, with gains and offsets from ``seed``.

    Gains are drawn so that every pose stays inside the raw range (no saturation).

    Raises:
        ConfigError: a dead sensor that is not a 22-sensor CyberGlove name.
    """
    from backends.cyberglove.emulator import FrameSource
    from handio.gloves import load_glove_layout

    names = load_glove_layout("cyberglove_22").sensors
    unknown = [d for d in dead if d not in names]
    if unknown:
        raise ConfigError(f"dead sensor(s) {unknown} are not CyberGlove sensor names")
    poses = poses or load_poses()
    angles = np.array([[p.angle(n) for n in names] for p in poses])
    rng = np.random.default_rng(seed)
    lo, hi = angles.min(axis=0), angles.max(axis=0)
    span = np.maximum(hi - lo, 1.0)
    # Each sensor's poses cover 40..70 % of the raw range, placed at random inside it.
    width = rng.uniform(0.4, 0.7, len(names))
    gains = width / span * rng.choice([1.0, 1.0, 1.0, -1.0], len(names))
    start = rng.uniform(0.1, 0.9 - width)
    offsets = np.where(gains > 0, start - gains * lo, start + width + np.abs(gains) * lo)
    # Each pose: settle_s moving linearly from the previous pose, then hold_s held with
    # Gaussian noise; a sensor reads offset + gain x degrees (the line fit_line fits), a dead
    # one its offset whatever the pose.
    settle, hold = round(settle_s * rate), round(hold_s * rate)
    blocks, previous = [], angles[0]
    for pose in angles:
        ramp = np.linspace(0.0, 1.0, settle, endpoint=False)[:, None]
        blocks += [previous + (pose - previous) * ramp, np.repeat(pose[None, :], hold, axis=0)]
        previous = pose
    x = offsets[None, :] + gains[None, :] * np.vstack(blocks)
    x = x + rng.normal(0.0, noise, x.shape)
    for d in dead:
        x[:, names.index(d)] = offsets[names.index(d)]
    source = FrameSource(np.clip(x, 0.0, 1.0), f"poses:{seed}")
    return EmulatedPoses(
        source,
        dict(zip(names, gains.tolist(), strict=True)),
        dict(zip(names, offsets.tolist(), strict=True)),
        tuple(dead),
    )


# -- measuring ------------------------------------------------------------------------------
def _bar(fraction: float, width: int = 20) -> str:
    filled = int(round(max(0.0, min(1.0, fraction)) * width))
    return "#" * filled + "-" * (width - filled)


def collect(
    glove: Any,
    poses: tuple[Pose, ...],
    *,
    settle_s: float = DEFAULT_SETTLE_S,
    hold_s: float = DEFAULT_HOLD_S,
    status: TextIO | None = None,
    read_timeout: float = 1.0,
) -> list[np.ndarray]:
    """Guide the wearer through the poses and return each pose's held raw readings.

    Args:
        glove: an open :class:`~handio.interface.GloveInterface`.
        poses: the sequence.
        settle_s: seconds to reach each pose (not measured).
        hold_s: seconds each pose is held and measured.
        status: where the prompts, live readings and progress bars go (None: silent).
        read_timeout: seconds a read may wait before the glove counts as silent.

    Returns:
        Per pose, held records x sensors, raw counts.

    Raises:
        DeviceTimeout: the glove sent nothing for ``read_timeout``.
        HandIOError: the glove failed for good.
    """
    rate = getattr(glove, "rate", None)
    out = []
    for k, pose in enumerate(poses):
        if status is not None:
            status.write(f"\npose {k + 1}/{len(poses)} '{pose.name}': {pose.prompt}\n")
        held: list[np.ndarray] = []
        for phase, seconds in (("settle", settle_s), ("hold", hold_s)):
            wanted = round(seconds * rate) if rate else None
            began = time.monotonic()
            count = 0
            next_draw = 0.0
            while True:
                elapsed = time.monotonic() - began
                if (wanted is not None and count >= wanted) or (wanted is None and elapsed >= seconds):
                    break
                try:
                    sample = glove.read(timeout=read_timeout)
                except ProtocolError:
                    continue  # a dropped record ('e s'): the next one will do
                count += 1
                if phase == "hold":
                    held.append(np.asarray(sample.raw, dtype=float))
                now = time.monotonic()
                if status is not None and now >= next_draw:
                    done = count / wanted if wanted else elapsed / seconds
                    values = " ".join(f"{int(v):3d}" for v in sample.raw)
                    status.write(f"\r  {phase:6s} [{_bar(done)}] {done:4.0%}  raw {values}")
                    status.flush()
                    next_draw = now + 0.1
            if status is not None:
                status.write(f"\r  {phase:6s} [{_bar(1.0)}] 100%" + " " * 4 + "\n")
        if not held:
            raise DeviceTimeout(f"pose {pose.name!r}: no record while it was held")
        out.append(np.array(held))
    return out


# -- fitting and the report -------------------------------------------------------------------
@dataclass(frozen=True)
class SensorQuality:
    """What the procedure saw of one sensor.

    Attributes:
        name: sensor name.
        fit: the fitted line, or None (dead, or no poses that differ for it).
        raw_min: smallest held raw value.
        raw_max: largest held raw value.
        noise: median over poses of the held readings' standard deviation, raw counts.
        saturated: the poses in which it sat on a rail.
        dead: it did not move (held readings span fewer than :data:`DEAD_COUNTS` counts).
        warning: one line, empty when all is well.
    """

    name: str
    fit: LinearFit | None
    raw_min: float
    raw_max: float
    noise: float
    saturated: tuple[str, ...]
    dead: bool
    warning: str = ""


@dataclass(frozen=True)
class CalibrationResult:
    """A fitted calibration: its file text, the entries and the quality report."""

    entries: list[tuple[str, list[list[float]]]]
    quality: list[SensorQuality]
    text: str

    @property
    def warnings(self) -> list[str]:
        """One line per sensor that needs a look."""
        return [f"{q.name}: {q.warning}" for q in self.quality if q.warning]

    @property
    def calibration(self) -> GloveCalibration:
        """The result as a calibration object."""
        return GloveCalibration.from_data({"cyberglove_calibration": [list(e) for e in self.entries]}, "<fitted>")


def fit_calibration(
    held: list[np.ndarray],
    poses: tuple[Pose, ...],
    sensor_names: tuple[str, ...],
    raw_bits: int = 8,
    fallback: GloveCalibration | None = None,
) -> CalibrationResult:
    """Fit every sensor's line from the held readings and judge each sensor.

    Args:
        held: per pose, held records x sensors (raw counts), from :func:`collect`.
        poses: the poses, in the same order.
        sensor_names: the glove's sensor names (column order).
        raw_bits: 8 or 12.
        fallback: entries for sensors that cannot be fitted (default ``nominal``).

    Raises:
        ConfigError: a bad ``raw_bits``, or a sensor that cannot be fitted and has no
            fallback entry.
    """
    if raw_bits not in _SPAN:
        raise ConfigError(f"raw_bits: {raw_bits!r}; expected 8 or 12")
    fallback = fallback or load_calibration("nominal")
    span = _SPAN[raw_bits]
    raw_max = 255 if raw_bits == 8 else 4094
    entries: list[tuple[str, list[list[float]]]] = []
    quality: list[SensorQuality] = []
    for j, name in enumerate(sensor_names):
        # The first tenth of a hold may still carry the end of the motion into it.
        columns = [h[len(h) // 10 :, j] for h in held]
        every = np.concatenate(columns)
        means = np.array([c.mean() for c in columns])
        angles = np.array([p.angle(name) for p in poses])
        noise = float(np.median([c.std() for c in columns]))
        saturated = tuple(
            p.name
            for p, c in zip(poses, columns, strict=True)
            if np.mean((c <= 1) | (c >= raw_max)) > SATURATED_FRACTION
        )
        dead = float(np.ptp(every)) < DEAD_COUNTS
        fit = None if dead else fit_line(angles, (means - 1.0) / span)
        warning = ""
        if dead:
            warning = (
                f"DID NOT MOVE (raw {every.min():.0f}..{every.max():.0f} over all poses): dead "
                "sensor or slipped glove; kept the fallback entry"
            )
        elif fit is None:
            warning = "no two poses differ for it; kept the fallback entry"
        elif saturated:
            warning = f"saturated in {', '.join(saturated)}: the fit there is a lower bound"
        if fit is None:
            if name not in fallback.sensors:
                raise ConfigError(f"{name}: cannot be fitted and {fallback.source} has no entry for it")
            entries.append((name, points_of(fallback, name)))
        else:
            entries.append((name, calibration_entry(fit, float(angles.min()), float(angles.max()))))
        quality.append(
            SensorQuality(name, fit, float(every.min()), float(every.max()), noise, saturated, dead, warning)
        )
    header = (
        "CyberGlove calibration written by `handio calibrate` (Shadow's sr_cyberglove format).\n"
        f"Poses: {', '.join(p.name for p in poses)}.\n"
        "Each entry: [sensor, [[normalised raw, degrees], ...]], raw normalised as (v - 1) / "
        f"{span:.0f}."
    )
    if any(q.warning for q in quality):
        header += "\nWarnings:\n" + "\n".join(f"  {q.name}: {q.warning}" for q in quality if q.warning)
    return CalibrationResult(entries, quality, calibration_yaml(entries, header))


def format_report(result: CalibrationResult) -> str:
    """The per-sensor quality table, then the warnings."""
    lines = [f"{'sensor':16s} {'raw range':>11s} {'noise':>6s} {'gain':>10s} {'offset':>7s} {'rms':>5s}  note"]
    for q in result.quality:
        gain = f"{q.fit.gain * 100:+8.4f}%" if q.fit else "       -  "
        offset = f"{q.fit.offset:7.3f}" if q.fit else "      -"
        rms = f"{q.fit.rms:5.1f}" if q.fit else "    -"
        note = "DEAD" if q.dead else ("saturated" if q.saturated else ("ok" if q.fit else "not fitted"))
        lines.append(
            f"{q.name:16s} {q.raw_min:5.0f}..{q.raw_max:<5.0f} {q.noise:6.2f} {gain:>10s} {offset} {rms}  {note}"
        )
    lines.append("gain: normalised raw per degree, in %; noise: counts (std while held); rms: degrees")
    for w in result.warnings:
        lines.append(f"WARNING: {w}")
    return "\n".join(lines)


def run_calibrate(
    glove_url: str,
    out: str | Path,
    *,
    poses_path: str | Path | None = None,
    settle_s: float = DEFAULT_SETTLE_S,
    hold_s: float = DEFAULT_HOLD_S,
    fallback: str = "nominal",
    status: TextIO | None = sys.stderr,
) -> CalibrationResult:
    """Open the glove, run the procedure, fit, and write ``out`` (atomically).

    Raises:
        ConfigError: a bad output path, pose file or fallback.
        HandIOError: the glove failed to open or during the procedure (nothing is written).
    """
    from handio.files import atomic_write, check_output
    from handio.registry import open_glove

    check_output(out, "--out")
    poses = load_poses(poses_path)
    backup = load_calibration(fallback)
    with open_glove(glove_url) as glove:
        try:
            held = collect(glove, poses, settle_s=settle_s, hold_s=hold_s, status=status)
        except HandIOError:
            raise
        result = fit_calibration(held, poses, tuple(glove.sensor_names), int(getattr(glove, "raw_bits", 8)), backup)
    atomic_write(out, result.text)
    return result
