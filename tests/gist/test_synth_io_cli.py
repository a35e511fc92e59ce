import argparse
import re

import numpy as np
import pytest

from gist.action import FINGERS
from gist.idle import IDLE
from gist.synth import SENSORS_22, generate, periodic
from handio.cli.gist import add_gist_parser, run_gist_demo
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.recording.glove_files import GloveRecording, load_glove_recording, save_glove_recording_csv


def test_synth_is_seeded_and_realistic():
    a, b = generate("screwdriver", 5), generate("screwdriver", 5)
    assert np.array_equal(a[0].raw, b[0].raw)
    assert not np.array_equal(a[0].raw, generate("screwdriver", 6)[0].raw)
    d = a[0]
    assert d.raw.min() >= 1 and d.raw.max() <= 255 and np.all(d.raw == np.round(d.raw))
    assert d.rate == pytest.approx(15.0) and 4 <= d.cycle_starts.size <= 5
    assert set(np.unique(d.truth["TH"])) >= {7, 1, 9}
    d12 = periodic(
        np.random.default_rng(0), "screwdriver", model=__import__("gist.synth").synth.HumanModel(raw_bits=12)
    )
    assert d12.raw.max() > 255 and d12.raw.max() <= 4094
    with pytest.raises(ValueError, match="known"):
        generate("juggling")


def test_layouts_match_protocols():
    l22, l18 = load_glove_layout("cyberglove_22"), load_glove_layout("cyberglove_18")
    assert l22.sensors == SENSORS_22 and len(l18.sensors) == 18
    assert l18.fingers["FF"].v1 is None and l22.fingers["TH"].v4.sign == -1
    assert l22.channel_map()["TH"][2] == (0, 1)  # thumb rotation is v3


def test_bad_layout_names_the_field(tmp_path):
    text = (load_glove_layout.__globals__["config_path"]("gloves", "cyberglove_18.yaml")).read_text()
    bad = tmp_path / "my_glove.yaml"
    bad.write_text(text.replace("sensor: G_IndexPIJ", "sensor: G_IndexPIP"))
    with pytest.raises(ConfigError, match=r"G_IndexPIP"):
        load_glove_layout(bad)
    bad.write_text(text.replace("raw_bits: 8", "raw_bits: 10"))
    with pytest.raises(ConfigError, match=r"raw_bits"):
        load_glove_layout(bad)
    bad.write_text(text.replace("sign: -1", "sing: -1"))
    with pytest.raises(ConfigError, match=r"sing"):
        load_glove_layout(bad)
    with pytest.raises(ConfigError, match="not found"):
        load_glove_layout("no_such_glove")


def test_csv_round_trip_and_bad_files(tmp_path):
    layout = load_glove_layout("cyberglove_22")
    d = generate("star_prism", 1)[0]
    p = tmp_path / "rec.csv"
    save_glove_recording_csv(p, GloveRecording(d.times, d.raw, SENSORS_22))
    rec = load_glove_recording(p, layout)
    assert np.array_equal(rec.raw, d.raw) and np.allclose(rec.times, d.times)
    lines = p.read_text().splitlines()
    unnamed = tmp_path / "unnamed.csv"
    unnamed.write_text("\n".join(["time," + ",".join(f"c{i}" for i in range(22))] + lines[1:]))
    assert np.array_equal(load_glove_recording(unnamed, layout).raw, d.raw)
    cases = {
        "row 3, column 'G_ThumbMPJ'": lines[:2] + [lines[2].replace(lines[2].split(",")[2], "x", 1)],
        "does not increase": lines[:3] + [lines[2]],
        "column 1": ["stamp" + lines[0][4:]] + lines[1:],
        "missing": [lines[0].replace(",G_WristYaw", "")] + [r.rsplit(",", 1)[0] for r in lines[1:]],
    }
    for msg, content in cases.items():
        bad = tmp_path / "bad.csv"
        bad.write_text("\n".join(content))
        with pytest.raises(ConfigError, match=msg):
            load_glove_recording(bad, layout)
    with pytest.raises(ConfigError, match="unsupported"):
        load_glove_recording(tmp_path / "x.bag", layout)


def _parser():
    p = argparse.ArgumentParser()
    add_gist_parser(p.add_subparsers(dest="command"))
    return p


def test_cli_synth_extract_rank_segment(tmp_path, capsys):
    p = _parser()
    args = p.parse_args(["gist", "synth", "screwdriver", "--out", str(tmp_path)])
    assert args.func(args) == 0
    rec = sorted(tmp_path.glob("screwdriver_*.csv"))
    rec = [r for r in rec if not r.name.endswith(".tactile.csv")]
    out_json = tmp_path / "g.json"
    args = p.parse_args(["gist", "extract", str(rec[0]), "--sigma", "0.13", "--json", str(out_json)])
    assert args.func(args) == 0 and "TH:" in capsys.readouterr().out
    assert out_json.exists()
    args = p.parse_args(["gist", "rank", *map(str, rec)])
    assert args.func(args) == 0 and "1. " in capsys.readouterr().out
    tactile = str(rec[0]).replace(".csv", ".tactile.csv")
    args = p.parse_args(["gist", "segment", str(rec[0]), "--sigma", "0.13", "--tactile", tactile])
    assert args.func(args) == 0 and "segment starts" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        p.parse_args(["gist", "extract", str(rec[0]), "--idle", "4"])


@pytest.mark.slow
def test_gist_demo(tmp_path):
    """The demo's gist part: a popularity ranking of every demonstration, the winner's motions,
    and a segmentation that finds every cycle of the periodic demonstration."""
    text = run_gist_demo(tmp_path)
    ranked = re.findall(r"^  (\d+)\. (\S+) #(\d+): score ([\d.]+)$", text, re.M)
    demos = generate("screw_cap", seed=0)
    assert [int(place) for place, *_ in ranked] == list(range(1, len(demos) + 1))
    assert sorted(int(i) for _, _, i, _ in ranked) == list(range(len(demos)))  # each demonstration once
    assert all(demos[int(i)].name == name for _, name, i, _ in ranked)
    scores = [float(s) for *_, s in ranked]
    assert scores == sorted(scores, reverse=True) and scores[0] > scores[-1]  # most popular first (Eq. 5.3)
    block = text.split("Most popular gist (kinetic motions per finger):\n")[1].split("\nPeriodic")[0]
    rows = dict(line.strip().split(": ", 1) for line in block.splitlines())
    assert set(rows) == set(FINGERS)
    thumb = re.findall(r"(\d)\[([\d.]+)-([\d.]+)s\]", rows["TH"])
    assert len(thumb) >= 2 and all(float(a) < float(b) for _, a, b in thumb)
    assert all(label != str(IDLE) for label, _, _ in thumb)  # kinetic motions only
    cycles = len(generate("screwdriver", seed=1)[0].cycle_starts)
    table = dict(re.findall(r"^  (glove|fusion)\s+(\d+\s+\d+\s+\d+)", text, re.M))
    for method in ("glove", "fusion"):
        repeat, miss, exceed = map(int, table[method].split())
        assert (repeat, miss, exceed) == (cycles, 0, 0), (method, table[method])
    for chart in ("gist_most_popular.png", "gist_segmentation.png"):
        data = (tmp_path / chart).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 1000
