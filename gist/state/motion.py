"""The object's motion over a trial: twist about its own axis, tilt of that axis, displacement.

What a person watching the trial sees, and what the turning criteria measure (§4.3.2, Eq. 4.3 on
the simulator's exact pose): the twist is the rotation about the object's own axis, accumulated
from the quaternions step by step (:func:`gist.sources.twist_rotation`), so a prism that tips over
does not count as turned (the whole rotation angle would); the tilt is how far that axis has left
its first direction; the displacement is how far the object's origin has left its first position.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gist.sources import tilt, twist_rotation


@dataclass(frozen=True)
class ObjectMotion:
    """An object's motion, per sample, measured from the first sample.

    Attributes:
        twist_deg: (N,) accumulated rotation about the object's own axis, degrees,
            anticlockwise positive (right-hand rule about the axis), 0 at the first sample.
        tilt_deg: (N,) angle of the axis from its first direction, degrees, in [0, 180].
        displacement_m: (N,) distance of the object's origin from its first position, m.
    """

    twist_deg: np.ndarray
    tilt_deg: np.ndarray
    displacement_m: np.ndarray

    def __len__(self) -> int:
        return len(self.twist_deg)

    @property
    def twist(self) -> float:
        """The twist at the last sample, degrees (0 without samples)."""
        return float(self.twist_deg[-1]) if len(self) else 0.0

    @property
    def max_tilt(self) -> float:
        """The largest tilt, degrees (0 without samples)."""
        return float(self.tilt_deg.max()) if len(self) else 0.0

    @property
    def max_displacement(self) -> float:
        """The largest displacement, m (0 without samples)."""
        return float(self.displacement_m.max()) if len(self) else 0.0

    def turns(self, bounds: Sequence[tuple[int, int]]) -> list[float]:
        """The twist of each ``(start, stop)`` sample range, degrees: from the sample before it
        (the moment it begins; the first range from its own first sample) to its last sample,
        as the stage criteria measure (:func:`gist.state.stage_bounds` gives a script's ranges).
        """
        out = []
        for lo, hi in bounds:
            if hi <= lo:
                out.append(0.0)
                continue
            out.append(float(self.twist_deg[hi - 1] - self.twist_deg[max(lo - 1, 0)]))
        return out


def object_motion(
    quaternions: np.ndarray,
    positions: np.ndarray,
    axis: Sequence[float] = (0.0, 0.0, 1.0),
    *,
    angles: np.ndarray | None = None,
) -> ObjectMotion:
    """The twist, tilt and displacement of an object over a trial's samples.

    Args:
        quaternions: (N, 4) the object's orientation per sample, w x y z.
        positions: (N, 3) the object's position per sample, m.
        axis: the object's own axis in its body frame (a cylinder's or a prism's is its z).
        angles: (N,) a jointed object's joint angle, rad (a screw cap's): its twist then, as the
            trial's ``object.rotation`` signal reads it.

    Raises:
        ValueError: the arrays do not hold one row per sample, a value is not finite, or the
            axis is zero.
    """
    q = np.asarray(quaternions, dtype=float).reshape(-1, 4)
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    a = np.asarray(axis, dtype=float)
    if len(p) != len(q):
        raise ValueError(f"positions: {len(p)} samples, quaternions has {len(q)}")
    if a.shape != (3,) or not np.isfinite(a).all() or not np.linalg.norm(a) > 0:
        raise ValueError(f"axis: {a.tolist()!r} must be a non-zero 3-vector")
    if not (np.isfinite(q).all() and np.isfinite(p).all()):
        raise ValueError("quaternions/positions: a value is not finite (an observer without the object?)")
    if not len(q):
        empty = np.zeros(0)
        return ObjectMotion(empty, empty, empty)
    if angles is not None:
        ang = np.asarray(angles, dtype=float)
        if ang.shape != (len(q),):
            raise ValueError(f"angles: shape {ang.shape}, expected ({len(q)},)")
        unwrapped = np.unwrap(ang)
        twist = np.degrees(unwrapped - unwrapped[0])
    else:
        twist = np.degrees(twist_rotation(q, a))
    return ObjectMotion(twist, np.degrees(tilt(q, a)), np.linalg.norm(p - p[0], axis=1))
