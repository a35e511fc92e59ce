"""Synthetic CyberGlove demonstrations with per-frame ground truth: the thesis's scenarios
(Chapters 3 and 5) as stroke scripts.

The model of the finger, the human and the glove, and the rendering of a script into raw counts
with ground truth, are in :mod:`gist.synth_render` (re-exported here): the generator is written
from that model, not from the extractor. Everything is seeded through one
``numpy.random.Generator``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gist.action import FINGERS, REVERSE_PAIRS
from gist.synth_render import (  # noqa: F401  (the model, re-exported here)
    SENSORS_22,
    HumanModel,
    Stroke,
    SyntheticDemo,
    _dur,
    _phase,
    render,
)

# ---------------------------------------------------------------------------------------------
# Scenarios of the thesis (Chapters 3, 5 and 6)

SCREW_CAP_COMMON = {"TH": 7, "FF": 5, "MF": 2, "RF": 1}
"""The common motions of the screw-cap trials (Fig. 3.10)."""


def screw_cap(
    rng: np.random.Generator, cap: int = 0, rate: float = 20.0, model: HumanModel | None = None
) -> SyntheticDemo:
    """Bottle screw cap unscrewed by ~90 degrees with four fingers (Fig. 3.9-3.10).

    A trial: grasp (fingers close onto the cap), the twist with the common motions thumb 7,
    first 5, middle 2, ring 1 (in contact), release. Larger caps (``cap`` 0..3) need smaller
    flexion and a slower twist. One trial in three adds a small corrective motion.
    """
    if cap not in range(4):
        raise ValueError(f"cap: {cap!r} is not one of the four cap sizes 0..3")
    model = model or HumanModel()
    size = 1.0 - 0.12 * cap
    t = rng.uniform(0.6, 1.2)
    strokes, end = _phase(rng, model, t, {"TH": 6, "FF": 6, "MF": 5, "RF": 5}, 0.7, scale=size)
    twist, end = _phase(
        rng, model, end + rng.uniform(0.3, 0.6), SCREW_CAP_COMMON, 1.1 + 0.15 * cap, contact=True, scale=size
    )
    strokes += twist
    release, end = _phase(
        rng, model, end + rng.uniform(0.3, 0.6), {"TH": 2, "FF": 3, "MF": 4, "RF": 4}, 0.7, scale=size
    )
    strokes += release
    if rng.random() < 1 / 3:
        f = str(rng.choice(["FF", "MF"]))
        strokes.append(Stroke(f, int(rng.choice([5, 7])), end + 0.4, 0.5, 0.4))
        end += 0.9
    return render(strokes, end + rng.uniform(0.8, 1.4), rate, rng, model, f"screw_cap_{cap}")


def screw_cap_reverse(
    rng: np.random.Generator, clockwise: bool, rate: float = 20.0, model: HumanModel | None = None
) -> SyntheticDemo:
    """Three-finger cap screwing, anticlockwise, or clockwise with every label reversed (§3.4.3).

    The clockwise script is the anticlockwise one with each stroke's label replaced by its
    reverse pair (1<->7, 2<->8, 3<->5, 4<->6), in the same order (Fig. 3.11).
    """
    model = model or HumanModel()
    plan = [({"TH": 7, "FF": 5, "MF": 2}, 1.0), ({"TH": 1, "FF": 3, "MF": 8}, 0.8)]
    strokes: list[Stroke] = []
    t = rng.uniform(0.5, 1.0)
    for moves, base in plan * 2:
        if clockwise:
            moves = {f: REVERSE_PAIRS[lab] for f, lab in moves.items()}
        phase, t = _phase(rng, model, t, moves, base, contact=True)
        strokes += phase
        t += rng.uniform(0.5, 0.9)
    name = "screw_cap_clockwise" if clockwise else "screw_cap_anticlockwise"
    return render(strokes, t + 0.5, rate, rng, model, name)


def star_prism(rng: np.random.Generator, rate: float = 20.0, model: HumanModel | None = None) -> SyntheticDemo:
    """Star prism rotated laterally with four fingers (Fig. 3.7-3.8): the thumb runs 7-6-4
    while in contact, the first, middle and ring fingers gait around the prism.
    """
    model = model or HumanModel()
    plan = [
        ({"TH": 7, "FF": 5, "MF": 6, "RF": 5}, 0.8, True),
        ({"TH": 6, "FF": 8, "MF": 2, "RF": 3}, 0.7, True),
        ({"TH": 4, "FF": 3, "MF": 7, "RF": 6}, 0.8, False),
        ({"FF": 1, "MF": 4, "RF": 1}, 0.6, False),
    ]
    strokes: list[Stroke] = []
    t = rng.uniform(0.5, 1.0)
    for _ in range(2):
        for moves, base, touch in plan:
            phase, t = _phase(rng, model, t, moves, base, contact=touch)
            strokes += phase
            t += rng.uniform(0.2, 0.5)
    return render(strokes, t + 0.8, rate, rng, model, "star_prism")


LADLE_VARIANTS: tuple[tuple[tuple[str, int], ...], ...] = (
    (("FF", 5), ("MF", 6), ("TH", 5), ("MF", 7)),
    (("FF", 5), ("MF", 6), ("MF", 7), ("TH", 5)),
    (("FF", 5), ("MF", 7), ("TH", 5), ("FF", 8)),
)
"""The three ranked ladle gists of Tab. 5.3 (Fig. 5.3), most popular first."""

LADLE_TRIAL_VARIANTS: tuple[int, ...] = (0, 1, 0, 2, 0, 1, 0, 0, 2)
"""Which variant each of the nine ladle trials performs: the first is the majority."""


def ladle(rng: np.random.Generator, variant: int, rate: float = 20.0, model: HumanModel | None = None) -> SyntheticDemo:
    """One ladle trial (Fig. 5.4, Appendix B) with thumb, first and middle finger: the motions of
    ``LADLE_VARIANTS[variant]`` one after the other, slightly overlapping, then idle.
    """
    model = model or HumanModel()
    strokes, t = [], rng.uniform(0.5, 1.0)
    last_end = dict.fromkeys(FINGERS, 0.0)
    for finger, label in LADLE_VARIANTS[variant]:
        start = max(t, last_end[finger] + 0.1)
        d = _dur(rng, 0.9, model)
        strokes.append(Stroke(finger, label, start, d, rng.uniform(0.8, 1.2), finger != "MF"))
        last_end[finger] = start + d
        t = start + 0.7 * d
    return render(strokes, max(last_end.values()) + rng.uniform(0.8, 1.5), rate, rng, model, f"ladle_variant_{variant}")


@dataclass(frozen=True)
class PeriodicScenario:
    """A periodic manipulation of Tab. 5.1.

    Attributes:
        name: scenario name.
        cycle: the phases of one cycle: (moves, base duration s, in contact).
        repeats: range of the number of cycles.
        duration: recording length, s (10 s, 20 s for page turning).
        pause: range of the idle pause between cycles, s.
        variant_probability: chance that a cycle is performed another way (a finger uses a
            different meta motion in one phase), as the thesis's demonstrator sometimes did.
    """

    name: str
    cycle: tuple[tuple[dict[str, int], float, bool], ...]
    repeats: tuple[int, int]
    duration: float
    pause: tuple[float, float]
    variant_probability: float = 0.15


PERIODIC_SCENARIOS: dict[str, PeriodicScenario] = {
    "screwdriver": PeriodicScenario(
        "screwdriver",
        (({"TH": 7, "FF": 5, "MF": 6}, 0.8, True), ({"TH": 1, "FF": 3, "MF": 4}, 0.6, False)),
        (4, 5),
        10.0,
        (0.3, 0.6),
    ),
    "cover_opening": PeriodicScenario(
        "cover_opening",
        (({"TH": 7, "FF": 6, "MF": 6, "RF": 5}, 0.6, True), ({"TH": 1, "FF": 4, "MF": 4, "RF": 3}, 0.45, False)),
        (6, 7),
        10.0,
        (0.15, 0.35),
    ),
    "star_rotation": PeriodicScenario(
        "star_rotation",
        (
            ({"TH": 8, "FF": 5, "MF": 5, "RF": 6}, 0.55, True),
            ({"TH": 6, "FF": 2, "MF": 3}, 0.45, True),
            ({"TH": 2, "FF": 3, "MF": 1, "RF": 4}, 0.45, False),
        ),
        (6, 6),
        10.0,
        (0.1, 0.3),
        0.25,
    ),
    "page_turning": PeriodicScenario(
        "page_turning",
        (
            ({"TH": 5, "FF": 7}, 0.7, True),
            ({"TH": 8, "FF": 2, "MF": 1}, 0.8, False),
            ({"TH": 3, "FF": 3, "MF": 5}, 0.6, False),
        ),
        (5, 8),
        20.0,
        (0.5, 1.2),
        0.2,
    ),
}


def periodic(
    rng: np.random.Generator,
    scenario: str | PeriodicScenario,
    rate: float = 15.0,
    model: HumanModel | None = None,
    duration: float | None = None,
) -> SyntheticDemo:
    """A periodic demonstration (Tab. 5.1) at 15 fps by default, with the true cycle starts.

    The cycle count is drawn from the scenario's range (for a longer ``duration``, scaled up);
    the cycles are spread over the recording with idle pauses, speed varies per cycle, and a
    cycle may be a variant. A cycle starts at the first stroke of its first phase.
    """
    model = model or HumanModel()
    sc = PERIODIC_SCENARIOS[scenario] if isinstance(scenario, str) else scenario
    length = sc.duration if duration is None else duration
    repeats = int(rng.integers(sc.repeats[0], sc.repeats[1] + 1))
    repeats = max(1, int(round(repeats * length / sc.duration)))
    strokes: list[Stroke] = []
    starts = []
    t = rng.uniform(0.3, 0.8)
    for _ in range(repeats):
        speed = rng.lognormal(0.0, model.speed_spread)
        variant = rng.random() < sc.variant_probability
        phase_idx = int(rng.integers(len(sc.cycle)))
        first = None
        for k, (moves, base, touch) in enumerate(sc.cycle):
            moves = dict(moves)
            if variant and k == phase_idx:
                f = str(rng.choice(sorted(moves)))
                moves[f] = int(rng.integers(1, 9))
            phase, end = _phase(rng, model, t, moves, base * speed, contact=touch)
            first = min(s.start for s in phase) if first is None else first
            strokes += phase
            t = end + rng.uniform(0.02, 0.1)
        starts.append(first)
        t += rng.uniform(*sc.pause)
    return render(strokes, max(t, length), rate, rng, model, sc.name, np.asarray(starts))


SCENARIOS: dict[str, Callable[..., list[SyntheticDemo]]] = {
    "screw_cap": lambda rng, **kw: [screw_cap(rng, cap, **kw) for cap in range(4) for _ in range(2)],
    "screw_cap_reverse": lambda rng, **kw: [screw_cap_reverse(rng, c, **kw) for c in (False, True)],
    "star_prism": lambda rng, **kw: [star_prism(rng, **kw)],
    "ladle": lambda rng, **kw: [ladle(rng, v, **kw) for v in LADLE_TRIAL_VARIANTS],
    **{name: (lambda rng, _n=name, **kw: [periodic(rng, _n, **kw) for _ in range(3)]) for name in PERIODIC_SCENARIOS},
}
"""Scenario name -> generator of its demonstration set (``rng``, then ``rate=``, ``model=``)."""


def generate(scenario: str, seed: int = 0, **kwargs: object) -> list[SyntheticDemo]:
    """The demonstration set of a named scenario, reproducible from ``seed``.

    Raises:
        ValueError: unknown scenario (the message lists the known ones).
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario: unknown {scenario!r}; known: {sorted(SCENARIOS)}")
    return SCENARIOS[scenario](np.random.default_rng(seed), **kwargs)
