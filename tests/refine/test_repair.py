"""The repairing mode: it ends by itself, never returns a plan worse than the start by S_t, and
resumes exactly; the thesis's mode beside it for the behaviour it keeps."""

import io
import json

import numpy as np
import pytest

from gist.human_reward import HumanRewardLearner
from gist.human_reward_repair import RepairLearner, stage_influence
from handio.learning.refine import ScriptedTeacher, TrialOutcome, run_session

TARGET = np.array([0.3, -0.2, 0.6, 0.0])


class Runner:
    """A trial on a made-up hand: ``S_t`` rises towards TARGET on a plateau of steps, with the
    tactile score against it; counts trials and refuses to run forever."""

    def __init__(self, limit=2000, flat=False):
        self.trials, self.limit, self.flat = 0, limit, flat

    def __call__(self, x):
        self.trials += 1
        assert self.trials <= self.limit, "the session did not end by itself"
        near = -float(np.sum((x - TARGET) ** 2))
        total = 0.0 if self.flat else np.floor(near * 4) / 4  # a plateau of S_t, like Eq. 6.3's
        return TrialOutcome(tactile=-near, hidden=total, closeness=None if self.flat else 1 + near / 10)


def repair(seed=0, **kw):
    d = TARGET.size
    return RepairLearner(np.zeros(d), -np.ones(d), np.ones(d), np.radians(2.0), seed=seed, **kw)


@pytest.mark.slow
def test_a_session_of_equal_answers_ends_by_itself(tmp_path):
    """Every answer 'equal' (the plan's stage does not feel the changes): the thesis's mode cuts
    no bound and would run on forever; the repairing mode ends within the thesis's 7 d_m."""
    run = Runner(flat=True)
    done = run_session(repair(), run, ScriptedTeacher(), tmp_path / "r", out=io.StringIO())
    assert done.done and done.stop_reason is not None
    assert {s.answer for s in done.history} == {"equal"} and done.answers_used <= 7 * TARGET.size

    thesis = HumanRewardLearner(np.zeros(4), -np.ones(4), np.ones(4), np.radians(2.0), score=0.0)
    run = Runner(limit=300, flat=True)
    with pytest.raises(AssertionError, match="did not end by itself"):
        run_session(thesis, run, ScriptedTeacher(), tmp_path / "t", out=io.StringIO())


@pytest.mark.parametrize("seed", range(6))
def test_the_refined_plan_is_never_worse_than_the_start_by_its_score(tmp_path, seed):
    """A teacher wrong 40 % of the time and a tactile score that points the wrong way: the kept
    plan may drift, the returned one scores at least the start."""
    run = Runner()
    start = run(np.zeros(4)).hidden
    teacher = ScriptedTeacher(error_rate=0.4, seed=seed, closeness_tolerance=1e-4)
    done = run_session(repair(seed), run, teacher, tmp_path, out=io.StringIO())
    assert done.done and teacher.wrong > 0
    assert run(done.best_params).hidden >= start
    assert done.best_score == run(done.best_params).hidden


def test_a_right_teacher_repairs_and_the_session_ends_when_it_passes(tmp_path):
    def run(x):
        near = -float(np.sum((x - TARGET) ** 2))
        passed = near > -0.04
        return TrialOutcome(
            tactile=0.0, hidden=1.0 if passed else 0.0, closeness=1 + near, passed=passed, stage=None if passed else 0
        )

    teacher = ScriptedTeacher(closeness_tolerance=1e-6)
    out = io.StringIO()
    done = run_session(repair(), run, teacher, tmp_path, out=out)
    assert done.passed and done.stop_reason == "the kept plan passes every stage"
    assert run(done.best_params).passed
    assert "done after" in out.getvalue()


def test_each_trial_is_compared_with_the_kept_plan(tmp_path):
    """After a dropped trial the reference is the kept plan again, not the dropped trial."""
    seen = []

    class Recorder(ScriptedTeacher):
        def baseline(self, outcome, label="start"):
            seen.append((label, outcome.hidden))
            super().baseline(outcome, label)

    run = Runner()
    start = run(np.zeros(4))
    done = run_session(repair(), run, Recorder(closeness_tolerance=1e-4), tmp_path, out=io.StringIO(), max_trials=12)
    kept = [start.hidden] + [s.judged for s in done.history if s.kept]
    assert seen[0] == ("start", start.hidden)
    assert all(label == "compare with the kept plan" and h in kept for label, h in seen[1:])
    assert any(not s.kept for s in done.history)


def test_the_parameter_is_drawn_among_those_acting_on_the_failing_stage():
    ends = np.array([0.5, 0.9, 1.0])
    influence = stage_influence(np.array([0.1, 0.6, 0.95]), ends)
    assert influence[1].tolist() == pytest.approx([1.0, 0.75, 0.0])
    learner = RepairLearner(np.zeros(3), -np.ones(3), np.ones(3), 0.01, influence=influence)
    learner.start(0.0, 10.0, stage=1, passed=False)
    drawn = {learner.propose().index for _ in range(50)}
    assert drawn == {0, 1}


def test_a_better_on_a_trial_that_scores_lower_is_not_kept(tmp_path):
    """A teacher that answers 'better' every time: where trials are scored, no kept plan scores
    below the one before it, so the kept plan cannot drift down on slips of the person."""

    class Yes(ScriptedTeacher):
        def ask(self, outcome, summary):
            return "better"

    run = Runner()
    done = run_session(repair(), run, Yes(), tmp_path, out=io.StringIO(), max_trials=40)
    kept = [run(np.zeros(4)).hidden] + [s.judged for s in done.history if s.kept]
    assert kept == sorted(kept) and any(not s.kept for s in done.history)
    assert done.score == kept[-1]


def test_a_round_without_better_starts_over_at_twice_the_step_then_ends():
    """Changes too small to be seen: each retry starts at twice the last first step; after the
    retries the session ends by itself."""
    learner = RepairLearner(np.zeros(2), -np.ones(2), np.ones(2), 0.05, patience=1000, retries=2)
    learner.start(0.0, 0.0, stage=0, passed=False)
    first = {}
    while not learner.done:
        p = learner.propose()
        first.setdefault(learner.restarts, abs(p.new - p.old))
        learner.update(p, 0.0, "equal", judged=0.0, stage=0)
    assert first == pytest.approx({0: 0.2, 1: 0.4, 2: 0.8})
    assert learner.stop_reason.startswith("no parameter's step is worth a trial")


def test_two_kept_one_joint_changes_are_then_followed_together():
    """Hooke-Jeeves: once the kept plan has changed in two parameters, the next trial moves both
    along the summed change; kept, the same change again; dropped, back to one joint a trial."""
    learner = RepairLearner(np.zeros(3), -np.ones(3), np.ones(3), 0.01, seed=1, pattern=True)
    learner.start(0.0, 0.0, stage=0, passed=False)
    kept_in = set()
    while len(kept_in) < 2:  # 'better' on the first move of each parameter, 'worse' on the rest
        p = learner.propose()
        assert np.count_nonzero(p.params != learner.params) == 1
        better = p.index not in kept_in
        learner.update(p, 0.0, "better" if better else "worse", judged=len(kept_in) + 1.0, stage=0)
        kept_in |= {p.index} if better else set()
    change = learner.params.copy()
    pattern = learner.propose()
    assert pattern.params == pytest.approx(2 * change) and np.count_nonzero(pattern.params) == 2
    learner.update(pattern, 0.0, "better", judged=5.0, stage=0)
    assert learner.params == pytest.approx(2 * change) and learner.best_score == 5.0
    again = learner.propose()
    assert again.params == pytest.approx(3 * change)
    learner.update(again, 0.0, "worse", judged=4.0, stage=0)
    assert learner.params == pytest.approx(2 * change)
    assert np.count_nonzero(learner.propose().params != learner.params) == 1

    plain = RepairLearner(np.zeros(3), -np.ones(3), np.ones(3), 0.01, seed=1, pattern=False)
    plain.start(0.0, 0.0, stage=0, passed=False)
    for _ in range(12):
        p = plain.propose()
        assert np.count_nonzero(p.params != plain.params) == 1
        plain.update(p, 0.0, "better", judged=1.0, stage=0)


def test_a_repair_session_resumes_exactly(tmp_path):
    def session(folder, max_trials):
        teacher = ScriptedTeacher(seed=2, closeness_tolerance=1e-4)  # errors are drawn anew on resume
        return run_session(repair(3), Runner(), teacher, folder, out=io.StringIO(), max_trials=max_trials)

    session(tmp_path / "whole", 9)
    session(tmp_path / "split", 4)
    session(tmp_path / "split", 5)
    for name in ("refine_log.jsonl", "refine_state.json"):
        whole, split = ((tmp_path / f / name).read_text() for f in ("whole", "split"))
        assert (json.loads(whole) if name.endswith("json") else whole) == (
            json.loads(split) if name.endswith("json") else split
        )


CHANGED = "mujoco://cylinder?friction=0.6&object_scale=1.1"


@pytest.mark.slow
def test_the_printed_scores_are_on_the_learnings_scale(tmp_path, capsys):
    """The start's and each trial's S_t as ``handio learn`` scores the same plan on the same scene
    (its TrialEvaluator, the parameters per stage of its run), not the plan's own stage split."""
    import dataclasses
    import re

    from handio.cli import main
    from handio.config import config_path
    from handio.controller import load_trial_plan
    from handio.learning import most_popular_gist, setup_task

    plan_file = config_path("trials", "cylinder_rotation_learned.yaml")
    setup = setup_task("cylinder_rotation", most_popular_gist("screw_cap"))
    ev = setup.evaluator
    ev = dataclasses.replace(ev, settings=dataclasses.replace(ev.settings, hand_url=CHANGED))
    learning = ev(setup.space.encode(load_trial_plan(plan_file).motions)).total
    args = ["refine", str(plan_file), "--hand", CHANGED, "--task", "cylinder_rotation", "--teacher", "oracle"]
    assert main([*args, "--session", str(tmp_path / "s"), "--max-trials", "2"]) == 0
    printed = capsys.readouterr().out
    start = re.search(r"start: S_t ([\d.]+)/(\d+)", printed)
    assert start, printed
    assert float(start.group(1)) == pytest.approx(learning, abs=0.005)
    assert int(start.group(2)) == setup.space.dim + 1
    logged = [json.loads(line) for line in (tmp_path / "s" / "refine_log.jsonl").read_text().splitlines()]
    assert all(f"S_t {e['hidden']:.2f}/{setup.space.dim + 1}" in printed for e in logged)


@pytest.mark.slow
def test_an_oracle_session_from_the_command_line_ends_by_itself(tmp_path, capsys):
    """No --max-trials: the default mode stops on its own and says why."""
    from handio.cli import main

    (tmp_path / "plan.yaml").write_text(
        "frames: 20\nrate_hz: 20\nmotions:\n"
        "  - {finger: TH, start: 0.0, delta: {THJ5: 0.10, THJ4: 0.05}}\n"
        "  - {finger: FF, start: 0.2, delta: {FFJ3: -0.08, FFJ4: 0.0}}\n"
    )
    args = ["refine", str(tmp_path / "plan.yaml"), "--hand", "mujoco://cylinder", "--task", "cylinder_rotation"]
    assert main([*args, "--teacher", "oracle", "--error-rate", "0.1", "--session", str(tmp_path / "s")]) == 0
    out = capsys.readouterr().out
    assert "done after" in out and "refined plan: S_t" in out
    assert len((tmp_path / "s" / "refine_log.jsonl").read_text().splitlines()) <= 7 * 4


@pytest.mark.parametrize("kind", [HumanRewardLearner, RepairLearner])
def test_both_learners_name_the_bad_box_alike(kind) -> None:
    # One check for either mode: a value outside its bounds is named with those bounds.
    with pytest.raises(ValueError, match=r"params\[1\] = 2\.0 is outside its bounds \[-1\.0, 1\.0\]"):
        kind(np.array([0.0, 2.0]), -np.ones(2), np.ones(2), 0.01, score=0.0)
    with pytest.raises(ValueError, match=r"upper: expected shape \(2,\), got \(3,\)"):
        kind(np.zeros(2), -np.ones(2), np.ones(3), 0.01, score=0.0)
