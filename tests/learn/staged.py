"""A pure synthetic staged objective for optimiser tests (no simulator)."""

from __future__ import annotations

import numpy as np

from gist.learn import Score, SearchProblem, staged_score


class StagedObjective:
    """Stage k passes when every searchable dimension of its stage lies within ``tol`` of a
    hidden target; its fraction is the share of those dimensions within ``tol`` (Eq. 6.3 on
    'samples' = dimensions), and its closeness the mean of ``tol / error`` (1 within ``tol``). Later
    stages are not checked after a failure (early stop)."""

    def __init__(self, problem: SearchProblem, target: np.ndarray, tol: float) -> None:
        self.problem, self.target, self.tol = problem, target, tol
        self.stage_dims = np.bincount(problem.stage).tolist()

    def __call__(self, x: np.ndarray) -> Score:
        passed, fractions, closeness = [], [], []
        for k in range(len(self.stage_dims)):
            dims = np.flatnonzero((self.problem.stage == k) & self.problem.searchable)
            err = np.abs(x[dims] - self.target[dims])
            ok = err <= self.tol
            passed.append(bool(ok.all()))
            fractions.append(float(ok.mean()) if ok.size else 1.0)
            closeness.append(float(np.mean(np.minimum(1.0, self.tol / np.maximum(err, 1e-12)))) if ok.size else 1.0)
            if not ok.all():
                break
        return staged_score(passed, fractions, self.stage_dims, closeness=closeness)


def make_problem(n_stages: int = 3, per_stage: int = 4, incremental: bool = True, seed: int = 0):
    """A problem of ``n_stages`` x ``per_stage`` dims in [0, 1] (one start time per stage)."""
    d = n_stages * per_stage
    stage = np.repeat(np.arange(n_stages), per_stage)
    is_time = np.zeros(d, dtype=bool)
    is_time[::per_stage] = True
    searchable = np.ones(d, dtype=bool)
    searchable[per_stage - 1 :: per_stage] = False  # a dummy per stage, as an idle motion's
    lower, upper = np.zeros(d), np.ones(d)
    upper[~searchable] = 0.0
    x0 = np.full(d, 0.5)
    x0[~searchable] = 0.0
    problem = SearchProblem(lower, upper, searchable, stage, is_time, x0, incremental, max_score=d + 1)
    target = np.random.default_rng(seed).uniform(0.1, 0.9, d)
    target[~searchable] = 0.0
    return problem, target
