"""Gist-guided babbling learning (thesis §6.3, guide §4.5-4.8): scores and optimisers.

Pure: an optimiser proposes parameter vectors (:meth:`Optimizer.ask`) and is told their
scores (:meth:`Optimizer.tell`); who runs the trials (MuJoCo, a real hand, a process pool, a
Dask cluster) is the caller's business (``handio.learning``).
"""

from gist.learn.base import OPTIMIZERS, Optimizer, SearchProblem, make_optimizer
from gist.learn.evaluation import Score, active_mask, single_checkpoint_score, staged_score

__all__ = [
    "OPTIMIZERS",
    "Optimizer",
    "Score",
    "SearchProblem",
    "active_mask",
    "make_optimizer",
    "single_checkpoint_score",
    "staged_score",
]
