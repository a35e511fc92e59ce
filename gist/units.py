"""Action gist settings in the units of the world: seconds, degrees and glove counts.

:class:`gist.action.GistParams` counts frames, as the thesis does for its 20 fps glove
(§3.3.2-3.3.3: sigma 5 frames, ``d_sw`` 20 frames, ``L_idle_min`` 15 frames). The same
number of frames means 0.05 s at 100 Hz and 0.33 s at 15 Hz, so a recording at another rate
is read with another idea of "the shortest motion". :class:`GistSettings` says every
duration in seconds, every amplitude in degrees or in counts of the glove's resolution, and
:func:`resolve` turns it into the frame-based :class:`GistParams` of one recording, from its
frame rate and its measured noise level, and reports what it chose.

The defaults were chosen on one generator only (the project's own, :mod:`gist.synth`) and
checked on two others written from other descriptions of glove behaviour
(:mod:`gist.synth_glove_tremor`, :mod:`gist.synth_glove_contact`); see
``benchmarks/gist_accuracy.py`` and ``docs/gist_accuracy.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

import numpy as np

from gist.action import ActionGist, ChannelMap, GistParams, extract_action_gist

REFERENCE_RATE_HZ = 20.0
"""The frame rate the thesis's frame counts were stated for (§3.3.3: "about 20 fps")."""

TUNED_ON = "gist.synth"
"""The one generator every default of :class:`GistSettings` was chosen on."""


@dataclass(frozen=True)
class GistSettings:
    """Every extraction setting in seconds, degrees or counts; ``None`` = derive from the data.

    Attributes:
        sigma_s: standard deviation of the Gaussian of Eq. 3.2, s (the shortest motion).
        idle_method: 1 sliding window (Eq. 3.4), 2 neighbourhood ratio (Eq. 3.5), 3 small
            amplitude only (method 3 also runs after 1 and 2, §3.3.3).
        window_s: method 1's window ``d_sw``, s (the thesis's 20 frames at 20 fps = 1 s).
        threshold1: method 1: idle when more than this fraction of the window is still.
        idle_min_s: method 2's ``L_idle_min``, s (15 frames at 20 fps = 0.75 s); also the
            shortest idle motion of method 1 (which the thesis sets to sigma).
        threshold2: method 2: idle when at most this fraction of a neighbourhood moves.
        threshold3_deg: method 3: a kinetic motion whose every channel spans less than this,
            degrees, is idle (§3.3.3: "usually lower than 0.5 degree").
        still_s: a channel is still at a frame when its values over the last ``still_s``
            seconds span at most ``still_counts``: a speed threshold, so the same at every
            rate. ``None``: the time the thesis's 20 fps glove takes for 3 frames, 0.15 s.
        still_counts: largest span that counts as still, raw counts. ``None``: derived from
            the measured noise (:func:`measure_noise`) and ``still_deg``: the larger of
            ``still_deg`` in counts and four standard deviations of the smoothed noise.
        still_deg: the smallest span that is always still, degrees; one count of an 8-bit
            glove (90/256 degree), so that a sensor flickering by one count is still, and the
            same angular speed is still on a 12-bit glove.
        still_smooth_s: the channel values are smoothed with a Gaussian of this standard
            deviation, s, before the stillness test, so that noise does not make a frame
            "moving" at high rates, where a still window holds many frames.
        idle_channels: which of v1..v4 (1-based) must be still for ``I9``; (1, 2, 3, 4) is
            the thesis's "all of v = 0".
        eps: Eq. 3.1's constant at the thesis's 20 fps; scaled by ``20 / rate`` so that it
            weighs the same per second against the channel changes, which shrink per frame
            as the rate grows.
        truncate: the Gaussian is cut at this many sigma.
        counts_per_degree: raw counts per degree; ``None``: the thesis's 8-bit figure (256
            counts over 90 degrees) scaled to the bit depth.
    """

    sigma_s: float = 0.20
    idle_method: Literal[1, 2, 3] = 2
    window_s: float = 1.0
    threshold1: float = 0.90
    idle_min_s: float = 0.75
    threshold2: float = 0.10
    threshold3_deg: float = 0.5
    still_s: float | None = 0.10
    still_counts: float | None = None
    still_smooth_s: float = 0.05
    still_deg: float = 90.0 / 256.0
    idle_channels: tuple[int, ...] = (1, 2, 4)
    eps: float = 0.05
    truncate: float = 4.0
    counts_per_degree: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "idle_channels", tuple(int(k) for k in self.idle_channels))
        checks = {
            "sigma_s": self.sigma_s > 0,
            "window_s": self.window_s > 0,
            "idle_min_s": self.idle_min_s > 0,
            "still_s": self.still_s is None or self.still_s > 0,
            "still_counts": self.still_counts is None or self.still_counts >= 0,
            "idle_method": self.idle_method in (1, 2, 3),
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"GistSettings.{name}: bad value {getattr(self, name)!r}")

    @classmethod
    def best(cls, **overrides: Any) -> GistSettings:
        """The ``--best`` settings: the defaults with method 3's threshold at 1.5 degrees
        instead of 0.5. A kinetic motion spanning under 1.5 degrees on every channel is
        tremor, a twitch or a touch jump rather than a meta motion. On the tuning generator
        agreement grows with the threshold up to 3 degrees and beyond; 1.5 degrees is the
        largest value that loses nothing on any generator and rate tested
        (``benchmarks/gist_accuracy.py``; ``tests/gist/test_gist_units.py`` checks it).
        """
        return replace(cls(threshold3_deg=1.5), **overrides)


def frame_rate(times: np.ndarray) -> float:
    """Frame rate of a recording, Hz: 1 / median frame step (robust to a dropped frame)."""
    times = np.asarray(times, dtype=float)
    if times.size < 2:
        return REFERENCE_RATE_HZ
    step = float(np.median(np.diff(times)))
    return 1.0 / step if step > 0 else REFERENCE_RATE_HZ


def measure_noise(raw: np.ndarray, columns: Sequence[int]) -> float:
    """Sensor noise, standard deviation in raw counts, from the second frame differences.

    White noise of standard deviation s gives second differences of standard deviation
    ``s * sqrt(6)``, while a motion's second differences are small on most frames; a low
    quantile of their absolute values over all frames, the median over the finger channels,
    is therefore a robust noise estimate. A quantised glove whose noise is well below a
    count reads (nearly) 0.
    """
    if raw.shape[0] < 3 or not columns:
        return 0.0
    # the 30 % quantile of |d2| is 0.385 standard deviations for Gaussian noise; a low
    # quantile, because at a low frame rate a motion's second differences are large on
    # many frames; interpolated, so that quantised values do not jump between whole counts.
    # One column at a time: the temporaries stay one column long.
    q = [np.quantile(np.abs(np.diff(raw[:, c], 2)), 0.30) for c in columns]
    return float(np.median(q) / (0.3853 * np.sqrt(6.0)))


def _frames(seconds: float, rate: float) -> int:
    return max(1, int(round(seconds * rate)))


def resolve(
    settings: GistSettings,
    times: np.ndarray,
    raw: np.ndarray,
    channels: ChannelMap,
    raw_bits: int = 8,
) -> tuple[GistParams, dict[str, Any]]:
    """The frame-based parameters of one recording, and a report of what was chosen.

    Args:
        settings: the settings in seconds, degrees and counts.
        times: frame times, s.
        raw: glove values, frames x sensors, raw counts.
        channels: finger -> (v1..v4) as (sensor column, sign) or None.
        raw_bits: bit depth (8 or 12).

    Returns:
        ``(params, report)``; ``report`` holds the rate, the measured noise and every chosen
        value both in the world's units and in frames (JSON-ready).
    """
    rate = frame_rate(times)
    cols = sorted({c[0] for chans in channels.values() for c in chans if c is not None})
    noise = measure_noise(np.asarray(raw, dtype=float), cols)
    # (one column at a time inside: an hour at 100 Hz is 63 MB of raw values already)
    still_counts = settings.still_counts
    smooth = settings.still_smooth_s * rate
    if still_counts is None:
        # a quantised sensor at rest flickers by one count; where the noise is larger, the
        # span of the smoothed noise stays within 4 of its standard deviations
        residual = noise / np.sqrt(max(1.0, 2.0 * np.sqrt(np.pi) * smooth))
        cpd = settings.counts_per_degree or (256.0 / 90.0) * 2 ** (raw_bits - 8)
        still_counts = float(max(round(settings.still_deg * cpd, 6), np.ceil(4.0 * residual)))
    still_s = 3.0 / REFERENCE_RATE_HZ if settings.still_s is None else settings.still_s
    params = GistParams(
        sigma=settings.sigma_s * rate,
        eps=settings.eps * REFERENCE_RATE_HZ / rate,
        truncate=settings.truncate,
        idle_method=settings.idle_method,
        threshold1=settings.threshold1,
        window=_frames(settings.window_s, rate),
        idle_min_length=_frames(settings.idle_min_s, rate),
        threshold2=settings.threshold2,
        threshold3_deg=settings.threshold3_deg,
        counts_per_degree=settings.counts_per_degree,
        zero_tolerance=still_counts,
        still_window=_frames(still_s, rate),
        idle_channels=settings.idle_channels,
        still_smooth=smooth if smooth >= 0.5 else 0.0,
        trim_idle=True,
    )
    report = {
        "rate_hz": rate,
        "noise_counts": noise,
        "settings": {**asdict(settings), "still_s": still_s, "still_counts": still_counts},
        "frames": {
            "sigma": params.sigma,
            "window": params.window,
            "idle_min_length": params.idle_min_length,
            "still_window": params.still_window,
            "still_smooth": params.still_smooth,
        },
        "tuned_on": TUNED_ON,
    }
    return params, report


def extract(
    raw: np.ndarray,
    times: np.ndarray,
    channels: ChannelMap,
    settings: GistSettings | None = None,
    raw_bits: int = 8,
) -> tuple[ActionGist, dict[str, Any]]:
    """:func:`gist.action.extract_action_gist` with settings in the world's units.

    Returns:
        ``(gist, report)``, the report as :func:`resolve` gives it.
    """
    params, report = resolve(settings or GistSettings(), times, raw, channels, raw_bits)
    return extract_action_gist(raw, times, channels, params, raw_bits), report


def settings_from_mapping(data: Mapping[str, Any]) -> GistSettings:
    """:class:`GistSettings` from plain data (e.g. a report's ``settings``)."""
    return GistSettings(**{k: v for k, v in data.items() if k in GistSettings.__dataclass_fields__})
