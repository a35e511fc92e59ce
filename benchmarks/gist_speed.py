"""Speed of extraction (1 h of 22-sensor data at 100 Hz) and segmentation (10 min at 15 fps).

Run on one core: ``taskset -c 0 python benchmarks/gist_speed.py``. BLAS is limited to one
thread here (unless the environment says otherwise), since the MRF convolution is a matrix
product. Timings are medians of repeats; on a shared machine, compare only figures from the same run.
"""

import os

# one BLAS thread: the MRF convolution is a matrix product, and the target is one core
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from gist.action import GistParams, extract_action_gist  # noqa: E402
from gist.segmentation import segment_periodic  # noqa: E402
from gist.synth import periodic  # noqa: E402
from handio.gloves import load_glove_layout  # noqa: E402

CM = load_glove_layout("cyberglove_22").channel_map()
HOUR_FRAMES = 3600 * 100


def median_time(fn, repeats=5):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), result


def main():
    t0 = time.perf_counter()
    hour = periodic(np.random.default_rng(0), "screwdriver", rate=100.0, duration=3600.0)
    t_generate = time.perf_counter() - t0
    raw, times = hour.raw[:HOUR_FRAMES], hour.times[:HOUR_FRAMES]
    med, best, g = median_time(lambda: extract_action_gist(raw, times, CM, GistParams(sigma=5)))
    ten = periodic(np.random.default_rng(1), "screwdriver", rate=15.0, duration=600.0)
    n10 = 600 * 15
    g10 = extract_action_gist(ten.raw[:n10], ten.times[:n10], CM, GistParams(sigma=2))
    seg_med, seg_best, seg = median_time(lambda: segment_periodic(g10))
    print(json.dumps({
        "generate_1h_100Hz_seconds": t_generate,
        "extract_1h_100Hz_22_sensors": {
            "frames": int(raw.shape[0]), "median_seconds": med, "best_seconds": best,
            "frames_per_second_median": raw.shape[0] / med,
            "meta_motions": sum(len(m) for m in g.motions.values())},
        "segment_10min_15fps": {
            "frames": n10, "median_seconds": seg_med, "best_seconds": seg_best,
            "candidates": len(seg.candidates),
            "cycles_true": int((ten.cycle_starts < 600).sum()), "segments_found": len(seg.boundaries)},
    }, indent=1))


if __name__ == "__main__":
    main()
