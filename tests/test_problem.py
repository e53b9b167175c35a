"""A task in the parameters theta = (omega, g): rollouts, the cost J, constraints, affine paths."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill.learning import tasks
from rcmskill.learning.costs import Acceleration, Cost, TerminalGoal, ViaPoint
from rcmskill.learning.pi2 import PI2
from rcmskill.learning.problem import Problem


@pytest.fixture(scope="module", params=["goal learned", "goal fixed"])
def problem(request, cfg, skill):
    """The two tasks of sec. IV.B on the paper's skill: the original RCM (the goal learned,
    shape and goal disturbed) and the new RCM (the goal fixed)."""
    goal = np.asarray(cfg.goal)
    if request.param == "goal learned":
        p = tasks.original_problem(
            skill, start=skill.start, goal=goal, task=cfg.pi2.original, costs=cfg.pi2, rng=0
        )
        assert p.learn_goal
        return p
    p = tasks.new_problem(
        skill, rcm_new=cfg.rcm.new, start=skill.start, goal=goal, task=cfg.pi2.new, costs=cfg.pi2
    )
    assert not p.learn_goal
    return p


def random_theta(problem, n, seed):
    """``n`` parameter vectors around ``theta0``, at the exploration's scale, (n, n_params)."""
    rng = np.random.default_rng(seed)
    sd = problem.exploration(0.01, 0.003)
    return problem.theta0 + sd * rng.standard_normal((n, problem.n_params))


def test_split_and_join_round_trip(problem):
    theta = random_theta(problem, 4, 0)
    omega, goal = problem.split(theta)
    B = problem.dmp.n_basis
    assert omega.shape == (4, 3, B) and goal.shape == (4, 3)
    np.testing.assert_array_equal(omega[:, 1], theta[:, B : 2 * B])  # row-major: axis by axis
    np.testing.assert_array_equal(problem.join(omega, goal), theta)
    one_omega, one_goal = problem.split(theta[0])
    assert one_omega.shape == (3, B) and one_goal.shape == (3,)
    np.testing.assert_array_equal(problem.join(one_omega, one_goal), theta[0])
    if problem.learn_goal:
        np.testing.assert_array_equal(goal, theta[:, -3:])
        np.testing.assert_array_equal(problem.join(omega)[:, -3:], np.tile(problem.goal, (4, 1)))
    else:
        assert problem.n_params == 3 * B
        np.testing.assert_array_equal(goal, np.tile(problem.goal, (4, 1)))


def test_rollout_is_the_dmp_with_the_held_forcing_factor(problem):
    theta = random_theta(problem, 3, 1)
    omega, goal = problem.split(theta)
    r = problem.rollout(theta)
    ref = problem.dmp.rollout(omega, goal, problem.x0, scale=problem.scale)
    np.testing.assert_array_equal(r.X, ref.X)
    np.testing.assert_array_equal(r.X[:, 0], np.tile(problem.x0, (3, 1)))


def test_costs_are_the_summed_cost_plus_the_control_cost(problem):
    theta = random_theta(problem, 3, 2)
    omega, _ = problem.split(theta)
    dmp, r, a = problem.dmp, problem.control_weight, problem.scale
    assert r > 0  # the paper's control cost is on: the test below is not of a zero
    control = np.zeros(3)
    for k in range(3):
        for d in range(3):
            R = r * np.diag((dmp.centers * a[d]) ** 2)
            control[k] += dmp.n_steps * 0.5 * omega[k, d] @ R @ omega[k, d]
    np.testing.assert_allclose(problem.control_cost(theta), control, rtol=1e-12)
    rollout = problem.rollout(theta)
    expected = problem.cost(rollout).sum(axis=1) + control
    np.testing.assert_allclose(problem.costs(theta), expected, rtol=1e-12)
    np.testing.assert_allclose(problem.costs(theta, rollout), expected, rtol=1e-12)


def test_costs_are_what_pi2_reports_for_its_mean(cfg, problem):
    """J(theta) is the noise-free rollout's cost-to-go from the first step, eqs. (11)-(12)."""
    pi2 = PI2(n_rollouts=4, lam=10.0, noise_decay=1.0, n_reuse=0).bind(problem)
    omega, goal = problem.split(problem.theta0)
    step = pi2.update(omega, goal, 0.003, 3e-4, problem.scale, np.random.default_rng(3))
    np.testing.assert_allclose(step.cost_to_go[0, 0], problem.costs(problem.theta0)[0], rtol=1e-12)


@pytest.mark.parametrize("seed", [4, 5])
def test_path_affine_reproduces_the_rollout(problem, seed):
    base, jac = problem.path_affine()
    assert base.shape == (problem.dmp.n_steps, 3)
    assert jac.shape == (problem.n_params, problem.dmp.n_steps, 3)
    theta = random_theta(problem, 3, seed)
    theta[0] *= 3.0  # far from theta0 too: the map is affine, not a linearisation
    X = problem.rollout(theta).X
    np.testing.assert_allclose(base + np.tensordot(theta, jac, 1), X, rtol=0, atol=1e-12)
    # the cached map is handed out as copies
    base[...] = 0.0
    np.testing.assert_allclose(
        problem.path_affine()[0] + np.tensordot(theta[1], jac, 1), X[1], rtol=0, atol=1e-12
    )


def test_constraints_keep_the_forcing_term_at_the_start(problem):
    A, b = problem.constraints()
    assert problem.fix_start and A.shape == (3, problem.n_params)
    theta = random_theta(problem, 5, 6)
    omega, _ = problem.split(theta)
    np.testing.assert_allclose(A @ theta.T, (omega @ problem.dmp.basis[0]).T, rtol=1e-12)
    np.testing.assert_allclose(b, problem.split(problem.theta0)[0] @ problem.dmp.basis[0])
    free = dataclasses.replace(problem, fix_start=False)
    A0, b0 = free.constraints()
    assert A0.shape == (0, problem.n_params) and b0.shape == (0,)
    np.testing.assert_array_equal(free.null_space_projector(), np.eye(problem.n_params))


@pytest.mark.parametrize("metric", ["exploration", "identity"])
def test_null_space_projector_keeps_the_constraints(problem, metric):
    A, _ = problem.constraints()
    n = problem.n_params
    W = None if metric == "exploration" else np.ones(n)
    P = problem.null_space_projector(W)
    eps = np.random.default_rng(7).standard_normal((n, 6))
    scale = np.abs(A @ eps).max()
    assert scale > 1e-3  # the draws do break the constraints before the projection
    np.testing.assert_allclose(A @ P @ eps, 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(P @ P, P, atol=1e-10)
    kept = P @ eps
    np.testing.assert_allclose(P @ kept, kept, atol=1e-10 * np.abs(kept).max())
    if metric == "identity":
        np.testing.assert_allclose(P, P.T, atol=1e-12)  # orthogonal in the plain metric


def test_pi2_explores_in_the_null_space_with_the_problems_projector(problem):
    pi2 = PI2(n_rollouts=5, lam=10.0, noise_decay=1.0, n_reuse=0).bind(problem)
    eps, eps_goal = pi2.sample(0.01, 0.003, problem.scale, np.random.default_rng(8))
    A, _ = problem.constraints()
    np.testing.assert_allclose(A @ problem.join(eps, eps_goal).T, 0.0, atol=1e-15)
    # PI2 holds the start by the projection of the problem's default metric
    x = random_theta(problem, 4, 9) - problem.theta0
    omega, goal = problem.split(x)
    held = problem.join(pi2._hold_start(omega), goal)
    P = problem.null_space_projector()
    np.testing.assert_allclose(held, x @ P.T, rtol=0, atol=1e-12 * np.abs(x).max())


def test_exploration_scales(problem):
    sd = problem.exploration(0.02, 0.001)
    omega_sd, goal_sd = problem.split(sd)
    expected = 0.02 / (np.abs(problem.scale)[:, None] * problem.dmp.centers[None, :])
    np.testing.assert_allclose(omega_sd, expected)
    if problem.learn_goal:
        np.testing.assert_array_equal(goal_sd, 0.001)


def test_a_problem_checks_its_parameters(make_dmp, make_problem):
    dmp = make_dmp(4, 50)
    cost = Cost((TerminalGoal(1.0, np.ones(2)), Acceleration(1.0, sample_time=1.0)))
    kw = {"x0": np.zeros(2), "goal": np.ones(2), "fix_start": True}
    with pytest.raises(ValueError, match=r"theta0 has shape \(7,\), expected \(8,\)"):
        make_problem(dmp, cost, theta0=np.zeros(7), learn_goal=False, control_weight=0.0, **kw)
    with pytest.raises(ValueError, match=r"expected \(10,\) .* and a goal"):
        make_problem(dmp, cost, theta0=np.zeros(8), learn_goal=True, control_weight=0.0, **kw)
    with pytest.raises(ValueError, match="control_weight"):
        make_problem(dmp, cost, learn_goal=False, control_weight=-1.0, **kw)
    p = make_problem(
        dmp, Cost((ViaPoint(1.0, [0.5, 0.5]),)), learn_goal=True, control_weight=0.0, **kw
    )
    assert isinstance(p, Problem) and p.n_params == 10 and p.dim == 2
