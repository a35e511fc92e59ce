"""Each learning task as a Gymnasium environment, for reinforcement-learning users' own learners.

One step is one trial: the action is a parameter vector (Eq. 6.2) inside the task's bounds,
the reward is its ``S_t`` (Eq. 6.4), and ``info`` carries the stages (passed, ``S_a``, ``S_b``,
the active dimensions 2* would update). The observation is the best score so far and the
number of stages it passed, so a bandit-style learner sees its progress; every episode is
``max_trials`` steps long (truncated, never terminated early unless a trial reaches the
maximum score).

    import gymnasium as gym
    import handio.learning.gym_env  # registers handio/CylinderRotation-v0 and the others
    env = gym.make("handio/CylinderRotation-v0")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from handio.learning import TASKS, LearningSetup, setup_task


class BabblingEnv(gym.Env):
    """A task's trials as environment steps.

    Args:
        task: a :data:`handio.learning.TASKS` name.
        setup: a ready setup instead (overrides ``task``).
        conventional: two-sided bounds (Alg. 4) instead of the gist's one-sided ones (1*).
        max_trials: steps per episode.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        task: str = "cylinder_rotation",
        *,
        setup: LearningSetup | None = None,
        conventional: bool = False,
        max_trials: int = 200,
    ) -> None:
        if setup is None:
            from handio.cli.learn import most_popular_gist

            setup = setup_task(task, most_popular_gist(TASKS[task].demo))
        self.setup = setup
        self.problem = setup.problem(conventional=conventional)
        self.max_trials = max_trials
        self.action_space = spaces.Box(self.problem.lower.astype(np.float32), self.problem.upper.astype(np.float32))
        self.observation_space = spaces.Box(
            np.zeros(2, dtype=np.float32), np.array([self.problem.max_score, setup.space.n_stages], dtype=np.float32)
        )
        self._best = 0.0
        self._best_passed = 0
        self._steps = 0

    def _obs(self) -> np.ndarray:
        return np.array([self._best, self._best_passed], dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode (the simulator resets before every trial anyway)."""
        super().reset(seed=seed)
        self._best, self._best_passed, self._steps = 0.0, 0, 0
        return self._obs(), {"d_m": self.setup.space.dim, "x0": self.problem.x0.copy()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Run one trial of ``action`` (clipped into the bounds); reward ``S_t``."""
        x = self.problem.clip(np.asarray(action, dtype=float))
        score = self.setup.evaluator(x)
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


ENV_IDS = {
    "handio/CylinderRotation-v0": "cylinder_rotation",
    "handio/ThinCylinderRotation-v0": "thin_cylinder_rotation",
    "handio/StarPrismGaiting-v0": "star_prism_gaiting",
}
"""Gymnasium ids of the tasks."""

for _id, _task in ENV_IDS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point="handio.learning.gym_env:BabblingEnv", kwargs={"task": _task})
