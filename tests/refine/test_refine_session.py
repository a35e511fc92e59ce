"""The refinement session as a person meets it: keys typed at a terminal (a real pty)."""

import json
import os
import pty
import select
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gist.human_reward import HumanRewardLearner
from handio.controller import MotionCommand, TrialPlan
from handio.learning.refine import PROMPT, ScriptedTeacher, TrialOutcome, run_session
from handio.learning.refine_trials import plan_parameters
from handio.spec import load_hand_spec

HANDIO = Path(sys.executable).parent / "handio"
PLAN = """frames: 20
rate_hz: 20
motions:
  - {finger: TH, start: 0.0, delta: {THJ5: 0.10, THJ4: 0.05}}
  - {finger: FF, start: 0.2, delta: {FFJ3: -0.08, FFJ4: 0.0}}
"""


class Terminal:
    """A child process on a pseudo-terminal: read what it prints, type keys."""

    def __init__(self, args, cwd):
        self.master, slave = pty.openpty()
        self.proc = subprocess.Popen(args, cwd=cwd, stdin=slave, stdout=slave, stderr=slave, close_fds=True)
        os.close(slave)
        self.seen = ""

    def expect(self, text, timeout=60.0):
        deadline = time.monotonic() + timeout
        while text not in self.seen:
            left = deadline - time.monotonic()
            assert left > 0, f"never saw {text!r}; screen so far:\n{self.seen[-2000:]}"
            ready, _, _ = select.select([self.master], [], [], left)
            if ready:
                try:
                    chunk = os.read(self.master, 4096).decode(errors="replace")
                except OSError:  # the child closed the terminal
                    chunk = ""
                if not chunk:
                    assert text in self.seen, f"terminal closed before {text!r}:\n{self.seen[-2000:]}"
                self.seen += chunk
        at = self.seen.index(text) + len(text)
        consumed, self.seen = self.seen[:at], self.seen[at:]
        return consumed

    def key(self, k):
        os.write(self.master, k.encode())

    def finish(self, timeout=30):
        code = self.proc.wait(timeout=timeout)
        try:
            while True:
                ready, _, _ = select.select([self.master], [], [], 0.2)
                if not ready:
                    break
                chunk = os.read(self.master, 4096).decode(errors="replace")
                if not chunk:
                    break
                self.seen += chunk
        except OSError:
            pass
        os.close(self.master)
        return code


def log_lines(session):
    return [json.loads(line) for line in (session / "refine_log.jsonl").read_text().splitlines()]


@pytest.mark.slow
def test_terminal_session_completes_logs_and_resumes(tmp_path):
    (tmp_path / "plan.yaml").write_text(PLAN)
    args = [
        str(HANDIO),
        "refine",
        "plan.yaml",
        "--hand",
        "mujoco://cylinder?friction=0.7",
        "--session",
        "s",
        "--seed",
        "1",
    ]
    term = Terminal(args, tmp_path)
    term.expect("start: tactile score")
    screen = term.expect(PROMPT)
    for k in "bwesrxbq":
        if k == "x":  # a wrong key is explained and asked again
            term.key(k)
            term.expect("is not one of")
            term.expect(PROMPT)
            continue
        assert "tactile S_c" in screen
        term.key(k)
        if k != "q":
            screen = term.expect(PROMPT)
    assert term.finish() == 0
    assert "resume with the same command" in term.seen
    entries = log_lines(tmp_path / "s")
    assert [e["answer"] for e in entries] == ["better", "worse", "equal", None, "better"]
    moved = {e["index"] for e in entries}
    assert all(e["name"].startswith("m") for e in entries) and moved  # one parameter per trial

    term = Terminal(args + ["--max-trials", "2"], tmp_path)
    assert "resuming after 5 trials" in term.expect("start: tactile score")
    for _ in range(2):
        term.expect(PROMPT)
        term.key("b")
    assert term.finish() == 0
    assert len(log_lines(tmp_path / "s")) == 7
    refined = (tmp_path / "s" / "refined_plan.yaml").read_text()
    assert "Refined by handio refine (7 trials, 6 answers)" in refined


def test_bounds_follow_each_motions_direction():
    spec = load_hand_spec()
    plan = TrialPlan(
        frames=10,
        motions=(
            MotionCommand(finger="FF", start=0.0, delta={"FFJ3": 0.2}),
            MotionCommand(finger="FF", start=0.5, delta={"FFJ3": -0.1, "FFJ4": 0.0}),
        ),
    )
    start = np.zeros(spec.n_actuators)
    p = plan_parameters(plan, spec, start)
    j3 = spec.actuator_index("FFJ3")
    assert p.names[0] == "m0 FF rh_FFJ3" and p.lower[0] == 0.0
    assert p.upper[0] == pytest.approx(spec.actuator_upper[j3])
    # The second motion starts where the first ended (0.2): it may open back to the lower limit.
    assert p.upper[1] == 0.0 and p.lower[1] == pytest.approx(spec.actuator_lower[j3] - 0.2)
    j4 = spec.actuator_index("FFJ4")
    assert p.lower[2] == pytest.approx(spec.actuator_lower[j4]) and p.upper[2] == pytest.approx(spec.actuator_upper[j4])
    replaced = p.apply(plan, np.array([0.3, -0.2, 0.1]))
    assert replaced.motions[0].delta == {"FFJ3": 0.3}
    assert replaced.motions[1].delta == {"FFJ3": -0.2, "FFJ4": 0.1}


def test_scripted_teacher_errs_at_its_rate_and_the_session_runs_without_a_terminal(tmp_path):
    hidden = np.array([0.3, -0.2, 0.6])

    def run(x):
        score = -float(np.sum((x - hidden) ** 2))
        return TrialOutcome(tactile=10 + score, hidden=score)

    learner = HumanRewardLearner(
        params=np.zeros(3), lower=-np.ones(3), upper=np.ones(3), min_width=np.radians(2.0), score=0.0, seed=4
    )
    teacher = ScriptedTeacher(error_rate=0.2, seed=4)
    import io

    done = run_session(learner, run, teacher, tmp_path, out=io.StringIO())
    assert done.done
    answers = [s.answer for s in done.history]
    assert 0.1 < teacher.wrong / len(answers) < 0.3
    assert -float(np.sum((done.best_params - hidden) ** 2)) > -float(np.sum(hidden**2))


def test_piped_answers_work_without_a_terminal():
    import io

    from handio.learning.refine import TerminalTeacher

    out = io.StringIO()
    teacher = TerminalTeacher(stdin=io.StringIO("x\n\nworse\n"), stdout=out)
    assert teacher.ask(TrialOutcome(tactile=3.0), "trial 1") == "worse"
    assert out.getvalue().count("is not one of") == 2
    assert TerminalTeacher(stdin=io.StringIO(""), stdout=io.StringIO()).ask(TrialOutcome(1.0), "") == "quit"


def _service(args, cwd):
    proc = subprocess.Popen([str(HANDIO), *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    assert line.startswith("ready"), (line, proc.poll(), proc.stderr.read() if proc.poll() is not None else "")
    return proc, line


@pytest.mark.slow
def test_session_on_the_virtual_hand_over_can_scores_biotac_levels(tmp_path):
    """The virtual hand (MuJoCo behind its firmware) in another process, on the loopback server."""
    (tmp_path / "plan.yaml").write_text(PLAN)
    server, ready = _service(["vcan-server", "--port", "0"], tmp_path)
    procs = [server]
    try:
        port = ready.split(":")[-1].strip()
        hand, _ = _service(
            [
                "virtual-hand",
                "--interface",
                "socketcand",
                "--host",
                "127.0.0.1",
                "--port",
                port,
                "--channel",
                "can0",
                "--plant",
                "mujoco",
                "--scene",
                "cylinder",
            ],
            tmp_path,
        )
        procs.append(hand)
        # A generous answer timeout: this checks the session, not the link latency.
        url = f"shadow-can://?interface=socketcand&host=127.0.0.1&port={port}&channel=can0&answer_timeout=0.5"
        result = subprocess.run(
            [str(HANDIO), "refine", "plan.yaml", "--hand", url, "--session", "s", "--max-trials", "2"],
            cwd=tmp_path,
            input="b\nw\n",
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert result.returncode == 0, result.stdout + result.stderr
    finally:
        for proc in reversed(procs):
            proc.terminate()
            proc.wait(timeout=10)
    entries = log_lines(tmp_path / "s")
    assert [e["answer"] for e in entries] == ["better", "worse"]
    # S_c sums BioTac contact levels from the hand's CAN tactile frames: the held cylinder
    # touches the fingertips, so the score is well above zero.
    assert all(e["tactile"] > 0 for e in entries)
    assert (tmp_path / "s" / "refined_plan.yaml").exists()


def test_a_start_pose_a_hair_outside_a_limit_still_gives_valid_bounds():
    spec = load_hand_spec()
    plan = TrialPlan(frames=10, motions=(MotionCommand(finger="FF", start=0.0, delta={"FFJ0": 0.1}),))
    start = np.zeros(spec.n_actuators)
    start[spec.actuator_index("FFJ0")] = spec.actuator_upper[spec.actuator_index("FFJ0")] + 1e-4
    p = plan_parameters(plan, spec, start)
    assert p.lower[0] <= p.values[0] <= p.upper[0]
