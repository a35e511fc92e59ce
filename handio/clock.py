"""Clocks: wall time for hardware, stepped simulated time for MuJoCo.

The controller and the learning loop only ever ask ``clock.now()`` and call
``clock.sleep_until(t)``, so the same loop runs at wall rate on a real hand and as fast as the
physics allows in simulation.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable


class Clock(ABC):
    """A source of time, in seconds, that the hand's control loop runs on."""

    @abstractmethod
    def now(self) -> float:
        """Current time, s."""

    @abstractmethod
    def sleep_until(self, t: float) -> None:
        """Return once ``now() >= t`` (immediately if it already is)."""


class WallClock(Clock):
    """Monotonic wall-clock time (``time.perf_counter``), zero at construction."""

    def __init__(self) -> None:
        self._origin = time.perf_counter()

    def now(self) -> float:
        """Seconds since the clock was made."""
        return time.perf_counter() - self._origin

    def sleep_until(self, t: float) -> None:
        """Sleep for the remainder to an absolute deadline, so lateness does not accumulate."""
        remaining = t - self.now()
        if remaining > 0:
            time.sleep(remaining)


class SimClock(Clock):
    """Simulated time advanced by a physics step function.

    Args:
        timestep: seconds simulated by one call of ``step``.
        step: advances the simulation by one timestep (and runs any per-step checks).
    """

    def __init__(self, timestep: float, step: Callable[[], None]) -> None:
        if not timestep > 0:
            raise ValueError(f"timestep must be positive, got {timestep!r}")
        self.timestep = timestep
        self._step = step
        self._steps = 0

    def now(self) -> float:
        """Simulated seconds since the last :meth:`reset`."""
        return self._steps * self.timestep

    def sleep_until(self, t: float) -> None:
        """Step the simulation until its time reaches ``t`` (to half a step)."""
        target_steps = round(t / self.timestep)
        while self._steps < target_steps:
            self._step()
            self._steps += 1

    def reset(self) -> None:
        """Back to time zero (the simulation was reset)."""
        self._steps = 0
