"""CMA-ES under the babbling interface (beyond the thesis), conventional and incremental.

The ``cma`` package samples and adapts a Gaussian over the active dimensions, normalised to
[0, 1] by their bounds (``cma``'s bound transform keeps samples inside). Its normal samples come
from the run's ``numpy.random.Generator``, so a run is reproducible. Its state as plain data
(:meth:`CMAES.state_dict`) is where the current strategy started (its centre, its dimensions and
the generator's state then) and the fitness values told to it since: :meth:`CMAES.load_state`
builds the strategy afresh and replays those generations, whose asks the generator makes the
same, so the strategy resumes exactly without ``cma``'s internals ever being saved (or pickled).
Above ``diagonal_above`` active dimensions (default 100, the star prism's 137) the covariance
is diagonal (sep-CMA), which keeps the update linear in the dimension.

Incremental (2*, as Alg. 5 and 7): the strategy searches the dimensions the best solution
activates, the others held at the best's values; when the best passes another stage, a fresh
strategy starts at the best over the larger set. A passed stage that adds no dimension (the
cylinder tasks' last, a single sample at the end) keeps the strategy and the steps it has
adapted: a fresh one at ``sigma0`` would mostly break the stages just passed (on the thinner
cylinder, seed 4 stayed at ``S_t`` 40 of 41 that way until the 400-generation limit it then had
ended, and passes with the strategy kept). A strategy that meets ``cma``'s own stopping rules
restarts at the best with the initial step size. Conventional: all searchable dimensions from the
start. The search ends after ``max_iter`` generations where one is given; otherwise the learning
run's trial budget ends it (a fixed limit ended a 12,000-trial star-prism run at 7,034 trials
while it was still rising).

Where the search starts (``grow_from``; measured on the cylinder rotation with
``benchmarks/learning.py``, see ``benchmarks/LEARNING.md``): the first stage's joint changes
start at the demonstration's values, as the thesis initialises (§6.3.1). The later stages'
joint changes start, by default, at the null motion (``"still"``: no change, the
demonstration's start times), because the stage before has just proved the grasp it ends in,
while the demonstration's changes for them are a human's twist of a screw cap, many times what
the robot's object takes: large uninformed changes throw the object, small ones keep it and can
grow. ``"demo"`` starts every stage at the demonstration's values. The step size ``sigma0`` (a
fraction of each bound's width, 0.05 by default) sets how far a fresh strategy looks around its
start.

``tie_break`` ranks the samples of a generation by
:func:`~gist.learn.evaluation.ranking_value`: trials of the same ``S_t`` by how near their
failed stage came, as PSO's ``tie_break`` does (``handio learn --algo cma-close``).
"""

from __future__ import annotations

from typing import Any, Literal

import cma
import numpy as np

from gist.learn.base import OPTIMIZERS, Optimizer, SearchProblem, array, check_settings, count, floats
from gist.learn.evaluation import Score, ranking_value


class _Randn:
    """``randn(lam, n)`` for ``cma`` from a numpy Generator."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def __call__(self, *shape: int) -> np.ndarray:
        return self.rng.standard_normal(shape)


class CMAES(Optimizer):
    """CMA-ES over the active dimensions.

    Args:
        problem: bounds and active dimensions.
        rng: the run's random generator.
        popsize: samples per generation (default: ``cma``'s ``4 + 3 ln n``, at least 8).
        sigma0: initial step size as a fraction of each bound's width.
        max_iter: generations before the search ends (None: no limit, the run's trial budget
            ends it).
        diagonal_above: use a diagonal covariance above this many active dimensions.
        grow_from: where the joint changes of the stages after the first start: ``"still"``
            (the null motion) or ``"demo"`` (the demonstration's values).
        tie_break: rank trials of the same ``S_t`` by their closeness (module docstring).
    """

    name = "cma"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        popsize: int | None = None,
        sigma0: float = 0.05,
        max_iter: int | None = None,
        diagonal_above: int = 100,
        grow_from: Literal["still", "demo"] = "still",
        tie_break: bool = False,
    ) -> None:
        super().__init__(problem, rng)
        self.settings = {
            "popsize": popsize,
            "sigma0": sigma0,
            "max_iter": max_iter,
            "diagonal_above": diagonal_above,
            "grow_from": grow_from,
            "tie_break": tie_break,
        }
        check_settings(
            "CMAES",
            self.settings,
            sigma0=(0 < sigma0 <= 1, "in (0, 1]"),
            max_iter=(max_iter is None or max_iter >= 1, "None or at least 1"),
            popsize=(popsize is None or popsize >= 2, "None or at least 2"),
            grow_from=(grow_from in ("still", "demo"), "'still' or 'demo'"),
            tie_break=(isinstance(tie_break, bool), "True or False"),
        )
        self.tie_break = tie_break
        if grow_from == "still":
            self.best_x = problem.grown_start
        self._randn = _Randn(rng)
        self.restarts = 0
        self._dims = np.empty(0, dtype=int)
        self._es: cma.CMAEvolutionStrategy | None = None
        self._u: list[np.ndarray] = []
        self._u0 = np.empty(0)
        self._start_rng: dict[str, Any] = {}
        self._told: list[list[float]] = []  # the fitness values of each generation since the start
        self._start(self.best_x, None)

    def _searched(self, score: Score | None) -> np.ndarray:
        p = self.problem
        return np.flatnonzero(p.active(score) & (p.upper - p.lower > 0))

    def _start(self, centre: np.ndarray, score: Score | None) -> None:
        p = self.problem
        dims = self._searched(score)
        self._dims = dims
        self._passed = 0 if score is None else score.passed
        width = p.upper[dims] - p.lower[dims]
        self._u0 = np.clip((centre[dims] - p.lower[dims]) / width, 0.0, 1.0)
        self._start_rng = dict(self.rng.bit_generator.state)
        self._told = []
        self._es = self._strategy(self._u0, dims)

    def default_popsize(self, n: int) -> int:
        """The population for ``n`` searched dimensions: the setting, else cma's ``4 + 3 ln n`` (at least 8)."""
        return int(self.settings["popsize"] or max(8, int(4 + 3 * np.log(max(n, 1)))))

    def _population(self, dims: np.ndarray) -> int:
        """The population of the next strategy (a restarting subclass grows it)."""
        return self.default_popsize(dims.size)

    def _step(self) -> float:
        """The initial step of the next strategy, in the unit box (a restarting subclass sets it)."""
        return float(self.settings["sigma0"])

    def _strategy(self, u0: np.ndarray, dims: np.ndarray) -> cma.CMAEvolutionStrategy:
        # cma fixes the population and the step at construction.
        opts: dict[str, Any] = {
            "bounds": [0.0, 1.0],
            "randn": self._randn,
            "seed": np.nan,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
            "CMA_diagonal": dims.size > self.settings["diagonal_above"],
            "popsize": self._population(dims),
        }
        return cma.CMAEvolutionStrategy(u0, self._step(), opts)

    def _exhausted(self) -> bool:
        limit = self.settings["max_iter"]
        return limit is not None and self.iteration >= limit

    def _ask(self) -> np.ndarray:
        assert self._es is not None
        self._u = self._es.ask()
        p = self.problem
        xs = np.repeat(self.best_x[None, :], len(self._u), axis=0)
        width = p.upper[self._dims] - p.lower[self._dims]
        xs[:, self._dims] = p.lower[self._dims] + np.clip(np.array(self._u), 0.0, 1.0) * width
        return xs

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        assert self._es is not None and self.best_score is not None
        fitness = [-float(ranking_value(s, self.tie_break)) for s in scores]
        self._es.tell(self._u, fitness)
        self._told.append(fitness)
        self.iteration += 1
        grown = False
        if self.problem.incremental and self.best_score.passed > self._passed:
            grown = self._searched(self.best_score).size > self._dims.size
            self._passed = self.best_score.passed
        if grown or self._es.stop():
            self.restarts += 0 if grown else 1
            self._start(self.best_x, self.best_score)

    def _progress(self) -> dict[str, Any]:
        return {"restarts": self.restarts}

    def _state(self) -> dict[str, Any]:
        return {
            "restarts": int(self.restarts),
            "passed": int(self._passed),
            "dims": self._dims.tolist(),
            "u0": floats(self._u0),
            "start_rng": self._start_rng,
            "told": list(self._told),
        }

    def _load_state(self, data: Any) -> None:
        self.restarts, self._passed = count(data, "restarts"), count(data, "passed")
        dims = array(data, "dims", (None,), int)
        if dims.size == 0 or dims.min() < 0 or dims.max() >= self.problem.dim or np.any(np.diff(dims) <= 0):
            raise ValueError(f"dims: not increasing dimensions of {self.problem.dim}")
        u0 = array(data, "u0", (dims.size,))
        if np.any((u0 < 0) | (u0 > 1)):
            raise ValueError("u0: a value outside [0, 1]")
        told = data["told"]
        if not isinstance(told, list):
            raise ValueError("told: not a list")
        now = self.rng.bit_generator.state
        self.rng.bit_generator.state = data["start_rng"]
        self._dims, self._u0, self._start_rng = dims, u0, dict(self.rng.bit_generator.state)
        self._es = self._strategy(u0, dims)
        # Replay: the same generator state gives the same asks, and the same fitness values the
        # same adaptation; O(generations) of cma's own work, far less than one trial each.
        self._told = []
        for g in range(len(told)):
            fitness = array({"told": told[g]}, "told", (None,))
            u = self._es.ask()
            if len(fitness) != len(u):
                raise ValueError(f"told[{g}]: {len(fitness)} values for a generation of {len(u)}")
            self._es.tell(u, fitness.tolist())
            # _tell asked stop() after each of these generations (it said no, or the strategy
            # would have restarted), and stop() keeps counts of its own: ask it again.
            if self._es.stop():
                raise ValueError(f"told[{g}]: the strategy stops there, so it would have restarted")
            self._told.append(fitness.tolist())
        if self.rng.bit_generator.state != now:
            raise ValueError("replaying the strategy's generations gave another random state (another cma?)")


OPTIMIZERS["cma"] = CMAES
