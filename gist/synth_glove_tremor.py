"""A second, independent generator of data-glove demonstrations: tremor bursts, hysteresis, drift.

Written from a different description of data-glove behaviour than :mod:`gist.synth`, so
that settings chosen there can be checked on data they were not tuned on:

* a 20-sensor glove of another make and another wire order: each finger sends abduction,
  MCP, PIP and DIP, little finger first, the thumb last; abduction sensors measure each
  finger's own angle to the palm (not a gap between fingers); some sensors are mounted
  reversed (negative gain), which the channel map's signs undo;
* a motion's velocity is a skewed bell (a beta density, peak in the first half, as in
  measured human reaching), its speed also varies *within* the motion (a smooth time warp);
* physiological tremor comes in bursts of 1-3 s at 8-12 Hz and 0.2-0.8 degrees on every
  joint of a finger, not as a steady hum;
* the bend sensors show hysteresis (a backlash of 0.3-1 degree: the reading follows the joint
  only once it has moved past the play) and slow drift (a few counts a minute);
* white noise of 0.3 counts, 8-bit values, per-sensor gains within +-25 %.

Ground truth: a finger's frame label is the label of its scripted motion, 9 where it has
none. Tremor, hysteresis and drift are not meta motions. Everything is seeded by one
``numpy.random.Generator``; the output is a :class:`gist.synth.SyntheticDemo`.
"""

from __future__ import annotations

import numpy as np
from scipy.special import betainc

from gist.action import FINGERS, IDLE, REVERSE_PAIRS
from gist.synth import SyntheticDemo
from gist.synth_render import frame_times, joint_amplitude, move_profile

# wire order: little finger first, thumb last; per finger abduction, MCP, PIP, DIP
SENSORS_20: tuple[str, ...] = tuple(
    f"{f}_{j}" for f in ("LF", "RF", "MF", "FF", "TH") for j in ("abd", "mcp", "pip", "dip")
)
"""Sensor names in this glove's wire order."""

# sensors mounted reversed: the raw value falls as the joint flexes
_REVERSED = frozenset({"RF_pip", "MF_mcp", "FF_abd", "TH_dip", "LF_dip"})

# label -> sign of (flexion DIP+PIP, abduction, MCP) in the thesis frame (Fig. 3.1, 3.4)
_LABEL_DIR = {
    1: (-1, 1, 1),
    2: (-1, -1, 1),
    3: (-1, -1, -1),
    4: (-1, 1, -1),
    5: (1, 1, 1),
    6: (1, -1, 1),
    7: (1, -1, -1),
    8: (1, 1, -1),
}


def channel_map() -> dict[str, tuple[tuple[int, int], ...]]:
    """Finger -> (v1 DIP, v2 PIP, v3 abduction, v4 MCP) as (column, sign), for ``gist.action``."""
    idx = {s: i for i, s in enumerate(SENSORS_20)}
    return {
        f: tuple((idx[f"{f}_{j}"], -1 if f"{f}_{j}" in _REVERSED else 1) for j in ("dip", "pip", "abd", "mcp"))
        for f in FINGERS
    }


def layout_dict() -> dict[str, object]:
    """This glove as a ``handio`` glove layout (the YAML file's content)."""
    names = {"v1": "dip", "v2": "pip", "v3": "abd", "v4": "mcp"}
    return {
        "name": "tremor_glove_20",
        "raw_bits": 8,
        "sensors": list(SENSORS_20),
        "fingers": {
            f: {v: {"sensor": f"{f}_{j}", "sign": -1 if f"{f}_{j}" in _REVERSED else 1} for v, j in names.items()}
            for f in FINGERS
        },
    }


def _profile(tau: np.ndarray, a: float, b: float, warp: float) -> np.ndarray:
    """Fraction of the motion done at normalised time ``tau``: a beta-shaped velocity under a
    smooth, monotone time warp (speed varying within the motion).
    """
    t = np.clip(tau, 0.0, 1.0)
    t = t + warp * np.sin(2 * np.pi * t) / (2 * np.pi)
    return betainc(a, b, np.clip(t, 0.0, 1.0))


def _script(
    rng: np.random.Generator, periodic: bool, n_phases: int
) -> tuple[list[tuple[str, int, float, float]], list[float], float]:
    """Motions ``(finger, label, start s, duration s)``, cycle starts and the end time.

    Periodic: a cycle of 2-3 phases is drawn once and repeated 5-8 times with pauses and a
    speed that changes per cycle. Otherwise ``n_phases`` phases of random motions.
    """
    posture = dict.fromkeys(FINGERS, 0.0)  # flexion, to keep the script within range

    def phase() -> dict[str, int]:
        fingers = [f for f in FINGERS if rng.random() < 0.7] or [str(rng.choice(FINGERS))]
        out = {}
        for f in fingers:
            lab = int(rng.integers(1, 9))
            if abs(posture[f] + _LABEL_DIR[lab][0]) > 1:
                lab = REVERSE_PAIRS[lab]
            posture[f] += _LABEL_DIR[lab][0]
            out[f] = lab
        return out

    motions: list[tuple[str, int, float, float]] = []
    starts: list[float] = []
    t = rng.uniform(0.5, 1.5)
    if periodic:
        cycle = [(phase(), rng.uniform(0.4, 0.9)) for _ in range(int(rng.integers(2, 4)))]
        # a cycle must come back to where it began: close what it opened
        for f in FINGERS:
            net = sum(_LABEL_DIR[p[f]][0] for p, _ in cycle if f in p)
            if net:
                for p, _ in cycle:
                    if f in p and _LABEL_DIR[p[f]][0] == net:
                        p[f] = REVERSE_PAIRS[p[f]]
                        break
        plan = [cycle] * int(rng.integers(5, 9))
    else:
        plan = [[(phase(), rng.uniform(0.35, 1.0))] for _ in range(n_phases)]
    for cyc in plan:
        speed = rng.lognormal(0.0, 0.2)
        starts.append(t)
        for moves, base in cyc:
            end = t
            for f, lab in moves.items():
                s = t + abs(rng.normal(0, 0.04))
                d = base * speed * rng.lognormal(0.0, 0.1)
                motions.append((f, lab, s, d))
                end = max(end, s + d)
            t = end + rng.uniform(0.05, 0.25)
        t += rng.uniform(0.3, 1.0) if periodic else rng.uniform(0.0, 1.2)
    return motions, starts, t + rng.uniform(0.8, 1.5)


def demo(
    rng: np.random.Generator, rate: float = 30.0, periodic: bool = False, n_phases: int = 6, name: str = "tremor_glove"
) -> SyntheticDemo:
    """One demonstration at ``rate`` Hz (any rate; 15-150 Hz is what gloves send)."""
    motions, starts, duration = _script(rng, periodic, n_phases)
    t = frame_times(duration, rate)
    n = t.size
    # joint angles, degrees, thesis frame: per finger (DIP, PIP, abduction, MCP)
    joint = {f: np.zeros((n, 4)) for f in FINGERS}
    truth = {f: np.full(n, IDLE, dtype=np.int8) for f in FINGERS}
    for f, lab, s, d in motions:
        amp = joint_amplitude(rng, _LABEL_DIR[lab], ((8, 20), (12, 25), (4, 10), (8, 18)))
        a = rng.uniform(1.6, 2.6)
        b = a * rng.uniform(1.2, 2.0)  # skewed: accelerate fast, brake slowly
        i0, i1 = np.searchsorted(t, (s, s + d))
        joint[f] += move_profile(n, i0, i1, _profile((t[i0:i1] - s) / d, a, b, rng.uniform(-0.5, 0.5)))[:, None] * amp
        truth[f][i0:i1] = lab
    for f in FINGERS:
        for _ in range(rng.poisson(duration / 6.0)):  # tremor bursts
            c, w = rng.uniform(0, duration), rng.uniform(1.0, 3.0)
            env = np.exp(-0.5 * ((t - c) / (w / 4)) ** 2)
            freq, a = rng.uniform(8.0, 12.0), rng.uniform(0.2, 0.8)
            joint[f] += (a * env * np.sin(2 * np.pi * freq * t))[:, None] * rng.uniform(0.5, 1.0, 4)
    angle = np.zeros((n, len(SENSORS_20)))
    for f in FINGERS:
        for k, j in enumerate(("dip", "pip", "abd", "mcp")):
            angle[:, SENSORS_20.index(f"{f}_{j}")] = joint[f][:, k]
    # hysteresis: the reading follows the joint only once it has moved past the play
    play = rng.uniform(0.3, 1.0, angle.shape[1])
    read = angle.copy()
    for i in range(1, n):
        read[i] = np.clip(read[i - 1], angle[i] - play / 2, angle[i] + play / 2)
    gain = (256.0 / 90.0) * rng.uniform(0.75, 1.25, angle.shape[1])
    gain *= np.array([-1.0 if s in _REVERSED else 1.0 for s in SENSORS_20])
    drift = rng.normal(0.0, 2.0, angle.shape[1]) / 60.0 * t[:, None]  # counts
    counts = rng.uniform(90, 165, angle.shape[1]) + gain * read + drift + rng.normal(0, 0.3, angle.shape)
    raw = np.clip(np.round(counts), 1, 255)
    contact = {f: np.zeros(n, dtype=bool) for f in FINGERS}
    return SyntheticDemo(
        name, t, raw, truth, (), np.asarray(starts if periodic else [], dtype=float), contact, 8, SENSORS_20
    )


def generate(seed: int = 0, rate: float = 30.0, periodic: bool = False, count: int = 6) -> list[SyntheticDemo]:
    """``count`` demonstrations, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    kind = "periodic" if periodic else "gist"
    return [demo(rng, rate, periodic, name=f"tremor_glove_{kind}_{i}") for i in range(count)]
