"""PI2, eqs. (11)-(15) and Algorithm 1, piece by piece and on the classic via-point task."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill.core.dmp import DMP
from rcmskill.core.geometry import norm
from rcmskill.learning.costs import Acceleration, Cost, TerminalGoal, ViaPoint
from rcmskill.learning.pi2 import (
    PI2,
    cost_to_go,
    probabilities,
    projection,
    shape_noise,
    time_average,
)

VIA = np.array([0.5, 0.2])


def learner(n_rollouts=10, lam=10.0, noise_decay=0.99, n_reuse=0, uniform=False) -> PI2:
    return PI2(
        n_rollouts=n_rollouts, lam=lam, noise_decay=noise_decay, n_reuse=n_reuse, uniform=uniform
    )


@pytest.fixture(scope="module")
def via_task(make_dmp, make_problem):
    """The classic task: 2-D, 10 basis functions, via (0.5, 0.2) at 30% weighted 1e10,
    accelerations (per sample^2) 1e3, from the origin to (1, 1), no control cost."""
    dmp = make_dmp(10, 1000)
    cost = Cost((ViaPoint(1e10, VIA, step=300), Acceleration(1e3, sample_time=1.0)))
    return make_problem(
        dmp,
        cost,
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=False,
        control_weight=0.0,
        fix_start=True,
    )


def test_cost_to_go_sums_the_future():
    r = np.random.default_rng(0).random((3, 6))
    S = cost_to_go(r)
    for i in range(6):
        np.testing.assert_allclose(S[:, i], r[:, i:].sum(axis=1))


def test_probabilities_sum_to_one_and_weight_the_cheapest_most():
    S = np.random.default_rng(1).random((8, 20))
    P = probabilities(S, 10.0)
    np.testing.assert_allclose(P.sum(axis=0), 1.0)
    assert np.all(np.argmax(P, axis=0) == np.argmin(S, axis=0))
    assert np.all(np.argmin(P, axis=0) == np.argmax(S, axis=0))
    # the normalised exponent: the cheapest is e^lambda times the dearest
    np.testing.assert_allclose(P.max(axis=0) / P.min(axis=0), np.exp(10.0))
    # eq. (13) at one step, written out
    s = S[:, 7]
    e = np.exp(-10.0 * (s - s.min()) / (s.max() - s.min()))
    np.testing.assert_allclose(P[:, 7], e / e.sum())
    np.testing.assert_allclose(probabilities(np.ones((4, 3)), 10.0), 0.25)


def test_m_t_is_a_projection_onto_the_range_of_r_inv_h():
    rng = np.random.default_rng(2)
    h = rng.random((5, 7))
    r_inv = rng.random(7) + 0.1
    M = projection(h, r_inv)
    np.testing.assert_allclose(M @ M, M, atol=1e-12)
    eps = rng.normal(size=7)
    Me = M @ eps
    for t in range(5):  # M_t eps keeps h_t^T eps and lies along R^-1 h_t
        assert h[t] @ Me[t] == pytest.approx(h[t] @ eps)
        rh = r_inv * h[t]
        np.testing.assert_allclose(Me[t], (h[t] @ eps) / (h[t] @ rh) * rh, atol=1e-12)


def test_time_average_is_eq_14():
    rng = np.random.default_rng(3)
    n, dim, b = 12, 2, 4
    delta, w = rng.normal(size=(n, dim, b)), rng.random((n, b))
    expected = np.zeros((dim, b))
    for j in range(b):
        num = sum((n - i) * w[i, j] * delta[i, :, j] for i in range(n))
        den = sum((n - i) * w[i, j] for i in range(n))
        expected[:, j] = num / den
    np.testing.assert_allclose(time_average(delta, w), expected)


def test_shape_noise_has_sigma_over_c_j_a_d(make_dmp):
    dmp = make_dmp(6, 200)
    a = np.array([0.5, 2.0])
    eps = shape_noise(dmp, a, 0.1, np.random.default_rng(4), 20000)
    expected = 0.1 / (np.abs(a)[:, None] * dmp.centers[None, :])
    np.testing.assert_allclose(eps.std(axis=0), expected, rtol=0.03)
    np.testing.assert_allclose(eps.mean(axis=0) / expected, 0.0, atol=0.03)


def test_the_update_is_eqs_13_and_14_written_out(make_dmp, make_problem):
    """PI2.delta against projections, probabilities and eq. (14) with plain loops."""
    rng = np.random.default_rng(4)
    dmp = make_dmp(6, 40)
    problem = make_problem(
        dmp,
        Cost((Acceleration(1.0, sample_time=1.0),)),
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=True,
        control_weight=1.0,
        fix_start=True,
    )
    pi2 = learner(n_rollouts=5).bind(problem)
    eps = rng.normal(size=(5, 2, 6))
    eps_goal = rng.normal(size=(5, 2))
    P = probabilities(rng.random((5, 40)), 10.0)
    h_eps = np.einsum("tb,kdb->kdt", dmp.basis, eps)
    d_omega, d_goal = pi2.delta(h_eps, eps_goal, P)
    M = projection(dmp.basis, dmp.centers**-2.0)
    per_step = np.zeros((40, 2, 6))
    for t in range(40):
        for k in range(5):
            per_step[t] += P[k, t] * (M[t] @ eps[k].T).T
    np.testing.assert_allclose(d_omega, time_average(per_step, dmp.activations()), atol=1e-10)
    np.testing.assert_allclose(d_goal, P[:, 0] @ eps_goal)


def test_control_cost_is_half_theta_r_theta_through_m_t(make_dmp, make_problem):
    rng = np.random.default_rng(5)
    dmp = make_dmp(5, 30)
    problem = make_problem(
        dmp,
        Cost((Acceleration(0.0, sample_time=1.0),)),
        x0=np.zeros(2),
        goal=np.zeros(2),
        learn_goal=False,
        control_weight=2.0,
        fix_start=True,
    )
    pi2 = learner(n_rollouts=3).bind(problem)
    omega, eps, a = rng.normal(size=(2, 5)), rng.normal(size=(3, 2, 5)), np.array([0.5, 2.0])
    _, r, _ = pi2.evaluate(omega, np.zeros(2), eps, np.zeros((3, 2)), a)
    M = projection(dmp.basis, dmp.centers**-2.0)
    for k in range(3):
        for t in (0, 17, 29):
            total = 0.0
            for d in range(2):
                theta = omega[d] + M[t] @ eps[k, d]
                R = 2.0 * np.diag((dmp.centers * a[d]) ** 2)
                total += 0.5 * theta @ R @ theta
            assert r[k, t] == pytest.approx(total)


def test_evaluate_returns_h_t_eps_per_axis_and_the_task_cost(make_dmp, make_problem):
    rng = np.random.default_rng(6)
    dmp = make_dmp(5, 30)
    cost = Cost((TerminalGoal(3.0, np.ones(2)), Acceleration(2.0, sample_time=1.0)))
    problem = make_problem(
        dmp,
        cost,
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=False,
        control_weight=0.0,
        fix_start=True,
    )
    pi2 = learner(n_rollouts=3).bind(problem)
    eps = rng.normal(size=(3, 2, 5))
    omega, eps_goal = rng.normal(size=(2, 5)), rng.normal(size=(3, 2))
    rollout, r, h_eps = pi2.evaluate(omega, np.ones(2), eps, eps_goal, np.ones(2))
    np.testing.assert_allclose(h_eps, np.einsum("tb,kdb->kdt", dmp.basis, eps), rtol=1e-12)
    expected = dmp.rollout(omega + eps, np.ones(2) + eps_goal, np.zeros(2), scale=np.ones(2))
    np.testing.assert_array_equal(rollout.X, expected.X)
    np.testing.assert_allclose(r, cost(expected), rtol=1e-12)


def test_uniform_weights_average_the_exploration(make_dmp, make_problem):
    """The control run's update: every rollout weighed 1/K whatever it costs."""
    dmp = make_dmp(8, 100)
    cost = Cost((ViaPoint(1e6, VIA, step=30),))
    problem = make_problem(
        dmp,
        cost,
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=True,
        control_weight=0.0,
        fix_start=False,
    )
    omega, goal = problem.split(problem.theta0)
    a = problem.scale
    both = []
    for uniform in (False, True):
        pi2 = learner(n_rollouts=6, uniform=uniform).bind(problem)
        step = pi2.update(omega, goal, 0.1, 0.01, a, np.random.default_rng(7))
        eps, eps_goal = pi2.sample(0.1, 0.01, a, np.random.default_rng(7))
        both.append(step)
    weighted, uniform = both
    np.testing.assert_array_equal(uniform.probabilities, 1.0 / 6)
    h_eps = np.einsum("tb,kdb->kdt", dmp.basis, eps)
    d_omega, d_goal = pi2.delta(h_eps, eps_goal, np.full((6, 100), 1.0 / 6))
    np.testing.assert_allclose(uniform.omega, omega + d_omega, atol=1e-15)
    np.testing.assert_allclose(uniform.goal, goal + eps_goal.mean(axis=0), atol=1e-15)
    # the same rollouts, weighed by eq. (13), move elsewhere
    np.testing.assert_array_equal(weighted.rollout.X, uniform.rollout.X)
    assert not np.allclose(weighted.omega, uniform.omega)


def test_reused_rollouts_are_the_best_of_the_previous_update(make_dmp, make_problem):
    dmp = make_dmp(8, 100)
    cost = Cost((ViaPoint(1e6, VIA, step=30),))
    problem = make_problem(
        dmp,
        cost,
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=True,
        control_weight=0.0,
        fix_start=True,
    )
    pi2 = learner(n_rollouts=6, n_reuse=2).bind(problem)
    omega, goal = problem.split(problem.theta0)
    rng = np.random.default_rng(8)
    first = pi2.update(omega, goal, 0.1, 0.01, problem.scale, rng)
    best = np.argsort(first.cost_to_go[1:, 0])[:2]  # row 0 is the noise-free mean
    kept_omega, kept_goal = first.reuse
    X = dmp.rollout(kept_omega, kept_goal, problem.x0, scale=problem.scale).X
    np.testing.assert_allclose(X, first.rollout.X[1 + best], atol=1e-12)
    second = pi2.update(first.omega, first.goal, 0.1, 0.01, problem.scale, rng, first.reuse)
    np.testing.assert_allclose(second.rollout.X[1:3], X, atol=1e-12)
    assert not np.allclose(second.rollout.X[3:], first.rollout.X[3:])


def test_classic_via_point_task(via_task):
    for seed in range(3):
        run = learner(noise_decay=0.95).run(
            via_task, budget=1000, noise=0.5, goal_noise=0.0, rng=np.random.default_rng(seed)
        )
        assert np.linalg.norm(run.trajectory[300] - VIA) < 0.01
        assert run.cost[-1] < 0.01 * run.cost[0]
        # the control run, the same schedule and draws weighed uniformly, does not learn (and
        # runs unguarded: its mean wanders, which the guard would keep rolling back)
        control = learner(noise_decay=0.95, uniform=True).run(
            via_task,
            budget=1000,
            noise=0.5,
            goal_noise=0.0,
            rng=np.random.default_rng(seed),
            guard=False,
        )
        np.testing.assert_allclose(control.spread, run.spread, rtol=1e-9)
        assert np.linalg.norm(control.trajectory[300] - VIA) > 0.1
        assert control.final_cost > 100 * run.final_cost


def test_the_run_follows_its_exploration_schedule_and_budget(via_task):
    run = learner(n_rollouts=10, noise_decay=0.9).run(
        via_task, budget=205, noise=0.5, goal_noise=0.0, rng=np.random.default_rng(0)
    )
    n = 205 // 10
    assert len(run.cost) == n and run.total_rollouts == 10 * n
    np.testing.assert_array_equal(run.rollouts, 10 * np.arange(n))
    np.testing.assert_allclose(run.noise, 0.5 * 0.9 ** np.arange(n))
    # the curve is J of the mean before each update, the end J of the final mean
    np.testing.assert_allclose(run.cost[0], via_task.costs(via_task.theta0)[0], rtol=1e-12)
    np.testing.assert_allclose(run.final_cost, via_task.costs(run.theta)[0], rtol=1e-12)
    np.testing.assert_allclose(run.trajectory, via_task.rollout(run.theta).X[0], atol=1e-15)
    np.testing.assert_array_equal(run.omega.ravel(), run.theta)


def test_goal_learning_moves_the_goal_to_the_terminal_target(make_dmp, make_problem):
    dmp = make_dmp(10, 300)
    target = np.array([0.3, -0.2])
    cost = Cost((TerminalGoal(1e3, target),))

    def task(learn_goal):
        return make_problem(
            dmp,
            cost,
            x0=np.zeros(2),
            goal=np.zeros(2),
            learn_goal=learn_goal,
            control_weight=0.0,
            fix_start=True,
        )

    pi2 = learner(noise_decay=0.97)
    run = pi2.run(task(True), budget=1500, noise=0.0, goal_noise=0.05, rng=np.random.default_rng(0))
    assert np.linalg.norm(run.goal - target) < 2e-3
    np.testing.assert_allclose(run.theta[-2:], run.goal)
    np.testing.assert_allclose(run.trajectory[-1], run.goal, atol=1e-3)
    # a task that does not learn its goal ignores the goal's exploration
    off = [
        pi2.run(task(False), budget=200, noise=0.1, goal_noise=g, rng=np.random.default_rng(1))
        for g in (0.0, 0.05)
    ]
    np.testing.assert_array_equal(off[0].theta, off[1].theta)
    np.testing.assert_array_equal(off[1].goal, 0.0)
    assert off[1].theta.shape == (20,)


def test_same_seed_same_run_and_one_batch_per_update(monkeypatch, make_dmp, make_problem):
    dmp = make_dmp(10, 200)
    cost = Cost((ViaPoint(1e4, VIA),))
    problem = make_problem(
        dmp,
        cost,
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=False,
        control_weight=1.0,
        fix_start=True,
    )
    calls = []
    original = DMP.rollout

    def counting(self, omega, *args, **kwargs):
        calls.append(np.shape(omega))
        return original(self, omega, *args, **kwargs)

    monkeypatch.setattr(DMP, "rollout", counting)
    pi2 = learner(n_reuse=2)
    kw = {"budget": 50, "noise": 0.01, "goal_noise": 0.0}
    runs = [pi2.run(problem, rng=np.random.default_rng(9), **kw) for _ in range(2)]
    np.testing.assert_array_equal(runs[0].omega, runs[1].omega)
    np.testing.assert_array_equal(runs[0].cost, runs[1].cost)
    # per update one batch of 1 + K rollouts (the mean rides along), plus the final one
    assert calls[:6] == [(11, 2, 10)] * 5 + [(1, 2, 10)]
    other = pi2.run(problem, rng=np.random.default_rng(10), **kw)
    assert not np.array_equal(other.omega, runs[0].omega)


@pytest.mark.parametrize(
    ("setting", "value"),
    [
        ("n_rollouts", 1),
        ("lam", 0.0),
        ("lam", np.inf),
        ("noise_decay", 1.5),
        ("noise_decay", 0.0),
        ("n_reuse", 10),
        ("n_reuse", -1),
    ],
)
def test_bad_settings_are_refused_by_name(cfg, setting, value):
    with pytest.raises(ValueError, match=rf"PI2[. ].*{setting}="):
        PI2(cfg.pi2.original, **{setting: value})


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"noise": -0.1}, "noise"),
        ({"goal_noise": -1.0}, "goal_noise"),
        ({"noise": np.nan}, "noise"),
        ({"budget": 9}, "budget=9"),
    ],
)
def test_bad_run_arguments_are_refused_by_name(via_task, kwargs, name):
    args = {"budget": 20, "noise": 0.1, "goal_noise": 0.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        learner().run(via_task, rng=np.random.default_rng(0), **args)


def test_fix_start_explores_and_updates_without_moving_the_start(make_dmp, make_problem):
    dmp = make_dmp(10, 300)
    cost = Cost((ViaPoint(1e6, VIA, step=100), Acceleration(1.0, sample_time=1.0)))
    omega0 = np.random.default_rng(11).normal(size=(2, 10))

    def run(fix_start):
        problem = make_problem(
            dmp,
            cost,
            x0=np.zeros(2),
            goal=np.ones(2),
            theta0=omega0.ravel(),
            learn_goal=False,
            control_weight=1.0,
            fix_start=fix_start,
        )
        return learner().run(
            problem,
            budget=300,
            noise=0.2,
            goal_noise=0.0,
            rng=np.random.default_rng(1),
            snapshots=(0, -1),
        )

    held, free = run(True), run(False)
    np.testing.assert_allclose(dmp.basis[0] @ held.omega.T, dmp.basis[0] @ omega0.T, atol=1e-12)
    assert np.abs(dmp.basis[0] @ (free.omega - omega0).T).max() > 1e-3
    # every exploration rollout too keeps F_0: X_2 = X_0 + A_0 is the mean's
    for samples, mean in zip(held.samples, held.means, strict=True):
        np.testing.assert_allclose(
            samples[:, 2], np.broadcast_to(mean[2], samples[:, 2].shape), atol=1e-12
        )
    assert np.abs(free.samples[-1][:, 2] - free.means[-1][2]).max() > 1e-4
    assert norm(held.trajectory[100] - VIA) < norm(held.means[0][100] - VIA)
