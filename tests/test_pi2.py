"""PI2, eqs. (11)-(15) and Algorithm 1, piece by piece and on the classic via-point task."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill.costs import Acceleration, Cost, TerminalGoal, ViaPoint
from rcmskill.dmp import DMP
from rcmskill.pi2 import PI2, cost_to_go, probabilities, projection, time_average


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
    np.testing.assert_allclose(probabilities(np.ones((4, 3)), 10.0), 0.25)


def test_m_t_is_a_projection_onto_the_range_of_h():
    rng = np.random.default_rng(2)
    h = rng.random((5, 7))
    r_inv = rng.random(7) + 0.1
    M = projection(h, r_inv)
    np.testing.assert_allclose(M @ M, M, atol=1e-12)
    eps = rng.normal(size=7)
    Me = M @ eps
    for t in range(5):  # M_t eps keeps h_t^T eps and lies along R^-1 h_t
        assert h[t] @ Me[t] == pytest.approx(h[t] @ eps)
        np.testing.assert_allclose(np.cross(Me[t][:3], (r_inv * h[t])[:3]), 0, atol=1e-12)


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


def test_the_update_is_eqs_13_and_14_written_out():
    """PI2.delta against projections, probabilities and eq. (14) with plain loops."""
    rng = np.random.default_rng(4)
    dmp = DMP(6, n_steps=40)
    pi2 = PI2(dmp, Cost((Acceleration(1.0),)), np.zeros(2), n_rollouts=5, learn_goal=True)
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


def test_control_cost_is_half_theta_r_theta_through_m_t():
    rng = np.random.default_rng(5)
    dmp = DMP(5, n_steps=30)
    pi2 = PI2(dmp, Cost((Acceleration(0.0),)), np.zeros(2), n_rollouts=3, control_weight=2.0)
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


def test_evaluate_returns_h_t_eps_per_axis():
    rng = np.random.default_rng(6)
    dmp = DMP(5, n_steps=30)
    pi2 = PI2(dmp, Cost(()), np.zeros(2), n_rollouts=3)
    eps = rng.normal(size=(3, 2, 5))
    omega, zero = rng.normal(size=(2, 5)), np.zeros((3, 2))
    _, _, h_eps = pi2.evaluate(omega, np.zeros(2), eps, zero, np.ones(2))
    np.testing.assert_allclose(h_eps, np.einsum("tb,kdb->kdt", dmp.basis, eps), rtol=1e-12)


def test_classic_via_point_task():
    """2-D, 10 basis functions, via (0.5, 0.2) at 30% weighted 1e10, accelerations 1e3."""
    dmp = DMP(10, n_steps=1000)
    cost = Cost((ViaPoint(1e10, [0.5, 0.2], step=300), Acceleration(1e3)))
    for seed in range(3):
        pi2 = PI2(
            dmp,
            cost,
            np.zeros(2),
            n_rollouts=10,
            lam=10.0,
            noise=0.5,
            noise_decay=0.95,
            control_weight=0.0,
        )
        result = pi2.run(np.zeros((2, 10)), np.ones(2), 100, seed=seed)
        assert np.linalg.norm(result.trajectory[300] - [0.5, 0.2]) < 0.01
        assert result.cost[-1] < 0.01 * result.cost[0]


def test_goal_learning_moves_the_goal_to_the_terminal_target():
    dmp = DMP(10, n_steps=300)
    target = np.array([0.3, -0.2])
    cost = Cost((TerminalGoal(1e3, target),))
    pi2 = PI2(
        dmp,
        cost,
        np.zeros(2),
        noise=0.0,
        learn_goal=True,
        goal_noise=0.05,
        noise_decay=0.97,
        control_weight=0.0,
    )
    result = pi2.run(np.zeros((2, 10)), np.zeros(2), 150, seed=0)
    assert np.linalg.norm(result.goal - target) < 2e-3
    off = PI2(dmp, cost, np.zeros(2), noise=0.0, learn_goal=False, goal_noise=0.05)
    np.testing.assert_array_equal(off.run(np.zeros((2, 10)), np.zeros(2), 20).goal, 0.0)


def test_same_seed_same_run_and_one_batch_per_update(monkeypatch):
    dmp = DMP(10, n_steps=200)
    cost = Cost((ViaPoint(1e4, [0.5, 0.2]),))
    calls = []
    original = DMP.rollout

    def counting(self, omega, *args, **kwargs):
        calls.append(np.shape(omega))
        return original(self, omega, *args, **kwargs)

    monkeypatch.setattr(DMP, "rollout", counting)
    runs = [
        PI2(dmp, cost, np.zeros(2), n_reuse=2).run(np.zeros((2, 10)), np.ones(2), 5, seed=9)
        for _ in range(2)
    ]
    np.testing.assert_array_equal(runs[0].omega, runs[1].omega)
    np.testing.assert_array_equal(runs[0].cost, runs[1].cost)
    # per update one batch of 1 + K rollouts (the mean rides along), plus the final one
    assert calls[:5] == [(11, 2, 10)] * 5 and calls[5] == (1, 2, 10)
    other = PI2(dmp, cost, np.zeros(2)).run(np.zeros((2, 10)), np.ones(2), 5, seed=10)
    assert not np.array_equal(other.omega, runs[0].omega)


@pytest.mark.parametrize(
    ("setting", "value"),
    [
        ("noise", -0.1),
        ("n_rollouts", 1),
        ("lam", 0.0),
        ("noise_decay", 1.5),
        ("goal_noise", -1.0),
        ("n_reuse", 10),
        ("control_weight", -1.0),
    ],
)
def test_bad_settings_are_refused_by_name(setting, value):
    with pytest.raises(ValueError, match=setting):
        PI2(DMP(5, n_steps=50), Cost(()), np.zeros(2), **{setting: value})


def test_fix_start_explores_and_updates_without_moving_the_start():
    dmp = DMP(10, n_steps=300)
    cost = Cost((ViaPoint(1e6, [0.5, 0.2], step=100), Acceleration(1.0)))
    omega0 = np.random.default_rng(11).normal(size=(2, 10))
    held = PI2(dmp, cost, np.zeros(2), noise=0.2).run(omega0, np.ones(2), 30, seed=1)
    np.testing.assert_allclose(dmp.basis[0] @ held.omega.T, dmp.basis[0] @ omega0.T, atol=1e-12)
    free = PI2(dmp, cost, np.zeros(2), noise=0.2, fix_start=False).run(
        omega0, np.ones(2), 30, seed=1
    )
    assert np.abs(dmp.basis[0] @ (free.omega - omega0).T).max() > 1e-3
