"""Meta criteria (thesis §4.3, Tab. 6.1): one qualitative condition on one signal of one sensor.

The table of kinds is in :mod:`gist.state`; every criterion also gives, per sample of its stage,
whether that sample meets it (``q_i`` of Eq. 6.3) and how near it came (the closeness).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    model_validator,
)

from gist.state.samples import StateSamples
from gist.state.signals import _smoothed, accumulated_variation, direction_labels

if TYPE_CHECKING:
    from gist.state.kinds import Criterion

Temporal = Literal["instantaneous", "continuous"]


@dataclass(frozen=True)
class CriterionResult:
    """How one criterion fared on one stage.

    Attributes:
        criterion: the criterion.
        passed: the stage meets it.
        satisfied: per sample of the stage, whether that sample meets it (``q_i`` of Eq. 6.3).
        value: the measured quantity the verdict rests on (see each criterion), or None.
        sensor: the sensor of the signal it read.
        closeness: per sample, 1 where it meets the criterion, else how near it came, in
            [0, 1) (a rotation's share of the pace, a force's share of its bound, a fingertip's
            nearness to the object from the samples' ``gap.<finger>`` signal); 0 for a
            criterion that reads only yes or no.
    """

    criterion: Criterion
    passed: bool
    satisfied: np.ndarray
    value: float | None
    sensor: str
    closeness: np.ndarray

    @property
    def fraction(self) -> float:
        """Share of the stage's samples that meet the criterion (1.0 for an empty stage)."""
        return float(np.mean(self.satisfied)) if self.satisfied.size else 1.0


class _Criterion(BaseModel):
    """Fields and checks every criterion shares."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    temporal: ClassVar[Temporal]
    reads: ClassVar[tuple[str, ...]]
    """Signal kinds the criterion may read."""

    sensor: str = Field(description="the sensor the criterion is read from (provenance)")
    note: str = Field(default="", description="free text, e.g. the thesis's wording")

    @property
    def signal_name(self) -> str:
        """Name of the signal the criterion reads."""
        return self.signal  # type: ignore[attr-defined,no-any-return]

    @property
    def signal_names(self) -> tuple[str, ...]:
        """Names of every signal the criterion reads (one, but for the whole-hand criteria)."""
        return (self.signal_name,)

    def evaluate(self, samples: StateSamples, lo: int, hi: int) -> CriterionResult:
        """Check the stage made of samples ``lo..hi-1``.

        Raises:
            KeyError: the samples lack the signal.
            ValueError: the signal's kind or shape does not suit the criterion.
        """
        sig = samples.signal(self.signal_name)
        if sig.kind not in self.reads:
            raise ValueError(
                f"{self.kind} criterion: signal {self.signal_name!r} is of kind {sig.kind!r}, "  # type: ignore[attr-defined]
                f"expected one of {list(self.reads)}"
            )
        values = np.asarray(sig.values)
        passed, satisfied, value = self._evaluate(values, lo, hi)
        satisfied = np.asarray(satisfied, dtype=bool)
        near = self._near(values, lo, hi, samples)
        closeness = np.where(satisfied, 1.0, 0.0 if near is None else np.clip(near, 0.0, 1.0 - 1e-9))
        return CriterionResult(self, bool(passed), satisfied, value, sig.sensor, closeness)  # type: ignore[arg-type]

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        raise NotImplementedError

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray | None:
        """Per sample, how near it comes to meeting the criterion (read where it does not).

        None for a yes-or-no reading. ``samples`` holds the other signals a reading may need.
        """
        return None

    def describe(self) -> str:
        """A short label for charts and reports."""
        raise NotImplementedError


def _base(lo: int) -> int:
    """Index of the sample a continuous criterion measures from (see the module docstring)."""
    return lo - 1 if lo > 0 else lo


class PositionKept(_Criterion):
    """Position kept (Eq. 4.2): ``sum_i |d_i - d_{i+1}| < threshold`` over the stage.

    On a distance of interest (the wrist-object distance from two trackers, Fig. 4.9), a
    position or an image position (the step length is Euclidean). Sample ``i`` meets it while
    the running sum from the stage's start up to ``i`` is below the threshold.

    Attributes:
        signal: the signal's name.
        threshold: in the signal's unit (m, or image fractions).
        smooth_sigma: Gaussian smoothing, samples, before Eq. 4.2. Tracker noise adds to the sum
            at every sample, so a long stage of a still object exceeds any fixed threshold
            unless the noise is filtered first; 0 applies Eq. 4.2 to the raw samples.
    """

    kind: Literal["position_kept"] = "position_kept"
    temporal: ClassVar[Temporal] = "continuous"
    reads: ClassVar[tuple[str, ...]] = ("distance", "position", "image_position")
    signal: str
    threshold: float = Field(gt=0)
    smooth_sigma: float = Field(default=0.0, ge=0)

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        b = _base(lo)
        d = _smoothed(values[:hi], self.smooth_sigma)[b:hi]
        run = accumulated_variation(d)[lo - b :]
        total = float(run[-1]) if run.size else 0.0
        return total < self.threshold, run < self.threshold, total

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.signal} kept"


class OrientationKept(_Criterion):
    """Orientation kept: Eq. 4.2 on an angle (the bottle's pitch, Fig. 4.11a).

    The angle is unwrapped first, so crossing +-180 degrees is no change.

    Attributes:
        signal: an ``angle`` or ``rotation`` signal, rad.
        threshold_deg: Eq. 4.2's threshold, degrees.
        smooth_sigma: Gaussian smoothing, samples, before Eq. 4.2 (see :class:`PositionKept`).
    """

    kind: Literal["orientation_kept"] = "orientation_kept"
    temporal: ClassVar[Temporal] = "continuous"
    reads: ClassVar[tuple[str, ...]] = ("angle", "rotation")
    signal: str
    threshold_deg: float = Field(gt=0)
    smooth_sigma: float = Field(default=0.0, ge=0)

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        b = _base(lo)
        a = _smoothed(np.unwrap(np.asarray(values[:hi], dtype=float)), self.smooth_sigma)[b:hi]
        run = np.degrees(accumulated_variation(a))[lo - b :]
        total = float(run[-1]) if run.size else 0.0
        return total < self.threshold_deg, run < self.threshold_deg, total

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.signal} kept"


class PositionWithin(_Criterion):
    """Position near a reference at every sample (instantaneous).

    Tab. 6.1: "the cylinder does not move more than 5 cm away from the original position"
    (``radius 0.05``, ``reference trial_start``); Fig. 4.13: "the object moves at most 5 % in the
    images" (an ``image_position``, ``radius 0.05``, ``norm max``).

    Interpretation: the thesis reads the 5 % from the range of a position histogram after the
    fact; as a checkable criterion it becomes "no sample is more than 5 % of the image from
    where the stage began", which a stopping robot can test sample by sample (§4.3.2: "if the
    robot hand moves the object far from 5 % ... we can stop the robot").

    Attributes:
        signal: a position or image position signal.
        radius: largest distance from the reference, in the signal's unit.
        reference: ``trial_start`` (the first sample of the trial) or ``stage_start``.
        norm: ``euclidean`` or ``max`` (largest per-axis deviation).
    """

    kind: Literal["position_within"] = "position_within"
    temporal: ClassVar[Temporal] = "instantaneous"
    reads: ClassVar[tuple[str, ...]] = ("position", "image_position", "distance")
    signal: str
    radius: float = Field(gt=0)
    reference: Literal["trial_start", "stage_start"] = "trial_start"
    norm: Literal["euclidean", "max"] = "euclidean"

    def _distance(self, values: np.ndarray, lo: int, hi: int) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        v = v[:, None] if v.ndim == 1 else v
        ref = v[0] if self.reference == "trial_start" else v[_base(lo)]
        dev = v[lo:hi] - ref
        return np.abs(dev).max(axis=1) if self.norm == "max" else np.linalg.norm(dev, axis=1)

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        dist = self._distance(values, lo, hi)
        ok = dist <= self.radius
        return bool(ok.all()), ok, float(dist.max()) if dist.size else 0.0

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray:
        return self.radius / np.maximum(self._distance(values, lo, hi), 1e-12)

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.signal} within {self.radius:g}"


class PositionVaries(_Criterion):
    """Position varies in a direction (Fig. 4.10): the 1-D Gaussian MRF pattern of the stage.

    The signal (or one component of it) is labelled by :func:`direction_labels` over the trial
    up to the stage's end (so the kernel sees the previous stages as context, and an incremental
    check gives the same answer as a check of the whole trial). Sample ``i`` meets the criterion
    when its label is ``pattern``; the stage passes when at least ``min_fraction`` of its samples
    do.

    Interpretation: the thesis gives no rule for a stage whose labels are mixed; "the stage's
    prevailing pattern" (``min_fraction`` 0.5) is the default.

    Attributes:
        signal: the signal's name.
        component: column of a vector signal (0 = x), None for a scalar signal.
        pattern: 1 decreasing, 2 increasing.
        sigma: Gaussian standard deviation, samples.
        eps: Eq. 3.1's constant, signal units per sample.
        min_fraction: share of the stage's samples that must carry the pattern.
    """

    kind: Literal["position_varies"] = "position_varies"
    temporal: ClassVar[Temporal] = "continuous"
    reads: ClassVar[tuple[str, ...]] = ("distance", "position", "image_position", "angle")
    signal: str
    component: int | None = Field(default=None, ge=0)
    pattern: Literal[1, 2]
    sigma: float = Field(default=5.0, gt=0)
    eps: float = Field(default=0.0, ge=0)
    min_fraction: float = Field(default=0.5, gt=0, le=1)

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        v = np.asarray(values[:hi], dtype=float)
        if self.component is not None:
            if v.ndim != 2 or self.component >= v.shape[1]:
                raise ValueError(
                    f"position_varies: component {self.component} of signal {self.signal!r} with shape {v.shape}"
                )
            v = v[:, self.component]
        elif v.ndim != 1:
            raise ValueError(f"position_varies: signal {self.signal!r} has shape {v.shape}; give a component")
        ok = direction_labels(v, self.sigma, self.eps)[lo:hi] == self.pattern
        frac = float(ok.mean()) if ok.size else 1.0
        return frac >= self.min_fraction, ok, frac

    def describe(self) -> str:
        """A short label for charts and reports."""
        axis = "" if self.component is None else "xyz"[self.component] if self.component < 3 else str(self.component)
        return f"{self.signal}{'.' + axis if axis else ''} {'down' if self.pattern == 1 else 'up'}"


class Rotation(_Criterion):
    """Rotation direction and amount about an axis (Eq. 4.3 accumulated), per stage or from the trial's start.

    Reads a ``rotation`` signal: the accumulated angle, rad, anticlockwise positive about the
    axis (right-hand rule; seen from the axis' tip looking back, anticlockwise); a trial's
    ``object.rotation`` is the twist about the object's own axis from its quaternions. The
    rotation is measured from ``reference``: the stage's start (the stage's own turn) or the
    trial's first sample (the turn so far, e.g. one indent per gait cycle). The stage passes when
    the rotation at its last sample is in the wanted direction, at least ``min_angle_deg`` and,
    with ``max_angle_deg``, at most that (Tab. 6.1: at least 90).

    Sample ``i`` of the ``n`` in the stage meets the criterion (``q_i`` of Eq. 6.3) when the
    rotation so far is in the wanted direction, keeps pace with a steady turn to
    ``min_angle_deg`` by the stage's end, and has not gone past ``max_angle_deg``. The pace runs
    from what was turned when the stage began (0 from the stage's start) to ``min_angle_deg``.
    Interpretation: the thesis only says a sample "equals the criterion"; for an amount due by
    the end of the stage, a sample is read as meeting it when the rotation keeps pace with a
    steady turn to that amount. ``q_i`` stays binary, so Eq. 6.3 is exact; the last sample
    meets it exactly when the stage's amount is reached; and a stage that turns too little no
    longer has every sample met (``S_a = 1`` while failing leaves an optimiser no slope to
    climb): its share grows with how far and how early it turns. With ``min_angle_deg = 0``
    this is the plain direction test. The closeness (Eq. 6.4's tie-break) is the share of the
    pace turned, and ``max_angle_deg / turned`` past the upper bound.

    Attributes:
        signal: the rotation signal's name.
        direction: ``clockwise``, ``anticlockwise``, or ``either`` (only the amount counts; its
            sign is the rotation's at the stage's last sample).
        min_angle_deg: smallest rotation that passes, degrees (0: direction only).
        max_angle_deg: largest rotation that passes, degrees (None: no upper bound).
        reference: ``stage_start`` (the stage's turn) or ``trial_start`` (cumulative).
    """

    kind: Literal["rotation"] = "rotation"
    temporal: ClassVar[Temporal] = "continuous"
    reads: ClassVar[tuple[str, ...]] = ("rotation",)
    signal: str
    direction: Literal["clockwise", "anticlockwise", "either"]
    min_angle_deg: float = Field(default=0.0, ge=0, description="degrees")
    max_angle_deg: float | None = Field(default=None, gt=0, description="degrees; None: no upper bound")
    reference: Literal["stage_start", "trial_start"] = "stage_start"

    @model_validator(mode="after")
    def _ordered(self) -> Rotation:
        if self.max_angle_deg is not None and not self.max_angle_deg > self.min_angle_deg:
            raise ValueError(
                f"rotation: max_angle_deg {self.max_angle_deg!r} must be above min_angle_deg {self.min_angle_deg!r}"
            )
        return self

    def _turn(self, values: np.ndarray, lo: int, hi: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Per sample, the rotation so far in the wanted direction and the pace; the amount."""
        a = np.degrees(np.asarray(values, dtype=float))
        ref = a[0] if self.reference == "trial_start" else a[_base(lo)]
        so_far = a[lo:hi] - ref
        amount = float(so_far[-1]) if so_far.size else 0.0
        if self.direction == "either":
            sign = 1.0 if amount >= 0 else -1.0
        else:
            sign = 1.0 if self.direction == "anticlockwise" else -1.0
        begun = min(sign * float(a[_base(lo)] - ref), self.min_angle_deg)  # 0 from the stage's start
        pace = begun + (self.min_angle_deg - begun) * np.arange(1, so_far.size + 1) / max(so_far.size, 1)
        return sign * so_far, pace, amount

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        turned, pace, amount = self._turn(values, lo, hi)
        top = np.inf if self.max_angle_deg is None else self.max_angle_deg
        satisfied = (turned > 0) & (turned >= pace) & (turned <= top)
        last = float(turned[-1]) if turned.size else 0.0
        return last > 0 and self.min_angle_deg <= last <= top, satisfied, amount

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray | None:
        if self.min_angle_deg == 0 and self.max_angle_deg is None:
            return None
        turned, pace, _ = self._turn(values, lo, hi)
        near = np.maximum(turned, 0.0) / np.maximum(pace, 1e-12) if self.min_angle_deg > 0 else np.zeros_like(turned)
        if self.max_angle_deg is not None:
            near = np.where(turned > self.max_angle_deg, self.max_angle_deg / np.maximum(turned, 1e-12), near)
        return near

    def describe(self) -> str:
        """A short label for charts and reports."""
        amount = f" >={self.min_angle_deg:g} deg" if self.min_angle_deg else ""
        if self.max_angle_deg is not None:
            amount += f" <={self.max_angle_deg:g} deg"
        since = " since the start" if self.reference == "trial_start" else ""
        return f"{self.signal} {self.direction}{amount}{since}"


class TiltWithin(_Criterion):
    """The object's axis stays within ``max_deg`` of its first direction at every sample (instantaneous).

    Reads an ``angle`` signal, rad: a trial's ``object.tilt``, the angle between the object's own
    axis now and at the trial's first sample. "The prism stays upright" of the star-prism gait
    (§6.4.2): a twist about the axis is the task, a tilt of the axis is the prism tipping over.

    Attributes:
        signal: the tilt signal's name (``object.tilt``).
        max_deg: largest tilt, degrees.
    """

    kind: Literal["tilt_within"] = "tilt_within"
    temporal: ClassVar[Temporal] = "instantaneous"
    reads: ClassVar[tuple[str, ...]] = ("angle",)
    signal: str
    max_deg: float = Field(gt=0, le=180, description="degrees")

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        tilt = np.degrees(np.abs(np.asarray(values[lo:hi], dtype=float)))
        ok = tilt <= self.max_deg
        return bool(ok.all()), ok, float(tilt.max()) if tilt.size else 0.0

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray:
        tilt = np.degrees(np.abs(np.asarray(values[lo:hi], dtype=float)))
        return self.max_deg / np.maximum(tilt, 1e-12)

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.signal} <={self.max_deg:g} deg"
