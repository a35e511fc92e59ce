"""From sensor data to the signals meta criteria read (thesis §4.3.2): pure conversions.

* 6-DOF trackers (Polhemus-like): distances and axis differences between two sensors
  (Fig. 4.9), and the accumulated rotation of a track by Eq. 4.3 (Fig. 4.11b);
* a simulator's object orientation: rotation about the object's own axis and its tilt;
* tactile arrays (TekScan-like): fingertip contact by the thesis's chain, sum of the fingertip
  cells, median filter, neighbour interpolation, threshold, down-sampling to the glove rate
  (Fig. 4.14-4.15).

Camera tracks (CAMShift) are in :mod:`gist.camera`, which needs OpenCV.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike
from scipy.ndimage import gaussian_filter1d

# ---------------------------------------------------------------------------------------------
# Trackers


def distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distance between two position tracks, (N,) in their unit."""
    return np.linalg.norm(np.asarray(b, dtype=float) - np.asarray(a, dtype=float), axis=1)


def _plane(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A right-handed basis (u, v) of the plane perpendicular to ``axis`` (u x v = axis)."""
    n = np.asarray(axis, dtype=float)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, n)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def rotation_increments(track: np.ndarray, min_step: float = 0.0) -> np.ndarray:
    """Eq. 4.3: the turning angle of a 2-D track between consecutive position variations, rad.

    ``theta = atan2(dx_i dy_{i+1} - dy_i dx_{i+1}, dx_i dx_{i+1} + dy_i dy_{i+1})``, positive
    anticlockwise. For a point on a turning object (a tracker on the bottle's side) the track's
    direction turns as the object does.

    Interpretation: a still tracker's noise gives variations of random direction, and Eq. 4.3
    turns them into large random angles. Only variations of at least ``min_step`` count: the
    track is followed from point to point, and a point closer than ``min_step`` to the last
    kept one is skipped. ``min_step`` 0 is Eq. 4.3 on every sample.

    Args:
        track: positions (N, 2).
        min_step: smallest variation, in the track's unit.

    Returns:
        (N,) increments: sample ``j`` holds the turn completed on reaching it (0 elsewhere).
    """
    p = np.asarray(track, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"track: expected shape (N, 2), got {p.shape}")
    kept = [0]
    for j in range(1, len(p)):
        if np.linalg.norm(p[j] - p[kept[-1]]) >= max(min_step, 1e-15):
            kept.append(j)
    out = np.zeros(len(p))
    if len(kept) < 3:
        return out
    d = np.diff(p[kept], axis=0)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    dot = d[:-1, 0] * d[1:, 0] + d[:-1, 1] * d[1:, 1]
    out[np.asarray(kept[2:])] = np.arctan2(cross, dot)
    return out


def accumulated_rotation(
    positions: np.ndarray,
    axis: np.ndarray | None = None,
    min_step: float = 0.0,
    smooth_sigma: float = 0.0,
) -> np.ndarray:
    """Accumulated Eq. 4.3 rotation of a track about an axis (Fig. 4.11b), rad, from 0.

    Args:
        positions: (N, 2) in the plane, or (N, 3), projected onto the plane perpendicular to
            ``axis``.
        axis: the rotation axis for 3-D positions (default z); anticlockwise about it (right-hand
            rule) is positive, clockwise negative.
        min_step: see :func:`rotation_increments`.
        smooth_sigma: Gaussian smoothing of the track, samples, before Eq. 4.3 (0: none). With
            noise of standard deviation s, a ``min_step`` of about 5 s after smoothing by 2
            samples keeps the noise's random turns out of the sum.
    """
    p = np.asarray(positions, dtype=float)
    if smooth_sigma > 0:
        p = gaussian_filter1d(p, smooth_sigma, axis=0, mode="nearest")
    if p.ndim == 2 and p.shape[1] == 3:
        u, v = _plane(np.array([0.0, 0.0, 1.0]) if axis is None else axis)
        p = np.stack([p @ u, p @ v], axis=1)
    return np.cumsum(rotation_increments(p, min_step))


# ---------------------------------------------------------------------------------------------
# Orientations (simulator quaternions, w x y z)


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def _conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector(s) ``v`` by unit quaternion(s) ``q`` (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    vq = np.concatenate([np.zeros(q.shape[:-1] + (1,)), np.broadcast_to(v, q.shape[:-1] + (3,))], axis=-1)
    return _qmul(_qmul(q, vq), _conj(q))[..., 1:]


def twist_rotation(quaternions: np.ndarray, axis: ArrayLike = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Accumulated rotation of a body about its own ``axis`` (body frame), rad, from 0.

    Each step's relative rotation ``q_{i-1}^-1 q_i`` is split into a twist about the axis and a
    swing; the twists add up, anticlockwise about the axis positive. The simulator's exact
    counterpart of Eq. 4.3 on a tracker fixed to the object.

    Args:
        quaternions: (N, 4), w x y z.
        axis: the body axis (a cylinder's is its z).
    """
    q = np.asarray(quaternions, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    rel = _qmul(_conj(q[:-1]), q[1:])
    twist = 2.0 * np.arctan2(rel[:, 1:] @ a, rel[:, 0])
    twist = (twist + np.pi) % (2 * np.pi) - np.pi  # q and -q are the same rotation
    return np.concatenate(([0.0], np.cumsum(twist)))


def tilt(quaternions: np.ndarray, axis: ArrayLike = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Angle between the body's ``axis`` now and at the first sample, rad, (N,)."""
    world = rotate(np.asarray(quaternions, dtype=float), np.asarray(axis, dtype=float))
    world /= np.linalg.norm(world, axis=1, keepdims=True)
    return np.arccos(np.clip(world @ world[0], -1.0, 1.0))


# ---------------------------------------------------------------------------------------------
# Tactile arrays


@dataclass(frozen=True)
class TactileFilter:
    """The thesis's fingertip contact chain for a tactile array (§4.3.2), with its settings.

    Attributes:
        median_width: median filter window, samples at the array's rate (odd; 25 = 50 ms at
            500 Hz, shorter than a touch, longer than an electrical spike).
        threshold: contact when the filtered fingertip sum exceeds this, the array's raw units
            (cell bytes summed).
        min_fraction: a glove frame is "contact" when at least this share of the array's
            samples in it are.
    """

    median_width: int = 25
    threshold: float = 60.0
    min_fraction: float = 0.5

    def __post_init__(self) -> None:
        if self.median_width < 1 or self.median_width % 2 == 0:
            raise ValueError(f"TactileFilter.median_width: {self.median_width!r} must be odd and positive")
        if not 0 < self.min_fraction <= 1:
            raise ValueError(f"TactileFilter.min_fraction: {self.min_fraction!r} must be in (0, 1]")
        if not np.isfinite(self.threshold):
            raise ValueError(f"TactileFilter.threshold: {self.threshold!r} must be finite")


def fingertip_sum(frames: np.ndarray, cells: np.ndarray | None = None) -> np.ndarray:
    """Sum of a fingertip's cells per frame (Fig. 4.14); a lost frame (NaN) stays NaN.

    Args:
        frames: (N, ...) cell values of one fingertip array (or of a whole hand with ``cells``).
        cells: boolean mask over a frame's cells selecting the fingertip (default all).
    """
    f = np.asarray(frames, dtype=float).reshape(len(frames), -1)
    if cells is not None:
        f = f[:, np.asarray(cells, dtype=bool).reshape(-1)]
    lost = np.isnan(f).all(axis=1)
    out = np.nansum(f, axis=1)
    out[lost] = np.nan
    return out


def median_filter(x: np.ndarray, width: int) -> np.ndarray:
    """Sliding median of ``width`` samples that ignores NaN (a window of only NaN stays NaN)."""
    if width <= 1:
        return np.asarray(x, dtype=float).copy()
    pad = width // 2
    padded = np.pad(np.asarray(x, dtype=float), pad, mode="edge")
    windows = sliding_window_view(padded, width)
    out = np.full(len(x), np.nan)
    ok = ~np.isnan(windows).all(axis=1)
    out[ok] = np.nanmedian(windows[ok], axis=1)
    return out


def interpolate_gaps(x: np.ndarray) -> np.ndarray:
    """Neighbour interpolation: each NaN sample from its nearest valid neighbours (linear).

    Raises:
        ValueError: no valid sample at all.
    """
    x = np.asarray(x, dtype=float)
    ok = ~np.isnan(x)
    if not ok.any():
        raise ValueError("interpolate_gaps: every sample is missing")
    idx = np.arange(len(x))
    return np.interp(idx, idx[ok], x[ok])


def downsample_binary(
    times: np.ndarray, values: np.ndarray, new_times: np.ndarray, min_fraction: float = 0.5
) -> np.ndarray:
    """Down-sample a boolean stream by the majority of the old samples nearest to each new one.

    A new sample is True when at least ``min_fraction`` of the old samples in its bin (between
    the midpoints to its neighbours) are.

    A new sample whose bin holds no old sample takes the nearest old one.
    """
    t, v, nt = np.asarray(times, float), np.asarray(values, bool), np.asarray(new_times, float)
    edges = np.concatenate(([-np.inf], (nt[1:] + nt[:-1]) / 2, [np.inf]))
    bins = np.searchsorted(edges, t, side="right") - 1
    counts = np.bincount(bins, minlength=len(nt))
    hits = np.bincount(bins, weights=v.astype(float), minlength=len(nt))
    out = np.empty(len(nt), dtype=bool)
    full = counts > 0
    out[full] = hits[full] >= min_fraction * counts[full]
    if (~full).any():
        nearest = np.clip(np.searchsorted(t, nt[~full]), 0, len(t) - 1)
        out[~full] = v[nearest]
    return out


def tactile_contact(
    times: np.ndarray,
    frames: np.ndarray,
    glove_times: np.ndarray,
    cells: np.ndarray | None = None,
    settings: TactileFilter | None = None,
) -> np.ndarray:
    """Fingertip contact at the glove's frames from a tactile array (Fig. 4.14 -> Fig. 4.15).

    Sum the fingertip cells, median filter (electrical spikes), neighbour interpolation (frames
    the logger lost, NaN), threshold to contact, down-sample to the glove's frames.

    Args:
        times: the array's sample times, s (500 Hz for TekScan).
        frames: (N, ...) cell values of the fingertip (raw bytes), NaN for a lost frame.
        glove_times: the glove's frame times, s (25 Hz in the thesis).
        cells: the fingertip's cells within a frame (default all).
        settings: the chain's settings.

    Returns:
        (len(glove_times),) bool.
    """
    s = settings or TactileFilter()
    t = np.asarray(times, dtype=float)
    f = np.asarray(frames, dtype=float)
    if t.ndim != 1 or len(t) == 0 or len(f) != len(t):
        raise ValueError(f"tactile: {len(f)} frames for {t.size} times (need one frame per time, >= 1)")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("tactile: times must be finite and strictly increasing")
    if np.any(np.isinf(f)):
        raise ValueError("tactile: a cell value is infinite (NaN marks a lost frame)")
    total = interpolate_gaps(median_filter(fingertip_sum(frames, cells), s.median_width))
    return downsample_binary(times, total > s.threshold, glove_times, s.min_fraction)
