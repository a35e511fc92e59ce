"""Bad input to the ``handio gist`` commands: one line and exit 2, never a traceback, never an
input file overwritten (issue 29)."""

import hashlib

import numpy as np
import pytest

from gist.synth import SENSORS_22, generate
from handio.cli import main
from handio.config import config_path
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.recording.glove_files import GloveRecording, load_glove_recording, save_glove_recording_csv


@pytest.fixture
def rec(tmp_path):
    """A synthetic screw-cap demonstration as CSV, with its tactile contact file."""
    d = generate("screwdriver", 1)[0]
    path = tmp_path / "R.csv"
    save_glove_recording_csv(path, GloveRecording(d.times, d.raw, SENSORS_22))
    contact = np.column_stack([d.times] + [d.contact[f].astype(int) for f in ("TH", "FF", "MF", "RF", "LF")])
    np.savetxt(
        tmp_path / "R.tactile.csv",
        contact,
        delimiter=",",
        header="time,TH,FF,MF,RF,LF",
        comments="",
        fmt=["%.6f"] + ["%d"] * 5,
    )
    return path


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _fails(argv, capsys, match):
    """Run the CLI in-process: exit 2 with one line on stderr that matches."""
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1 and len(err) < 300, err
    assert __import__("re").search(match, err), err
    return err


@pytest.mark.parametrize("option", ["--json", "--plot"])
def test_extract_never_writes_over_its_recording(rec, capsys, option):
    before = _sha(rec)
    _fails(["gist", "extract", rec, option, rec], capsys, "is the input .* it would be overwritten")
    assert _sha(rec) == before


def test_outputs_in_bad_places_are_refused_before_any_work(rec, tmp_path, capsys):
    (tmp_path / "folder.json").mkdir()
    _fails(["gist", "extract", rec, "--json", tmp_path / "folder.json"], capsys, "is a folder, not a file")
    _fails(["gist", "extract", rec, "--json", tmp_path / "no" / "g.json"], capsys, "does not exist")
    _fails(["gist", "extract", rec, "--plot", tmp_path / "g.txt"], capsys, "unknown image format")
    _fails(["gist", "segment", rec, "--plot", rec], capsys, "would be overwritten")
    _fails(["gist", "synth", "screw_cap", "--out", rec], capsys, "is a file, not a folder")
    layout = tmp_path / "glove.yaml"
    layout.write_text(config_path("gloves", "cyberglove_22.yaml").read_text())
    before = _sha(layout)
    _fails(["gist", "extract", rec, "--glove", layout, "--json", layout], capsys, "would be overwritten")
    assert _sha(layout) == before


@pytest.mark.parametrize(
    "argv",
    [["gist", "extract", "R.csv", "--sigma", value] for value in ("0", "-1", "nan", "inf", "1e9", "five")]
    + [["gist", "synth", "screw_cap", "--out", "x", "--seed", value] for value in ("-1", "1e3", str(2**40))]
    + [
        ["gist", "state", "s.npz", "--action", "g.json", "--out", "s.yaml", option, value]
        for option, value in (
            ("--min-stage-frames", "0"),
            ("--kept-threshold", "nan"),
            ("--image-radius", "2"),
            ("--tactile-threshold", "-inf"),
        )
    ],
)
def test_bad_numbers_are_refused_by_the_argument_parser(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "error: argument" in capsys.readouterr().err


def test_a_byte_order_mark_is_read_and_other_encodings_are_one_line(rec, tmp_path, capsys):
    layout = load_glove_layout("cyberglove_22")
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + rec.read_bytes())  # as a spreadsheet saves it
    assert np.array_equal(load_glove_recording(bom, layout).raw, load_glove_recording(rec, layout).raw)
    assert main(["gist", "extract", str(bom)]) == 0
    capsys.readouterr()
    latin = tmp_path / "latin.csv"
    latin.write_bytes(rec.read_bytes().replace(b"time", "tíme".encode("latin-1"), 1))
    _fails(["gist", "extract", latin], capsys, r"not UTF-8 text \(byte 1")
    (tmp_path / "folder.csv").mkdir()
    _fails(["gist", "extract", tmp_path / "folder.csv"], capsys, "is a folder, not a file")
    nul = tmp_path / "nul.csv"
    nul.write_bytes(rec.read_bytes()[:200] + b"\x00\x00")
    _fails(["gist", "extract", nul], capsys, "NUL byte")


@pytest.mark.parametrize("rows", [1, 2, 3])
def test_a_too_short_recording_is_refused_not_an_empty_gist(rec, tmp_path, capsys, rows):
    short = tmp_path / "short.csv"
    short.write_text("\n".join(rec.read_text().splitlines()[: rows + 1]) + "\n")
    # sigma is in seconds: the default 0.2 s is 3 frames of this 15 Hz recording, plus one
    need = 2 if rows < 2 else 4
    _fails(["gist", "extract", short], capsys, rf"{rows} frame\(s\); an action gist needs at least {need}")
    assert main(["gist", "extract", str(short), "--sigma", "0.05"]) == (0 if rows >= 2 else 2)


def test_a_layout_without_fingers_is_refused(rec, tmp_path, capsys):
    text = config_path("gloves", "cyberglove_22.yaml").read_text()
    head = text[: text.index("\nfingers:") + 1]
    bad = tmp_path / "nofingers.yaml"
    bad.write_text(head + "fingers: {}\n")
    with pytest.raises(ConfigError, match="fingers: Dictionary should have at least 1 item"):
        load_glove_layout(bad)
    _fails(["gist", "extract", rec, "--glove", bad], capsys, "fingers")


def test_values_the_csv_reader_refuses(rec, tmp_path):
    layout = load_glove_layout("cyberglove_22")
    lines = rec.read_text().splitlines()
    cells = lines[3].split(",")
    for value, match in (("1e309", "not finite"), ("1e308", "outside 0..255"), ("nan", "not finite")):
        bad = tmp_path / "bad.csv"
        bad.write_text("\n".join([*lines[:3], ",".join([cells[0], value, *cells[2:]]), *lines[4:]]))
        with pytest.raises(ConfigError, match=match):
            load_glove_recording(bad, layout)


def test_segment_and_rank_failures_are_one_line(rec, tmp_path, capsys):
    still = tmp_path / "still.csv"
    lines = rec.read_text().splitlines()
    still.write_text("\n".join([lines[0]] + [f"{0.05 * i:.6f}," + ",".join(["100"] * 22) for i in range(60)]))
    _fails(["gist", "segment", still], capsys, "no periodic segmentation")
    tactile = tmp_path / "R.tactile.csv"
    bad = tmp_path / "bad.tactile.csv"
    bad.write_text(tactile.read_text().replace("time,TH", "time,XX", 1))
    _fails(["gist", "segment", rec, "--tactile", bad], capsys, r"unknown or repeated columns \['XX'\]")
    bad.write_text("\n".join(tactile.read_text().splitlines()[:10]))
    _fails(["gist", "segment", rec, "--tactile", bad], capsys, "9 rows, the glove recording has")
    assert main(["gist", "segment", str(rec), "--sigma", "0.1", "--tactile", str(tactile)]) == 0
    _fails(["gist", "rank", rec, tmp_path / "missing.csv"], capsys, "does not exist")


def test_a_sensor_column_given_twice_is_refused(rec, tmp_path):
    lines = rec.read_text().splitlines()
    header = lines[0].split(",")
    header[2] = header[1]
    bad = tmp_path / "twice.csv"
    bad.write_text("\n".join([",".join(header), *lines[1:]]))
    with pytest.raises(ConfigError, match="given more than once"):
        load_glove_recording(bad, load_glove_layout("cyberglove_22"))
