"""Synthetic state sensors with known truth: trackers, tactile arrays and video (thesis §4.3).

Three demonstrations of Chapter 4, each written from a model of the scene, not from the
extractors:

* :func:`bottle_rotation`: a bottle turned clockwise by regrasps, seen by Polhemus-like 6-DOF
  trackers at 14 Hz on the wrist and the bottle (Fig. 4.9-4.11), with the glove demonstration
  that drives it. The wrist-bottle vector turns with the bottle but keeps its length, so the
  distance is kept while the x and y differences vary; the bottle's pitch stays put.
* :func:`prism_video`: a coloured rectangular prism turning in place in a rendered image
  sequence (640 x 480 at 5 fps by default) with skin-coloured fingertips moving over it
  (Fig. 4.12-4.13).
* :func:`star_prism_tactile`: the star prism demonstration of :func:`gist.synth.star_prism`
  with TekScan-like fingertip arrays at 500 Hz (Fig. 4.14-4.16): the thumb touches from the
  start of its motion 7 to the end of its motion 4 in every cycle, the other fingers during
  their in-contact strokes; the first finger's array is insensitive, as the thesis found.

Sensor imperfections: tracker noise, tactile cell noise, electrical spikes and lost frames,
camera noise. Everything is seeded through one ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gist.action import FINGERS
from gist.sources import accumulated_rotation, distance
from gist.sync import Stream
from gist.synth import HumanModel, Stroke, SyntheticDemo, render, star_prism

# ---------------------------------------------------------------------------------------------
# Bottle rotation with trackers


@dataclass(frozen=True)
class TrackerDemo:
    """A glove demonstration with 6-DOF tracker streams and their truth.

    Attributes:
        glove: the glove demonstration (with its own truth).
        streams: ``wrist.position``, ``bottle.position`` (m, (N, 3)) and ``bottle.euler``
            (azimuth, elevation, roll in degrees, the Polhemus order) at the tracker rate.
        true_distance: the noise-free wrist-bottle distance at the tracker times, m.
        true_rotation: the bottle's accumulated rotation about the vertical, rad (clockwise
            negative), at the tracker times.
        turning: per tracker sample, whether the bottle is being turned.
    """

    glove: SyntheticDemo
    streams: dict[str, Stream]
    true_distance: np.ndarray
    true_rotation: np.ndarray
    turning: np.ndarray

    def signals(self, min_step: float = 0.005, smooth_sigma: float = 2.0) -> dict[str, Stream]:
        """The criteria's signals from the tracker streams (:mod:`gist.sources`).

        ``wrist_bottle.distance`` (Fig. 4.9), ``wrist_bottle.difference`` (x, y, z, m),
        ``bottle.rotation`` (Eq. 4.3 on the wrist-bottle track about the vertical) and
        ``bottle.pitch`` (the tracker's elevation, rad).
        """
        wrist, bottle = self.streams["wrist.position"], self.streams["bottle.position"]
        t, rel = wrist.times, bottle.values - wrist.values
        pitch = np.radians(self.streams["bottle.euler"].values[:, 1])
        rotation = accumulated_rotation(rel, min_step=min_step, smooth_sigma=smooth_sigma)
        return {
            "wrist_bottle.distance": Stream(t, distance(wrist.values, bottle.values), "polhemus", "distance"),
            "wrist_bottle.difference": Stream(t, rel, "polhemus", "position"),
            "bottle.rotation": Stream(t, rotation, "polhemus", "rotation"),
            "bottle.pitch": Stream(t, pitch, "polhemus", "angle"),
        }


def bottle_rotation(
    rng: np.random.Generator,
    cycles: int = 5,
    turn_deg: float = 45.0,
    tracker_rate: float = 14.0,
    glove_rate: float = 20.0,
    noise_m: float = 0.0008,
    drift_m: float = 0.0,
    model: HumanModel | None = None,
) -> TrackerDemo:
    """The bottle rotation scenario (Fig. 4.9-4.11, Fig. A.6-A.7).

    Each cycle the four fingers close on the bottle and turn it clockwise by about
    ``turn_deg`` (thumb 7, first 5, middle 6, ring 5, in contact), then open and move back
    (1, 3, 4, 3). The bottle tracker sits on the bottle, ``r`` from the wrist tracker; the
    wrist-bottle vector turns with the bottle about the vertical, so x and y differences vary
    while the distance stays ``r`` (plus ``drift_m`` per second if asked for, a bottle slipping
    away from the hand).

    Args:
        rng: the random generator.
        cycles: regrasp cycles.
        turn_deg: mean rotation per cycle, degrees.
        tracker_rate: Hz (the thesis: 14).
        glove_rate: Hz.
        noise_m: tracker position noise, m (standard deviation; Polhemus: under 1 mm).
        drift_m: the distance's drift, m/s (0: the distance is kept).
        model: the glove's human model.
    """
    model = model or HumanModel()
    strokes: list[Stroke] = []
    turns: list[tuple[float, float, float]] = []
    t = rng.uniform(0.6, 1.0)
    for _ in range(cycles):
        d_turn = rng.uniform(0.9, 1.3)
        for f, label in {"TH": 7, "FF": 5, "MF": 6, "RF": 5}.items():
            strokes.append(Stroke(f, label, t + abs(rng.normal(0, 0.03)), d_turn, rng.uniform(0.8, 1.2), True))
        turns.append((t, t + d_turn, np.radians(turn_deg * rng.uniform(0.8, 1.2))))
        t += d_turn + rng.uniform(0.25, 0.4)
        d_back = rng.uniform(0.6, 0.8)
        for f, label in {"TH": 1, "FF": 3, "MF": 4, "RF": 3}.items():
            strokes.append(Stroke(f, label, t + abs(rng.normal(0, 0.03)), d_back, rng.uniform(0.8, 1.2), False))
        t += d_back + rng.uniform(0.25, 0.4)
    duration = t + 0.6
    glove = render(strokes, duration, glove_rate, rng, model, "bottle_rotation")

    ts = np.arange(int(duration * tracker_rate)) / tracker_rate
    angle = np.zeros_like(ts)
    turning = np.zeros(ts.shape, dtype=bool)
    for start, stop, amount in turns:
        tau = np.clip((ts - start) / (stop - start), 0, 1)
        angle -= amount * tau**3 * (10 - 15 * tau + 6 * tau**2)  # clockwise: negative
        turning |= (ts > start) & (ts < stop)
    r = 0.11 + drift_m * ts
    phi0 = rng.uniform(0, 2 * np.pi)
    wrist = np.array([0.30, 0.05, 0.20]) + np.cumsum(rng.normal(0, 0.0002, (len(ts), 3)), axis=0)
    rel = np.stack([r * np.cos(phi0 + angle), r * np.sin(phi0 + angle), np.full_like(ts, -0.03)], axis=1)
    bottle = wrist + rel
    pitch = 8.0 + rng.normal(0, 0.3, len(ts))
    azimuth = np.degrees(phi0 + angle) + rng.normal(0, 0.5, len(ts))
    azimuth = (azimuth + 180) % 360 - 180  # the tracker reports -180..180
    euler = np.stack([azimuth, pitch, rng.normal(0, 0.3, len(ts))], axis=1)
    streams = {
        "wrist.position": Stream(ts, wrist + rng.normal(0, noise_m, wrist.shape), "polhemus", "position"),
        "bottle.position": Stream(ts, bottle + rng.normal(0, noise_m, bottle.shape), "polhemus", "position"),
        "bottle.euler": Stream(ts, euler, "polhemus", "angle"),
    }
    true_distance = np.linalg.norm(rel, axis=1)
    return TrackerDemo(glove, streams, true_distance, angle, turning)


# ---------------------------------------------------------------------------------------------
# Rectangular prism in a video


@dataclass(frozen=True)
class VideoDemo:
    """A rendered image sequence of a tracked object, with its truth.

    Attributes:
        frames: BGR images, uint8, (H, W, 3) each.
        times: frame times, s.
        centres: the prism's true centre per frame, normalised (x / W, y / H).
        initial_window: the prism's bounding box in the first frame, pixels (x, y, w, h): the
            region a person would assign by hand.
    """

    frames: list[np.ndarray]
    times: np.ndarray
    centres: np.ndarray
    initial_window: tuple[int, int, int, int]


def _hsv_to_bgr(h: float, s: float, v: float) -> np.ndarray:
    """One colour, hue in degrees 0..360, s and v in 0..1, as BGR 0..255."""
    c = v * s
    x = c * (1 - abs((h / 60) % 2 - 1))
    m = v - c
    r, g, b = [(c, x, 0), (x, c, 0), (0, c, x), (0, x, c), (x, 0, c), (c, 0, x)][int(h // 60) % 6]
    return np.array([(b + m) * 255, (g + m) * 255, (r + m) * 255])


def prism_video(
    rng: np.random.Generator,
    n_frames: int = 40,
    size: tuple[int, int] = (640, 480),
    rate: float = 5.0,
    wobble: float = 0.015,
    drift: float = 0.0,
    turns: float = 0.5,
) -> VideoDemo:
    """A blue rectangular prism turned in place by skin-coloured fingertips (Fig. 4.12).

    The prism's centre wobbles by about ``wobble`` of the image (the thesis's prism moved less
    than 5 %) and, if asked, drifts by ``drift`` of the image width over the sequence; its
    outline turns by ``turns`` revolutions. Three fingertips (skin hue, low saturation) circle
    over its edges; the background is a grey texture with noise.

    Args:
        rng: the random generator.
        n_frames: images.
        size: (width, height), pixels.
        rate: frames per second.
        wobble: amplitude of the centre's wobble, fraction of the image.
        drift: drift of the centre to the right over the sequence, fraction of the width.
        turns: revolutions of the prism over the sequence.
    """
    w, h = size
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    background = 110 + 25 * np.sin(xx / 37.0) * np.cos(yy / 23.0)
    blue = _hsv_to_bgr(220, 0.85, 0.8)
    skin = _hsv_to_bgr(25, 0.35, 0.85)
    half = np.array([0.11 * w, 0.07 * w])
    base = np.array([0.45, 0.5]) * [w, h]
    frames, centres = [], []
    phase = rng.uniform(0, 2 * np.pi, 2)
    for k in range(n_frames):
        s = k / max(n_frames - 1, 1)
        centre = base + np.array(
            [
                wobble * w * np.sin(2 * np.pi * 1.3 * s + phase[0]) + drift * w * s,
                wobble * h * np.sin(2 * np.pi * 0.9 * s + phase[1]),
            ]
        )
        theta = 2 * np.pi * turns * s
        c, si = np.cos(theta), np.sin(theta)
        u = (xx - centre[0]) * c + (yy - centre[1]) * si
        v = -(xx - centre[0]) * si + (yy - centre[1]) * c
        prism = (np.abs(u) <= half[0]) & (np.abs(v) <= half[1])
        img = np.repeat(background[..., None], 3, axis=2)
        shade = 0.85 + 0.15 * (u / half[0])  # a lit face, not a flat sticker
        img[prism] = blue * shade[prism][:, None]
        for j in range(3):
            a = 2 * np.pi * (j / 3 + 0.3 * s)
            tip = centre + 1.15 * half[0] * np.array([np.cos(a), np.sin(a)])
            finger = (xx - tip[0]) ** 2 + (yy - tip[1]) ** 2 <= (0.035 * w) ** 2
            img[finger] = skin
        img += rng.normal(0, 4, img.shape)
        frames.append(np.clip(img, 0, 255).astype(np.uint8))
        centres.append(centre / [w, h])
    # at frame 0 the prism is upright, so its box is the outline itself
    cx, cy = centres[0][0] * w, centres[0][1] * h
    window = (int(cx - half[0]), int(cy - half[1]), int(2 * half[0]), int(2 * half[1]))
    return VideoDemo(frames, np.arange(n_frames) / rate, np.array(centres), window)


# ---------------------------------------------------------------------------------------------
# Star prism with tactile arrays


@dataclass(frozen=True)
class TactileDemo:
    """A glove demonstration with fingertip tactile arrays and their truth.

    Attributes:
        glove: the glove demonstration.
        times: the arrays' sample times, s.
        arrays: finger -> (N, rows * cols) cell values (bytes 0..255 as floats; NaN for a frame
            the logger lost).
        true_contact: finger -> per tactile sample, the finger touches the object.
        sensitivity: finger -> the array's gain (the first finger's is low).
    """

    glove: SyntheticDemo
    times: np.ndarray
    arrays: dict[str, np.ndarray]
    true_contact: dict[str, np.ndarray]
    sensitivity: dict[str, float] = field(default_factory=dict)

    def true_contact_at(self, times: np.ndarray) -> dict[str, np.ndarray]:
        """The true contact at other times (the glove's frames): the nearest tactile sample."""
        idx = np.clip(np.round(np.asarray(times) * self.rate).astype(int), 0, len(self.times) - 1)
        return {f: c[idx] for f, c in self.true_contact.items()}

    @property
    def rate(self) -> float:
        """The arrays' sample rate, Hz."""
        return 1.0 / float(self.times[1] - self.times[0])


def _thumb_contact_spans(strokes: tuple[Stroke, ...]) -> list[tuple[float, float]]:
    """The thumb touches from the start of each motion 7 to the end of the next motion 4."""
    th = sorted((s for s in strokes if s.finger == "TH"), key=lambda s: s.start)
    spans = []
    for i, s in enumerate(th):
        if s.label == 7:
            end = next((n.start + n.duration for n in th[i + 1 :] if n.label == 4), s.start + s.duration)
            spans.append((s.start, end))
    return spans


def star_prism_tactile(
    rng: np.random.Generator,
    glove_rate: float = 25.0,
    tactile_rate: float = 500.0,
    cells: tuple[int, int] = (4, 4),
    spike_rate: float = 0.01,
    lost_rate: float = 0.01,
    model: HumanModel | None = None,
) -> TactileDemo:
    """The star prism demonstration with TekScan-like fingertip arrays (Fig. 4.14-4.16).

    Each fingertip array has ``rows x cols`` cells; a touch presses a blob of cells that rises
    and falls over 20-40 ms with a pressure varying along the touch. Cell noise is white, a
    fraction ``spike_rate`` of samples carries an electrical spike on a few cells, and a
    fraction ``lost_rate`` of frames is lost (NaN), in bursts. The first finger's array has a
    low gain, so most of its touches stay below the contact threshold (Fig. 4.15: "only one
    contact survives").

    Args:
        rng: the random generator.
        glove_rate: the glove's rate, Hz (the thesis: 25).
        tactile_rate: the arrays' rate, Hz (TekScan: 500).
        cells: (rows, cols) per fingertip.
        spike_rate: share of samples with a spike.
        lost_rate: share of frames lost.
        model: the glove's human model.
    """
    glove = star_prism(rng, rate=glove_rate, model=model)
    duration = float(glove.times[-1]) + 1.0 / glove_rate
    t = np.arange(int(duration * tactile_rate)) / tactile_rate
    spans: dict[str, list[tuple[float, float]]] = {f: [] for f in FINGERS}
    spans["TH"] = _thumb_contact_spans(glove.strokes)
    for s in glove.strokes:
        if s.contact and s.finger != "TH":
            spans[s.finger].append((s.start + 0.05, s.start + s.duration))
    sensitivity = {"TH": 1.0, "FF": 0.2, "MF": 0.8, "RF": 0.8, "LF": 1.0}
    rows, cols = cells
    yy, xx = np.mgrid[0:rows, 0:cols]
    arrays, truth = {}, {}
    for f in FINGERS:
        pressure = np.zeros_like(t)
        contact = np.zeros(t.shape, dtype=bool)
        for start, stop in spans[f]:
            ramp = rng.uniform(0.02, 0.04)
            rise = np.clip((t - start) / ramp, 0, 1) * np.clip((stop - t) / ramp, 0, 1)
            level = rng.uniform(0.6, 1.0) * (1 + 0.3 * np.sin(2 * np.pi * rng.uniform(0.5, 2) * (t - start)))
            pressure = np.maximum(pressure, rise * level)
            contact |= (t >= start) & (t < stop)
        cy, cx = rng.uniform(1, rows - 2), rng.uniform(1, cols - 2)
        blob = np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / 2.0).reshape(-1)
        frames = 40.0 * sensitivity[f] * pressure[:, None] * blob[None, :]
        frames += np.abs(rng.normal(0, 1.5, frames.shape))
        spikes = rng.random(len(t)) < spike_rate
        frames[spikes] += (rng.random((int(spikes.sum()), rows * cols)) < 0.4) * rng.uniform(80, 200)
        lost = np.zeros(len(t), dtype=bool)
        for first in np.flatnonzero(rng.random(len(t)) < lost_rate / 5):
            lost[first : first + int(rng.integers(1, 10))] = True
        frames = np.clip(np.round(frames), 0, 255)
        frames[lost] = np.nan
        arrays[f] = frames
        truth[f] = contact
    return TactileDemo(glove, t, arrays, truth, sensitivity)
