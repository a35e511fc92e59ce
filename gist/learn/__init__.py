"""Gist-guided babbling learning (thesis §6.3): scores and optimisers.

Pure: an optimiser proposes parameter vectors (:meth:`Optimizer.ask`) and is told their
scores (:meth:`Optimizer.tell`); who runs the trials (MuJoCo, a real hand, a process pool, a
Dask cluster) is the caller's business (``handio.learning``).

Importing the package registers every method in :data:`OPTIMIZERS` (the method modules below
register themselves; Python runs this file before any submodule, so ``from gist.learn.base
import OPTIMIZERS`` sees them too).
"""

from gist.learn import cmaes, cycles, lsrs, portfolio, pso, restarts  # noqa: F401 - each registers its methods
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
