"""Periodic segmentation that finds its own scale (thesis §5.3 Algorithm 1, made rate-free).

Algorithm 1 (:func:`gist.segmentation.segment_periodic`) ranks the (finger, label) cut
candidates of *one* action gist, extracted at *one* sigma, by ``||H||_F``; which sigma suits
a recording depends on its rate and on how fast its motions are, and the largest norm often
goes to a candidate that cuts twice per cycle or in the middle of one. Here:

1. the period ``T`` is fitted first, from the glove signal itself: the first clear peak of
   the summed autocorrelation of the smoothed, standardised finger channels
   (:func:`estimate_period`); without one the recording has no repetition;
2. the gist is extracted at several scales (sigma in seconds), and every Algorithm 1
   candidate of every scale is scored by how well its cuts agree with each other and with
   ``T``: the share of intervals within -25 %/+33 % of ``T`` and the difference between its
   number of cuts and the number of cycles the active span holds;
3. of the most regular candidates, the one whose cuts begin activity (the hand was quieter
   just before them than just after) wins: a cycle starts where its first motion starts;
4. each cut moves back to the start of the stretch of activity it lies in (at most a third
   of a period), the first frame of the cycle.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.ndimage import gaussian_filter1d

from gist.action import FINGERS, IDLE, ActionGist, ChannelMap
from gist.segmentation import segment_periodic
from gist.units import GistSettings, extract, frame_rate

SCALES_S: tuple[float, ...] = (0.1, 0.2, 0.3)
"""The sigmas tried, s."""


class NoRepetition(ValueError):
    """The recording shows no periodic structure (the message says why, in one line)."""


def estimate_period(
    raw: np.ndarray, times: np.ndarray, columns: Sequence[int], min_period_s: float = 0.6
) -> tuple[float, float]:
    """The period of a periodic manipulation, s, and the autocorrelation at that lag (0..1).

    The finger channels are smoothed (Gaussian, 0.1 s), standardised, and their
    autocorrelations summed (FFT, unbiased by the overlap length); the period is the lag of
    the highest local maximum between ``min_period_s`` and half the recording.

    Raises:
        NoRepetition: the recording is shorter than two minimal periods, or no lag in range
            has a local maximum.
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
    best = peaks[np.argmax(seg[peaks])]
    # the first peak near the best one's height: a multiple of the period scores as high
    first = next(p for p in peaks if seg[p] >= 0.7 * seg[best])
    return float((lo + first) / rate), float(seg[first])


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
        regularity: its cost (0 = every interval one period and the expected count).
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


def _activity(gist: ActionGist) -> np.ndarray:
    """Number of fingers in a kinetic meta motion at each frame."""
    act = np.zeros(gist.n_frames)
    for f in FINGERS:
        if f in gist.motions:
            act += gist.frame_labels(f) != IDLE
    return act


def _speed(raw: np.ndarray, columns: Sequence[int], rate: float) -> np.ndarray:
    """How fast the hand moves at each frame: the summed absolute change per second of the
    smoothed finger channels, each in units of its own 90th percentile (so that no sensor's
    gain dominates), clipped at 1 per channel.
    """
    x = gaussian_filter1d(np.asarray(raw, dtype=float)[:, list(columns)], 0.05 * rate, axis=0, mode="nearest")
    v = np.abs(np.gradient(x, axis=0)) * rate
    scale = np.quantile(v, 0.9, axis=0)
    v = np.minimum(v / np.where(scale > 0, scale, 1.0), 1.0)
    return v.sum(axis=1)


def _onset(act: np.ndarray, after_w: int, before_w: int) -> np.ndarray:
    """Mean activity over the ``after_w`` frames from each frame on, minus the mean over the
    ``before_w`` frames before it.
    """
    c = np.concatenate(([0.0], np.cumsum(act)))
    i = np.arange(act.size)
    after = (c[np.minimum(i + after_w, act.size)] - c[i]) / after_w
    before = (c[i] - c[np.maximum(i - before_w, 0)]) / before_w
    return after - before


def _align_to_onsets(cuts: np.ndarray, act: np.ndarray, period: float, rate: float) -> list[int]:
    """Move the cuts onto the starts of their cycles.

    A candidate's motion may lie anywhere in the cycle; a cycle starts where the hand gets
    going after its longest quiet spell. One common shift (within half a period) that puts
    the cuts on the strongest activity onsets is found first, so that the cycles agree on
    their phase; then each cut moves to its own best onset within 0.15 s.
    """
    # quiet over a quarter period before, busy over 0.3 s after: a pause between cycles is
    # longer than a pause between the phases of one cycle
    score = _onset(act, max(1, int(round(min(0.3, period / 4) * rate))), max(1, int(round(period * rate / 4))))
    half = int(round(period * rate / 2))
    shifts = np.arange(-half, half + 1)
    pos = np.clip(cuts[None, :] + shifts[:, None], 0, act.size - 1)
    shift = int(shifts[np.argmax(score[pos].sum(axis=1))])
    near = max(1, int(round(0.15 * rate)))
    back = max(1, int(round(0.3 * rate)))
    out = []
    for b in np.clip(cuts + shift, 0, act.size - 1).tolist():
        lo, hi = max(0, b - near), min(act.size, b + near + 1)
        b = lo + int(np.argmax(score[lo:hi]))
        # the onset score peaks once the motion is under way; the cycle began where the
        # activity first rose above its resting level (a fifth of the way up)
        lo = max(0, b - back)
        rest = float(act[lo : b + 1].min())
        rising = np.flatnonzero(act[lo : b + 1] <= rest + 0.2 * (act[b] - rest))
        out.append(lo + int(rising[-1]) if rising.size else b)
    return sorted(set(out))


def _regularity(cuts_s: np.ndarray, period: float, n_expected: float) -> float:
    d = np.diff(cuts_s) / period
    bad = np.sum((d < 0.75) | (d > 1.33))
    return float(bad / max(n_expected, 1.0) + abs(cuts_s.size - n_expected) / max(n_expected, 1.0))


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
        NoRepetition: no period, or no (finger, label) occurs at least three times.
    """
    settings = settings or GistSettings()
    times = np.asarray(times, dtype=float)
    cols = sorted({c[0] for chans in channels.values() for c in chans if c is not None})
    period, strength = estimate_period(np.asarray(raw, dtype=float), times, cols)
    rate = frame_rate(times)
    best: tuple[tuple[float, int], Any] | None = None
    order = 0
    for sigma in scales_s:
        gist, report = extract(raw, times, channels, replace(settings, sigma_s=sigma), raw_bits)
        act = _activity(gist)
        if not act.any():
            continue
        on = np.flatnonzero(act > 0)
        n_expected = (times[on[-1]] - times[on[0]]) / period + 0.5
        try:
            seg = segment_periodic(gist, min_segments=3)
        except ValueError:
            continue
        for cand in seg.candidates:  # Algorithm 1's order (||H||_F) breaks ties
            cost = _regularity(times[np.asarray(cand.boundaries)], period, n_expected)
            order += 1
            if best is None or (round(cost, 2), order) < best[0]:
                best = ((round(cost, 2), order), (cand, sigma, gist, report, act, cost))
    if best is None:
        raise NoRepetition("no meta motion occurs three times or more: nothing repeats")
    cand, sigma, gist, report, act, cost = best[1]
    speed = _speed(raw, cols, rate)
    cuts = _align_to_onsets(np.asarray(cand.boundaries), speed, period, rate)
    # a cut followed by far less motion than the others starts no cycle (a stray motion
    # before the first or after the last cycle)
    span = max(1, int(round(0.6 * period * rate)))
    c = np.concatenate(([0.0], np.cumsum(speed)))
    mass = np.array([c[min(b + span, speed.size)] - c[b] for b in cuts])
    cuts = [b for b, m in zip(cuts, mass) if m >= 0.35 * np.median(mass)]
    return ScaledSegmentation(
        tuple(cuts),
        tuple(float(times[b]) for b in cuts),
        period,
        strength,
        float(sigma),
        cand.finger,
        cand.label,
        cost,
        gist,
        report,
    )
