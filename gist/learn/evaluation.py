"""Trial scores of the thesis's two evaluation functions (§6.3.2, Eq. 6.3-6.4).

The incremental evaluation (3* of Alg. 5 and 7) checks a trial stage by stage: the basic score
``S_b`` counts the parameters of the stages passed, the achievement score ``S_a`` is the
fraction of samples of the first failed stage at which the state meets the criteria (Eq. 6.3),
and ``S_t = S_a + S_b`` (Eq. 6.4), at most ``d_m + 1``. When every stage passes, ``S_a`` is the
last stage's fraction (a stage may pass while some of its samples miss, so the maximum is
reached only by a trial that meets every criterion at every sample).

The single-checkpoint evaluation scores how long the object stays in the hand.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Score:
    """The score of one trial.

    Attributes:
        total: ``S_t`` (Eq. 6.4).
        achievement: ``S_a`` (Eq. 6.3), in [0, 1].
        basic: ``S_b``, parameters of the stages passed.
        passed: stages passed before the first failure.
        n_stages: stages of the task.
        frames: frames the trial streamed (fewer than planned when it stopped early).
        closeness: how near the stage that gives ``S_a`` came to meeting its criteria at every
            sample (:attr:`gist.state.StageResult.closeness`), in [0, 1]; not part of ``S_t``.
    """

    total: float
    achievement: float
    basic: int
    passed: int
    n_stages: int
    frames: int = 0
    closeness: float = 0.0

    @property
    def all_passed(self) -> bool:
        """Every stage passed."""
        return self.passed == self.n_stages


def staged_score(
    passed: Sequence[bool],
    fractions: Sequence[float],
    stage_dims: Sequence[int],
    frames: int = 0,
    closeness: Sequence[float] | None = None,
) -> Score:
    """``S_t``, ``S_a`` and ``S_b`` from the stage results of a trial (Eq. 6.3-6.4).

    Args:
        passed: per stage checked so far, whether it passed (the list may end at the first
            failure; stages after it count as not passed).
        fractions: per checked stage, the share of its samples meeting its criteria.
        stage_dims: parameters per stage (dummies included), one per stage of the task.
        frames: frames the trial streamed, recorded in the score.
        closeness: per checked stage, its closeness (None: the fractions).

    Raises:
        ValueError: lengths disagree or a fraction is outside [0, 1].
    """
    closeness = fractions if closeness is None else closeness
    if len(passed) != len(fractions) or len(closeness) != len(fractions) or len(passed) > len(stage_dims):
        raise ValueError(
            f"passed/fractions/closeness: {len(passed)}, {len(fractions)} and {len(closeness)} results "
            f"for {len(stage_dims)} stages"
        )
    for k, f in enumerate(fractions):
        if not 0.0 <= f <= 1.0:
            raise ValueError(f"fractions[{k}]: {f!r} is outside [0, 1]")
    n_passed = 0
    while n_passed < len(passed) and passed[n_passed]:
        n_passed += 1
    if n_passed == len(stage_dims):
        achievement, near = float(fractions[-1]), float(closeness[-1])
    elif n_passed < len(fractions):
        achievement, near = float(fractions[n_passed]), float(closeness[n_passed])
    else:  # the trial ended before the failing stage was sampled
        achievement = near = 0.0
    basic = int(sum(stage_dims[:n_passed]))
    return Score(basic + achievement, achievement, basic, n_passed, len(stage_dims), frames, near)


TIE_WEIGHT = 1e-7
"""The closeness's weight in :func:`ranking_value`: below the smallest difference of two ``S_t``
of a trial of up to 3,000 frames (``1 / N_frame**2``, where a stage without parameters follows
the failed one; ``1 / N_frame`` otherwise)."""


def ranking_value(s: Score, tie_break: bool = False) -> float:
    """The number an optimiser ranks trials by: ``S_t``, plus with ``tie_break`` the closeness
    times :data:`TIE_WEIGHT`, which orders trials of the same ``S_t`` and no others.

    Eq. 6.3's samples are binary, so many trials share an ``S_t``: two that keep ahead of a
    rotation's pace and turn the rod 87 and 80 of the 90 degrees due by the checkpoint both miss
    only the last sample, and a search has no slope to follow across that plateau. The
    closeness gives it one without changing ``S_t``.
    """
    return s.total + TIE_WEIGHT * s.closeness if tie_break else s.total


def better(a: Score, b: Score | None, tie_break: bool = False) -> bool:
    """``a`` ranks above ``b`` (None: not scored yet) by :func:`ranking_value`."""
    return b is None or ranking_value(a, tie_break) > ranking_value(b, tie_break)


def active_mask(stage: np.ndarray, searchable: np.ndarray, passed: int, incremental: bool) -> np.ndarray:
    """The dimensions an optimiser may change (2* of Alg. 5 and 7, Fig. 6.9).

    Args:
        stage: per dimension, its stage (0-based).
        searchable: per dimension, False for dummies and fixed joints.
        passed: stages passed by the solution whose neighbourhood is searched.
        incremental: False for the conventional algorithms: every searchable dimension.
    """
    if not incremental:
        return searchable.copy()
    return searchable & (stage <= passed)


def single_checkpoint_score(held: Sequence[bool]) -> float:
    """The thesis's other evaluation: how long the object stays in the hand, in [0, 1].

    Args:
        held: per frame of the trial, whether the object was still held.

    Returns:
        The fraction of the trial before the object was first lost (1: held to the end).
    """
    h = np.asarray(held, dtype=bool)
    if h.size == 0:
        return 0.0
    lost = np.flatnonzero(~h)
    return float((lost[0] if lost.size else h.size) / h.size)
