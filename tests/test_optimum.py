"""The optimum of a task's cost: against an independent formulation, its own cost and its
constraints, on a small DMP (the paper-sized solve is a benchmark, not a test)."""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import pytest
from scipy.optimize import minimize

from rcmskill.core.dmp import DMP
from rcmskill.learning import optimum
from rcmskill.learning.costs import (
    Acceleration,
    Cost,
    LineDistance,
    PathDistance,
    PointDistance,
    TerminalGoal,
    ViaPoint,
)
from rcmskill.learning.problem import Problem

X0 = np.array([0.0, 0.0, 0.1])
GOAL = np.array([0.0, 0.0, 0.0])
PORT = np.array([0.01, 0.005, 0.05])  # off the start-goal line: the path must bend to it


def small_dmp() -> DMP:
    return DMP(
        6, 50, alpha_s=0.16, k_p=0.2, k_v=None, dt=1.0, width=2.0, scaling="none", scale_floor=0.01
    )


def new_rcm_like(control_weight: float = 0.3, seed: int = 1, port=PORT) -> Problem:
    """The new-RCM task in small: a broken line through the port, a via point, a goal."""
    dmp = small_dmp()
    cost = Cost(
        (
            LineDistance(1.0, X0, GOAL, port),
            Acceleration(10.0, sample_time=1.0),
            TerminalGoal(100.0, GOAL),
            ViaPoint(100.0, port),
        )
    )
    theta0 = 0.01 * np.random.default_rng(seed).standard_normal(18)
    return Problem(
        "small_new",
        dmp,
        cost,
        X0,
        GOAL,
        dmp.scale(X0, GOAL),
        theta0,
        learn_goal=False,
        control_weight=control_weight,
        fix_start=True,
        rcm=port,
    )


def original_rcm_like(seed: int = 2) -> Problem:
    """The original-RCM task in small: the start-goal line, the goal learned too."""
    dmp = small_dmp()
    cost = Cost(
        (
            LineDistance(1.0, X0, GOAL),
            Acceleration(10.0, sample_time=1.0),
            TerminalGoal(100.0, GOAL),
        )
    )
    rng = np.random.default_rng(seed)
    theta0 = np.concatenate([0.01 * rng.standard_normal(18), GOAL + 0.005 * rng.standard_normal(3)])
    return Problem(
        "small_original",
        dmp,
        cost,
        X0,
        GOAL,
        dmp.scale(X0, GOAL),
        theta0,
        learn_goal=True,
        control_weight=0.3,
        fix_start=True,
    )


def independent_minimum(problem: Problem, steps) -> dict:
    """``min_theta C_t(theta)`` at each passage step ``t``, written independently of
    :mod:`rcmskill.optimum`: ``theta`` itself is the variable, the path comes from
    :meth:`Problem.path_affine`, the via point is picked by a one-hot weight and the two
    segments are separate cones weighted by the split."""
    terms = {type(t).__name__: t for t in problem.cost.terms}
    line, acc, terminal = terms["LineDistance"], terms["Acceleration"], terms["TerminalGoal"]
    via = terms.get("ViaPoint")
    base, jac = problem.path_affine()
    n, N, dim = jac.shape
    ones = np.vstack([np.zeros(n), np.eye(n)])
    A_roll = problem.rollout(ones).A
    theta = cp.Variable(n)
    X = cp.reshape(jac.reshape(n, -1).T @ theta + base.ravel(), (N, dim), order="C")
    Xdd = cp.reshape(
        (A_roll[1:] - A_roll[0]).reshape(n, -1).T @ theta + A_roll[0].ravel(), (N, dim), order="C"
    )

    def segment(a, b):
        lam = cp.Variable(N)
        span = cp.reshape(lam, (N, 1), order="C") @ (b - a)[None, :]
        return cp.norm(X - np.tile(a, (N, 1)) - span, 2, axis=1), [lam >= 0, lam <= 1]

    Acon, bcon = problem.constraints()
    cons = [Acon @ theta == bcon]
    q = 2.0 * problem.control_cost(np.eye(n))
    obj = acc.weight / acc.sample_time**2 * cp.sum(cp.norm(Xdd, 2, axis=1))
    obj += terminal.weight * cp.norm(X[N - 1] - terminal.goal, 2)
    obj += 0.5 * cp.sum(cp.multiply(q, cp.square(theta)))
    first, second = cp.Parameter(N, nonneg=True), cp.Parameter(N, nonneg=True)
    onehot = cp.Parameter(N, nonneg=True)
    if line.through is None:
        d, c = segment(line.start, line.end)
        obj += line.weight * cp.sum(d)
        cons += c
    else:
        d1, c1 = segment(line.start, line.through)
        d2, c2 = segment(line.through, line.end)
        obj += line.weight * (cp.sum(cp.multiply(first, d1)) + cp.sum(cp.multiply(second, d2)))
        cons += c1 + c2
    if via is not None:
        obj += via.weight * cp.norm(X.T @ onehot - via.point, 2)
    prob = cp.Problem(cp.Minimize(obj), cons)
    out = {}
    for t in steps:
        first.value = (np.arange(N) <= (N if t is None else t)).astype(float)
        second.value = 1.0 - first.value
        onehot.value = np.eye(N)[0 if t is None else t]
        prob.solve(solver=cp.CLARABEL)
        out[t] = prob.value
    return out


@pytest.mark.parametrize("window", ["module", "narrow"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_clarabel_program_has_the_cvxpy_formulations_optimum(seed, window, monkeypatch):
    """The fast program (rotated frame, lines without lambda, data updated in place) against
    the formulation it replaced, on each task in small: at every passage step either search
    ends at, the same cost to 1e-6 relative. (The two searches over ``t*`` may end in
    different local minima of the wavy scan of a 50-step task; at the paper's size they
    agree, which the benchmark checks.) A narrow lambda window makes most steps lines, so
    that steps projecting outside their segment must be found and given lambda."""
    from rcmskill.learning import _optimum_cvxpy

    if window == "narrow":
        monkeypatch.setattr(optimum, "KEEP_LAMBDA", 1)
        monkeypatch.setattr(optimum, "WINDOW_SLACK", 1)

    rng = np.random.default_rng(100 + seed)
    port = PORT + 0.004 * rng.standard_normal(3)
    problem = original_rcm_like(seed=seed)
    fast, reference = optimum.solve(problem), _optimum_cvxpy.solve(problem)
    assert fast.cost == pytest.approx(reference.cost, rel=1e-6)
    assert fast.solver["rotated"]  # the fast paths were taken, not the base frame
    np.testing.assert_allclose(fast.path, reference.path, rtol=0, atol=1e-6)
    problem = new_rcm_like(seed=seed, port=port)
    ends = {optimum.solve(problem).passage_step, _optimum_cvxpy.solve(problem).passage_step}
    for t in ends:
        fast = optimum.solve(problem, passage_step=t)
        reference = _optimum_cvxpy.solve(problem, passage_step=t)
        assert fast.cost == pytest.approx(reference.cost, rel=1e-6)
        assert fast.convex_cost == pytest.approx(reference.convex_cost, rel=1e-6)
        assert fast.solver["rotated"]
        np.testing.assert_allclose(fast.path, reference.path, rtol=0, atol=1e-6)
        lam = fast.solver["lambda_steps"]
        if window == "narrow":  # lines at most steps, and lambda added where they were wrong
            assert lam[0] < problem.dmp.n_steps / 4 and lam.max() > lam[0]


@pytest.fixture(scope="module")
def split_optimum():
    """The scan with the split at t* only (no re-assignment): the convex model as written."""
    return optimum.solve(new_rcm_like(), max_reassign=0)


@pytest.fixture(scope="module")
def new_optimum():
    return optimum.solve(new_rcm_like())


def test_the_scan_finds_the_best_passage_step_of_a_brute_force(split_optimum):
    problem = new_rcm_like()
    brute = independent_minimum(problem, range(problem.dmp.n_steps))
    t_best = min(brute, key=brute.get)
    assert split_optimum.passage_step == t_best
    assert split_optimum.convex_cost == pytest.approx(brute[t_best], rel=1e-7)
    # every t* the scan solved has the value of the independent formulation
    for t, c in zip(split_optimum.scan_steps, split_optimum.scan_costs, strict=True):
        assert c == pytest.approx(brute[int(t)], rel=1e-6)
    # and the scan solved far fewer than all of them
    assert split_optimum.n_solves < problem.dmp.n_steps / 3


@pytest.mark.parametrize("which", ["split_optimum", "new_optimum"])
def test_the_refinement_ends_with_both_neighbours_solved_and_no_cheaper(which, request):
    opt = request.getfixturevalue(which)
    t = opt.passage_step
    scan = dict(zip(opt.scan_steps.tolist(), opt.scan_costs, strict=True))
    assert t - 1 in scan and t + 1 in scan
    assert scan[t - 1] >= scan[t] and scan[t + 1] >= scan[t]
    assert scan[t] == min(scan.values()) == opt.convex_cost


def test_the_reported_optimum_is_the_project_cost_at_the_returned_parameters(new_optimum):
    problem = new_rcm_like()
    opt = new_optimum
    assert opt.cost == problem.costs(opt.theta)[0]
    np.testing.assert_array_equal(opt.path, problem.rollout(opt.theta).X[0])
    assert opt.includes_control and opt.control_cost == problem.control_cost(opt.theta)[0] > 0
    assert sum(opt.breakdown.values()) == pytest.approx(opt.cost, rel=1e-12)
    # the convex objective bounds J from above and, after the re-assignment, meets it: the
    # path passes the port at the sample t*, every step is measured to its nearer segment
    assert opt.cost <= opt.convex_cost * (1 + 1e-12)
    assert opt.convex_cost == pytest.approx(opt.cost, rel=1e-9)
    assert np.linalg.norm(opt.path[opt.passage_step] - PORT) < 1e-9


def test_the_split_alone_overcharges_and_the_reassignment_lowers_J(split_optimum, new_optimum):
    # on this bend steps near the port are nearer the other segment than the split says:
    # C at the split is above J there, and measuring them to the nearer one lowers J
    assert split_optimum.gap > 1e-3 * split_optimum.cost
    assert new_optimum.reassigned > 0
    assert new_optimum.cost < split_optimum.cost * (1 - 5e-4)


def test_the_control_cost_is_optimised_not_only_reported(split_optimum):
    # the optimum of the same task without the control cost costs more on this task's J
    without = optimum.solve(new_rcm_like(control_weight=0.0), max_reassign=0)
    assert split_optimum.control_cost > 0.01 * split_optimum.cost
    assert new_rcm_like().costs(without.theta)[0] > split_optimum.cost * (1 + 1e-5)


def test_the_constraints_hold_at_the_optimum(new_optimum):
    problem = new_rcm_like()
    A, b = problem.constraints()
    np.testing.assert_allclose(A @ new_optimum.theta, b, rtol=0, atol=1e-12)
    assert new_optimum.constraint_residual < 1e-12
    np.testing.assert_allclose(new_optimum.path[0], X0, atol=1e-15)


def test_no_feasible_perturbation_and_not_the_start_costs_less(new_optimum):
    problem = new_rcm_like()
    opt = new_optimum
    assert opt.cost < 0.5 * problem.costs(problem.theta0)[0]
    rng = np.random.default_rng(3)
    P = problem.null_space_projector()
    scales = problem.exploration(1.0)
    for size in (1e-6, 1e-4, 1e-2):
        eps = (P @ (size * scales[:, None] * rng.standard_normal((problem.n_params, 20)))).T
        assert np.all(problem.costs(opt.theta + eps) > opt.cost)


def test_a_local_search_on_the_project_cost_finds_nothing_lower(new_optimum):
    # Powell on J itself, in the null space of the constraints, from a nearby start
    problem = new_rcm_like()
    opt = new_optimum
    A, _ = problem.constraints()
    basis = np.linalg.svd(A)[2][len(A) :].T * problem.exploration(1.0)[:, None]
    z0 = np.random.default_rng(4).normal(scale=1e-3, size=basis.shape[1])
    res = minimize(
        lambda z: problem.costs(opt.theta + basis @ z)[0],
        z0,
        method="Powell",
        options={"maxfev": 400, "xtol": 1e-10, "ftol": 1e-14},
    )
    assert res.fun >= opt.cost * (1 - 1e-8)


def test_a_cost_without_a_via_point_is_one_convex_problem():
    problem = original_rcm_like()
    opt = optimum.solve(problem)
    assert opt.passage_step is None and opt.n_solves == 1
    assert opt.cost == pytest.approx(independent_minimum(problem, [None])[None], rel=1e-7)
    assert opt.gap == pytest.approx(0.0, abs=1e-12 * opt.cost)  # the convex model is J
    assert opt.cost < problem.costs(problem.theta0)[0]
    A, b = problem.constraints()
    np.testing.assert_allclose(A @ opt.theta, b, rtol=0, atol=1e-12)
    # the goal is learned: the optimum's goal brings the path's end to the task's goal
    assert np.linalg.norm(opt.path[-1] - GOAL) < 1e-8


def test_the_convex_terms_at_every_step_and_a_fixed_via_point_are_exact():
    dmp = small_dmp()
    reference = np.linspace(X0, GOAL, dmp.n_steps) + [0.002, 0.0, 0.0]
    cost = Cost(
        (
            PointDistance(0.1, PORT),
            PathDistance(1.0, reference),
            ViaPoint(10.0, PORT, step=40),
            Acceleration(10.0, sample_time=1.0),
        )
    )
    problem = Problem(
        "convex", dmp, cost, X0, GOAL, dmp.scale(X0, GOAL), np.zeros(18),
        learn_goal=False, control_weight=1e-3, fix_start=True,
    )  # fmt: skip
    opt = optimum.solve(problem)
    assert opt.passage_step is None and opt.n_solves == 1
    assert opt.convex_cost == pytest.approx(opt.cost, rel=1e-12)
    rng = np.random.default_rng(5)
    eps = (problem.null_space_projector() @ (1e-3 * rng.standard_normal((18, 10)))).T
    assert np.all(problem.costs(opt.theta + eps) > opt.cost)


def test_a_fixed_passage_step_is_solved_alone(split_optimum):
    problem = new_rcm_like()
    t = split_optimum.passage_step
    opt = optimum.solve(problem, passage_step=t + 5, max_reassign=0)
    assert opt.passage_step == t + 5 and opt.n_solves == 1
    assert opt.convex_cost > split_optimum.convex_cost


@dataclass(frozen=True)
class Unknown:
    weight: float = 1.0

    def __call__(self, r):
        return np.zeros(r.X.shape[:2])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"cost": Cost((TerminalGoal(1.0, GOAL), Unknown()))}, "Unknown"),
        ({"cost": Cost((ViaPoint(1.0, PORT), ViaPoint(1.0, GOAL)))}, "2 ViaPoint"),
        ({"passage_step": 50}, "passage_step"),
        ({"n_coarse": 0}, "n_coarse"),
        ({"max_reassign": -1}, "max_reassign"),
    ],
)
def test_bad_input_is_refused_by_name(change, message):
    problem = new_rcm_like()
    if "cost" in change:
        problem = Problem(
            "bad", problem.dmp, change["cost"], X0, GOAL, problem.scale, problem.theta0,
            learn_goal=False, control_weight=1e-3, fix_start=True,
        )  # fmt: skip
    kwargs = {k: v for k, v in change.items() if k != "cost"}
    with pytest.raises(ValueError, match=message):
        optimum.solve(problem, **kwargs)
    with pytest.raises(ValueError, match="passage_step"):
        optimum.solve(original_rcm_like(), passage_step=10)


@pytest.mark.parametrize("seed", range(30))
def test_the_search_stops_at_a_local_minimum_with_both_neighbours_evaluated(seed):
    rng = np.random.default_rng(seed)
    lo, hi = 0, int(rng.integers(5, 400))
    kind = ("walk", "convex", "kinked")[seed % 3]
    t0 = rng.uniform(lo, hi)
    if kind == "walk":  # anything: the search still ends at a local minimum
        values = rng.standard_normal(hi + 1).cumsum()
    elif kind == "convex":  # a smooth bowl anywhere, even at an end: parabolic jumps
        values = np.abs(np.arange(hi + 1) - t0) ** rng.uniform(1.5, 2.5)
    else:  # a bowl with concave sides: no parabola fits, the search walks
        values = np.abs(np.arange(hi + 1) - t0) ** rng.uniform(0.5, 1.0)
    start = np.unique(np.round(np.linspace(lo, hi, 7)[1:-1]).astype(int))
    found = optimum._descend(lambda t: float(values[t]), lo, hi, start.tolist(), {})
    best = min(found, key=found.get)
    for t in (best - 1, best + 1):
        if lo <= t <= hi:
            assert t in found and found[t] >= found[best]
    assert all(found[t] == values[t] for t in found)
    if kind != "walk":
        assert best == int(np.argmin(values))
        walk = int(np.abs(start - best).min())  # from the nearest start, one step a solve
        bound = 2 * np.log2(hi + 2) + 4 if kind == "convex" else walk + 3
        assert len(found) <= len(start) + bound


@pytest.mark.parametrize("seed", range(30))
def test_the_two_wide_search_stops_at_a_local_minimum_in_fewer_rounds(seed):
    """Two steps a round (``many``): the same stop rule and, on a bowl, the same minimum as the
    serial walk, in fewer rounds than the serial walk's solves; ``on_round`` after each."""
    rng = np.random.default_rng(100 + seed)
    lo, hi = 0, int(rng.integers(5, 400))
    kind = ("walk", "convex", "kinked")[seed % 3]
    t0 = rng.uniform(lo, hi)
    if kind == "walk":
        values = rng.standard_normal(hi + 1).cumsum()
    elif kind == "convex":
        values = np.abs(np.arange(hi + 1) - t0) ** rng.uniform(1.5, 2.5)
    else:
        values = np.abs(np.arange(hi + 1) - t0) ** rng.uniform(0.5, 1.0)
    start = [int(rng.integers(lo, hi + 1))]
    rounds, batches = [], []

    def many(steps):
        batches.append(list(steps))
        return [float(values[t]) for t in steps]

    found = optimum._descend(
        lambda t: float(values[t]), lo, hi, start, {}, many=many,
        on_round=lambda v: rounds.append(len(v)),
    )  # fmt: skip
    serial = optimum._descend(lambda t: float(values[t]), lo, hi, start, {})
    best = min(found, key=found.get)
    for t in (best - 1, best + 1):
        if lo <= t <= hi:
            assert t in found and found[t] >= found[best]
    assert all(found[t] == values[t] for t in found)
    assert all(len(b) <= 2 for b in batches) and any(len(b) == 2 for b in batches)
    assert rounds == sorted(rounds) and rounds[-1] == len(found)  # once a round, growing
    if kind != "walk":
        assert best == min(serial, key=serial.get) == int(np.argmin(values))
        assert len(rounds) < len(serial) or len(serial) <= 2


def test_two_workers_find_the_serial_optimum_and_the_callback_sees_it_and_can_stop_it():
    problem = new_rcm_like()
    serial = optimum.solve(problem)
    seen = []
    both = optimum.solve(problem, workers=2, callback=lambda *a: seen.append(a))
    assert both.passage_step == serial.passage_step
    assert both.cost == pytest.approx(serial.cost, rel=1e-7)
    steps = [s for s, _, _ in seen]
    costs = [c for _, c, _ in seen]
    assert costs == sorted(costs, reverse=True) and steps[-1] == both.passage_step
    assert len(seen) < both.n_solves  # once a round, and a round solves two steps
    # what it is shown is the convex cost of the parameters it is shown (an upper bound of J)
    for _, cost, theta in seen:
        assert problem.costs(theta)[0] <= cost * (1 + 1e-9)

    class Newer(Exception):
        pass

    def stop(step, cost, theta):
        raise Newer

    with pytest.raises(Newer):
        optimum.solve(problem, workers=2, callback=stop)
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got 0"):
        optimum.solve(problem, workers=0)


def test_an_error_in_a_worker_thread_reaches_the_caller(monkeypatch):
    evaluate = optimum._Model.evaluate
    calls = []

    def failing(self, t, max_reassign):
        calls.append(t)
        if len(calls) == 2:  # the second step of the first round of two: the other thread
            raise RuntimeError(f"Clarabel failed at t*={t}")
        return evaluate(self, t, max_reassign)

    monkeypatch.setattr(optimum._Model, "evaluate", failing)
    with pytest.raises(RuntimeError, match=r"Clarabel failed at t\*="):
        optimum.solve(new_rcm_like(), workers=2)
