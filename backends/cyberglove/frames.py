"""What an emulated CyberGlove replays: normalised sensor frames in the 22-sensor wire order.

:class:`FrameSource` is the data half of :class:`backends.cyberglove.emulator.GloveEmulator`:
the caller hands the emulator its motion (a ramp, a recording's counts, a synthetic demo's,
calibration poses), so that the backend needs nothing above the handio core to emulate one.
:func:`handio.recording.glove_replay.load_frame_source` builds one from a file or a name.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handio.gloves import load_glove_layout

SENSOR_ORDER_18 = (0, 1, 2, 3, 4, 5, 7, 8, 10, 11, 12, 14, 15, 16, 18, 19, 20, 21)
"""Indices into the 22-order of the sensors an 18-sensor glove sends (CyberGlove guide App. C: no DIPs)."""


@dataclass(frozen=True)
class FrameSource:
    """What the emulated hand does: normalised sensor values, replayed in a loop.

    Attributes:
        frames: values in [0, 1], frames x 22 (the 22-sensor wire order, CyberGlove guide App. C). A glove sends
            ``1 + round(x * 254)`` in 8-bit records and ``1 + round(x * 4093)`` in 16-bit ones,
            so a recording's own counts come back exactly in its own bit depth.
        name: where the frames came from, for messages.
    """

    frames: np.ndarray
    name: str = "ramp"

    def counts(self, index: int, bits: int) -> np.ndarray:
        """Frame ``index`` (modulo the length) as 22 raw counts of ``bits`` (8 or 12)."""
        x = self.frames[index % len(self.frames)]
        span = 254 if bits == 8 else 4093
        return (1 + np.rint(np.clip(x, 0.0, 1.0) * span)).astype(np.int64)

    @classmethod
    def ramp(cls, n_frames: int = 1000) -> FrameSource:
        """Slow distinct sinusoids per sensor; consecutive frames differ (for matching)."""
        t = np.arange(n_frames)[:, None]
        s = np.arange(22)[None, :]
        x = 0.5 + 0.45 * np.sin(2 * np.pi * (t / n_frames) * (1 + s % 5) + s)
        return cls(x, "ramp")

    @classmethod
    def from_counts(
        cls, raw: np.ndarray, sensor_names: tuple[str, ...] | list[str], raw_bits: int, name: str
    ) -> FrameSource:
        """Frames from raw counts with named columns (a recording or a synthetic demo).

        Sensors absent from ``sensor_names`` (the DIPs of an 18-sensor recording) stay at
        mid-range.

        Raises:
            ValueError: a column name that is not a 22-sensor CyberGlove name.
        """
        order = load_glove_layout("cyberglove_22").sensors
        span = 254 if raw_bits == 8 else 4093
        frames = np.full((len(raw), 22), 0.5)
        for j, name_j in enumerate(sensor_names):
            if name_j not in order:
                raise ValueError(f"sensor_names[{j}]: {name_j!r} is not a CyberGlove sensor name")
            frames[:, order.index(name_j)] = (np.asarray(raw[:, j], dtype=float) - 1) / span
        return cls(frames, name)
