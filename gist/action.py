"""Action gist from data-glove values: the Gaussian MRF labelling of thesis Chapter 3.

Pipeline per finger (thesis §3.3):

1. channel differences ``v_i^k = x[i] - x[i-1]`` (raw glove counts, signed by the layout),
   ``v_0 = 0``;
2. the single meta motion similarity ``I[i, j]`` of Eq. 3.1 under the conditions ``C^j`` of
   the table of Fig. 3.4 (see :func:`condition_matrix`);
3. the influence ``P[i, j] = sum_t I[t, j] G(t, i, sigma)`` of Eq. 3.2, computed as a
   truncated convolution (:func:`mrf_influence`), and ``label = argmax_j P[i, j]``
   (steps 2-3 live in :mod:`gist.mrf`);
4. a second pass for idle motion (label 9) by one of the three methods of §3.3.3;
5. runs of equal labels become :class:`MetaMotion` s.

Durations here count frames, as the thesis does for its 20 fps glove; :mod:`gist.units` states
them in seconds and degrees and derives the frame counts from a recording's rate and noise.

Everything here is pure numpy/scipy on arrays; the glove layout arrives as a plain channel map
(``handio.gloves.GloveLayout.channel_map()``), so this module knows nothing of files.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np
from scipy.ndimage import gaussian_filter1d

from gist.fingers import FINGERS
from gist.idle import (  # noqa: F401  (the idle pass of §3.3.3, re-exported here)
    IDLE,
    _runs,
    idle_mask_neighbourhood,
    idle_mask_sliding_window,
    small_amplitude_to_idle,
    still_frames,
    trim_to_still,
)
from gist.mrf import (  # noqa: F401  (Eq. 3.1-3.2, re-exported here)
    condition_matrix,
    gaussian_kernel,
    kinetic_labels,
    labels_from_influence,
    mrf_influence,
    single_similarity,
)

KINETIC_LABELS: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7, 8)
REVERSE_PAIRS: dict[int, int] = {1: 7, 7: 1, 2: 8, 8: 2, 3: 5, 5: 3, 4: 6, 6: 4, 9: 9}
"""Reverse meta motion of each label (§3.4.3): 1<->7, 2<->8, 3<->5, 4<->6; idle stays idle."""

ChannelMap = Mapping[str, Sequence[tuple[int, int] | None]]
"""finger -> (v1, v2, v3, v4), each (sensor column, sign) or None for an absent sensor."""


@dataclass(frozen=True)
class GistParams:
    """Every parameter of the extraction, with the thesis's defaults.

    Attributes:
        sigma: standard deviation of the Gaussian of Eq. 3.2, in frames; also the shortest
            motion (§3.4.1: 5 for detail, 10 or 20 for the general context).
        eps: the constant of Eq. 3.1 that keeps a matching frame's intensity above 0.
        truncate: the Gaussian is cut at ``truncate * sigma`` frames; at 8 the neglected tail
            is below 1e-14 of the peak, so the convolution equals the full sum of Eq. 3.2 to
            floating tolerance.
        idle_method: 1 sliding window (Eq. 3.4), 2 neighbourhood ratio (Eq. 3.5), 3 small
            amplitude only; method 3 also runs after 1 and 2, as the thesis says.
        threshold1: method 1: idle when more than this fraction of the window is still.
        window: method 1: the window ``d_sw``, in frames (20 at about 20 fps).
        idle_min_length: method 2: ``L_idle_min``, the shortest idle neighbourhood, in frames.
        threshold2: method 2: idle when the fraction of non-idle frames in some neighbourhood
            of ``idle_min_length`` frames around a frame is at most this (§3.3.3).
        threshold3_deg: method 3: a kinetic motion whose every channel varies less than this
            (max - min over its interval, degrees) becomes idle.
        counts_per_degree: raw glove counts per degree, used to express ``threshold3_deg`` in
            raw units; ``None`` takes the thesis's 8-bit figure (256 counts over 90 degrees,
            Chapter 4) scaled to the recording's bit depth.
        zero_tolerance: a channel counts as "still" at frame i for the idle intensity
            ``I9`` when its values over the frames ``i - still_window .. i`` span at most
            this many raw counts; 0 with ``still_window = 1`` is the thesis's ``v = 0``.
        still_window: frames looked back for the stillness test (>= 1). With
            ``zero_tolerance = 1`` and a window of a few frames, a sensor resting on a
            quantisation edge (flickering between two adjacent counts, which its noise and
            tremor make it do on most frames) counts as still, while a slow but steady
            motion of one count per frame does not; §3.3.3 asks for exactly this: "permit
            small deviations from fixed values due to the real world sensing".
        idle_channels: which of v1..v4 (1-based) must be still for ``I9``; (1, 2, 3, 4) is
            the thesis's "all of v = 0". (1, 2, 4) is a reading taken here for gloves whose
            abduction sensors read the gap between two fingers (a CyberGlove): such a sensor
            changes when *either* neighbour spreads, so a finger at rest beside a moving one
            would never be idle, and a change of v3 alone satisfies no kinetic condition
            either (those need v1 or v2 to change).
        still_smooth: standard deviation, frames, of a Gaussian smoothing of the channel
            values before the stillness test; 0 = none (the thesis). Sensor noise larger
            than a count makes every frame "moving" at a high rate, where a still window
            holds many frames; smoothing over a fixed time keeps the test a speed threshold
            (``gist.units`` sets it from the rate).
        trim_idle: methods 1 and 2: shrink each idle run to begin and end on a still frame
            (:func:`trim_to_still`); off keeps the thesis-literal masks (and the gists the
            learning stage was resolved on); ``gist.units`` turns it on.
    """

    sigma: float = 5.0
    eps: float = 0.05
    truncate: float = 8.0
    idle_method: Literal[1, 2, 3] = 2
    threshold1: float = 0.90
    window: int = 20
    idle_min_length: int = 15
    threshold2: float = 0.1
    threshold3_deg: float = 0.5
    counts_per_degree: float | None = None
    zero_tolerance: float = 0.0
    still_window: int = 1
    idle_channels: tuple[int, ...] = (1, 2, 3, 4)
    still_smooth: float = 0.0
    trim_idle: bool = False

    def __post_init__(self) -> None:
        # JSON gives lists; keep the frozen dataclass hashable and comparable
        object.__setattr__(self, "idle_channels", tuple(int(k) for k in self.idle_channels))
        checks = {
            "sigma": self.sigma > 0,
            "eps": self.eps > 0,
            "truncate": self.truncate > 0,
            "idle_method": self.idle_method in (1, 2, 3),
            "threshold1": 0 < self.threshold1 <= 1,
            "window": self.window >= 1,
            "idle_min_length": self.idle_min_length >= 1,
            "threshold2": 0 <= self.threshold2 < 1,
            "threshold3_deg": self.threshold3_deg >= 0,
            "counts_per_degree": self.counts_per_degree is None or self.counts_per_degree > 0,
            "zero_tolerance": self.zero_tolerance >= 0,
            "still_window": self.still_window >= 1,
            "still_smooth": self.still_smooth >= 0,
            "idle_channels": len(self.idle_channels) > 0 and set(self.idle_channels) <= {1, 2, 3, 4},
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"GistParams.{name}: bad value {getattr(self, name)!r}")

    @classmethod
    def best(cls, sigma: float = 5.0, idle_method: Literal[1, 2, 3] = 2) -> GistParams:
        """The settings that agree best with ground truth on the synthetic set (benchmarks/
        gist_accuracy.py): a sensor flickering between two counts is still (``zero_tolerance``
        1 over a ``still_window`` of 3 frames), and the shared abduction gap sensor does not
        keep a finger from idling (``idle_channels`` v1, v2, v4). The thesis-literal settings
        stay the defaults of :class:`GistParams`.
        """
        return cls(sigma=sigma, idle_method=idle_method, zero_tolerance=1.0, still_window=3, idle_channels=(1, 2, 4))

    def counts_per_degree_for(self, raw_bits: int) -> float:
        """Raw counts per degree for a bit depth (8 or 12), unless given explicitly."""
        if self.counts_per_degree is not None:
            return self.counts_per_degree
        return (256.0 / 90.0) * 2 ** (raw_bits - 8)


@dataclass(frozen=True)
class MetaMotion:
    """One meta motion: a run of one label on one finger (thesis §1.5 of the guide).

    Attributes:
        finger: finger code (``FINGERS``).
        label: 1..8 kinetic, 9 idle (Fig. 3.1).
        start: first frame (inclusive).
        end: last frame (inclusive).
        start_time: time of the first frame, s.
        end_time: time of the last frame, s.
        delta: change of the channels v1..v4 over the interval, raw counts, signed as in the
            layout (``x[end] - x[start - 1]``; absent channels 0).
    """

    finger: str
    label: int
    start: int
    end: int
    start_time: float
    end_time: float
    delta: tuple[float, float, float, float]

    @property
    def length(self) -> int:
        """Number of frames."""
        return self.end - self.start + 1


def _meta_motion(finger: str, k: int, m: Mapping[str, Any], n_frames: int) -> MetaMotion:
    """One motion of a gist file, checked (:meth:`ActionGist.from_dict`)."""
    where = f"ActionGist.motions.{finger}[{k}]"
    delta = tuple(float(x) for x in m["delta"])
    if len(delta) != 4 or not all(np.isfinite(delta)):
        raise ValueError(f"{where}.delta: {list(m['delta'])!r} must be 4 finite numbers (v1..v4)")
    for name in ("label", "start", "end"):
        if isinstance(m[name], bool) or not isinstance(m[name], int):
            raise ValueError(f"{where}.{name}: {m[name]!r} is not an integer")
    if not 1 <= m["label"] <= IDLE:
        raise ValueError(f"{where}.label: {m['label']!r} must be 1..{IDLE}")
    if not 0 <= m["start"] <= m["end"] < n_frames:
        raise ValueError(f"{where}: frames {m['start']!r}..{m['end']!r} are not within 0..{n_frames - 1}")
    times = (float(m["start_time"]), float(m["end_time"]))
    if not all(np.isfinite(times)) or times[1] < times[0]:
        raise ValueError(f"{where}: times {times[0]!r}..{times[1]!r} s must be finite and in order")
    motion = MetaMotion(**{**m, "delta": delta})
    if motion.finger != finger:
        raise ValueError(f"{where}.finger: {motion.finger!r}, listed under {finger!r}")
    return motion


@dataclass(frozen=True)
class ActionGist:
    """The meta motion sequences of the five fingers of one demonstration.

    Attributes:
        motions: per finger, its meta motions in time order, covering every frame.
        n_frames: number of glove frames.
        params: the extraction parameters used.
    """

    motions: dict[str, tuple[MetaMotion, ...]]
    n_frames: int
    params: GistParams = field(default_factory=GistParams)

    def frame_labels(self, finger: str) -> np.ndarray:
        """Per-frame labels of one finger (int array of ``n_frames``)."""
        out = np.zeros(self.n_frames, dtype=np.int8)
        for m in self.motions[finger]:
            out[m.start : m.end + 1] = m.label
        return out

    def sequence(self, include_idle: bool = True) -> list[MetaMotion]:
        """All fingers' motions ordered by start frame (the ``m`` of Eq. 5.1)."""
        ms = [m for f in FINGERS if f in self.motions for m in self.motions[f]]
        if not include_idle:
            ms = [m for m in ms if m.label != IDLE]
        return sorted(ms, key=lambda m: (m.start, FINGERS.index(m.finger)))

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (JSON-ready)."""
        return {
            "n_frames": self.n_frames,
            "params": asdict(self.params),
            # written out rather than dataclasses.asdict, which deep-copies every field: an
            # hour at 100 Hz holds over ten thousand motions
            "motions": {
                f: [
                    {
                        "finger": m.finger,
                        "label": m.label,
                        "start": m.start,
                        "end": m.end,
                        "start_time": m.start_time,
                        "end_time": m.end_time,
                        "delta": m.delta,
                    }
                    for m in ms
                ]
                for f, ms in self.motions.items()
            },
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ActionGist:
        """Inverse of :meth:`to_dict`.

        Checked: ``n_frames`` at least 1; fingers of :data:`FINGERS`; per finger, motions in
        time order inside ``[0, n_frames)``, not overlapping, with labels 1..9, finite times
        and four finite channel changes.

        Raises:
            ValueError: a field is missing or has a bad value (named in the message).
        """
        try:
            n_frames = data["n_frames"]
            if isinstance(n_frames, bool) or not isinstance(n_frames, int) or n_frames < 1:
                raise ValueError(f"ActionGist.n_frames: {n_frames!r} must be an integer of at least 1")
            if not isinstance(data["motions"], Mapping):
                raise ValueError("ActionGist.motions: not an object of fingers")
            motions = {}
            for f, ms in data["motions"].items():
                if f not in FINGERS:
                    raise ValueError(f"ActionGist.motions: unknown finger {f!r}; known: {list(FINGERS)}")
                motions[f] = tuple(_meta_motion(f, k, m, n_frames) for k, m in enumerate(ms))
                for k in range(1, len(ms)):
                    if motions[f][k].start <= motions[f][k - 1].end:
                        raise ValueError(
                            f"ActionGist.motions.{f}[{k}]: starts at frame {motions[f][k].start}, "
                            f"before the motion before it ends ({motions[f][k - 1].end})"
                        )
            return cls(motions, n_frames, GistParams(**data.get("params", {})))
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"ActionGist.from_dict: bad or missing field: {exc}") from exc

    def to_json(self, indent: int | None = None) -> str:
        """JSON text of :meth:`to_dict`."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> ActionGist:
        """Inverse of :meth:`to_json`."""
        return cls.from_dict(json.loads(text))


def finger_differences(raw: np.ndarray, channels: Sequence[tuple[int, int] | None]) -> tuple[np.ndarray, np.ndarray]:
    """The four signed channel values and their frame differences of one finger.

    Args:
        raw: glove values, frames x sensors (raw counts).
        channels: (v1, v2, v3, v4), each (sensor column, sign) or None.

    Returns:
        ``(x, v)``: signed values and differences, both frames x 4; ``v[0] = 0``. Both are
        stored channel by channel (transposed views of 4 x frames arrays), so that every
        filter along the frames runs along memory.
    """
    n = raw.shape[0]
    present = [(k, chan) for k, chan in enumerate(channels) if chan is not None]
    x = np.zeros((4, n))
    if present:
        ks = [k for k, _ in present]
        cols = [chan[0] for _, chan in present]
        signs = np.array([float(chan[1]) for _, chan in present])
        # one pass over the rows of raw (the four columns of a row are adjacent)
        x[ks] = raw[:, cols].T * signs[:, None]
    v = np.zeros_like(x)
    v[:, 1:] = np.diff(x, axis=1)
    return x.T, v.T


def label_finger(
    x: np.ndarray,
    v: np.ndarray,
    params: GistParams,
    raw_bits: int = 8,
    influence: np.ndarray | None = None,
    kinetic: np.ndarray | None = None,
) -> np.ndarray:
    """Per-frame labels 1..9 of one finger: kinetic pass, then the chosen idle pass.

    Args:
        x: signed channel values, frames x 4 (raw counts).
        v: their differences, frames x 4.
        params: extraction parameters.
        raw_bits: bit depth of the raw values (8 or 12), for ``threshold3_deg``.
        influence: ``P`` of Eq. 3.2 (frames x 8) if already computed from ``v``.
        kinetic: the first pass's labels (:func:`kinetic_labels` of ``v``) if already
            computed; a copy is changed, not this array.
    """
    if kinetic is not None:
        labels = kinetic.copy()
    elif influence is None:
        labels = kinetic_labels(v, params.sigma, params.eps, params.truncate)
    else:
        labels = labels_from_influence(influence)
    idle_cols = [k - 1 for k in sorted(set(params.idle_channels))]
    xi = x.T[idle_cols].T  # channel by channel in memory, as finger_differences gives x
    if params.still_smooth > 0:
        smooth = np.empty(xi.shape[::-1]).T  # the output laid out as its input
        xi = gaussian_filter1d(xi, params.still_smooth, axis=0, mode="nearest", truncate=3.0, output=smooth)
    still = still_frames(xi, params.zero_tolerance, params.still_window)
    if params.idle_method == 1:
        mask = idle_mask_sliding_window(still, params.window, params.threshold1, params.sigma, params.trim_idle)
        labels[mask] = IDLE
    elif params.idle_method == 2:
        labels[idle_mask_neighbourhood(still, params.idle_min_length, params.threshold2, params.trim_idle)] = IDLE
    threshold3 = params.threshold3_deg * params.counts_per_degree_for(raw_bits)
    return small_amplitude_to_idle(labels, x, threshold3)


def motions_from_labels(finger: str, labels: np.ndarray, x: np.ndarray, times: np.ndarray) -> tuple[MetaMotion, ...]:
    """Turn a label array into meta motions with times and channel changes."""
    starts, ends = _runs(labels)
    # every number gathered by array operations first; the loop only builds the records
    deltas = (x[ends] - x[np.maximum(starts - 1, 0)]).tolist()
    rows = zip(labels[starts].tolist(), starts.tolist(), ends.tolist(), times[starts].tolist(), times[ends].tolist())
    return tuple(MetaMotion(finger, lab, s, e, ts, te, tuple(d)) for (lab, s, e, ts, te), d in zip(rows, deltas))


def extract_action_gist(
    raw: np.ndarray,
    times: np.ndarray,
    channels: ChannelMap,
    params: GistParams | None = None,
    raw_bits: int = 8,
) -> ActionGist:
    """Extract the action gist of one demonstration (thesis Chapter 3).

    Args:
        raw: glove values, frames x sensors, raw counts.
        times: time of each frame, s (strictly increasing).
        channels: finger -> (v1, v2, v3, v4) as (sensor column, sign) or None, e.g.
            ``GloveLayout.channel_map()``.
        params: extraction parameters (defaults: the thesis's).
        raw_bits: bit depth of ``raw`` (8 or 12).

    Returns:
        The :class:`ActionGist`.

    Raises:
        ValueError: shapes disagree, a channel column is out of range, or values are not finite.
    """
    params = params or GistParams()
    raw = np.asarray(raw, dtype=float)
    times = np.asarray(times, dtype=float)
    if raw.ndim != 2 or times.shape != (raw.shape[0],):
        raise ValueError(
            f"raw must be frames x sensors and times one per frame; got raw {raw.shape}, times {times.shape}"
        )
    # a sum is one pass without a temporary; only a non-finite sum needs the search
    if not np.isfinite(raw.sum()) and not np.all(np.isfinite(raw)):
        bad = np.argwhere(~np.isfinite(raw))[0]
        raise ValueError(f"raw[{bad[0]}, {bad[1]}] is not finite: {raw[bad[0], bad[1]]!r}")
    for finger, chans in channels.items():
        if len(chans) != 4:
            raise ValueError(f"channels[{finger!r}] must have 4 entries (v1..v4), got {len(chans)}")
        for k, chan in enumerate(chans):
            if chan is not None and not 0 <= chan[0] < raw.shape[1]:
                raise ValueError(
                    f"channels[{finger!r}].v{k + 1}: column {chan[0]} out of range for {raw.shape[1]} sensors"
                )
    # one finger at a time: the temporaries (x, v, I, P: frames x 4 or 8) of one finger
    # only, so an hour at 100 Hz stays well under the memory of the raw array itself
    motions = {}
    for finger, chans in channels.items():
        x, v = finger_differences(raw, chans)
        labels = label_finger(
            x, v, params, raw_bits, kinetic=kinetic_labels(v, params.sigma, params.eps, params.truncate)
        )
        motions[finger] = motions_from_labels(finger, labels, x, times)
    return ActionGist(motions, raw.shape[0], params)
