"""Settings in seconds and degrees (gist.units), the idle methods, --best, self-scaling
segmentation and the vectorised CSV reader."""

import csv
import io
import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gist import synth, synth_glove_contact, synth_glove_tremor
from gist.action import GistParams, extract_action_gist
from gist.evaluation import boundary_score, frame_agreement
from gist.segmentation_scale import NoRepetition, estimate_period, segment_self_scaling
from gist.units import GistSettings, extract, measure_noise, resolve
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.recording.glove_files import parse_glove_csv

LAYOUT = load_glove_layout("cyberglove_22")
CM = LAYOUT.channel_map()

# a two-finger demonstration in continuous time: (finger, start s, duration s, degrees of
# DIP, PIP, abduction gap, MCP), sampled at any rate and quantised to 8 bits
_COLS = {"FF": (6, 5, 10, 4), "MF": (9, 8, 10, 7)}
_SCRIPT = [
    ("FF", 0.8, 0.7, (15, 20, 6, 12)),
    ("MF", 1.2, 0.8, (14, 22, -6, 10)),
    ("FF", 2.8, 0.6, (-15, -20, -6, -12)),
    ("MF", 3.4, 0.7, (-14, -22, 6, -10)),
    ("FF", 4.8, 0.8, (12, 18, -5, -10)),
]


def _demonstration(rate, duration=6.5, script=_SCRIPT):
    t = np.arange(int(round(duration * rate))) / rate
    angle = np.zeros((t.size, 22))
    for f, start, d, amp in script:
        tau = np.clip((t - start) / d, 0, 1)
        done = tau**3 * (10 - 15 * tau + 6 * tau**2)
        for col, a in zip(_COLS[f], amp):
            angle[:, col] += a * done
    return t, np.clip(np.round(128 + angle * 256 / 90), 1, 255)


def _kinetic(gist):
    return [(m.finger, m.label, m.start_time, m.end_time) for m in gist.sequence(include_idle=False)]


def test_the_same_demonstration_at_15_to_120_hz_gives_the_same_gist():
    gists = {}
    for rate in (15, 30, 60, 120):
        t, raw = _demonstration(rate)
        gists[rate] = _kinetic(extract(raw, t, CM)[0])
    for rate, seq in gists.items():
        assert [m[:2] for m in seq] == [m[:2] for m in gists[120]], rate
        assert [m[:2] for m in seq] == [("FF", 5), ("MF", 5), ("FF", 3), ("MF", 3), ("FF", 7)]
        for a, b in zip(seq, gists[120]):  # boundaries within one frame of the coarser rate
            assert abs(a[2] - b[2]) <= 1 / rate + 1e-6 and abs(a[3] - b[3]) <= 1 / rate + 1e-6


def test_frame_counted_sigma_was_not_rate_invariant():
    # the old reading (sigma 5 frames at every rate) splits or merges motions at some rate;
    # this is what the seconds-based settings fix
    seqs = []
    for rate in (15, 120):
        t, raw = _demonstration(rate)
        seqs.append([m[:2] for m in _kinetic(extract_action_gist(raw, t, CM, GistParams()))])
    assert seqs[0] != seqs[1]


def test_resolve_reports_rate_noise_and_frames():
    t, raw = _demonstration(60)
    params, report = resolve(GistSettings(), t, raw, CM)
    assert report["rate_hz"] == pytest.approx(60)
    assert report["frames"]["sigma"] == pytest.approx(GistSettings().sigma_s * 60)
    assert params.idle_min_length == round(0.75 * 60)
    assert report["settings"]["still_counts"] == 1.0  # one 8-bit count
    json.dumps(report)
    # a 12-bit glove: the stillness threshold is the same angle, 16 counts
    _, report12 = resolve(GistSettings(), t, raw * 16, CM, raw_bits=12)
    assert report12["settings"]["still_counts"] == pytest.approx(16.0)


def test_noise_is_measured_in_counts():
    rng = np.random.default_rng(0)
    raw = 2000 + rng.normal(0, 3.0, (4000, 4))
    assert measure_noise(raw, [0, 1, 2, 3]) == pytest.approx(3.0, rel=0.1)
    assert measure_noise(np.round(raw / 100), [0, 1]) < 0.2  # quantised and quiet


def _labels(raw, t, method, **kw):
    g, _ = extract(raw, t, CM, GistSettings(idle_method=method, **kw))
    return g.frame_labels("FF")


def test_each_idle_method_changes_labels_on_its_own_case():
    rate = 20
    t = np.arange(int(6 * rate)) / rate
    raw = np.full((t.size, 22), 128.0)
    # method 1 and 2: a long rest whose reading jumps by two counts on two frames; the
    # jumps give kinetic evidence around them and span more than 0.5 degree, so method 3
    # alone keeps a kinetic motion across the rest
    raw[40, 5] += 2
    raw[80, 5] += 2
    assert (_labels(raw, t, 3)[25:95] != 9).sum() >= 20
    for method in (1, 2):
        assert (_labels(raw, t, method)[25:95] != 9).sum() <= 4
    # method 2 but not 1: a pause of 0.85 s between two motions, longer than L_idle_min
    # (0.75 s) but shorter than method 1's window (1 s, 90 % still)
    t2, raw2 = _demonstration(rate, 3.5, [("FF", 0.3, 0.8, (15, 20, 6, 12)), ("FF", 1.95, 0.8, (-15, -20, -6, -12))])
    pause = slice(int(1.2 * rate), int(1.85 * rate))
    assert (_labels(raw2, t2, 2)[pause] == 9).all()
    assert (_labels(raw2, t2, 1)[pause] != 9).any()
    # method 3: a one-count creep is a kinetic motion for the MRF, and under threshold3
    raw3 = np.full((t.size, 22), 128.0)
    raw3[50:, 5] += 1
    assert (_labels(raw3, t, 3)[45:55] == 9).all()
    assert (_labels(raw3, t, 3, threshold3_deg=0.0)[45:55] != 9).any()


def _agreement(demos, cm, settings):
    ex = []
    for d in demos:
        g, rep = extract(d.raw, d.times, cm, settings, d.raw_bits)
        ex.append(frame_agreement(g, d.truth_for(rep["frames"]["idle_min_length"]))[0])
    return float(np.concatenate(ex).mean())


@pytest.mark.parametrize("rate", [15, 60])
def test_best_is_not_worse_than_the_defaults_on_any_generator(rate):
    sets = {
        "synth": ([d for sc in ("screw_cap", "star_prism") for d in synth.generate(sc, seed=5, rate=rate)], CM),
        "tremor": (synth_glove_tremor.generate(5, rate, count=3), synth_glove_tremor.channel_map()),
        "contact": (synth_glove_contact.generate(5, rate, count=3), synth_glove_contact.channel_map()),
    }
    for name, (demos, cm) in sets.items():
        assert _agreement(demos, cm, GistSettings.best()) >= _agreement(demos, cm, GistSettings()), name


def test_generators_are_reproducible_and_use_their_own_channel_maps():
    a = synth_glove_tremor.generate(3, 30, count=1)[0]
    b = synth_glove_tremor.generate(3, 30, count=1)[0]
    assert np.array_equal(a.raw, b.raw)
    assert a.raw.shape[1] == 20 and a.raw.max() <= 255
    c = synth_glove_contact.generate(3, 60, periodic=True, count=1)[0]
    assert c.raw_bits == 12 and c.raw.max() > 255 and c.cycle_starts.size >= 5
    for mod in (synth_glove_tremor, synth_glove_contact):
        layout = type(LAYOUT).model_validate(mod.layout_dict())
        assert layout.channel_map() == mod.channel_map()


@pytest.mark.slow
def test_self_scaling_segmentation_finds_the_cycles_at_several_rates():
    # no scale given: the same settings at 15 and 30 Hz (the figures at every rate and on the
    # held-out generators are in benchmarks/gist_accuracy.py; they are not all this good)
    for rate in (15, 30):
        cycles = wrong = 0
        for name in ("screwdriver", "cover_opening"):
            for demo in synth.generate(name, seed=21, rate=rate):
                seg = segment_self_scaling(demo.raw, demo.times, CM)
                score = boundary_score(seg.times_s, demo.cycle_starts)
                cycles += score.cycles
                wrong += score.miss + score.exceed
        assert wrong <= 0.1 * cycles, rate
    out = seg.to_dict()
    assert out["boundaries_s"] == pytest.approx([demo.times[b] for b in out["boundaries_frames"]])
    assert out["pattern"]["finger"] in ("TH", "FF", "MF", "RF", "LF")


@pytest.mark.slow
def test_self_scaling_segmentation_holds_on_a_glove_it_was_not_tuned_on():
    # the tremor glove (another wire order, skewed velocities, tremor bursts, hysteresis) was
    # not used to choose any constant; its cycles start after the rests between them. The
    # cut-at-a-motion segmentation this replaced missed or added 91 % of its cycles here.
    demos = synth_glove_tremor.generate(22, 30.0, True, 8)
    scores = [
        boundary_score(segment_self_scaling(d.raw, d.times, synth_glove_tremor.channel_map()).times_s, d.cycle_starts)
        for d in demos
    ]
    cycles = sum(s.cycles for s in scores)
    assert sum(s.miss + s.exceed for s in scores) <= 0.3 * cycles
    assert np.median([e for s in scores for e in s.errors_s]) <= 0.1


def test_no_repetition_is_reported():
    t, raw = _demonstration(30, 6.5, _SCRIPT[:1])
    with pytest.raises(NoRepetition):
        segment_self_scaling(raw, t, CM)
    with pytest.raises(NoRepetition, match="too short"):
        estimate_period(raw[:20], t[:20], [5])


def test_cli_segment_without_repetition_says_so_in_one_line(tmp_path, capsys):
    from handio.cli import main

    t, raw = _demonstration(30, 6.5, _SCRIPT[:1])
    path = tmp_path / "once.csv"
    rows = ["time," + ",".join(LAYOUT.sensors)] + [
        f"{ti:.6f}," + ",".join(str(int(v)) for v in r) for ti, r in zip(t, raw)
    ]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    assert main(["gist", "segment", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no periodic segmentation" in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_cli_segment_json_has_every_boundary_in_frames_and_seconds(tmp_path):
    from handio.cli import main

    demo = synth.periodic(np.random.default_rng(2), "screwdriver", rate=30)
    path = tmp_path / "rec.csv"
    rows = ["time," + ",".join(LAYOUT.sensors)] + [
        f"{ti:.6f}," + ",".join(str(int(v)) for v in r) for ti, r in zip(demo.times, demo.raw)
    ]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    out = tmp_path / "seg.json"
    assert main(["gist", "segment", str(path), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert len(data["boundaries_frames"]) == len(data["boundaries_s"]) == data["segments"] >= 3
    assert data["settings"]["rate_hz"] == pytest.approx(30, rel=1e-3)
    assert {"finger", "label"} <= set(data["pattern"])
    gist_json = tmp_path / "gist.json"
    assert main(["gist", "extract", str(path), "--json", str(gist_json)]) == 0
    assert json.loads(gist_json.read_text())["settings"]["frames"]["sigma"] == pytest.approx(0.2 * 30, rel=1e-3)


def _old_reader(text):
    rows = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    return np.array([[float(c) for c in r] for r in rows[1:]])


def test_vectorised_csv_reader_matches_float_of_each_cell():
    rng = np.random.default_rng(1)
    n = 500
    times = np.round(np.cumsum(rng.uniform(0.001, 0.1, n)), 6)
    raw = rng.integers(0, 256, (n, 22)).astype(float)
    raw[::7, 3] = rng.uniform(0, 255, n)[::7].round(4)
    lines = ["time," + ",".join(LAYOUT.sensors)]
    lines += [f"{ti:.6f}," + ",".join(f"{v:g}" for v in r) for ti, r in zip(times, raw)]
    text = "\ufeff" + "\r\n".join(lines[:200]) + "\r\n\r\n" + "\n".join(lines[200:]) + "\n"
    from handio.recording.glove_files import _parse_numbers

    body = text.split("\n", 1)[1].encode()
    assert _parse_numbers(body, 23) is not None  # the array path, not the row-by-row one
    rec = parse_glove_csv(text, LAYOUT, "x.csv")
    ref = _old_reader(text.lstrip("\ufeff"))
    assert np.array_equal(rec.times, ref[:, 0]) and np.array_equal(rec.raw, ref[:, 1:])
    # 17 significant digits and exponents go through the row-by-row parser, same values
    text2 = text.replace(",1,", ",1e0,")
    assert "1e0" in text2
    rec2 = parse_glove_csv(text2, LAYOUT, "x.csv")
    assert np.array_equal(rec2.raw, rec.raw)


@pytest.mark.parametrize(
    "body,match",
    [
        ("0,1\n1,x", "row 3, column 'G_ThumbRotate'.*not a number"),
        ("0,1\n1,nan", "row 3.*not finite"),
        ("0,1\n0,1", "row 3, column 'time'.*does not increase"),
        ("0,1\n1,1,1", "row 3: 3 columns"),
        ("0,1\n1,300", "row 3.*outside 0..255"),
        ("", "no data rows"),
    ],
)
def test_vectorised_csv_reader_names_the_row(body, match):
    layout = replace_layout_one_sensor()
    with pytest.raises(ConfigError, match=match):
        parse_glove_csv("time,G_ThumbRotate\n" + body, layout, "f.csv")


def replace_layout_one_sensor():
    data = LAYOUT.model_dump()
    data["sensors"] = ["G_ThumbRotate"]
    data["fingers"] = {"TH": {"v1": None, "v2": {"sensor": "G_ThumbRotate", "sign": 1}, "v3": None, "v4": None}}
    return type(LAYOUT).model_validate(data)


def test_settings_reject_bad_values():
    with pytest.raises(ValueError, match="sigma_s"):
        GistSettings(sigma_s=0)
    assert replace(GistSettings(), idle_method=1).idle_method == 1


def test_idle_runs_end_where_the_steady_values_end():
    # a rest, then a steady closing of 3 counts a frame: method 2's tolerance (10 % of
    # L_idle_min moving) would let the idle run reach into the motion; trimmed, it stops at
    # the last still frame
    n = 80
    raw = np.full((n, 22), 100.0)
    raw[40:, 5] += 3 * np.arange(n - 40)
    raw[40:, 6] += 2 * np.arange(n - 40)
    t = np.arange(n) / 20
    plain = GistParams(sigma=3, idle_method=2, idle_channels=(1, 2, 4))
    lab = extract_action_gist(raw, t, CM, plain).frame_labels("FF")
    trimmed = extract_action_gist(raw, t, CM, replace(plain, trim_idle=True)).frame_labels("FF")
    # frame 41 is the first that moves
    assert (lab[41:43] == 9).any()  # the untrimmed idle run eats the first moving frames
    assert (trimmed[:41] == 9).all() and (trimmed[41:] != 9).all()


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 60), st.integers(1, 25), st.integers(0, 10_000))
def test_stillness_is_the_span_over_the_trailing_window(n, window, seed):
    from gist.idle import still_frames

    x = np.round(np.random.default_rng(seed).normal(0, 1, (n, 3)) * 2)
    spans = np.array([np.ptp(x[max(0, i - window) : i + 1], axis=0).max() for i in range(n)])
    assert np.array_equal(still_frames(x, 1.0, window), spans <= 1.0)
