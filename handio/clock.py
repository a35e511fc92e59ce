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
    """Simulated time advanced by a physics step function, in batches.

    ``sleep_until`` hands the simulator as many steps per call as it can (MuJoCo's
    ``mj_step(model, data, nstep)``): a Python call per step would cost about as much as the
    physics step itself. A batch ends at the step that ``due`` names, where ``check`` runs, so a
    per-step check (the watchdog) acts at exactly the step it would act at if it were polled
    after every step.

    Args:
        timestep: seconds simulated by one step.
        advance: advances the simulation by ``n`` steps.
        due: given the step count now, the step count after which ``check`` must run next
            (None: no check is pending). Without it, no check runs.
        check: run after the step that ``due`` named.
    """

    def __init__(
        self,
        timestep: float,
        advance: Callable[[int], None],
        due: Callable[[int], int | None] | None = None,
        check: Callable[[], None] | None = None,
    ) -> None:
        if not timestep > 0:
            raise ValueError(f"timestep must be positive, got {timestep!r}")
        self.timestep = timestep
        self._advance = advance
        self._due = due
        self._check = check
        self._steps = 0

    @property
    def steps(self) -> int:
        """Steps simulated since the last :meth:`reset`."""
        return self._steps

    def now(self) -> float:
        """Simulated seconds since the last :meth:`reset`."""
        return self._steps * self.timestep

    def sleep_until(self, t: float) -> None:
        """Step the simulation until its time reaches ``t`` (to half a step)."""
        target = round(t / self.timestep)
        while self._steps < target:
            due = self._due(self._steps) if self._due is not None else None
            n = target - self._steps if due is None else max(1, min(target, due) - self._steps)
            self._advance(n)
            self._steps += n
            if due is not None and self._steps >= due and self._check is not None:
                self._check()

    def reset(self) -> None:
        """Back to time zero (the simulation was reset)."""
        self._steps = 0
