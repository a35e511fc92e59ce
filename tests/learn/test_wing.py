"""The learning wing's library: catalogues as data, the hand by URL, the default method, Dask, Gymnasium."""

import dataclasses
import json
import pickle
import sys
import warnings

import numpy as np
import pytest

from backends.mujoco import SCENES, MujocoHand, load_scenes
from gist.learn import Score, make_optimizer
from handio.cli import main
from handio.errors import ConfigError
from handio.learning import (
    DEFAULT_METHOD,
    METHODS,
    TASKS,
    HandCache,
    SerialExecutor,
    TrialEvaluator,
    load_methods,
    load_tasks,
    most_popular_gist,
    process_hands,
    run_learning,
    setup_task,
)


@pytest.fixture(scope="module")
def gist():
    return most_popular_gist("screw_cap")


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_catalogues_are_data_and_refuse_unknown_keys(tmp_path):
    assert set(TASKS) == {"cylinder_rotation", "thin_cylinder_rotation", "star_prism_gaiting"}
    assert TASKS["star_prism_gaiting"].frames == 120 and TASKS["cylinder_rotation"].fingers == ("TH", "FF", "MF", "RF")
    assert TASKS["cylinder_rotation"].name == "cylinder_rotation"
    assert {"pso", "lsrs", "cma-close"} <= set(METHODS) and METHODS["pso"].settings["n_particles"] == 200
    assert set(SCENES) == {"cylinder", "thin_cylinder", "screw_cap", "star_prism", "tea_caddy"}
    task = "tasks:\n  t: {scene: cylinder, script: x.yaml, fingers: [TH], demo: screw_cap, %s}\n"
    assert load_tasks(_write(tmp_path, "ok.yaml", task % "frames: 30"))["t"].frames == 30
    with pytest.raises(ConfigError, match=r"bad\.yaml: tasks\.t\.fram: Extra inputs are not permitted"):
        load_tasks(_write(tmp_path, "bad.yaml", task % "fram: 30"))
    method = "default: %s\nmethods:\n  m: {optimizer: cma, title: M, settings: {}%s}\n"
    assert load_methods(_write(tmp_path, "m.yaml", method % ("m", ""))).default == "m"
    with pytest.raises(ConfigError, match=r"default: 'n' is not one of the methods \['m'\]"):
        load_methods(_write(tmp_path, "m2.yaml", method % ("n", "")))
    with pytest.raises(ConfigError, match=r"methods\.m\.budget: Extra inputs"):
        load_methods(_write(tmp_path, "m3.yaml", method % ("m", ", budget: 3")))
    with pytest.raises(ConfigError, match=r"scenes\.a\.path: Extra inputs"):
        load_scenes(_write(tmp_path, "s.yaml", "scenes:\n  a: {file: a.xml, path: b}\n"))


def test_the_evaluator_runs_on_the_hand_url_it_is_given(gist):
    url = "mujoco://cylinder?friction=0.6&object_scale=1.1"
    with HandCache() as hands:
        setup = setup_task("cylinder_rotation", gist, frames=10, hand_url=url, hands=hands)
        assert setup.evaluator.settings.hand_url == url
        hand = setup.evaluator.hand
        assert isinstance(hand, MujocoHand) and (hand.friction, hand.object_scale) == (0.6, 1.1)
        assert setup.evaluator(setup.space.x0).frames > 0
    assert hand.closed  # the cache closed it
    default = setup_task("cylinder_rotation", gist, frames=10)
    assert default.evaluator.settings.hand_url == "mujoco://cylinder"  # the default is unchanged


def test_a_pickled_hand_cache_arrives_as_the_workers_own(gist):
    with HandCache() as hands:
        setup = setup_task("cylinder_rotation", gist, frames=10, hands=hands)
        copy = pickle.loads(pickle.dumps(setup.evaluator))
        # open hands never travel: the copy's cache is this thread's shared one
        assert copy.hands is process_hands() and copy.hands is not hands
        assert copy(setup.space.x0) == setup.evaluator(setup.space.x0)


CLI = ["learn", "cylinder_rotation", "--workers", "1", "--frames", "10", "--budget", "2"]


@pytest.mark.slow
def test_learn_without_algo_uses_the_method_that_passes(tmp_path, capsys):
    assert DEFAULT_METHOD == "cma-close"
    assert main([*CLI, "--out", str(tmp_path)]) == 0
    assert "(cma-close)" in capsys.readouterr().out
    header = (tmp_path / "best_plan.yaml").read_text().splitlines()[0]
    assert header.startswith("# Learned by handio learn cylinder_rotation (cma-close)")


@pytest.mark.slow  # a whole learn command on a changed scene
def test_learn_runs_on_the_hand_url_it_is_given(tmp_path, capsys):
    url = "mujoco://cylinder?friction=0.6&object_scale=1.1"
    assert main([*CLI, "--hand", url, "--out", str(tmp_path / "variant")]) == 0
    assert main([*CLI, "--out", str(tmp_path / "default")]) == 0
    ran = [json.loads((tmp_path / run / "checkpoint.json").read_text())["trial"] for run in ("variant", "default")]
    assert ran[0]["hand_url"] == url and ran[1]["hand_url"] == "mujoco://cylinder"


@pytest.mark.slow
def test_dask_missing_or_a_bad_address_is_bad_input(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    assert main([*CLI, "--dask", "local", "--out", str(tmp_path / "a")]) == 2
    assert "pip install 'handio[dask]'" in capsys.readouterr().err
    monkeypatch.undo()
    assert main([*CLI, "--dask", "scheduler:8786", "--out", str(tmp_path / "b")]) == 2
    assert "neither 'local' nor a scheduler's tcp://HOST:PORT" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()


@pytest.mark.slow
def test_learn_on_a_local_dask_cluster_is_the_local_run(tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main([*CLI, "--budget", "4", "--dask", "local", "--out", str(tmp_path / "dask")]) == 0
    assert main([*CLI, "--budget", "4", "--out", str(tmp_path / "pool")]) == 0
    ran = [json.loads((tmp_path / run / "best.json").read_text()) for run in ("dask", "pool")]
    assert ran[0]["trials"] == ran[1]["trials"] > 0 and ran[0]["best_x"] == ran[1]["best_x"]
    assert ran[0]["best_score"] == ran[1]["best_score"]


@dataclasses.dataclass(frozen=True)
class InstantTrials(TrialEvaluator):
    """Scores a vector at once, without a simulator: a run of fast trials."""

    def __call__(self, x):
        return Score(float(np.sum(x)) % 1.0, 0.5, 0, 0, self.space.n_stages, 10)


def test_fast_trials_checkpoint_at_most_every_few_seconds(gist, tmp_path, monkeypatch):
    import handio.learning.run as run

    setup = setup_task("cylinder_rotation", gist, frames=10)
    ev = setup.evaluator
    fast = dataclasses.replace(setup, evaluator=InstantTrials(ev.space, ev.script, ev.settings, ev.scene))
    saves = []
    real = run.save_checkpoint
    monkeypatch.setattr(run, "save_checkpoint", lambda out, data: (saves.append(1), real(out, data)))
    opt = make_optimizer("pso", setup.problem(), np.random.default_rng(0), **METHODS["pso-local"].settings)
    state = run_learning(fast, opt, SerialExecutor(), tmp_path, budget=400, progress=None)
    assert len(state.log) >= 150  # batches of 2
    assert len(saves) <= 3  # the start's, the last batch's, and none between (not one per batch)


@pytest.mark.slow
def test_gymnasium_environments_pass_the_checker_and_close_their_hand():
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    import handio.learning.gym_env  # noqa: F401 - registers the ids

    env = gym.make("handio/CylinderRotation-v0", max_trials=3, frames=10).unwrapped
    problem = env.problem
    box = env.action_space
    assert np.all(box.low == -1) and np.all(box.high == 1)
    # only the searched dimensions: no box of one value
    assert box.shape == (int(np.sum(problem.upper > problem.lower)),) and box.shape[0] < problem.dim
    x = env.action_to_params(box.sample())
    assert np.all((x >= problem.lower) & (x <= problem.upper))
    assert np.allclose(env.action_to_params(env.params_to_action(problem.x0)), problem.x0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    env.reset(seed=7)
    first = [env.action_space.sample() for _ in range(3)]
    env.reset(seed=7)
    assert all(np.array_equal(a, b) for a, b in zip(first, [env.action_space.sample() for _ in range(3)]))
    hand = env.setup.evaluator.hand
    env.close()
    assert hand.closed
