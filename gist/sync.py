"""Sensor synchronisation (thesis §4.2, Fig. 4.6): streams of different rates on one time base.

The thesis lists three ways to align a data-glove with criteria sensors of other rates: trust
the nearest sample, use only sensors at integer multiples of the glove's rate, or resample
every sequence onto a standard time base. It takes the third, "for the sake of more selection
on the sensors", and so does this module. The original time stamps and values travel with each
resampled :class:`~gist.state.Signal`, so nothing of the recording is lost.

How a stream is resampled depends on what it measures: continuous quantities linearly
(angles after unwrapping, so -179 and +179 degrees are 2 degrees apart, not 358), contact and
levels by holding the latest sample at or before each time (interpolating "touching" with "not
touching" means nothing, and the latest sample is what a trial's online check of Eq. 6.3 sees
at that moment, so a gist extracted offline reads its contacts as it will be checked). This
module is the one resampling rule: the MCAP recordings of ``handio record`` are resampled here
too (``raw`` streams: a data-glove's counts, resampled linearly but never a state signal).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, cast, get_args

import numpy as np

from gist.state import Signal, SignalKind, StateSamples

StreamKind = SignalKind | Literal["raw"]
"""What a stream measures: a :data:`gist.state.SignalKind`, or ``raw`` (a device's counts before
calibration, e.g. a data-glove's; resampled linearly, refused as a state signal)."""

_KINDS = (*get_args(SignalKind), "raw")
HELD_KINDS = ("contact", "level")
"""Kinds resampled by holding the latest sample (never interpolated)."""
_ANGLE_KINDS = ("angle", "rotation")


@dataclass(frozen=True)
class Stream:
    """One sensor's samples at the sensor's own times.

    Attributes:
        times: s, (N,), strictly increasing.
        values: (N,) or (N, k).
        sensor: the sensor it came from (``polhemus``, ``tekscan``, ``camera``, ...).
        kind: what it measures (:data:`StreamKind`).

    Raises:
        ValueError: lengths disagree, or times do not increase.
    """

    times: np.ndarray
    values: np.ndarray
    sensor: str
    kind: StreamKind

    def __post_init__(self) -> None:
        t = np.asarray(self.times)
        if t.ndim != 1 or len(t) == 0:
            raise ValueError(f"Stream({self.sensor}): times must be a non-empty 1-D array, got shape {t.shape}")
        if t.dtype.kind not in "iuf" or not np.all(np.isfinite(t)):
            raise ValueError(f"Stream({self.sensor}): times must be finite numbers")
        if self.kind not in _KINDS:
            raise ValueError(f"Stream({self.sensor}): kind {self.kind!r} is not one of {list(_KINDS)}")
        v = np.asarray(self.values)
        if v.dtype.kind not in "biuf" or (v.dtype.kind == "f" and np.any(np.isinf(v))):
            raise ValueError(f"Stream({self.sensor}): values must be finite numbers (NaN for a lost sample)")
        if len(self.times) != len(self.values):
            raise ValueError(f"Stream({self.sensor}): {len(self.values)} values for {len(self.times)} times")
        bad = np.flatnonzero(np.diff(self.times) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ValueError(
                f"Stream({self.sensor}).times[{i}] = {float(self.times[i])!r} does not increase "
                f"(previous {float(self.times[i - 1])!r})"
            )

    @property
    def rate(self) -> float:
        """Median sample rate, Hz."""
        return 1.0 / float(np.median(np.diff(self.times)))


def latest_index(source_times: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Per time in ``times``, the index of the latest source time at or before it.

    Times before the first source time take index 0 (no extrapolation).

    Args:
        source_times: s, (N,), increasing.
        times: s, (M,).

    Returns:
        (M,) indices into ``source_times``.
    """
    t = np.asarray(times, dtype=float)
    return np.clip(np.searchsorted(source_times, t, side="right") - 1, 0, len(source_times) - 1)


def resample(stream: Stream, times: np.ndarray, *, hold: bool = False) -> np.ndarray:
    """The stream's values at ``times``.

    Contact and levels (:data:`HELD_KINDS`) hold the latest sample at or before each time;
    everything else is interpolated linearly (angles after unwrapping), or held too where
    ``hold`` is True. Times outside the stream's span take its first or last value (no
    extrapolation).

    Args:
        stream: the samples at the sensor's times.
        times: s, (M,).
        hold: hold the latest sample for every kind (a zero-order hold).

    Returns:
        (M,) or (M, k) values; held values keep the stream's dtype, interpolated ones are float.
    """
    t = np.asarray(times, dtype=float)
    v = np.asarray(stream.values)
    if hold or stream.kind in HELD_KINDS:
        return v[latest_index(stream.times, t)]
    x = np.unwrap(v.astype(float), axis=0) if stream.kind in _ANGLE_KINDS else v.astype(float)
    if x.ndim == 1:
        return np.interp(t, stream.times, x)
    return np.stack([np.interp(t, stream.times, x[:, k]) for k in range(x.shape[1])], axis=1)


def common_span(streams: Mapping[str, Stream]) -> tuple[float, float]:
    """The time interval every stream covers, s.

    Raises:
        ValueError: no streams, or they do not overlap.
    """
    if not streams:
        raise ValueError("streams: none given")
    start = max(float(s.times[0]) for s in streams.values())
    stop = min(float(s.times[-1]) for s in streams.values())
    if stop <= start:
        raise ValueError(f"streams do not overlap in time (latest start {start:.3f} s, earliest end {stop:.3f} s)")
    return start, stop


def time_base(streams: Mapping[str, Stream], n: int) -> np.ndarray:
    """The thesis's standard time base: ``n`` equally spaced times over the common span."""
    if n < 2:
        raise ValueError(f"n: {n!r} must be at least 2")
    start, stop = common_span(streams)
    return np.linspace(start, stop, n)


def synchronise(streams: Mapping[str, Stream], times: np.ndarray, progress: np.ndarray | None = None) -> StateSamples:
    """Resample every stream onto ``times`` (e.g. the glove's frame times, or :func:`time_base`).

    Args:
        streams: signal name -> stream.
        times: the common time base, s, non-decreasing.
        progress: normalised time of each sample (default: ``(t - t[0]) / (t[-1] - t[0])``).

    Returns:
        The samples, each signal keeping its stream's original times and values.

    Raises:
        ValueError: a ``raw`` stream (counts are calibrated into a state signal first).
    """
    t = np.asarray(times, dtype=float)
    if progress is None:
        span = t[-1] - t[0] if len(t) > 1 else 1.0
        progress = (t - t[0]) / span
    signals = {}
    for name, s in streams.items():
        if s.kind == "raw":
            raise ValueError(f"stream {name!r} holds raw counts, not a state signal ({list(get_args(SignalKind))})")
        kind = cast(SignalKind, s.kind)
        signals[name] = Signal(resample(s, t), s.sensor, kind, source_times=s.times, source_values=s.values)
    return StateSamples(t, np.asarray(progress, dtype=float), signals)
