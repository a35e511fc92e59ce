"""Checking a trial against a state-action gist, stage by stage (Eq. 6.3, 6.4)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gist.state.criteria import (
    CriterionResult,
)
from gist.state.samples import StateSamples
from gist.state.script import StateActionGist


@dataclass(frozen=True)
class StageResult:
    """How one stage of a trial went.

    Attributes:
        index: the stage's index in the script.
        passed: every criterion holds (and the stage was complete).
        fraction: share of the stage's samples meeting all criteria (``S_a`` of Eq. 6.3).
        n_samples: samples in the stage.
        criteria: each criterion's result.
        start: index of the stage's first sample.
        stop: one past its last sample.
        complete: the trial reached the stage's checking moment (False for a trial that stopped
            inside it).
    """

    index: int
    passed: bool
    fraction: float
    n_samples: int
    criteria: tuple[CriterionResult, ...]
    start: int
    stop: int
    complete: bool = True

    @property
    def closeness(self) -> float:
        """Mean over criteria and samples of :attr:`CriterionResult.closeness`, in [0, 1]: how
        near the stage came to meeting every criterion everywhere (1.0 without criteria).

        Not part of Eq. 6.3; an optimiser may read it to tell apart trials of the same ``S_t``.
        """
        near = [r.closeness for r in self.criteria if r.closeness.size]
        return float(np.mean(np.concatenate(near))) if near else 1.0


@dataclass(frozen=True)
class TrialCheck:
    """A trial checked against a state-action gist.

    Attributes:
        stages: results of the stages checked, in order (up to the first failure when the
            check stops there).
        n_stages: stages in the script.
    """

    stages: tuple[StageResult, ...]
    n_stages: int

    @property
    def first_failed_stage(self) -> int | None:
        """Index of the first stage that failed (or was not completed), None if all passed."""
        for r in self.stages:
            if not r.passed:
                return r.index
        return None if len(self.stages) == self.n_stages else len(self.stages)

    @property
    def passed(self) -> bool:
        """Every stage of the script passed."""
        return self.first_failed_stage is None

    @property
    def n_passed(self) -> int:
        """Stages passed before the first failure."""
        failed = self.first_failed_stage
        return self.n_stages if failed is None else failed

    @property
    def achievement(self) -> float:
        """``S_a`` (Eq. 6.3): the fraction of the first failed stage; 1.0 when all passed.

        A stage the trial never reached scores 0.
        """
        failed = self.first_failed_stage
        if failed is None:
            return 1.0
        return self.stages[failed].fraction if failed < len(self.stages) else 0.0

    def score(self, stage_parameters: Sequence[int]) -> float:
        """``S_t = S_a + S_b`` (Eq. 6.4); ``S_b`` sums the parameters of the stages passed.

        Args:
            stage_parameters: the number of control parameters each stage activates.

        Raises:
            ValueError: not one count per stage.
        """
        if len(stage_parameters) != self.n_stages:
            raise ValueError(f"stage_parameters: {len(stage_parameters)} counts for {self.n_stages} stages")
        return float(sum(stage_parameters[: self.n_passed])) + self.achievement


def stage_bounds(ends: np.ndarray, progress: np.ndarray) -> list[tuple[int, int]]:
    """Sample index range ``(start, stop)`` of each stage: ``end[k-1] < progress <= end[k]``.

    The first stage also owns samples at progress 0.
    """
    tol = 1e-9
    stops = np.searchsorted(progress, np.asarray(ends) + tol, side="right")
    starts = np.concatenate(([0], stops[:-1]))
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def check_stage(
    gist: StateActionGist,
    index: int,
    samples: StateSamples,
    lo: int,
    hi: int,
    complete: bool = True,
) -> StageResult:
    """Check stage ``index`` of ``gist`` on samples ``lo..hi-1`` of ``samples``.

    Raises:
        KeyError: a criterion's signal is missing.
        ValueError: a signal does not suit its criterion.
    """
    results = tuple(c.evaluate(samples, lo, hi) for c in gist.stages[index].criteria)
    if results:
        all_ok = np.logical_and.reduce([r.satisfied for r in results])
        fraction = float(all_ok.mean()) if all_ok.size else 1.0
    else:
        fraction = 1.0
    passed = complete and all(r.passed for r in results)
    return StageResult(index, passed, fraction, hi - lo, results, lo, hi, complete)


class StageChecker:
    """Check a trial stage by stage while it runs, so it can stop at the first failed stage.

    Feed it the samples seen so far (growing); each stage is checked once its checking moment
    has been reached, on exactly the samples :func:`check_trial` would use::

        checker = StageChecker(task)
        for each frame:
            checker.update(samples_so_far)
            if checker.failed: stop the trial
        result = checker.result()

    Args:
        gist: the script.
        stop_at_failure: stop checking after the first failed stage (the thesis stops the trial
            there); False checks every stage, for diagnosis.
    """

    def __init__(self, gist: StateActionGist, stop_at_failure: bool = True) -> None:
        self.gist = gist
        self.stop_at_failure = stop_at_failure
        self._results: list[StageResult] = []
        self._last: StateSamples | None = None

    @property
    def failed(self) -> bool:
        """A checked stage failed."""
        return any(not r.passed for r in self._results)

    @property
    def done(self) -> bool:
        """Nothing more to check: every stage checked, or stopped at a failure."""
        return len(self._results) == len(self.gist.stages) or (self.stop_at_failure and self.failed)

    def update(self, samples: StateSamples) -> list[StageResult]:
        """Check the stages whose checking moment ``samples`` has reached; return their results.

        Raises:
            ValueError: a reached stage has no samples (too few frames for the script).
        """
        self._last = samples
        new = []
        reached = float(samples.progress[-1]) if len(samples) else 0.0
        bounds = stage_bounds(self.gist.ends, samples.progress)
        while not self.done:
            k = len(self._results)
            stage = self.gist.stages[k]
            if reached < stage.end - 1e-9:
                break
            lo, hi = bounds[k]
            if hi <= lo:
                prev = self.gist.stages[k - 1].end if k else 0.0
                raise ValueError(f"stages[{k}] ({prev:g}, {stage.end:g}] holds no sample; the trial needs more frames")
            result = check_stage(self.gist, k, samples, lo, hi)
            self._results.append(result)
            new.append(result)
        return new

    def result(self) -> TrialCheck:
        """The check so far.

        A stage the samples entered but did not complete is scored on the samples it got
        (``complete`` False).
        """
        results = list(self._results)
        if not self.done and self._last is not None and len(self._last):
            k = len(results)
            lo, hi = stage_bounds(self.gist.ends, self._last.progress)[k]
            if hi > lo:
                results.append(check_stage(self.gist, k, self._last, lo, hi, complete=False))
        return TrialCheck(tuple(results), len(self.gist.stages))


def check_trial(gist: StateActionGist, samples: StateSamples, stop_at_failure: bool = True) -> TrialCheck:
    """Check a whole (possibly early-stopped) trial against a state-action gist.

    Args:
        gist: the script (a task file, or an extracted gist).
        samples: the trial's signals with progress; see :func:`handio.recording.trials.trial_samples`
            for a :class:`~handio.controller.TrialRecord`.
        stop_at_failure: stop at the first failed stage, as the trial does.

    Raises:
        KeyError: a criterion's signal is missing from ``samples``.
        ValueError: a reached stage holds no sample, or a signal does not suit its criterion.
    """
    checker = StageChecker(gist, stop_at_failure)
    checker.update(samples)
    return checker.result()
