"""The idle pass of the action gist (thesis §3.3.3): stillness, the three idle methods.

Split from :mod:`gist.action`, which re-exports every name here. All arrays are per frame;
durations count frames (:mod:`gist.units` turns seconds into frames).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d

IDLE = 9
"""The idle meta motion's label (Fig. 3.1)."""


def _runs(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (inclusive) frame of each run of equal values."""
    if labels.size == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change - 1, [labels.size - 1]))
    return starts, ends


def _window_sum(a: np.ndarray, width: int) -> np.ndarray:
    """Sum of ``a`` over the window of ``width`` frames centred on each frame (zero-padded)."""
    c = np.concatenate(([0.0], np.cumsum(a, dtype=float)))
    lo = np.clip(np.arange(a.size) - width // 2, 0, a.size)
    hi = np.clip(lo + width, 0, a.size)
    return c[hi] - c[lo]


def trim_to_still(mask: np.ndarray, still: np.ndarray) -> np.ndarray:
    """Shrink each idle run of ``mask`` so that it begins and ends on a still frame.

    Methods 1 and 2 tolerate a fraction of moving frames inside an idle section (§3.3.3:
    "permit small deviations"); without this step that tolerance also eats up to that
    fraction of a window into the motions on either side, whose first frames then read idle.
    An idle section is a cluster of steady values, so it ends where the steady values end.
    """
    out = mask.copy()
    starts, ends = _runs(mask)
    for s, e in zip(starts.tolist(), ends.tolist()):
        if not mask[s]:
            continue
        inside = np.flatnonzero(still[s : e + 1])
        if inside.size == 0:
            out[s : e + 1] = False
            continue
        out[s : s + inside[0]] = False
        out[s + inside[-1] + 1 : e + 1] = False
    return out


def idle_mask_sliding_window(
    still: np.ndarray, window: int, threshold1: float, min_length: float, trim: bool = False
) -> np.ndarray:
    """Method 1 (Eq. 3.4): idle where more than ``threshold1 * window`` frames of the window
    centred on the frame are still; merged idle runs shorter than ``min_length`` (sigma) frames
    are dropped. ``trim``: idle runs end on still frames (:func:`trim_to_still`).
    """
    mask = _window_sum(still.astype(float), window) > threshold1 * window
    if trim:
        mask = trim_to_still(mask, still)
    starts, ends = _runs(mask)
    for s, e in zip(starts, ends):
        if mask[s] and e - s + 1 < min_length:
            mask[s : e + 1] = False
    return mask


def idle_mask_neighbourhood(still: np.ndarray, min_length: int, threshold2: float, trim: bool = False) -> np.ndarray:
    """Method 2 (Eq. 3.5): a frame is idle when some neighbourhood of ``min_length`` frames
    containing it has a non-idle fraction ``1 - r_idle`` of at most ``threshold2``.

    "Expand its neighbours" is read as: any window of ``L_idle_min`` frames through the frame
    may qualify, so idle runs are at least ``L_idle_min`` long and tolerate isolated noise.
    """
    n = still.size
    if n < min_length:
        return np.zeros(n, dtype=bool)
    c = np.concatenate(([0.0], np.cumsum(~still, dtype=float)))
    ok = (c[min_length:] - c[:-min_length]) <= threshold2 * min_length + 1e-9
    # frame i is covered by the windows starting at i-L+1 .. i
    cover = np.concatenate(([0], np.cumsum(ok)))
    starts_lo = np.clip(np.arange(n) - min_length + 1, 0, ok.size)
    starts_hi = np.clip(np.arange(n) + 1, 0, ok.size)
    mask = (cover[starts_hi] - cover[starts_lo]) > 0
    return trim_to_still(mask, still) if trim else mask


def small_amplitude_to_idle(labels: np.ndarray, x: np.ndarray, threshold: float) -> np.ndarray:
    """Method 3 (§3.3.3): kinetic runs whose every channel varies less than ``threshold``
    (max - min over the run, raw counts) become idle. Returns a new label array.
    """
    starts, ends = _runs(labels)
    if starts.size == 0:
        return labels.copy()
    spread = np.maximum.reduceat(x, starts, axis=0) - np.minimum.reduceat(x, starts, axis=0)
    to_idle = np.all(spread < threshold, axis=1)
    return np.where(np.repeat(to_idle, ends - starts + 1), np.int8(IDLE), labels).astype(labels.dtype)


def still_frames(x: np.ndarray, tolerance: float, window: int = 1) -> np.ndarray:
    """Frames at which every channel is still: its values over frames ``i - window .. i``
    span at most ``tolerance`` raw counts (frame 0 compares with itself only).

    With ``window = 1`` this is ``|v_i^k| <= tolerance`` for every k, the thesis's ``v = 0``
    at ``tolerance = 0`` (Eq. 3.4's condition).

    Args:
        x: signed channel values, frames x channels (raw counts).
        tolerance: largest span that counts as still, counts.
        window: frames looked back, >= 1.
    """
    if window == 1:
        v = np.abs(np.diff(x, axis=0))
        return np.concatenate(([True], np.all(v <= tolerance, axis=1)))
    # running max and min over the trailing window i - window .. i (O(n) whatever the
    # window); "nearest" padding repeats frame 0, so frame 0 compares with itself only
    # outputs laid out as the input (channel by channel when x is a transposed view), so
    # that the filters write along memory
    hi = maximum_filter1d(x, window + 1, axis=0, mode="nearest", origin=window // 2, output=_like(x))
    lo = minimum_filter1d(x, window + 1, axis=0, mode="nearest", origin=window // 2, output=_like(x))
    hi -= lo
    return np.all(hi <= tolerance, axis=1)


def _like(x: np.ndarray) -> np.ndarray:
    """An empty float array of ``x``'s shape, channel-major when ``x`` is."""
    return np.empty(x.shape[::-1]).T if x.ndim == 2 and x.flags.f_contiguous else np.empty(x.shape)
