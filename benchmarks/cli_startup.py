"""Start-up time of ``handio`` commands, and what they import, against a baseline commit.

Each command line runs ``handio.cli.main`` in a fresh interpreter (``python -I``), the tree
under test and the baseline's alternating so that the machine's load falls on both alike; the
wall time of the whole process is taken, and the modules it loaded are listed. The baseline
is a commit of this repository (``git archive`` into a temporary folder, put first on
``sys.path``), so both are measured in the same run on the same machine.

    python benchmarks/cli_startup.py --baseline b8789d0 --repeats 15

Prints one JSON object: per command line, for ``tree`` and ``baseline``, the median and
quartiles of the child's CPU time (user + system, ms: what the imports cost, little affected by
other processes) and the median wall time, the CPU time saved, and which of python-can,
cantools and MuJoCo were loaded.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = (["gist", "extract", "--help"], ["sim", "--help"], ["--help"])
WATCH = ("can", "cantools", "mujoco")

PROBE = """
import json, sys
if {src!r}:
    sys.path.insert(0, {src!r})
from handio.cli import main
try:
    main({argv!r})
except SystemExit:
    pass
print(json.dumps(sorted({{m.split(".")[0] for m in sys.modules}} & set({watch!r}))))
"""


def _child_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_once(argv: list[str], src: str) -> tuple[float, float, list[str]]:
    """One fresh interpreter running ``handio ARGV``: wall time and CPU time (ms), watched modules loaded.

    CPU time (user + system of the child) is what the imports cost; wall time adds the wait
    for a core on a loaded machine.
    """
    code = PROBE.format(src=src, argv=argv, watch=list(WATCH))
    cpu, began = _child_cpu_s(), time.perf_counter()
    done = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, timeout=120, cwd="/")
    elapsed, spent = (time.perf_counter() - began) * 1000.0, (_child_cpu_s() - cpu) * 1000.0
    if done.returncode != 0:
        raise SystemExit(f"{argv} ({src or 'tree'}) failed: {done.stderr.strip()[-500:]}")
    return elapsed, spent, json.loads(done.stdout.strip().splitlines()[-1])


def summary(wall: list[float], cpu: list[float]) -> dict[str, float]:
    q = statistics.quantiles(cpu, n=4)
    return {
        "cpu_median_ms": round(statistics.median(cpu), 1),
        "cpu_q1_ms": round(q[0], 1),
        "cpu_q3_ms": round(q[2], 1),
        "wall_median_ms": round(statistics.median(wall), 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="HEAD~1", help="baseline commit (default HEAD~1)")
    parser.add_argument("--repeats", type=int, default=11, help="runs per command line and tree (default 11)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as base:
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", args.baseline, "handio", "gist", "backends"],
            capture_output=True,
            check=True,
        )
        subprocess.run(["tar", "-x", "-C", base], input=archive.stdout, check=True)
        rev = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", args.baseline], capture_output=True, text=True, check=True
        ).stdout.strip()
        results = []
        for argv in COMMANDS:
            wall: dict[str, list[float]] = {"tree": [], "baseline": []}
            cpu: dict[str, list[float]] = {"tree": [], "baseline": []}
            loaded: dict[str, list[str]] = {}
            run_once(argv, "")  # warm the file cache for both
            run_once(argv, base)
            for _ in range(args.repeats):
                for name, src in (("tree", ""), ("baseline", base)):
                    elapsed, spent, heavy = run_once(argv, src)
                    wall[name].append(elapsed)
                    cpu[name].append(spent)
                    loaded[name] = heavy
            results.append(
                {
                    "argv": " ".join(argv),
                    "tree": {**summary(wall["tree"], cpu["tree"]), "loads": loaded["tree"]},
                    "baseline": {**summary(wall["baseline"], cpu["baseline"]), "loads": loaded["baseline"]},
                    "cpu_saved_ms": round(statistics.median(cpu["baseline"]) - statistics.median(cpu["tree"]), 1),
                }
            )
    print(json.dumps({"baseline": rev, "repeats": args.repeats, "python": sys.version.split()[0], "results": results}))


if __name__ == "__main__":
    main()
