"""State gist (thesis Chapter 4): meta criteria, the state-action gist script, checking a trial.

The "what happens" half of the model. A *meta criterion* is one qualitative condition on one
signal of one sensor; a *stage* is the interval between two checking moments (the end times of
meta motions, Fig. 4.1); a :class:`StateActionGist` lists the stages with their criteria and,
optionally, the action gist they were read from. The learning stage checks its trials against
such a script (Eq. 6.3).

Samples
    Criteria read named :class:`Signal` s of a :class:`StateSamples` on one time base (see
    :mod:`gist.sync` for putting streams of different rates onto one). Each sample also carries
    its *progress*, the normalised time in [0, 1] of the demonstration or trial: for sample ``j``
    of ``N`` frames it is ``(j + 1) / N``, the controller's frame time (Algorithm 3), so stage
    ``k`` owns the samples with ``end[k-1] < progress <= end[k]``.

Criteria (``kind`` tags the YAML/JSON form)
    ===================  ============  ==========================================================
    kind                 temporal      holds when
    ===================  ============  ==========================================================
    position_kept        continuous    Eq. 4.2: ``sum_i |d_i - d_{i+1}| < threshold`` over the stage
    orientation_kept     continuous    Eq. 4.2 on an (unwrapped) angle, degrees
    position_within      instantaneous every sample within ``radius`` of a reference position
    position_varies      continuous    the 1-D Gaussian MRF labels the stage 1 (down) or 2 (up)
    rotation             continuous    accumulated rotation (Eq. 4.3) has a direction and amount
    contact              instantaneous a fingertip touches (or does not) at every sample
    contact_force        instantaneous a fingertip's force stays within [lower, upper] N
    contact_change       continuous    a fingertip is going to touch / going to leave
    ===================  ============  ==========================================================

    Every criterion also says, per sample of its stage, whether that sample meets it (``q_i``
    of Eq. 6.3): an instantaneous criterion tests the sample itself; a continuous one tests the
    transition from the stage's start to that sample (see each class). A stage's *fraction* is
    the share of its samples meeting all its criteria: the achievement score ``S_a`` of Eq. 6.3
    when the stage is the first one to fail.

Continuous criteria measure from the last sample of the previous stage (the moment the stage
begins), so a stage's transition is complete even when it is short; the first stage measures
from its own first sample.

Everything here is pure numpy on arrays: no files, no simulator.
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)
from scipy.ndimage import gaussian_filter1d

from gist.action import FINGERS, IDLE, ActionGist, mrf_influence

Temporal = Literal["instantaneous", "continuous"]

SignalKind = Literal["distance", "position", "image_position", "angle", "rotation", "contact", "force", "level"]
"""What a signal measures, which decides what a criterion may read and what extraction tries:

* ``distance``: a scalar distance of interest, m (wrist-object, Fig. 4.9);
* ``position``: a position, m, (N, 3) or one coordinate (N,);
* ``image_position``: a normalised image position in [0, 1] x [0, 1] (a bounding-box centre);
* ``angle``: an orientation angle, rad (a tracker's pitch);
* ``rotation``: an accumulated rotation about an axis, rad, anticlockwise positive (Eq. 4.3);
* ``contact``: fingertip contact, bool;
* ``force``: fingertip contact force, N;
* ``level``: fingertip contact level 0..5 (BioTac-like, Fig. 6.20).
"""


# ---------------------------------------------------------------------------------------------
# Samples


@dataclass(frozen=True)
class Signal:
    """One named series on the common time base, and where it came from.

    Attributes:
        values: (N,) or (N, k) samples on the common time base.
        sensor: the sensor it came from (``polhemus``, ``tekscan``, ``camera``, ``biotac``,
            ``mujoco``, ...).
        kind: what it measures (:data:`SignalKind`), which fixes its unit.
        source_times: the sensor's own time stamps, s, before resampling (None if the samples
            are the sensor's own).
        source_values: the sensor's own values at ``source_times``.
    """

    values: np.ndarray
    sensor: str
    kind: SignalKind
    source_times: np.ndarray | None = None
    source_values: np.ndarray | None = None


@dataclass(frozen=True)
class StateSamples:
    """Signals sampled on one time base, with the normalised progress of each sample.

    Attributes:
        times: sample times, s, (N,), non-decreasing.
        progress: normalised time of each sample in [0, 1], (N,), non-decreasing.
        signals: name -> :class:`Signal`, each with N samples.

    Raises:
        ValueError: lengths disagree, or times/progress decrease or leave their range.
    """

    times: np.ndarray
    progress: np.ndarray
    signals: Mapping[str, Signal] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.times)
        if np.shape(self.progress) != (n,):
            raise ValueError(f"progress: {np.shape(self.progress)} samples, times has {n}")
        if n and (np.any(np.diff(self.progress) < 0) or self.progress[0] < 0 or self.progress[-1] > 1):
            raise ValueError(
                f"progress must be non-decreasing in [0, 1]; got {self.progress[0]!r}..{self.progress[-1]!r}"
            )
        if np.any(np.diff(self.times) < 0):
            i = int(np.flatnonzero(np.diff(self.times) < 0)[0]) + 1
            raise ValueError(f"times[{i}] = {self.times[i]!r} is before times[{i - 1}] = {self.times[i - 1]!r}")
        for name, sig in self.signals.items():
            if len(sig.values) != n:
                raise ValueError(f"signals[{name!r}]: {len(sig.values)} samples, times has {n}")

    def __len__(self) -> int:
        return len(self.times)

    def signal(self, name: str) -> Signal:
        """The signal called ``name``.

        Raises:
            KeyError: no such signal (the message lists the available ones).
        """
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"signal {name!r} is not among the samples' signals {sorted(self.signals)}") from None

    def head(self, n: int) -> StateSamples:
        """The first ``n`` samples (what an incremental check has seen so far)."""
        return StateSamples(
            self.times[:n],
            self.progress[:n],
            {
                k: Signal(s.values[:n], s.sensor, s.kind, s.source_times, s.source_values)
                for k, s in self.signals.items()
            },
        )


def frame_progress(n_samples: int, n_frames: int | None = None) -> np.ndarray:
    """Progress ``(j + 1) / N`` of samples ``j = 0..n_samples-1`` of an ``N``-frame trial.

    Args:
        n_samples: samples present (fewer than ``n_frames`` for a trial stopped early).
        n_frames: frames the trial was planned with (default ``n_samples``).
    """
    total = n_samples if n_frames is None else n_frames
    if total < n_samples or total <= 0:
        raise ValueError(f"n_frames: {total!r} must be positive and at least n_samples {n_samples}")
    return np.arange(1, n_samples + 1) / total


# ---------------------------------------------------------------------------------------------
# Signal arithmetic shared by the criteria (and by extraction)


def accumulated_variation(values: np.ndarray) -> np.ndarray:
    """Eq. 4.2's running sum ``sum_{i < j} |d_i - d_{i+1}|`` at each sample ``j`` (starts at 0).

    For a vector signal ``|.|`` is the Euclidean length of the step.
    """
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        steps = np.abs(np.diff(v))
    else:
        steps = np.linalg.norm(np.diff(v, axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(steps)))


def _smoothed(values: np.ndarray, sigma: float) -> np.ndarray:
    if sigma <= 0:
        return np.asarray(values, dtype=float)
    return gaussian_filter1d(np.asarray(values, dtype=float), sigma, axis=0, mode="nearest")


def direction_labels(values: np.ndarray, sigma: float = 5.0, eps: float = 0.0, truncate: float = 8.0) -> np.ndarray:
    """The 1-D Gaussian MRF of thesis §3.3 on a scalar signal (Fig. 4.10): 1 down, 2 up, 0 flat.

    The single similarity of sample ``i`` to pattern 1 is ``|v_i| + eps`` where
    ``v_i = x_i - x_{i-1} < 0`` (pattern 2: ``v_i > 0``), else 0 (Eq. 3.1 with one channel);
    the influence is the Gaussian-weighted sum of Eq. 3.2 (:func:`gist.action.mrf_influence`),
    and each sample takes the pattern of larger influence. A sample with no change within the
    kernel's reach is 0.

    Args:
        values: (N,) signal.
        sigma: Gaussian standard deviation, samples (the shortest pattern run).
        eps: Eq. 3.1's constant, in the signal's unit per sample. The glove's 0.05 counts would
            swamp a distance in metres, so the default 0 weights each sample by its change only.
        truncate: kernel cut-off in units of sigma.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"direction_labels needs a scalar signal, got shape {x.shape}")
    v = np.zeros_like(x)
    v[1:] = np.diff(x)
    weight = np.abs(v) + eps
    intensity = np.stack([np.where(v < 0, weight, 0.0), np.where(v > 0, weight, 0.0)], axis=1)
    p = mrf_influence(intensity, sigma, truncate)
    labels = (np.argmax(p, axis=1) + 1).astype(np.int8)
    labels[p.max(axis=1) <= 0.0] = 0
    return labels


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the runs of True in a boolean array."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    edges = np.flatnonzero(m[1:] != m[:-1])
    return list(zip(edges[0::2].tolist(), edges[1::2].tolist(), strict=True))


# ---------------------------------------------------------------------------------------------
# Criteria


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
    """Rotation direction and amount about an axis over the stage (Eq. 4.3 accumulated).

    Reads a ``rotation`` signal: the accumulated angle, rad, anticlockwise positive about the
    axis (right-hand rule; seen from the axis' tip looking back, anticlockwise). The stage's
    rotation is the change from the stage's start to its last sample; the stage passes when
    the rotation is in the wanted direction and at least ``min_angle_deg`` (Tab. 6.1: 90).

    Sample ``i`` of the ``n`` in the stage meets the criterion (``q_i`` of Eq. 6.3) when the
    rotation so far is in the wanted direction and at least ``min_angle_deg * (i + 1) / n``.
    Interpretation: the thesis only says a sample "equals the criterion"; for an amount due by
    the end of the stage, a sample is read as meeting it when the rotation keeps pace with a
    steady turn to that amount. ``q_i`` stays binary, so Eq. 6.3 is exact; the last sample
    meets it exactly when the stage's amount is reached; and a stage that turns too little no
    longer has every sample met (``S_a = 1`` while failing leaves an optimiser no slope to
    climb): its share grows with how far and how early it turns. With ``min_angle_deg = 0``
    this is the plain direction test.

    Attributes:
        signal: the rotation signal's name.
        direction: ``clockwise``, ``anticlockwise``, or ``either`` (only the amount counts).
        min_angle_deg: smallest rotation that passes, degrees (0: direction only).
    """

    kind: Literal["rotation"] = "rotation"
    temporal: ClassVar[Temporal] = "continuous"
    reads: ClassVar[tuple[str, ...]] = ("rotation",)
    signal: str
    direction: Literal["clockwise", "anticlockwise", "either"]
    min_angle_deg: float = Field(default=0.0, ge=0)

    def _turn(self, values: np.ndarray, lo: int, hi: int) -> tuple[np.ndarray, np.ndarray, float]:
        """Per sample, the rotation so far in the wanted direction and the pace; the amount."""
        a = np.degrees(np.asarray(values, dtype=float))
        so_far = a[lo:hi] - a[_base(lo)]
        amount = float(so_far[-1]) if so_far.size else 0.0
        if self.direction == "either":
            sign = 1.0 if amount >= 0 else -1.0
        else:
            sign = 1.0 if self.direction == "anticlockwise" else -1.0
        pace = self.min_angle_deg * np.arange(1, so_far.size + 1) / max(so_far.size, 1)
        return sign * so_far, pace, amount

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        turned, pace, amount = self._turn(values, lo, hi)
        satisfied = (turned > 0) & (turned >= pace)
        last = float(turned[-1]) if turned.size else 0.0
        return last > 0 and last >= self.min_angle_deg, satisfied, amount

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray | None:
        if self.min_angle_deg == 0:
            return None
        turned, pace, _ = self._turn(values, lo, hi)
        return np.maximum(turned, 0.0) / pace

    def describe(self) -> str:
        """A short label for charts and reports."""
        amount = f" >={self.min_angle_deg:g} deg" if self.min_angle_deg else ""
        return f"{self.signal} {self.direction}{amount}"


GAP_SCALE = 0.01
"""A fingertip this far from the object (m) counts half-way to touching in the closeness of the
contact criteria: a lost contact then has a slope back towards the object."""


class _FingerCriterion(_Criterion):
    """A criterion on one fingertip; its signal defaults to ``<prefix>.<finger>``."""

    default_prefix: ClassVar[str]
    finger: Literal["TH", "FF", "MF", "RF", "LF"]
    signal: str | None = Field(default=None, description="default: <prefix>.<finger>")

    @property
    def signal_name(self) -> str:
        """Name of the signal the criterion reads."""
        return self.signal or f"{self.default_prefix}.{self.finger}"

    def _reach(self, samples: StateSamples, lo: int, hi: int) -> np.ndarray | None:
        """Per sample, how near the fingertip is to touching: ``GAP_SCALE / (GAP_SCALE + gap)``
        from the ``gap.<finger>`` signal (1 at a gap of 0); None where the samples have none.
        """
        name = f"gap.{self.finger}"
        if name not in samples.signals:
            return None
        gap = np.maximum(np.asarray(samples.signals[name].values[lo:hi], dtype=float), 0.0)
        return GAP_SCALE / (GAP_SCALE + gap)


def _touching(values: np.ndarray, min_value: float) -> np.ndarray:
    return np.asarray(values, dtype=float) > min_value


class Contact(_FingerCriterion):
    """Fingertip contact on or off at every sample of the stage (instantaneous).

    Contact is ``value > min_value`` of a ``contact`` (bool), ``level`` (0..5, contact = level >
    0, Fig. 6.20) or ``force`` (N; the thesis: "as long as the contact values are higher than
    zero, S_a counts them") signal.

    Attributes:
        finger: ``TH``, ``FF``, ``MF``, ``RF``, ``LF``.
        touching: True for "touching", False for "not touching" (not ``on``: YAML 1.1 reads
            the key ``on`` as True).
        min_value: contact is a value above this (0 for all three kinds of signal).
        signal: default ``contact.<finger>``.
    """

    kind: Literal["contact"] = "contact"
    temporal: ClassVar[Temporal] = "instantaneous"
    reads: ClassVar[tuple[str, ...]] = ("contact", "level", "force")
    default_prefix: ClassVar[str] = "contact"
    touching: bool = True
    min_value: float = Field(default=0.0, ge=0)

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        ok = _touching(values[lo:hi], self.min_value) == self.touching
        return bool(ok.all()), ok, float(ok.mean()) if ok.size else 1.0

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray | None:
        return self._reach(samples, lo, hi) if self.touching else None

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.finger} {'on' if self.touching else 'off'}"


class ContactForce(_FingerCriterion):
    """Fingertip contact force between a lower and an upper bound at every sample.

    The thesis (Fig. 6.13) saw simulated contacts above 10 N, impossible on the real robot, and
    asked for contact criteria that are "higher than a value" and "lower than another value".

    Attributes:
        finger: the fingertip.
        lower: smallest force, N (inclusive).
        upper: largest force, N (inclusive).
        signal: default ``force.<finger>``.
    """

    kind: Literal["contact_force"] = "contact_force"
    temporal: ClassVar[Temporal] = "instantaneous"
    reads: ClassVar[tuple[str, ...]] = ("force",)
    default_prefix: ClassVar[str] = "force"
    lower: float = Field(ge=0)
    upper: float = Field(gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> ContactForce:
        if not self.lower < self.upper:
            raise ValueError(f"contact_force: lower {self.lower!r} N must be below upper {self.upper!r} N")
        return self

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        f = np.asarray(values[lo:hi], dtype=float)
        ok = (f >= self.lower) & (f <= self.upper)
        return bool(ok.all()), ok, float(f.max()) if f.size else None

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray:
        f = np.asarray(values[lo:hi], dtype=float)
        below = f / self.lower if self.lower > 0 else np.zeros_like(f)
        reach = self._reach(samples, lo, hi)
        if reach is not None:  # no contact below a light one, nearer the nearer the fingertip
            below = np.where(f > 0, 0.5 + 0.5 * below, 0.5 * reach)
        return np.where(f < self.lower, below, self.upper / np.maximum(f, 1e-12))

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.finger} {self.lower:g}-{self.upper:g} N"


class ContactChange(_FingerCriterion):
    """A fingertip is going to touch, or going to leave, over the stage (finger gaiting).

    Passes when the stage begins in the other state, ends in the target one, and the contact
    never goes back on its way there. Sample ``i`` meets it while no reversal has happened up
    to ``i`` and the stage did not begin in the target state; the stage's last sample must also
    be in the target state. Interpretation, as :class:`Rotation`'s pace: the change is due by
    the end of the stage, so the last sample meets it exactly when the change has happened, and
    a finger that never changes does not have every sample met (``S_a = 1`` for a failed stage
    would rank it with the stages that pass).

    Attributes:
        finger: the fingertip.
        to: ``touch`` (no contact -> contact) or ``leave`` (contact -> none).
        min_value: contact is a value above this (see :class:`Contact`).
        signal: default ``contact.<finger>``.
    """

    kind: Literal["contact_change"] = "contact_change"
    temporal: ClassVar[Temporal] = "continuous"
    reads: ClassVar[tuple[str, ...]] = ("contact", "level", "force")
    default_prefix: ClassVar[str] = "contact"
    to: Literal["touch", "leave"]
    min_value: float = Field(default=0.0, ge=0)

    def _evaluate(self, values: np.ndarray, lo: int, hi: int) -> tuple[bool, np.ndarray, float | None]:
        b = _base(lo)
        c = _touching(values[b:hi], self.min_value)
        if self.to == "leave":
            c = ~c
        # toward the target the sequence is 0..0 1..1; a 1 -> 0 step is a reversal
        reversal = np.concatenate(([False], c[:-1] & ~c[1:]))
        ok = ~np.logical_or.accumulate(reversal) & (not c[0])
        ok = ok[lo - b :]
        ok[-1:] &= c[-1:]
        return bool(ok.all()), ok, None

    def _near(self, values: np.ndarray, lo: int, hi: int, samples: StateSamples) -> np.ndarray | None:
        if self.to == "touch":
            return self._reach(samples, lo, hi)
        force = samples.signals.get(f"force.{self.finger}")
        if force is None:
            return None
        # a lighter touch is nearer to letting go (1 N counts half-way)
        return 1.0 / (1.0 + np.maximum(np.asarray(force.values[lo:hi], dtype=float), 0.0))

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f"{self.finger} {'touches' if self.to == 'touch' else 'leaves'}"


Criterion = Annotated[
    PositionKept
    | OrientationKept
    | PositionWithin
    | PositionVaries
    | Rotation
    | Contact
    | ContactForce
    | ContactChange,
    Field(discriminator="kind"),
]
"""Any meta criterion; the ``kind`` field selects the class in YAML/JSON."""


def describe_signals(names: Iterable[str]) -> str:
    """Signal names for a message, each per-finger family written once: ``force.<finger>``."""
    out: list[str] = []
    for name in sorted(names):
        prefix, _, last = name.rpartition(".")
        short = f"{prefix}.<finger>" if prefix and last in FINGERS else name
        if short not in out:
            out.append(short)
    return ", ".join(out)


# ---------------------------------------------------------------------------------------------
# The state-action gist


class MotionAnchor(BaseModel):
    """A checking moment named by a meta motion, as Tab. 6.1 does.

    Tab. 6.1's second moment, "the middle finger completes meta motion 2", is
    ``{finger: MF, label: 2, edge: end}``.

    Attributes:
        finger: the finger.
        label: the meta motion 1..9.
        occurrence: which of that finger's motions with this label (0 = the first).
        edge: ``start`` (the finger is about to start it) or ``end`` (it completes it).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    finger: Literal["TH", "FF", "MF", "RF", "LF"]
    label: int = Field(ge=1, le=9)
    occurrence: int = Field(default=0, ge=0)
    edge: Literal["start", "end"] = "end"

    def progress(self, action: ActionGist) -> float:
        """The anchor's normalised time in ``action``.

        ``start / n_frames`` for a start, ``(end + 1) / n_frames`` for an end.

        Raises:
            ValueError: the action gist has no such motion.
        """
        matches = [m for m in action.motions.get(self.finger, ()) if m.label == self.label]
        if self.occurrence >= len(matches):
            raise ValueError(
                f"anchor: finger {self.finger} has {len(matches)} meta motions {self.label} in the "
                f"action gist, occurrence {self.occurrence} asked for"
            )
        m = matches[self.occurrence]
        return (m.start if self.edge == "start" else m.end + 1) / action.n_frames


class Stage(BaseModel):
    """One stage: the criteria checked from the previous checking moment to ``end``.

    Attributes:
        end: the checking moment, normalised time in (0, 1].
        checkpoint: the moment in words (Tab. 6.1's first column).
        anchor: the meta motion that defines the moment, or several whose latest edge is the
            moment (Tab. 6.1: "the thumb and the first finger complete meta motion 5 and 7");
            None keeps ``end`` (see :meth:`StateActionGist.resolve`).
        end_time: the moment in the demonstration, s, if known.
        criteria: the criteria of the stage.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    end: float = Field(gt=0, le=1)
    checkpoint: str = ""
    anchor: MotionAnchor | tuple[MotionAnchor, ...] | None = None
    end_time: float | None = None
    criteria: tuple[Criterion, ...] = ()

    @field_validator("criteria")
    @classmethod
    def _known_signals(cls, criteria: tuple[Criterion, ...], info: ValidationInfo) -> tuple[Criterion, ...]:
        # Only when the loader says which signals exist (validation context ``signals``:
        # name -> kind); a script read on its own may name any signal of its recording.
        known = (info.context or {}).get("signals")
        if known is None:
            return criteria
        for k, c in enumerate(criteria):
            name = c.signal_name
            if name not in known:
                close = difflib.get_close_matches(name, list(known), n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise ValueError(
                    f"criterion {k} ({c.kind}): signal {name!r} is unknown{hint} (known: {describe_signals(known)})"
                )
            if known[name] not in c.reads:
                raise ValueError(
                    f"criterion {k} ({c.kind}): signal {name!r} is a {known[name]} signal; "
                    f"a {c.kind} criterion reads {', '.join(c.reads)}"
                )
        return criteria

    def anchored_end(self, action: ActionGist) -> float | None:
        """The moment the anchor names in ``action`` (the latest of several), or None.

        Raises:
            ValueError: an anchor names a motion the action gist lacks.
        """
        if self.anchor is None:
            return None
        anchors = self.anchor if isinstance(self.anchor, tuple) else (self.anchor,)
        return max(a.progress(action) for a in anchors)


class StateActionGist(BaseModel):
    """A state-action gist: the script of a manipulation (Fig. 4.1), by extraction or by hand.

    Attributes:
        name: the task's name.
        description: what the task is, and where its criteria come from.
        stages: the stages in time order (increasing ``end``).
        action: the paired action gist in :meth:`gist.action.ActionGist.to_dict` form, if any.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    description: str = ""
    stages: tuple[Stage, ...] = Field(min_length=1)
    action: dict[str, Any] | None = None

    @field_validator("stages")
    @classmethod
    def _increasing(cls, stages: tuple[Stage, ...]) -> tuple[Stage, ...]:
        for k in range(1, len(stages)):
            if not stages[k].end > stages[k - 1].end:
                raise ValueError(
                    f"stages[{k}].end: {stages[k].end!r} must be after stages[{k - 1}].end {stages[k - 1].end!r}"
                )
        return stages

    @field_validator("action")
    @classmethod
    def _plain(cls, action: dict[str, Any] | None) -> dict[str, Any] | None:
        # tuples and lists must compare equal after a trip through YAML or JSON
        return None if action is None else json.loads(json.dumps(action))

    @property
    def ends(self) -> np.ndarray:
        """The stages' checking moments, normalised."""
        return np.array([s.end for s in self.stages])

    def action_gist(self) -> ActionGist | None:
        """The paired :class:`~gist.action.ActionGist`, if the script carries one."""
        return None if self.action is None else ActionGist.from_dict(self.action)

    def resolve(self, action: ActionGist) -> StateActionGist:
        """Put the stages' anchors on ``action``'s timeline and pair the script with it.

        Stages without an anchor keep their ``end``. Interpretation: the checking moments are
        taken in the script's order, so an anchored moment that the gist places at or before
        the previous one (fingers that end a shared motion together, in another order than the
        script lists them) is checked one frame after it.

        Raises:
            ValueError: an anchor names a motion the action gist lacks, or the resolved ends are
                not increasing.
        """
        stages: list[Stage] = []
        previous = 0.0
        for s in self.stages:
            end = s.anchored_end(action)
            if end is not None:
                s = s.model_copy(update={"end": min(1.0, max(end, previous + 1 / action.n_frames))})
            stages.append(s)
            previous = s.end
        data = self.to_dict()
        data["stages"] = [s.model_dump(mode="json") for s in stages]
        return StateActionGist.model_validate({**data, "action": action.to_dict()})

    def to_dict(self) -> dict[str, Any]:
        """Plain data (YAML/JSON-ready), ``kind`` first in each criterion, defaults included."""
        data = self.model_dump(mode="json")
        for stage in data["stages"]:
            stage["criteria"] = [{"kind": c.pop("kind"), **c} for c in stage["criteria"]]
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> StateActionGist:
        """Inverse of :meth:`to_dict` (and the loader of hand-written task scripts).

        Raises:
            pydantic.ValidationError: a field is missing or bad (the error names its path).
        """
        return cls.model_validate(data)

    def to_yaml(self) -> str:
        """YAML text of :meth:`to_dict`."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, width=100)

    @classmethod
    def from_yaml(cls, text: str) -> StateActionGist:
        """Inverse of :meth:`to_yaml` (JSON text is YAML too)."""
        return cls.from_dict(yaml.safe_load(text))

    def to_json(self, indent: int | None = 2) -> str:
        """JSON text of :meth:`to_dict`."""
        return json.dumps(self.to_dict(), indent=indent)


# ---------------------------------------------------------------------------------------------
# Checking a trial (Eq. 6.3)


@dataclass(frozen=True)
class StageResult:
    """How one stage of a trial went.

    Attributes:
        index: the stage's index in the script.
        passed: every criterion holds (and the stage was complete).
        fraction: share of the stage's samples meeting all criteria (``S_a`` of Eq. 6.3).
        n_samples: samples in the stage.
        criteria: each criterion's result.
        start: index of the stage's first sample.
        stop: one past its last sample.
        complete: the trial reached the stage's checking moment (False for a trial that stopped
            inside it).
    """

    index: int
    passed: bool
    fraction: float
    n_samples: int
    criteria: tuple[CriterionResult, ...]
    start: int
    stop: int
    complete: bool = True

    @property
    def closeness(self) -> float:
        """Mean over criteria and samples of :attr:`CriterionResult.closeness`, in [0, 1]: how
        near the stage came to meeting every criterion everywhere (1.0 without criteria).

        Not part of Eq. 6.3; an optimiser may read it to tell apart trials of the same ``S_t``.
        """
        near = [r.closeness for r in self.criteria if r.closeness.size]
        return float(np.mean(np.concatenate(near))) if near else 1.0


@dataclass(frozen=True)
class TrialCheck:
    """A trial checked against a state-action gist.

    Attributes:
        stages: results of the stages checked, in order (up to the first failure when the
            check stops there).
        n_stages: stages in the script.
    """

    stages: tuple[StageResult, ...]
    n_stages: int

    @property
    def first_failed_stage(self) -> int | None:
        """Index of the first stage that failed (or was not completed), None if all passed."""
        for r in self.stages:
            if not r.passed:
                return r.index
        return None if len(self.stages) == self.n_stages else len(self.stages)

    @property
    def passed(self) -> bool:
        """Every stage of the script passed."""
        return self.first_failed_stage is None

    @property
    def n_passed(self) -> int:
        """Stages passed before the first failure."""
        failed = self.first_failed_stage
        return self.n_stages if failed is None else failed

    @property
    def achievement(self) -> float:
        """``S_a`` (Eq. 6.3): the fraction of the first failed stage; 1.0 when all passed.

        A stage the trial never reached scores 0.
        """
        failed = self.first_failed_stage
        if failed is None:
            return 1.0
        return self.stages[failed].fraction if failed < len(self.stages) else 0.0

    def score(self, stage_parameters: Sequence[int]) -> float:
        """``S_t = S_a + S_b`` (Eq. 6.4); ``S_b`` sums the parameters of the stages passed.

        Args:
            stage_parameters: the number of control parameters each stage activates.

        Raises:
            ValueError: not one count per stage.
        """
        if len(stage_parameters) != self.n_stages:
            raise ValueError(f"stage_parameters: {len(stage_parameters)} counts for {self.n_stages} stages")
        return float(sum(stage_parameters[: self.n_passed])) + self.achievement


def stage_bounds(ends: np.ndarray, progress: np.ndarray) -> list[tuple[int, int]]:
    """Sample index range ``(start, stop)`` of each stage: ``end[k-1] < progress <= end[k]``.

    The first stage also owns samples at progress 0.
    """
    tol = 1e-9
    stops = np.searchsorted(progress, np.asarray(ends) + tol, side="right")
    starts = np.concatenate(([0], stops[:-1]))
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def check_stage(
    gist: StateActionGist,
    index: int,
    samples: StateSamples,
    lo: int,
    hi: int,
    complete: bool = True,
) -> StageResult:
    """Check stage ``index`` of ``gist`` on samples ``lo..hi-1`` of ``samples``.

    Raises:
        KeyError: a criterion's signal is missing.
        ValueError: a signal does not suit its criterion.
    """
    results = tuple(c.evaluate(samples, lo, hi) for c in gist.stages[index].criteria)
    if results:
        all_ok = np.logical_and.reduce([r.satisfied for r in results])
        fraction = float(all_ok.mean()) if all_ok.size else 1.0
    else:
        fraction = 1.0
    passed = complete and all(r.passed for r in results)
    return StageResult(index, passed, fraction, hi - lo, results, lo, hi, complete)


class StageChecker:
    """Check a trial stage by stage while it runs, so it can stop at the first failed stage.

    Feed it the samples seen so far (growing); each stage is checked once its checking moment
    has been reached, on exactly the samples :func:`check_trial` would use::

        checker = StageChecker(task)
        for each frame:
            checker.update(samples_so_far)
            if checker.failed: stop the trial
        result = checker.result()

    Args:
        gist: the script.
        stop_at_failure: stop checking after the first failed stage (the thesis stops the trial
            there); False checks every stage, for diagnosis.
    """

    def __init__(self, gist: StateActionGist, stop_at_failure: bool = True) -> None:
        self.gist = gist
        self.stop_at_failure = stop_at_failure
        self._results: list[StageResult] = []
        self._last: StateSamples | None = None

    @property
    def failed(self) -> bool:
        """A checked stage failed."""
        return any(not r.passed for r in self._results)

    @property
    def done(self) -> bool:
        """Nothing more to check: every stage checked, or stopped at a failure."""
        return len(self._results) == len(self.gist.stages) or (self.stop_at_failure and self.failed)

    def update(self, samples: StateSamples) -> list[StageResult]:
        """Check the stages whose checking moment ``samples`` has reached; return their results.

        Raises:
            ValueError: a reached stage has no samples (too few frames for the script).
        """
        self._last = samples
        new = []
        reached = float(samples.progress[-1]) if len(samples) else 0.0
        bounds = stage_bounds(self.gist.ends, samples.progress)
        while not self.done:
            k = len(self._results)
            stage = self.gist.stages[k]
            if reached < stage.end - 1e-9:
                break
            lo, hi = bounds[k]
            if hi <= lo:
                prev = self.gist.stages[k - 1].end if k else 0.0
                raise ValueError(f"stages[{k}] ({prev:g}, {stage.end:g}] holds no sample; the trial needs more frames")
            result = check_stage(self.gist, k, samples, lo, hi)
            self._results.append(result)
            new.append(result)
        return new

    def result(self) -> TrialCheck:
        """The check so far.

        A stage the samples entered but did not complete is scored on the samples it got
        (``complete`` False).
        """
        results = list(self._results)
        if not self.done and self._last is not None and len(self._last):
            k = len(results)
            lo, hi = stage_bounds(self.gist.ends, self._last.progress)[k]
            if hi > lo:
                results.append(check_stage(self.gist, k, self._last, lo, hi, complete=False))
        return TrialCheck(tuple(results), len(self.gist.stages))


def check_trial(gist: StateActionGist, samples: StateSamples, stop_at_failure: bool = True) -> TrialCheck:
    """Check a whole (possibly early-stopped) trial against a state-action gist.

    Args:
        gist: the script (a task file, or an extracted gist).
        samples: the trial's signals with progress; see :func:`handio.recording.trials.trial_samples`
            for a :class:`~handio.controller.TrialRecord`.
        stop_at_failure: stop at the first failed stage, as the trial does.

    Raises:
        KeyError: a criterion's signal is missing from ``samples``.
        ValueError: a reached stage holds no sample, or a signal does not suit its criterion.
    """
    checker = StageChecker(gist, stop_at_failure)
    checker.update(samples)
    return checker.result()


# ---------------------------------------------------------------------------------------------
# Extraction: criteria read from a demonstration at the action gist's stage boundaries


@dataclass(frozen=True)
class ExtractionRules:
    """How criteria are read from a demonstration's signals, per stage.

    Per signal kind: ``distance``: position kept (Eq. 4.2 below ``kept_threshold_m``), else the
    prevailing direction pattern; ``image_position``: within ``image_radius`` of the stage start
    (Fig. 4.13); ``position``: within ``position_radius_m``; ``angle``: orientation kept below
    ``kept_threshold_deg``; ``rotation``: the direction when the stage turns at least
    ``min_rotation_deg`` (with ``rotation_fraction`` of the turned amount as the minimum);
    ``contact`` and ``level``: on/off when constant over the stage, going to touch/leave when it
    changes once. ``force`` signals give no criterion: force bounds are a design decision
    (Fig. 6.13), written by hand.

    Attributes:
        kept_threshold_m: Eq. 4.2 threshold for distances, m.
        kept_threshold_deg: Eq. 4.2 threshold for angles, degrees.
        smooth_sigma: smoothing before Eq. 4.2, samples.
        image_radius: image fraction (0.05 = the thesis's 5 %).
        position_radius_m: radius for positions, m.
        min_rotation_deg: smallest stage rotation that gives a rotation criterion, degrees.
        rotation_fraction: the criterion's ``min_angle_deg`` as a fraction of the turned angle
            (0: direction only, the thesis's preference for comparative criteria).
        sigma: the direction MRF's sigma, samples.
        min_pattern_fraction: the direction pattern must cover this share of the stage.
    """

    kept_threshold_m: float = 0.02
    kept_threshold_deg: float = 10.0
    smooth_sigma: float = 2.0
    image_radius: float = 0.05
    position_radius_m: float = 0.05
    min_rotation_deg: float = 10.0
    rotation_fraction: float = 0.0
    sigma: float = 5.0
    min_pattern_fraction: float = 0.6


def frame_times(action: ActionGist) -> np.ndarray:
    """The time of each glove frame of an action gist, s, from its motions' start and end times.

    Frames between the recorded ones are interpolated linearly.
    """
    pairs = sorted(
        {(m.start, m.start_time) for ms in action.motions.values() for m in ms}
        | {(m.end, m.end_time) for ms in action.motions.values() for m in ms}
    )
    frames, times = zip(*pairs, strict=True)
    return np.interp(np.arange(action.n_frames), frames, times)


def stage_ends(action: ActionGist, fingers: Iterable[str] | None = None, min_frames: int = 1) -> np.ndarray:
    """The checking moments of an action gist: every meta motion boundary, normalised.

    A boundary is the frame where a finger's next meta motion begins (Fig. 4.1), and the end
    of the recording; boundaries closer than ``min_frames`` to the previous one merge into it.

    Args:
        action: the action gist.
        fingers: the fingers whose motions make stages (default: all of the gist's).
        min_frames: shortest stage, frames.
    """
    chosen = list(action.motions) if fingers is None else list(fingers)
    frames = sorted({m.start for f in chosen for m in action.motions.get(f, ()) if m.start > 0} | {action.n_frames})
    kept: list[int] = []
    for b in frames:
        if not kept and b < min_frames:
            continue
        if kept and b - kept[-1] < min_frames:
            if b == action.n_frames:
                kept[-1] = b
            continue
        kept.append(b)
    return np.array(kept, dtype=float) / action.n_frames


def _stage_criteria(samples: StateSamples, lo: int, hi: int, rules: ExtractionRules) -> list[Any]:
    out: list[Any] = []
    b = _base(lo)
    for name, sig in samples.signals.items():
        v = np.asarray(sig.values)
        common = {"sensor": sig.sensor}
        if sig.kind == "distance" and v.ndim == 1:
            kept = PositionKept(
                signal=name,
                threshold=rules.kept_threshold_m,
                smooth_sigma=rules.smooth_sigma,
                **common,
            )
            if kept._evaluate(v, lo, hi)[0]:
                out.append(kept)
            else:
                labels = direction_labels(v[:hi], rules.sigma)[lo:hi]
                for pattern in (1, 2):
                    if labels.size and np.mean(labels == pattern) >= rules.min_pattern_fraction:
                        out.append(PositionVaries(signal=name, pattern=pattern, sigma=rules.sigma, **common))
        elif sig.kind in ("image_position", "position"):
            radius = rules.image_radius if sig.kind == "image_position" else rules.position_radius_m
            norm = "max" if sig.kind == "image_position" else "euclidean"
            within = PositionWithin(signal=name, radius=radius, reference="stage_start", norm=norm, **common)
            if within._evaluate(v, lo, hi)[0]:
                out.append(within)
        elif sig.kind == "angle":
            kept_a = OrientationKept(
                signal=name,
                threshold_deg=rules.kept_threshold_deg,
                smooth_sigma=rules.smooth_sigma,
                **common,
            )
            if kept_a._evaluate(v, lo, hi)[0]:
                out.append(kept_a)
        elif sig.kind == "rotation":
            turned = float(np.degrees(v[hi - 1] - v[b]))
            if abs(turned) >= rules.min_rotation_deg:
                out.append(
                    Rotation(
                        signal=name,
                        direction="anticlockwise" if turned > 0 else "clockwise",
                        min_angle_deg=round(rules.rotation_fraction * abs(turned), 1),
                        **common,
                    )
                )
        elif sig.kind in ("contact", "level"):
            finger = name.rsplit(".", 1)[-1]
            if finger not in FINGERS:
                continue
            explicit = None if name == f"contact.{finger}" else name
            c = _touching(v[b:hi], 0.0)
            changes = int(np.count_nonzero(c[1:] != c[:-1]))
            if changes == 0:
                out.append(Contact(finger=finger, touching=bool(c[0]), signal=explicit, **common))  # type: ignore[arg-type]
            elif changes == 1:
                to = "touch" if c[-1] else "leave"
                out.append(ContactChange(finger=finger, to=to, signal=explicit, **common))  # type: ignore[arg-type]
    return out


def extract_state_gist(
    action: ActionGist,
    samples: StateSamples,
    name: str,
    rules: ExtractionRules | None = None,
    *,
    fingers: Iterable[str] | None = None,
    min_stage_frames: int = 1,
    times: np.ndarray | None = None,
    description: str = "",
) -> StateActionGist:
    """Read the meta criteria of a demonstration at the stage boundaries of its action gist.

    Args:
        action: the demonstration's action gist.
        samples: the state signals on the glove's frames (one sample per frame; progress is set
            to ``(j + 1) / n_frames``).
        name: the script's name.
        rules: thresholds (defaults: :class:`ExtractionRules`).
        fingers: the fingers whose motion boundaries make stages (default all).
        min_stage_frames: shortest stage, frames (see :func:`stage_ends`).
        times: the glove frame times, s, to record each stage's ``end_time``.
        description: free text for the script.

    Raises:
        ValueError: the samples are not one per frame of the action gist.
    """
    rules = rules or ExtractionRules()
    if len(samples) != action.n_frames:
        raise ValueError(
            f"samples: {len(samples)} samples for an action gist of {action.n_frames} frames; "
            "resample the streams onto the glove frames first (gist.sync.synchronise)"
        )
    framed = StateSamples(samples.times, frame_progress(action.n_frames), samples.signals)
    ends = stage_ends(action, fingers, min_stage_frames)
    stages = []
    for (lo, hi), end in zip(stage_bounds(ends, framed.progress), ends, strict=True):
        # the checking moment is the first frame of the next stage (the recording's end last)
        end_time = None if times is None else float(times[min(hi, len(times) - 1)])
        stages.append(
            Stage(
                end=float(end),
                end_time=end_time,
                criteria=tuple(_stage_criteria(framed, lo, hi, rules)),
            )
        )
    return StateActionGist(name=name, description=description, stages=tuple(stages), action=action.to_dict())


def motions_while(
    action: ActionGist,
    finger: str,
    mask: np.ndarray,
    min_overlap: int = 1,
    include_idle: bool = False,
) -> list[tuple[int, ...]]:
    """The labels of a finger's meta motions during each run of ``mask`` (e.g. its contact).

    Fig. 4.16: "when the contact state is 1, the thumb motions are similar to the form 7-6-4".

    Args:
        action: the action gist.
        finger: the finger whose motions are read.
        mask: per glove frame, bool (``action.n_frames`` long).
        min_overlap: a motion counts when it overlaps the run by at least this many frames.
        include_idle: keep idle motions (9) in the sequences.

    Returns:
        One label sequence per run of True, in time order.

    Raises:
        ValueError: ``mask`` is not one value per frame.
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != (action.n_frames,):
        raise ValueError(f"mask: shape {mask.shape}, expected ({action.n_frames},)")
    out = []
    for s, e in _runs(mask):
        labels = []
        for m in action.motions.get(finger, ()):
            overlap = min(e, m.end + 1) - max(s, m.start)
            if overlap >= min_overlap and (include_idle or m.label != IDLE):
                labels.append(m.label)
        out.append(tuple(labels))
    return out
