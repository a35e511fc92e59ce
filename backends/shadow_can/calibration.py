"""Joint calibration: raw 12-bit sensor counts to radians, per hand, piecewise-linear.

As Shadow's ``calibrations/calibration.yaml``: each joint has a list of ``[raw, degrees]``
points; between points the angle is interpolated linearly, outside them extrapolated along the
end segment (sr_utilities' calibration does not clamp, so a sensor that drifts past its table
still reads a plausible angle rather than a flat one). Tables may fall as well as rise (sensors
mounted reversed); the virtual hand inverts the same tables to turn simulated angles into counts.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, field_validator

from handio.config import config_path, load_model
from handio.errors import ConfigError


class _CalibrationFile(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    hand: str
    joints: dict[str, tuple[tuple[float, float], ...]]

    @field_validator("joints")
    @classmethod
    def _monotonic(cls, joints: dict[str, tuple[tuple[float, float], ...]]) -> dict:
        for name, points in joints.items():
            if len(points) < 2:
                raise ValueError(f"{name}: needs at least 2 [raw, deg] points, got {len(points)}")
            raw = np.array([p[0] for p in points])
            deg = np.array([p[1] for p in points])
            if not np.all(np.diff(deg) > 0):
                raise ValueError(f"{name}: angles must strictly increase, got {deg.tolist()}")
            steps = np.diff(raw)
            if not (np.all(steps > 0) or np.all(steps < 0)):
                raise ValueError(f"{name}: raw values must be strictly monotonic, got {raw.tolist()}")
        return joints


class JointCalibration:
    """The piecewise-linear tables of one hand, for a fixed channel order.

    Args:
        tables: joint name (no prefix) -> ``[(raw, deg), ...]``.
        channels: the joint of each sensor channel, in wire order.

    Raises:
        ConfigError: a channel's joint has no table.
    """

    def __init__(self, tables: dict[str, Sequence[tuple[float, float]]], channels: Sequence[str]) -> None:
        missing = [c for c in channels if c not in tables]
        if missing:
            raise ConfigError(f"calibration: no table for joint(s) {missing}")
        self.channels = tuple(channels)
        counts = np.arange(4096, dtype=float)
        lut = []
        for name in channels:
            raw = np.array([p[0] for p in tables[name]], dtype=float)
            rad = np.radians([p[1] for p in tables[name]])
            order = np.argsort(raw)
            lut.append(_interp(counts, raw[order], rad[order]))
        # Every count's angle, per channel: a wire value is an integer 0..4095, so decoding is
        # one lookup. Reversed sensors are negated so that every row rises, and rows are offset
        # far apart so that one searchsorted over the flattened table inverts all channels.
        self._lut = np.array(lut)
        self._sign = np.where(self._lut[:, -1] >= self._lut[:, 0], 1.0, -1.0)
        rising = self._lut * self._sign[:, None]
        self._span = float(np.ptp(rising)) + 1.0
        self._offset = np.arange(len(channels)) * self._span
        self._flat = (rising + self._offset[:, None]).ravel()

    @classmethod
    def load(cls, hand: str | Path, channels: Sequence[str]) -> JointCalibration:
        """Load ``configs/hands/calibration/<hand>.yaml`` (or a file path).

        Raises:
            ConfigError: missing file, bad table, or a channel without a table.
        """
        path = Path(hand)
        if path.suffix not in (".yaml", ".yml"):
            path = config_path("hands", "calibration", f"{hand}.yaml")
        data = load_model(_CalibrationFile, path)
        return cls({k: list(v) for k, v in data.joints.items()}, channels)

    def to_rad(self, raw: np.ndarray) -> np.ndarray:
        """Angles, rad, of the raw counts of every channel (wire order; rounded to counts)."""
        counts = np.clip(np.rint(np.asarray(raw, float)), 0, 4095).astype(int)
        return self._lut[np.arange(len(self.channels)), counts]

    def to_raw(self, rad: np.ndarray) -> np.ndarray:
        """The 12-bit counts (0..4095) whose angles lie nearest these angles, rad."""
        n = len(self.channels)
        key = np.asarray(rad, float) * self._sign + self._offset
        hi = np.clip(np.searchsorted(self._flat, key), 1, self._flat.size - 1)
        lo = hi - 1
        pick = np.where(np.abs(self._flat[lo] - key) <= np.abs(self._flat[hi] - key), lo, hi)
        return np.clip(pick - np.arange(n) * 4096, 0, 4095)


def _interp(values: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Piecewise-linear through (xs, ys), xs ascending, extrapolated along the end segments."""
    out = np.interp(values, xs, ys)
    below, above = values < xs[0], values > xs[-1]
    out[below] = ys[0] + (values[below] - xs[0]) * (ys[1] - ys[0]) / (xs[1] - xs[0])
    out[above] = ys[-1] + (values[above] - xs[-1]) * (ys[-1] - ys[-2]) / (xs[-1] - xs[-2])
    return out
