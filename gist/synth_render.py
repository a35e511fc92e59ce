"""The model behind :mod:`gist.synth`: strokes, the human, the glove, and the rendering of a
script into raw counts with per-frame ground truth (thesis Chapters 3 and 5).

The generator is written from a model of finger motion, not from the extractor:

* a *script* of :class:`Stroke` s says which finger performs which meta motion when; a stroke
  moves the finger's four joints with minimum-jerk profiles in the directions its label
  stands for (Fig. 3.1): flexion (DIP, PIP) closes or opens, the abduction and MCP joints
  take the label's quadrant; the DIP sometimes moves against the PIP, as fingertips do on an
  object (§3.3.1);
* joints become raw sensor counts the way a CyberGlove measures them: the abduction sensors
  read the *gap between neighbouring fingers* (so one finger's spread shows on its
  neighbour's channel, the limitation the thesis accepts), each sensor has its own gain and
  offset, white noise, and values are quantised to 8 bits (1..255) or 12 bits (1..4094);
* the human adds 8-12 Hz tremor, short spurious twitches, pressure jumps of the flexion
  sensors at touch onset, idle pauses and speed variation between strokes and cycles.

Ground truth is the script, read the way the glove can see it: frame label = the label of the
stroke active on that finger, 9 where none is, except that the abduction half of a stroke's
quadrant is the sign of the change of the finger's (noise-free) v3 channel, which for a
CyberGlove is a gap between two fingers (:func:`_sensed_label`). A finger that keeps still
while its neighbour moves the shared gap sensor stays idle in the truth. Idle pauses shorter
than the shortest idle motion are not idle motions in the thesis's sense
(:meth:`SyntheticDemo.truth_for`). Twitches, tremor and jumps are not meta motions of the
demonstration, so they do not change the ground truth. Everything is seeded through one
``numpy.random.Generator``.

Split from :mod:`gist.synth` (which keeps the thesis's scenarios and re-exports every public
name here).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gist.action import FINGERS, IDLE

SENSORS_22: tuple[str, ...] = (
    "G_ThumbRotate",
    "G_ThumbMPJ",
    "G_ThumbIJ",
    "G_ThumbAb",
    "G_IndexMPJ",
    "G_IndexPIJ",
    "G_IndexDIJ",
    "G_MiddleMPJ",
    "G_MiddlePIJ",
    "G_MiddleDIJ",
    "G_MiddleIndexAb",
    "G_RingMPJ",
    "G_RingPIJ",
    "G_RingDIJ",
    "G_RingMiddleAb",
    "G_PinkieMPJ",
    "G_PinkiePIJ",
    "G_PinkieDIJ",
    "G_PinkieRingAb",
    "G_PalmArch",
    "G_WristPitch",
    "G_WristYaw",
)
"""The CyberGlove 22-sensor wire order (CyberGlove III User and Programmer Guide, App. C), as in cyberglove_22.yaml."""

# Label -> direction of (v1 DIP, v2 PIP, v3 abduction, v4 MCP) in the thesis frame.
_DIRECTIONS: dict[int, tuple[int, int, int, int]] = {
    1: (-1, -1, +1, +1),
    2: (-1, -1, -1, +1),
    3: (-1, -1, -1, -1),
    4: (-1, -1, +1, -1),
    5: (+1, +1, +1, +1),
    6: (+1, +1, -1, +1),
    7: (+1, +1, -1, -1),
    8: (+1, +1, +1, -1),
}

# Typical stroke amplitude per thesis channel (v1..v4), degrees: thumb, then the fingers.
_AMPLITUDE_DEG = {"TH": (14.0, 18.0, 10.0, 9.0), "other": (16.0, 22.0, 6.0, 15.0)}


@dataclass(frozen=True)
class Stroke:
    """One scripted meta motion.

    Attributes:
        finger: finger code.
        label: meta motion 1..8.
        start: start time, s.
        duration: duration, s.
        scale: amplitude factor (1 = typical amplitude).
        contact: the finger touches the object during this stroke.
    """

    finger: str
    label: int
    start: float
    duration: float
    scale: float = 1.0
    contact: bool = False


@dataclass(frozen=True)
class HumanModel:
    """Sensing and human imperfections; defaults follow the thesis's descriptions (§3.3).

    Attributes:
        raw_bits: 8 (values 1..255) or 12 (CyberGlove III, 1..4094).
        counts_per_degree: mean sensor gain for 8 bits (256 counts over 90 degrees, Chapter 4);
            scaled by 16 for 12 bits.
        gain_spread: relative spread of the per-sensor gain.
        noise_counts: white sensor noise, standard deviation, counts at 8 bits.
        tremor_deg: mean tremor amplitude, degrees (log-normally spread per finger).
        tremor_hz: tremor frequency range, Hz.
        twitch_rate_hz: spurious twitches per second per finger.
        twitch_deg: twitch amplitude range, degrees.
        twitch_s: twitch duration range, s.
        touch_jump_counts: range of the flexion sensors' pressure jump at touch onset, counts
            at 8 bits (held while in contact).
        contra_dip_probability: chance that a stroke's DIP moves against its PIP.
        speed_spread: log-normal spread of stroke durations (speed variation).
        tactile_flicker: probability per frame of a wrong tactile contact reading.
        tactile_latency_s: range of the delay of the tactile contact onset after the stroke.
        stiffness_deg: how far from rest, degrees, a joint gets before its strokes in that
            direction shrink by a factor e (factor kept within 0.4..2.5; see :func:`render`).
        sensed_min_deg: ground truth only: a stroke whose v3 channel (an abduction gap)
            changes by less than this, degrees, keeps its scripted quadrant (see
            :func:`_sensed_label`); 0.5 is the thesis's threshold3.
    """

    raw_bits: int = 8
    counts_per_degree: float = 256.0 / 90.0
    gain_spread: float = 0.2
    noise_counts: float = 0.08
    tremor_deg: float = 0.04
    tremor_hz: tuple[float, float] = (8.0, 12.0)
    twitch_rate_hz: float = 0.15
    twitch_deg: tuple[float, float] = (1.0, 2.5)
    twitch_s: tuple[float, float] = (0.08, 0.2)
    touch_jump_counts: tuple[float, float] = (2.0, 5.0)
    contra_dip_probability: float = 0.15
    speed_spread: float = 0.15
    tactile_flicker: float = 0.03
    tactile_latency_s: tuple[float, float] = (0.0, 0.1)
    stiffness_deg: float = 15.0
    sensed_min_deg: float = 0.5


@dataclass(frozen=True)
class SyntheticDemo:
    """A synthetic recording with its ground truth.

    Attributes:
        name: scenario name.
        times: frame times, s.
        raw: raw counts, frames x 22 (``SENSORS_22`` order).
        truth: finger -> per-frame true label (1..9).
        strokes: the script.
        cycle_starts: true cycle (or trial) start times, s; empty for non-periodic scenarios.
        contact: finger -> per-frame tactile contact reading (with sensor errors).
        raw_bits: bit depth of ``raw``.
        sensor_names: column names of ``raw``.
    """

    name: str
    times: np.ndarray
    raw: np.ndarray
    truth: dict[str, np.ndarray]
    strokes: tuple[Stroke, ...]
    cycle_starts: np.ndarray
    contact: dict[str, np.ndarray]
    raw_bits: int = 8
    sensor_names: tuple[str, ...] = field(default=SENSORS_22)

    @property
    def rate(self) -> float:
        """Frame rate, Hz."""
        return 1.0 / float(np.median(np.diff(self.times)))

    def truth_for(self, min_idle_frames: float) -> dict[str, np.ndarray]:
        """Ground truth under the thesis's definition of an idle motion.

        §3.3.3: an idle section shorter than the shortest motion (``sigma`` for method 1,
        ``L_idle_min`` for method 2) "should be considered as not idle": the finger moved,
        stopped briefly and moved on, and the pause belongs to the motions around it. Such a
        pause is split at its middle between the strokes before and after it (at either end
        of the recording it goes to its one neighbour). :attr:`truth` itself keeps every
        pause, however short.

        Args:
            min_idle_frames: the shortest idle motion, frames.

        Returns:
            finger -> per-frame label (1..9).
        """
        out = {}
        for f, labels in self.truth.items():
            lab = labels.copy()
            change = np.flatnonzero(lab[1:] != lab[:-1]) + 1
            starts, ends = np.r_[0, change], np.r_[change, lab.size]
            for a, b in zip(starts.tolist(), ends.tolist()):
                if lab[a] != IDLE or b - a >= min_idle_frames or (a == 0 and b == lab.size):
                    continue
                mid = a if a == 0 else b if b == lab.size else (a + b) // 2
                lab[a:mid] = labels[a - 1] if a > 0 else labels[b]
                lab[mid:b] = labels[b] if b < lab.size else labels[a - 1]
            out[f] = lab
        return out


_ABDUCTION_GAPS: dict[str, tuple[tuple[str, float], ...]] = {
    "TH": (("TH", 1.0),),
    "FF": (("FF", 1.0), ("MF", -1.0)),
    "MF": (("MF", 1.0), ("FF", -1.0)),
    "RF": (("RF", 1.0), ("MF", -1.0)),
    "LF": (("LF", 1.0), ("RF", -1.0)),
}
"""What each finger's v3 channel reads, as signed own abduction angles, through the
cyberglove_22 layout: the thumb has its own rotation sensor; FF and MF share the index-middle
gap (MF with the sign flipped), RF and LF read the gap to their thumb-side neighbour."""


def _sensed_abduction(joints: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Noise-free v3 reading of every finger (degrees, frames), from the strokes' joints."""
    return {f: np.sum([sign * joints[g][:, 2] for g, sign in gaps], axis=0) for f, gaps in _ABDUCTION_GAPS.items()}


def _sensed_label(label: int, sensed_v3: np.ndarray, min_change_deg: float) -> int:
    """The meta motion the glove can see for a stroke of ``label``.

    The thesis defines a meta motion on the glove channels (Eq. 3.1, Fig. 3.4), and a
    CyberGlove's abduction sensor reads the gap to a neighbour (the limitation §3.3.1
    accepts): when both fingers spread the same way, the gap may close while the finger
    opens outwards. The quadrant's v3 half is therefore taken from the net change of the
    finger's noise-free v3 channel over the stroke, unless that change is below
    ``min_change_deg`` (too small for the glove to tell), in which case the scripted
    direction stays.
    """
    change = float(sensed_v3[-1] - sensed_v3[0]) if sensed_v3.size else 0.0
    _, d2, d3, d4 = _DIRECTIONS[label]
    if abs(change) >= min_change_deg:
        d3 = 1 if change > 0 else -1
    return next(lab for lab, d in _DIRECTIONS.items() if d[1:] == (d2, d3, d4))


def _min_jerk(tau: np.ndarray) -> np.ndarray:
    t = np.clip(tau, 0.0, 1.0)
    return t**3 * (10 - 15 * t + 6 * t**2)


def frame_times(duration: float, rate: float) -> np.ndarray:
    """The frame times of a recording ``duration`` s long at ``rate`` Hz, s from 0."""
    return np.arange(int(round(duration * rate))) / rate


def joint_amplitude(
    rng: np.random.Generator, direction: tuple[int, int, int], ranges: tuple[tuple[float, float], ...]
) -> np.ndarray:
    """One move's peak excursion per joint (DIP, PIP, abduction, MCP), deg.

    Args:
        rng: draws one magnitude per joint, in that order.
        direction: the move's sign of flexion (DIP and PIP), abduction and MCP flexion (-1, 0, 1).
        ranges: the (low, high) magnitude of each of the four joints, deg.
    """
    flex, abd, mcp = direction
    signs = (flex, flex, abd, mcp)
    return np.array([sign * rng.uniform(lo, hi) for sign, (lo, hi) in zip(signs, ranges)])


def move_profile(n: int, i0: int, i1: int, ramp: np.ndarray) -> np.ndarray:
    """A move's progress over ``n`` frames: 0 before frame ``i0``, ``ramp`` up to ``i1``, then 1."""
    prof = np.ones(n)
    prof[:i0] = 0.0
    prof[i0:i1] = ramp
    return prof


def render(
    strokes: list[Stroke] | tuple[Stroke, ...],
    duration: float,
    rate: float,
    rng: np.random.Generator,
    model: HumanModel | None = None,
    name: str = "custom",
    cycle_starts: np.ndarray | None = None,
) -> SyntheticDemo:
    """Render a stroke script into raw glove counts, ground truth and tactile contact.

    Args:
        strokes: the script (strokes of one finger must not overlap).
        duration: recording length, s.
        rate: glove frame rate, Hz.
        rng: the random generator (all randomness comes from it).
        model: sensing and human imperfections.
        name: scenario name.
        cycle_starts: true cycle start times, s, if the scenario is periodic.

    Raises:
        ValueError: overlapping strokes on one finger, or a label outside 1..8.
    """
    model = model or HumanModel()
    t = frame_times(duration, rate)
    n = t.size
    joints = {f: np.zeros((n, 4)) for f in FINGERS}  # thesis frame v1..v4, degrees
    truth = {f: np.full(n, IDLE, dtype=np.int8) for f in FINGERS}
    contact_true = {f: np.zeros(n, dtype=bool) for f in FINGERS}
    onsets: dict[str, list[tuple[int, int]]] = {f: [] for f in FINGERS}
    last_end = dict.fromkeys(FINGERS, -np.inf)
    steps = {f: np.zeros((n + 1, 4)) for f in FINGERS}  # stroke amplitudes held after each end
    spans: list[tuple[Stroke, slice]] = []
    posture = {f: np.zeros(4) for f in FINGERS}  # joints at the end of the last stroke, degrees
    for s in sorted(strokes, key=lambda s: (s.finger, s.start)):
        if s.label not in _DIRECTIONS:
            raise ValueError(f"Stroke.label: {s.label!r} is not a kinetic meta motion 1..8")
        if s.start < last_end[s.finger] - 1e-9:
            raise ValueError(f"Stroke at {s.start:.3f} s overlaps the previous one on {s.finger}")
        last_end[s.finger] = s.start + s.duration
        direction = np.array(_DIRECTIONS[s.label])
        amp = np.array(_AMPLITUDE_DEG["TH" if s.finger == "TH" else "other"])
        amp = amp * s.scale * rng.uniform(0.7, 1.3, 4) * direction
        # joint stiffness: a joint moves less the further it already is from rest in the
        # stroke's direction and more on its way back, so a cycle whose closings and
        # openings do not cancel settles instead of drifting into the sensor's end stops
        amp *= np.clip(np.exp(-direction * posture[s.finger] / model.stiffness_deg), 0.4, 2.5)
        if rng.random() < model.contra_dip_probability:
            amp[0] *= -0.3
        posture[s.finger] += amp
        # the profile is 0 before the stroke and 1 after it: only its own frames are
        # evaluated, the held amplitude is added once at the end through a cumulative sum
        i0, i1 = np.searchsorted(t, (s.start, s.start + s.duration), side="left")
        joints[s.finger][i0:i1] += _min_jerk((t[i0:i1] - s.start) / s.duration)[:, None] * amp
        steps[s.finger][i1] += amp
        spans.append((s, slice(i0, i1)))
        if s.contact:
            lag = rng.uniform(*model.tactile_latency_s)
            c0, c1 = np.searchsorted(t, (s.start + lag, s.start + s.duration), side="left")
            contact_true[s.finger][c0:c1] = True
            if c1 > c0:
                onsets[s.finger].append((int(c0), int(c1) - 1))
    for f in FINGERS:
        joints[f] += np.cumsum(steps[f], axis=0)[:n]

    sensed = _sensed_abduction(joints)
    for s, inside in spans:
        truth[s.finger][inside] = _sensed_label(s.label, sensed[s.finger][inside], model.sensed_min_deg)

    for f in FINGERS:
        # tremor: 8-12 Hz, amplitude varying slowly, independent phase per joint
        freq = rng.uniform(*model.tremor_hz)
        tremor_amp = model.tremor_deg * rng.lognormal(0.0, 0.5)
        envelope = 1.0 + 0.5 * np.sin(2 * np.pi * rng.uniform(0.05, 0.3) * t + rng.uniform(0, 6.3))
        phases = rng.uniform(0, 2 * np.pi, 4)
        joints[f] += tremor_amp * envelope[:, None] * np.sin(2 * np.pi * freq * t[:, None] + phases)
        # twitches: short out-and-back bumps on a few joints. Each bump is evaluated only
        # within 8 of its standard deviations (beyond, it is below 1e-13 of its peak), so an
        # hour-long recording costs O(twitches), not O(twitches x frames).
        for _ in range(rng.poisson(model.twitch_rate_hz * duration)):
            centre = rng.uniform(0, duration)
            width = rng.uniform(*model.twitch_s) / 2
            which = rng.random(4) < 0.5
            which[rng.integers(4)] = True
            size = rng.uniform(*model.twitch_deg, 4) * rng.choice([-1, 1], 4) * which
            lo = max(0, int(np.floor((centre - 4 * width) * rate)))
            hi = min(n, int(np.ceil((centre + 4 * width) * rate)) + 1)
            bump = np.exp(-0.5 * ((t[lo:hi] - centre) / (width / 2)) ** 2)
            joints[f][lo:hi] += bump[:, None] * size

    # physical joints -> sensors (22 order); abduction sensors read gaps between fingers
    own_abd = {f: joints[f][:, 2] for f in FINGERS}
    th = joints["TH"]
    angle = np.zeros((n, 22))
    angle[:, 0], angle[:, 1], angle[:, 2], angle[:, 3] = th[:, 2], th[:, 1], th[:, 0], -th[:, 3]
    for f, (mpj, pij, dij) in {"FF": (4, 5, 6), "MF": (7, 8, 9), "RF": (11, 12, 13), "LF": (15, 16, 17)}.items():
        angle[:, mpj], angle[:, pij], angle[:, dij] = joints[f][:, 3], joints[f][:, 1], joints[f][:, 0]
    angle[:, 10] = own_abd["FF"] - own_abd["MF"]
    angle[:, 14] = own_abd["MF"] - own_abd["RF"]
    angle[:, 18] = own_abd["RF"] - own_abd["LF"]
    # palm arch and wrist drift slowly
    for col in (19, 20, 21):
        angle[:, col] = np.cumsum(rng.normal(0, 0.05, n))

    scale_bits = 2 ** (model.raw_bits - 8)
    raw_max = 255 if model.raw_bits == 8 else 4094
    gain = model.counts_per_degree * scale_bits * rng.uniform(1 - model.gain_spread, 1 + model.gain_spread, 22)
    offset = rng.uniform(0.35, 0.65, 22) * raw_max
    counts = offset + gain * angle + rng.normal(0, model.noise_counts * scale_bits, (n, 22))
    flex_cols = {"TH": (1, 2), "FF": (5, 6), "MF": (8, 9), "RF": (12, 13), "LF": (16, 17)}
    for f, touches in onsets.items():
        for on, off in touches:
            col = flex_cols[f][int(rng.integers(2))]
            counts[on : off + 1, col] += rng.uniform(*model.touch_jump_counts) * scale_bits
    raw = np.clip(np.round(counts), 1, raw_max)

    contact = {}
    for f in FINGERS:
        flicker = rng.random(n) < model.tactile_flicker
        contact[f] = contact_true[f] ^ flicker
    return SyntheticDemo(
        name,
        t,
        raw,
        truth,
        tuple(strokes),
        np.asarray(cycle_starts if cycle_starts is not None else [], dtype=float),
        contact,
        model.raw_bits,
    )


def _dur(rng: np.random.Generator, base: float, model: HumanModel) -> float:
    return base * rng.lognormal(0.0, model.speed_spread)


def _phase(
    rng: np.random.Generator,
    model: HumanModel,
    t0: float,
    moves: dict[str, int],
    base: float,
    contact: bool = False,
    jitter: float = 0.05,
    scale: float = 1.0,
) -> tuple[list[Stroke], float]:
    """Several fingers making one move together (start jitter per finger); returns the end."""
    out, end = [], t0
    for f, label in moves.items():
        start = t0 + abs(rng.normal(0, jitter))
        d = _dur(rng, base, model)
        out.append(Stroke(f, label, start, d, scale * rng.uniform(0.8, 1.2), contact))
        end = max(end, start + d)
    return out, end
