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
* The swarm is updated synchronously: all particles move, then all are scored, so one
  iteration is one batch of trials that a pool runs in parallel. Iteration 1 is the initial
  swarm, so ``n_iter`` iterations cost ``n_iter * n_particles`` trials (4,000 for the thesis).
* ``demo_particles`` particles start at the demonstration's values instead of uniformly
  (§6.3.1: the glove values give "a better initialization for the learning process").
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gist.learn.base import OPTIMIZERS, Optimizer, SearchProblem, check_settings
from gist.learn.evaluation import Score


class PSO(Optimizer):
    """PSO, incremental when ``problem.incremental`` (Alg. 5), else conventional (Alg. 4).

    Args:
        problem: bounds and active dimensions.
        rng: the run's random generator.
        n_particles: ``N_particle``.
        n_iter: ``N_iter`` (the initial swarm counts as the first).
        w: inertia ``omega``.
        phi_p: attraction to the particle's best.
        phi_c: attraction to the cluster centre.
        cluster_size: personal bests averaged into the centre ``c``.
        demo_particles: particles that start at the demonstration's values.
    """

    name = "pso"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        n_particles: int = 200,
        n_iter: int = 20,
        w: float = 0.4,
        phi_p: float = 0.4,
        phi_c: float = 0.4,
        cluster_size: int = 10,
        demo_particles: int = 1,
    ) -> None:
        super().__init__(problem, rng)
        self.settings = {"n_particles": n_particles, "n_iter": n_iter, "w": w, "phi_p": phi_p,
                         "phi_c": phi_c, "cluster_size": cluster_size, "demo_particles": demo_particles}  # fmt: skip
        check_settings("PSO", self.settings, n_particles=(n_particles >= 1, "at least 1"),
                       n_iter=(n_iter >= 1, "at least 1"), cluster_size=(cluster_size >= 1, "at least 1"),
                       demo_particles=(0 <= demo_particles <= n_particles, "0..n_particles"))  # fmt: skip
        self.x = problem.uniform(rng, n_particles)
        self.x[:demo_particles] = problem.x0
        span = np.abs(problem.upper - problem.lower)
        self.v = rng.uniform(-span, span, size=self.x.shape) * problem.searchable
        self.p = self.x.copy()
        self.p_score: list[Score | None] = [None] * n_particles
        self.centre = problem.x0.copy()

    def _exhausted(self) -> bool:
        return self.iteration >= self.settings["n_iter"]

    def _ask(self) -> np.ndarray:
        if self.iteration == 0:
            return self.x.copy()
        s = self.settings
        for i in range(len(self.x)):
            act = self.problem.active(self.p_score[i])
            r_p = self.rng.random(self.problem.dim)
            r_c = self.rng.random(self.problem.dim)
            v = (s["w"] * self.v[i] + s["phi_p"] * r_p * (self.p[i] - self.x[i])
                 + s["phi_c"] * r_c * (self.centre - self.x[i]))  # fmt: skip
            self.v[i, act] = v[act]
            self.x[i, act] = np.clip(self.x[i, act] + v[act], self.problem.lower[act], self.problem.upper[act])
        return self.x.copy()

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        for i, s in enumerate(scores):
            best = self.p_score[i]
            if best is None or s.total > best.total:
                self.p[i], self.p_score[i] = xs[i], s
        totals = np.array([-np.inf if s is None else s.total for s in self.p_score])
        top = np.argsort(-totals, kind="stable")[: self.settings["cluster_size"]]
        self.centre = self.p[top].mean(axis=0)
        self.iteration += 1

    def describe(self) -> dict[str, Any]:
        """Settings for logs."""
        return {**super().describe(), **self.settings}


OPTIMIZERS["pso"] = PSO
