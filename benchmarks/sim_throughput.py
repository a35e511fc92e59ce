"""Simulation throughput: the default scene against the gymnasium-robotics Shadow hand, and what
the fingertip gap reading costs (the star prism, five object geoms, with and without it).

All run the same controller load: a 5 s trial streamed at 20 Hz through ``stream_trial``
(command, read and observe every frame) with the same 2 ms timestep, so steps/s and
simulated-seconds/s compare like for like. The models alternate, one trial each per round,
and each figure is the median over the rounds, so load from other processes on a shared machine
hits all alike. Steps/s is counted on wall time (``perf_counter``); ``cpu_steps_per_s`` on this
process's CPU time, which other processes disturb less. Prints one JSON object.

    python benchmarks/sim_throughput.py [--rounds 7]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

from backends.mujoco import MujocoHand
from handio.controller import TrialPlan, stream_trial

PLAN = TrialPlan.model_validate(
    {
        "frames": 100,
        "rate_hz": 20,
        "motions": [
            {"finger": "TH", "start": 0.0, "delta": {"rh_THJ5": 0.2, "rh_THJ4": 0.1}},
            {"finger": "FF", "start": 0.0, "delta": {"rh_FFJ3": 0.1, "rh_FFJ0": 0.1}},
            {"finger": "MF", "start": 0.5, "delta": {"rh_MFJ3": 0.1}},
            {"finger": "WR", "start": 0.0, "delta": {"rh_WRJ2": -0.1}},
        ],
    }
)


def one_trial(hand: MujocoHand) -> tuple[int, float, float]:
    """Reset and stream the plan once: (steps, wall s, CPU s)."""
    hand.reset()
    wall, cpu = time.perf_counter(), time.process_time()
    stream_trial(hand, PLAN, observer=hand)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return round(hand.clock.now() / hand.clock.timestep), wall, cpu


class _NoGaps(MujocoHand):
    """The backend without its fingertip gap reading: the baseline of that reading's cost."""

    def _tip_gaps(self) -> dict[str, float]:
        return {}


def summary(runs: list[tuple[int, float, float]], timestep: float) -> dict[str, float]:
    """Median figures over the rounds of one model."""
    steps_per_s = statistics.median(s / w for s, w, _ in runs)
    return {
        "timestep_s": timestep,
        "steps_per_s": steps_per_s,
        "cpu_steps_per_s": statistics.median(s / c for s, _, c in runs),
        "sim_seconds_per_wall_second": steps_per_s * timestep,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="5 s trials per model")
    args = parser.parse_args()
    makers: dict[str, Callable[[], MujocoHand]] = {
        "default_scene": lambda: MujocoHand("screw_cap"),
        "gymnasium_robotics_manipulate_block": lambda: MujocoHand(name_map="gymnasium_robotics_shadow"),
        "star_prism": lambda: MujocoHand("star_prism"),
        "star_prism_without_gaps": lambda: _NoGaps("star_prism"),
    }
    hands = {name: make() for name, make in makers.items()}
    try:
        runs: dict[str, list[tuple[int, float, float]]] = {name: [] for name in hands}
        for hand in hands.values():
            one_trial(hand)  # warm-up: caches, lazy allocations
        for _ in range(args.rounds):
            for name, hand in hands.items():
                runs[name].append(one_trial(hand))
        result: dict[str, object] = {"trial_s": PLAN.duration, "rounds": args.rounds}
        for name, hand in hands.items():
            result[name] = summary(runs[name], hand.clock.timestep)
        ours, gym = result["default_scene"], result["gymnasium_robotics_manipulate_block"]
        result["steps_per_s_ratio"] = ours["steps_per_s"] / gym["steps_per_s"]  # type: ignore[index]
        result["cpu_steps_per_s_ratio"] = ours["cpu_steps_per_s"] / gym["cpu_steps_per_s"]  # type: ignore[index]
        gaps, plain = result["star_prism"], result["star_prism_without_gaps"]
        result["gap_reading_cpu_cost"] = 1.0 - gaps["cpu_steps_per_s"] / plain["cpu_steps_per_s"]  # type: ignore[index]
    finally:
        for hand in hands.values():
            hand.close()
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
