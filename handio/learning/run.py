"""The learning loop: ask the optimiser, run the trials on an executor, tell the scores, log, checkpoint.

A run writes to its folder: ``log.jsonl`` (one JSON object per batch of trials),
``checkpoint.json`` (the optimiser's state as plain data, at most every :data:`CHECKPOINT_S`
seconds and after the last batch; a run resumes from it to the same result,
:mod:`handio.learning.checkpoint`), ``best_plan.yaml`` (the learned parameters, playable with
``handio sim SCENE --play``) and ``best.json`` (the vector, its score and the parameter names).

Trials run through any :class:`concurrent.futures.Executor`: a process pool on the local cores,
or a Dask cluster's executor for labs that outgrow one machine (:mod:`handio.learning.pool`).
"""

from __future__ import annotations

import json
import math
import sys
import time
from concurrent.futures import Executor
from dataclasses import asdict
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import yaml

from gist.learn import Optimizer
from handio.errors import ConfigError
from handio.files import atomic_write, check_output
from handio.learning.checkpoint import (
    CHECKPOINT,
    LOG,
    RunState,
    agreeing_log,
    check_run_folder,
    check_same_run,
    checkpoint_data,
    load_checkpoint,
    remove_run_files,
    save_checkpoint,
    software_versions,
    warn_other_software,
)
from handio.learning.evaluator import plan_from_params
from handio.learning.tasks import LearningSetup


def progress_line(entry: dict[str, Any]) -> str:
    """One line of the progress display."""
    return (
        f"[{entry['algo']}] iter {entry['iteration']:3d}  trials {entry['trials']:5d}  "
        f"best S_t {entry['best_total']:7.2f}/{entry['max_score']:.0f} (S_a {entry['best_achievement']:.2f}, "
        f"stages {entry['best_passed']}/{entry['n_stages']})  active {entry['active_dims']:3d}  "
        f"{entry['trials_per_s']:6.1f} trials/s"
    )


def _chunks(n: int, workers: int) -> int:
    return max(1, math.ceil(n / (4 * workers)))


def _trial_identity(setup: LearningSetup) -> dict[str, Any]:
    """What makes a run's trials the same trials: the task and how a vector becomes a trial."""
    return {"task": setup.task.name, **asdict(setup.evaluator.settings)}


CHECKPOINT_S = 5.0
"""The least time between two checkpoints, s: a 20-dimension batch of fast trials takes well
under a second, and rewriting the whole state after each would cost more than the trials. A
killed run loses at most this much; its resumed run is the same (:mod:`handio.learning.checkpoint`)."""


def _resume(setup: LearningSetup, optimizer: Optimizer, out: Path) -> tuple[RunState, bytes]:
    """The state in ``out/checkpoint.json``, restored into ``optimizer``, and the log's lines
    that agree with it; nothing is written.

    Raises:
        ConfigError: a bad checkpoint, one of another run, or a log cut short.
    """
    path = out / CHECKPOINT
    saved = load_checkpoint(path)
    trial = _trial_identity(setup)
    check_same_run(saved, optimizer, trial, path)
    warn_other_software(saved, path)
    kept, entries = agreeing_log(out, saved.batches)
    try:
        optimizer.load_state(saved.optimizer)
    except ValueError as exc:
        raise ConfigError(f"{path}: not a learning checkpoint: {exc}") from None
    state = RunState(
        optimizer, trial, entries, saved.wall_s, saved.first_pass_trials, saved.first_pass_wall_s, dict(saved.versions)
    )
    return state, kept


def run_learning(
    setup: LearningSetup,
    optimizer: Optimizer,
    executor: Executor,
    out_dir: Path | str,
    *,
    budget: int = 4000,
    workers: int = 1,
    resume: bool = False,
    force: bool = False,
    stop_when_passed: bool = False,
    method: str | None = None,
    progress: TextIO | None = sys.stderr,
    checkpoint_s: float = CHECKPOINT_S,
) -> RunState:
    """Learn: ask the optimiser, run the trials on the executor, tell the scores, log, checkpoint.

    Every check is made before anything in ``out_dir`` is written
    (:func:`~handio.learning.checkpoint.check_run_folder`): a folder that holds a run is started
    over only with ``force``, and ``resume`` needs its checkpoint.

    Args:
        setup: task, parameter space and trial runner.
        optimizer: a fresh optimiser; resuming restores the checkpoint's state into it.
        executor: where trials run (process pool, Dask ``client.get_executor()``, serial).
        out_dir: the run's folder.
        budget: most trials (at least 1); a batch that would exceed it is not started.
        workers: trial workers (for ``map``'s chunk size and the log).
        resume: continue from ``out_dir/checkpoint.json``; its method and settings must be
            ``optimizer``'s, its trials ``setup``'s. A run started under other software versions
            goes on with a ``RuntimeWarning`` that names them.
        force: start over in a folder that holds a run (its files are removed first).
        stop_when_passed: end as soon as a trial passes every stage (for timing "trials to pass").
        method: the method's name for the best plan's header (``handio learn --algo``, e.g.
            ``cma-close``; default: the optimiser's, ``cma``).
        progress: where the progress lines go (None: silent).
        checkpoint_s: the least time between checkpoints, s (0: after every batch); the last
            batch is always checkpointed.

    Returns:
        The final run state.

    Raises:
        ConfigError: ``budget`` below 1; a folder that holds a run, neither resumed nor forced;
            resuming without a checkpoint, from a bad one, or from one of another method, other
            settings or other trials (the message names each that differs).
    """
    out = Path(out_dir)
    if budget < 1:
        raise ConfigError(f"budget: {budget!r} must be at least 1 trial")
    check_run_folder(out, resume=resume, force=force)
    if resume:
        state, kept = _resume(setup, optimizer, out)
        check_output(out, "--out", folder=True)
        if not (out / LOG).exists() or (out / LOG).stat().st_size != len(kept):  # logged after the checkpoint
            atomic_write(out / LOG, kept)
    else:
        check_output(out, "--out", folder=True)
        if force:
            remove_run_files(out)
        state = RunState(optimizer, _trial_identity(setup))
        atomic_write(out / LOG, b"")
        save_checkpoint(out, checkpoint_data(state))  # a run killed before its first timed one resumes too
    opt = state.optimizer
    problem = opt.problem
    # The state after the last tell: a batch cancelled for the budget has already moved the
    # search (PSO's particles, the random generator), so the checkpoint must come from before it.
    snapshot, saved_at, unsaved = checkpoint_data(state), time.monotonic(), False
    with (out / LOG).open("a", encoding="utf-8") as log:
        while not opt.done and opt.trials < budget:
            if stop_when_passed and state.first_pass_trials is not None:
                break
            began = time.perf_counter()
            try:
                xs = opt.ask()
            except RuntimeError:  # the method's own end, e.g. LSRS bounds collapsed
                break
            if opt.trials + len(xs) > budget and opt.trials > 0:
                opt.cancel()
                break
            scores = list(executor.map(setup.evaluator, list(xs), chunksize=_chunks(len(xs), workers)))
            opt.tell(xs, scores)
            took = time.perf_counter() - began
            state.wall_s += took
            best = opt.best_score
            assert best is not None
            if state.first_pass_trials is None and best.all_passed:
                state.first_pass_trials, state.first_pass_wall_s = opt.trials, state.wall_s
            entry = {
                "algo": opt.name,
                "batch": len(state.log) + 1,
                "iteration": opt.iteration,
                "trials": opt.trials,
                "batch_size": len(xs),
                "wall_s": round(state.wall_s, 3),
                "trials_per_s": len(xs) / took if took > 0 else float("inf"),
                "best_total": best.total,
                "best_achievement": best.achievement,
                "best_passed": best.passed,
                "n_stages": best.n_stages,
                "max_score": problem.max_score,
                "mean_total": float(np.mean([s.total for s in scores])),
                "mean_achievement": float(np.mean([s.achievement for s in scores])),
                "active_dims": int(problem.active(best).sum()),
                "workers": workers,
            }
            state.log.append(entry)
            # The log first, then the checkpoint: a kill between them leaves the log ahead, which
            # a resume cuts back to the checkpoint (agreeing_log).
            log.write(json.dumps(entry) + "\n")
            log.flush()
            snapshot, unsaved = checkpoint_data(state), True
            if time.monotonic() - saved_at >= checkpoint_s:
                save_checkpoint(out, snapshot)
                saved_at, unsaved = time.monotonic(), False
            if progress is not None:
                print(progress_line(entry), file=progress, flush=True)
    if unsaved:
        save_checkpoint(out, snapshot)
    write_result(setup, state, out, method)
    return state


def write_result(setup: LearningSetup, state: RunState, out: Path, method: str | None = None) -> None:
    """Write ``best_plan.yaml`` (for ``handio sim --play``; its header names ``method``, by
    default the optimiser) and ``best.json``, each atomically; nothing before a trial has run.
    """
    opt = state.optimizer
    if opt.best_score is None:
        return
    ev = setup.evaluator
    plan = plan_from_params(setup.space, opt.best_x, ev.settings, ev.scene, ev.script)
    header = (
        f"# Learned by handio learn {setup.task.name} ({method or opt.name}): S_t "
        f"{opt.best_score.total:.3f} of {setup.space.dim + 1}\n"
    )
    atomic_write(out / "best_plan.yaml", header + yaml.safe_dump(plan.model_dump(mode="json"), sort_keys=False))
    result = {
        "task": setup.task.name,
        "algo": opt.describe(),
        "trials": opt.trials,
        "wall_s": state.wall_s,
        "d_m": setup.space.dim,
        "max_score": setup.space.dim + 1,
        "best_score": asdict(opt.best_score),
        "first_pass_trials": state.first_pass_trials,
        "first_pass_wall_s": state.first_pass_wall_s,
        "names": list(setup.space.names),
        "best_x": opt.best_x.tolist(),
        "x0": setup.space.x0.tolist(),
        "versions": software_versions(),
    }
    atomic_write(out / "best.json", json.dumps(result, indent=1))
