"""The recorder every learner reports to, and the result it makes."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill.learning.costs import Cost, TerminalGoal
from rcmskill.learning.pi2 import PI2
from rcmskill.learning.result import LearningResult, Recorder

K, N_UPDATES = 4, 10


@pytest.fixture
def problem(make_dmp, make_problem):
    dmp = make_dmp(5, 40)
    return make_problem(
        dmp,
        Cost((TerminalGoal(10.0, np.ones(2)),)),
        x0=np.zeros(2),
        goal=np.ones(2),
        learn_goal=True,
        control_weight=1.0,
        fix_start=True,
    )


def fill(recorder, problem, costs, seed=0):
    """Report ``len(costs)`` updates of ``K`` random paths each; returns what was reported."""
    rng = np.random.default_rng(seed)
    n, dim = problem.dmp.n_steps, problem.dim
    sent = []
    for u, c in enumerate(costs):
        mean = rng.normal(size=(n, dim))
        paths = mean + rng.normal(scale=0.1 * (u + 1), size=(K, n, dim))
        recorder.update(c, mean, paths, noise=0.5**u)
        sent.append((mean.copy(), paths.copy()))
        paths[...] = np.nan  # the recorder keeps copies
        mean[...] = np.nan
    return sent


def test_rollouts_are_counted_and_the_curve_kept(problem):
    rec = Recorder(problem, N_UPDATES)
    costs = np.linspace(10.0, 1.0, N_UPDATES)
    sent = fill(rec, problem, costs)
    res = rec.result(problem.theta0)
    assert isinstance(res, LearningResult)
    np.testing.assert_array_equal(res.cost, costs)
    np.testing.assert_array_equal(res.rollouts, K * np.arange(N_UPDATES))
    assert res.total_rollouts == K * N_UPDATES
    np.testing.assert_array_equal(res.noise, 0.5 ** np.arange(N_UPDATES))
    for u, (mean, paths) in enumerate(sent):  # RMS distance of the rollouts from the mean
        d2 = np.sum((paths - mean) ** 2, axis=-1)
        assert res.spread[u] == pytest.approx(np.sqrt(d2.mean()), rel=1e-12)


def test_the_result_evaluates_the_final_parameters(problem):
    rec = Recorder(problem, 3)
    fill(rec, problem, [3.0, 2.0, 1.0])
    theta = problem.theta0 + 0.1
    res = rec.result(theta, extras={"learner": "test"})
    np.testing.assert_array_equal(res.theta, theta)
    assert res.final_cost == pytest.approx(problem.costs(theta)[0], rel=1e-15)
    np.testing.assert_array_equal(res.trajectory, problem.rollout(theta).X[0])
    omega, goal = problem.split(theta)
    np.testing.assert_array_equal(res.omega, omega)
    np.testing.assert_array_equal(res.goal, goal)
    assert res.extras == {"learner": "test"}


@pytest.mark.parametrize(
    ("snapshots", "kept"),
    [
        ((0, 3, -1), [0, 3, 9]),
        ((-3, 2, -10), [0, 2, 7]),
        ((9, -1, 4), [4, 9]),  # -1 and 9 are the same update, kept once
        ((), []),
    ],
)
def test_snapshots_are_kept_at_the_asked_updates(problem, snapshots, kept):
    rec = Recorder(problem, N_UPDATES, snapshots)
    sent = fill(rec, problem, np.ones(N_UPDATES))
    res = rec.result(problem.theta0)
    np.testing.assert_array_equal(res.snapshot_updates, kept)
    n, dim = problem.dmp.n_steps, problem.dim
    assert res.samples.shape == ((len(kept), K, n, dim) if kept else (0, 0, n, dim))
    assert res.means.shape == (len(kept), n, dim)
    for i, u in enumerate(kept):
        np.testing.assert_array_equal(res.means[i], sent[u][0])
        np.testing.assert_array_equal(res.samples[i], sent[u][1])


def test_converged_at_is_the_first_update_from_which_the_cost_stays_in_the_band(problem):
    theta = problem.theta0 + 0.05
    final = problem.costs(theta)[0]

    def converged_at(ratios, tol=0.05):
        rec = Recorder(problem, len(ratios), convergence_tol=tol)
        fill(rec, problem, final * np.asarray(ratios))
        return rec.result(theta).converged_at

    # outside the 5 % band last at update 5: converged from update 6
    assert converged_at([10, 5, 2, 1.2, 1.01, 1.3, 1.04, 1.0, 0.97, 1.02]) == 6
    assert converged_at([0.9, 1.2, 0.94, 1.0]) == 3
    # outside at the last update (before the last step): the run's length, "not yet"
    assert converged_at([0.9, 1.2, 1.0, 0.9]) == 4
    assert converged_at([1.01, 0.99, 1.0]) == 0  # inside throughout
    assert converged_at([1.2, 1.0], tol=0.25) == 0  # the band is convergence_tol wide
    assert converged_at([1.2, 1.0], tol=0.1) == 1


def test_a_pi2_run_reports_through_the_recorder(problem):
    run = PI2(n_rollouts=K, lam=10.0, noise_decay=0.9, n_reuse=0).run(
        problem,
        budget=K * 6,
        noise=0.1,
        goal_noise=0.01,
        rng=np.random.default_rng(0),
        snapshots=(0, -2),
    )
    np.testing.assert_array_equal(run.snapshot_updates, [0, 4])
    np.testing.assert_array_equal(run.means[0], problem.rollout(problem.theta0).X[0])
    np.testing.assert_array_equal(run.rollouts, K * np.arange(6))
    # the spread is that of the snapshot's rollouts about its mean
    d2 = np.sum((run.samples[1] - run.means[1]) ** 2, axis=-1)
    assert run.spread[4] == pytest.approx(np.sqrt(d2.mean()), rel=1e-12)


def test_a_recorder_needs_an_update(problem):
    with pytest.raises(ValueError, match="n_updates"):
        Recorder(problem, 0)
