"""The one safety filter between every caller and every backend.

Every target a :class:`~handio.interface.HandInterface` sends passes :meth:`SafetyFilter.filter`:

1. NaN or infinite values are rejected (:class:`~handio.errors.SafetyViolation` naming the
   actuator), never guessed at.
2. Joint limits: clamped by default, or rejected (``limit_mode="reject"``); a target outside
   the spec's actuator limits is never passed on.
3. Slew limit: no actuator moves its target faster than its maximum velocity (rad/s) allows
   over the time since the last command.
4. Fingertip force ceiling: a finger in dangerous contact may open but not close further.
   Dangerous means a tip force above the ceiling (the thesis calls contact above 10 N
   invalid) where the sensor measures force, and contact level 5 where it does not (a
   BioTac's level comes from its pressure, in its own units).

The watchdog half (commands stopped for longer than ``watchdog_timeout``) lives here as a
clock comparison; what happens then (hold or go limp) is carried out by the interface.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from handio.errors import SafetyViolation
from handio.spec import HandSpec
from handio.types import TactileReading

DANGEROUS_LEVEL = 5
"""The thesis's BioTac scale tops out at 5, "dangerous" (Fig. 6.20)."""


class SafetyConfig(BaseModel):
    """Settings of the safety filter. Defaults are the safe choice for a first run."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    limit_mode: Literal["clamp", "reject"] = "clamp"
    max_velocity: float | None = Field(
        default=None,
        gt=0,
        description="slew limit for every actuator, rad/s; None uses the spec's per-joint values",
    )
    force_ceiling: float = Field(default=10.0, gt=0, description="fingertip force ceiling, N")
    watchdog_timeout: float = Field(default=0.5, gt=0, description="s without a command")
    watchdog_action: Literal["hold", "limp"] = "hold"


class SafetyFilter:
    """Makes every target safe for a given hand, remembering what it last let through.

    Args:
        spec: the hand whose limits apply.
        config: the filter's settings.
    """

    def __init__(self, spec: HandSpec, config: SafetyConfig | None = None) -> None:
        self.spec = spec
        self.config = config or SafetyConfig()
        self._lower = spec.actuator_lower
        self._upper = spec.actuator_upper
        self._vmax = (
            np.full(spec.n_actuators, self.config.max_velocity)
            if self.config.max_velocity is not None
            else spec.actuator_max_velocity
        )
        self.last_targets: np.ndarray | None = None
        self.last_time: float | None = None
        self.last_command_time: float | None = None

    def seed(self, actuator_positions: np.ndarray, now: float) -> None:
        """Start slew limiting from the hand's measured pose (clipped into the limits)."""
        self.last_targets = np.clip(np.asarray(actuator_positions, float), self._lower, self._upper)
        self.last_time = now

    def filter(
        self,
        targets: np.ndarray,
        now: float,
        tactile: Mapping[str, TactileReading] | None = None,
    ) -> np.ndarray:
        """Return the safe version of ``targets`` (rad, actuator order) at time ``now`` (s).

        Args:
            targets: wanted actuator targets, rad.
            now: the backend clock's time, s.
            tactile: the newest fingertip readings, for the force ceiling.

        Raises:
            SafetyViolation: wrong shape, a NaN/inf value, or (reject mode) a value beyond a limit.
        """
        names = self.spec.actuator_names
        wanted = np.asarray(targets, dtype=float)
        if wanted.shape != (self.spec.n_actuators,):
            raise SafetyViolation(
                f"targets: expected {self.spec.n_actuators} values in actuator order, "
                f"got shape {wanted.shape}"
            )
        bad = ~np.isfinite(wanted)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SafetyViolation(f"target {names[i]}: {float(wanted[i])!r} is not a finite number")
        outside = (wanted < self._lower) | (wanted > self._upper)
        if outside.any() and self.config.limit_mode == "reject":
            i = int(np.flatnonzero(outside)[0])
            raise SafetyViolation(
                f"target {names[i]}: {wanted[i]:.4f} rad is outside "
                f"[{self._lower[i]:.4f}, {self._upper[i]:.4f}] (limit_mode='reject')"
            )
        safe = np.clip(wanted, self._lower, self._upper)
        if self.last_targets is not None and self.last_time is not None:
            step = self._vmax * max(now - self.last_time, 0.0)
            safe = np.clip(safe, self.last_targets - step, self.last_targets + step)
            if tactile:
                safe = self._apply_force_ceiling(safe, tactile)
            # The slew window is centred on a target inside the limits, but clip once more so
            # that no arithmetic rounding can ever carry a target past a limit.
            safe = np.clip(safe, self._lower, self._upper)
        self.last_targets = safe
        self.last_time = self.last_command_time = now
        return safe.copy()

    def dangerous(self, reading: TactileReading) -> bool:
        """True for a contact above the ceiling (force in N), or at level 5 without a force."""
        if reading.force is not None:
            return reading.force > self.config.force_ceiling
        return reading.level >= DANGEROUS_LEVEL

    def _apply_force_ceiling(
        self, safe: np.ndarray, tactile: Mapping[str, TactileReading]
    ) -> np.ndarray:
        assert self.last_targets is not None
        closing = self.spec.actuator_closing
        for finger, reading in tactile.items():
            if not self.dangerous(reading):
                continue
            idx = np.array(self.spec.finger_actuators(finger), dtype=int)
            sign = closing[idx]
            last = self.last_targets[idx]
            # Allowed: any move in the opening direction (or on a joint that neither opens nor
            # closes); a closing move is cut back to where the finger already is.
            safe[idx] = np.where(sign > 0, np.minimum(safe[idx], last), safe[idx])
            safe[idx] = np.where(sign < 0, np.maximum(safe[idx], last), safe[idx])
        return safe

    def watchdog_expired(self, now: float) -> bool:
        """True when, after a first command, none followed for longer than the timeout."""
        last = self.last_command_time
        return last is not None and now - last > self.config.watchdog_timeout
