"""Periodic segmentation that finds its own scale (thesis §5.3 Algorithm 1, made rate-free).

Algorithm 1 (:func:`gist.segmentation.segment_periodic`) ranks the (finger, label) cut
candidates of *one* action gist, extracted at *one* sigma, by ``||H||_F``; which sigma suits
a recording depends on its rate and on how fast its motions are, and the largest norm often
goes to a candidate that cuts twice per cycle or in the middle of one; and a candidate's
motion may lie anywhere in the cycle, so its cuts say the number of cycles better than where
each one starts. Here:

1. the period ``T`` is fitted first, from the glove signal itself: the first clear peak of
   the summed autocorrelation of the smoothed, standardised finger channels
   (:func:`estimate_period`); without one the recording has no repetition;
2. the cycle starts are the ends of rests (the hand's speed in degrees per second below
   :data:`QUIET_DEG_S`), one chain of them about ``T`` apart, the longest rests preferred
   (:func:`starts_after_rests`, :func:`cycle_starts`): a cycle starts where the hand gets
   going after the rest between two cycles, which is longer than the pauses between the
   phases of one cycle; every threshold is in seconds or degrees, so the same at any rate.
   When cycles vary in speed the first clear peak may be a fraction of the cycle, so the
   chain is also searched at every other clear peak (:func:`period_candidates`) and the
   chain of most value wins;
3. the gist is extracted at several scales (sigma in seconds), and the Algorithm 1 candidate
   of any scale whose cuts lie nearest those starts is the cycle's pattern (the meta motion
   that begins it), reported with the gist it came from.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.ndimage import gaussian_filter1d

from gist.action import ActionGist, ChannelMap
from gist.segmentation import segment_periodic
from gist.units import GistSettings, extract, frame_rate

SCALES_S: tuple[float, ...] = (0.1, 0.2, 0.3)
"""The sigmas tried, s."""


QUIET_DEG_S = 45.0
"""The hand is at rest when its finger channels together move slower than this, degrees per
second (the sum over the channels of the absolute speed after a 0.05 s Gaussian)."""

SPEED_SMOOTH_S = 0.05
"""Gaussian smoothing of the channels before their speed is taken, s (keeps 8-12 Hz tremor and
quantisation flicker out of the speed)."""

BLIP_S = 0.12
"""Movement shorter than this inside a rest (a twitch, a tremor burst) does not end the rest, s."""

MIN_REST_S = 0.05
"""Shortest rest that may precede a cycle start, s."""

INTERVAL_RANGE = (0.55, 1.7)
"""Allowed ratio of two consecutive cycle starts' distance to the period."""

CARRY_FRACTION = 0.35
"""A start followed by less than this share of the median motion of the others starts no
cycle (a stray motion before the first or after the last cycle)."""

ONSET_FRACTION = 0.3
"""A start moves back to the last frame of its rest whose speed is within this fraction of the
way from the rest's median speed to :data:`QUIET_DEG_S`: the slow first part of a motion."""


class NoRepetition(ValueError):
    """The recording shows no periodic structure (the message says why, in one line)."""


def _autocorrelation_peaks(
    raw: np.ndarray, times: np.ndarray, columns: Sequence[int], min_period_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Lags (s) and heights of the local maxima of the summed autocorrelation of the
    smoothed, standardised finger channels, between ``min_period_s`` and half the recording.

    Raises:
        NoRepetition: the recording is too short, nothing changes, or there is no maximum.
    """
    rate = frame_rate(times)
    n = raw.shape[0]
    lo, hi = int(np.ceil(min_period_s * rate)), n // 2
    if hi <= lo + 1:
        raise NoRepetition(f"{n / rate:.1f} s is too short to hold two cycles of {min_period_s} s or more")
    x = gaussian_filter1d(raw[:, list(columns)].astype(float), 0.1 * rate, axis=0, mode="nearest")
    x -= x.mean(axis=0)
    sd = x.std(axis=0)
    x = x[:, sd > 1e-9] / sd[sd > 1e-9]
    if x.shape[1] == 0:
        raise NoRepetition("no finger channel changes")
    size = 1 << int(np.ceil(np.log2(2 * n)))
    spec = np.fft.rfft(x, size, axis=0)
    ac = np.fft.irfft((spec * spec.conj()).real.sum(axis=1), size)[:n]
    ac = ac / (x.shape[1] * (n - np.arange(n)))
    seg = ac[lo : hi + 1]
    peaks = np.flatnonzero((seg[1:-1] > seg[:-2]) & (seg[1:-1] >= seg[2:])) + 1
    if peaks.size == 0:
        raise NoRepetition("the glove signal has no repeating pattern (no autocorrelation peak)")
    return (lo + peaks) / rate, seg[peaks]


def estimate_period(
    raw: np.ndarray, times: np.ndarray, columns: Sequence[int], min_period_s: float = 0.6
) -> tuple[float, float]:
    """The period of a periodic manipulation, s, and the autocorrelation at that lag (0..1).

    The finger channels are smoothed (Gaussian, 0.1 s), standardised, and their
    autocorrelations summed (FFT, unbiased by the overlap length); the period is the first
    local maximum between ``min_period_s`` and half the recording that reaches 0.7 of the
    highest (a multiple of the period scores as high as the period).

    Raises:
        NoRepetition: the recording is shorter than two minimal periods, or no lag in range
            has a local maximum.
    """
    lags, heights = _autocorrelation_peaks(raw, times, columns, min_period_s)
    first = int(np.flatnonzero(heights >= 0.7 * heights.max())[0])
    return float(lags[first]), float(heights[first])


def period_candidates(
    raw: np.ndarray, times: np.ndarray, columns: Sequence[int], min_period_s: float = 0.6
) -> list[float]:
    """Every lag, s, whose autocorrelation peak reaches half the highest: the periods
    :func:`segment_self_scaling` tries when cycles vary in speed and the first clear peak
    may be a fraction of the cycle.
    """
    lags, heights = _autocorrelation_peaks(raw, times, columns, min_period_s)
    return [float(t) for t in lags[heights >= 0.5 * heights.max()]]


@dataclass(frozen=True)
class ScaledSegmentation:
    """The chosen segmentation.

    Attributes:
        boundaries: cycle start frames.
        times_s: their times, s.
        period_s: the fitted period, s.
        periodicity: autocorrelation at the period (0..1).
        sigma_s: the winning scale, s.
        finger, label: the winning pattern (Algorithm 1 candidate).
        regularity: how far the pattern's cuts are from the cycle starts: the share of starts
            without a cut within a quarter period plus the share of cuts without a start
            (0 = each cycle begins with that motion).
        gist: the action gist at the winning scale.
        report: the settings the gist was extracted with (``gist.units.resolve``).
    """

    boundaries: tuple[int, ...]
    times_s: tuple[float, ...]
    period_s: float
    periodicity: float
    sigma_s: float
    finger: str
    label: int
    regularity: float
    gist: ActionGist
    report: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (every boundary in frames and seconds, the winning pattern)."""
        return {
            "boundaries_frames": list(self.boundaries),
            "boundaries_s": [round(t, 6) for t in self.times_s],
            "segments": len(self.boundaries),
            "period_s": self.period_s,
            "periodicity": self.periodicity,
            "sigma_s": self.sigma_s,
            "pattern": {"finger": self.finger, "label": self.label},
            "regularity_cost": self.regularity,
            "settings": self.report,
        }


def hand_speed(raw: np.ndarray, columns: Sequence[int], rate: float, counts_per_degree: float) -> np.ndarray:
    """How fast the hand moves at each frame, degrees per second: the summed absolute speed
    of the finger channels, each smoothed by a Gaussian of :data:`SPEED_SMOOTH_S`.

    In degrees, not in each sensor's own scale: a sensor that never moves stays at its noise,
    rather than being stretched to the size of a motion.
    """
    speed = np.zeros(raw.shape[0])
    for c in columns:  # one column at a time: the temporaries stay one column long
        x = gaussian_filter1d(np.asarray(raw[:, c], dtype=float), SPEED_SMOOTH_S * rate, mode="nearest")
        speed += np.abs(np.gradient(x))
    return speed * (rate / counts_per_degree)


def _true_runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start (inclusive) and end (exclusive) of each run of True."""
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def starts_after_rests(speed: np.ndarray, rate: float, period: float) -> list[int]:
    """Cycle starts: the ends of rests, one chain of them about a period apart.

    A cycle starts where the hand gets going after a rest, and the rests between cycles are
    longer than the pauses between the phases of one cycle. Every end of a rest is a
    candidate, worth the rest's length (s, at most a period); the chain of candidates whose
    consecutive distances lie within :data:`INTERVAL_RANGE` of the period that maximises the
    summed worth minus ``|log(distance / period)|`` per step is found by dynamic programming
    (the thesis's Algorithm 1 asks the same of its cut candidates: cuts one cycle apart,
    §5.3). Starts followed by little motion are dropped (:data:`CARRY_FRACTION`), and each
    start moves back onto the slow first frames of its motion (:data:`ONSET_FRACTION`).

    Args:
        speed: :func:`hand_speed`, degrees per second.
        rate: frame rate, Hz.
        period: cycle period, s.

    Returns:
        Start frames, increasing (empty when no rest ends).
    """
    return _rest_chain(speed, rate, period)[0]


def _rest_chain(speed: np.ndarray, rate: float, period: float) -> tuple[list[int], float]:
    """:func:`starts_after_rests`, and the chain's value (its summed worth minus its
    penalties, s): how much of the recording's rest repeats at this period.
    """
    quiet = speed < QUIET_DEG_S
    for a, b in zip(*_true_runs(~quiet)):
        if b - a < BLIP_S * rate and a > 0 and b < quiet.size:
            quiet[a:b] = True
    rests = [(a, b) for a, b in zip(*_true_runs(quiet)) if b < quiet.size and b - a >= MIN_REST_S * rate]
    if not rests:
        return [], 0.0
    cand = np.array([b for _, b in rests])
    worth = np.array([min((b - a) / rate, period) for a, b in rests])
    total, prev = worth.copy(), np.full(cand.size, -1)
    lo, hi = INTERVAL_RANGE
    for i in range(cand.size):
        ratio = (cand[i] - cand[:i]) / (period * rate)
        ok = np.flatnonzero((ratio >= lo) & (ratio <= hi))
        if ok.size:
            value = total[ok] + worth[i] - np.abs(np.log(ratio[ok]))
            k = int(np.argmax(value))
            if value[k] > total[i]:
                total[i], prev[i] = value[k], ok[k]
    chain, i = [], int(np.argmax(total))
    value = float(total[i])
    while i >= 0:
        chain.append(i)
        i = int(prev[i])
    chain.reverse()
    span = max(1, int(round(0.6 * period * rate)))
    c = np.concatenate(([0.0], np.cumsum(speed)))
    mass = np.array([c[min(cand[k] + span, speed.size)] - c[cand[k]] for k in chain])
    out = []
    for k, m in zip(chain, mass):
        if m < CARRY_FRACTION * np.median(mass):
            continue
        a, b = rests[k]
        base = float(np.median(speed[a:b]))
        slow = np.flatnonzero(speed[a:b] <= base + ONSET_FRACTION * (QUIET_DEG_S - base))
        out.append(int(a + slow[-1] + 1) if slow.size else int(b))
    return out, value


def cycle_starts(speed: np.ndarray, rate: float, period: float, rounds: int = 2) -> tuple[list[int], float, float]:
    """:func:`starts_after_rests`, with the period made consistent with the chain found.

    The autocorrelation's period may be a fraction or a multiple of the cycle when the
    cycles' speeds vary; when the chain's median step differs from it by more than 15 %, the
    chain is searched again with that step as the period (at most ``rounds`` times).

    Returns:
        ``(starts, period, value)``: start frames, the period used (s), and the chain's
        value (s; larger: more and longer rests, steadier steps).
    """
    starts, value = _rest_chain(speed, rate, period)
    for _ in range(rounds):
        if len(starts) < 3:
            break
        step = float(np.median(np.diff(starts))) / rate
        if abs(step / period - 1.0) <= 0.15:
            break
        period = step
        starts, value = _rest_chain(speed, rate, period)
    return starts, period, value


def _disagreement(cuts: np.ndarray, starts: np.ndarray, window: float) -> float:
    """Share of cycle starts without a cut within ``window`` frames, plus the share of cuts
    without a start within it, both over the number of starts.
    """
    dist = np.abs(cuts[:, None] - starts[None, :])
    return float(((dist.min(axis=0) > window).sum() + (dist.min(axis=1) > window).sum()) / starts.size)


def segment_self_scaling(
    raw: np.ndarray,
    times: np.ndarray,
    channels: ChannelMap,
    settings: GistSettings | None = None,
    raw_bits: int = 8,
    scales_s: Sequence[float] = SCALES_S,
) -> ScaledSegmentation:
    """Segment a periodic demonstration without a scale given (module docstring).

    Raises:
        NoRepetition: no period, fewer than two cycle starts, or no (finger, label) occurs
            at least three times.
    """
    settings = settings or GistSettings()
    times = np.asarray(times, dtype=float)
    raw = np.asarray(raw)
    cols = sorted({c[0] for chans in channels.values() for c in chans if c is not None})
    period, strength = estimate_period(raw, times, cols)
    rate = frame_rate(times)
    cpd = settings.counts_per_degree or (256.0 / 90.0) * 2 ** (raw_bits - 8)
    speed = hand_speed(raw, cols, rate, cpd)
    starts, period, value = cycle_starts(speed, rate, period)
    # cycles of varying speed blur the autocorrelation, and its first clear peak may be a
    # fraction of the cycle: every clear peak is tried, and the chain of most value wins
    for other in period_candidates(raw, times, cols):
        more = cycle_starts(speed, rate, other)
        if len(more[0]) >= 2 and round(more[2], 2) > round(value, 2):
            starts, period, value = more
    if len(starts) < 2:
        raise NoRepetition(f"fewer than two rests about a period ({period:.2f} s) apart: no cycles to cut")
    start_arr = np.asarray(starts, dtype=float)
    best: tuple[tuple[float, int], Any] | None = None
    order = 0
    for sigma in scales_s:
        gist, report = extract(raw, times, channels, replace(settings, sigma_s=sigma), raw_bits)
        try:
            seg = segment_periodic(gist, min_segments=3)
        except ValueError:
            continue
        for cand in seg.candidates:  # Algorithm 1's order (||H||_F) breaks ties
            cost = _disagreement(np.asarray(cand.boundaries, dtype=float), start_arr, period * rate / 4)
            order += 1
            if best is None or (round(cost, 2), order) < best[0]:
                best = ((round(cost, 2), order), (cand, sigma, gist, report, cost))
    if best is None:
        raise NoRepetition("no meta motion occurs three times or more: nothing repeats")
    cand, sigma, gist, report, cost = best[1]
    return ScaledSegmentation(
        tuple(starts),
        tuple(float(times[b]) for b in starts),
        period,
        strength,
        float(sigma),
        cand.finger,
        cand.label,
        cost,
        gist,
        report,
    )
