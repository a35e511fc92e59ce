"""Gist-guided babbling learning on a hand (thesis Chapter 6): the public API of the learning wing.

:mod:`gist.params` and :mod:`gist.learn` are pure; this wing turns a parameter vector into a
trial on any :class:`~handio.interface.HandInterface` opened from a URL (``mujoco://cylinder``
by default, the same code on ``shadow-can://...``), checks each stage against the task's
state-action gist while the trial runs and scores it (Eq. 6.3-6.4). Its modules:

- :mod:`~handio.learning.tasks`: the task catalogue, the demonstration's gist, :func:`setup_task`.
- :mod:`~handio.learning.evaluator`: :class:`TrialEvaluator` (3*) and its :class:`HandCache`.
- :mod:`~handio.learning.run`: :func:`run_learning`, the loop with its log and checkpoints.
- :mod:`~handio.learning.methods`: :data:`METHODS` by name and :func:`learn`, one run.
- :mod:`~handio.learning.pool`: where trials run (process pool, Dask).
- :mod:`~handio.learning.curves`: a run's log read back and Fig. 6.10's chart.

Trials run through any :class:`concurrent.futures.Executor`::

    from distributed import Client
    client = Client("tcp://scheduler:8786")          # or handio.learning.DaskExecutor("local", 8)
    run_learning(setup, optimizer, client.get_executor(), out_dir)
"""

from __future__ import annotations

from handio.learning.checkpoint import LEARNING_PACKAGES, software_versions
from handio.learning.curves import iteration_curves, plot_learning_curves, read_log, stalls
from handio.learning.evaluator import (
    HandCache,
    Resettable,
    TrialEvaluator,
    TrialSettings,
    plan_from_params,
    process_hands,
    wanted_contact,
)
from handio.learning.methods import DEFAULT_METHOD, METHODS, Method, learn, load_methods
from handio.learning.pool import DaskExecutor, SerialExecutor, make_executor
from handio.learning.run import CHECKPOINT_S, progress_line, run_learning, write_result
from handio.learning.tasks import (
    GIST_PARAMS,
    TASKS,
    LearningSetup,
    LearningTask,
    load_glove_map,
    load_task,
    load_tasks,
    most_popular_gist,
    recordings_gist,
    robot_joints,
    setup_task,
    task_named,
    trial_script,
)

__all__ = [
    "CHECKPOINT_S",
    "DEFAULT_METHOD",
    "GIST_PARAMS",
    "LEARNING_PACKAGES",
    "METHODS",
    "TASKS",
    "DaskExecutor",
    "HandCache",
    "LearningSetup",
    "LearningTask",
    "Method",
    "Resettable",
    "SerialExecutor",
    "TrialEvaluator",
    "TrialSettings",
    "iteration_curves",
    "learn",
    "load_glove_map",
    "load_methods",
    "load_task",
    "load_tasks",
    "make_executor",
    "most_popular_gist",
    "plan_from_params",
    "plot_learning_curves",
    "process_hands",
    "progress_line",
    "read_log",
    "recordings_gist",
    "robot_joints",
    "run_learning",
    "setup_task",
    "software_versions",
    "stalls",
    "task_named",
    "trial_script",
    "wanted_contact",
    "write_result",
]
