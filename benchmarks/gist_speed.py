"""Speed of extraction (1 h of 22-sensor data at 100 Hz) and segmentation (10 min at 15 fps)."""

import json
import time

import numpy as np

from gist.action import GistParams, extract_action_gist
from gist.segmentation import segment_periodic
from gist.synth import periodic
from handio.gloves import load_glove_layout

CM = load_glove_layout("cyberglove_22").channel_map()


def best_of(fn, repeats=3):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), result


def main():
    rng = np.random.default_rng(0)
    hour = periodic(rng, "screwdriver", rate=100.0, duration=3600.0)
    n = hour.raw.shape[0]
    t_extract, g = best_of(lambda: extract_action_gist(hour.raw, hour.times, CM, GistParams(sigma=5)))
    ten = periodic(np.random.default_rng(1), "screwdriver", rate=15.0, duration=600.0)
    t_extract10, g10 = best_of(lambda: extract_action_gist(ten.raw, ten.times, CM, GistParams(sigma=2)))
    t_seg, seg = best_of(lambda: segment_periodic(g10))
    print(json.dumps({
        "extract_1h_100Hz_22_sensors": {"frames": n, "seconds": t_extract, "frames_per_second": n / t_extract,
                                        "meta_motions": sum(len(m) for m in g.motions.values())},
        "segment_10min_15fps": {"frames": ten.raw.shape[0], "extract_seconds": t_extract10,
                                "segment_seconds": t_seg, "candidates": len(seg.candidates),
                                "cycles_true": int(ten.cycle_starts.size), "segments_found": len(seg.boundaries)},
    }, indent=1))


if __name__ == "__main__":
    main()
