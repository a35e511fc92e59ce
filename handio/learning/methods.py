"""Learning methods by name (``configs/learning/methods.yaml``) and one learning run with one of them.

A method is an optimiser registered in :mod:`gist.learn` with its settings: the thesis's PSO
and LSRS (§6.3.2, §6.4.1), a local PSO, and CMA-ES with and without the tie-break on how near a
failed stage came. :data:`DEFAULT_METHOD` is the one that passes the tasks; :func:`learn` runs
one on a local process pool or a Dask cluster (:func:`~handio.learning.pool.make_executor`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from gist.learn import make_optimizer
from handio.config import config_path, load_model
from handio.controller import load_trial_plan
from handio.errors import ConfigError
from handio.learning.checkpoint import check_run_folder
from handio.learning.pool import make_executor
from handio.learning.run import run_learning
from handio.learning.tasks import LearningSetup


class Method(BaseModel):
    """A learning method of ``handio learn --algo``: an optimiser and its settings.

    Attributes:
        optimizer: the registered optimiser (:func:`gist.learn.make_optimizer`).
        settings: its keyword settings.
        title: a line for summaries and charts.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    optimizer: str = Field(min_length=1)
    settings: dict[str, Any] = Field(default_factory=dict)
    title: str = Field(min_length=1)


class MethodCatalogue(BaseModel):
    """``configs/learning/methods.yaml``: the methods by name and the default one."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    default: str
    methods: dict[str, Method] = Field(min_length=1)

    @model_validator(mode="after")
    def _default_is_a_method(self) -> MethodCatalogue:
        if self.default not in self.methods:
            raise ValueError(f"default: {self.default!r} is not one of the methods {list(self.methods)}")
        return self


def load_methods(path: Path | str | None = None) -> MethodCatalogue:
    """The method catalogue (default ``configs/learning/methods.yaml``).

    Raises:
        ConfigError: a missing file, a bad or unknown field, or a default that is no method.
    """
    catalogue: MethodCatalogue = load_model(MethodCatalogue, path or config_path("learning", "methods.yaml"))
    return catalogue


_CATALOGUE = load_methods()
METHODS: dict[str, Method] = dict(_CATALOGUE.methods)
"""The methods of ``handio learn --algo`` by name."""
DEFAULT_METHOD: str = _CATALOGUE.default
"""The method ``handio learn`` uses without ``--algo``: the one that passes the tasks."""


def learn(
    setup: LearningSetup,
    algo: str,
    out_dir: Path,
    *,
    conventional: bool = False,
    workers: int = 2,
    budget: int = 4000,
    seed: int = 0,
    resume: bool = False,
    force: bool = False,
    stop_when_passed: bool = False,
    settings: dict[str, object] | None = None,
    start: Path | str | None = None,
    dask: str | None = None,
    checkpoint_s: float | None = None,
) -> dict[str, object]:
    """One learning run on a local process pool or a Dask cluster; returns a summary (JSON-ready).

    Args:
        setup: task, parameter space and trial runner.
        algo: a :data:`METHODS` name.
        out_dir: the run's folder.
        conventional: two-sided bounds, all dimensions active (Alg. 4/6).
        workers: trial workers (processes of the local pool or of ``dask="local"``'s cluster).
        budget: most trials.
        seed: the search's random seed.
        resume: continue the run in ``out_dir`` (:func:`~handio.learning.run.run_learning`).
        force: start over in a folder that holds a run.
        stop_when_passed: end at the first trial that passes every stage.
        settings: replace the method's settings.
        start: a plan file learned with the same gist to start from
            (:meth:`~handio.learning.tasks.LearningSetup.problem`).
        dask: ``local`` or a scheduler's ``tcp://HOST:PORT`` to run the trials on a Dask
            cluster (:class:`~handio.learning.pool.DaskExecutor`); None: the local pool.
        checkpoint_s: the least time between checkpoints, s (default
            :data:`~handio.learning.run.CHECKPOINT_S`).

    Raises:
        ConfigError: unknown algorithm, a start plan that does not fit the gist, a run folder
            that may not be started or resumed (:func:`~handio.learning.checkpoint.check_run_folder`),
            or a bad Dask address.
        MissingDependency: ``dask`` given without dask.distributed installed.
    """
    if algo not in METHODS:
        raise ConfigError(f"algo: unknown {algo!r}; known: {list(METHODS)}")
    method = METHODS[algo]
    plan = None if start is None else load_trial_plan(start)
    try:
        problem = setup.problem(conventional=conventional, start=plan)
    except ConfigError as exc:  # raised only for a start plan that does not fit
        raise ConfigError(f"{start}: {exc}") from exc
    opt = make_optimizer(method.optimizer, problem, np.random.default_rng(seed), **(settings or method.settings))
    label = algo if start is None else f"{algo}, started from {start}"
    check_run_folder(out_dir, resume=resume, force=force)  # before any worker starts
    extra: dict[str, Any] = {} if checkpoint_s is None else {"checkpoint_s": checkpoint_s}
    with make_executor(workers, dask=dask) as executor:
        state = run_learning(
            setup,
            opt,
            executor,
            out_dir,
            budget=budget,
            workers=workers,
            resume=resume,
            force=force,
            stop_when_passed=stop_when_passed,
            method=label,
            **extra,
        )
    best = state.optimizer.best_score
    if best is None:
        raise ConfigError(f"{algo}: the search ended before its first trial")
    return {
        "algo": algo + (" conventional" if conventional else " incremental"),
        "method": algo,
        "conventional": conventional,
        "seed": seed,
        "start": None if start is None else str(start),
        "d_m": setup.space.dim,
        "best_total": best.total,
        "max_score": setup.space.dim + 1,
        "best_achievement": best.achievement,
        "passed": f"{best.passed}/{best.n_stages}",
        "trials": state.optimizer.trials,
        "wall_s": state.wall_s,
        "first_pass_trials": state.first_pass_trials,
        "first_pass_wall_s": state.first_pass_wall_s,
        "trials_per_s": state.optimizer.trials / state.wall_s if state.wall_s else None,
    }
