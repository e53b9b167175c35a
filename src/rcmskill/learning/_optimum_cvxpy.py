"""The optimum of a task's own cost, written with cvxpy: the reference formulation.

:mod:`rcmskill.learning.optimum` solves the same programs through Clarabel's own API, some
five times faster; this module is the formulation it replaced, kept so that the tests and the
benchmark (``optimum_*_cvxpy`` rows) compare the two on the same problems.

A yardstick for the learners: the lowest ``J(theta)``
(:meth:`rcmskill.learning.problem.Problem.costs`: the immediate and terminal costs of the noise-free
rollout plus the control cost ``N * 1/2 omega^T R omega``) over ``theta = (omega, g)`` (``g`` where
the task learns it), keeping the constraints every learner keeps, ``A theta = b``
(:meth:`~rcmskill.learning.problem.Problem.constraints`: the held start).

With the start and the forcing factor fixed, eq. (1) is linear, so the path and its
acceleration are affine in ``theta``: ``X = X_b + G_X theta`` and ``Xdd = A_b + G_A theta``
(superposition; the maps are read off rollouts of the unit vectors). Every term of
:mod:`rcmskill.learning.costs` is then a norm of an affine map of ``theta``, given a passage step
``t*``:

- ``eta_1 ||d_X||``: the distance to the segment ``a``-``b``,
  ``min over lambda_t in [0, 1] of ||X_t - a - lambda_t (b - a)||``, a second-order cone
  with one more variable per step. A line broken at a point ``p`` (``through``) is split
  at ``t*``: segment ``a``-``p`` for ``t <= t*``, segment ``p``-``b`` after;
- ``eta_2 ||Xdd_t||``, ``w_T ||X_N - g||``, ``||X_t - P||`` at every step
  (:class:`~rcmskill.learning.costs.PointDistance`) and ``||X_t - ref_t||``
  (:class:`~rcmskill.learning.costs.PathDistance`): cones of affine maps;
- the via point (sec. IV.B's eta_3 term, :class:`~rcmskill.learning.costs.ViaPoint`):
  ``eta_3 ||X_{t*} - P||``;
- the control cost: a convex quadratic.

For a fixed ``t*`` the problem is therefore a convex second-order cone program, solved by
Clarabel through cvxpy; the optimum is the best over ``t*``. A cost without a via point and
without a broken line (the original-RCM task) is one convex problem, no scan.

The scan compiles the problem once: everything ``t*`` changes is a cvxpy ``Parameter``
(DPP), namely the rows ``G_X[t*]`` and ``X_b[t*]`` of the via point and the bounds on the
broken line's ``lambda`` that say which segment each step is measured to; each ``t*`` is then
a re-solve. ``t*`` is searched by a coarse grid and a safeguarded parabolic refinement on the
integers, until both neighbours of the best step have been solved and cost no less.

The convex objective ``C_{t*}(theta)`` bounds the task's cost from above at the same
``theta``: the polyline's closest approach to ``P`` (what :class:`~rcmskill.learning.costs.ViaPoint`
charges) is at most the distance at the sample ``t*``, and the distance to the nearer of two
segments (what :class:`~rcmskill.learning.costs.LineDistance` charges) at most that to the segment a
step is assigned. So ``J(theta) <= C_{t*}(theta)``. The first bound is tight when the path
passes ``P`` at the sample ``t*``, where a heavy via weight puts it. The second is tight only
when every step is nearer its assigned segment, which the split at ``t*`` need not be: near a
bend, steps before ``t*`` can be nearer segment ``p``-``b`` (on the 50-step test task ``C``
exceeds ``J`` by 4% at the split's optimum). So at every ``t*`` the steps are re-assigned to
the segment they are nearer and the problem re-solved (an assignment is a setting of the same
Parameters) while ``C`` falls. At the fixed point ``theta`` minimises ``C`` for the
assignment that is the nearest one for ``theta``: ``C = J`` there, and ``theta`` is a local
minimum of ``J`` with the passage at ``t*``. On the paper's new-RCM task (seed 0) the split
is already the nearest assignment, ``C - J`` is 3e-3 of 1.44e6 and nothing is re-assigned.

So the optimum is exact for each ``t*`` and assignment; over the assignments it is a local
optimum, and over ``t*`` the best step of the basin of the best coarse step. A path that
passes ``P`` between two samples is charged nothing by ``J`` either; on the paper's task a
passage at 497.5, 497.75, 498.25 or 498.5 costs more than at the sample 498, not less.
"""

from __future__ import annotations

import time

import cvxpy as cp
import numpy as np

from .costs import (
    Acceleration,
    LineDistance,
    PathDistance,
    PointDistance,
    TerminalGoal,
    ViaPoint,
)
from .optimum import (
    Optimum,
    _begin,
    _finish,
    _parabola_vertex,
    _Reassign,
    _unscanned,
)
from .problem import Problem

__all__ = ["Optimum", "solve"]

#: Solver settings unless overridden: the objective is scaled by ``1 / J(theta0)``, which
#: may be orders of magnitude above the optimum, so the absolute gap tolerance is set low
#: enough that Clarabel's relative gap (1e-8) decides.
SOLVER_DEFAULTS = {"tol_gap_abs": 1e-12}


# -- the convex model --------------------------------------------------------------------------
def _outer(lam: cp.Variable, direction: np.ndarray) -> cp.Expression:
    """``lam_t * direction`` for every step, shape (n_steps, dim): a matrix product, which
    cvxpy's C++ canonicalisation supports (a broadcast ``multiply`` falls back to SciPy)."""
    return cp.reshape(lam, (lam.size, 1), order="C") @ direction[None, :]


class _Model(_Reassign):
    """The convex problem of one task, compiled once, re-solved for every ``t*``."""

    def __init__(self, problem: Problem, solver_options: dict):
        self.problem = problem
        self.options = {**SOLVER_DEFAULTS, **solver_options}
        terms = [t for t in problem.cost.terms if t.weight > 0]
        free_via = [t for t in terms if isinstance(t, ViaPoint) and t.step is None]
        broken = [t for t in terms if isinstance(t, LineDistance) and t.through is not None]
        if len(free_via) > 1:
            raise ValueError(
                f"the cost has {len(free_via)} ViaPoint terms without a step; the optimum "
                "scans one passage step"
            )
        self.terms = terms
        self.scanned = bool(free_via or broken)
        n_steps, dim, n = problem.dmp.n_steps, problem.dim, problem.n_params
        self.n_steps, self.dim = n_steps, dim

        # the affine maps of path and acceleration: rollouts of 0 and of each unit vector
        r = problem.rollout(np.vstack([np.zeros(n), np.eye(n)]))
        gx = (r.X[1:] - r.X[0]).reshape(n, -1).T  # (n_steps * dim, n)
        ga = (r.A[1:] - r.A[0]).reshape(n, -1).T
        # theta = theta_p + D u: theta_p feasible, D scales each parameter to move the path
        # by about a metre (the parameters' effects differ by orders of magnitude)
        A, b = problem.constraints()
        theta_p = problem.theta0.copy()
        if len(A):
            theta_p -= np.linalg.lstsq(A, A @ theta_p - b, rcond=None)[0]
            if not np.allclose(A @ theta_p, b, rtol=1e-10, atol=1e-12):
                raise ValueError("the problem's constraints A theta = b have no solution")
        col = np.linalg.norm(gx, axis=0)
        self.D = np.where(col > 0, 1.0 / np.where(col > 0, col, 1.0), 1.0)
        self.theta_p, self.A, self.b = theta_p, A, b
        self.xp = (r.X[0].ravel() + gx @ theta_p).reshape(n_steps, dim)
        ap = (r.A[0].ravel() + ga @ theta_p).reshape(n_steps, dim)
        self.gx, ga = gx * self.D, ga * self.D
        self.affine_error = float(np.abs(self.xp - problem.rollout(theta_p).X[0]).max())

        # the control cost, N * 1/2 omega^T R omega = 1/2 sum_i q_i theta_i^2
        q = 2.0 * problem.control_cost(np.eye(n))
        c0 = problem.control_cost(theta_p)[0]
        if not np.isclose(0.5 * q @ theta_p**2, c0, rtol=1e-9, atol=1e-12):
            raise ValueError("the problem's control cost is not a diagonal quadratic in theta")

        self.u = u = cp.Variable(n, name="u")
        # X - c = dX + (X_p - c) for a point or a path c: constants of the full shape
        # (n_steps, dim), since a broadcast sum keeps cvxpy off its C++ canonicalisation
        dX = cp.reshape(self.gx @ u, (n_steps, dim), order="C")
        Xdd = cp.reshape(ga @ u, (n_steps, dim), order="C") + ap
        self.broken = []  # the broken lines' terms, and per term a Parameter:
        self._seconds = []  # 1 where a step is measured to segment p-b
        self.via_rows = cp.Parameter((dim, n), name="via_rows") if free_via else None
        self.via_offset = cp.Parameter(dim, name="via_offset") if free_via else None
        constraints = [(A * self.D) @ u == b - A @ theta_p] if len(A) else []
        objective = 0
        for term in terms:
            w = term.weight
            if isinstance(term, LineDistance):
                a, e = term.start, term.end
                if term.through is None:
                    lam = cp.Variable(n_steps)
                    d = dX + (self.xp - a) - _outer(lam, e - a)
                    constraints += [lam >= 0, lam <= 1]
                else:
                    # the point a + lam1 (p - a) + lam2 (b - p): with s_t = 0, lam1 in [0, 1]
                    # and lam2 = 0, segment a-p; with s_t = 1, lam1 = 1 and lam2 in [0, 1],
                    # segment p-b. The split at t* is s_t = [t > t*].
                    p = term.through
                    second = cp.Parameter(n_steps, nonneg=True)
                    self.broken.append(term)
                    self._seconds.append(second)
                    lam1, lam2 = cp.Variable(n_steps), cp.Variable(n_steps)
                    d = dX + (self.xp - a) - _outer(lam1, p - a) - _outer(lam2, e - p)
                    constraints += [lam1 >= second, lam1 <= 1, lam2 >= 0, lam2 <= second]
                objective += w * cp.sum(cp.norm(d, 2, axis=1))
            elif isinstance(term, Acceleration):
                objective += w / term.sample_time**2 * cp.sum(cp.norm(Xdd, 2, axis=1))
            elif isinstance(term, TerminalGoal):
                objective += w * cp.norm(dX[n_steps - 1] + (self.xp[-1] - term.goal), 2)
            elif isinstance(term, ViaPoint):
                if term.step is None:
                    x = self.via_rows @ u + self.via_offset
                else:
                    if not 0 <= term.step < n_steps:
                        raise ValueError(f"ViaPoint.step={term.step} is outside 0..{n_steps - 1}")
                    x = dX[term.step] + self.xp[term.step]
                objective += w * cp.norm(x - term.point, 2)
            elif isinstance(term, PointDistance):
                objective += w * cp.sum(cp.norm(dX + (self.xp - term.point), 2, axis=1))
            elif isinstance(term, PathDistance):
                ref = np.asarray(term.reference, dtype=float)
                if ref.shape != (n_steps, dim):
                    raise ValueError(
                        f"PathDistance.reference has shape {ref.shape}, expected ({n_steps}, {dim})"
                    )
                objective += w * cp.sum(cp.norm(dX + (self.xp - ref), 2, axis=1))
        if np.any(q > 0):  # zero on the goal's entries
            sq = np.sqrt(q)
            objective += 0.5 * cp.sum_squares(cp.multiply(sq * self.D, u) + sq * theta_p)
        # conditioning: the objective in units of the start's cost
        j0 = float(problem.costs(problem.theta0)[0])
        self.scale = 1.0 / j0 if np.isfinite(j0) and j0 > 0 else 1.0
        self.cvx = cp.Problem(cp.Minimize(self.scale * objective), constraints)
        self.stats = {"status": [], "iterations": [], "solve_times": [], "compile_time": None}

    def solve(self, t: int | None, segments: list[np.ndarray] | None = None):
        """Solve at passage step ``t`` with ``segments`` (default: the split at ``t``).

        Returns
        -------
        theta : ndarray, shape (n_params,)
        objective : float
            The solver's optimal value, unscaled.
        """
        if self.scanned:
            segments = self.split(t) if segments is None else segments
            for second, s in zip(self._seconds, segments, strict=True):
                second.value = s.astype(float)
            if self.via_rows is not None:
                self.via_rows.value = self.gx[t * self.dim : (t + 1) * self.dim]
                self.via_offset.value = self.xp[t]
        self.cvx.solve(solver=cp.CLARABEL, **self.options)
        if self.stats["compile_time"] is None:
            self.stats["compile_time"] = self.cvx.compilation_time
        status = self.cvx.status
        self.stats["status"].append(status)
        self.stats["iterations"].append(self.cvx.solver_stats.num_iters)
        self.stats["solve_times"].append(self.cvx.solver_stats.solve_time)
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self.u.value is None:
            raise RuntimeError(f"Clarabel did not solve the convex problem at t*={t}: {status}")
        return self.theta_p + self.D * self.u.value, self.cvx.value / self.scale

    _solve_at = solve


# -- the search over t* -------------------------------------------------------------------------
def _search(f, lo: int, hi: int, start, max_evals: int = 200) -> dict[int, float]:
    """Minimise ``f`` over the integers ``lo..hi`` from the steps ``start``.

    Evaluates ``start``, then, around the best step ``b`` and its nearest evaluated
    neighbours ``a < b < c``, the vertex of the parabola through them (rounded), or a
    golden-section step into the larger unexplored side when the parabola is no use or the
    bracket has not halved in two steps. Stops when ``b - 1`` and ``b + 1`` (those inside
    ``lo..hi``) have been evaluated: ``b`` is then a local minimum on the integers, and the
    global one if ``f`` is unimodal around the best of ``start``.

    Returns
    -------
    values : dict of int to float
        Every step evaluated, in the order evaluated.
    """
    values: dict[int, float] = {}
    for t in start:
        if t not in values:
            values[t] = f(t)
    widths = []
    while len(values) < max_evals:
        b = min(values, key=values.get)
        a = max((t for t in values if t < b), default=None)
        c = min((t for t in values if t > b), default=None)
        need_left, need_right = b > lo and a != b - 1, b < hi and c != b + 1
        if not (need_left or need_right):
            return values
        left_end = lo - 1 if a is None else a  # the open bracket (left_end, right_end)
        right_end = hi + 1 if c is None else c
        widths.append(right_end - left_end)
        stalled = len(widths) > 2 and widths[-1] > 0.5 * widths[-3]
        t = None
        if a is not None and c is not None and not stalled:
            v = _parabola_vertex(a, b, c, values[a], values[b], values[c])
            if v is not None and np.isfinite(v):
                t = int(round(v))
                if t == b:
                    t = b + 1 if (v >= b and need_right) or not need_left else b - 1
                if not left_end < t < right_end or t in values:
                    t = None
        if t is None:
            gap_left, gap_right = b - left_end - 1, right_end - b - 1
            if (gap_right >= gap_left and need_right) or not need_left:
                t = min(b + max(1, round(0.382 * (gap_right + 1))), right_end - 1)
            else:
                t = max(b - max(1, round(0.382 * (gap_left + 1))), left_end + 1)
        values[t] = f(t)
    raise RuntimeError(f"the search over t* did not settle in {max_evals} solves")


# -- the public function ------------------------------------------------------------------------
def solve(
    problem: Problem,
    *,
    passage_step: int | None = None,
    n_coarse: int = 5,
    max_reassign: int = 10,
    solver_options: dict | None = None,
) -> Optimum:
    """The optimum of ``problem``'s cost, by cvxpy: the reference of
    :func:`rcmskill.learning.optimum.solve`, with its arguments, result and errors.

    It differs in two ways: ``solver_options`` are keyword arguments of
    ``cvxpy.Problem.solve`` for Clarabel (over :data:`SOLVER_DEFAULTS`), and the scan over
    ``t*`` refines every coarse step's basin by golden-section bracketing (:func:`_search`)
    rather than walking from the best one. On the paper's tasks the two agree to 2e-9.

    Examples
    --------
    >>> opt = solve(problem)  # doctest: +SKIP
    >>> opt.cost, opt.passage_step, opt.n_solves  # doctest: +SKIP
    (1440838.87..., 498, 11)
    """
    start = time.perf_counter()
    model, solutions, evaluate = _begin(
        _Model, problem, passage_step, n_coarse, max_reassign, solver_options
    )
    n_steps = model.n_steps

    fixed = _unscanned(model, passage_step, evaluate)
    if fixed is not None:
        best, steps = fixed
    else:
        grid = np.linspace(0, n_steps - 1, n_coarse + 2)[1:-1]
        values = _search(evaluate, 0, n_steps - 1, [int(round(t)) for t in grid])
        best = min(values, key=values.get)
        steps = np.array(list(values), dtype=int)
    sizes = model.cvx.size_metrics
    solver = {
        "name": "CLARABEL",
        **{k: np.asarray(v) if k != "compile_time" else v for k, v in model.stats.items()},
        "objective": solutions[best][1],
        "n_variables": sizes.num_scalar_variables,
        "n_eq": sizes.num_scalar_eq_constr,
        "n_ineq": sizes.num_scalar_leq_constr,
        "affine_error": model.affine_error,
    }
    return _finish(problem, model, solutions, best, steps, solver, start)
