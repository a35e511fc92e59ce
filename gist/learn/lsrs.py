"""Line search with re-start (LSRS) for babbling: Alg. 6 (conventional) and Alg. 7 (incremental).

Each loop: candidates drawn uniformly in the current bounds; a line search (for ``k = 1 ..
N_iterLS``, every candidate, every active dimension, try a step of ``20 / 2^k`` degrees and
keep an improvement); a re-start that perturbs the best solution by ``-Delta`` and ``+Delta``
per active dimension (``Delta`` 0.1 for start times, 1 degree for angles) and cuts the bound on
the worse side at the best's value. Incremental (2*): a candidate's line search and the
re-start move only the dimensions its score activates.

Interpretations (guide §4.8):

* The step is tried in both directions (Alg. 6 writes only ``x - 20/2^k``, which could never
  increase a parameter). For start times, which live in [0, 1], the step is
  ``time_step / 2^k`` (default 0.2, the same share of its range as 20 degrees of a 90-degree
  joint).
* Candidates' line searches are independent, so for one ``(k, d)`` all candidates are tried in
  one batch; the result equals the sequential loop of Alg. 6.
* Re-randomising in incremental mode draws the active dimensions and keeps the others at the
  best solution's values, so dimensions of stages not yet reached never change.
* The search ends after ``n_iter`` loops or when every active bound has collapsed to a point:
  the thesis saw LSRS stop this way at iteration 8, which this implementation reproduces rather
  than hides.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gist.learn.base import (
    OPTIMIZERS,
    Optimizer,
    SearchProblem,
    array,
    check_settings,
    count,
    floats,
    score_data,
    scores_from,
)
from gist.learn.evaluation import Score

_COLLAPSED = 1e-12


class LSRS(Optimizer):
    """LSRS, incremental when ``problem.incremental`` (Alg. 7), else conventional (Alg. 6).

    Args:
        problem: bounds and active dimensions.
        rng: the run's random generator.
        n_particles: candidates per loop (``N_particle``).
        n_iter: loops (``N_iter``).
        n_iter_ls: line-search rounds ``N_iterLS`` (the thesis: below 6).
        angle_step_deg: the line search's first step for angles is ``angle_step_deg / 2``.
        time_step: the same for start times (normalised).
        delta_angle_deg: re-start perturbation of angles, degrees.
        delta_time: re-start perturbation of start times.
        demo_particles: candidates of the first loop that start at the demonstration's values.
    """

    name = "lsrs"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        n_particles: int = 200,
        n_iter: int = 20,
        n_iter_ls: int = 5,
        angle_step_deg: float = 20.0,
        time_step: float = 0.2,
        delta_angle_deg: float = 1.0,
        delta_time: float = 0.1,
        demo_particles: int = 1,
    ) -> None:
        super().__init__(problem, rng)
        self.settings = {
            "n_particles": n_particles,
            "n_iter": n_iter,
            "n_iter_ls": n_iter_ls,
            "angle_step_deg": angle_step_deg,
            "time_step": time_step,
            "delta_angle_deg": delta_angle_deg,
            "delta_time": delta_time,
            "demo_particles": demo_particles,
        }
        check_settings(
            "LSRS",
            self.settings,
            n_particles=(n_particles >= 1, "at least 1"),
            n_iter=(n_iter >= 1, "at least 1"),
            n_iter_ls=(1 <= n_iter_ls < 6, "1..5 (thesis: below 6)"),
            demo_particles=(0 <= demo_particles <= n_particles, "0..n_particles"),
        )
        t = problem.is_time
        self._step0 = np.where(t, time_step, np.radians(angle_step_deg))
        self._delta = np.where(t, delta_time, np.radians(delta_angle_deg))
        self.lower = problem.lower.copy()
        self.upper = problem.upper.copy()
        self.x = np.empty((0, problem.dim))
        self.f: list[Score] = []
        self.phase = "random"
        self.k, self.d = 1, 0
        self._owner: np.ndarray = np.empty(0, dtype=int)
        self.collapsed_at: int | None = None

    # -- helpers -----------------------------------------------------------------------------
    def _open(self, mask: np.ndarray) -> np.ndarray:
        return mask & (self.upper - self.lower > _COLLAPSED)

    def _exhausted(self) -> bool:
        return self.iteration >= self.settings["n_iter"] or self.collapsed_at is not None

    def _advance_line(self) -> None:
        self.d += 1
        if self.d >= self.problem.dim:
            self.d, self.k = 0, self.k + 1
        if self.k > self.settings["n_iter_ls"]:
            self.phase = "restart"

    # -- ask/tell ----------------------------------------------------------------------------
    def _ask(self) -> np.ndarray:
        while True:
            if self.phase == "random":
                xs = self.rng.uniform(self.lower, self.upper, size=(self.settings["n_particles"], self.problem.dim))
                if self.iteration == 0:
                    xs[:, ~self.problem.searchable] = self.problem.x0[~self.problem.searchable]
                    xs[: self.settings["demo_particles"]] = self.problem.x0
                else:
                    keep = ~self.problem.active(self.best_score)
                    xs[:, keep] = self.best_x[keep]
                return xs
            if self.phase == "line":
                step = self._step0[self.d] / 2.0**self.k
                owners, cands = [], []
                for i, (x, s) in enumerate(zip(self.x, self.f)):
                    if not self._open(self.problem.active(s))[self.d]:
                        continue
                    for sign in (-1.0, 1.0):
                        c = x.copy()
                        c[self.d] = np.clip(x[self.d] + sign * step, self.lower[self.d], self.upper[self.d])
                        if c[self.d] != x[self.d]:
                            owners.append(i)
                            cands.append(c)
                if cands:
                    self._owner = np.array(owners)
                    return np.array(cands)
                self._advance_line()
                continue
            # re-start around the best
            dims = np.flatnonzero(self._open(self.problem.active(self.best_score)))
            if dims.size == 0:
                self.collapsed_at = self.iteration
                raise RuntimeError(f"lsrs: every active bound collapsed at loop {self.iteration}")
            probes = np.repeat(self.best_x[None, :], 2 * dims.size, axis=0)
            rows = np.arange(dims.size)
            probes[2 * rows, dims] = np.maximum(self.best_x[dims] - self._delta[dims], self.lower[dims])
            probes[2 * rows + 1, dims] = np.minimum(self.best_x[dims] + self._delta[dims], self.upper[dims])
            self._owner = dims
            return probes

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        if self.phase == "random":
            self.x, self.f = xs.copy(), list(scores)
            self.phase, self.k, self.d = "line", 1, 0
            return
        if self.phase == "line":
            for i in np.unique(self._owner):
                rows = np.flatnonzero(self._owner == i)
                j = rows[int(np.argmax([scores[r].total for r in rows]))]
                if scores[j].total > self.f[i].total:
                    self.x[i], self.f[i] = xs[j], scores[j]
            self._advance_line()
            return
        for n, d in enumerate(self._owner):
            minus, plus = scores[2 * n].total, scores[2 * n + 1].total
            # maximising: a better "-Delta" side means the optimum lies below the best's value
            if minus > plus:
                self.upper[d] = max(self.best_x[d], self.lower[d])
            elif plus > minus:
                self.lower[d] = min(self.best_x[d], self.upper[d])
        self.iteration += 1
        self.phase = "random"
        if not np.any(self._open(self.problem.active(self.best_score))):
            self.collapsed_at = self.iteration

    def _progress(self) -> dict[str, Any]:
        return {"collapsed_at": self.collapsed_at}

    def _state(self) -> dict[str, Any]:
        return {
            "lower": floats(self.lower),
            "upper": floats(self.upper),
            "x": floats(self.x),
            "f": [score_data(s) for s in self.f],
            "phase": self.phase,
            "k": int(self.k),
            "d": int(self.d),
            "owner": self._owner.tolist(),
            "collapsed_at": self.collapsed_at,
        }

    def _load_state(self, data: Any) -> None:
        dim = self.problem.dim
        self.lower, self.upper = array(data, "lower", (dim,)), array(data, "upper", (dim,))
        self.x = array(data, "x", (None, dim)) if data["x"] else np.empty((0, dim))
        f = scores_from(data["f"], "f")
        if len(f) != len(self.x) or any(s is None for s in f):
            raise ValueError(f"f: {len(f)} scores for {len(self.x)} candidates")
        self.f = f  # type: ignore[assignment]
        if data["phase"] not in ("random", "line", "restart"):
            raise ValueError(f"phase: {data['phase']!r} is not random, line or restart")
        self.phase = data["phase"]
        self.k, self.d = count(data, "k"), count(data, "d")
        if self.d >= dim:
            raise ValueError(f"d: {self.d} is not a dimension of {dim}")
        self._owner = array(data, "owner", (None,), int) if data["owner"] else np.empty(0, dtype=int)
        collapsed = data["collapsed_at"]
        self.collapsed_at = None if collapsed is None else count(data, "collapsed_at")


OPTIMIZERS["lsrs"] = LSRS
