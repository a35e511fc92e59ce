"""Each learning task as a Gymnasium environment, for reinforcement-learning users' own learners.

One step is one trial: the action is a parameter vector (Eq. 6.2), its searched dimensions
scaled to [-1, 1] (:meth:`BabblingEnv.action_to_params`); the reward is its ``S_t`` (Eq. 6.4),
and ``info`` carries the stages (passed, ``S_a``, ``S_b``, the active dimensions 2* would
update). The observation is the best score so far and the
number of stages it passed, so a bandit-style learner sees its progress; every episode is
``max_trials`` steps long (truncated, never terminated early unless a trial reaches the
maximum score).

    import gymnasium as gym
    import handio.learning.gym_env  # registers handio/CylinderRotation-v0 and the others
    env = gym.make("handio/CylinderRotation-v0")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    env.close()                                     # closes the environment's simulator
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from handio.learning import HandCache, LearningSetup, most_popular_gist, setup_task, task_named


class BabblingEnv(gym.Env):
    """A task's trials as environment steps.

    The action space holds only the searched dimensions (those whose bounds are not one value),
    each scaled to [-1, 1]: -1 is the dimension's lower bound, 1 its upper. The other
    dimensions keep their start values. :meth:`action_to_params` maps an action to the full
    parameter vector, :meth:`params_to_action` back.

    Args:
        task: a :data:`handio.learning.TASKS` name.
        setup: a ready setup instead (overrides ``task``); :meth:`close` closes its hands.
        conventional: two-sided bounds (Alg. 4) instead of the gist's one-sided ones (1*).
        max_trials: steps per episode.
        frames: trial frames (default: the task's; ignored with ``setup``).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        task: str = "cylinder_rotation",
        *,
        setup: LearningSetup | None = None,
        conventional: bool = False,
        max_trials: int = 200,
        frames: int | None = None,
    ) -> None:
        if setup is None:
            # The environment's own hand, closed with it.
            setup = setup_task(task, most_popular_gist(task_named(task).demo), frames=frames, hands=HandCache())
        self.setup = setup
        self.problem = setup.problem(conventional=conventional)
        self.max_trials = max_trials
        self.searched = np.flatnonzero(self.problem.upper > self.problem.lower)
        """Indices of the searched dimensions in the parameter vector (the action's order)."""
        self._low = self.problem.lower[self.searched]
        self._span = self.problem.upper[self.searched] - self._low
        k = len(self.searched)
        self.action_space = spaces.Box(-np.ones(k, dtype=np.float32), np.ones(k, dtype=np.float32))
        self.observation_space = spaces.Box(
            np.zeros(2, dtype=np.float32), np.array([self.problem.max_score, setup.space.n_stages], dtype=np.float32)
        )
        self._best = 0.0
        self._best_passed = 0
        self._steps = 0

    def action_to_params(self, action: np.ndarray) -> np.ndarray:
        """The parameter vector (Eq. 6.2) of an action: the searched dimensions from [-1, 1]
        (clipped) onto their bounds, the others at their start values.
        """
        a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        x = self.problem.x0.astype(float).copy()
        x[self.searched] = self._low + (a + 1.0) / 2.0 * self._span
        return x

    def params_to_action(self, x: np.ndarray) -> np.ndarray:
        """The action of a parameter vector (its searched dimensions onto [-1, 1])."""
        a = 2.0 * (np.asarray(x, dtype=float)[self.searched] - self._low) / self._span - 1.0
        return np.clip(a, -1.0, 1.0).astype(self.action_space.dtype)

    def _obs(self) -> np.ndarray:
        return np.array([self._best, self._best_passed], dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``seed`` seeds :attr:`np_random` and the action space's sampling.

        The trials themselves are deterministic (the simulator resets to the same start before
        every one), so the same actions score the same whatever the seed.
        """
        super().reset(seed=seed)
        if seed is not None:
            self.action_space.seed(seed)
        self._best, self._best_passed, self._steps = 0.0, 0, 0
        return self._obs(), {"d_m": self.setup.space.dim, "x0": self.params_to_action(self.problem.x0)}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Run one trial of ``action`` (:meth:`action_to_params`); reward ``S_t``."""
        score = self.setup.evaluator(self.action_to_params(action))
        self._steps += 1
        if score.total > self._best:
            self._best, self._best_passed = score.total, score.passed
        info = {
            "S_t": score.total,
            "S_a": score.achievement,
            "S_b": score.basic,
            "passed": score.passed,
            "n_stages": score.n_stages,
            "frames": score.frames,
            "active": self.problem.active(score),
        }
        terminated = score.total >= self.problem.max_score - 1e-9
        return self._obs(), float(score.total), terminated, self._steps >= self.max_trials, info

    def close(self) -> None:
        """Close the hand the trials ran on."""
        self.setup.evaluator.hands.close()
        super().close()


ENV_IDS = {
    "handio/CylinderRotation-v0": "cylinder_rotation",
    "handio/ThinCylinderRotation-v0": "thin_cylinder_rotation",
    "handio/StarPrismGaiting-v0": "star_prism_gaiting",
}
"""Gymnasium ids of the tasks."""

for _id, _task in ENV_IDS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point="handio.learning.gym_env:BabblingEnv", kwargs={"task": _task})
