import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gist.action import (
    ActionGist,
    GistParams,
    condition_matrix,
    extract_action_gist,
    finger_differences,
    gaussian_kernel,
    idle_mask_neighbourhood,
    idle_mask_sliding_window,
    mrf_influence,
    single_similarity,
)
from gist.synth import generate, screw_cap_reverse
from handio.gloves import load_glove_layout

CM = load_glove_layout("cyberglove_22").channel_map()


@pytest.mark.parametrize(
    "close,s3,s4,label",
    [(c, a, b, lab) for (c, a, b), lab in zip(itertools.product((-1, 1), (1, -1), (1, -1)), (1, 4, 2, 3, 5, 8, 6, 7))],
)
def test_each_sign_pattern_gives_exactly_one_label(close, s3, s4, label):
    v = np.array([[0.0, 2.0 * close, 1.5 * s3, 0.5 * s4]])
    c = condition_matrix(v)[0]
    assert np.flatnonzero(c).tolist() == [label - 1]


def test_v1_decides_only_where_v2_is_zero():
    assert np.flatnonzero(condition_matrix(np.array([[3.0, 0.0, 1.0, 1.0]]))[0]).tolist() == [4]
    assert np.flatnonzero(condition_matrix(np.array([[3.0, -1.0, 1.0, 1.0]]))[0]).tolist() == [0]


def test_zero_cases():
    # zero abduction matches both quadrant halves; zero v1 and v2 matches no kinetic label
    assert np.flatnonzero(condition_matrix(np.array([[0.0, 1.0, 0.0, 1.0]]))[0]).tolist() == [4, 5]
    assert np.flatnonzero(condition_matrix(np.array([[0.0, -1.0, 0.0, 0.0]]))[0]).tolist() == [0, 1, 2, 3]
    assert not condition_matrix(np.array([[0.0, 0.0, 1.0, 1.0]])).any()
    i = single_similarity(np.array([[0.0, 1.0, 0.0, -2.0]]), eps=0.05)[0]
    assert i[6] == pytest.approx(3.05) and i[7] == pytest.approx(3.05) and i[:6].sum() == 0


@settings(max_examples=25, deadline=None)
@given(st.integers(5, 120), st.floats(0.5, 12.0), st.integers(0, 10_000))
def test_convolution_equals_full_sum(n, sigma, seed):
    rng = np.random.default_rng(seed)
    intensity = rng.random((n, 8)) * (rng.random((n, 8)) < 0.4)
    t = np.arange(n)
    g = np.exp(-((t[:, None] - t[None, :]) ** 2) / (2 * sigma**2)) / (sigma * np.sqrt(2 * np.pi))
    full = g @ intensity
    np.testing.assert_allclose(mrf_influence(intensity, sigma), full, rtol=1e-12, atol=1e-13)


def test_kernel_is_the_density():
    k = gaussian_kernel(3.0)
    assert k.sum() == pytest.approx(1.0, abs=1e-12)
    assert k.max() == pytest.approx(1 / (3.0 * np.sqrt(2 * np.pi)))


def test_idle_methods_on_a_known_signal():
    still = np.ones(100, dtype=bool)
    still[40:60] = False
    still[10] = False  # one noisy frame in a pause
    m1 = idle_mask_sliding_window(still, 20, 0.9, 5)
    m2 = idle_mask_neighbourhood(still, 15, 0.1)
    for m in (m1, m2):
        assert m[10] and m[25] and not m[50]
    assert not idle_mask_neighbourhood(np.ones(10, bool), 15, 0.1).any()


def test_small_amplitude_motion_becomes_idle():
    n = 80
    raw = np.full((n, 22), 100.0)
    raw[20:30, 5] += np.arange(10) // 9  # one count: below 0.5 degree
    raw[50:70, 5] += np.arange(20) * 2  # a real closing
    g = extract_action_gist(raw, np.arange(n) / 20, CM, GistParams(sigma=3, idle_method=3))
    lab = g.frame_labels("FF")
    assert lab[25] == 9 and lab[60] in (5, 6, 7, 8)


def test_gist_json_round_trip():
    d = generate("screw_cap", 3)[0]
    g = extract_action_gist(d.raw, d.times, CM)
    back = ActionGist.from_json(g.to_json())
    assert back == g
    with pytest.raises(ValueError, match="n_frames"):
        ActionGist.from_dict({"motions": {}})


def test_bad_inputs_name_the_problem():
    with pytest.raises(ValueError, match="sigma"):
        GistParams(sigma=0)
    with pytest.raises(ValueError, match="times"):
        extract_action_gist(np.zeros((5, 22)), np.zeros(4), CM)
    raw = np.zeros((5, 22))
    raw[2, 3] = np.nan
    with pytest.raises(ValueError, match=r"raw\[2, 3\]"):
        extract_action_gist(raw, np.arange(5.0), CM)


def _dominant(gist, finger):
    lab = gist.frame_labels(finger)
    lab = lab[lab != 9]
    return int(np.bincount(lab, minlength=10).argmax())


# §3.4.3's reverse meta motions, written out here rather than taken from gist.action (whose
# table the generator also uses to script the clockwise twist)
THESIS_REVERSE = {1: 7, 7: 1, 2: 8, 8: 2, 3: 5, 5: 3, 4: 6, 6: 4}


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_reverse_movement_gives_reverse_pairs(seed):
    # the same twist anticlockwise and clockwise: at the middle of each finger's twist stroke
    # the two gists read the scripted label and its reverse (TH 7/1, FF 5/3, MF 2/8)
    rng = np.random.default_rng(seed)
    acw = screw_cap_reverse(rng, clockwise=False)
    cw = screw_cap_reverse(rng, clockwise=True)
    ga, gc = (extract_action_gist(d.raw, d.times, CM) for d in (acw, cw))
    for f in ("TH", "FF", "MF"):
        twist_a = next(s for s in acw.strokes if s.finger == f)
        twist_c = next(s for s in cw.strokes if s.finger == f)
        la = int(ga.frame_labels(f)[int((twist_a.start + twist_a.duration / 2) * 20)])
        lc = int(gc.frame_labels(f)[int((twist_c.start + twist_c.duration / 2) * 20)])
        assert (la, lc) == (twist_a.label, twist_c.label), f
        assert THESIS_REVERSE[la] == lc, f


def test_labels_change_slowly_with_sigma():
    d = generate("star_prism", 2)[0]
    prev = None
    changes = []
    for sigma in range(1, 21):
        g = extract_action_gist(d.raw, d.times, CM, GistParams(sigma=sigma))
        lab = np.stack([g.frame_labels(f) for f in ("TH", "FF", "MF", "RF")])
        if prev is not None:
            changes.append(np.mean(lab != prev))
        prev = lab
    assert max(changes[3:]) < 0.15  # from sigma 4 on, one step of sigma moves few frames
    assert np.mean(changes) < 0.08


def test_quantisation_flicker_is_still_but_slow_motion_is_not():
    from gist.action import still_frames

    flicker = np.tile([[10.0], [11.0]], (10, 1))
    ramp = np.arange(20.0)[:, None]
    assert still_frames(flicker, 1, 3).all()
    assert not still_frames(ramp, 1, 3)[3:].any()
    assert np.array_equal(still_frames(flicker, 0, 1)[1:], np.zeros(19, bool))


def test_truth_for_absorbs_pauses_shorter_than_an_idle_motion():
    d = generate("screw_cap", 3)[0]
    d.truth["FF"][:] = 9
    d.truth["FF"][10:20], d.truth["FF"][24:40] = 5, 7  # a 4-frame pause between two strokes
    t = d.truth_for(15)["FF"]
    assert t[20:22].tolist() == [5, 5] and t[22:24].tolist() == [7, 7]
    assert t[:10].tolist() == [5] * 10 and (t[40:] == 9).all()


def test_fft_labels_match_the_direct_sum_of_eq_3_2():
    # at 100 Hz and sigma 0.2 s (20 frames, a radius of 80 > 48) the labels come from the
    # float32 FFT path; they must be those of the exact float64 banded sum of Eq. 3.2
    # wherever the evidence stands clear of float32's rounding (1e-3 of the largest
    # influence: only the kernel's far tails are below), and the gists must be the same
    from gist import mrf
    from gist.units import GistSettings, resolve

    for seed in (3, 4):
        d = generate("screw_cap", seed, rate=100.0)[0]
        for f in ("TH", "FF", "MF"):
            _, v = finger_differences(d.raw.astype(float), CM[f])
            assert v.shape[0] > 4 * 80
            fast = mrf.kinetic_labels(v, 20.0, 0.01, 4.0)
            p = _banded(mrf.single_similarity(v, 0.01), 20.0, 4.0)
            clear = p.max(axis=1) > 1e-3 * p.max()
            assert clear.mean() > 0.5 and np.array_equal(fast[clear], mrf.labels_from_influence(p)[clear]), f
        params, _ = resolve(GistSettings(), d.times, d.raw, CM)
        assert params.sigma * params.truncate > 48
        fft_gist = extract_action_gist(d.raw, d.times, CM, params)
        saved, mrf._FFT_RADIUS = mrf._FFT_RADIUS, 10**9
        try:
            assert extract_action_gist(d.raw, d.times, CM, params) == fft_gist
        finally:
            mrf._FFT_RADIUS = saved


def _banded(intensity, sigma, truncate):
    """Eq. 3.2 by the exact banded product (the FFT path switched off)."""
    from gist import mrf

    saved = mrf._FFT_RADIUS
    mrf._FFT_RADIUS = 10**9
    try:
        return mrf.mrf_influence(intensity, sigma, truncate)
    finally:
        mrf._FFT_RADIUS = saved


def test_gist_dict_holds_every_field_of_a_meta_motion():
    # to_dict writes the fields out (asdict deep-copies, too slow for an hour of motions)
    import dataclasses

    d = generate("screw_cap", 1)[0]
    g = extract_action_gist(d.raw, d.times, CM)
    for f, ms in g.to_dict()["motions"].items():
        assert ms == [dataclasses.asdict(m) for m in g.motions[f]]
    assert ActionGist.from_json(g.to_json()) == g
