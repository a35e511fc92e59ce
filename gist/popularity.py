"""Popularity of action gists across demonstrations (thesis §5.1, Eq. 5.2-5.3).

A gist here is any sequence of (finger, label) meta motions, e.g. ``ActionGist.sequence()``.
Each finger's motions are scaled to equal sizes along a normalised axis of ``resolution``
cells (Fig. 5.1); the Meta Motion Occurrence Histogram ``H[a, r, l]`` adds a Gaussian at the
position where each motion begins; a gist's score is the best re-partition of each finger's
cells among its motions (Fig. 5.2), found by dynamic programming.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from gist.action import FINGERS, IDLE

KernelNorm = Literal["peak", "unit"]
"""``peak``: Gaussian of peak 1 (Eq. 5.2). ``unit``: unit L2 norm, so that
``||H||_F^2`` counts pairs of same-finger, same-label motions at similar positions with weight
in [0, 1] whatever the segment lengths (the reading of Theorem 1 used for segmentation)."""


class _Motion(Protocol):
    # read-only members: a frozen MetaMotion has them
    @property
    def finger(self) -> str: ...

    @property
    def label(self) -> int: ...


def _pairs(gist: Iterable[_Motion | tuple[str, int]], include_idle: bool) -> list[tuple[int, int]]:
    out = []
    for m in gist:
        finger, label = m if isinstance(m, tuple) else (m.finger, m.label)
        if not include_idle and label == IDLE:
            continue
        if finger not in FINGERS or not 1 <= label <= 9:
            raise ValueError(f"meta motion ({finger!r}, {label!r}): unknown finger or label")
        out.append((FINGERS.index(finger), int(label)))
    return out


Position = Literal["centre", "begin"]
"""Where a motion sits on its finger's normalised axis, which Fig. 5.1 cuts into equal parts:
``begin`` = ``index / count`` (Eq. 5.2), ``centre`` = ``(index + 0.5) / count``.
``centre`` is the default, a reading taken here: with ``begin`` every finger's first motion
sits on the edge of the axis and loses half of its kernel, so the score weighs motions by
their order, and a majority gist lost to a minority one in the tests; with ``centre`` every
motion is treated alike."""


def _positions(pairs: Sequence[tuple[int, int]], position: Position) -> np.ndarray:
    """tau_pos of each motion on its finger's axis (Fig. 5.1)."""
    pos = np.zeros(len(pairs))
    counts = np.bincount([r for r, _ in pairs], minlength=len(FINGERS)) if pairs else np.zeros(5)
    seen = np.zeros(len(FINGERS), dtype=int)
    for i, (r, _) in enumerate(pairs):
        pos[i] = seen[r] / counts[r]
        seen[r] += 1
    if position == "centre":
        pos += 0.5 / counts[[r for r, _ in pairs]]
    return pos


def occurrence_histogram(
    gists: Sequence[Iterable[_Motion | tuple[str, int]]],
    resolution: int = 100,
    include_idle: bool = True,
    kernel: KernelNorm = "peak",
    position: Position = "centre",
) -> np.ndarray:
    """Eq. 5.2: the Meta Motion Occurrence Histogram ``H[a, r, l]``, shape (A, 5, 9).

    Every motion of gist ``s`` adds ``G(tau_pos, a, sigma_s)`` to its finger's and label's
    cells, with ``sigma_s = 1 / len(m^s)`` and cells centred at ``(a + 0.5) / A``.

    Args:
        gists: the demonstration set, each a time-ordered sequence of meta motions (objects
            with ``finger`` and ``label``, or ``(finger, label)`` pairs).
        resolution: number of cells A.
        include_idle: count idle motions (label 9) too.
        kernel: the normalisation of ``G`` (see :data:`KernelNorm`).
        position: where a motion sits on its finger's axis (see :data:`Position`).
    """
    if resolution < 1:
        raise ValueError(f"resolution: must be >= 1, got {resolution!r}")
    h = np.zeros((resolution, len(FINGERS), 9))
    cells = (np.arange(resolution) + 0.5) / resolution
    for gist in gists:
        pairs = _pairs(gist, include_idle)
        if not pairs:
            continue
        sigma = 1.0 / len(pairs)
        g = np.exp(-((cells[None, :] - _positions(pairs, position)[:, None]) ** 2) / (2 * sigma**2))
        if kernel == "unit":
            g /= np.linalg.norm(g, axis=1, keepdims=True)
        idx = np.array([r * 9 + (lab - 1) for r, lab in pairs])
        flat = h.reshape(resolution, -1)
        np.add.at(flat.T, idx, g)
    return h


def popularity_score(
    gist: Iterable[_Motion | tuple[str, int]], histogram: np.ndarray, include_idle: bool = True
) -> float:
    """Eq. 5.3: the best sum of ``H`` over a re-partition of each finger's cells.

    Each finger's k motions keep their order and get contiguous, non-empty cell ranges that
    cover all A cells; motion i collects ``H[cells, finger, label_i]``. Solved per finger by
    dynamic programming over prefix sums in O(k A).

    Raises:
        ValueError: a finger has more motions than the histogram has cells.
    """
    a_cells = histogram.shape[0]
    pairs = _pairs(gist, include_idle)
    total = 0.0
    for r in range(len(FINGERS)):
        labels = [lab for rr, lab in pairs if rr == r]
        if not labels:
            continue
        k = len(labels)
        if k > a_cells:
            raise ValueError(
                f"finger {FINGERS[r]}: {k} motions but only {a_cells} histogram cells; raise the resolution"
            )
        prefix = np.concatenate((np.zeros((1, 9)), np.cumsum(histogram[:, r, :], axis=0)))
        # best[b] = best score with the first i motions covering cells [0, b)
        best = np.full(a_cells + 1, -np.inf)
        best[0] = 0.0
        for lab in labels:
            s = prefix[:, lab - 1]
            # new[b] = s[b] + max_{c < b} (best[c] - s[c])
            run = np.maximum.accumulate(best - s)
            new = np.full(a_cells + 1, -np.inf)
            new[1:] = s[1:] + run[:-1]
            best = new
        total += float(best[a_cells])
    return total


@dataclass(frozen=True)
class Ranked:
    """One demonstration of a ranking: its index in the input and its Eq. 5.3 score."""

    index: int
    score: float


def rank_gists(
    gists: Sequence[Sequence[_Motion | tuple[str, int]]],
    resolution: int = 100,
    include_idle: bool = False,
    kernel: KernelNorm = "peak",
    position: Position = "centre",
) -> list[Ranked]:
    """Rank a demonstration set by popularity (Tab. 5.3), most popular first.

    Idle motions are left out by default: the ladle ranking of Tab. 5.3 lists kinetic motions
    only, and how long a finger rests says little about how the task is done.
    """
    h = occurrence_histogram(gists, resolution, include_idle, kernel, position)
    scores = [popularity_score(g, h, include_idle) for g in gists]
    order = sorted(range(len(gists)), key=lambda i: (-scores[i], i))
    return [Ranked(i, scores[i]) for i in order]
