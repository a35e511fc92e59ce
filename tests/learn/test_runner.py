"""The trial runner on MuJoCo: a real trial, early stop, resume, Dask, the CLI and Gymnasium."""

import dataclasses
import json
import platform
import warnings

import cma
import mujoco
import numpy as np
import pytest

from gist.learn import make_optimizer
from handio.cli import main
from handio.cli.learn import add_learn_parser
from handio.config import config_path
from handio.controller import load_trial_plan
from handio.errors import ConfigError
from handio.learning import TASKS, SerialExecutor, learn, most_popular_gist, read_log, run_learning, setup_task, stalls


@pytest.fixture(scope="module")
def setup():
    return setup_task("cylinder_rotation", most_popular_gist("screw_cap"), frames=20)


def _opt(setup, seed=0):
    return make_optimizer("pso", setup.problem(), np.random.default_rng(seed), n_particles=4, n_iter=3)


def test_a_real_trial_scores_and_stops_at_the_first_failed_stage(setup):
    ev = setup.evaluator
    score = ev(setup.space.x0)
    assert 0 <= score.total <= setup.space.dim + 1 and score.frames <= 20
    drop = setup.space.x0.copy()
    lo, _ = setup.space.bounds("conventional")
    drop[~setup.space.is_time] = lo[~setup.space.is_time]  # open every finger: contacts lost
    dropped = ev(drop)
    assert dropped.passed == 0 and dropped.frames < 20  # stopped at the first checking moment
    # the rod stays on its stand, so the single-checkpoint score (object within 5 cm) cannot
    # tell letting go from holding: it counts the whole trial
    assert ev.held_score(drop) == 1.0


def test_resume_refuses_a_checkpoint_of_other_settings_other_trials_or_a_bad_one(setup, tmp_path):
    run_learning(setup, _opt(setup), SerialExecutor(), tmp_path, budget=4, progress=None)
    other = make_optimizer("pso", setup.problem(), np.random.default_rng(0), n_particles=6, n_iter=3)
    with pytest.raises(ConfigError, match=r"n_particles 4 there, 6 asked"):
        run_learning(setup, other, SerialExecutor(), tmp_path, budget=8, resume=True, progress=None)
    cma = make_optimizer("cma", setup.problem(), np.random.default_rng(0))
    with pytest.raises(ConfigError, match=r"method 'pso' there, 'cma' asked"):
        run_learning(setup, cma, SerialExecutor(), tmp_path, budget=8, resume=True, progress=None)
    longer = setup_task("cylinder_rotation", most_popular_gist("screw_cap"), frames=30)
    with pytest.raises(ConfigError, match=r"frames 20 there, 30 asked"):
        run_learning(longer, _opt(longer), SerialExecutor(), tmp_path, budget=8, resume=True, progress=None)
    wider = dataclasses.replace(setup.problem(), upper=setup.problem().upper + 0.1)  # as from another gist
    other_gist = make_optimizer("pso", wider, np.random.default_rng(0), n_particles=4, n_iter=3)
    with pytest.raises(ConfigError, match=r"another run: the parameters' upper bounds differ"):
        run_learning(setup, other_gist, SerialExecutor(), tmp_path, budget=8, resume=True, progress=None)
    ckpt = tmp_path / "checkpoint.json"
    state = json.loads(ckpt.read_text())
    del state["settings"]["rejoin"]  # as written before the setting existed
    ckpt.write_text(json.dumps(state))
    with pytest.raises(ConfigError, match=r"rejoin '\(none\)' there, None asked"):
        run_learning(setup, _opt(setup), SerialExecutor(), tmp_path, budget=8, resume=True, progress=None)
    assert len(read_log(tmp_path)) == 1  # nothing written by the refused runs


def _software_warnings(run):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        state = run()
    return state, [str(w.message) for w in caught if "other software" in str(w.message)]


def test_resuming_under_other_software_warns_and_goes_on(setup, tmp_path):
    def resume(budget):
        return lambda: run_learning(
            setup, _opt(setup), SerialExecutor(), tmp_path, budget=budget, resume=True, progress=None
        )

    run_learning(setup, _opt(setup), SerialExecutor(), tmp_path, budget=4, progress=None)
    assert _software_warnings(resume(8))[1] == []  # the same software: nothing to say
    ckpt = tmp_path / "checkpoint.json"
    state = json.loads(ckpt.read_text())
    state["versions"]["mujoco"] = "3.1.0"  # as started under an older MuJoCo
    ckpt.write_text(json.dumps(state))
    resumed, said = _software_warnings(resume(12))
    assert said == [
        f"{ckpt}: the run started under other software (mujoco 3.1.0 there, {mujoco.__version__} "
        "here); it goes on, but not as it would have under the first"
    ]
    assert resumed.optimizer.trials == 12


@pytest.mark.slow
def test_run_resumes_from_its_checkpoint_to_the_same_result(setup, tmp_path):
    whole = run_learning(setup, _opt(setup), SerialExecutor(), tmp_path / "whole", budget=12, progress=None)
    run_learning(setup, _opt(setup), SerialExecutor(), tmp_path / "part", budget=8, progress=None)
    resumed = run_learning(
        setup, _opt(setup), SerialExecutor(), tmp_path / "part", budget=12, resume=True, progress=None
    )
    assert resumed.optimizer.trials == whole.optimizer.trials == 12
    assert np.array_equal(resumed.optimizer.best_x, whole.optimizer.best_x)
    assert [e["best_total"] for e in read_log(tmp_path / "part")] == [e["best_total"] for e in whole.log]
    plan = load_trial_plan(tmp_path / "whole" / "best_plan.yaml")
    assert plan.scene == "cylinder" and len(plan.motions) == len(setup.space.motions)
    best = json.loads((tmp_path / "whole" / "best.json").read_text())
    assert best["d_m"] == setup.space.dim and len(best["best_x"]) == setup.space.dim
    # the software the trials depend on: a rerun under other versions is another run
    assert best["versions"] == {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "mujoco": mujoco.__version__,
        "cma": cma.__version__,
    }


def test_a_start_plan_of_the_same_gist_starts_the_search_and_others_are_refused(tmp_path):
    thin = setup_task("thin_cylinder_rotation", most_popular_gist("screw_cap"), frames=10)
    learned = config_path("trials", "cylinder_rotation_learned.yaml")  # learned on the thicker rod
    plan = load_trial_plan(learned)
    problem = thin.problem(start=plan)
    assert problem.learned_start and np.array_equal(problem.x0, thin.space.encode(plan.motions))
    assert not np.array_equal(problem.x0, thin.problem().x0)
    with pytest.raises(ConfigError, match=r"43 commands for a space of 9 motions \(a plan of another gist\?\)"):
        thin.problem(start=load_trial_plan(config_path("trials", "star_prism_gaiting_learned.yaml")))
    first = plan.motions[0]
    joint = next(iter(first.delta))
    sign = -1 if first.delta[joint] > 0 else 1  # against the meta motion's one-sided bound
    flipped = plan.model_copy(
        update={"motions": (first.model_copy(update={"delta": {**first.delta, joint: sign * 0.5}}), *plan.motions[1:])}
    )
    with pytest.raises(ConfigError, match=rf"start plan: 0:{first.finger}\w*\.{joint} = {sign * 0.5:g} is outside"):
        thin.problem(start=flipped)
    learn(thin, "cma", tmp_path, workers=1, budget=2, start=learned)
    assert f"started from {learned}" in (tmp_path / "best_plan.yaml").read_text().splitlines()[0]
    with pytest.raises(ConfigError, match=r"another run: the parameters' start values differ"):
        learn(thin, "cma", tmp_path, workers=1, budget=4, resume=True)  # from the demonstration


def _entry(trials, best, passed=1):
    return {"trials": trials, "best_total": best, "best_passed": passed, "n_stages": 3}


def test_stalls_measure_the_trials_between_rises_up_to_the_first_pass():
    rising = [_entry(50, 0.9, 0), _entry(100, 22.0), _entry(400, 22.0), _entry(900, 22.5), _entry(1000, 22.5)]
    assert stalls(rising) == {"last_gain_trials": 900, "longest_stall_trials": 800, "stall_at_end_trials": 100}
    # a run that passes ends its record there: the later entries of a run going on are not stalls
    passing = [*rising[:4], _entry(2900, 41.0, 3), _entry(5000, 41.0, 3)]
    assert stalls(passing) == {"last_gain_trials": 2900, "longest_stall_trials": 2000, "stall_at_end_trials": 0}
    assert stalls([_entry(50, 0.9, 0)]) == {"last_gain_trials": 50, "longest_stall_trials": 0, "stall_at_end_trials": 0}


@pytest.mark.slow
def test_dask_gives_the_same_scores(setup):
    distributed = pytest.importorskip("distributed")
    xs = [setup.space.x0, setup.problem().uniform(np.random.default_rng(1), 1)[0]]
    serial = list(SerialExecutor().map(setup.evaluator, xs))
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    with cluster, distributed.Client(cluster) as client:
        remote = list(client.get_executor().map(setup.evaluator, xs))
    assert remote == serial


def test_learn_parser():
    import argparse

    parser = argparse.ArgumentParser()
    add_learn_parser(parser.add_subparsers())
    args = parser.parse_args(["learn", "cylinder_rotation", "--algo", "cma", "--out", "run", "--budget", "10"])
    assert (args.algo, args.budget, args.conventional, args.workers) == ("cma", 10, False, 2)


@pytest.mark.slow
def test_learn_seed_seeds_the_search_and_not_the_demonstrations(tmp_path, capsys):
    # ``--seed 1`` once also drew other synthetic demonstrations: on the thinner cylinder a
    # 54-parameter gist, not the 40 of the task that benchmarks/learning.py's seed 1 learns.
    task = "thin_cylinder_rotation"
    cli = ["learn", task, "--algo", "cma", "--seed", "1", "--budget", "1", "--workers", "1", "--frames", "10"]
    assert main([*cli, "--out", str(tmp_path / "cli")]) == 0
    assert "d_m = 40 parameters" in capsys.readouterr().out
    bench = setup_task(task, most_popular_gist(TASKS[task].demo), frames=10)
    learn(bench, "cma", tmp_path / "bench", workers=1, budget=1, seed=1)
    ran = [json.loads((tmp_path / run / "best.json").read_text()) for run in ("cli", "bench")]
    assert ran[0]["x0"] == ran[1]["x0"] and ran[0]["best_x"] == ran[1]["best_x"]


def test_gymnasium_environment(setup):
    from handio.learning.gym_env import BabblingEnv

    env = BabblingEnv(setup=setup, max_trials=2)
    obs, info = env.reset(seed=0)
    assert env.action_space.shape == (len(env.searched),) and info["d_m"] == setup.space.dim
    obs, reward, terminated, truncated, info = env.step(info["x0"])
    assert reward == info["S_t"] == setup.evaluator(env.action_to_params(env.params_to_action(setup.space.x0))).total
    assert obs[0] == reward
    _, _, _, truncated, _ = env.step(env.action_space.sample())
    assert truncated
