"""A third, independent generator: cross-talk, touch jumps, twitches, a 12-bit gap-sensor glove.

Written from yet another description of data-glove behaviour, for cross-validation of the
settings chosen on :mod:`gist.synth`:

* a 22-sensor, 12-bit glove (values 1..4094) whose sensors arrive grouped by joint type (all
  MCPs, then all PIPs, all DIPs, the abduction gaps, the thumb, the wrist), another wire
  order than the CyberGlove's; abduction sensors read the gap between neighbouring fingers;
* cross-talk: a bend sensor's strain leaks into the neighbouring abduction gap sensor (8-15 %
  of the MCP flexion of both fingers beside the gap) and into the next finger's MCP (3-6 %);
* motions have trapezoidal velocity (constant acceleration, cruise, constant braking) with a
  duration drawn per motion (0.25-1.4 s) and a cruise share that varies, so speed differs
  within and between motions;
* a fingertip touching an object makes its flexion sensors jump by 1-3 degrees within two
  frames, the jump then creeping back by half over about half a second;
* short twitches (0.05-0.15 s, 0.5-2 degrees, out and back) a few times a minute;
* white noise of 1.5-3 counts (12 bits), gains per sensor within +-20 %.

Ground truth: the scripted motion's label, with the abduction half of the quadrant read the
way this glove sees it: the sign of the net change of the finger's noise-free gap channel
over the motion, where that change is at least one degree (else the scripted direction).
A finger without a scripted motion is idle (9); cross-talk, jumps and twitches are not meta
motions.
"""

from __future__ import annotations

import numpy as np

from gist.action import FINGERS, IDLE, REVERSE_PAIRS
from gist.synth import SyntheticDemo
from gist.synth_render import frame_times, joint_amplitude, move_profile

_OTHERS = ("FF", "MF", "RF", "LF")
SENSORS_J22: tuple[str, ...] = (
    *(f"mcp_{f}" for f in _OTHERS),
    *(f"pip_{f}" for f in _OTHERS),
    *(f"dip_{f}" for f in _OTHERS),
    "gap_FF_MF",
    "gap_MF_RF",
    "gap_RF_LF",
    "th_rot",
    "th_mcp",
    "th_ip",
    "th_abd",
    "palm",
    "wrist_flex",
    "wrist_dev",
)
"""Sensor names in this glove's wire order."""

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
"""label -> sign of (flexion, abduction towards the thumb, MCP), thesis frame."""

# v3 of each finger: (gap sensor, sign); v3 > 0 = towards the thumb side
_V3 = {
    "TH": ("th_rot", 1),
    "FF": ("gap_FF_MF", 1),
    "MF": ("gap_FF_MF", -1),
    "RF": ("gap_MF_RF", -1),
    "LF": ("gap_RF_LF", -1),
}


def _chan(f: str) -> tuple[tuple[str, int], ...]:
    if f == "TH":
        return (("th_ip", 1), ("th_mcp", 1), _V3["TH"], ("th_abd", -1))
    return ((f"dip_{f}", 1), (f"pip_{f}", 1), _V3[f], (f"mcp_{f}", 1))


def channel_map() -> dict[str, tuple[tuple[int, int], ...]]:
    """Finger -> (v1, v2, v3, v4) as (column, sign)."""
    return {f: tuple((SENSORS_J22.index(s), sign) for s, sign in _chan(f)) for f in FINGERS}


def layout_dict() -> dict[str, object]:
    """This glove as a ``handio`` glove layout (the YAML file's content)."""
    return {
        "name": "contact_glove_22",
        "raw_bits": 12,
        "sensors": list(SENSORS_J22),
        "fingers": {
            f: {f"v{k + 1}": {"sensor": s, "sign": sign} for k, (s, sign) in enumerate(_chan(f))} for f in FINGERS
        },
    }


def _trapezoid(tau: np.ndarray, cruise: float) -> np.ndarray:
    """Fraction done under a trapezoidal velocity: accelerate over ``(1 - cruise) / 2``, cruise,
    brake over the same time.
    """
    ta = (1.0 - cruise) / 2
    vmax = 1.0 / (1.0 - ta)
    t = np.clip(tau, 0.0, 1.0)
    up = 0.5 * vmax / ta * t**2
    mid = 0.5 * vmax * ta + vmax * (t - ta)
    down = 1.0 - 0.5 * vmax / ta * (1.0 - t) ** 2
    return np.where(t < ta, up, np.where(t > 1 - ta, down, mid))


def _script(rng: np.random.Generator, periodic: bool, n_moves: int):
    """Motions ``(finger, label, start, duration, touches)``, cycle starts, end time.

    Fingers move in overlapping waves (each finger starts a little after the previous one);
    periodic scripts repeat one wave sequence 5-8 times.
    """
    flexed = dict.fromkeys(FINGERS, 0)

    def wave() -> list[tuple[str, int, float, bool]]:
        out = []
        for f in [f for f in FINGERS if rng.random() < 0.6] or ["FF"]:
            lab = int(rng.integers(1, 9))
            if abs(flexed[f] + _LABEL_DIR[lab][0]) > 1:
                lab = REVERSE_PAIRS[lab]
            flexed[f] += _LABEL_DIR[lab][0]
            out.append((f, lab, rng.uniform(0.25, 1.0), _LABEL_DIR[lab][0] > 0 and rng.random() < 0.6))
        return out

    if periodic:
        cyc = [wave() for _ in range(int(rng.integers(2, 4)))]
        for f in FINGERS:  # each finger's flexion returns within the cycle
            net = [m for w in cyc for m in w if m[0] == f]
            if sum(_LABEL_DIR[m[1]][0] for m in net) != 0:
                w = next(w for w in cyc if any(m[0] == f for m in w))
                i = next(i for i, m in enumerate(w) if m[0] == f)
                m = w[i]
                w[i] = (f, REVERSE_PAIRS[m[1]], m[2], False)
        plan = [cyc] * int(rng.integers(5, 9))
    else:
        plan = [[wave()] for _ in range(n_moves)]
    motions: list[tuple[str, int, float, float, bool]] = []
    starts: list[float | None] = []
    t = rng.uniform(0.4, 1.2)
    for cyc in plan:
        starts.append(None)
        pace = rng.lognormal(0.0, 0.25)
        for w in cyc:
            end = t
            for k, (f, lab, base, touch) in enumerate(w):
                s = t + 0.06 * k + abs(rng.normal(0, 0.03))
                d = float(np.clip(base * pace * rng.lognormal(0.0, 0.2), 0.25, 1.4))
                motions.append((f, lab, s, d, touch))
                starts[-1] = s if starts[-1] is None else min(starts[-1], s)
                end = max(end, s + d)
            t = end + rng.uniform(0.05, 0.3)
        t += rng.uniform(0.3, 0.9) if periodic else rng.uniform(0.0, 1.0)
    return motions, starts, t + rng.uniform(0.8, 1.5)


def demo(
    rng: np.random.Generator, rate: float = 60.0, periodic: bool = False, n_moves: int = 6, name: str = "contact_glove"
) -> SyntheticDemo:
    """One demonstration at ``rate`` Hz."""
    motions, starts, duration = _script(rng, periodic, n_moves)
    t = frame_times(duration, rate)
    n = t.size
    joint = {f: np.zeros((n, 4)) for f in FINGERS}  # DIP, PIP, own abduction, MCP; degrees
    spans = []
    jumps = np.zeros((n, len(SENSORS_J22)))
    for f, lab, s, d, touch in motions:
        amp = joint_amplitude(rng, _LABEL_DIR[lab], ((6, 18), (10, 24), (5, 12), (8, 20)))
        i0, i1 = np.searchsorted(t, (s, s + d))
        joint[f] += move_profile(n, i0, i1, _trapezoid((t[i0:i1] - s) / d, rng.uniform(0.0, 0.6)))[:, None] * amp
        spans.append((f, lab, i0, i1))
        if touch and i1 < n:  # the fingertip meets the object at the end of the closing
            tip = SENSORS_J22.index("th_ip" if f == "TH" else f"dip_{f}")
            size = rng.uniform(1.0, 3.0)
            rise = np.clip((t - t[i1]) * rate / 2.0, 0.0, 1.0)
            creep = 1.0 - 0.5 * (1.0 - np.exp(-np.clip(t - t[i1], 0, None) / 0.5))
            jumps[:, tip] += size * rise * creep
    angle = np.zeros((n, len(SENSORS_J22)))
    col = {s: i for i, s in enumerate(SENSORS_J22)}
    for f in _OTHERS:
        angle[:, col[f"dip_{f}"]], angle[:, col[f"pip_{f}"]], angle[:, col[f"mcp_{f}"]] = (
            joint[f][:, 0],
            joint[f][:, 1],
            joint[f][:, 3],
        )
    th = joint["TH"]
    angle[:, col["th_ip"]], angle[:, col["th_mcp"]] = th[:, 0], th[:, 1]
    angle[:, col["th_rot"]], angle[:, col["th_abd"]] = th[:, 2], -th[:, 3]
    own = {f: joint[f][:, 2] for f in FINGERS}
    clean_gap = {
        "gap_FF_MF": own["FF"] - own["MF"],
        "gap_MF_RF": own["MF"] - own["RF"],
        "gap_RF_LF": own["RF"] - own["LF"],
    }
    for g, v in clean_gap.items():
        angle[:, col[g]] = v
    truth = {f: np.full(n, IDLE, dtype=np.int8) for f in FINGERS}
    for f, lab, i0, i1 in spans:
        g, sign = _V3[f]
        seen = sign * angle[i0:i1, col[g]]
        flex, abd, mcp = _LABEL_DIR[lab]
        if seen.size and abs(seen[-1] - seen[0]) >= 1.0:
            abd = 1 if seen[-1] > seen[0] else -1
        truth[f][i0:i1] = next(k for k, dd in _LABEL_DIR.items() if dd == (flex, abd, mcp))
    # cross-talk from the bend sensors beside each gap, and into the neighbour's MCP
    for g, (a, b) in {"gap_FF_MF": ("FF", "MF"), "gap_MF_RF": ("MF", "RF"), "gap_RF_LF": ("RF", "LF")}.items():
        angle[:, col[g]] += rng.uniform(0.08, 0.15) * (joint[a][:, 3] + joint[b][:, 3])
    for a, b in zip(_OTHERS[:-1], _OTHERS[1:]):
        angle[:, col[f"mcp_{b}"]] += rng.uniform(0.03, 0.06) * joint[a][:, 3]
    angle[:, col["palm"]] = 0.3 * (joint["LF"][:, 3] + joint["RF"][:, 3])
    for c in (col["wrist_flex"], col["wrist_dev"]):
        angle[:, c] = np.cumsum(rng.normal(0.0, 0.5 / np.sqrt(rate), n))
    angle += jumps
    for _ in range(rng.poisson(4.0 * duration / 60.0 * len(FINGERS))):  # twitches
        c, w = rng.uniform(0, duration), rng.uniform(0.05, 0.15)
        bump = np.exp(-0.5 * ((t - c) / (w / 4)) ** 2)
        angle[:, int(rng.integers(0, 15))] += rng.uniform(0.5, 2.0) * rng.choice([-1, 1]) * bump
    gain = 16 * (256.0 / 90.0) * rng.uniform(0.8, 1.2, angle.shape[1])
    noise = rng.uniform(1.5, 3.0)
    counts = rng.uniform(1500, 2600, angle.shape[1]) + gain * angle + rng.normal(0, noise, angle.shape)
    raw = np.clip(np.round(counts), 1, 4094)
    contact = {f: np.zeros(n, dtype=bool) for f in FINGERS}
    cycle = np.asarray(starts if periodic else [], dtype=float)
    return SyntheticDemo(name, t, raw, truth, (), cycle, contact, 12, SENSORS_J22)


def generate(seed: int = 0, rate: float = 60.0, periodic: bool = False, count: int = 6) -> list[SyntheticDemo]:
    """``count`` demonstrations, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    kind = "periodic" if periodic else "gist"
    return [demo(rng, rate, periodic, name=f"contact_glove_{kind}_{i}") for i in range(count)]
