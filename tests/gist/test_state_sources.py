"""State sensors: Eq. 4.3, tactile arrays, CAMShift, synchronisation, and the thesis's examples
(Fig. 4.9, 4.13, 4.16) out of the synthetic demonstrations of gist.synth_state."""

import numpy as np
import pytest

from gist import sources
from gist.action import GistParams, extract_action_gist
from gist.state import (
    OrientationKept,
    PositionKept,
    PositionWithin,
    Rotation,
    Stage,
    StateActionGist,
    check_trial,
    motions_while,
)
from gist.sync import Stream, resample, synchronise, time_base
from gist.synth_state import bottle_rotation, prism_video, star_prism_tactile
from handio.gloves import load_glove_layout

# -- Eq. 4.3 -----------------------------------------------------------------------------------


@pytest.mark.parametrize("sign", [1, -1])
def test_eq_4_3_sign_for_anticlockwise_and_clockwise_tracks(sign):
    phi = sign * np.linspace(0, np.radians(270), 60)
    track = 0.05 * np.stack([np.cos(phi), np.sin(phi)], axis=1) + [0.3, 0.1]
    rot = sources.accumulated_rotation(track)
    # the turn of the track's direction is the angle swept, less the first step's
    assert np.sign(rot[-1]) == sign
    assert rot[-1] == pytest.approx(phi[-1] - phi[1], abs=1e-9)
    inc = sources.rotation_increments(track)
    assert inc[:2].tolist() == [0, 0] and np.all(np.sign(inc[2:]) == sign)


def test_eq_4_3_min_step_keeps_a_still_trackers_noise_out():
    rng = np.random.default_rng(0)
    still = rng.normal(0, 0.0008, (200, 2))
    assert abs(np.degrees(sources.accumulated_rotation(still)[-1])) > 90  # noise turns at random
    assert np.degrees(sources.accumulated_rotation(still, min_step=0.004, smooth_sigma=2)[-1]) == 0.0


def test_3d_tracks_rotate_about_the_given_axis():
    phi = np.linspace(0, np.pi, 40)
    track = np.stack([np.cos(phi), np.sin(phi), 0.1 * phi], axis=1)
    assert sources.accumulated_rotation(track)[-1] > 0
    assert sources.accumulated_rotation(track, axis=[0, 0, -1])[-1] < 0


def test_twist_and_tilt_of_a_quaternion_track():
    half = np.radians(np.linspace(0, 400, 100)) / 2  # 400 degrees about z, crossing +-180
    q = np.stack([np.cos(half), 0 * half, 0 * half, np.sin(half)], axis=1)
    assert np.degrees(sources.twist_rotation(q)[-1]) == pytest.approx(400)
    assert np.degrees(sources.twist_rotation(q, axis=(0, 0, -1))[-1]) == pytest.approx(-400)
    assert np.allclose(sources.tilt(q), 0, atol=1e-6)
    tipped = np.array([[1, 0, 0, 0], [np.cos(0.25), np.sin(0.25), 0, 0]])
    assert sources.tilt(tipped)[-1] == pytest.approx(0.5)


# -- tactile arrays ----------------------------------------------------------------------------


def test_tactile_chain_on_a_noisy_array():
    rng = np.random.default_rng(2)
    t = np.arange(5000) / 500.0
    truth = ((t > 1) & (t < 3)) | ((t > 5) & (t < 5.6)) | ((t > 7) & (t < 9))
    frames = 12.0 * truth[:, None] * np.ones(16) + np.abs(rng.normal(0, 1.5, (5000, 16)))
    frames[rng.random(5000) < 0.02] += 150.0  # electrical spikes on every cell
    frames[2000:2010] = np.nan  # lost frames inside a touch
    glove = np.arange(250) / 25.0
    contact = sources.tactile_contact(t, frames, glove)
    want = np.interp(glove, t, truth.astype(float)) > 0.5
    assert np.mean(contact == want) > 0.97
    ups = np.count_nonzero(np.diff(contact.astype(int)) == 1)
    assert ups == 3  # no fragments from spikes or lost frames
    # without the median filter, the spikes make fragments
    raw = sources.fingertip_sum(frames) > sources.TactileFilter().threshold
    assert np.count_nonzero(np.diff(raw.astype(int)) == 1) > 10


def test_median_filter_and_interpolation_helpers():
    x = np.array([1.0, 1.0, 50.0, 1.0, 1.0, np.nan, np.nan, 3.0])
    assert sources.median_filter(x, 3)[2] == 1.0
    assert sources.interpolate_gaps(np.array([1.0, np.nan, np.nan, 4.0])).tolist() == [1, 2, 3, 4]
    assert sources.downsample_binary(np.arange(10), np.arange(10) >= 5, np.array([1.5, 7.5])).tolist() == [False, True]
    with pytest.raises(ValueError, match="odd"):
        sources.TactileFilter(median_width=4)


# -- synchronisation ---------------------------------------------------------------------------


def test_streams_of_different_rates_on_one_time_base():
    tr = Stream(np.arange(0, 10, 1 / 14), np.arange(0, 10, 1 / 14) * 0.01, "polhemus", "distance")
    ta = Stream(np.arange(0, 10.5, 1 / 500), np.arange(0, 10.5, 1 / 500) > 5, "tekscan", "contact")
    ang = Stream(
        np.array([0.0, 1.0, 2.0, 10.0]),
        np.radians([170.0, 179.0, -179.0, -170.0]),
        "polhemus",
        "angle",
    )
    base = time_base({"d": tr, "c": ta, "a": ang}, 101)
    assert base[0] == 0 and base[-1] == pytest.approx(tr.times[-1])
    s = synchronise({"d": tr, "c": ta, "a": ang}, base)
    assert np.allclose(s.signal("d").values, base * 0.01)
    assert s.signal("c").values.dtype == bool and s.signal("c").values[base > 5.01].all()
    assert np.degrees(s.signal("a").values[base <= 2][-1]) == pytest.approx(
        179 + 2 * (base[base <= 2][-1] - 1), abs=1e-6
    )
    assert s.signal("d").source_times is tr.times and s.progress[-1] == 1.0
    with pytest.raises(ValueError, match="does not increase"):
        Stream(np.array([0.0, 0.0]), np.zeros(2), "x", "distance")
    # Contact holds the latest sample (what an online check sees then), never the nearest
    # later one: the touch sampled at 5.002 s is not there at 5.0019 s.
    assert resample(ta, np.array([5.0019, 5.0021])).tolist() == [False, True]


# -- the thesis's examples ---------------------------------------------------------------------


def _whole(criterion):
    return StateActionGist(name="whole", stages=(Stage(end=1.0, criteria=(criterion,)),))


def _bottle_samples(drift=0.0):
    demo = bottle_rotation(np.random.default_rng(0), drift_m=drift)
    sig = demo.signals()
    return demo, synchronise(sig, sig["wrist_bottle.distance"].times)


def test_fig_4_9_the_bottle_keeps_its_distance_to_the_wrist():
    kept = PositionKept(sensor="polhemus", signal="wrist_bottle.distance", threshold=0.03, smooth_sigma=3)
    demo, s = _bottle_samples()
    res = check_trial(_whole(kept), s).stages[0].criteria[0]
    assert res.passed and res.value < 0.02
    # the x difference varies (Fig. 4.9), and a bottle slipping away by 5 mm/s does not keep it
    x = s.signals["wrist_bottle.difference"]
    s_x = type(s)(s.times, s.progress, {"x": type(x)(x.values[:, 0], "polhemus", "distance")})
    assert not check_trial(_whole(kept.model_copy(update={"signal": "x"})), s_x).passed
    _, drifting = _bottle_samples(drift=0.005)
    assert not check_trial(_whole(kept), drifting).passed


def test_fig_4_11_the_bottle_turns_clockwise_with_a_stable_pitch():
    demo, s = _bottle_samples()
    rot = Rotation(sensor="polhemus", signal="bottle.rotation", direction="clockwise", min_angle_deg=180)
    res = check_trial(_whole(rot), s).stages[0].criteria[0]
    truth = np.degrees(demo.true_rotation[-1])
    assert res.passed and truth < 0 and res.value == pytest.approx(truth, rel=0.15)
    pitch = OrientationKept(sensor="polhemus", signal="bottle.pitch", threshold_deg=10, smooth_sigma=2)
    assert check_trial(_whole(pitch), s).passed


def test_camshift_tracks_the_prism_and_fig_4_13_it_moves_at_most_5_percent():
    pytest.importorskip("cv2")
    from gist.camera import track_camshift

    demo = prism_video(np.random.default_rng(1), n_frames=25, size=(320, 240))
    track = track_camshift(demo.frames, demo.initial_window)
    assert np.abs(track.centres - demo.centres).max() < 0.03
    assert np.all(np.ptp(track.centres, axis=0) < 0.05)  # the histogram ranges of Fig. 4.13
    stream = Stream(demo.times, track.centres, "camera", "image_position")
    within = PositionWithin(sensor="camera", signal="prism.centre", radius=0.05, reference="stage_start", norm="max")
    assert check_trial(_whole(within), synchronise({"prism.centre": stream}, demo.times)).passed
    moving = prism_video(np.random.default_rng(1), n_frames=25, size=(320, 240), drift=0.2)
    track = track_camshift(moving.frames, moving.initial_window)
    assert np.abs(track.centres - moving.centres).max() < 0.03
    stream = Stream(moving.times, track.centres, "camera", "image_position")
    assert not check_trial(_whole(within), synchronise({"prism.centre": stream}, moving.times)).passed


def test_camshift_rejects_a_window_outside_the_image():
    pytest.importorskip("cv2")
    from gist.camera import track_camshift

    with pytest.raises(ValueError, match="window"):
        track_camshift([np.zeros((10, 10, 3), np.uint8)], (5, 5, 10, 10))


def test_fig_4_16_the_thumb_reads_7_6_4_while_in_contact():
    demo = star_prism_tactile(np.random.default_rng(0))
    glove = demo.glove
    action = extract_action_gist(
        glove.raw,
        glove.times,
        load_glove_layout("cyberglove_22").channel_map(),
        GistParams(sigma=10),
    )
    contact = sources.tactile_contact(demo.times, demo.arrays["TH"], glove.times)
    truth = demo.true_contact_at(glove.times)
    assert np.mean(contact == truth["TH"]) > 0.97
    assert motions_while(action, "TH", contact, min_overlap=5) == [(7, 6, 4), (7, 6, 4)]
    # the first finger's array is insensitive (Fig. 4.15): most of its touches are lost
    ff = sources.tactile_contact(demo.times, demo.arrays["FF"], glove.times)
    assert ff.sum() < 0.5 * truth["FF"].sum()
