"""benchmarks/learning.py: seed ranges, gait cycles, and a run reused or resumed, not rerun."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "learning.py"


def _bench():
    spec = importlib.util.spec_from_file_location("learning_bench", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_seeds_take_numbers_and_ranges_in_order_without_repeats():
    bench = _bench()
    assert bench.seed_list(["0-3", "7", "2,9"]) == [0, 1, 2, 3, 7, 9]
    assert bench.seed_list(["0-29"]) == list(range(30))
    for bad in ("3-1", "a", "-2"):
        with pytest.raises(Exception, match="--seeds"):
            bench.seed_list([bad])


def test_cycles_are_the_stages_that_name_them_and_the_end_closes_the_last():
    bench = _bench()
    names = ["cycle 1, a", "cycle 1, b", "cycle 2, a", "cycle 2, b", "the end of the demonstration"]
    stages = [SimpleNamespace(checkpoint=c) for c in names]
    setup = SimpleNamespace(evaluator=SimpleNamespace(script=SimpleNamespace(stages=stages)))
    assert bench.cycles(setup) == [[0, 1], [2, 3, 4]]
    stages = [SimpleNamespace(checkpoint=c) for c in ("grasp", "roll", "end")]
    setup.evaluator.script.stages = stages
    assert bench.cycles(setup) == [[0, 1, 2]]


def _run(tmp_path, *extra):
    cmd = [sys.executable, "-I", str(SCRIPT), "--seeds", "0", "--budget", "20", "--workers", "1"]
    cmd += ["--out", str(tmp_path / "runs"), "--json", str(tmp_path / "b.json"), *extra]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads((tmp_path / "b.json").read_text()), done.stderr


@pytest.mark.slow
def test_a_finished_run_is_reused_and_its_motion_reported(tmp_path):
    first, err = _run(tmp_path)
    (run,) = first["runs"]
    assert "[bench] cma-close seed 0: S_t" in err  # handio learn's default method
    motion = run["motion"]
    assert len(motion["twist_deg_per_stage"]) == 3 and len(motion["twist_deg_per_cycle"]) == 1
    assert motion["twist_deg_per_cycle"][0] == pytest.approx(sum(motion["twist_deg_per_stage"]), abs=0.05)
    assert first["summary"]["cma-close incremental"]["target_met"] is None  # one seed of the 30
    again, err = _run(tmp_path)
    assert "finished before, reused" in err and again["runs"] == first["runs"]
    other, err = _run(tmp_path, "--budget", "30")  # other settings: run again, not reused
    assert "reused" not in err and other["runs"][0]["identity"]["budget"] == 30
