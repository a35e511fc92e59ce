"""What the amount criteria cost a trial: the star-prism gait's stage checks with and without them.

Replays the shipped star-prism plan once (seed 0), then times the learner's stage checking on its
frames (``StageChecker.update`` at each checking moment on the samples so far, as
``handio.learning.TrialEvaluator`` does, every stage checked) for the task as it is and for the
same script without the criteria issue 32 added (``tilt_within``, ``fingertips_holding``,
``forces_within``, and the cumulative ``rotation`` amounts): the baseline, in the same run. Prints
JSON, times in ms per trial (median of ``--repeats``), beside the trial's own streaming time::

    python benchmarks/check_cost.py [--repeats 30]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from gist.state import StageChecker, StateActionGist
from handio.config import config_path
from handio.controller import load_trial_plan, stream_trial
from handio.learning import TASKS, most_popular_gist, setup_task
from handio.recording.trials import frame_samples
from handio.registry import open_hand

NEW_KINDS = ("tilt_within", "fingertips_holding", "forces_within")


def without_amounts(script: StateActionGist) -> StateActionGist:
    """The script less the criteria issue 32 added."""
    data = script.to_dict()
    for stage in data["stages"]:
        stage["criteria"] = [
            c
            for c in stage["criteria"]
            if c["kind"] not in NEW_KINDS and not (c["kind"] == "rotation" and c.get("reference") == "trial_start")
        ]
    return StateActionGist.from_dict(data)


def check_ms(script: StateActionGist, states: list, world: list, n: int, repeats: int) -> float:
    """Median ms to check one trial's frames as the evaluator does."""
    times = []
    for _ in range(repeats):
        checker = StageChecker(script, stop_at_failure=False)
        checked, ends = 0, script.ends
        t0 = time.perf_counter()
        for j in range(n):
            if checked < len(ends) and (j + 1) / n >= ends[checked] - 1e-9:
                checked += len(checker.update(frame_samples(states[: j + 1], world[: j + 1], n)))
        checker.result()
        times.append(time.perf_counter() - t0)
    return 1000 * float(np.median(times))


def main(argv: list[str]) -> int:
    """Time the checks and print JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args(argv)
    task = TASKS["star_prism_gaiting"]
    plan = load_trial_plan(config_path("trials", "star_prism_gaiting_learned.yaml"))
    script = setup_task(task, most_popular_gist(task.demo)).evaluator.script
    with open_hand(f"mujoco://{plan.scene}?seed=0") as hand:
        t0 = time.perf_counter()
        record = stream_trial(hand, plan, observer=hand)
        stream_ms = 1000 * (time.perf_counter() - t0)
    states, world, n = record.states, record.world, plan.frames
    baseline = check_ms(without_amounts(script), states, world, n, args.repeats)
    current = check_ms(script, states, world, n, args.repeats)
    print(
        json.dumps(
            {
                "task": task.name,
                "frames": n,
                "stream_ms": round(stream_ms, 1),
                "check_ms_baseline": round(baseline, 2),
                "check_ms": round(current, 2),
                "extra_ms_per_trial": round(current - baseline, 2),
                "criteria_baseline": sum(len(s.criteria) for s in without_amounts(script).stages),
                "criteria": sum(len(s.criteria) for s in script.stages),
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
