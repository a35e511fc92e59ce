"""Data that crosses the hand interface: states, tactile readings, glove samples, world samples.

All are frozen dataclasses holding numpy arrays in spec order (see :mod:`handio.spec`). Units:
radians, rad/s, seconds on the backend's clock, newtons.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np


class WatchdogState(str, enum.Enum):
    """What the host-side watchdog is doing (see :class:`handio.safety.SafetyFilter`)."""

    ACTIVE = "active"
    """Commands arrive in time; the hand follows them."""
    HOLDING = "holding"
    """Commands stopped for longer than the timeout; the last safe targets are held."""
    LIMP = "limp"
    """Commands stopped for longer than the timeout; the actuators were switched off."""


@dataclass(frozen=True)
class TactileReading:
    """One fingertip's tactile state.

    Attributes:
        level: contact level 0 (none) .. 5 (dangerous), as the thesis's BioTac levels.
        pressure: the sensor's pressure value in its own units (BioTac: PDC above its tared
            baseline, raw counts; simulation: the contact force, N).
        raw: the raw sensor frame, if the backend has one (e.g. BioTac electrodes).
        force: normal contact force in N where the sensor measures one (simulation); None
            where it does not (a BioTac reports pressure, not force).
    """

    level: int
    pressure: float
    raw: np.ndarray | None = None
    force: float | None = None


@dataclass(frozen=True)
class HandState:
    """A snapshot of the hand.

    Attributes:
        time: seconds on the backend's clock.
        positions: joint positions, rad, ``spec.joint_names`` order.
        velocities: joint velocities, rad/s.
        efforts: joint efforts in the backend's units (N m in simulation).
        tactile: per fingertip (``TH``, ``FF``, ...) reading; empty without tactile sensors.
        targets: the last safe targets sent, rad, ``spec.actuator_names`` order (None before
            the first command).
        watchdog: what the watchdog is doing.
        lost_cycles: cycles whose answer never came (hardware backends).
        errors: bus or protocol errors counted since open.
        flags: backend-specific flags, e.g. motor flags of a real hand.
    """

    time: float
    positions: np.ndarray
    velocities: np.ndarray
    efforts: np.ndarray
    tactile: Mapping[str, TactileReading] = field(default_factory=dict)
    targets: np.ndarray | None = None
    watchdog: WatchdogState = WatchdogState.ACTIVE
    lost_cycles: int = 0
    errors: int = 0
    flags: tuple[str, ...] = ()


@dataclass(frozen=True)
class WorldSample:
    """What a :class:`handio.interface.WorldObserver` sees of the manipulated object.

    Attributes:
        time: seconds on the observer's clock.
        object_position: object centre, m, world frame.
        object_quaternion: object orientation (w, x, y, z).
        contact_forces: per fingertip normal contact force on the object, N.
        object_angle: for a jointed object (a screw cap), its joint angle in rad; else None.
        fingertip_gaps: per fingertip its distance to the object's surface, m (0 or below while
            touching; capped at the observer's range); empty where no observer measures it (a
            camera-less real hand).
    """

    time: float
    object_position: np.ndarray
    object_quaternion: np.ndarray
    contact_forces: Mapping[str, float] = field(default_factory=dict)
    object_angle: float | None = None
    fingertip_gaps: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class GloveSample:
    """One data-glove record.

    Attributes:
        time: seconds (host receive time, or the glove's own time code where it has one).
        raw: raw sensor values in the glove layout's wire order (8-bit or 12-bit counts).
        status: the glove's status byte where the protocol sends one.
    """

    time: float
    raw: np.ndarray
    status: int | None = None
