"""Raw glove counts to joint angles: per-sensor piecewise-linear points (Shadow's YAML format).

The file format is Shadow's ``sr_cyberglove_config`` calibration (its ``calibrations/right_cyberglove.yaml``)::

    cyberglove_calibration:
      - [G_ThumbRotate, [[0.2, -30.0], [0.8, 30.0]]]      # [normalised raw, degrees] points
      - [G_ThumbMPJ,    [[0.1, 0.0], [0.5, 30.0], [0.9, 60.0]]]

Raw values are normalised before the lookup as Shadow does: ``(v - 1) / 254`` for 8-bit
records, ``(v - 1) / 4094`` for the CyberGlove III's 12 bits. Points are sorted by raw value,
interpolated linearly, **extrapolated linearly outside the first and last point (no clamping)**,
and the result is turned from degrees into radians — all as Shadow's ``calibration.cpp``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from handio.config import config_path, load_yaml
from handio.errors import ConfigError

_SPAN = {8: 254.0, 12: 4094.0}


@dataclass(frozen=True)
class SensorCalibration:
    """One sensor's lookup table.

    Attributes:
        name: sensor name (``G_...``).
        raw: normalised raw points, strictly increasing.
        degrees: the angle at each point, degrees.
    """

    name: str
    raw: np.ndarray
    degrees: np.ndarray

    def radians(self, normalised: np.ndarray) -> np.ndarray:
        """Angles, rad, of normalised raw values (linear extrapolation outside the points)."""
        x = np.asarray(normalised, dtype=float)
        deg = np.interp(x, self.raw, self.degrees)
        lo_slope = (self.degrees[1] - self.degrees[0]) / (self.raw[1] - self.raw[0])
        hi_slope = (self.degrees[-1] - self.degrees[-2]) / (self.raw[-1] - self.raw[-2])
        deg = np.where(x < self.raw[0], self.degrees[0] + (x - self.raw[0]) * lo_slope, deg)
        deg = np.where(x > self.raw[-1], self.degrees[-1] + (x - self.raw[-1]) * hi_slope, deg)
        return np.radians(deg)


class GloveCalibration:
    """A calibration per sensor name, applied to raw records in any sensor order.

    Args:
        sensors: one :class:`SensorCalibration` per sensor.
        source: where it came from, for messages.
    """

    def __init__(self, sensors: list[SensorCalibration], source: str = "") -> None:
        self.sensors = {s.name: s for s in sensors}
        self.source = source

    @classmethod
    def from_data(cls, data: object, source: str = "<data>") -> GloveCalibration:
        """Build from the parsed YAML (the ``cyberglove_calibration`` list).

        Raises:
            ConfigError: a malformed entry (the message names the entry and the value).
        """
        if not isinstance(data, dict) or "cyberglove_calibration" not in data:
            raise ConfigError(f"{source}: expected a mapping with key 'cyberglove_calibration'")
        entries = data["cyberglove_calibration"]
        if not isinstance(entries, list) or not entries:
            raise ConfigError(f"{source}: cyberglove_calibration must be a non-empty list")
        out: list[SensorCalibration] = []
        seen: set[str] = set()
        for i, entry in enumerate(entries):
            where = f"{source}: cyberglove_calibration[{i}]"
            if not (isinstance(entry, list) and len(entry) == 2 and isinstance(entry[0], str)):
                raise ConfigError(f"{where}: expected [sensor name, [[raw, degrees], ...]], got {entry!r}")
            name, points = entry
            if name in seen:
                raise ConfigError(f"{where}: sensor {name!r} calibrated twice")
            seen.add(name)
            try:
                table = np.array(points, dtype=float)
            except (TypeError, ValueError):
                raise ConfigError(f"{where} ({name}): points {points!r} are not numbers") from None
            if table.ndim != 2 or table.shape[1] != 2 or table.shape[0] < 2:
                raise ConfigError(f"{where} ({name}): need >= 2 [raw, degrees] points, got {points!r}")
            if not np.all(np.isfinite(table)):
                raise ConfigError(f"{where} ({name}): points {points!r} are not all finite")
            table = table[np.argsort(table[:, 0], kind="stable")]
            if np.any(np.diff(table[:, 0]) <= 0):
                raise ConfigError(f"{where} ({name}): two points share a raw value in {points!r}")
            out.append(SensorCalibration(name, table[:, 0], table[:, 1]))
        return cls(out, source)

    @classmethod
    def load(cls, path: str | Path) -> GloveCalibration:
        """Read a Shadow-format YAML file.

        Raises:
            ConfigError: missing file, bad YAML or a malformed entry.
        """
        return cls.from_data(load_yaml(path), str(path))

    def check(self, sensor_names: tuple[str, ...] | list[str]) -> None:
        """Make sure every sensor of a glove is calibrated.

        Raises:
            ConfigError: sensors without an entry (the message lists them).
        """
        missing = [n for n in sensor_names if n not in self.sensors]
        if missing:
            raise ConfigError(f"{self.source}: no calibration for sensor(s) {missing}")

    def to_radians(self, raw: np.ndarray, sensor_names: tuple[str, ...] | list[str], raw_bits: int = 8) -> np.ndarray:
        """Calibrated angles, rad, of raw counts.

        Args:
            raw: counts, shape (..., sensors), columns in ``sensor_names`` order.
            sensor_names: the column names.
            raw_bits: 8 (values 1..255) or 12 (CyberGlove III, 1..4094).

        Raises:
            ConfigError: a sensor without calibration, a bad ``raw_bits`` or a column count
                that does not match ``sensor_names``.
        """
        if raw_bits not in _SPAN:
            raise ConfigError(f"raw_bits: {raw_bits!r}; expected 8 or 12")
        values = np.asarray(raw, dtype=float)
        if values.shape[-1] != len(sensor_names):
            raise ConfigError(f"raw has {values.shape[-1]} columns, sensor_names has {len(sensor_names)}")
        self.check(sensor_names)
        normalised = (values - 1.0) / _SPAN[raw_bits]
        out = np.empty_like(normalised)
        for j, name in enumerate(sensor_names):
            out[..., j] = self.sensors[name].radians(normalised[..., j])
        return out

    def compiled(
        self, sensor_names: tuple[str, ...] | list[str], raw_bits: int = 8
    ) -> Callable[[np.ndarray], np.ndarray]:
        """:meth:`to_radians` for one record at a time, with the per-call work done once.

        Teleoperation calls it at the glove's rate: sensors with two points (a line, as
        ``handio calibrate`` writes them) become one vectorised multiply-add; the others keep
        their piecewise lookup. The result equals :meth:`to_radians`.

        Raises:
            ConfigError: as :meth:`to_radians`.
        """
        if raw_bits not in _SPAN:
            raise ConfigError(f"raw_bits: {raw_bits!r}; expected 8 or 12")
        self.check(sensor_names)
        span = _SPAN[raw_bits]
        cals = [self.sensors[n] for n in sensor_names]
        line = [len(c.raw) == 2 for c in cals]
        r0 = np.array([c.raw[0] if ok else 0.0 for c, ok in zip(cals, line, strict=True)])
        d0 = np.array([c.degrees[0] if ok else 0.0 for c, ok in zip(cals, line, strict=True)])
        slope = np.array(
            [
                (c.degrees[1] - c.degrees[0]) / (c.raw[1] - c.raw[0]) if ok else 0.0
                for c, ok in zip(cals, line, strict=True)
            ]
        )
        others = [(j, c) for j, (c, ok) in enumerate(zip(cals, line, strict=True)) if not ok]

        def to_radians(raw: np.ndarray) -> np.ndarray:
            x = (np.asarray(raw, dtype=float) - 1.0) / span
            out = np.radians(d0 + (x - r0) * slope)
            for j, c in others:
                out[j] = c.radians(x[j : j + 1])[0]
            return out

        return to_radians


def load_calibration(name_or_path: str | Path = "nominal") -> GloveCalibration:
    """Load a calibration by built-in name (``configs/gloves/calibration/NAME.yaml``) or path.

    Raises:
        ConfigError: no such file, or a malformed one.
    """
    text = str(name_or_path)
    if text.endswith((".yaml", ".yml")) and Path(text).exists():
        return GloveCalibration.load(text)
    stem = text if text.endswith((".yaml", ".yml")) else f"{text}.yaml"
    return GloveCalibration.load(config_path("gloves", "calibration", stem))


# -- fitting (``handio calibrate``) -----------------------------------------------------------
@dataclass(frozen=True)
class LinearFit:
    """A sensor's fitted line ``normalised raw = offset + gain x degrees``.

    Attributes:
        gain: normalised raw per degree (negative for a sensor that reads backwards).
        offset: normalised raw at 0 degrees.
        rms: root-mean-square residual of the poses' means, degrees.
    """

    gain: float
    offset: float
    rms: float

    def degrees(self, normalised: np.ndarray | float) -> np.ndarray:
        """Angles, degrees, of normalised raw values."""
        return (np.asarray(normalised, dtype=float) - self.offset) / self.gain


def fit_line(degrees: np.ndarray, normalised: np.ndarray) -> LinearFit | None:
    """Least-squares line through (pose angle, mean normalised raw) pairs.

    Args:
        degrees: the angle each pose should read, degrees.
        normalised: the sensor's mean normalised raw value in each pose.

    Returns:
        The fit, or None when the angles do not span at least 1 degree or the sensor's
        values do not change (gain 0): nothing to fit a line to.
    """
    x = np.asarray(degrees, dtype=float)
    y = np.asarray(normalised, dtype=float)
    if x.size < 2 or np.ptp(x) < 1.0:
        return None
    gain, offset = np.polyfit(x, y, 1)
    if not np.isfinite(gain) or abs(gain) < 1e-9:
        return None
    rms = float(np.sqrt(np.mean(((y - offset) / gain - x) ** 2)))
    return LinearFit(float(gain), float(offset), rms)


def calibration_entry(fit: LinearFit, lo_deg: float, hi_deg: float) -> list[list[float]]:
    """Two Shadow-format points ``[normalised raw, degrees]`` on the line, at two angles."""
    points = [[fit.offset + fit.gain * d, d] for d in (lo_deg, hi_deg)]
    return [[round(float(x), 6), round(float(d), 4)] for x, d in sorted(points)]


def calibration_yaml(entries: list[tuple[str, list[list[float]]]], header: str = "") -> str:
    """Shadow's ``cyberglove_calibration`` YAML text for ``(sensor, points)`` entries."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    lines.append("cyberglove_calibration:")
    for name, points in entries:
        pts = ", ".join(f"[{x:.6g}, {d:.6g}]" for x, d in points)
        lines.append(f"  - [{name}, [{pts}]]")
    return "\n".join(lines) + "\n"


def points_of(calibration: GloveCalibration, name: str) -> list[list[float]]:
    """A sensor's points as plain lists (to copy an entry into a new file)."""
    s = calibration.sensors[name]
    return [[float(x), float(d)] for x, d in zip(s.raw, s.degrees, strict=True)]
