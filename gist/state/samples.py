"""Samples (thesis Ch. 4): named signals on one time base, with each sample's normalised progress.

See :mod:`gist.state` for how progress assigns samples to stages.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

SignalKind = Literal["distance", "position", "image_position", "angle", "rotation", "contact", "force", "level"]
"""What a signal measures, which decides what a criterion may read and what extraction tries:

* ``distance``: a scalar distance of interest, m (wrist-object, Fig. 4.9);
* ``position``: a position, m, (N, 3) or one coordinate (N,);
* ``image_position``: a normalised image position in [0, 1] x [0, 1] (a bounding-box centre);
* ``angle``: an orientation angle, rad (a tracker's pitch);
* ``rotation``: an accumulated rotation about an axis, rad, anticlockwise positive (Eq. 4.3);
* ``contact``: fingertip contact, bool;
* ``force``: fingertip contact force, N;
* ``level``: fingertip contact level 0..5 (BioTac-like, Fig. 6.20).
"""


@dataclass(frozen=True)
class Signal:
    """One named series on the common time base, and where it came from.

    Attributes:
        values: (N,) or (N, k) samples on the common time base.
        sensor: the sensor it came from (``polhemus``, ``tekscan``, ``camera``, ``biotac``,
            ``mujoco``, ...).
        kind: what it measures (:data:`SignalKind`), which fixes its unit.
        source_times: the sensor's own time stamps, s, before resampling (None if the samples
            are the sensor's own).
        source_values: the sensor's own values at ``source_times``.
    """

    values: np.ndarray
    sensor: str
    kind: SignalKind
    source_times: np.ndarray | None = None
    source_values: np.ndarray | None = None


@dataclass(frozen=True)
class StateSamples:
    """Signals sampled on one time base, with the normalised progress of each sample.

    Attributes:
        times: sample times, s, (N,), non-decreasing.
        progress: normalised time of each sample in [0, 1], (N,), non-decreasing.
        signals: name -> :class:`Signal`, each with N samples.

    Raises:
        ValueError: lengths disagree, or times/progress decrease or leave their range.
    """

    times: np.ndarray
    progress: np.ndarray
    signals: Mapping[str, Signal] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.times)
        if np.shape(self.progress) != (n,):
            raise ValueError(f"progress: {np.shape(self.progress)} samples, times has {n}")
        if n and (np.any(np.diff(self.progress) < 0) or self.progress[0] < 0 or self.progress[-1] > 1):
            raise ValueError(
                f"progress must be non-decreasing in [0, 1]; got {self.progress[0]!r}..{self.progress[-1]!r}"
            )
        if np.any(np.diff(self.times) < 0):
            i = int(np.flatnonzero(np.diff(self.times) < 0)[0]) + 1
            raise ValueError(f"times[{i}] = {self.times[i]!r} is before times[{i - 1}] = {self.times[i - 1]!r}")
        for name, sig in self.signals.items():
            if len(sig.values) != n:
                raise ValueError(f"signals[{name!r}]: {len(sig.values)} samples, times has {n}")

    def __len__(self) -> int:
        return len(self.times)

    def signal(self, name: str) -> Signal:
        """The signal called ``name``.

        Raises:
            KeyError: no such signal (the message lists the available ones).
        """
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"signal {name!r} is not among the samples' signals {sorted(self.signals)}") from None

    def head(self, n: int) -> StateSamples:
        """The first ``n`` samples (what an incremental check has seen so far)."""
        return StateSamples(
            self.times[:n],
            self.progress[:n],
            {
                k: Signal(s.values[:n], s.sensor, s.kind, s.source_times, s.source_values)
                for k, s in self.signals.items()
            },
        )


def frame_progress(n_samples: int, n_frames: int | None = None) -> np.ndarray:
    """Progress ``(j + 1) / N`` of samples ``j = 0..n_samples-1`` of an ``N``-frame trial.

    Args:
        n_samples: samples present (fewer than ``n_frames`` for a trial stopped early).
        n_frames: frames the trial was planned with (default ``n_samples``).
    """
    total = n_samples if n_frames is None else n_frames
    if total < n_samples or total <= 0:
        raise ValueError(f"n_frames: {total!r} must be positive and at least n_samples {n_samples}")
    return np.arange(1, n_samples + 1) / total
