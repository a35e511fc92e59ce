"""Figures of merit of an action gist and a segmentation against ground truth.

The definitions are those of the accuracy report (``benchmarks/gist_accuracy.py``):

* frame agreement: exact per-frame label match, averaged over fingers and demonstrations;
  also with a tolerance of ``tolerance_frames`` frames either side of each true label change;
* segmentation: a true cycle start is *missed* when no found boundary lies within
  ``window_s`` of it, a found boundary *exceeds* when no true start lies within ``window_s``
  of it, and the boundary error of a true start is the distance to the nearest found boundary.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gist.action import FINGERS, ActionGist


def frame_agreement(
    gist: ActionGist, truth: Mapping[str, np.ndarray], tolerance_frames: int = 2
) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame match (exact, and within the tolerance of a true change), all fingers stacked.

    Returns:
        ``(exact, tolerant)``: boolean arrays of ``5 * n_frames`` (fingers in ``FINGERS`` order
        that both have).
    """
    exact, tol = [], []
    for f in FINGERS:
        if f not in truth or f not in gist.motions:
            continue
        lab, gt = gist.frame_labels(f), np.asarray(truth[f])
        ok = lab == gt
        near = np.zeros_like(ok)
        for b in (np.flatnonzero(gt[1:] != gt[:-1]) + 1).tolist():
            near[max(0, b - tolerance_frames) : b + tolerance_frames] = True
        exact.append(ok)
        tol.append(ok | near)
    return np.concatenate(exact), np.concatenate(tol)


@dataclass(frozen=True)
class BoundaryScore:
    """Segmentation figures of one recording.

    Attributes:
        cycles: true cycle starts.
        miss: true starts with no found boundary within the window.
        exceed: found boundaries with no true start within the window.
        errors_s: per true start, the distance to the nearest found boundary, s.
    """

    cycles: int
    miss: int
    exceed: int
    errors_s: tuple[float, ...]


def boundary_score(found_s: Sequence[float], true_s: Sequence[float], window_s: float = 0.4) -> BoundaryScore:
    """Miss, exceed and boundary errors (see the module docstring)."""
    found = np.asarray(found_s, dtype=float)
    true = np.asarray(true_s, dtype=float)
    if found.size == 0:
        return BoundaryScore(true.size, true.size, 0, tuple([float("inf")] * true.size))
    if true.size == 0:
        return BoundaryScore(0, 0, found.size, ())
    dist = np.abs(found[:, None] - true[None, :])
    errors = dist.min(axis=0)
    return BoundaryScore(
        int(true.size),
        int((errors > window_s).sum()),
        int((dist.min(axis=1) > window_s).sum()),
        tuple(float(e) for e in errors),
    )
