import dataclasses
import json

import numpy as np
import pytest
from staged import StagedObjective, make_problem

from gist.learn import Score, SearchProblem, make_optimizer, staged_score
from gist.learn.cycles import cycle_ties
from handio.learning import METHODS

TIES = [[8, 4, 0.0], [9, 5, 0.1], [10, 6, 0.0]]

# label -> (optimiser, small settings); "pso-local" is handio learn's method, on a smaller swarm
SMALL = {
    "pso": ("pso", {"n_particles": 12, "n_iter": 8}),
    "pso-local": ("pso", {**METHODS["pso-local"].settings, "n_particles": 12, "n_iter": 8, "batch": 5}),
    "pso-close": ("pso", {**METHODS["pso-close"].settings, "n_particles": 12, "n_iter": 8, "batch": 5}),
    "lsrs": ("lsrs", {"n_particles": 4, "n_iter": 3, "n_iter_ls": 2}),
    "cma": ("cma", {"max_iter": 30}),
    "cma-close": ("cma", {"max_iter": 30, "tie_break": True}),
    "cma-restarts": ("cma-restarts", {"max_iter": 60, "stall": 3}),  # stall 3: several restarts
    "ipop": ("cma-restarts", {"max_iter": 60, "stall": 3, "regime": "ipop"}),
    # stage 2's dimensions 8-10 copy stage 1's 4-6 (11 is stage 2's dummy)
    "cycled": ("cycled", {"inner": "cma-restarts", "inner_settings": {"max_iter": 40}, "ties": TIES}),
    "portfolio": (
        "portfolio",
        {
            "members": [
                {"optimizer": "cma-restarts", "settings": {"max_iter": 20, "stall": 3}},
                {"optimizer": "pso", "settings": {**METHODS["pso-close"].settings, "n_particles": 12, "n_iter": 8}},
            ],
            "shares": [2, 1],
        },
    ),
}


def _make(label, problem, seed):
    algo, settings = SMALL[label]
    return make_optimizer(algo, problem, np.random.default_rng(seed), **settings)


def _run(label, problem, f, seed, budget=2000, on_ask=None):
    opt = _make(label, problem, seed)
    history = []
    while not opt.done and opt.trials < budget:
        xs = opt.ask()
        if on_ask:
            on_ask(opt, xs)
        scores = [f(x) for x in xs]
        opt.tell(xs, scores)
        history.append(max(s.total for s in scores))
    return opt, history


@pytest.mark.parametrize(
    "algo", ["pso", "pso-local", "pso-close", "lsrs", "cma", "cma-close", "cma-restarts", "portfolio"]
)
@pytest.mark.slow
def test_same_seed_same_run(algo):
    problem, target = make_problem()
    f = StagedObjective(problem, target, 0.15)
    a, ha = _run(algo, problem, f, 3)
    b, hb = _run(algo, problem, f, 3)
    assert ha == hb and np.array_equal(a.best_x, b.best_x)
    assert a.best_score.total >= f(problem.x0).total


@pytest.mark.parametrize("algo", ["pso", "pso-local", "pso-close", "lsrs"])
def test_inactive_dimensions_never_change(algo):
    problem, target = make_problem()
    target[problem.stage == 1] = 5.0  # out of bounds: stage 2 can never pass
    f = StagedObjective(problem, target, 0.2)
    frozen = problem.stage >= 2
    first: dict[str, np.ndarray] = {}

    def check(opt, xs):
        if "x" not in first:
            first["x"] = xs[:, frozen].copy()
        if algo == "pso":  # particle i keeps its own initial values
            assert np.array_equal(opt.x[:, frozen], first["x"])
        else:  # every candidate carries the frozen values of one candidate of the first ask
            # (LSRS's first loop; pso-local's laggards rejoin with a leader's)
            for row in xs[:, frozen]:
                assert np.any(np.all(first["x"] == row, axis=1))

    opt, _ = _run(algo, problem, f, 0, on_ask=check)
    assert opt.best_score.passed <= 1


def test_still_is_no_joint_change_inside_the_bounds_with_the_demonstrations_times():
    lower, upper = np.array([0.0, -1.0, 0.2, -0.5, 0.0]), np.array([1.0, 0.0, 1.0, 0.5, 0.0])
    is_time = np.array([True, False, False, False, False])
    searchable = np.array([True, True, True, True, False])
    x0 = np.array([0.4, -0.7, 0.6, 0.3, 0.0])
    problem = SearchProblem(lower, upper, searchable, np.zeros(5, dtype=int), is_time, x0)
    assert problem.still.tolist() == [0.4, 0.0, 0.2, 0.0, 0.0]


@pytest.mark.parametrize("grow_from", ["still", "demo"])
def test_cma_holds_the_later_stages_at_their_start_until_the_first_passes(grow_from):
    problem, target = make_problem()
    f = StagedObjective(problem, target, 0.15)
    opt = make_optimizer("cma", problem, np.random.default_rng(0), max_iter=60, grow_from=grow_from)
    later = problem.stage > 0
    start = (problem.still if grow_from == "still" else problem.x0)[later]
    assert np.any(problem.still[later] != problem.x0[later])  # the two starts differ
    while opt.best_score is None or opt.best_score.passed == 0:
        xs = opt.ask()
        assert np.all(xs[:, later] == start)
        opt.tell(xs, [f(x) for x in xs])
    assert opt.best_score.passed >= 1


def test_local_pso_starts_around_the_demonstration_and_the_null_motion():
    problem, _ = make_problem()
    opt = make_optimizer("pso", problem, np.random.default_rng(0), n_particles=400, start_spread=1e-6, demo_particles=0)
    start = problem.grown_start
    later = problem.stage > 0
    assert np.array_equal(start[~later], problem.x0[~later]) and np.array_equal(start[later], problem.still[later])
    assert np.allclose(opt.x, problem.clip(start), atol=1e-5)
    assert np.all(np.abs(opt.v) <= 1e-6 * (problem.upper - problem.lower))
    assert np.all(opt.x[:, ~problem.searchable] == problem.x0[~problem.searchable])


@pytest.mark.parametrize("algo", ["pso", "cma"])
def test_a_learned_start_starts_every_stage_at_the_plan_not_at_the_null_motion(algo):
    demo, _ = make_problem()
    problem = dataclasses.replace(demo, learned_start=True)  # x0 as a plan learned for another object
    later = problem.stage > 0
    assert np.array_equal(problem.grown_start, problem.x0)
    assert not np.array_equal(demo.grown_start[later], problem.x0[later])
    settings = {"n_particles": 50, "start_spread": 1e-6, "demo_particles": 0} if algo == "pso" else {}
    xs = make_optimizer(algo, problem, np.random.default_rng(0), **settings).ask()
    assert np.allclose(xs[:, later], problem.x0[later], atol=1e-5)  # CMA-ES: exactly, not yet searched


def test_asynchronous_pso_reorganises_the_cluster_after_each_batch():
    problem, _ = make_problem(incremental=False)
    n, batch = 6, 4
    opt = make_optimizer("pso", problem, np.random.default_rng(0), n_particles=n, n_iter=3, batch=batch, cluster_size=1)

    sizes = []
    while not opt.done:
        xs = opt.ask()
        sizes.append(len(xs))
        top = 1.0 + len(sizes)  # each batch's last row beats everything scored before it
        opt.tell(xs, [Score(top if i == len(xs) - 1 else 0.1, 0.1, 0, 0, 3) for i in range(len(xs))])
        assert np.array_equal(opt.centre, xs[-1])  # the cluster of one is this batch's best, at once
    assert sizes == [n, batch, n - batch, batch, n - batch] and opt.trials == 3 * n and opt.iteration == 3


@pytest.mark.parametrize("rejoin", [None, 0.05])
def test_pso_laggards_that_stopped_rising_rejoin_the_leading_stage(rejoin):
    problem, _ = make_problem()
    opt = make_optimizer(
        "pso", problem, np.random.default_rng(0), n_particles=6, start_spread=0.05, demo_particles=0, rejoin=rejoin
    )
    lead = Score(4.5, 0.5, 4, 1, 3)  # particle 0 passes the first stage
    first = opt.ask()
    opt.tell(first, [lead] + [Score(0.5, 0.5, 0, 0, 3)] * 5)
    own_p = opt.p.copy()
    xs = opt.ask()  # the first iteration of moves: 1 and 2 rise, 3-5 do not, none reaches stage 2
    opt.tell(xs, [Score(4.25, 0.25, 4, 1, 3)] + [Score(0.75, 0.75, 0, 0, 3)] * 2 + [Score(0.25, 0.25, 0, 0, 3)] * 3)
    assert opt.iteration == 2
    assert np.array_equal(opt.p[:3], np.vstack([own_p[0], xs[1:3]]))  # still rising or leading: kept
    if rejoin is None:
        assert np.array_equal(opt.p[3:], own_p[3:]) and all(s.passed == 0 for s in opt.p_score[3:])
        return
    width = problem.upper - problem.lower
    active = problem.active(lead)
    for i in (3, 4, 5):
        assert np.array_equal(opt.p[i], own_p[0]) and opt.p_score[i] is lead
        assert np.all(np.abs(opt.x[i] - own_p[0]) <= 5 * rejoin * width)
        assert np.array_equal(opt.x[i, ~active], own_p[0, ~active])  # the leader's later stages, unsearched
        assert np.all(np.abs(opt.v[i]) <= rejoin * width) and np.all(opt.v[i, ~active] == 0)
    assert np.any(opt.x[3:, active] != own_p[0, active])


@pytest.mark.parametrize("tie_break", [False, True])
def test_pso_tie_break_moves_bests_across_a_plateau_of_s_t(tie_break):
    problem, _ = make_problem()
    opt = make_optimizer("pso", problem, np.random.default_rng(0), n_particles=4, cluster_size=1, tie_break=tie_break)
    plateau = lambda near: Score(0.5, 0.5, 0, 0, 3, closeness=near)  # noqa: E731
    first = opt.ask()
    opt.tell(first, [plateau(0.6), plateau(0.5), plateau(0.5), plateau(0.5)])
    assert np.array_equal(opt.centre, first[0])  # the cluster of one: the highest closeness, or the first
    xs = opt.ask()
    opt.tell(xs, [plateau(0.55), plateau(0.7), plateau(0.5), Score(0.25, 0.25, 0, 0, 3, closeness=0.9)])
    moved = [not np.array_equal(opt.p[i], first[i]) for i in range(4)]
    assert moved == [False, tie_break, False, False]  # only a higher closeness at the same S_t, and only with it
    assert np.array_equal(opt.centre, xs[1] if tie_break else first[0])
    assert np.array_equal(opt.best_x, xs[1] if tie_break else first[0])


@pytest.mark.parametrize("tie_break", [False, True])
def test_cma_tie_break_climbs_a_plateau_of_s_t(tie_break):
    problem, target = make_problem()
    f = StagedObjective(problem, target, 1e-4)  # a dimension within 1e-4 of its target: a sample met
    opt = make_optimizer("cma", problem, np.random.default_rng(0), max_iter=40, tie_break=tie_break)
    first = None
    while not opt.done:
        xs = opt.ask()
        scores = [f(x) for x in xs]
        first = first or scores[0]
        opt.tell(xs, scores)
    if tie_break:  # the closeness alone leads the strategy onto samples that meet the criteria
        assert opt.best_score.total > first.total == 0.0
    else:  # every trial scores S_t 0: the best stays the first trial
        assert opt.best_score == first and opt.trials > 200


@pytest.mark.slow
def test_cma_keeps_its_strategy_when_a_passed_stage_adds_no_dimension():
    stage = np.array([0, 0, 0, 1, 1, 1, 2])  # the last stage: one dummy, nothing to search
    searchable = np.array([True] * 6 + [False])
    lower, upper = np.zeros(7), np.r_[np.ones(6), 0.0]
    problem = SearchProblem(
        lower, upper, searchable, stage, np.zeros(7, dtype=bool), np.r_[np.full(6, 0.5), 0.0], max_score=8.0
    )
    target = np.array([0.3, 0.6, 0.7, 0.2, 0.4, 0.8, 0.0])

    def f(x):  # the last stage asks the second's dimensions for more precision
        err = np.abs(x - target)
        passed = [bool(np.all(err[:3] < 0.1)), bool(np.all(err[3:6] < 0.1)), bool(np.all(err[3:6] < 0.03))]
        fractions = [float(np.mean(err[:3] < 0.1)), float(np.mean(err[3:6] < 0.1)), float(passed[2])]
        n = next((k + 1 for k, ok in enumerate(passed) if not ok), 3)
        return staged_score(passed[:n], fractions[:n], [3, 3, 1])

    opt = make_optimizer("cma", problem, np.random.default_rng(0), max_iter=400, sigma0=0.2)
    fresh = {}  # stages passed -> whether that first pass started a fresh strategy
    while not opt.done:
        before, es = (opt.best_score.passed if opt.best_score else 0), opt._es
        xs = opt.ask()
        opt.tell(xs, [f(x) for x in xs])
        for k in range(before + 1, opt.best_score.passed + 1):
            fresh[k] = opt._es is not es
    assert fresh[1] and not fresh[2]  # passing the first stage brings dimensions 3-5, the second none
    assert opt.best_score.all_passed


@pytest.mark.slow
@pytest.mark.parametrize(
    ("algo", "settings", "limit_key"),
    [
        ("cma", {}, "max_iter"),
        # the presets give no limit: 80 iterations of 50 are the 4,000-trial default budget, not a wall
        ("pso", {**METHODS["pso-local"].settings, "n_particles": 4, "batch": None}, "n_iter"),
    ],
)
@pytest.mark.parametrize("limit", [None, 450])
def test_search_runs_until_the_budget_unless_given_an_iteration_limit(algo, settings, limit_key, limit):
    problem, _ = make_problem()
    given = settings if limit is None else {**settings, limit_key: limit}
    opt = make_optimizer(algo, problem, np.random.default_rng(0), **given)
    flat = staged_score([False], [0.5], [int(n) for n in np.bincount(problem.stage)])
    while not opt.done and opt.iteration < 500:
        xs = opt.ask()
        opt.tell(xs, [flat] * len(xs))
    assert opt.iteration == (500 if limit is None else 450) and opt.done == (limit is not None)


def test_conventional_moves_every_searchable_dimension():
    problem, target = make_problem(incremental=False)
    target[problem.stage == 0] = 5.0
    f = StagedObjective(problem, target, 0.2)
    opt, _ = _run("pso", problem, f, 0)
    moved = np.any(opt.x != opt.p[0], axis=0) | np.any(opt.x != opt.x[0], axis=0)
    assert np.all(moved[problem.searchable])
    assert np.all(opt.x[:, ~problem.searchable] == problem.x0[~problem.searchable])


def test_lsrs_bounds_shrink_and_stay_ordered():
    problem, target = make_problem()
    opt, _ = _run("lsrs", problem, StagedObjective(problem, target, 0.15), 1)
    assert np.all(opt.lower <= opt.upper)
    assert np.all(opt.lower >= problem.lower) and np.all(opt.upper <= problem.upper)
    assert np.any((opt.upper - opt.lower) < (problem.upper - problem.lower))


@pytest.mark.parametrize(
    "algo", ["pso", "pso-local", "pso-close", "lsrs", "cma", "cma-close", "cma-restarts", "ipop", "portfolio", "cycled"]
)
# Stopping after one batch keeps every method's resume in the fast subset; later stops are slow.
@pytest.mark.parametrize("stop", [1, pytest.param(4, marks=pytest.mark.slow), pytest.param(9, marks=pytest.mark.slow)])
def test_a_plain_data_state_resumes_to_the_same_result(algo, stop):
    problem, target = make_problem()
    f = StagedObjective(problem, target, 0.15)
    whole = _make(algo, problem, 5)
    asked = []
    while not whole.done and whole.trials < 2000:
        xs = whole.ask()
        asked.append(xs)
        whole.tell(xs, [f(x) for x in xs])
    stop = min(stop, len(asked) - 1)
    opt = _make(algo, problem, 5)
    for _ in range(stop):  # pso-local: mid-sweep (batches of 5 of 12 particles)
        xs = opt.ask()
        opt.tell(xs, [f(x) for x in xs])
    text = json.dumps(opt.state_dict(), allow_nan=False)  # plain data, nothing to unpickle
    opt = _make(algo, problem, 99)  # another seed: the state brings its generator's
    opt.load_state(json.loads(text))
    n = stop
    while not opt.done and opt.trials < 2000:
        xs = opt.ask()
        assert np.array_equal(xs, asked[n])  # every later ask is the uninterrupted run's
        n += 1
        opt.tell(xs, [f(x) for x in xs])
    assert n == len(asked) and opt.trials == whole.trials and np.array_equal(opt.best_x, whole.best_x)
    assert json.dumps(opt.state_dict()) == json.dumps(whole.state_dict())


@pytest.mark.parametrize("algo", ["pso-local", "lsrs", "cma", "cma-restarts", "portfolio"])
def test_a_bad_state_is_refused_with_the_field_named(algo):
    problem, target = make_problem()
    f = StagedObjective(problem, target, 0.15)
    opt = _make(algo, problem, 5)
    xs = opt.ask()
    opt.tell(xs, [f(x) for x in xs])
    good = opt.state_dict()
    bad_x = {**good, "best_x": good["best_x"][:-1]}
    with pytest.raises(ValueError, match=r"state: best_x: shape \d+, expected \d+"):
        _make(algo, problem, 5).load_state(bad_x)
    with pytest.raises(ValueError, match=r"state: best_x: a value that is not finite"):
        _make(algo, problem, 5).load_state({**good, "best_x": [float("nan")] * problem.dim})
    with pytest.raises(ValueError, match=r"state: bad or missing field: KeyError\('trials'\)"):
        _make(algo, problem, 5).load_state({k: v for k, v in good.items() if k != "trials"})
    with pytest.raises(ValueError, match=r"state: rng: not a PCG64 state"):
        _make(algo, problem, 5).load_state({**good, "rng": {"bit_generator": "MT19937"}})
    with pytest.raises(ValueError, match=r"method: 'other', this optimiser is"):
        _make(algo, problem, 5).load_state({**good, "method": "other"})


def test_ask_tell_contract():
    problem, target = make_problem()
    opt = make_optimizer("pso", problem, np.random.default_rng(0), n_particles=4, n_iter=2)
    xs = opt.ask()
    with pytest.raises(RuntimeError, match="twice"):
        opt.ask()
    with pytest.raises(ValueError, match="exactly"):
        opt.tell(xs[:2], [])
    with pytest.raises(ValueError, match="unknown"):
        make_optimizer("nope", problem, np.random.default_rng(0))


@pytest.mark.parametrize(
    ("algo", "settings", "message"),
    [
        ("pso", {"n_iter": 0}, r"PSO\.n_iter: 0 must be None or at least 1"),
        ("pso", {"n_particles": 5, "demo_particles": 6}, r"PSO\.demo_particles: 6 must be 0\.\.n_particles"),
        ("lsrs", {"n_iter_ls": 6}, r"LSRS\.n_iter_ls: 6 must be 1\.\.5"),
        ("pso", {"start_spread": 0.0}, r"PSO\.start_spread: 0\.0 must be None or in \(0, 1\]"),
        ("pso", {"batch": 0}, r"PSO\.batch: 0 must be None or at least 1"),
        ("pso", {"rejoin": 1.5}, r"PSO\.rejoin: 1\.5 must be None or in \(0, 1\]"),
        ("pso", {"tie_break": "yes"}, r"PSO\.tie_break: 'yes' must be True or False"),
        ("cma", {"popsize": 1}, r"CMAES\.popsize: 1 must be None or at least 2"),
        ("cma", {"max_iter": 0}, r"CMAES\.max_iter: 0 must be None or at least 1"),
        ("cma", {"sigma0": 0.0}, r"CMAES\.sigma0: 0\.0 must be in \(0, 1\]"),
        ("cma", {"grow_from": "zero"}, r"CMAES\.grow_from: 'zero' must be 'still' or 'demo'"),
        ("cma", {"tie_break": 1}, r"CMAES\.tie_break: 1 must be True or False"),
    ],
)
def test_bad_settings_name_the_setting_and_its_value(algo, settings, message):
    problem, _ = make_problem()
    with pytest.raises(ValueError, match=message):
        make_optimizer(algo, problem, np.random.default_rng(0), **settings)


@pytest.mark.slow  # a fresh interpreter
def test_importing_gist_learn_registers_every_method():
    # A fresh interpreter: the registry must be full after the package import alone, before any
    # make_optimizer (it was {} until the first one, whose body imported the method modules).
    import subprocess
    import sys

    code = "import gist.learn as g; print(','.join(sorted(g.OPTIMIZERS)))"
    out = subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().split(",") == ["cma", "cma-restarts", "cycled", "lsrs", "portfolio", "pso"]
    code = "from gist.learn.base import OPTIMIZERS; print(len(OPTIMIZERS))"
    assert (
        subprocess.run([sys.executable, "-I", "-c", code], capture_output=True, text=True, check=True).stdout == "6\n"
    )


def _plateau_run(label, stall, gens):
    """A run on a flat S_t (no rise after the first generation): it can only restart."""
    problem, _ = make_problem()
    algo, settings = SMALL[label]
    opt = make_optimizer(algo, problem, np.random.default_rng(0), **{**settings, "stall": stall, "max_iter": gens})
    flat = staged_score([False], [0.5], [int(n) for n in np.bincount(problem.stage)])
    sizes = []
    while not opt.done:
        xs = opt.ask()
        sizes.append(len(xs))
        opt.tell(xs, [flat] * len(xs))
    return opt, sizes


def test_ipop_doubles_the_population_at_each_restart_and_restarts_at_the_best():
    opt, sizes = _plateau_run("ipop", stall=2, gens=12)
    lam0 = sizes[0]
    # generation 1 sets the best; two more without a rise end each strategy
    assert sizes == [lam0] * 3 + [2 * lam0] * 2 + [4 * lam0] * 2 + [8 * lam0] * 2 + [16 * lam0] * 2 + [32 * lam0]
    assert [r["popsize"] for r in opt.restart_log] == [2 * lam0, 4 * lam0, 8 * lam0, 16 * lam0, 32 * lam0]
    assert all(not r["small"] for r in opt.restart_log)


def test_bipop_alternates_large_restarts_with_small_local_ones_by_trials_spent():
    opt, sizes = _plateau_run("cma-restarts", stall=2, gens=40)
    lam0 = sizes[0]
    log = opt.restart_log
    assert log[0]["small"] is False and log[0]["popsize"] == 2 * lam0  # the default regime counts as large
    small = [r for r in log if r["small"]]
    assert small, "no small restart"
    for r in small:  # a small population below the large one's half, a step at most sigma0
        assert 2 <= r["popsize"] <= lam0 * 2 ** sum(not q["small"] for q in log) / 2 + 1e-9
        assert 0.05 * 0.01 - 1e-12 <= r["sigma"] <= 0.05
    # the small regime is used until its trials catch up with the large one's
    assert opt._small_trials <= opt._large_trials + max(r["popsize"] for r in small) * 3


@pytest.mark.slow
def test_restarts_keep_the_best_and_search_around_it():
    problem, target = make_problem()
    f = StagedObjective(problem, target, 0.15)
    opt = make_optimizer("cma-restarts", problem, np.random.default_rng(1), stall=2, max_iter=200)
    while not opt.done:
        best = opt.best_x.copy()
        restarts = opt.restarts
        xs = opt.ask()
        opt.tell(xs, [f(x) for x in xs])
        if opt.restarts > restarts:  # a restart's strategy is centred on the best so far
            dims = opt._dims
            u = (opt.best_x[dims] - problem.lower[dims]) / (problem.upper[dims] - problem.lower[dims])
            assert np.allclose(opt._u0, np.clip(u, 0, 1))  # cma's own mean is in its bound-repaired coordinates
        assert f(opt.best_x).total >= f(best).total
    assert opt.restarts > 0 and opt.best_score.passed >= 1


def test_portfolio_gives_each_member_its_share_of_the_trials_and_keeps_the_best_of_all():
    problem, target = make_problem()
    f = StagedObjective(problem, target, 0.15)
    opt = _make("portfolio", problem, 0)
    seen, largest = [], 0
    while not opt.done and opt.trials < 600:
        xs = opt.ask()
        scores = [f(x) for x in xs]
        seen += scores
        largest = max(largest, len(xs))
        opt.tell(xs, scores)
    cma, pso = opt.members
    assert cma.trials + pso.trials == opt.trials and pso.trials > 0
    assert abs(cma.trials - 2 * pso.trials) <= 2 * largest  # shares 2:1, within a batch
    assert opt.best_score.total == max(s.total for s in seen)


def test_portfolio_refuses_an_unknown_member_and_bad_shares():
    problem, _ = make_problem()
    with pytest.raises(ValueError, match=r"Portfolio\.members\[0\]\.optimizer: unknown 'nope'"):
        make_optimizer("portfolio", problem, np.random.default_rng(0), members=[{"optimizer": "nope"}])
    with pytest.raises(ValueError, match=r"Portfolio\.shares"):
        make_optimizer("portfolio", problem, np.random.default_rng(0), members=[{"optimizer": "cma"}], shares=[0])


def test_cycle_ties_match_the_later_cycles_motions_to_the_first_cycles_by_finger_label_and_rank():
    names = ["0:TH7.start", "0:TH7.THJ3", "1:FF5.start", "1:FF5.FFJ0", "2:TH7.start", "2:TH7.THJ3"]
    names += ["3:FF5.start", "3:FF5.FFJ0", "4:LF9.start", "4:LF9.LFJ4", "5:TH7.start", "5:TH7.THJ3"]
    stage = np.array([0, 0, 1, 1, 0, 0, 2, 2, 3, 3, 3, 3])
    searchable = np.ones(12, dtype=bool)
    searchable[7] = False  # a fixed joint is never copied
    x0 = np.arange(12) / 20
    ties = cycle_ties(names, stage, searchable, x0, [[0, 1], [2, 3]])
    # cycle 2's first thumb 7 (motion 5) copies cycle 1's first (motion 0), start shifted by the
    # demonstration's; its first finger 5 copies the start only; the little finger has no match
    assert ties == [[6, 2, pytest.approx(0.2)], [10, 0, pytest.approx(0.5)], [11, 1, 0.0]]
    with pytest.raises(ValueError, match=r"names\[0\]: 'x' is not"):
        cycle_ties(["x"], np.zeros(1, dtype=int), np.ones(1, dtype=bool), np.zeros(1), [[0]])


def test_cycled_searches_the_first_cycle_and_repeats_it():
    problem, target = make_problem()
    target[[8, 9, 10]] = np.clip(target[[4, 5, 6]] + [0.0, 0.1, 0.0], 0, 1)  # the third stage repeats the second
    f = StagedObjective(problem, target, 0.15)
    opt = _make("cycled", problem, 0)
    while not opt.done and opt.trials < 2000:
        xs = opt.ask()
        assert np.allclose(xs[:, [8, 9, 10]], np.clip(xs[:, [4, 5, 6]] + [0.0, 0.1, 0.0], 0, 1))
        opt.tell(xs, [f(x) for x in xs])
    assert opt.best_score.all_passed  # the copies pass the third stage without searching it
    assert not opt.inner_problem.searchable[[8, 9, 10]].any() and problem.searchable[[8, 9, 10]].all()


def test_cycled_refuses_ties_that_copy_a_copy():
    problem, _ = make_problem()
    with pytest.raises(ValueError, match="a copy copied"):
        make_optimizer("cycled", problem, np.random.default_rng(0), inner="cma", ties=[[8, 4, 0], [4, 0, 0]])
