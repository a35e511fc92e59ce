"""Signal arithmetic shared by the criteria and by extraction: Eq. 4.2's accumulated variation and the
1-D Gaussian MRF direction labels of §3.3 (Fig. 4.10).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d

from gist.action import mrf_influence


def accumulated_variation(values: np.ndarray) -> np.ndarray:
    """Eq. 4.2's running sum ``sum_{i < j} |d_i - d_{i+1}|`` at each sample ``j`` (starts at 0).

    For a vector signal ``|.|`` is the Euclidean length of the step.
    """
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        steps = np.abs(np.diff(v))
    else:
        steps = np.linalg.norm(np.diff(v, axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(steps)))


def _smoothed(values: np.ndarray, sigma: float) -> np.ndarray:
    if sigma <= 0:
        return np.asarray(values, dtype=float)
    return gaussian_filter1d(np.asarray(values, dtype=float), sigma, axis=0, mode="nearest")


def direction_labels(values: np.ndarray, sigma: float = 5.0, eps: float = 0.0, truncate: float = 8.0) -> np.ndarray:
    """The 1-D Gaussian MRF of thesis §3.3 on a scalar signal (Fig. 4.10): 1 down, 2 up, 0 flat.

    The single similarity of sample ``i`` to pattern 1 is ``|v_i| + eps`` where
    ``v_i = x_i - x_{i-1} < 0`` (pattern 2: ``v_i > 0``), else 0 (Eq. 3.1 with one channel);
    the influence is the Gaussian-weighted sum of Eq. 3.2 (:func:`gist.action.mrf_influence`),
    and each sample takes the pattern of larger influence. A sample with no change within the
    kernel's reach is 0.

    Args:
        values: (N,) signal.
        sigma: Gaussian standard deviation, samples (the shortest pattern run).
        eps: Eq. 3.1's constant, in the signal's unit per sample. The glove's 0.05 counts would
            swamp a distance in metres, so the default 0 weights each sample by its change only.
        truncate: kernel cut-off in units of sigma.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"direction_labels needs a scalar signal, got shape {x.shape}")
    v = np.zeros_like(x)
    v[1:] = np.diff(x)
    weight = np.abs(v) + eps
    intensity = np.stack([np.where(v < 0, weight, 0.0), np.where(v > 0, weight, 0.0)], axis=1)
    p = mrf_influence(intensity, sigma, truncate)
    labels = (np.argmax(p, axis=1) + 1).astype(np.int8)
    labels[p.max(axis=1) <= 0.0] = 0
    return labels


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the runs of True in a boolean array."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    edges = np.flatnonzero(m[1:] != m[:-1])
    return list(zip(edges[0::2].tolist(), edges[1::2].tolist(), strict=True))
