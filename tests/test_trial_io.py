"""Trial files, trials as state samples, the TrialMonitor, and the `gist state` / `gist check`
commands; the MuJoCo cylinder trials of Tab. 6.1."""

import argparse
import json
from dataclasses import replace

import numpy as np
import pytest

from gist.action import extract_action_gist
from gist.state import StateActionGist, check_trial
from gist.synth_state import star_prism_tactile
from handio.cli.state import add_state_parsers
from handio.controller import MotionCommand, TrialPlan, TrialRecord, stream_trial
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.recording.state_recordings import StateRecording, load_state_recording, save_state_recording
from handio.recording.trials import (
    TrialMonitor,
    load_task,
    load_trial,
    object_motion_line,
    save_gist,
    save_trial,
    trial_object_motion,
    trial_samples,
)
from handio.types import HandState, TactileReading, WorldSample

TASKS = ("cylinder_rotation", "thin_cylinder_rotation", "screw_cap", "star_prism_gaiting")


def _record(n=20, drop_at=None):
    states, world = [], []
    for j in range(n):
        z = 0.14 - (0.1 if drop_at is not None and j >= drop_at else 0.0)
        half = np.radians(6.0 * j) / 2
        force = 0.0 if drop_at is not None and j >= drop_at else 2.0
        states.append(
            HandState(
                time=0.05 * (j + 1),
                positions=np.full(3, 0.1 * j),
                velocities=np.zeros(3),
                efforts=np.zeros(3),
                tactile={"TH": TactileReading(2 if force else 0, force)},
            )
        )
        world.append(
            WorldSample(
                time=0.05 * (j + 1),
                object_position=np.array([0.0, 0.0, z]),
                object_quaternion=np.array([np.cos(half), 0, 0, np.sin(half)]),
                contact_forces={f: force for f in ("TH", "FF", "MF", "RF")},
                fingertip_gaps={"TH": -0.0002 if force else 0.001 * j, "LF": 0.05},
            )
        )
    start = HandState(time=0.0, positions=np.zeros(3), velocities=np.zeros(3), efforts=np.zeros(3))
    return TrialRecord(
        times=np.array([s.time for s in states]),
        planned=np.zeros((n, 2)),
        sent=np.zeros((n, 2)),
        states=states,
        world=world,
        start_state=start,
    )


def test_trial_round_trip(tmp_path):
    rec = _record()
    path = save_trial(tmp_path / "t.npz", rec, n_frames=30, meta={"scene": "cylinder"})
    back = load_trial(path)
    assert back.n_frames == 30 and back.meta == {"scene": "cylinder"}
    r = back.record
    assert np.array_equal(r.times, rec.times) and r.start_state.time == 0.0 and len(r.states) == 20
    assert r.states[3].tactile["TH"] == rec.states[3].tactile["TH"]
    assert r.world[5].contact_forces == rec.world[5].contact_forces
    assert r.world[5].fingertip_gaps == rec.world[5].fingertip_gaps
    assert np.array_equal(r.world[5].object_quaternion, rec.world[5].object_quaternion)
    assert not list(tmp_path.glob(".*tmp"))  # written under a temporary name, then renamed


def test_bad_trial_files_name_the_problem(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        load_trial(tmp_path / "missing.npz")
    (tmp_path / "x.npz").write_bytes(b"not a zip")
    with pytest.raises(ConfigError, match="not a handio-trial/1 file"):
        load_trial(tmp_path / "x.npz")


def test_trial_saved_before_fingertip_gaps_loads_without_them(tmp_path):
    path = save_trial(tmp_path / "t.npz", _record())
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k not in ("__header__", "world.gap")}
        header = json.loads(str(data["__header__"]))
    del header["gap_fingers"]
    np.savez_compressed(path, __header__=np.array(json.dumps(header)), **arrays)
    r = load_trial(path).record
    assert r.world[5].fingertip_gaps == {} and r.world[5].contact_forces["TH"] == 2.0


def test_trial_samples_give_the_checker_its_signals():
    s = trial_samples(_record(), n_frames=20)
    assert set(s.signals) >= {
        "object.position",
        "object.rotation",
        "object.tilt",
        "contact.TH",
        "force.FF",
        "level.TH",
        "gap.TH",
    }
    assert s.signal("gap.LF").kind == "distance" and s.signal("gap.LF").values.tolist() == [0.05] * 20
    assert np.degrees(s.signal("object.rotation").values[-1]) == pytest.approx(6.0 * 19)
    assert s.signal("contact.MF").kind == "contact" and s.signal("level.TH").sensor == "tactile"
    assert s.progress[0] == pytest.approx(1 / 20) and s.progress[-1] == 1.0


def test_the_object_motion_of_a_saved_trial_is_its_twist_tilt_and_displacement(tmp_path):
    # _record turns the object 6 degrees a frame about its z axis, and drops it 10 cm at frame 15
    saved = load_trial(save_trial(tmp_path / "t.npz", _record(drop_at=15)))
    m = trial_object_motion(saved)
    assert m.twist == pytest.approx(6.0 * 19) and m.max_tilt == pytest.approx(0.0, abs=1e-6)
    assert m.max_displacement == pytest.approx(0.1)
    line = object_motion_line(saved)
    assert line == (
        "object: twisted +114.0 deg about its axis, tilted up to 0.0 deg (0.0 at the end), "
        "moved up to 10.0 cm (10.0 at the end)"
    )
    assert object_motion_line(TrialRecord(np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2)), [], [])) == (
        "object: not observed"
    )
    no_object = _record()
    no_object.world[:] = [replace(w, object_position=np.full(3, np.nan)) for w in no_object.world]
    assert object_motion_line(no_object) == "object: not observed"  # a scene without an object


@pytest.mark.parametrize("name", TASKS)
def test_task_files_load_and_round_trip(name, tmp_path):
    task = load_task(name)
    assert task.stages[-1].end == 1.0 and all(s.criteria for s in task.stages)
    save_gist(tmp_path / "t.json", task)
    assert load_task(tmp_path / "t.json") == task
    assert StateActionGist.from_yaml(task.to_yaml()) == task


def test_cylinder_task_is_tab_6_1():
    task = load_task("cylinder_rotation")
    kinds = [[c.kind for c in s.criteria] for s in task.stages]
    assert kinds[1].count("contact") == 4 and "rotation" in kinds[1] and "rotation" not in kinds[0] + kinds[2]
    assert task.stages[1].criteria[-1].min_angle_deg == 90
    assert all(s.criteria[0].radius == 0.05 for s in task.stages)


def test_bad_task_file_names_the_field(tmp_path):
    (tmp_path / "t.yaml").write_text("name: x\nstages: [{end: 1.5}]\n")
    with pytest.raises(ConfigError, match=r"stages\.0\.end"):
        load_task(tmp_path / "t.yaml")
    with pytest.raises(ConfigError, match="not found"):
        load_task("no_such_task")


def test_monitor_stops_a_trial_at_its_first_failed_stage():
    task = load_task("cylinder_rotation")
    rec = _record(n=40, drop_at=8)
    monitor = TrialMonitor(task, n_frames=40)
    for j, (state, sample) in enumerate(zip(rec.states, rec.world, strict=True)):
        if not monitor(j, state, sample):
            break
    # Stage 0 ends at progress 0.53: its samples are frames 1..21 of 40 (progress <= 0.53), and
    # the check runs at the first frame past that end.
    assert j == 21
    result = monitor.result()
    assert result.first_failed_stage == 0 and result.achievement == pytest.approx(8 / 21)
    assert check_trial(task, trial_samples(rec)).achievement == result.achievement


def _cli(*argv):
    parser = argparse.ArgumentParser()
    add_state_parsers(parser.add_subparsers(dest="cmd", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


@pytest.mark.slow
def test_cli_state_extracts_a_script_from_a_recording(tmp_path, capsys):
    demo = star_prism_tactile(np.random.default_rng(0))
    action = extract_action_gist(demo.glove.raw, demo.glove.times, load_glove_layout("cyberglove_22").channel_map())
    (tmp_path / "gist.json").write_text(action.to_json())
    save_state_recording(tmp_path / "rec.npz", StateRecording({}, demo.times, demo.arrays))
    assert load_state_recording(tmp_path / "rec.npz").tactile.keys() == demo.arrays.keys()
    pytest.importorskip("matplotlib")
    assert (
        _cli(
            "state",
            str(tmp_path / "rec.npz"),
            "--action",
            str(tmp_path / "gist.json"),
            "--out",
            str(tmp_path / "sag.yaml"),
            "--plot",
            str(tmp_path / "sag.png"),
            "--fingers",
            "TH",
        )
        == 0
    )
    script = load_task(tmp_path / "sag.yaml")
    assert script.action_gist() == action and (tmp_path / "sag.png").stat().st_size > 10_000
    th = [c for s in script.stages for c in s.criteria if getattr(c, "finger", None) == "TH"]
    assert {c.kind for c in th} >= {"contact", "contact_change"}
    assert "stages" in capsys.readouterr().out


# -- MuJoCo: Tab. 6.1 on the cylinder scene ----------------------------------------------------


@pytest.fixture(scope="module")
def cylinder_trials():
    registry = pytest.importorskip("handio.registry")
    plans = {
        "hold": TrialPlan(frames=60, rate_hz=20, motions=(MotionCommand(finger="TH", start=0.0),)),
        "drop": TrialPlan(
            frames=60,
            rate_hz=20,
            motions=tuple(
                MotionCommand(finger=f, start=0.1, delta={f"rh_{f}J0": -1.0, f"rh_{f}J3": -0.6})
                for f in ("FF", "MF", "RF", "LF")
            )
            + (MotionCommand(finger="TH", start=0.1, delta={"rh_THJ5": -0.8, "rh_THJ4": -1.0}),),
        ),
    }
    out = {}
    for name, plan in plans.items():
        with registry.open_hand("mujoco://cylinder?seed=0") as hand:
            out[name] = stream_trial(hand, plan, observer=hand)
    return out


def test_mujoco_cylinder_trials_against_tab_6_1(cylinder_trials, tmp_path, capsys):
    task = load_task("cylinder_rotation")
    hold = check_trial(task, trial_samples(cylinder_trials["hold"]))
    drop = check_trial(task, trial_samples(cylinder_trials["drop"]))
    # held: within 5 cm and four contacts through stage 0; fails at the 90-degree rotation
    assert hold.stages[0].passed and hold.stages[0].fraction == 1.0
    # a hold that hardly turns keeps pace with none of the 90-degree turn (Rotation's q_i)
    assert hold.first_failed_stage == 1 and hold.achievement < 0.1
    rot = [c for c in hold.stages[1].criteria if c.criterion.kind == "rotation"][0]
    assert not rot.passed and abs(rot.value) < 90
    # dropped: the fingers open at 0.1 and contact is lost inside stage 0
    assert drop.first_failed_stage == 0 and drop.achievement < 0.7
    assert drop.score([3, 3, 4]) < hold.score([3, 3, 4])
    # the same through a file and the CLI
    save_trial(tmp_path / "drop.npz", cylinder_trials["drop"], n_frames=60)
    assert (
        _cli(
            "check",
            str(tmp_path / "drop.npz"),
            "--task",
            "cylinder_rotation",
            "--json",
            str(tmp_path / "r.json"),
        )
        == 1  # the check ran; the trial fails its task
    )
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["first_failed_stage"] == 0 and report["achievement"] == pytest.approx(drop.achievement)
    assert "first failed stage: 0" in capsys.readouterr().out


# -- bad trial, state and action gist files: one ConfigError line each ---------------------------
def _trial_arrays(tmp_path):
    path = save_trial(tmp_path / "good.npz", _record())
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    return arrays, json.loads(str(arrays.pop("__header__")))


def _write_npz(path, arrays, header):
    np.savez(path, __header__=np.array(json.dumps(header)), **arrays)
    return path


def test_damaged_trial_files_are_one_line(tmp_path):
    good = save_trial(tmp_path / "good.npz", _record())
    data = good.read_bytes()
    cases = {"empty.npz": b"", "cut.npz": data[: len(data) // 2], "tail.npz": data[:-30]}
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(ConfigError, match=rf"{name}: (empty file|not a handio-trial/1 file)"):
            load_trial(tmp_path / name)
    for n in range(0, len(data), max(1, len(data) // 60)):  # every cut, never a traceback
        (tmp_path / "n.npz").write_bytes(data[:n])
        with pytest.raises(ConfigError):
            load_trial(tmp_path / "n.npz")
    (tmp_path / "folder.npz").mkdir()
    with pytest.raises(ConfigError, match="is a folder"):
        load_trial(tmp_path / "folder.npz")


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda a, h: (a, [1, 2]), "header is list, not a JSON object"),
        (lambda a, h: (a, {**h, "n_frames": "many"}), r"header: n_frames: Input should be a valid integer"),
        (lambda a, h: (a, {**h, "watchdog": ["asleep"] * len(h["watchdog"])}), r"header: watchdog\.0"),
        (lambda a, h: (a, {**h, "typo": 1}), r"header: typo: Extra inputs"),
        (lambda a, h: (a, {**h, "format": "other/1"}), "format 'other/1'"),
        (lambda a, h: ({k: v for k, v in a.items() if k != "sent"}, h), "array 'sent' is missing"),
        (lambda a, h: ({**a, "state.velocities": a["state.velocities"][:3]}, h), "'state.velocities' has shape"),
        (lambda a, h: ({**a, "world.position": a["world.position"][:-1]}, h), "'world.position' has shape"),
        (lambda a, h: ({**a, "times": a["times"][:-1]}, h), "'planned' has shape"),
        (lambda a, h: ({**a, "world.time": a["world.time"][:5]}, h), "'world.position' has shape"),
        (lambda a, h: ({**a, "times": a["times"] * np.nan}, h), r"times\[0\] = nan is not finite"),
        (lambda a, h: (a, {**h, "flags": h["flags"][:-1]}), "header 'flags' has 20 entries for 21 states"),
    ],
)
def test_bad_trial_contents_name_the_field(tmp_path, change, match):
    arrays, header = _trial_arrays(tmp_path)
    arrays, header = change(arrays, header)
    path = _write_npz(tmp_path / "bad.npz", arrays, header)
    with pytest.raises(ConfigError, match=match) as err:
        load_trial(path)
    assert len(str(err.value)) < 300


def test_a_pickled_array_is_refused_not_run(tmp_path):
    arrays, header = _trial_arrays(tmp_path)
    arrays["times"] = np.array([object()], dtype=object)
    np.savez(tmp_path / "pickle.npz", __header__=np.array(json.dumps(header)), **arrays)
    with pytest.raises(ConfigError, match="not a handio-trial/1 file"):
        load_trial(tmp_path / "pickle.npz")


def test_bad_state_recordings_are_one_line(tmp_path):
    from gist.sync import Stream

    t = np.linspace(0, 1, 11)
    good = StateRecording({"obj.position": Stream(t, np.zeros((11, 3)), "polhemus", "position")})
    path = save_state_recording(tmp_path / "s.npz", good)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    header = json.loads(str(arrays.pop("__header__")))
    bad_kind = {**header, "streams": [{**header["streams"][0], "kind": "smell"}]}
    _write_npz(tmp_path / "k.npz", arrays, bad_kind)
    with pytest.raises(ConfigError, match=r"streams\.0\.kind"):
        load_state_recording(tmp_path / "k.npz")
    _write_npz(tmp_path / "t.npz", {**arrays, "stream0.times": t[::-1].copy()}, header)
    with pytest.raises(ConfigError, match="does not increase"):
        load_state_recording(tmp_path / "t.npz")
    _write_npz(tmp_path / "v.npz", {**arrays, "stream0.values": np.zeros((4, 3))}, header)
    with pytest.raises(ConfigError, match="not one row per time"):
        load_state_recording(tmp_path / "v.npz")


def _task_with(tmp_path, old, new):
    from handio.config import config_path

    text = config_path("tasks", "cylinder_rotation.yaml").read_text()
    assert old in text
    path = tmp_path / "task.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("max_deg: 20}", "max_deg: .inf}", r"stages\.0\.criteria\.1\.tilt_within\.max_deg.*finite number"),
        ("upper_n: 10}", "upper_n: 10, upper: 12}", r"stages\.0\.criteria\.3\.forces_within\.upper.*Extra inputs"),
        ("min_fingertips: 2}", "min_fingertips: 6}", r"min_fingertips.*less than or equal to 5.*6"),
        ("max_angle_deg: 84", "max_angle_deg: 50", "max_angle_deg 50.0 must be above min_angle_deg 60.0"),
        ("upper_n: 10}", "upper_n: 10, fingers: [TH, TH]}", r"fingers \['TH', 'TH'\] name a finger twice"),
    ],
)
def test_a_star_prism_task_with_a_bad_amount_fails_at_load_in_one_line(tmp_path, old, new, match):
    from handio.config import config_path

    text = config_path("tasks", "star_prism_gaiting.yaml").read_text()
    assert old in text
    path = tmp_path / "task.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError, match=match) as err:
        load_task(path)
    message = str(err.value)
    assert "\n" not in message and len(message) <= 300 and str(path) in message


def test_the_star_prism_task_asks_one_indent_per_cycle_upright_held_and_below_10_n():
    task = load_task("star_prism_gaiting")
    cycles = [c for s in task.stages for c in s.criteria if c.kind == "rotation" and c.reference == "trial_start"]
    assert [(c.min_angle_deg, c.max_angle_deg) for c in cycles] == [(60, 84), (132, 156)]  # 72 +- 12, twice
    assert all(c.direction == "clockwise" for c in cycles)
    for stage in task.stages:
        kinds = {c.kind: c for c in stage.criteria}
        assert kinds["tilt_within"].max_deg == 20 and kinds["fingertips_holding"].min_fingertips == 2
        assert kinds["forces_within"].upper_n == 10 and len(kinds["forces_within"].fingers) == 5


@pytest.mark.parametrize("name", ["cylinder_rotation", "thin_cylinder_rotation"])
def test_the_cylinder_tasks_turn_as_the_screw_cap_demonstration_does(name):
    # §6.4.1: the cylinder is turned with the screw-cap gist, whose demonstration turns anticlockwise
    demo = [c for s in load_task("screw_cap").stages for c in s.criteria if c.kind == "rotation"]
    turns = [c for s in load_task(name).stages for c in s.criteria if c.kind == "rotation"]
    assert {c.direction for c in demo} == {"anticlockwise"} and [c.direction for c in turns] == ["anticlockwise"]


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("signal: object.rotation", "signal: object.rotaton", r"'object.rotaton' is unknown; did you mean 'object.rot"),
        ("signal: object.position", "signal: bottle.position", r"'bottle.position' is unknown.*known: contact.<fin"),
        ("signal: object.rotation", "signal: object.position", "is a position signal; a rotation criterion reads"),
        ("radius: 0.05", "radius: .nan", "finite number"),
        ("radius: 0.05", "radius: .inf", "finite number"),
    ],
)
def test_a_task_with_an_unknown_signal_or_bad_number_fails_at_load(tmp_path, old, new, match):
    with pytest.raises(ConfigError, match=match) as err:
        load_task(_task_with(tmp_path, old, new))
    assert len(str(err.value)) <= 300
    if "unknown" in match:  # a script read on its own may name any signal of its recording
        assert load_task(_task_with(tmp_path, old, new), signals=None).name


def test_check_never_writes_over_its_inputs(tmp_path):
    import hashlib

    trial = save_trial(tmp_path / "trial.npz", _record())
    task = _task_with(tmp_path, "name:", "name:")
    digest = {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in (trial, task)}
    for target in (trial, task):
        with pytest.raises(ConfigError, match="would be overwritten"):
            _cli("check", str(trial), "--task", str(task), "--json", str(target))
    assert {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in (trial, task)} == digest
    with pytest.raises(ConfigError, match="does not exist"):
        _cli("check", str(trial), "--task", str(task), "--json", str(tmp_path / "no" / "r.json"))


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda g: [1, 2], "Input should be a valid dictionary"),
        (lambda g: {**g, "n_frames": 1}, "n_frames"),
        (lambda g: {**g, "extra": 1}, "extra: Extra inputs"),
        (lambda g: {**g, "motions": {"XX": g["motions"]["TH"]}}, r"motions\.XX"),
        (lambda g: {**g, "motions": {**g["motions"], "TH": [{**g["motions"]["TH"][0], "label": 12}]}}, "label"),
        (lambda g: {**g, "motions": {**g["motions"], "TH": g["motions"]["TH"][1:]}}, "expected to start at frame 0"),
        (lambda g: {**g, "params": {"sigma": -1}}, "params: GistParams.sigma"),
    ],
)
def test_bad_action_gist_files_are_one_line(tmp_path, edit, match):
    from handio.recording.gist_files import load_action_gist

    demo = star_prism_tactile(np.random.default_rng(0))
    action = extract_action_gist(demo.glove.raw, demo.glove.times, load_glove_layout("cyberglove_22").channel_map())
    (tmp_path / "g.json").write_text(action.to_json())
    assert load_action_gist(tmp_path / "g.json") == action
    (tmp_path / "bad.json").write_text(json.dumps(edit(action.to_dict())))
    with pytest.raises(ConfigError, match=match):
        load_action_gist(tmp_path / "bad.json")
