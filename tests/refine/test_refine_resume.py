"""Resuming a refinement session: only the same plan, hand and task; bad states refused in one line."""

import hashlib
import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from gist.human_reward import HumanRewardLearner
from handio.cli import main, one_line
from handio.errors import ConfigError
from handio.learning.refine import ScriptedTeacher, SessionIdentity, TrialOutcome, run_session

PLAN = """frames: 20
rate_hz: 20
motions:
  - {finger: TH, start: 0.0, delta: {THJ5: 0.10, THJ4: 0.05}}
  - {finger: FF, start: 0.2, delta: {FFJ3: -0.08, FFJ4: 0.0}}
"""
OTHER_PLAN = PLAN + "  - {finger: MF, start: 0.4, delta: {MFJ3: 0.2}}\n"


def _hashes(folder: Path):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _refine(capsys, monkeypatch, plan, session, *extra, answers="b\nw\n"):
    monkeypatch.setattr(sys, "stdin", io.StringIO(answers))
    code = main(
        [
            "refine",
            str(plan),
            "--hand",
            "mujoco://cylinder?friction=0.7",
            "--session",
            str(session),
            "--max-trials",
            "2",
            *map(str, extra),
        ]
    )
    return code, capsys.readouterr().err.strip().splitlines()


@pytest.mark.slow
def test_a_session_resumed_with_another_plan_hand_or_task_is_refused_and_nothing_changes(tmp_path, capsys, monkeypatch):
    (tmp_path / "plan.yaml").write_text(PLAN)
    (tmp_path / "other.yaml").write_text(OTHER_PLAN)
    session = tmp_path / "s"
    assert _refine(capsys, monkeypatch, tmp_path / "plan.yaml", session)[0] == 0
    before = _hashes(session)
    assert {"refine_state.json", "refine_log.jsonl", "refined_plan.yaml"} <= set(before)
    code, err = _refine(capsys, monkeypatch, tmp_path / "other.yaml", session)
    plan, other = (hashlib.sha256((tmp_path / n).read_bytes()).hexdigest()[:12] for n in ("plan.yaml", "other.yaml"))
    # Compared as the CLI prints it: one line, cut at 300 characters (long temporary paths).
    assert code == 2 and err == [
        one_line(
            f"handio: error: {session / 'refine_state.json'}: the session refines another run: plan "
            f"'{tmp_path / 'plan.yaml'}' (sha256 {plan}) there, '{tmp_path / 'other.yaml'}' (sha256 {other}) asked; "
            "parameters 4 there, 5 asked; give another --session, or --force to start this one over"
        )
    ]
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    code = main(
        [
            "refine",
            str(tmp_path / "plan.yaml"),
            "--hand",
            "mujoco://cylinder?friction=0.5",
            "--session",
            str(session),
            "--seed",
            "3",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2 and "hand 'mujoco://cylinder?friction=0.7' there, 'mujoco://cylinder?friction=0.5' asked" in err
    assert "seed 0 there, 3 asked" in err
    assert _hashes(session) == before  # the refined plan was once overwritten with the old state
    # the same plan moved elsewhere is the same plan; --force starts over
    (tmp_path / "moved.yaml").write_text(PLAN)
    code, _ = _refine(capsys, monkeypatch, tmp_path / "moved.yaml", session)
    assert code == 0 and len((session / "refine_log.jsonl").read_text().splitlines()) == 4
    code, _ = _refine(capsys, monkeypatch, tmp_path / "other.yaml", session, "--force")
    assert code == 0 and len((session / "refine_log.jsonl").read_text().splitlines()) == 2
    assert json.loads((session / "refine_state.json").read_text())["identity"]["parameters"] == 5


def _session(tmp_path, max_trials=3):
    def run(x):
        score = -float(np.sum((x - 0.3) ** 2))
        return TrialOutcome(tactile=10 + score, hidden=score)

    learner = HumanRewardLearner(
        params=np.zeros(3), lower=-np.ones(3), upper=np.ones(3), min_width=np.radians(2.0), score=0.0, seed=4
    )
    return run_session(learner, run, ScriptedTeacher(seed=4), tmp_path, out=io.StringIO(), max_trials=max_trials)


def test_a_bad_state_is_refused_in_one_line(tmp_path):
    _session(tmp_path)
    state = tmp_path / "refine_state.json"
    good = json.loads(state.read_text())
    learner = good["learner"]
    cases = {
        "": r"not valid JSON",
        state.read_text()[:80]: r"not valid JSON",
        "{}": r"not a refinement state: identity: Field required \(and 1 more\)",
        json.dumps(learner): r"a session of an older handio, which did not record the plan, hand and task",
        json.dumps({**good, "learner": {**learner, "lower": [0.0]}}): r"learner.lower has 1 values for 3 parameters",
        json.dumps({**good, "learner": {**learner, "score": 12.5}}).replace(
            "12.5", "1e999"
        ): r"learner.score: Input should be a finite",
        json.dumps({**good, "learner": {**learner, "rng": {"bit_generator": "MT19937"}}}): r"not a refinement state",
        json.dumps({**good, "learner": {**learner, "history": [{"index": 7}]}}): r"learner.history.0.old: Field",
    }
    for text, message in cases.items():
        state.write_text(text)
        with pytest.raises(ConfigError, match=message) as err:
            _session(tmp_path)
        assert "\n" not in str(err.value) and len(str(err.value)) < 300, str(err.value)


def test_a_kill_between_the_log_and_the_state_logs_no_trial_twice(tmp_path, monkeypatch):
    whole = tmp_path / "whole"
    _session(whole, max_trials=5)
    killed = tmp_path / "killed"
    _session(killed, max_trials=2)
    log = killed / "refine_log.jsonl"
    with log.open("a") as f:  # trial 3 logged, then the kill before its state was written
        f.write((whole / "refine_log.jsonl").read_text().splitlines()[2] + "\n")
    _session(killed, max_trials=3)
    assert log.read_text() == (whole / "refine_log.jsonl").read_text()
    assert json.loads((killed / "refine_state.json").read_text()) == json.loads(
        (whole / "refine_state.json").read_text()
    )


def test_identity_names_each_difference():
    a = SessionIdentity(
        plan="a.yaml", plan_sha256="0" * 64, hand="mujoco://cylinder", task=None, parameters=4, settings={"delta": 1.0}
    )
    b = a.model_copy(update={"task": "cylinder_rotation", "settings": {"delta": 2.0}})
    assert a.differences(a) == []
    assert a.differences(b) == ["task None there, 'cylinder_rotation' asked", "delta 1.0 there, 2.0 asked"]


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--error-rate", "5"),
        ("--error-rate", "-0.1"),
        ("--max-trials", "0"),
        ("--delta", "nan"),
        ("--min-width-deg", "0"),
    ],
)
def test_bad_numbers_are_refused_at_the_door(tmp_path, capsys, option, value):
    (tmp_path / "plan.yaml").write_text(PLAN)
    with pytest.raises(SystemExit) as exit_:
        main(
            [
                "refine",
                str(tmp_path / "plan.yaml"),
                "--hand",
                "mujoco://cylinder",
                "--session",
                str(tmp_path / "s"),
                option,
                value,
            ]
        )
    assert exit_.value.code == 2 and f"argument {option}: " in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_out_and_session_must_be_writable_places(tmp_path, capsys, monkeypatch):
    plan = tmp_path / "plan.yaml"
    plan.write_text(PLAN)
    code, err = _refine(capsys, monkeypatch, plan, tmp_path / "s", "--out", plan)
    assert code == 2 and err == [
        f"handio: error: --out {str(plan)!r}: is the input {str(plan)!r}; it would be overwritten"
    ]
    code, err = _refine(capsys, monkeypatch, plan, tmp_path / "s", "--out", tmp_path / "no" / "x.yaml")
    assert code == 2 and "the folder" in err[0] and "does not exist" in err[0]
    code, err = _refine(capsys, monkeypatch, plan, plan)
    assert code == 2 and err == [f"handio: error: --session {str(plan)!r}: is a file, not a folder"]
    assert plan.read_text() == PLAN and not (tmp_path / "s").exists()
