"""Extraction: criteria read from a demonstration at the action gist's stage boundaries (§4.3)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from gist.action import FINGERS, IDLE, ActionGist
from gist.state.check import stage_bounds
from gist.state.contacts import Contact, ContactChange, _touching
from gist.state.criteria import (
    OrientationKept,
    PositionKept,
    PositionVaries,
    PositionWithin,
    Rotation,
    _base,
)
from gist.state.samples import StateSamples, frame_progress
from gist.state.script import Stage, StateActionGist
from gist.state.signals import _runs, direction_labels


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


def _keep_if_holds(out: list[Any], criterion: Any, v: np.ndarray, lo: int, hi: int) -> bool:
    """Append ``criterion`` to ``out`` when it holds over frames ``lo:hi`` of ``v``; say whether it did."""
    if criterion._evaluate(v, lo, hi)[0]:
        out.append(criterion)
        return True
    return False


def _stage_criteria(samples: StateSamples, lo: int, hi: int, rules: ExtractionRules) -> list[Any]:
    out: list[Any] = []
    b = _base(lo)
    for name, sig in samples.signals.items():
        v = np.asarray(sig.values)
        sensor = sig.sensor
        if sig.kind == "distance" and v.ndim == 1:
            kept = PositionKept(
                signal=name, threshold=rules.kept_threshold_m, smooth_sigma=rules.smooth_sigma, sensor=sensor
            )
            if not _keep_if_holds(out, kept, v, lo, hi):
                labels = direction_labels(v[:hi], rules.sigma)[lo:hi]
                for pattern in (1, 2):
                    if labels.size and np.mean(labels == pattern) >= rules.min_pattern_fraction:
                        out.append(PositionVaries(signal=name, pattern=pattern, sigma=rules.sigma, sensor=sensor))
        elif sig.kind in ("image_position", "position"):
            radius = rules.image_radius if sig.kind == "image_position" else rules.position_radius_m
            norm: Literal["euclidean", "max"] = "max" if sig.kind == "image_position" else "euclidean"
            within = PositionWithin(signal=name, radius=radius, reference="stage_start", norm=norm, sensor=sensor)
            _keep_if_holds(out, within, v, lo, hi)
        elif sig.kind == "angle":
            kept_a = OrientationKept(
                signal=name, threshold_deg=rules.kept_threshold_deg, smooth_sigma=rules.smooth_sigma, sensor=sensor
            )
            _keep_if_holds(out, kept_a, v, lo, hi)
        elif sig.kind == "rotation":
            turned = float(np.degrees(v[hi - 1] - v[b]))
            if abs(turned) >= rules.min_rotation_deg:
                out.append(
                    Rotation(
                        signal=name,
                        direction="anticlockwise" if turned > 0 else "clockwise",
                        min_angle_deg=round(rules.rotation_fraction * abs(turned), 1),
                        sensor=sensor,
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
                out.append(Contact(finger=finger, touching=bool(c[0]), signal=explicit, sensor=sensor))  # type: ignore[arg-type]
            elif changes == 1:
                to = "touch" if c[-1] else "leave"
                out.append(ContactChange(finger=finger, to=to, signal=explicit, sensor=sensor))  # type: ignore[arg-type]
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
