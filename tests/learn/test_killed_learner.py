"""``handio learn`` killed for real: its pool workers end with it, and the run resumes to the same result."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import psutil
import pytest

from handio.cli import main
from handio.learning import read_log
from handio.testing import eventually

CLI = ["learn", "cylinder_rotation", "--algo", "cma", "--frames", "10", "--workers", "2"]


def _start(out: Path, budget: int) -> subprocess.Popen:
    # The installed console script, as a user runs it: `python -m` from the checkout would import
    # the source tree (without its configs) instead of the installed package.
    handio = str(Path(sys.executable).parent / "handio")
    return subprocess.Popen(
        [handio, *CLI, "--budget", str(budget), "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )


def _logged(out: Path, batches: int) -> bool:
    log = out / "log.jsonl"
    return log.exists() and log.read_bytes().count(b"\n") >= batches


def _gone(processes: list[psutil.Process]) -> bool:
    def dead(p: psutil.Process) -> bool:
        try:
            return not p.is_running() or p.status() == psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return True

    return all(dead(p) for p in processes)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_killed_learner_leaves_no_process(tmp_path, sig):
    learner, workers = _start(tmp_path / "run", 100_000), []
    try:
        parent = psutil.Process(learner.pid)
        assert eventually(lambda: _logged(tmp_path / "run", 1), timeout=120)  # the workers are in trials
        workers = parent.children(recursive=True)
        assert len(workers) >= 2
        learner.send_signal(sig)
        learner.wait(30)
        # each worker held a simulator and stayed alive after 90 s; now it ends within its poll
        assert eventually(lambda: _gone(workers), timeout=20), [p.pid for p in workers if p.is_running()]
    finally:
        learner.kill()
        learner.wait()
        for p in workers:  # a failed test leaves no worker behind either
            if not _gone([p]):
                p.kill()


def _record(out: Path):
    log = [{k: v for k, v in e.items() if k not in ("wall_s", "trials_per_s")} for e in read_log(out)]
    best = json.loads((out / "best.json").read_text())
    for k in ("wall_s", "first_pass_wall_s"):
        best.pop(k)
    return log, best, json.loads((out / "checkpoint.json").read_text())["optimizer"]


@pytest.mark.slow
def test_a_learner_killed_mid_run_resumes_to_the_uninterrupted_run(tmp_path):
    budget = 150
    assert main([*CLI, "--budget", str(budget), "--out", str(tmp_path / "whole")]) == 0
    whole = _record(tmp_path / "whole")
    assert len(whole[0]) >= 10
    learner = _start(tmp_path / "killed", budget)
    try:
        assert eventually(lambda: _logged(tmp_path / "killed", 4), timeout=120)
        learner.kill()
        learner.wait(30)
    finally:
        learner.kill()
        learner.wait()
    assert len(read_log(tmp_path / "killed")) < len(whole[0])  # killed before the end
    assert main([*CLI, "--budget", str(budget), "--resume", "--out", str(tmp_path / "killed")]) == 0
    assert _record(tmp_path / "killed") == whole
