"""CMA-ES with restarts that grow the population: IPOP and BIPOP (beyond the thesis).

A CMA-ES strategy that sits on a plateau of ``S_t`` (Eq. 6.4's samples are binary, so wide
plateaus are the rule; ``benchmarks/LEARNING.md``) has adapted its steps to the last rise and
searches an ever smaller neighbourhood. Restarting it with a larger population averages over
more samples per generation, which smooths a rugged or flat landscape (Auger and Hansen 2005,
IPOP-CMA-ES: the population doubles at each restart). BIPOP (Hansen 2009) alternates that
large-population regime with short local restarts of a small random population and a small
random step, giving each regime about the same number of trials.

How it fits the babbling learner (§6.3.2, 2* of Alg. 5 and 7):

* A restart starts at the best solution found so far (elitist), not at a random point as the
  original methods do: the best has passed the stages behind it, and a random point would throw
  them away (a fresh strategy at the demonstration fails the first stage again). The restart
  searches every dimension the best activates, the earlier stages' included, so it can move the
  grasp a later stage needs.
* The next regime starts when the best ``S_t`` has not risen for ``stall`` generations (``None``:
  ``10 + 30 n / λ``, after the form of ``cma``'s "tolstagnation", ``n`` the searched dimensions
  and ``λ`` the population), so a larger population waits fewer generations of more trials.
  A strategy that meets ``cma``'s own stopping rules first (on a flat ``S_t`` it does after one
  generation) is replaced by a fresh one of the same regime, the stall count going on.
* When the best passes a stage that adds dimensions, a fresh strategy starts with the default
  population and step (as :class:`~gist.learn.cmaes.CMAES`): the regimes' counts start over, the
  new stage being a new problem. A stage that adds none keeps the strategy (ibid.).
* The population grows by ``factor`` per large restart, at most ``max_popsize``.

The regime, the population and step in use, the trials of each regime and the generations
since the best last rose are part of :meth:`state_dict`, so a resumed run restarts as the
uninterrupted one would.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

from gist.learn.base import OPTIMIZERS, SearchProblem, check_settings, count
from gist.learn.cmaes import CMAES
from gist.learn.evaluation import Score, ranking_value


class RestartCMAES(CMAES):
    """CMA-ES restarted with growing populations (IPOP) or alternating regimes (BIPOP).

    Args:
        problem: bounds and active dimensions.
        rng: the run's random generator.
        regime: ``"ipop"`` (every restart doubles the population) or ``"bipop"`` (large
            restarts as IPOP's alternate with small local ones, each regime about half the trials).
        stall: generations without a rise of the best that end a strategy (None: ``10 + 30 n / λ``).
        factor: the population's growth per large restart.
        max_popsize: the largest population.
        popsize, sigma0, max_iter, diagonal_above, grow_from, tie_break: as :class:`CMAES`
            (``popsize`` and ``sigma0`` are the default regime's).
    """

    name = "cma-restarts"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        regime: Literal["ipop", "bipop"] = "bipop",
        stall: int | None = None,
        factor: float = 2.0,
        max_popsize: int = 512,
        popsize: int | None = None,
        sigma0: float = 0.05,
        max_iter: int | None = None,
        diagonal_above: int = 100,
        grow_from: Literal["still", "demo"] = "still",
        tie_break: bool = True,
    ) -> None:
        extra = {"regime": regime, "stall": stall, "factor": factor, "max_popsize": max_popsize}
        check_settings(
            "RestartCMAES",
            extra,
            regime=(regime in ("ipop", "bipop"), "'ipop' or 'bipop'"),
            stall=(stall is None or (isinstance(stall, int) and stall >= 1), "None or at least 1"),
            factor=(factor > 1, "above 1"),
            max_popsize=(isinstance(max_popsize, int) and max_popsize >= 2, "at least 2"),
        )
        # The current regime's population and step; _strategy reads them, so they are set
        # before CMAES.__init__ starts the first strategy.
        self._lam: int | None = None
        self._sigma: float | None = None
        self._large = 0  # large restarts in this stage
        self._large_trials = 0  # trials of the large regime (the default strategy's included)
        self._small_trials = 0
        self._in_small = False
        self._since_rise = 0  # generations since the best last rose (a same-regime refresh goes on counting)
        self._best_value = -math.inf
        self.restart_log: list[dict[str, Any]] = []
        super().__init__(
            problem,
            rng,
            popsize=popsize,
            sigma0=sigma0,
            max_iter=max_iter,
            diagonal_above=diagonal_above,
            grow_from=grow_from,
            tie_break=tie_break,
        )
        self.settings.update(extra)

    # -- the regimes -------------------------------------------------------------------------
    def _population(self, dims: np.ndarray) -> int:
        return int(self._lam or self.default_popsize(dims.size))

    def _step(self) -> float:
        return float(self._sigma or self.settings["sigma0"])

    def stall_limit(self) -> int:
        """Generations without a rise that end the current strategy."""
        if self.settings["stall"] is not None:
            return int(self.settings["stall"])
        lam = self._lam or self.default_popsize(self._dims.size)
        return 10 + math.ceil(30 * self._dims.size / lam)

    def _restart(self) -> None:
        """Start the next regime's strategy at the best (module docstring)."""
        assert self.best_score is not None
        n = self._searched(self.best_score).size
        lam0 = self.default_popsize(n)
        # BIPOP's first restart is a large one; after it, the regime with fewer trials so far
        # (the default strategy's count as large) runs next
        large = self.settings["regime"] == "ipop" or self._large == 0 or self._small_trials >= self._large_trials
        if large:
            self._large += 1
            lam = min(self.settings["max_popsize"], round(lam0 * self.settings["factor"] ** self._large))
            self._lam, self._sigma, self._in_small = lam, None, False
        else:
            # Hansen 2009: λ_s = λ_0 (λ_large / (2 λ_0)) ** (U²), σ_s = σ_0 10 ** (-2U)
            u = float(self.rng.uniform())
            lam_large = min(self.settings["max_popsize"], lam0 * self.settings["factor"] ** self._large)
            lam = max(2, math.floor(lam0 * (0.5 * lam_large / lam0) ** (u**2)))
            self._lam, self._sigma, self._in_small = lam, self.settings["sigma0"] * 10 ** (-2 * u), True
        self.restarts += 1
        self._since_rise = 0
        self.restart_log.append(
            {
                "trials": self.trials,
                "popsize": self._lam,
                "sigma": self._sigma or self.settings["sigma0"],
                "small": not large,
            }
        )
        self._start(self.best_x, self.best_score)

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        assert self._es is not None and self.best_score is not None
        fitness = [-float(ranking_value(s, self.tie_break)) for s in scores]
        self._es.tell(self._u, fitness)
        self._told.append(fitness)
        self.iteration += 1
        if self._in_small:
            self._small_trials += len(xs)
        else:
            self._large_trials += len(xs)
        # S_t alone, not the closeness: a tie-break's closeness creeps up on a plateau for
        # thousands of trials (a star-prism run sat at S_t 91.9 from trial 1,098 to 9,003 with
        # its closeness still rising, so a stall on the ranking value never came)
        value = self.best_score.total
        if value > self._best_value:
            self._best_value, self._since_rise = value, 0
        else:
            self._since_rise += 1
        grown = False
        if self.problem.incremental and self.best_score.passed > self._passed:
            grown = self._searched(self.best_score).size > self._dims.size
            self._passed = self.best_score.passed
        if grown:
            # A new stage's dimensions: a new problem, the default regime again.
            self._lam = self._sigma = None
            self._large = self._large_trials = self._small_trials = 0
            self._in_small = False
            self._since_rise = 0
            self._start(self.best_x, self.best_score)
        elif self._since_rise >= self.stall_limit():
            self._restart()
        elif self._es.stop():
            # cma's own rules (on a flat S_t, "tolflatfitness" after one generation): a fresh
            # strategy of the same regime; the stall count goes on, so a plateau still moves
            # the regime on after ``stall`` generations rather than after every generation.
            self.restarts += 1
            self._start(self.best_x, self.best_score)

    def describe(self) -> dict[str, Any]:
        """Settings for logs, with the restarts so far."""
        return {**super().describe(), "restart_log": list(self.restart_log)}

    # -- state as plain data -------------------------------------------------------------------
    def _state(self) -> dict[str, Any]:
        return {
            **super()._state(),
            "lam": self._lam,
            "sigma": self._sigma,
            "large": int(self._large),
            "large_trials": int(self._large_trials),
            "small_trials": int(self._small_trials),
            "in_small": bool(self._in_small),
            "since_rise": int(self._since_rise),
            "best_value": None if not math.isfinite(self._best_value) else float(self._best_value),
            "restart_log": list(self.restart_log),
        }

    def _load_state(self, data: Mapping[str, Any]) -> None:
        lam, sigma = data["lam"], data["sigma"]
        if lam is not None and (isinstance(lam, bool) or not isinstance(lam, int) or lam < 2):
            raise ValueError(f"lam: {lam!r} is not a population")
        if sigma is not None and (isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not sigma > 0):
            raise ValueError(f"sigma: {sigma!r} is not a step size")
        self._lam, self._sigma = lam, None if sigma is None else float(sigma)
        self._large = count(data, "large")
        self._large_trials, self._small_trials = count(data, "large_trials"), count(data, "small_trials")
        self._in_small = bool(data["in_small"])
        best = data["best_value"]
        self._best_value = -math.inf if best is None else float(best)
        restart_log = data["restart_log"]
        if not isinstance(restart_log, list):
            raise ValueError("restart_log: not a list")
        self.restart_log = list(restart_log)
        super()._load_state(data)
        # CMAES._load_state's replay does not count stalls: the saved count is the one.
        self._since_rise = count(data, "since_rise")


OPTIMIZERS["cma-restarts"] = RestartCMAES
