"""A learning run's folder: checkpoints as plain data, kills at any point, refusals that touch nothing."""

import dataclasses
import hashlib
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from staged import StagedObjective

import handio.learning.run as learning_run
from gist.learn import make_optimizer
from handio.cli import main
from handio.errors import ConfigError
from handio.learning import (
    METHODS,
    SerialExecutor,
    TrialEvaluator,
    most_popular_gist,
    read_log,
    run_learning,
    setup_task,
)


class Killed(BaseException):
    """Stands for the learner's death: nothing in the loop may catch it."""


@dataclasses.dataclass(frozen=True)
class SyntheticTrials(TrialEvaluator):
    """Scores a vector without a simulator (a staged objective); dies at trial ``kill_at``."""

    objective: Any = None
    kill_at: int | None = None
    calls: list = dataclasses.field(default_factory=list)

    def __call__(self, x):
        self.calls.append(1)
        if len(self.calls) == self.kill_at:
            raise Killed
        return self.objective(x)


@pytest.fixture(scope="module")
def real_setup():
    return setup_task("cylinder_rotation", most_popular_gist("screw_cap"), frames=10)


def _synthetic(setup, kill_at=None):
    problem = setup.problem()
    u = np.random.default_rng(3).uniform(0.2, 0.8, problem.dim)
    target = problem.lower + u * (problem.upper - problem.lower)
    fields = {f.name: getattr(setup.evaluator, f.name) for f in dataclasses.fields(TrialEvaluator)}
    objective = StagedObjective(problem, target, 0.25)
    return dataclasses.replace(setup, evaluator=SyntheticTrials(**fields, objective=objective, kill_at=kill_at))


SMALL = {
    "pso-local": ("pso", {**METHODS["pso-local"].settings, "n_particles": 6}),
    "cma": ("cma", {"popsize": 4}),
    "cma-restarts": ("cma-restarts", {"popsize": 4, "stall": 2}),  # restarts within the 40 trials
    "lsrs": ("lsrs", {"n_particles": 3, "n_iter": 20, "n_iter_ls": 1}),
}
BUDGET = 40


def _run(setup, algo, out, **kw):
    name, settings = SMALL[algo]
    opt = make_optimizer(name, setup.problem(), np.random.default_rng(0), **settings)
    kw.setdefault("checkpoint_s", 0.0)
    return run_learning(setup, opt, SerialExecutor(), out, budget=BUDGET, progress=None, **kw)


def _record(out: Path):
    """What a run leaves, less its timings."""
    log = [{k: v for k, v in e.items() if k not in ("wall_s", "trials_per_s")} for e in read_log(out)]
    best = json.loads((out / "best.json").read_text())
    for k in ("wall_s", "first_pass_wall_s"):
        best.pop(k)
    ckpt = json.loads((out / "checkpoint.json").read_text())
    return log, best, ckpt["optimizer"], ckpt["batches"], (out / "best_plan.yaml").read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize("algo", list(SMALL))
def test_a_resumed_run_equals_an_uninterrupted_one_after_a_kill_at_any_point(real_setup, tmp_path, monkeypatch, algo):
    _run(_synthetic(real_setup), algo, tmp_path / "whole")
    whole = _record(tmp_path / "whole")
    trials, batches = whole[1]["trials"], len(whole[0])
    assert batches >= 5 and whole[3] == batches
    assert [e["batch"] for e in whole[0]] == list(range(1, batches + 1))

    def resumed(out):
        _run(_synthetic(real_setup), algo, out, resume=True)
        return _record(out)

    # killed inside a batch, at every trial of the run
    for t in range(1, trials + 1):
        out = tmp_path / f"trial{t}"
        with pytest.raises(Killed):
            _run(_synthetic(real_setup, kill_at=t), algo, out)
        assert resumed(out) == whole, f"killed at trial {t}"

    # killed after a batch's log line and before its checkpoint, the log line torn or whole
    real_save = learning_run.save_checkpoint
    for b in range(1, batches + 1):
        saves = []

        def dying_save(out, data, b=b, saves=saves):
            saves.append(1)
            if len(saves) == b + 1:  # the first save is the run's start
                raise Killed
            real_save(out, data)

        monkeypatch.setattr(learning_run, "save_checkpoint", dying_save)
        out = tmp_path / f"batch{b}"
        with pytest.raises(Killed):
            _run(_synthetic(real_setup), algo, out)
        monkeypatch.setattr(learning_run, "save_checkpoint", real_save)
        assert len(read_log(out)) == b and json.loads((out / "checkpoint.json").read_text())["batches"] == b - 1
        if b % 2:
            with (out / "log.jsonl").open("a") as log:
                log.write('{"algo": "cm')  # the next line, torn by the kill
        assert resumed(out) == whole, f"killed before the checkpoint of batch {b}"


def test_checkpoints_every_few_seconds_resume_to_the_same_run(real_setup, tmp_path):
    _run(_synthetic(real_setup), "pso-local", tmp_path / "whole", checkpoint_s=3600)
    whole = _record(tmp_path / "whole")
    out = tmp_path / "killed"
    with pytest.raises(Killed):
        _run(_synthetic(real_setup, kill_at=25), "pso-local", out, checkpoint_s=3600)
    assert json.loads((out / "checkpoint.json").read_text())["batches"] == 0  # only the start's
    assert len(read_log(out)) == 10  # 6 particles, then batches of 2 up to trial 24: the log runs ahead
    _run(_synthetic(real_setup), "pso-local", out, resume=True, checkpoint_s=3600)
    assert _record(out) == whole
    assert [e["batch"] for e in read_log(out)] == list(range(1, len(whole[0]) + 1))  # not 1..10, 1, 2, ...


def test_a_bad_checkpoint_is_refused_in_one_line(real_setup, tmp_path):
    setup = _synthetic(real_setup)
    _run(setup, "cma", tmp_path)
    ckpt = tmp_path / "checkpoint.json"
    good = json.loads(ckpt.read_text())
    cases = {
        "": r"checkpoint.json: not valid JSON",
        ckpt.read_text()[:100]: r"checkpoint.json: not valid JSON",
        "{}": r"not a learning checkpoint: format: Field required",
        json.dumps({**good, "batches": -1}): r"not a learning checkpoint: batches: Input should be greater",
        json.dumps(
            {**good, "optimizer": {**good["optimizer"], "best_x": [1.0]}}
        ): r"not a learning checkpoint: cma state: best_x: shape 1, expected \d+",
        json.dumps(
            {**good, "optimizer": {**good["optimizer"], "told": [[0.5]]}}
        ): r"not a learning checkpoint: cma state: told\[0\]: 1 values for a generation of \d+",
        json.dumps({**good, "version": 3}): r"checkpoint version 3; this handio reads 2",
        json.dumps({**good, "batches": good["batches"] + 1}): r"log.jsonl: \d+ batches, its checkpoint \d+",
    }
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.name != "checkpoint.json"}
    for text, message in cases.items():
        ckpt.write_text(text)
        with pytest.raises(ConfigError, match=message) as err:
            _run(setup, "cma", tmp_path, resume=True)
        assert "\n" not in str(err.value) and len(str(err.value)) < 300
        assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.name != "checkpoint.json"} == before


def _hashes(folder: Path):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


CLI = ["learn", "cylinder_rotation", "--algo", "cma", "--workers", "1", "--frames", "10"]


def _cli(capsys, *args):
    code = main([*CLI, *map(str, args)])
    return code, capsys.readouterr().err.strip().splitlines()


@pytest.mark.slow
def test_refused_runs_leave_the_folder_byte_identical(tmp_path, capsys):
    run = tmp_path / "run"
    assert _cli(capsys, "--budget", "30", "--out", run)[0] == 0
    assert len(read_log(run)) == 2  # batches of 12
    before = _hashes(run)
    assert set(before) == {"log.jsonl", "checkpoint.json", "best_plan.yaml", "best.json", "learning_curves.png"}
    code, err = _cli(capsys, "--budget", "20", "--out", run)  # no --resume: once emptied the log
    assert code == 2 and err == [
        f"handio: error: --out {str(run)!r}: holds a learning run (log.jsonl, "
        "checkpoint.json, best_plan.yaml, best.json, learning_curves.png); give --resume "
        "to continue it, --force to start it over, or another folder"
    ]
    with pytest.raises(SystemExit) as exit_:  # --budget 0: once wrote "S_t nan" over the plan
        main([*CLI, "--budget", "0", "--out", str(run)])
    assert exit_.value.code == 2 and "--budget: must be >= 1: '0'" in capsys.readouterr().err
    assert _hashes(run) == before
    empty = tmp_path / "empty"
    code, err = _cli(capsys, "--resume", "--budget", "20", "--out", empty)  # once started afresh
    assert code == 2 and err == [
        f"handio: error: --out {str(empty)!r}: no checkpoint.json to resume from; leave out --resume to start a run"
    ]
    assert not empty.exists()
    (run / "checkpoint.json").unlink()
    code, err = _cli(capsys, "--resume", "--budget", "20", "--out", run)
    assert code == 2 and err[0].endswith("leave out --resume to start a run (with --force: the folder holds one)")
    # --force starts over
    assert _cli(capsys, "--force", "--budget", "10", "--out", run)[0] == 0
    assert len(read_log(run)) == 1 and json.loads((run / "checkpoint.json").read_text())["batches"] == 1


def _crafted_pickle(marker: Path) -> bytes:
    # A protocol-0 pickle, written by hand, that calls os.system when loaded.
    return f"cos\nsystem\n(S'touch {marker}'\ntR.".encode()


@pytest.mark.slow
def test_a_crafted_pickled_checkpoint_has_no_effect(tmp_path, capsys):
    marker, run = tmp_path / "pwned", tmp_path / "run"
    run.mkdir()
    (run / "checkpoint.pkl").write_bytes(_crafted_pickle(marker))
    before = _hashes(run)
    code, err = _cli(capsys, "--resume", "--budget", "10", "--out", run)
    assert code == 2 and err == [
        f"handio: error: {run / 'checkpoint.pkl'}: an older handio's pickled checkpoint, "
        "which is no longer read (loading a pickle can run any code); start the run over "
        "with --force, or give another --out"
    ]
    code, err = _cli(capsys, "--budget", "10", "--out", run)
    assert code == 2 and "holds a learning run (checkpoint.pkl)" in err[0]
    assert _hashes(run) == before and not marker.exists()
    # beside a checkpoint.json the pickle is not even looked at; --force removes it
    assert _cli(capsys, "--force", "--budget", "10", "--out", run)[0] == 0
    (run / "checkpoint.pkl").write_bytes(_crafted_pickle(marker))
    assert _cli(capsys, "--resume", "--budget", "20", "--out", run)[0] == 0
    assert not marker.exists()
    assert _cli(capsys, "--force", "--budget", "10", "--out", run)[0] == 0
    assert not (run / "checkpoint.pkl").exists() and not marker.exists()


def test_out_must_be_a_writable_folder(tmp_path, capsys):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    code, err = _cli(capsys, "--budget", "1", "--out", a_file)
    assert code == 2 and err == [f"handio: error: --out {str(a_file)!r}: is a file, not a folder"]
    assert a_file.read_text() == "x"
    code, err = _cli(capsys, "--budget", "1", "--out", a_file / "run")
    assert code == 2 and err == [
        f"handio: error: --out {str(a_file / 'run')!r}: cannot create the folder (Not a directory)"
    ]


def _gist_text():
    return most_popular_gist("screw_cap").to_json()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (None, r"action gist '.*missing.json' does not exist"),
        (lambda d: "", r"not valid JSON: Expecting value \(line 1, column 1\)"),
        (lambda d: json.dumps(d)[:200], r"not valid JSON"),
        (lambda d: "{}", r"n_frames: Field required"),
        (lambda d: "[1, 2]", r"Input should be a valid dictionary .*\(got \[1, 2\]\)"),
        (lambda d: json.dumps({**d, "n_frames": 0}), r"n_frames: Input should be greater than or equal to 2 \(got 0\)"),
        (lambda d: json.dumps(d).replace('"delta": [', '"delta": [NaN, ', 1), r"NaN is not a JSON number"),
        (
            lambda d: json.dumps(d).replace('"delta": [', '"delta": [1e999, ', 1),
            r"motions.\w+.0.delta: .*\(got \[inf, ",
        ),
        (lambda d: json.dumps({**d, "motions": {"XX": []}}), r"motions.XX.*\(got 'XX'\)"),
        (lambda d: json.dumps(d).replace('"start": 0', '"start": -3', 1), r"motions.\w+.0.start: .*\(got -3\)"),
    ],
)
@pytest.mark.slow
def test_a_bad_gist_file_is_refused_in_one_line(tmp_path, capsys, edit, message):
    path = tmp_path / ("missing.json" if edit is None else "gist.json")
    if edit is not None:
        path.write_text(edit(json.loads(_gist_text())))
    code, err = _cli(capsys, "--budget", "1", "--gist", path, "--out", tmp_path / "run")
    assert code == 2 and len(err) == 1 and len(err[0]) < 300
    assert err[0].startswith("handio: error: ")
    assert re.search(message, err[0]), err[0]
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--budget", "0"),
        ("--budget", "-5"),
        ("--workers", "0"),
        ("--workers", "-2"),
        ("--frames", "-5"),
        ("--frames", "0"),
        ("--sigma", "0"),
        ("--sigma", "-1"),
        ("--sigma", "nan"),
        ("--sigma", "inf"),
    ],
)
def test_bad_numbers_are_refused_at_the_door(tmp_path, capsys, option, value):
    with pytest.raises(SystemExit) as exit_:
        main([*CLI, option, value, "--out", str(tmp_path / "run")])
    assert exit_.value.code == 2 and f"argument {option}: " in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
