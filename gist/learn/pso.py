"""Particle swarm optimisation for babbling: Alg. 4 (conventional) and Alg. 5 (incremental).

Velocity (Eq. 6.5): ``v = w v + phi_p r_p (p - x) + phi_c r_c (c - x)``, ``r_p, r_c ~ U(0, 1)``
per dimension, with ``c`` the centre of a cluster of best solutions rather than the single
global best (§6.3.2: "PSO clusters particles into several groups so the particles will not be
limited in local bests"). Positions start uniform in the bounds, velocities uniform in
``[-|up - lo|, |up - lo|]``. Incremental (2*): particle ``i`` moves only in the dimensions its
personal best activates (the passed stages plus the current one); the others keep their
values. Defaults are the thesis's: ``w = phi_p = phi_c = 0.4``, 20 iterations, 200 particles.

Interpretations:

* The cluster is the ``cluster_size`` best personal bests and ``c`` their mean; the thesis
  names the idea but not the clustering.
* Positions are clipped into the bounds after each move (the thesis does not say; a position
  outside would command joints beyond the limits, which the controller never sends anyway).
* By default the swarm is updated synchronously: all particles move, then all are scored, so
  one iteration is one batch of trials that a pool runs in parallel. Alg. 4 and 5 are
  asynchronous (each particle's trial updates the cluster before the next particle moves);
  ``batch`` moves and scores that many particles at a time, the cluster reorganised after each
  batch (1 is the thesis's order; one per worker keeps a pool busy). Iteration 1 is the
  initial swarm, so ``n_iter`` iterations cost ``n_iter * n_particles`` trials (4,000 for the
  thesis) either way. ``handio learn``'s methods give no ``n_iter``: its trial budget ends the
  search (the 4,000 default is the thesis's 20 iterations of 200).
* ``demo_particles`` particles start at the demonstration's values instead of uniformly
  (§6.3.1: the glove values give "a better initialization for the learning process").

Beyond the thesis (``start_spread``): positions start Gaussian around
:attr:`~gist.learn.base.SearchProblem.grown_start` (the demonstration's values for the first
stage, the null motion for the later ones), with standard deviation ``start_spread`` times
each bound's width, and velocities uniform within the same fraction. With the thesis's
coefficients a swarm contracts within a few iterations (``w + (phi_p + phi_c) / 2 = 0.8``),
uniform positions or not; Clerc and Kennedy's constriction values (``w = 0.7298``,
``phi_p = phi_c = 1.4962``) keep it searching.

Also beyond the thesis (``rejoin``): at the end of each iteration of moves, a particle whose
personal best passed fewer stages than the swarm's best, and did not rise during the iteration,
restarts from the personal best of a particle of the leading stage (drawn at random): it takes
that best and its score, a position around it (Gaussian, standard deviation ``rejoin`` times each
bound's width, in the leader's active dimensions) and a velocity uniform within the same fraction.
While a particle's best has not passed the stage the swarm's best has, it moves only the
earlier stages' dimensions (2*), so the stage the swarm is climbing gets none of its trials. The
rule is a narrow form of the selection step of Angeline's hybrid PSO (1998), which replaces the
worse half of a swarm each iteration: here only particles both behind and stuck are replaced, so
the ones still climbing keep their own search.

Also beyond the thesis (``tie_break``): a trial replaces a personal best, and ranks in the
cluster, when its ``S_t`` is higher or, at the same ``S_t``, when its failed stage came nearer to
meeting its criteria (:attr:`~gist.learn.evaluation.Score.closeness`: a rotation's share of its
pace, a force's share of its bound). ``S_t`` itself is unchanged.

The ``pso-local`` method of ``handio learn`` takes that start, batches of 2, those coefficients
and ``rejoin`` 0.05; ``pso-close`` adds ``tie_break`` (``benchmarks/LEARNING.md`` has what each
changed on the cylinder tasks).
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
from gist.learn.evaluation import Score, better, ranking_value


class PSO(Optimizer):
    """PSO, incremental when ``problem.incremental`` (Alg. 5), else conventional (Alg. 4).

    Args:
        problem: bounds and active dimensions.
        rng: the run's random generator.
        n_particles: ``N_particle``.
        n_iter: ``N_iter`` (the initial swarm counts as the first); None: no limit, the learning
            run's trial budget ends the search.
        w: inertia ``omega``.
        phi_p: attraction to the particle's best.
        phi_c: attraction to the cluster centre.
        cluster_size: personal bests averaged into the centre ``c``.
        demo_particles: particles that start at the demonstration's values.
        start_spread: None: positions uniform in the bounds (the thesis); else the initial
            swarm's spread around ``problem.grown_start``, a fraction of each bound's width.
        batch: particles moved and scored between cluster updates (None: all, synchronous).
        rejoin: None: off (the thesis); else the spread, a fraction of each bound's width, with
            which a particle that lags a stage behind and stopped rising restarts around a
            leading particle's best (module docstring).
        tie_break: personal bests and the cluster rank trials of the same ``S_t`` by their
            closeness (:func:`gist.learn.evaluation.better`; module docstring).
    """

    name = "pso"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        n_particles: int = 200,
        n_iter: int | None = 20,
        w: float = 0.4,
        phi_p: float = 0.4,
        phi_c: float = 0.4,
        cluster_size: int = 10,
        demo_particles: int = 1,
        start_spread: float | None = None,
        batch: int | None = None,
        rejoin: float | None = None,
        tie_break: bool = False,
    ) -> None:
        super().__init__(problem, rng)
        self.settings = {
            "n_particles": n_particles,
            "n_iter": n_iter,
            "w": w,
            "phi_p": phi_p,
            "phi_c": phi_c,
            "cluster_size": cluster_size,
            "demo_particles": demo_particles,
            "start_spread": start_spread,
            "batch": batch,
            "rejoin": rejoin,
            "tie_break": tie_break,
        }
        check_settings(
            "PSO",
            self.settings,
            n_particles=(n_particles >= 1, "at least 1"),
            n_iter=(n_iter is None or n_iter >= 1, "None or at least 1"),
            cluster_size=(cluster_size >= 1, "at least 1"),
            demo_particles=(0 <= demo_particles <= n_particles, "0..n_particles"),
            start_spread=(start_spread is None or 0 < start_spread <= 1, "None or in (0, 1]"),
            batch=(batch is None or batch >= 1, "None or at least 1"),
            rejoin=(rejoin is None or 0 < rejoin <= 1, "None or in (0, 1]"),
            tie_break=(isinstance(tie_break, bool), "True or False"),
        )
        self.tie_break = tie_break
        span = np.abs(problem.upper - problem.lower)
        if start_spread is None:
            self.x = problem.uniform(rng, n_particles)
            reach = span
        else:
            drawn = problem.grown_start + rng.normal(0.0, start_spread, (n_particles, problem.dim)) * span
            self.x = np.where(problem.searchable, problem.clip(drawn), problem.x0)
            reach = start_spread * span
        self.x[:demo_particles] = problem.x0
        self.v = rng.uniform(-reach, reach, size=self.x.shape) * problem.searchable
        self.p = self.x.copy()
        self.p_score: list[Score | None] = [None] * n_particles
        self.centre = problem.x0.copy()
        self._rose = np.zeros(n_particles, dtype=bool)  # personal best rose in this iteration
        self._moving = np.arange(n_particles)  # the particles of the batch in flight
        self._next = 0  # the first particle of the next batch

    def _exhausted(self) -> bool:
        limit = self.settings["n_iter"]
        return limit is not None and self.iteration >= limit

    def _ask(self) -> np.ndarray:
        n = len(self.x)
        if self.iteration == 0:  # the initial swarm, all of it (``_moving`` from __init__)
            return self.x.copy()
        s = self.settings
        self._moving = np.arange(self._next, min(self._next + (s["batch"] or n), n))
        for i in self._moving:
            act = self.problem.active(self.p_score[i])
            r_p = self.rng.random(self.problem.dim)
            r_c = self.rng.random(self.problem.dim)
            v = (
                s["w"] * self.v[i]
                + s["phi_p"] * r_p * (self.p[i] - self.x[i])
                + s["phi_c"] * r_c * (self.centre - self.x[i])
            )
            self.v[i, act] = v[act]
            self.x[i, act] = np.clip(self.x[i, act] + v[act], self.problem.lower[act], self.problem.upper[act])
        return self.x[self._moving].copy()

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        for i, x, s in zip(self._moving, xs, scores):
            if better(s, self.p_score[i], self.tie_break):
                self.p[i], self.p_score[i] = x, s
                self._rose[i] = True
        top = self._ranked()[: self.settings["cluster_size"]]
        self.centre = self.p[top].mean(axis=0)
        self._next = int(self._moving[-1]) + 1
        if self._next == len(self.x):
            self._next = 0
            self.iteration += 1
            if self.settings["rejoin"] is not None and self.iteration > 1:  # not after the initial swarm
                self._rejoin_laggards()
            self._rose[:] = False

    def _ranked(self) -> np.ndarray:
        """Particles from the best personal best down (:func:`ranking_value`; ties by index)."""
        keys = np.array([-np.inf if s is None else ranking_value(s, self.tie_break) for s in self.p_score])
        return np.argsort(-keys, kind="stable")

    def _rejoin_laggards(self) -> None:
        pr, spread = self.problem, self.settings["rejoin"]
        width = np.abs(pr.upper - pr.lower)
        # called after an iteration of moves: every particle has a personal best by then
        scored = [s for s in self.p_score if s is not None]
        assert len(scored) == len(self.p_score)
        lead = max(s.passed for s in scored)
        leaders = [j for j, s in enumerate(scored) if s.passed == lead]
        for i, s in enumerate(scored):
            if s.passed < lead and not self._rose[i]:
                j = leaders[self.rng.integers(len(leaders))]
                self.p[i], self.p_score[i] = self.p[j].copy(), self.p_score[j]
                act = pr.active(self.p_score[j])
                moved = self.p[j] + self.rng.normal(0.0, spread, pr.dim) * width
                self.x[i] = np.where(act, pr.clip(moved), self.p[j])
                self.v[i] = np.where(act, self.rng.uniform(-spread * width, spread * width), 0.0)

    def _state(self) -> dict[str, Any]:
        return {
            "x": floats(self.x),
            "v": floats(self.v),
            "p": floats(self.p),
            "p_score": [score_data(s) for s in self.p_score],
            "centre": floats(self.centre),
            "rose": self._rose.tolist(),
            "moving": self._moving.tolist(),
            "next": int(self._next),
        }

    def _load_state(self, data: Any) -> None:
        n, d = len(self.x), self.problem.dim
        self.x, self.v, self.p = (array(data, k, (n, d)) for k in ("x", "v", "p"))
        p_score = scores_from(data["p_score"], "p_score")
        if len(p_score) != n:
            raise ValueError(f"p_score: {len(p_score)} scores for {n} particles")
        self.p_score = p_score
        self.centre = array(data, "centre", (d,))
        self._rose = array(data, "rose", (n,), bool)
        moving = array(data, "moving", (None,), int)
        if moving.size == 0 or moving.min() < 0 or moving.max() >= n:
            raise ValueError(f"moving: not particles of {n}")
        self._moving = moving
        self._next = count(data, "next")
        if self._next >= n:
            raise ValueError(f"next: {self._next} is not a particle of {n}")


OPTIMIZERS["pso"] = PSO
