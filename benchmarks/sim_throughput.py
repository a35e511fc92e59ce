"""Simulation throughput: the default scene against the gymnasium-robotics Shadow hand, what the
fingertip gap reading costs (the star prism, five object geoms, with and without it), and
learning trials per second of this code against a base commit's, side by side.

All run the same controller load: a 5 s trial streamed at 20 Hz through ``stream_trial``
(command, read and observe every frame) with the same 2 ms timestep, so steps/s and
simulated-seconds/s compare like for like. The models alternate, one trial each per round,
and each figure is the median over the rounds, so load from other processes on a shared machine
hits all alike. Steps/s is counted on wall time (``perf_counter``); ``cpu_steps_per_s`` on this
process's CPU time, which other processes disturb less. Prints one JSON object.

    python benchmarks/sim_throughput.py [--rounds 7]

``--learning`` measures learning instead: ``handio learn``'s run (``cma-close``, 2 workers, the
same seeds and budget) under this checkout and under ``--base`` (a commit, extracted with ``git
archive`` into a temporary folder and imported from there; default: where this branch left
``main``), one run of each per seed in turn, so that a shared machine's load hits both alike.
Per run: trials/s on wall time, CPU seconds per trial (learner and workers), the best score and
the first trial that passed every stage, which must agree between the two (the same trials).
Then each shipped plan (``configs/trials/*_learned.yaml``) is replayed under both and checked at
every stage: passed, ``S_a``, closeness, the object's twist; they must agree too::

    python benchmarks/sim_throughput.py --learning [--base COMMIT] [--seeds 0 1] [--budget 300]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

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


PLANS = {
    "cylinder_rotation_learned.yaml": ("cylinder_rotation", "screw_cap"),
    "thin_cylinder_rotation_learned.yaml": ("thin_cylinder_rotation", "screw_cap"),
    "star_prism_gaiting_learned.yaml": ("star_prism_gaiting", "star_prism"),
}
"""The shipped plans replayed under both trees: plan file -> (task, demonstration scenario)."""


def _learning_worker(seed: int, budget: int, workers: int) -> dict[str, object]:
    """One learning run of the tree on ``sys.path`` (old and new names both import here)."""
    from handio.cli.learn import learn, most_popular_gist  # both trees have these names here
    from handio.learning import setup_task

    setup = setup_task("cylinder_rotation", most_popular_gist("screw_cap"))
    cpu = time.process_time()
    with tempfile.TemporaryDirectory() as out:
        began = time.perf_counter()
        summary = learn(setup, "cma-close", Path(out), workers=workers, budget=budget, seed=seed)
        wall = time.perf_counter() - began
        best_x = json.loads((Path(out) / "best.json").read_text())["best_x"]
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = time.process_time() - cpu + children.ru_utime + children.ru_stime
    trials = int(summary["trials"])  # type: ignore[call-overload]
    return {
        "trials": trials,
        "wall_s": wall,
        "trials_per_s": trials / wall,
        "cpu_s_per_trial": cpu / trials,
        "best_total": summary["best_total"],
        "passed": summary["passed"],
        "first_pass_trials": summary["first_pass_trials"],
        "best_x": best_x,
    }


def _replay_worker() -> dict[str, object]:
    """Each shipped plan replayed on its scene and checked at every stage (not stopping)."""
    import numpy as np

    from gist.sources import twist_rotation
    from gist.state import check_trial
    from handio.cli.learn import most_popular_gist
    from handio.config import config_path
    from handio.controller import load_trial_plan
    from handio.learning import setup_task
    from handio.recording.trials import frame_samples
    from handio.registry import open_hand

    found: dict[str, object] = {}
    for name, (task, demo) in PLANS.items():
        plan = load_trial_plan(config_path("trials", name))
        setup = setup_task(task, most_popular_gist(demo))
        with open_hand(f"mujoco://{plan.scene}?seed=0") as hand:
            record = stream_trial(hand, plan, observer=hand)
        samples = frame_samples(record.states, record.world, plan.frames)
        check = check_trial(setup.evaluator.script, samples, stop_at_failure=False)
        quats = np.array([w.object_quaternion for w in record.world])
        found[name] = {
            "stages": [[s.passed, round(s.fraction, 12), round(s.closeness, 12)] for s in check.stages],
            "S_t": check.score(setup.space.stage_dims().tolist()),
            "twist_deg": round(float(np.degrees(twist_rotation(quats, np.array([0.0, 0.0, 1.0]))[-1])), 9),
        }
    return found


def _tree_run(tree: Path, *args: str) -> dict[str, object]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), *args],
        env=env,
        cwd=tempfile.gettempdir(),  # not the checkout: the tree on PYTHONPATH is what imports
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode:
        raise SystemExit(f"{tree}: {' '.join(args)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout)


def _base_tree(commit: str, into: Path) -> Path:
    """The base commit's files in ``into`` (``git archive``), with ``handio/configs`` as an
    installed handio has it, so that the base reads its own configs.
    """
    root = Path(__file__).resolve().parent.parent
    archive = subprocess.run(["git", "-C", str(root), "archive", commit], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    (into / "handio" / "configs").symlink_to(into / "configs", target_is_directory=True)
    return into


def learning_side_by_side(base: str | None, seeds: list[int], budget: int, workers: int) -> dict[str, object]:
    """This checkout's learning against ``base``'s, one run of each per seed in turn."""
    root = Path(__file__).resolve().parent.parent
    ask = ["rev-parse", base] if base else ["merge-base", "HEAD", "main"]
    commit = subprocess.run(["git", "-C", str(root), *ask], capture_output=True, text=True, check=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"base": _base_tree(commit, Path(tmp)), "new": root}
        runs: dict[str, list[dict[str, object]]] = {"base": [], "new": []}
        for seed in seeds:
            for name, tree in trees.items():
                args = ["--learning-worker", "--seed", str(seed), "--budget", str(budget), "--workers", str(workers)]
                runs[name].append({"seed": seed, **_tree_run(tree, *args)})
        replays = {name: _tree_run(tree, "--replay-worker") for name, tree in trees.items()}
    result: dict[str, object] = {"base_commit": commit, "budget": budget, "workers": workers, "seeds": seeds}
    for name in trees:
        trials = sum(int(r["trials"]) for r in runs[name])  # type: ignore[call-overload]
        wall = sum(float(r["wall_s"]) for r in runs[name])  # type: ignore[arg-type]
        cpu = sum(float(r["cpu_s_per_trial"]) * int(r["trials"]) for r in runs[name])  # type: ignore[arg-type, call-overload]
        result[name] = {
            "trials_per_s": trials / wall,
            "trials_per_cpu_s": trials / cpu,
            "runs": [{k: v for k, v in r.items() if k != "best_x"} for r in runs[name]],
        }
    new, old = result["new"], result["base"]
    result["trials_per_s_ratio"] = new["trials_per_s"] / old["trials_per_s"]  # type: ignore[index]
    result["trials_per_cpu_s_ratio"] = new["trials_per_cpu_s"] / old["trials_per_cpu_s"]  # type: ignore[index]
    same = ("best_total", "passed", "first_pass_trials", "best_x")
    result["same_runs"] = all(all(a[k] == b[k] for k in same) for a, b in zip(runs["base"], runs["new"]))
    result["replays"] = replays["new"]
    result["same_replays"] = replays["base"] == replays["new"]
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="5 s trials per model")
    parser.add_argument("--learning", action="store_true", help="learning trials/s against --base, side by side")
    parser.add_argument("--base", help="the base commit (default: where this branch left main)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1], help="learning seeds")
    parser.add_argument("--budget", type=int, default=300, help="trials per learning run")
    parser.add_argument("--workers", type=int, default=2, help="trial workers per learning run")
    parser.add_argument("--seed", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--learning-worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--replay-worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.learning_worker:
        print(json.dumps(_learning_worker(args.seed, args.budget, args.workers)))
        return
    if args.replay_worker:
        print(json.dumps(_replay_worker()))
        return
    if args.learning:
        print(json.dumps(learning_side_by_side(args.base, args.seeds, args.budget, args.workers), indent=2))
        return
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
