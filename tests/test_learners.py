"""The model-free learners (:mod:`rcmskill.learners`) on a small toy via-point task."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill import learning as learners
from rcmskill.core.dmp import DMP
from rcmskill.learning._covariance import Exploration
from rcmskill.learning._subspace import Subspace
from rcmskill.learning.costs import Acceleration, Cost, TerminalGoal, ViaPoint
from rcmskill.learning.pi2_cma import PI2CMA, _Steps
from rcmskill.learning.problem import Problem
from rcmskill.learning.result import Recorder

NAMES = ("pibb", "pi2_cma", "cma_es")
NOISE, GOAL_NOISE = 0.02, 0.005


class SpyProblem(Problem):
    """A problem that keeps every batch of parameters it rolls out."""

    def rollout(self, theta):
        self._cache.setdefault("seen", []).append(np.array(np.atleast_2d(theta)))
        return super().rollout(theta)


def toy_problem(learn_goal: bool = False, cls=SpyProblem) -> Problem:
    """A 100-step, 8-basis DMP from the origin to ``g``, charged for missing a via point."""
    dmp = DMP(
        8,
        100,
        alpha_s=0.05,
        k_p=1.0,
        k_v=None,
        dt=1.0,
        width=2.0,
        scaling="none",
        scale_floor=0.01,
    )
    x0, goal = np.zeros(3), np.array([0.1, 0.0, 0.05])
    via = np.array([0.06, 0.03, 0.01])
    cost = Cost(
        (Acceleration(1.0, sample_time=1.0), ViaPoint(100.0, via), TerminalGoal(100.0, goal))
    )
    theta0 = np.zeros(3 * 8)
    if learn_goal:
        theta0 = np.r_[theta0, goal + 0.01]
    return cls(
        "toy",
        dmp,
        cost,
        x0,
        goal,
        np.ones(3),
        theta0,
        learn_goal=learn_goal,
        control_weight=1e-3,
        fix_start=True,
        rcm=via,
    )


def run(name, problem, seed=0, budget=600, **settings):
    learner = learners.make(name, settings or None)
    return learner.run(
        problem, budget=budget, noise=NOISE, goal_noise=GOAL_NOISE, rng=np.random.default_rng(seed)
    )


@pytest.mark.parametrize("name", NAMES)
def test_each_learner_lowers_the_cost_of_the_toy_task(name):
    problem = toy_problem()
    start = problem.costs(problem.theta0[None])[0]
    results = [run(name, problem, seed=seed, budget=1500) for seed in range(5)]
    # from 4.55 to 0.44-0.55 on most seeds (the optimum, by cvxpy, is 0.385); PI2-CMA ends
    # above 0.6 on 10 of 30 seeds (0.7-0.9 on seeds 0, 2 and 4), its median over 30 is 0.46
    assert np.median([r.final_cost for r in results]) < 0.2 * start
    assert all(r.final_cost < 0.5 * start for r in results)
    assert learners.cost_at(results[0], [1500])[0] == results[0].final_cost


@pytest.mark.parametrize("learn_goal", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_every_sample_and_every_mean_keeps_the_held_start(name, learn_goal):
    problem = toy_problem(learn_goal)
    result = run(name, problem, budget=200)
    A, b = problem.constraints()
    seen = np.vstack(problem._cache["seen"])  # every batch: the mean, then the samples
    assert len(seen) > 100
    # the exploration moves theta by ~1 (the late basis functions): A theta = b to rounding
    assert np.abs(seen @ A.T - b).max() < 1e-12
    assert np.abs(A @ result.theta - b).max() < 1e-12
    assert not np.allclose(result.theta, problem.theta0)


@pytest.mark.parametrize("name", NAMES)
def test_the_same_seed_gives_the_same_run(name):
    a, b, c = (run(name, toy_problem(), seed=s, budget=200) for s in (3, 3, 4))
    np.testing.assert_array_equal(a.cost, b.cost)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert not np.array_equal(a.theta, c.theta)


def test_cma_es_leaves_the_global_random_state_alone():
    np.random.seed(7)  # noqa: NPY002 (the legacy global state is what is checked)
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    run("cma_es", toy_problem(), budget=100)
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # noqa: NPY002


@pytest.mark.parametrize("name", NAMES)
def test_the_budget_is_respected(name):
    problem = toy_problem()
    per_update = 10
    key = "popsize" if name == "cma_es" else "n_rollouts"
    result = run(name, problem, budget=105, **{key: per_update})
    batches = problem._cache["seen"][:-1]  # the last rollout is the final mean's evaluation
    explored = sum(len(t) - 1 for t in batches)  # row 0 of every batch is the mean
    assert result.total_rollouts == explored == 100 <= 105
    np.testing.assert_array_equal(result.rollouts, per_update * np.arange(10))
    with pytest.raises(ValueError, match="budget"):
        run(name, problem, budget=per_update - 1, **{key: per_update})


def test_pibb_weights_are_uniform_for_equal_costs_and_favour_the_cheap():
    np.testing.assert_array_equal(learners.pibb_weights(np.full(5, 3.0), 10.0), np.full(5, 0.2))
    P = learners.pibb_weights(np.array([3.0, 1.0, 2.0, 5.0]), 10.0)
    assert P.sum() == pytest.approx(1.0)
    assert np.argmax(P) == 1 and np.argmin(P) == 3
    assert P[1] / P[3] == pytest.approx(np.exp(10.0))


def test_pi2_cma_probabilities_of_equal_costs_keep_the_variances():
    problem = toy_problem(learn_goal=True)
    steps = _Steps(problem)
    eps = np.random.default_rng(0).standard_normal((6, problem.n_params))
    P = np.full((6, problem.dmp.n_steps), 1 / 6)
    sigma = PI2CMA._covariance(steps, eps, P)
    # the diagonal is eq. (14)'s time average of per-step variances, all equal here
    np.testing.assert_allclose(np.diag(sigma), np.mean(eps**2, axis=0), rtol=1e-12)
    assert np.linalg.eigvalsh(sigma).min() > -1e-12  # positive semi-definite


@pytest.mark.parametrize("learn_goal", [False, True])
def test_pi2_cma_covariance_by_mirrored_pairs_and_blocks_is_the_full_one(learn_goal):
    """The shortcuts of a diagonal exploration: mirrored pairs weighed together, only the
    diagonal blocks of each DMP dimension, and the variances of ``z`` from those blocks."""
    problem = toy_problem(learn_goal=learn_goal)
    steps = _Steps(problem)
    space = Subspace(problem, problem.exploration(NOISE, GOAL_NOISE))
    rng = np.random.default_rng(3)
    half = space.step(rng.standard_normal((4, space.dim)))
    eps = np.concatenate([half, -half])
    P = rng.dirichlet(np.ones(8), size=problem.dmp.n_steps).T  # (K, n_steps), columns sum to 1
    full = PI2CMA._covariance(steps, eps, P)
    np.testing.assert_allclose(PI2CMA._covariance(steps, eps, P, True), full, rtol=1e-12)
    blocks = PI2CMA._covariance(steps, eps, P, True, space.columns)
    assert len(blocks) == problem.dim
    for c, b in zip(space.columns, blocks, strict=True):
        np.testing.assert_allclose(b, full[np.ix_(c, c)], rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(
        space.block_variances(blocks), space.variances(full), rtol=1e-12, atol=0
    )
    assert not np.allclose(full[np.ix_(space.columns[0], space.columns[1])], 0)  # not trivial


def test_pi2_cma_control_cost_of_the_mean_is_the_problems():
    problem = toy_problem()
    theta = np.random.default_rng(1).standard_normal(problem.n_params)
    steps = _Steps(problem)
    he = np.zeros((1, problem.dim, problem.dmp.n_steps))
    per_step = PI2CMA._control(problem, steps, theta, he)
    assert per_step.sum() == pytest.approx(problem.control_cost(theta[None])[0], rel=1e-12)


@pytest.mark.parametrize("structure", ["full", "blocks", "diagonal"])
def test_the_covariance_guards_hold(structure):
    problem = toy_problem(learn_goal=True)
    space = Subspace(problem, problem.exploration(NOISE, GOAL_NOISE))
    explore = Exploration(space.dim, space.blocks, structure=structure, min_std=0.1, max_std=2.0)
    x = np.eye(space.dim)[:3]
    explore.adapt(1e6 * x.T @ x, 1.0)  # rank 3: blows up in 3 directions, collapses in the rest
    lam = np.linalg.eigvalsh(explore.cov)
    assert lam.min() == pytest.approx(0.1**2) and lam.max() == pytest.approx(2.0**2)
    # in theta: every variance between min_std^2 and max_std^2 times the initial one
    initial = np.diag(space.basis @ space.basis.T)
    var = np.diag(space.basis @ explore.cov @ space.basis.T)
    assert np.all(var >= 0.1**2 * initial * (1 - 1e-9))
    assert np.all(var <= 2.0**2 * initial * (1 + 1e-9))
    if structure != "full":
        inside = np.zeros_like(explore.cov, dtype=bool)
        for block in space.blocks if structure == "blocks" else [[i] for i in range(space.dim)]:
            inside[np.ix_(block, block)] = True
        assert np.all(explore.cov[~inside] == 0.0)
    explore.decay(1e-3)
    assert np.linalg.eigvalsh(explore.cov).min() >= 0.1**2 * (1 - 1e-9)


@pytest.mark.parametrize("name", ["pibb", "pi2_cma"])
def test_an_adapted_run_stays_within_the_bounds(name):
    result = run(name, toy_problem(), budget=300, learning_rate=1.0, min_std=0.2, max_std=1.5)
    lam = np.linalg.eigvalsh(result.extras["covariance"])
    assert lam.min() >= 0.2**2 * (1 - 1e-9) and lam.max() <= 1.5**2 * (1 + 1e-9)
    assert np.all(result.noise >= 0.2 * NOISE * (1 - 1e-9))


def test_the_subspace_is_pi2s_projected_exploration():
    problem = toy_problem(learn_goal=True)
    scales = problem.exploration(NOISE, GOAL_NOISE)
    space = Subspace(problem, scales)
    A, _ = problem.constraints()
    assert space.dim == problem.n_params - len(A)
    assert np.abs(A @ space.basis).max() < 1e-15
    P = problem.null_space_projector()
    np.testing.assert_allclose(
        space.basis @ space.basis.T, P @ np.diag(scales**2) @ P.T, atol=1e-14
    )
    z = np.random.default_rng(0).standard_normal(space.dim)
    np.testing.assert_allclose(space.coordinates(space.step(z)), z, atol=1e-12)


BAD = {
    "n_rollouts": [1, 2.5],
    "popsize": [1],
    "h": [0.0, np.inf],
    "lam": [-1.0],
    "covariance": ["grow"],
    "decay": [0.0, 1.5],
    "structure": ["sparse"],
    "learning_rate": [0.0, np.nan],
    "min_std": [0.0, 2.0],
    "max_std": [0.5, np.inf],
    "mirrored": ["yes"],
    "sigma0": [0.0],
    "diagonal": [0.5],
    "active": [1],
    "covariance_rate": [-0.1, 1.0],
}


@pytest.mark.parametrize("name", NAMES)
def test_bad_settings_are_refused_by_name(name):
    settings_cls = learners.LEARNERS[name].Settings
    fields = [f.name for f in dataclasses.fields(settings_cls) if f.name != "name"]
    for field in fields:
        for value in BAD[field]:
            with pytest.raises(ValueError, match=rf"\.{field}="):
                learners.make(name, {field: value})
    if "learning_rate" in fields and name != "cma_es":  # a low-pass filter's rate: at most 1
        with pytest.raises(ValueError, match=r"\.learning_rate="):
            learners.make(name, {"learning_rate": 1.1})
    with pytest.raises(ValueError, match="no setting"):
        learners.make(name, {"eliteness": 3})
    with pytest.raises(ValueError, match="unknown learner"):
        learners.make(name + "x")


@pytest.mark.parametrize("name", ["pibb", "pi2_cma"])
def test_mirrored_sampling_needs_pairs(name):
    with pytest.raises(ValueError, match="n_rollouts"):
        learners.make(name, {"n_rollouts": 7, "mirrored": True})


def test_run_refuses_bad_arguments():
    learner, problem = learners.make("pibb"), toy_problem(learn_goal=True)
    args = {"budget": 100, "noise": NOISE, "goal_noise": GOAL_NOISE, "rng": np.random.default_rng()}
    for key, value in (("noise", 0.0), ("goal_noise", 0.0), ("rng", "x"), ("budget", 50.5)):
        with pytest.raises(ValueError, match=key):
            learner.run(problem, **{**args, key: value})


def test_cost_at_takes_the_last_mean_within_each_checkpoint():
    problem = toy_problem(cls=Problem)
    recorder = Recorder(problem, 3)
    path = np.zeros((problem.dmp.n_steps, 3))
    for c in (30.0, 20.0, 10.0):
        recorder.update(c, path, np.zeros((4, problem.dmp.n_steps, 3)), 0.1)
    result = recorder.result(problem.theta0)  # the final mean, after 12 rollouts
    got = learners.cost_at(result, [-1, 0, 3, 4, 11, 12, 100])
    assert np.isnan(got[0])
    np.testing.assert_array_equal(got[1:5], [30.0, 30.0, 20.0, 10.0])
    assert got[5] == got[6] == result.final_cost
