"""Bad (and good) input files for the table of tests/cli/test_bad_inputs.py, made once a session.

Every file is made the way a user gets it: a real glove recording saved as CSV and MCAP, a
real trial streamed and saved, a real action gist extracted; the bad ones are these with one
thing wrong (cut short, other bytes, a key twice, a value out of range, a folder in their place).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from gist.action import extract_action_gist
from gist.synth import SENSORS_22, generate
from handio.config import config_path
from handio.gloves import load_glove_layout
from handio.recording.glove_files import GloveRecording, save_glove_recording_csv

PLAN = "frames: 5\nrate_hz: 20\nmotions:\n  - {finger: FF, start: 0.0, delta: {FFJ3: -0.3}}\n"
"""A parameter file that streams in a fraction of a second."""

LATIN1 = b"# caf\xe9 (Latin-1, not UTF-8)\n"
"""A first line that is not UTF-8: the bytes a Windows editor writes for an accented letter."""

BILLION_LAUGHS = """\
a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
i: &i [*h,*h,*h,*h,*h,*h,*h,*h,*h]
frames: 5
motions: *i
"""


def _write_mcap(path: Path, times, raw, *, one_chunk: bool = True, message=None) -> Path:
    """A glove MCAP as ``handio record`` writes it (one chunk unless told otherwise)."""
    from handio.recording.record import McapRecorder

    rec = McapRecorder(path, chunk_interval=1e9 if one_chunk else 1e-9)
    channel = rec.add_glove(SENSORS_22, raw_bits=8)
    for i, (t, row) in enumerate(zip(times, raw)):
        msg = (
            {"host_time": float(t), "device_time": None, "seq": i, "raw": [float(v) for v in row], "status": None}
            if message is None
            else message
        )
        rec.write(channel, 1_700_000_000.0 + i * 0.05, msg, sequence=i)
    rec.close()
    return path


def _make_recordings(root: Path) -> None:
    demo = generate("screw_cap")[0]
    times = demo.times
    raw = demo.raw
    save_glove_recording_csv(root / "rec.csv", GloveRecording(times, raw, SENSORS_22, "screw_cap"))
    good = (root / "rec.csv").read_bytes()
    (root / "bom.csv").write_bytes(b"\xef\xbb\xbf" + good)  # as spreadsheets save "CSV UTF-8"
    (root / "latin1.csv").write_bytes(good.replace(b"time,", b"time\xe9,", 1))
    lines = good.splitlines(keepends=True)
    (root / "one_row.csv").write_bytes(b"".join(lines[:2]))

    layout = load_glove_layout("cyberglove_22")
    gist = extract_action_gist(raw, times, layout.channel_map(), raw_bits=8)
    text = gist.to_json(indent=1)
    (root / "gist.json").write_text(text, encoding="utf-8")
    (root / "gist_empty.json").write_bytes(b"")
    (root / "gist_truncated.json").write_text(text[: len(text) // 2], encoding="utf-8")
    (root / "gist_braces.json").write_text("{}\n", encoding="utf-8")
    data = json.loads(text)
    (root / "gist_frames0.json").write_text(json.dumps({**data, "n_frames": 0}), encoding="utf-8")
    finger = next(f for f, ms in data["motions"].items() if ms)
    nan = json.loads(text)
    nan["motions"][finger][0]["delta"] = [float("nan")] * len(nan["motions"][finger][0]["delta"])
    (root / "gist_nan.json").write_text(json.dumps(nan), encoding="utf-8")  # json writes NaN
    (root / "latin1.json").write_bytes(LATIN1 + text.encode())

    host = 100.0 + times
    _write_mcap(root / "rec.mcap", host, raw)
    whole = (root / "rec.mcap").read_bytes()
    (root / "mcap_head.mcap").write_bytes(whole[:40])  # the magic and part of the header
    (root / "mcap_cut.mcap").write_bytes(whole[: len(whole) // 2])  # inside the only chunk
    chunk = whole.find(b"\x28\xb5\x2f\xfd")  # the zstd frame of the chunk
    assert chunk > 0
    broken = bytearray(whole)
    broken[chunk + 4 : chunk + 200] = bytes(196)  # a zstd frame with zeros in its middle
    (root / "mcap_zstd.mcap").write_bytes(bytes(broken))
    (root / "mcap_foreign.mcap").write_bytes(_foreign_mcap())
    _write_mcap(root / "mcap_noraw.mcap", host[:5], raw[:5], message={"host_time": 1.0, "x": [1, 2]})
    (root / "mcap_png.mcap").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(200))
    huge = raw.copy()
    huge[3, 4] = 1e308
    _write_mcap(root / "mcap_huge.mcap", host, huge)
    back = host.copy()
    back[10] = back[5]
    _write_mcap(root / "mcap_back.mcap", back, raw)
    # A recording 0.1 ms long: a wrongly accepted '--rate 1e9' then makes 1e5 rows, not 1e9.
    _write_mcap(root / "mcap_short.mcap", 100.0 + np.array([0.0, 5e-5, 1e-4]), raw[:3])


def _foreign_mcap() -> bytes:
    """A valid MCAP from another program: a ROS-style topic with CDR bytes, no glove."""
    import io

    from mcap.writer import Writer

    buf = io.BytesIO()
    writer = Writer(buf)
    writer.start(profile="ros2", library="someone-else")
    schema = writer.register_schema(name="std_msgs/String", encoding="ros2msg", data=b"string data")
    channel = writer.register_channel(topic="/chatter", message_encoding="cdr", schema_id=schema)
    for i in range(5):
        writer.add_message(channel, log_time=i, publish_time=i, data=b"\x00\x01\x00\x00\x05\x00hello")
    writer.finish()
    return buf.getvalue()


def _make_trials(root: Path) -> None:
    from gist.sync import Stream
    from handio.controller import load_trial_plan, stream_trial
    from handio.recording.state_recordings import StateRecording, save_state_recording
    from handio.recording.trials import save_trial
    from handio.testing import FakeHand

    plan = load_trial_plan(root / "plan.yaml")
    with FakeHand() as hand:
        record = stream_trial(hand, plan)
    save_trial(root / "trial.npz", record, plan.frames)
    # A demonstration's state sensors (a tracked object position), for 'handio gist state'.
    times = np.linspace(0.0, 5.85, 118)
    position = Stream(times, np.column_stack([times * 0.01, times * 0.0, times * 0.0]), "polhemus", "position")
    save_state_recording(root / "state.npz", StateRecording({"object.position": position}))
    whole = (root / "trial.npz").read_bytes()
    (root / "trial_empty.npz").write_bytes(b"")
    (root / "trial_truncated.npz").write_bytes(whole[: len(whole) // 2])
    with np.load(root / "trial.npz", allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(str(arrays["__header__"]))
    np.savez_compressed(root / "trial_header_list.npz", **{**arrays, "__header__": np.array("[1, 2, 3]")})
    short = {k: (v[:1] if k.startswith("state.") and k != "state.time" else v) for k, v in arrays.items()}
    np.savez_compressed(root / "trial_short.npz", **short)
    assert header["format"]


def _make_yaml(root: Path) -> None:
    (root / "plan.yaml").write_text(PLAN, encoding="utf-8")
    (root / "latin1.yaml").write_bytes(LATIN1 + PLAN.encode())
    (root / "plan_dup.yaml").write_text("frames: 5\n" + PLAN, encoding="utf-8")  # frames twice
    (root / "plan_rate_inf.yaml").write_text(PLAN.replace("rate_hz: 20", "rate_hz: .inf"), encoding="utf-8")
    (root / "plan_rate_tiny.yaml").write_text(PLAN.replace("rate_hz: 20", "rate_hz: 1e-300"), encoding="utf-8")
    (root / "laughs.yaml").write_text(BILLION_LAUGHS, encoding="utf-8")
    task = config_path("tasks", "cylinder_rotation.yaml").read_text(encoding="utf-8")
    (root / "task_signal.yaml").write_text(
        task.replace("signal: object.rotation", "signal: object.rotashun"), encoding="utf-8"
    )
    (root / "latin1_task.yaml").write_bytes(LATIN1 + task.encode())
    spec = config_path("hands", "shadow_e_right.yaml").read_text(encoding="utf-8")
    spec_inf, n = re.subn(r"max_velocity: 2\.0", "max_velocity: .inf", spec, count=1)
    assert n == 1
    (root / "spec_inf.yaml").write_text(spec_inf, encoding="utf-8")
    layout = config_path("gloves", "cyberglove_22.yaml").read_text(encoding="utf-8")
    head, _, _ = layout.partition("\nfingers:")
    (root / "layout_nofingers.yaml").write_text(head + "\nfingers: {}\n", encoding="utf-8")
    (root / "latin1_layout.yaml").write_bytes(LATIN1 + layout.encode())


def _make_runs(root: Path) -> None:
    """Learning run folders and refine sessions: one corrupt, one finished."""
    corrupt = root / "run_corrupt"
    corrupt.mkdir()
    for name in ("checkpoint.pkl", "checkpoint.json", "checkpoint.npz"):
        (corrupt / name).write_bytes(b"\x80\x04garbage, not a checkpoint")
    (corrupt / "log.jsonl").write_text('{"trials": 1}\n', encoding="utf-8")
    existing = root / "run_existing"
    existing.mkdir()
    (existing / "log.jsonl").write_text('{"trials": 40, "best_total": 3.2}\n', encoding="utf-8")
    (existing / "best_plan.yaml").write_text("# Learned by handio learn\n" + PLAN, encoding="utf-8")
    session = root / "session_corrupt"
    session.mkdir()
    (session / "refine_state.json").write_text('{"learner": {"params": [0.1, ', encoding="utf-8")
    (session / "refine_log.jsonl").write_text('{"trial": 0}\n', encoding="utf-8")


def make_files(root: Path) -> Path:
    """Write every input file of the table into ``root``; returns ``root``."""
    root.mkdir(parents=True, exist_ok=True)
    for name in (
        "plan_folder.yaml",
        "rec_folder.csv",
        "gist_folder.json",
        "trial_folder.npz",
        "task_folder.yaml",
        "layout_folder.yaml",
        "mcap_folder.mcap",
        "out_folder",
    ):
        (root / name).mkdir()  # a folder where a file is expected
    _make_yaml(root)
    _make_recordings(root)
    _make_trials(root)
    _make_runs(root)
    return root


@pytest.fixture(scope="session")
def bad_files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's folder of input files (read-only by convention: rows copy what they may harm)."""
    return make_files(tmp_path_factory.mktemp("inputs"))
