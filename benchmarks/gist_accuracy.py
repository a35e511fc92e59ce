"""Accuracy of the action gist and the periodic segmentation on the synthetic set (JSON)."""

import json

import numpy as np
import ruptures as rpt

from gist.action import FINGERS, GistParams, extract_action_gist
from gist.segmentation import evaluate_segmentation, fuse_with_tactile, segment_periodic, tactile_segmentations
from gist.synth import PERIODIC_SCENARIOS, generate
from handio.gloves import load_glove_layout

CM = load_glove_layout("cyberglove_22").channel_map()
GIST_SCENARIOS = ("screw_cap", "screw_cap_reverse", "star_prism", "ladle")


def agreement(demos, params):
    """Frame agreement against the truth under the thesis's shortest idle motion for the
    method (L_idle_min for method 2, sigma otherwise; SyntheticDemo.truth_for)."""
    min_idle = params.idle_min_length if params.idle_method == 2 else params.sigma
    exact, tol, kinetic = [], [], []
    for d in demos:
        g = extract_action_gist(d.raw, d.times, CM, params)
        truth = d.truth_for(min_idle)
        for f in FINGERS:
            lab, gt = g.frame_labels(f), truth[f]
            ok = lab == gt
            near = np.zeros_like(ok)
            bounds = np.flatnonzero(gt[1:] != gt[:-1]) + 1
            for b in bounds:  # 2 frames of tolerance either side of a true boundary
                near[max(0, b - 2): b + 2] = True
            exact.append(ok)
            tol.append(ok | near)
            kinetic.append(ok[gt != 9])
    cat = np.concatenate
    return {"agreement": float(cat(exact).mean()), "agreement_tol2": float(cat(tol).mean()),
            "kinetic_agreement": float(cat(kinetic).mean())}


def ruptures_baseline(d, n_true):
    """What a user would pick instead: PELT-free binary segmentation on the raw channels,
    told the true number of cycles (an advantage the thesis's method does not get)."""
    x = d.raw[:, :19].astype(float)
    x = (x - x.mean(0)) / (x.std(0) + 1e-9)
    bkps = rpt.Binseg(model="l2").fit(x).predict(n_bkps=max(1, n_true - 1))
    return [0.0] + [float(d.times[b]) for b in bkps[:-1]]


def segmentation_table(sigma, idle):
    rows = []
    for name in PERIODIC_SCENARIOS:
        for d in generate(name, seed=11):
            g = extract_action_gist(d.raw, d.times, CM, GistParams(sigma=sigma, idle_method=idle))
            seg = segment_periodic(g)
            fused = fuse_with_tactile(seg.candidates, tactile_segmentations(d.contact))
            row = {"scenario": name}
            for method, times in (("glove", d.times[list(seg.boundaries)]),
                                  ("fusion", d.times[list(fused.boundaries)]),
                                  ("ruptures_binseg", ruptures_baseline(d, d.cycle_starts.size))):
                s = evaluate_segmentation(times, d.cycle_starts)
                row[method] = {"repeat": s.repeat, "miss": s.miss, "exceed": s.exceed,
                               "errors_s": [round(e, 3) for e in s.errors_s]}
            rows.append(row)
    summary = {}
    for method in ("glove", "fusion", "ruptures_binseg"):
        rep = sum(r[method]["repeat"] for r in rows)
        me = sum(r[method]["miss"] + r[method]["exceed"] for r in rows)
        errs = [e for r in rows for e in r[method]["errors_s"]]
        summary[method] = {"repeat": rep, "miss": sum(r[method]["miss"] for r in rows),
                           "exceed": sum(r[method]["exceed"] for r in rows),
                           "miss_plus_exceed_fraction": me / rep,
                           "median_error_s": float(np.median(errs)) if errs else None,
                           "fraction_errors_under_0.2s": float(np.mean(np.array(errs) < 0.2)) if errs else None}
    return rows, summary


def main():
    out = {"action_gist": {}, "segmentation": {}}
    demos = [d for sc in GIST_SCENARIOS for d in generate(sc, seed=21)]
    periodic_demos = [d for sc in PERIODIC_SCENARIOS for d in generate(sc, seed=21)]
    # "thesis": the literal defaults; "best": GistParams.best (quantisation-aware stillness).
    for setting, make in (("thesis", GistParams), ("best", GistParams.best)):
        for idle in (1, 2, 3):
            for sigma in (2, 3, 5, 10):
                p = make(sigma=sigma, idle_method=idle)
                out["action_gist"][f"{setting}_idle{idle}_sigma{sigma}"] = {
                    "gist_scenarios": agreement(demos, p),
                    "periodic_scenarios": agreement(periodic_demos, p),
                    "all": agreement(demos + periodic_demos, p)}
    for idle in (1, 2, 3):
        for sigma in (2, 3, 5):
            rows, summary = segmentation_table(sigma, idle)
            out["segmentation"][f"idle{idle}_sigma{sigma}"] = summary
            if (idle, sigma) == (2, 2):
                out["segmentation_table_idle2_sigma2"] = rows
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
