"""Accuracy of the action gist and the periodic segmentation, cross-validated (JSON).

Three generators, each from a different description of data-glove behaviour:

* ``synth`` (:mod:`gist.synth`, the project's own): minimum-jerk strokes, a CyberGlove 22
  with gap abduction sensors, 8 bits, steady tremor, twitches, touch jumps. **Every default
  of** :class:`gist.units.GistSettings` **and of the self-scaling segmentation was chosen on
  this generator only** (``tuned_on`` in the output).
* ``tremor`` (:mod:`gist.synth_glove_tremor`): another make of glove (20 sensors, another
  wire order, own abduction sensors, reversed sensors), skewed bell velocities with speed
  varying within a motion, tremor bursts, hysteresis, drift; 8 bits.
* ``contact`` (:mod:`gist.synth_glove_contact`): 12 bits, sensors grouped by joint type,
  cross-talk between flexion and abduction sensors, trapezoidal velocities, touch jumps
  with creep, twitches, 1.5-3 counts of noise.

Per generator and rate (15, 30, 60, 120 Hz): frame agreement (exact and with 2 frames of
tolerance either side of each true label change), for the defaults and for ``--best``
(:meth:`GistSettings.best`), and the exact agreement of each idle method; segmentation without a scale given
(:func:`gist.segmentation_scale.segment_self_scaling`): miss, exceed (0.4 s window) and
median boundary error, and for comparison Algorithm 1 alone at the old setting (sigma 5
frames, the thesis's default). Truth idle runs shorter than ``L_idle_min`` (0.75 s) are not
idle motions (:meth:`gist.synth.SyntheticDemo.truth_for`).

Run: ``python benchmarks/gist_accuracy.py > accuracy.json`` (a few minutes); ``--quick``
takes the rates 15 and 60 only.
"""

import json
import sys
import time

import numpy as np

from gist import synth, synth_glove_contact, synth_glove_tremor
from gist.action import GistParams, extract_action_gist
from gist.evaluation import boundary_score, frame_agreement
from gist.segmentation import segment_periodic
from gist.segmentation_scale import segment_self_scaling
from gist.units import TUNED_ON, GistSettings, extract
from handio.gloves import load_glove_layout

CM22 = load_glove_layout("cyberglove_22").channel_map()
GIST_SCENARIOS = ("screw_cap", "screw_cap_reverse", "star_prism", "ladle")
SEED = 21  # the generators' seed for every figure here


def gist_set(gen: str, rate: float):
    """Demonstrations for frame agreement (non-periodic and periodic) and the channel map."""
    if gen == "synth":
        demos = [d for sc in GIST_SCENARIOS for d in synth.generate(sc, seed=SEED, rate=rate)]
        demos += [d for sc in synth.PERIODIC_SCENARIOS for d in synth.generate(sc, seed=SEED, rate=rate)]
        return demos, CM22
    mod = synth_glove_tremor if gen == "tremor" else synth_glove_contact
    return mod.generate(SEED, rate, False, 8) + mod.generate(SEED + 1, rate, True, 4), mod.channel_map()


def periodic_set(gen: str, rate: float):
    """Periodic demonstrations with true cycle starts, and the channel map."""
    if gen == "synth":
        return [d for sc in synth.PERIODIC_SCENARIOS for d in synth.generate(sc, seed=SEED, rate=rate)], CM22
    mod = synth_glove_tremor if gen == "tremor" else synth_glove_contact
    return mod.generate(SEED + 1, rate, True, 8), mod.channel_map()


def agreement(demos, cm, settings: GistSettings) -> dict:
    exact, tol = [], []
    for d in demos:
        g, report = extract(d.raw, d.times, cm, settings, d.raw_bits)
        e, t = frame_agreement(g, d.truth_for(report["frames"]["idle_min_length"]))
        exact.append(e)
        tol.append(t)
    return {
        "exact": round(float(np.concatenate(exact).mean()), 4),
        "tolerance_2_frames": round(float(np.concatenate(tol).mean()), 4),
    }


def _summary(scores) -> dict:
    cycles = sum(s.cycles for s in scores)
    miss, exceed = sum(s.miss for s in scores), sum(s.exceed for s in scores)
    errors = [e for s in scores for e in s.errors_s if np.isfinite(e)]
    return {
        "cycles": cycles,
        "miss": miss,
        "exceed": exceed,
        "miss_plus_exceed_fraction": round((miss + exceed) / max(cycles, 1), 4),
        "median_error_s": round(float(np.median(errors)), 4) if errors else None,
    }


def segmentation(demos, cm, settings: GistSettings) -> dict:
    auto, old = [], []
    for d in demos:
        try:
            found = segment_self_scaling(d.raw, d.times, cm, settings, d.raw_bits).times_s
        except ValueError:
            found = ()
        auto.append(boundary_score(found, d.cycle_starts))
        g = extract_action_gist(d.raw, d.times, cm, GistParams(sigma=5.0), d.raw_bits)
        try:
            old_found = d.times[list(segment_periodic(g).boundaries)]
        except ValueError:
            old_found = ()
        old.append(boundary_score(old_found, d.cycle_starts))
    return {"self_scaling": _summary(auto), "algorithm1_sigma_5_frames": _summary(old)}


def main() -> None:
    rates = (15.0, 60.0) if "--quick" in sys.argv else (15.0, 30.0, 60.0, 120.0)
    t0 = time.perf_counter()
    out: dict = {
        "tuned_on": TUNED_ON,
        "defaults": GistSettings().__dict__,
        "best": GistSettings.best().__dict__,
        "generators": {},
    }
    for gen in ("synth", "tremor", "contact"):
        per_rate = {}
        for rate in rates:
            demos, cm = gist_set(gen, rate)
            pdemos, pcm = periodic_set(gen, rate)
            per_rate[f"{rate:g}Hz"] = {
                "agreement": {
                    "defaults": agreement(demos, cm, GistSettings()),
                    "best": agreement(demos, cm, GistSettings.best()),
                },
                "segmentation": {
                    "defaults": segmentation(pdemos, pcm, GistSettings()),
                    "best": segmentation(pdemos, pcm, GistSettings.best()),
                },
                # §3.3.3's three idle methods under the otherwise default settings
                "idle_methods": {str(m): agreement(demos, cm, GistSettings(idle_method=m))["exact"] for m in (1, 2, 3)},
                "demonstrations": len(demos),
                "periodic_demonstrations": len(pdemos),
            }
        out["generators"][gen] = {"used_for_tuning": gen == "synth", "rates": per_rate}
    out["seconds"] = round(time.perf_counter() - t0, 1)
    print(json.dumps(out, indent=1, default=list))


if __name__ == "__main__":
    main()
