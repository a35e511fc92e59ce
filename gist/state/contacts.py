"""Fingertip criteria (thesis §4.3.2, Tab. 6.1, Fig. 6.13): contact, contact force, contact change, and
the whole hand's hold and force bounds.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from gist.state.criteria import CriterionResult, Temporal, _base, _Criterion
from gist.state.samples import StateSamples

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


Finger = Literal["TH", "FF", "MF", "RF", "LF"]


class _HandCriterion(_Criterion):
    """A criterion on a set of fingertips at once; it reads ``<prefix>.<finger>`` of each."""

    temporal: ClassVar[Temporal] = "instantaneous"
    default_prefix: ClassVar[str]
    fingers: tuple[Finger, ...] = Field(default=("TH", "FF", "MF", "RF", "LF"), min_length=1)

    @model_validator(mode="after")
    def _distinct(self) -> _HandCriterion:
        if len(set(self.fingers)) != len(self.fingers):
            raise ValueError(f"{self.kind}: fingers {list(self.fingers)} name a finger twice")  # type: ignore[attr-defined]
        return self

    @property
    def signal_name(self) -> str:
        """The first fingertip's signal (the whole set is :attr:`signal_names`)."""
        return self.signal_names[0]

    @property
    def signal_names(self) -> tuple[str, ...]:
        """``<prefix>.<finger>`` of every finger."""
        return tuple(f"{self.default_prefix}.{f}" for f in self.fingers)

    def evaluate(self, samples: StateSamples, lo: int, hi: int) -> CriterionResult:
        """Check the stage made of samples ``lo..hi-1`` on every finger's signal.

        Raises:
            KeyError: the samples lack a finger's signal.
            ValueError: a signal's kind does not suit the criterion.
        """
        signals = [samples.signal(name) for name in self.signal_names]
        for name, sig in zip(self.signal_names, signals, strict=True):
            if sig.kind not in self.reads:
                raise ValueError(
                    f"{self.kind} criterion: signal {name!r} is of kind {sig.kind!r}, "  # type: ignore[attr-defined]
                    f"expected one of {list(self.reads)}"
                )
        values = np.stack([np.asarray(s.values[lo:hi], dtype=float) for s in signals], axis=1)  # (n, fingers)
        passed, satisfied, value, near = self._evaluate_hand(values, self._gaps(samples, lo, hi))
        closeness = np.where(satisfied, 1.0, np.clip(near, 0.0, 1.0 - 1e-9))
        return CriterionResult(self, passed, satisfied, value, signals[0].sensor, closeness)  # type: ignore[arg-type]

    def _gaps(self, samples: StateSamples, lo: int, hi: int) -> np.ndarray:
        """(n, fingers) fingertip-object gaps, m, from ``gap.<finger>`` (inf where the samples have none)."""
        cols = [
            np.maximum(np.asarray(samples.signals[f"gap.{f}"].values[lo:hi], dtype=float), 0.0)
            if f"gap.{f}" in samples.signals
            else np.full(hi - lo, np.inf)
            for f in self.fingers
        ]
        return np.stack(cols, axis=1) if cols else np.zeros((hi - lo, 0))

    def _evaluate_hand(self, values: np.ndarray, gaps: np.ndarray) -> tuple[bool, np.ndarray, float | None, np.ndarray]:
        """Verdict, per-sample ``q_i``, value and per-sample closeness from (n, fingers) values."""
        raise NotImplementedError


class FingertipsHolding(_HandCriterion):
    """At least ``min_fingertips`` of ``fingers`` touch the object at every sample (instantaneous).

    "The prism stays held" of the star-prism gait (§6.4.2): the fingers let go and re-touch in
    turn, so no one finger keeps contact, but the object must never be left with fewer. Contact
    is ``value > min_value`` of each finger's ``contact`` (bool), ``level`` or ``force`` signal,
    as :class:`Contact`. Closeness: the touching fingertips plus the nearest others' reach
    (``GAP_SCALE / (GAP_SCALE + gap)``, from ``gap.<finger>``), as a share of ``min_fingertips``.

    Attributes:
        fingers: the fingertips that may hold it (default all five).
        min_fingertips: the fewest that must touch at once.
        min_value: contact is a value above this.
        prefix: the signal family read, ``contact`` (default), ``level`` or ``force``.
    """

    kind: Literal["fingertips_holding"] = "fingertips_holding"
    reads: ClassVar[tuple[str, ...]] = ("contact", "level", "force")
    default_prefix: ClassVar[str] = "contact"
    min_fingertips: int = Field(ge=1, le=5)
    min_value: float = Field(default=0.0, ge=0)
    prefix: Literal["contact", "level", "force"] = "contact"

    @model_validator(mode="after")
    def _enough_fingers(self) -> FingertipsHolding:
        if self.min_fingertips > len(self.fingers):
            raise ValueError(
                f"fingertips_holding: min_fingertips {self.min_fingertips} is more than the {len(self.fingers)} "
                f"fingers {list(self.fingers)}"
            )
        return self

    @property
    def signal_names(self) -> tuple[str, ...]:
        """``<prefix>.<finger>`` of every finger."""
        return tuple(f"{self.prefix}.{f}" for f in self.fingers)

    def _evaluate_hand(self, values: np.ndarray, gaps: np.ndarray) -> tuple[bool, np.ndarray, float | None, np.ndarray]:
        touching = values > self.min_value
        count = touching.sum(axis=1)
        ok = count >= self.min_fingertips
        reach = np.where(touching, 1.0, GAP_SCALE / (GAP_SCALE + gaps))
        best = -np.sort(-reach, axis=1)[:, : self.min_fingertips]  # the nearest fingertips
        near = best.sum(axis=1) / self.min_fingertips
        return bool(ok.all()), ok, float(count.min()) if count.size else None, near

    def describe(self) -> str:
        """A short label for charts and reports."""
        return f">={self.min_fingertips} of {'/'.join(self.fingers)} on"


class ForcesWithin(_HandCriterion):
    """Every fingertip's contact force at most ``upper_n`` (and a touch at least ``lower_n``) at every sample.

    The thesis (Fig. 6.13) saw simulated contacts above 10 N, which it calls invalid for the real
    robot; this bounds the whole hand at once, where :class:`ContactForce` bounds one fingertip
    and asks it to touch. A fingertip that does not touch (force 0) meets it whatever
    ``lower_n``. Closeness: ``upper_n / force`` of the hardest-pressing fingertip above the
    bound, ``force / lower_n`` of the lightest touch below it.

    Attributes:
        fingers: the fingertips bounded (default all five).
        upper_n: largest force, N (inclusive; 10 is the thesis's invalid-contact level).
        lower_n: smallest force of a touching fingertip, N (inclusive; 0: any touch).
    """

    kind: Literal["forces_within"] = "forces_within"
    reads: ClassVar[tuple[str, ...]] = ("force",)
    default_prefix: ClassVar[str] = "force"
    upper_n: float = Field(gt=0, description="N")
    lower_n: float = Field(default=0.0, ge=0, description="N")

    @model_validator(mode="after")
    def _ordered(self) -> ForcesWithin:
        if not self.lower_n < self.upper_n:
            raise ValueError(f"forces_within: lower_n {self.lower_n!r} N must be below upper_n {self.upper_n!r} N")
        return self

    def _evaluate_hand(self, values: np.ndarray, gaps: np.ndarray) -> tuple[bool, np.ndarray, float | None, np.ndarray]:
        f = np.maximum(values, 0.0)
        light = (f > 0) & (f < self.lower_n)
        ok = ((f <= self.upper_n) & ~light).all(axis=1)
        over = np.where(f > self.upper_n, self.upper_n / np.maximum(f, 1e-12), 1.0)
        under = np.where(light, f / max(self.lower_n, 1e-12), 1.0)
        near = np.minimum(over, under).min(axis=1) if f.shape[1] else np.ones(len(f))
        return bool(ok.all()), ok, float(f.max()) if f.size else None, near

    def describe(self) -> str:
        """A short label for charts and reports."""
        low = f"{self.lower_n:g}-" if self.lower_n else "<="
        return f"forces {low}{self.upper_n:g} N"
