"""The shipped plans' object motion and hold, from their saved trials, checked against their tasks.

Replays each ``configs/trials/*_learned.yaml`` on its scene (seed 0), saves the trial, reads it
back and reports from the file alone (not from a learner's log): the twist about the object's own
axis per stage and cumulative at each checking moment, the largest tilt of that axis, the fewest
fingertips on the object at any frame, the largest fingertip force and the frames above 10 N, and
each stage's verdict under the task as it is now. Prints JSON::

    python benchmarks/shipped_plans.py [PLAN ...]
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from gist.state import check_trial, stage_bounds
from handio.cli.learn import most_popular_gist
from handio.config import config_path
from handio.controller import load_trial_plan, stream_trial
from handio.learning import TASKS, setup_task
from handio.recording.trials import load_trial, save_trial, trial_object_motion, trial_samples
from handio.registry import open_hand

INVALID_FORCE_N = 10.0
"""The thesis's invalid-contact level (Fig. 6.13), N."""

PLANS = {
    "cylinder_rotation_learned.yaml": "cylinder_rotation",
    "thin_cylinder_rotation_learned.yaml": "thin_cylinder_rotation",
    "star_prism_gaiting_learned.yaml": "star_prism_gaiting",
}


def measure(plan_file: str, task_name: str, folder: Path) -> dict[str, object]:
    """Replay one plan, save and reload its trial, and measure it."""
    task = TASKS[task_name]
    plan = load_trial_plan(config_path("trials", plan_file))
    setup = setup_task(task, most_popular_gist(task.demo))
    with open_hand(f"mujoco://{plan.scene}?seed=0") as hand:
        record = stream_trial(hand, plan, observer=hand)
    saved = load_trial(save_trial(folder / f"{task_name}.npz", record, plan.frames))
    samples = trial_samples(saved.record, saved.n_frames)
    motion = trial_object_motion(saved)
    script = setup.evaluator.script
    check = check_trial(script, samples, stop_at_failure=False)
    bounds = stage_bounds(script.ends, samples.progress)
    forces = np.stack([np.asarray(samples.signals[f"force.{f}"].values) for f in "TH FF MF RF LF".split()], axis=1)
    touching = (forces > 0).sum(axis=1)
    return {
        "plan": plan_file,
        "task": task_name,
        "frames": len(samples),
        "twist_deg": round(motion.twist, 1),
        "stage_twist_deg": [round(t, 1) for t in motion.turns(bounds)],
        "cumulative_twist_deg": [round(float(motion.twist_deg[hi - 1]), 1) for _, hi in bounds],
        "max_tilt_deg": round(motion.max_tilt, 1),
        "stage_max_tilt_deg": [round(float(motion.tilt_deg[lo:hi].max()), 1) for lo, hi in bounds],
        "stage_min_fingertips": [int(touching[lo:hi].min()) for lo, hi in bounds],
        "stage_max_force_n": [round(float(forces[lo:hi].max()), 2) for lo, hi in bounds],
        "max_displacement_cm": round(motion.max_displacement * 100, 2),
        "min_fingertips": int(touching.min()),
        "frames_under_2_fingertips": int((touching < 2).sum()),
        "max_force_n": round(float(forces.max()), 2),
        "frames_over_10_n": int((forces > INVALID_FORCE_N).any(axis=1).sum()),
        "stages_passed": [s.passed for s in check.stages],
        "failed_criteria": {
            s.index: [c.criterion.describe() for c in s.criteria if not c.passed] for s in check.stages if not s.passed
        },
        "score": round(check.score(setup.space.stage_dims().tolist()), 2),
        "max_score": setup.space.dim + 1,
    }


def main(argv: list[str]) -> int:
    """Measure the plans named (default: every shipped learned plan) and print JSON."""
    chosen = argv or list(PLANS)
    with tempfile.TemporaryDirectory() as tmp:
        results = [measure(p, PLANS[p], Path(tmp)) for p in chosen]
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
