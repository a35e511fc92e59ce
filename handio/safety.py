"""The one safety filter between every caller and every backend.

Every target a :class:`~handio.interface.HandInterface` sends passes :meth:`SafetyFilter.filter`:

1. Anything but a finite real number is rejected (:class:`~handio.errors.SafetyViolation`
   naming the actuator and the value): NaN, infinities, strings, complex numbers (never cast,
   which would drop the imaginary part), booleans, the wrong number of values. Nothing is
   guessed at, and a rejected command changes nothing.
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

Guarantee (tested as a property over every :class:`SafetyConfig` that validates, every hand
spec, and any sequence of targets and clock times): every target the filter returns is finite,
within the actuator limits, and at most ``max_velocity * dt`` from the one before it, where
``dt`` is the clock time between the two (0 when the clock stood still or went back: no
movement at all).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import BaseModel, ConfigDict, Field

from handio.errors import SafetyViolation
from handio.spec import HandSpec
from handio.types import TactileReading

DANGEROUS_LEVEL = 5
"""The thesis's BioTac scale tops out at 5, "dangerous" (Fig. 6.20)."""

MAX_SLEW = 1e4
"""Upper bound of ``SafetyConfig.max_velocity``, rad/s: far above any hand, finite so that
``max_velocity * dt`` stays a number."""
MAX_FORCE_CEILING = 1000.0
"""Upper bound of ``SafetyConfig.force_ceiling``, N."""
MIN_WATCHDOG_TIMEOUT = 1e-3
"""Lower bound of ``SafetyConfig.watchdog_timeout``, s: one 1 kHz control cycle."""
MAX_WATCHDOG_TIMEOUT = 1e9
"""Upper bound of ``SafetyConfig.watchdog_timeout``, s (about 30 years: "never")."""


class SafetyConfig(BaseModel):
    """Settings of the safety filter. Defaults are the safe choice for a first run."""

    # NaN and infinities are refused: max_velocity=inf made every target NaN (inf * 0).
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    limit_mode: Literal["clamp", "reject"] = "clamp"
    max_velocity: float | None = Field(
        default=None,
        gt=0,
        le=MAX_SLEW,
        description="slew limit for every actuator, rad/s; None uses the spec's per-joint values",
    )
    force_ceiling: float = Field(default=10.0, gt=0, le=MAX_FORCE_CEILING, description="fingertip force ceiling, N")
    watchdog_timeout: float = Field(
        default=0.5, ge=MIN_WATCHDOG_TIMEOUT, le=MAX_WATCHDOG_TIMEOUT, description="s without a command"
    )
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

    def seed(self, actuator_positions: ArrayLike, now: float) -> None:
        """Start slew limiting from the hand's measured pose (clipped into the limits).

        Raises:
            SafetyViolation: a position or the time is not a finite number (a hand whose
                readings are NaN, e.g. an unstable simulation, is not commanded from them).
        """
        positions = self._check_targets(actuator_positions, "position")
        self.last_targets = np.clip(positions, self._lower, self._upper)
        self.last_time = _check_time(now)

    def filter(
        self,
        targets: ArrayLike,
        now: float,
        tactile: Mapping[str, TactileReading] | None = None,
    ) -> np.ndarray:
        """Return the safe version of ``targets`` (rad, actuator order) at time ``now`` (s).

        Args:
            targets: wanted actuator targets, rad.
            now: the backend clock's time, s.
            tactile: the newest fingertip readings, for the force ceiling.

        Raises:
            SafetyViolation: wrong shape, a value that is not a finite real number, a time that
                is not finite, or (reject mode) a value beyond a limit.
        """
        names = self.spec.actuator_names
        wanted = self._check_targets(targets)
        now = _check_time(now)
        outside = (wanted < self._lower) | (wanted > self._upper)
        if outside.any() and self.config.limit_mode == "reject":
            i = int(np.flatnonzero(outside)[0])
            raise SafetyViolation(
                f"target {names[i]}: {wanted[i]:.4f} rad is outside "
                f"[{self._lower[i]:.4f}, {self._upper[i]:.4f}] (limit_mode='reject')"
            )
        safe = np.clip(wanted, self._lower, self._upper)
        if self.last_targets is not None and self.last_time is not None:
            # A clock that stood still or went back allows no movement (0, never inf * 0).
            dt = now - self.last_time if now > self.last_time else 0.0
            step = self._vmax * dt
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
        """True for a contact above the ceiling (force in N), or at level 5 without a force.

        A force that is not a number (NaN from a failing sensor) counts as dangerous: the
        finger may still open, which is safe whatever the contact really is.
        """
        if reading.force is not None:
            return not reading.force <= self.config.force_ceiling
        return reading.level >= DANGEROUS_LEVEL

    def _check_targets(self, values: object, what: str = "target") -> np.ndarray:
        """``values`` as a float array in actuator order, or SafetyViolation naming the value."""
        return real_array(values, self.spec.actuator_names, what)

    def _apply_force_ceiling(self, safe: np.ndarray, tactile: Mapping[str, TactileReading]) -> np.ndarray:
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


def _check_time(now: float) -> float:
    if not isinstance(now, numbers.Real) or not math.isfinite(now):
        raise SafetyViolation(f"clock time {now!r} is not a finite number of seconds")
    return float(now)


def _shown(value: object, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def real_value(name: str, value: object, what: str = "target") -> float:
    """One target as a float, refusing whatever is not a real number.

    Args:
        name: the actuator, for the message.
        value: the value given.
        what: what the value is, for the message (``target``, ``position``).

    Raises:
        SafetyViolation: a string, a complex number (its imaginary part would be dropped), a
            bool, None, NaN or an infinity; the message names the actuator and the value.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        if isinstance(value, (bool, np.bool_)):
            kind = "bool"
        elif isinstance(value, numbers.Complex):
            kind = "complex"  # never cast: float() of it would drop the imaginary part
        else:
            kind = type(value).__name__
        raise SafetyViolation(f"{what} {name}: {_shown(value)} is a {kind}, not a real number (rad)")
    number = float(value)
    if not math.isfinite(number):
        raise SafetyViolation(f"{what} {name}: {number!r} is not a finite number")
    return number


def real_array(values: object, names: tuple[str, ...], what: str = "target") -> np.ndarray:
    """A finite float array with one value per name, from an array or sequence of real numbers.

    Nothing is cast that would change a value: complex, string and boolean arrays are refused,
    not converted.

    Raises:
        SafetyViolation: the wrong number of values, or a value :func:`real_value` refuses.
    """
    try:
        raw = np.asarray(values)
    except (ValueError, TypeError) as exc:  # a ragged nesting of lists
        raise SafetyViolation(f"{what}s: {_shown(values)} is not a flat sequence of numbers ({exc})") from None
    if raw.shape != (len(names),):
        got = f"shape {raw.shape}" if isinstance(values, np.ndarray) else f"{_shown(values)} (shape {raw.shape})"
        raise SafetyViolation(f"{what}s: expected {len(names)} values in actuator order, got {got}")
    if raw.dtype.kind in "iuf":
        array = raw.astype(float)
    else:  # object, complex, bool, string arrays: judge element by element
        array = np.array(
            [real_value(n, v.item() if isinstance(v, np.generic) else v, what) for n, v in zip(names, raw)], dtype=float
        )
    bad = ~np.isfinite(array)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SafetyViolation(f"{what} {names[i]}: {float(array[i])!r} is not a finite number")
    return array
