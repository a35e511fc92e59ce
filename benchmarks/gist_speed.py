"""Speed and memory of the action gist: extraction, CSV reading, the CLI end to end (JSON).

* extraction of one hour of 22-sensor data at 100 Hz with the defaults (``GistSettings``:
  sigma 0.2 s = 20 frames here) and with the old frame-counted default (sigma 5 frames);
* reading the hour as CSV (33 MB): the vectorised reader (``handio.recording.glove_files``) and, as the
  baseline, the row-by-row loop it replaced;
* ``handio gist extract HOUR.csv --json OUT`` in a fresh process: wall time and peak memory
  (the child's maximum resident set size);
* self-scaling segmentation of 10 minutes at 15 Hz.

Run on one core: ``taskset -c 0 python benchmarks/gist_speed.py``. BLAS is limited to one
thread here (unless the environment says otherwise). Timings are medians of repeats; on a
shared machine compare only figures from the same run.

``--baseline DIR`` measures the extraction and the CLI of another commit in the same run, on
the same data: DIR holds that commit's tree, e.g. ``git archive BASE | tar -x -C DIR``
(``handio/configs`` is linked to its ``configs/`` as the installed wheel has it).
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import csv  # noqa: E402
import json  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from gist.action import GistParams, extract_action_gist  # noqa: E402
from gist.segmentation_scale import segment_self_scaling  # noqa: E402
from gist.synth import SENSORS_22, periodic  # noqa: E402
from gist.units import GistSettings, resolve  # noqa: E402
from handio.gloves import load_glove_layout  # noqa: E402
from handio.recording.glove_files import load_glove_recording  # noqa: E402

LAYOUT = load_glove_layout("cyberglove_22")
CM = LAYOUT.channel_map()
HOUR_FRAMES = 3600 * 100


def median_time(fn, repeats=3):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), result


def write_csv(path: Path, times: np.ndarray, raw: np.ndarray) -> None:
    """The CSV of ``handio.recording.glove_files`` (time with 6 decimals, whole counts), written fast."""
    cells = np.column_stack([times, raw])
    fmt = ",".join(["%.6f"] + ["%d"] * raw.shape[1])
    with path.open("w", encoding="utf-8") as f:
        f.write("time," + ",".join(SENSORS_22) + "\n")
        np.savetxt(f, cells, fmt=fmt)


def old_row_reader(path: Path) -> np.ndarray:
    """The reader before the vectorised one: csv module, ``float()`` per cell (baseline)."""
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    body = [r for r in rows[1:] if any(c.strip() for c in r)]
    data = np.empty((len(body), len(rows[0])))
    for i, row in enumerate(body):
        for j, cell in enumerate(row):
            data[i, j] = float(cell)
    return data


BASELINE_EXTRACT = """
import json, sys, time
import numpy as np
from gist.action import extract_action_gist
from gist.units import GistSettings, resolve
from handio.gloves import load_glove_layout
cm = load_glove_layout("cyberglove_22").channel_map()
raw, times = np.load(sys.argv[1]), np.load(sys.argv[2])
params, _ = resolve(GistSettings(), times, raw, cm)
ts = []
for _ in range(3):
    t0 = time.perf_counter()
    g = extract_action_gist(raw, times, cm, params)
    ts.append(time.perf_counter() - t0)
print(json.dumps({"median_seconds": sorted(ts)[1], "best_seconds": min(ts), "gist_json_length": len(g.to_json())}))
"""


def baseline_env(root: Path) -> dict[str, str]:
    """The environment that imports ``gist`` and ``handio`` from the tree at ``root``."""
    link = root / "handio" / "configs"
    if not link.exists():
        link.symlink_to(root / "configs", target_is_directory=True)
    return {**os.environ, "PYTHONPATH": str(root)}


def child_extract(env: dict[str, str], raw: np.ndarray, times: np.ndarray, tmp: Path) -> dict:
    """The extraction of the tree ``env`` imports, on the same data (a child process)."""
    if not (tmp / "raw.npy").exists():
        np.save(tmp / "raw.npy", raw)
        np.save(tmp / "times.npy", times)
    res = subprocess.run(
        [sys.executable, "-c", BASELINE_EXTRACT, str(tmp / "raw.npy"), str(tmp / "times.npy")],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=tmp,
    )
    out = json.loads(res.stdout.strip().splitlines()[-1])
    out["frames_per_second_median"] = raw.shape[0] / out["median_seconds"]
    out["frames_per_second_best"] = raw.shape[0] / out["best_seconds"]
    return out


def alternate_extract(root: Path, raw: np.ndarray, times: np.ndarray, tmp: Path, rounds: int = 3) -> dict:
    """The base tree's and this tree's extraction in alternating child processes, so that a
    changing load on a shared machine falls on both alike; best of all their runs."""
    here = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    runs: dict[str, list[float]] = {"baseline": [], "this_tree": []}
    for _ in range(rounds):
        runs["baseline"].append(child_extract(baseline_env(root), raw, times, tmp)["best_seconds"])
        runs["this_tree"].append(child_extract(here, raw, times, tmp)["best_seconds"])
    best = {k: min(v) for k, v in runs.items()}
    return {"best_seconds_of_3_each": runs, "best_seconds": best, "speedup": best["baseline"] / best["this_tree"]}


def cli_run(csv_path: Path, out: Path, env: dict[str, str] | None = None) -> dict:
    """``handio gist extract`` in a child process: wall time, peak memory (the child's VmHWM,
    its resident high-water mark; ``ru_maxrss`` would carry the parent's over the fork)."""
    code = (
        "import resource, sys, time; t = time.perf_counter(); from handio.cli import main; "
        "rc = main(sys.argv[1:]); dt = time.perf_counter() - t; "
        "hwm = [ln.split()[1] for ln in open('/proc/self/status') if ln.startswith('VmHWM')][0]; "
        "print(rc, dt, hwm)"
    )
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-c", code, "gist", "extract", str(csv_path), "--json", str(out)],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=out.parent,
    )
    wall = time.perf_counter() - t0
    rc, inside, rss_kb = res.stdout.strip().splitlines()[-1].split()
    return {
        "exit": int(rc),
        "wall_seconds_with_interpreter_start": wall,
        "seconds_inside_main": float(inside),
        "peak_rss_mb": int(rss_kb) / 1024,
    }


def main():
    baseline = Path(sys.argv[sys.argv.index("--baseline") + 1]).resolve() if "--baseline" in sys.argv else None
    t0 = time.perf_counter()
    hour = periodic(np.random.default_rng(0), "screwdriver", rate=100.0, duration=3600.0)
    t_generate = time.perf_counter() - t0
    raw, times = hour.raw[:HOUR_FRAMES], hour.times[:HOUR_FRAMES]
    params, report = resolve(GistSettings(), times, raw, CM)
    med, best, g = median_time(lambda: extract_action_gist(raw, times, CM, params))
    old_med, old_best, _ = median_time(lambda: extract_action_gist(raw, times, CM, GistParams(sigma=5)))
    out = {
        "generate_1h_100Hz_seconds": t_generate,
        "extract_1h_100Hz_22_sensors": {
            "frames": int(raw.shape[0]),
            "sigma_frames": params.sigma,
            "median_seconds": med,
            "best_seconds": best,
            "frames_per_second_median": raw.shape[0] / med,
            "frames_per_second_best": raw.shape[0] / best,
            "meta_motions": sum(len(m) for m in g.motions.values()),
        },
        "extract_1h_old_default_sigma_5_frames": {
            "median_seconds": old_med,
            "frames_per_second_median": raw.shape[0] / old_med,
        },
    }
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "hour.csv"
        write_csv(path, times, raw)
        out["csv_mb"] = path.stat().st_size / 1e6
        r_med, r_best, rec = median_time(lambda: load_glove_recording(path, LAYOUT))
        assert np.array_equal(rec.raw, raw) and np.allclose(rec.times, times, atol=1e-6)
        o_med, _, _ = median_time(lambda: old_row_reader(path), repeats=1)
        out["read_csv_1h"] = {
            "vectorised_median_seconds": r_med,
            "vectorised_best_seconds": r_best,
            "row_loop_seconds": o_med,
        }
        out["cli_extract_1h_csv_to_json"] = [cli_run(path, Path(tmp) / f"g{i}.json") for i in range(2)]
        if baseline is not None:
            base_cli = [cli_run(path, Path(tmp) / f"b{i}.json", baseline_env(baseline)) for i in range(2)]
            same = (Path(tmp) / "g0.json").read_bytes() == (Path(tmp) / "b0.json").read_bytes()
            out["baseline"] = {
                "tree": str(baseline),
                "extract_1h_100Hz_22_sensors": child_extract(baseline_env(baseline), raw, times, Path(tmp)),
                "extract_alternating": alternate_extract(baseline, raw, times, Path(tmp)),
                "cli_extract_1h_csv_to_json": base_cli,
                "cli_gist_json_identical": same,
            }
    ten = periodic(np.random.default_rng(1), "screwdriver", rate=15.0, duration=600.0)
    n10 = 600 * 15
    s_med, _, seg = median_time(lambda: segment_self_scaling(ten.raw[:n10], ten.times[:n10], CM), repeats=1)
    out["segment_10min_15Hz_self_scaling"] = {
        "seconds": s_med,
        "segments_found": len(seg.boundaries),
        "cycles_true": int((ten.cycle_starts < 600).sum()),
    }
    out["load_average"] = os.getloadavg()
    out["peak_rss_mb_this_process"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
