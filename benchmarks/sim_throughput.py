"""Simulation throughput: the default scene against the gymnasium-robotics Shadow hand.

Both run the same controller load: a 5 s trial streamed at 20 Hz through ``stream_trial``
(command, read and observe every frame) with the same 2 ms timestep, so steps/s and
simulated-seconds/s compare like for like. Prints one JSON object.

    python benchmarks/sim_throughput.py [--trials 5]
"""

from __future__ import annotations

import argparse
import json
import time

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


def measure(make, trials: int) -> dict[str, float]:
    hand = make()
    try:
        stream_trial(hand, PLAN, observer=hand)  # warm-up
        began = time.perf_counter()
        steps = 0
        for _ in range(trials):
            hand.reset()
            stream_trial(hand, PLAN, observer=hand)
            steps += round(hand.clock.now() / hand.clock.timestep)
        wall = time.perf_counter() - began
        return {
            "timestep_s": hand.clock.timestep,
            "steps_per_s": steps / wall,
            "trials_per_s": trials / wall,
            "sim_seconds_per_wall_second": steps * hand.clock.timestep / wall,
        }
    finally:
        hand.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5, help="5 s trials per model")
    args = parser.parse_args()
    ours = measure(lambda: MujocoHand("screw_cap"), args.trials)
    gym = measure(lambda: MujocoHand(name_map="gymnasium_robotics_shadow"), args.trials)
    print(
        json.dumps(
            {
                "trial_s": PLAN.duration,
                "trials": args.trials,
                "default_scene": ours,
                "gymnasium_robotics_manipulate_block": gym,
                "steps_per_s_ratio": ours["steps_per_s"] / gym["steps_per_s"],
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
