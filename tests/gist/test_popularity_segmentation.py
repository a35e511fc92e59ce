import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gist.action import FINGERS, ActionGist, MetaMotion
from gist.popularity import occurrence_histogram, popularity_score, rank_gists
from gist.segmentation import (
    Candidate,
    TactileSolution,
    evaluate_segmentation,
    fuse_with_tactile,
    segment_periodic,
    tactile_segmentations,
)


def _brute(gist, h):
    total = 0.0
    a = h.shape[0]
    for r, f in enumerate(FINGERS):
        labels = [lab for ff, lab in gist if ff == f]
        if not labels:
            continue
        best = -np.inf
        for cuts in itertools.combinations(range(1, a), len(labels) - 1):
            edges = (0, *cuts, a)
            best = max(best, sum(h[edges[i] : edges[i + 1], r, lab - 1].sum() for i, lab in enumerate(labels)))
        total += best
    return total


motion = st.tuples(st.sampled_from(FINGERS[:3]), st.integers(1, 9))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(motion, min_size=1, max_size=5), min_size=1, max_size=4), st.integers(5, 9))
def test_dp_score_equals_brute_force(gists, resolution):
    h = occurrence_histogram(gists, resolution)
    for g in gists:
        assert popularity_score(g, h) == pytest.approx(_brute(g, h), rel=1e-12, abs=1e-12)


def test_histogram_peak_at_the_motion_position():
    h = occurrence_histogram([[("TH", 7), ("TH", 1)]], resolution=10, position="begin")
    assert h[0, 0, 6] == pytest.approx(np.exp(-(0.05**2) / (2 * 0.5**2)))
    assert h[:, 1:, :].sum() == 0 and h[:, 0, 0].argmax() in (4, 5)
    centred = occurrence_histogram([[("TH", 7), ("TH", 1)]], resolution=10)
    assert centred[:, 0, 6].argmax() in (2, 5 - 3) and centred[:, 0, 0].argmax() == 7


def test_majority_gist_ranks_first():
    common = [("FF", 5), ("MF", 6), ("TH", 5), ("MF", 7)]
    other = [("FF", 5), ("MF", 7), ("TH", 5), ("FF", 8)]
    ranking = rank_gists([other, common, common, common, other[:2] + [("TH", 3)]])
    assert ranking[0].index in (1, 2, 3) and ranking[-1].index in (0, 4)
    with pytest.raises(ValueError, match="resolution"):
        popularity_score([("TH", 1)] * 5, occurrence_histogram([[("TH", 1)]], 3))


def _periodic_gist(n_cycles=6, period=20):
    motions = {f: [] for f in FINGERS}
    for c in range(n_cycles):
        t0 = c * period
        for f, (a, b) in {"TH": (7, 1), "FF": (5, 3)}.items():
            motions[f].append(MetaMotion(f, a, t0, t0 + 9, t0 / 10, (t0 + 9) / 10, (0, 0, 0, 0)))
            motions[f].append(MetaMotion(f, b, t0 + 10, t0 + 19, (t0 + 10) / 10, (t0 + 19) / 10, (0, 0, 0, 0)))
    # a spurious motion in the middle finger, twice, not aligned with the cycles
    motions["MF"] = [
        MetaMotion("MF", 9, 0, 32, 0, 3.2, (0,) * 4),
        MetaMotion("MF", 2, 33, 36, 3.3, 3.6, (0,) * 4),
        MetaMotion("MF", 9, 37, 80, 3.7, 8, (0,) * 4),
        MetaMotion("MF", 2, 81, 83, 8.1, 8.3, (0,) * 4),
        MetaMotion("MF", 9, 84, n_cycles * period - 1, 8.4, 12, (0,) * 4),
    ]
    return ActionGist({f: tuple(m) for f, m in motions.items()}, n_cycles * period)


def test_algorithm1_finds_the_cycles():
    seg = segment_periodic(_periodic_gist())
    assert seg.boundaries in ((0, 20, 40, 60, 80, 100), (10, 30, 50, 70, 90, 110))
    assert seg.candidates[0].norm >= seg.candidates[-1].norm
    assert all(c.label != 9 for c in seg.candidates)


def test_fusion_moves_boundaries_to_tactile():
    ranked = [Candidate("TH", 7, (0, 20, 40), 3.0), Candidate("FF", 5, (0, 10, 20, 30, 40, 50), 2.0)]
    tactile = [TactileSolution("TH", "onset", (2, 22, 41)), TactileSolution("FF", "onset", (9, 25, 45))]
    fused = fuse_with_tactile(ranked, tactile)
    assert fused.boundaries == (2, 22, 41) and fused.glove.label == 7 and fused.distance == 5
    assert fuse_with_tactile(ranked[1:], tactile[:1], count_tolerance=0).tactile is None


def test_tactile_segmentation_debounces_flicker():
    c = np.zeros(60, dtype=bool)
    c[10:20] = c[30:40] = True
    c[35] = False  # flicker
    sols = tactile_segmentations({"TH": c})
    assert [s.boundaries for s in sols] == [(10, 30), (20, 40)]


def test_evaluation_counts_miss_exceed_and_errors():
    s = evaluate_segmentation([0.1, 2.05, 3.0, 6.1], [0.0, 2.0, 4.0, 6.0], tolerance_s=0.5)
    assert (s.repeat, s.miss, s.exceed) == (4, 1, 1)
    assert sorted(np.round(s.errors_s, 3)) == [0.05, 0.1, 0.1]
