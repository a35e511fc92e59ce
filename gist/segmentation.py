"""Periodic segmentation of an action gist (thesis §5.3-5.5, Algorithm 1 and 2, Tab. 5.1-5.2).

* :func:`segment_periodic` (Algorithm 1): every (finger, label) with at least two motions is a
  candidate; cutting at its motions' starts gives segments (Definition 1); the candidate whose
  segments, taken as demonstrations, give the largest Frobenius norm of the occurrence
  histogram (Eq. 5.4, Theorem 1) wins.
* :func:`tactile_segmentations` and :func:`fuse_with_tactile` (Algorithm 2).
* :func:`evaluate_segmentation`: Repeat / Miss / Exceed and boundary time errors.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gist.action import FINGERS, IDLE, ActionGist, MetaMotion
from gist.popularity import KernelNorm, Position, occurrence_histogram


@dataclass(frozen=True)
class Candidate:
    """One Algorithm 1 candidate: cut at the starts of (finger, label); its ``||H||_F``."""

    finger: str
    label: int
    boundaries: tuple[int, ...]
    norm: float


@dataclass(frozen=True)
class Segmentation:
    """Result of Algorithm 1: the winner's boundaries (start frames), and all candidates ranked."""

    boundaries: tuple[int, ...]
    finger: str
    label: int
    candidates: tuple[Candidate, ...]


def segment_periodic(
    gist: ActionGist,
    resolution: int = 100,
    include_idle: bool = False,
    kernel: KernelNorm = "peak",
    position: Position = "begin",
    min_segments: int = 2,
) -> Segmentation:
    """Algorithm 1: segment a periodic demonstration by maximising ``||H||_F`` (Eq. 5.4).

    Segment s of a candidate holds every finger's meta motions that *start* in
    ``[P^s, P^{s+1} - 1]`` (the last to the end; motions before ``P^1`` belong to no segment).

    Args:
        gist: the action gist of the whole recording.
        resolution: histogram cells.
        include_idle: let idle motions be candidates and count in H. Off by default: pauses
            between cycles vary in length and split into noise-driven pieces.
        kernel: normalisation of the histogram Gaussian: ``peak`` (Eq. 5.2, the
            default) or ``unit``. With unit-norm kernels ``||H||_F^2`` is the number of
            motions plus twice the summed similarity of same-finger, same-label motion pairs
            at similar positions, a literal reading of Definition 2; on the synthetic periodic
            set it did no better than ``peak`` (benchmarks/gist_accuracy.py), so the guide's
            reading stays the default.
        position: where a motion sits on its finger's axis; ``begin`` (the thesis's literal
            tau_pos) is the default here, because a segment is defined by its head motion
            (Definition 1); on the synthetic periodic set it gave fewer misses than ``centre``.
        min_segments: candidates with fewer starts are skipped.

    Raises:
        ValueError: no candidate has ``min_segments`` starts.
    """
    seq = gist.sequence(include_idle)
    starts = np.array([m.start for m in seq])
    candidates = []
    for finger in FINGERS:
        for label in range(1, 10):
            if label == IDLE and not include_idle:
                continue
            cuts = [m.start for m in gist.motions.get(finger, ()) if m.label == label]
            if len(cuts) < min_segments:
                continue
            segment_of = np.searchsorted(np.array(cuts), starts, side="right") - 1
            segments: list[list[MetaMotion]] = [[] for _ in cuts]
            for m, s in zip(seq, segment_of):
                if s >= 0:
                    segments[s].append(m)
            h = occurrence_histogram(segments, resolution, include_idle, kernel, position)
            candidates.append(Candidate(finger, label, tuple(cuts), float(np.linalg.norm(h))))
    if not candidates:
        raise ValueError(f"no (finger, label) occurs {min_segments} times or more: nothing to segment")
    candidates.sort(key=lambda c: -c.norm)
    best = candidates[0]
    return Segmentation(best.boundaries, best.finger, best.label, tuple(candidates))


@dataclass(frozen=True)
class TactileSolution:
    """A tactile segmentation: cut at one finger's contact onsets (or offsets)."""

    finger: str
    kind: str  # "onset" or "offset"
    boundaries: tuple[int, ...]


def tactile_segmentations(contact: Mapping[str, np.ndarray], min_run: int = 2) -> list[TactileSolution]:
    """Tactile segmentation solutions from per-finger binary contact (Fig. 5.8).

    The contact stream is first cleaned: runs shorter than ``min_run`` frames (sensor
    flicker) are absorbed into their neighbours. Each finger gives two solutions, cut at its
    contact onsets and at its offsets.
    """
    out = []
    for finger, c in contact.items():
        state = np.asarray(c, dtype=bool).copy()
        change = np.flatnonzero(state[1:] != state[:-1]) + 1
        edges = np.concatenate(([0], change, [state.size]))
        for a, b in zip(edges[:-1], edges[1:]):
            if b - a < min_run and a > 0:
                state[a:b] = state[a - 1]
        d = np.diff(state.astype(int))
        out.append(TactileSolution(finger, "onset", tuple((np.flatnonzero(d == 1) + 1).tolist())))
        out.append(TactileSolution(finger, "offset", tuple((np.flatnonzero(d == -1) + 1).tolist())))
    return [s for s in out if s.boundaries]


@dataclass(frozen=True)
class Fusion:
    """Result of Algorithm 2."""

    boundaries: tuple[int, ...]
    glove: Candidate
    tactile: TactileSolution | None
    distance: float


def fuse_with_tactile(
    ranked: Sequence[Candidate],
    tactile: Sequence[TactileSolution],
    count_tolerance: int = 1,
) -> Fusion:
    """Algorithm 2: move the glove boundaries onto the closest fitting tactile solution.

    Walk the glove candidates from the best; for the first that has tactile solutions with a
    similar number of segments (``|n_glove - n_tactile| <= count_tolerance``), pick the
    tactile solution with the least summed distance between each glove boundary and its
    nearest tactile boundary, and move every glove boundary onto that nearest one. Without any
    fitting tactile solution the best glove candidate is returned unchanged.
    """
    if not ranked:
        raise ValueError("ranked: no glove segmentation candidates")
    for cand in ranked:
        z = np.asarray(cand.boundaries)
        best: tuple[float, TactileSolution, np.ndarray] | None = None
        for sol in tactile:
            t = np.asarray(sol.boundaries)
            if abs(len(t) - len(z)) > count_tolerance:
                continue
            nearest = t[np.argmin(np.abs(z[:, None] - t[None, :]), axis=1)]
            dist = float(np.abs(nearest - z).sum())
            if best is None or dist < best[0]:
                best = (dist, sol, nearest)
        if best is not None:
            return Fusion(tuple(np.unique(best[2]).tolist()), cand, best[1], best[0])
    return Fusion(ranked[0].boundaries, ranked[0], None, float("inf"))


@dataclass(frozen=True)
class SegmentationScore:
    """Tab. 5.1 figures for one recording.

    Attributes:
        repeat: true cycles.
        miss: true boundaries with no found boundary within the tolerance.
        exceed: found boundaries with no true boundary within the tolerance.
        errors_s: absolute time error of each matched boundary pair, s.
    """

    repeat: int
    miss: int
    exceed: int
    errors_s: tuple[float, ...]


def evaluate_segmentation(
    found_s: Sequence[float] | np.ndarray, true_s: Sequence[float] | np.ndarray, tolerance_s: float | None = None
) -> SegmentationScore:
    """Compare found cycle starts with true ones (Tab. 5.1, Fig. 5.7).

    Pairs are matched one to one, closest first, when within ``tolerance_s``.

    Args:
        found_s: found boundary times, s.
        true_s: true cycle start times, s.
        tolerance_s: matching window, s; ``None``: half the shortest true cycle.
    """
    found = np.sort(np.asarray(found_s, dtype=float))
    true = np.sort(np.asarray(true_s, dtype=float))
    if tolerance_s is None:
        tolerance_s = 0.5 * float(np.min(np.diff(true))) if true.size > 1 else np.inf
    pairs = sorted(
        ((abs(f - t), i, j) for i, f in enumerate(found) for j, t in enumerate(true) if abs(f - t) <= tolerance_s)
    )
    used_f, used_t, errors = set(), set(), []
    for err, i, j in pairs:
        if i not in used_f and j not in used_t:
            used_f.add(i)
            used_t.add(j)
            errors.append(float(err))
    return SegmentationScore(true.size, true.size - len(used_t), found.size - len(used_f), tuple(errors))
