"""The optimum of a task's own cost over the parameters its learner changes.

A yardstick for the learners: the lowest ``J(theta)``
(:meth:`rcmskill.learning.problem.Problem.costs`: the immediate and terminal costs of the
noise-free rollout plus the control cost ``N * 1/2 omega^T R omega``) over ``theta = (omega, g)``
(``g`` where the task learns it), keeping the constraints every learner keeps, ``A theta = b``
(the held start).

What is solved
--------------
With the start and the forcing factor fixed, eq. (1) is linear, so the path and its
acceleration are affine in ``theta`` (superposition; the maps are read off rollouts of the
unit vectors), and every term of :mod:`rcmskill.learning.costs` is a norm of an affine map of
``theta`` given a passage step ``t*``: the distance to a segment, a second-order cone with one
variable ``lambda_t`` a step (a line broken at a point split at ``t*``: segment ``a``-``p`` up
to ``t*``, ``p``-``b`` after); the via point ``eta_3 ||X_{t*} - P||``; the acceleration, the
terminal cost, a distance at every step; the control cost is a convex quadratic. For a fixed
``t*`` the problem is a convex second-order cone program, solved by Clarabel; the optimum is the
best over ``t*``. A cost without a via point and without a broken line (the original-RCM task)
is one convex problem. :mod:`._optimum_cvxpy` writes the same programs with cvxpy: the reference
the tests and the benchmark compare against (costs within 3e-8 relative on the paper's tasks,
seeds 0-2, Clarabel's tolerance).

The convex objective ``C_{t*}(theta)`` bounds the task's cost from above at the same
``theta``: the polyline's closest approach to ``P`` (what :class:`~.costs.ViaPoint` charges) is
at most the distance at the sample ``t*``, and the distance to the nearer of two segments at
most that to the segment a step is assigned. So ``J(theta) <= C_{t*}(theta)``. The first bound
is tight when the path passes ``P`` at the sample ``t*``, where a heavy via weight puts it; the
second only when every step is nearer its assigned segment. So at every ``t*`` the steps are
re-assigned to the segment they are nearer and the problem re-solved while ``C`` falls
(:meth:`_Model.evaluate`): at the fixed point ``C = J`` and ``theta`` is a local minimum of
``J`` with the passage at ``t*``. A path that passes ``P`` between two samples is charged
nothing by ``J`` either.

How it is written (each a measured saving, docs/benchmark.md)
--------------------------------------------------------------
1. **Clarabel's own API, no cvxpy.** The cone program is assembled as sparse arrays in NumPy
   (10-20 ms) instead of cvxpy's canonicalisation (0.5-1 s for the Parameter/DPP model of
   the new-RCM task, :mod:`._optimum_cvxpy`). The program is the same condensed one: the
   path ``X = X_p + G v`` and acceleration affine in the parameters, one second-order cone
   per step and term, the epigraph variables in a linear objective, the control cost as
   ``P``; the objective scaled by ``1 / J(theta0)`` and each parameter by the size of its
   effect.
2. **A line-aligned frame.** Eq. (1) acts on every axis alike (same ``K_p``, ``K_v``, basis),
   so ``X = X_b + R (a * omega)`` with one response ``R`` (n_steps x n_basis) for all axes
   (checked on the maps; otherwise the frame is not rotated). Rotating space by an orthogonal
   ``Q`` and the parameters with it (``z_j = Q (a * omega_j)``, ``g' = Q g``, an invertible
   linear map of ``theta``) keeps the structure: rotated axis ``k`` of the path depends on
   ``z_k`` (and ``g'_k``) only. Every norm is invariant, the control cost
   ``N/2 r sum_j c_j^2 |a * omega_j|^2 = N/2 r sum_j c_j^2 |z_j|^2`` too, and ``A theta = b``
   stays three rows. With the first axis along the line (segment ``a``-``p`` of a broken line,
   the third normal to the plane of ``a``, ``p``, ``b``) the distance to that line involves
   two rotated axes: its cone couples 2 x n_basis parameters instead of 3 x n_basis, and the
   fill of the KKT factorisation (what every interior-point step pays, about the square of
   the parameters a cone couples) shrinks accordingly. The acceleration cones, isotropic,
   still couple all of them and are now most of the work.
3. **No lambda where the projection falls inside the segment.** The distance to a segment is
   at least the distance to its line, ``||E^T (X_t - a)||`` (``E`` an orthonormal basis of the
   normal plane: an affine map, a 3-dimensional cone, no variable). With the line at the steps
   of a set ``L`` and the segment (``lambda_t in [0, 1]``) elsewhere the model ``C'`` bounds
   ``C`` from below. If at the minimiser ``theta'`` of ``C'`` every step of ``L`` projects
   inside its segment, ``C'(theta') = C(theta')`` and for every ``theta``
   ``C(theta) >= C'(theta) >= C'(theta') = C(theta')``: ``theta'`` minimises ``C`` itself.
   The check is made on the task's own rollout of ``theta'``; steps that project outside
   (beyond rounding: :data:`LINE_TOLERANCE`) get lambda and the problem is re-solved. The
   steps where it is likely keep lambda from the start: the first and last
   :data:`KEEP_LAMBDA` and a window around the bend of a broken line.
4. **Clarabel's data updated in place.** The lambda window is held fixed while ``t*`` moves by
   at most :data:`WINDOW_SLACK` and the via point's rows carry every entry any step could have,
   so neighbouring ``t*`` have the same sparsity pattern: ``solver.update`` replaces the
   values and the symbolic factorisation (70-120 ms) is not repeated.
5. **Iterative refinement off** (:data:`SOLVER_DEFAULTS`), with a retry under Clarabel's
   defaults for any solve not ending "Solved"; and entries of the path and acceleration maps
   at or below :data:`TINY` (1e-18 per unit of a parameter: rounding of the differences of
   rollouts, below the path's own rounding of 5e-17 m) set to zero, which gives the
   original-RCM task's maps the sparsity the new-RCM task's already have (its zero-parameter
   rollout happens to cancel them exactly). What that drops is bounded at the solution
   (``solver["model_error"]``, 7e-6 of a cost of 5e5 on seeds 0-2).
6. **A search that needs few solves.** The coarse grid (5 steps) of a paper-sized movement
   (:data:`SURROGATE_STEPS` samples or more) is valued by a cheap surrogate (every 100th step's
   line distance, every 10th step's acceleration, weights scaled up; some 20 ms a solve) only
   to pick the basin to start in; a shorter movement values it exactly. From the best coarse
   step the exact problem is walked to an integer local minimum (:func:`_descend`): the
   neighbour the first-order model says is lower first (the via cone's dual gives ``dC/dt``,
   plus the change of the split), parabolic jumps when a run keeps descending, and the stop
   rule: both neighbours of the best step solved and neither lower. The scanned objective is
   wavy (local minima some 32 steps apart on the paper's task, about the spacing of the basis
   centres: 466, 498 and 530 on seed 0, 0.8 % and 0.2 % apart), so the search finds the best
   step of the basin it starts in; ``scan_costs`` keeps the coarse values, which show whether
   another basin is lower. With ``workers=2`` (:func:`solve`) each round of the walk solves two
   steps side by side, each thread with its own copy of the model (Clarabel releases the GIL):
   about 1.6 times faster on two cores, for an interactive view; the saved results use the
   serial walk.

Not used: the sparse (MPC-style) form
-------------------------------------
Positions as variables tied by eq. (1)'s Euler recursion (banded equality rows) keeps each
cone local, but the 3 x 30 weights ``omega`` act on every step (the normalised basis has
every earlier kernel at about 0.35 of its peak late in the movement), so eliminating the
banded part fills every state with all the weights, as the condensed form does, and more:
Clarabel took about twice the time per iteration (33 vs 18 ms, and 65-72 vs 33-39 ms, in two
runs) and was less accurate (3e-6 relative on the original-RCM task, the acceleration as
second differences of positions; a NumericalError on the new-RCM task without lambda; the
"lifted" variant, X = X_p + G v as dense equality rows and local cones, 1.4e-5 and no faster).
The banded KKT of MPC needs inputs that are local in time; the DMP's weights are not.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import clarabel
import numpy as np
import scipy.sparse as sp

from ..core.geometry import distance_to_segment, norm
from .costs import (
    Acceleration,
    LineDistance,
    PathDistance,
    PointDistance,
    TerminalGoal,
    ViaPoint,
)
from .problem import Problem

__all__ = ["Optimum", "solve"]

TERMS = (Acceleration, LineDistance, PathDistance, PointDistance, TerminalGoal, ViaPoint)
#: Clarabel settings unless overridden: the objective is scaled by ``1 / J(theta0)``, which may
#: be orders of magnitude above the optimum, so the absolute gap tolerance is set low enough
#: that Clarabel's relative gap (1e-8) decides; presolve off so that the data can be updated in
#: place; iterative refinement of each KKT solve off (20-30% of the solve time here, no loss
#: of accuracy measured on seeds 0-2): a solve that does not end "Solved" is repeated with it
#: on (and Clarabel's other defaults) before giving up.
SOLVER_DEFAULTS = {
    "tol_gap_abs": 1e-12,
    "presolve_enable": False,
    "verbose": False,
    "iterative_refinement_enable": False,
}
#: Steps at each end, and on each side of ``t*`` for a broken line, that keep ``lambda``.
KEEP_LAMBDA = 12
#: Entries of the path and acceleration maps at or below this (per unit of a parameter) are
#: dropped as rounding (see _Model).
TINY = 1e-18
#: How far t* may move from the centre of the lambda window before the window (and the
#: sparsity pattern) moves with it.
WINDOW_SLACK = 8
#: A step measured to its line whose projection falls outside the segment is accepted when
#: the whole excess ``sum w (d_segment - d_line)`` over such steps is below this fraction of
#: the cost (rounding: the projection of a step at the segment's end); else it gets lambda.
LINE_TOLERANCE = 1e-10
#: Movements of at least this many samples value the coarse grid by the surrogate (_coarse).
SURROGATE_STEPS = 500


@dataclass(frozen=True)
class Optimum:
    """The optimum of a task's cost, and how it was found.

    Attributes
    ----------
    cost : float
        ``J(theta)``: :meth:`Problem.costs` at ``theta``, the project's own cost, control
        cost included.
    theta : ndarray, shape (n_params,)
        The optimal parameters (``omega`` row-major, then ``g`` where learned).
    path : ndarray, shape (n_steps, dim)
        The noise-free rollout of ``theta``.
    passage_step : int or None
        The best ``t*``; None for a cost without a via point or broken line.
    convex_cost : float
        The convex objective ``C_{t*}(theta)`` at the returned ``theta`` (with its segment
        assignment), evaluated directly; ``cost <= convex_cost`` (module docstring), equal
        when the path passes the via point at a sample and every step is measured to its
        nearer segment.
    scan_steps : ndarray of int, shape (n_scan,)
        The ``t*`` solved, in the order solved (one entry -1 when there is no scan).
    scan_costs : ndarray, shape (n_scan,)
        ``C_{t*}`` at each ``t*``'s solution (after its re-assignments): what the search
        minimises.
    scan_rounds : ndarray of int, shape (n_scan,)
        Re-assignments kept at each ``t*`` (``max_reassign``).
    reassigned : int
        Steps of ``theta``'s solution measured to the other segment than the split at
        ``passage_step`` says.
    control_cost : float
        The control cost ``N * 1/2 omega^T R omega`` at ``theta``, part of ``cost``.
    breakdown : dict of str to float
        ``cost`` by term (:meth:`rcmskill.learning.costs.Cost.breakdown`), plus ``"control"``.
    constraint_residual : float
        ``max |A theta - b|``.
    solve_time : float
        Wall time of :func:`solve`, seconds (compilation included).
    solver : dict
        ``name``; ``status``, ``iterations`` and ``solve_times`` (s, Clarabel's own) per
        solve; ``objective`` (the solver's optimal value at ``passage_step``, unscaled);
        ``affine_error`` (how far the affine path map is from a rollout, m); from
        :func:`solve` also ``setup_times``, ``build_times`` and ``lambda_steps`` per solve,
        ``updated`` (the solve reused the previous factorisation's pattern), ``rotated``,
        ``coarse_surrogate`` (the coarse grid's surrogate values) and ``model_error`` (a
        bound of what the dropped map entries change the cost by); from the cvxpy reference
        ``compile_time`` and cvxpy's scalar counts ``n_variables``, ``n_eq``, ``n_ineq``.
    includes_control : bool
        Always True: the control cost is part of ``J`` and of the optimisation.
    """

    cost: float
    theta: np.ndarray
    path: np.ndarray
    passage_step: int | None
    convex_cost: float
    scan_steps: np.ndarray
    scan_costs: np.ndarray
    scan_rounds: np.ndarray
    reassigned: int
    control_cost: float
    breakdown: dict
    constraint_residual: float
    solve_time: float
    solver: dict = field(repr=False)
    includes_control: bool = True

    @property
    def n_solves(self) -> int:
        """How many convex problems were solved (re-assignments included)."""
        return len(self.solver["status"])

    @property
    def gap(self) -> float:
        """``convex_cost - cost >= 0``: what the convex model charges beyond ``J``."""
        return self.convex_cost - self.cost


# -- geometry helpers ---------------------------------------------------------------------------
def _unit(v):
    return v / np.linalg.norm(v)


def _frame(terms) -> np.ndarray:
    """Rows: the axes of the frame. First along the first line's (first) segment; for a
    broken line the third normal to the plane of its three points."""
    lines = [t for t in terms if isinstance(t, LineDistance)]
    if not lines:
        return np.eye(3)
    L = lines[0]
    e1 = _unit((L.end if L.through is None else L.through) - L.start)
    n = None
    if L.through is not None:
        c = np.cross(L.through - L.start, L.end - L.through)
        if np.linalg.norm(c) > 1e-9 * np.linalg.norm(L.through - L.start) * np.linalg.norm(
            L.end - L.through
        ):
            n = _unit(c)
    if n is None:  # any normal: the axis least aligned with e1, made orthogonal
        m = np.eye(3)[np.argmin(np.abs(e1))]
        n = _unit(m - (m @ e1) * e1)
    e2 = np.cross(n, e1)
    return np.vstack([e1, e2, n])


def _clean(v: np.ndarray, rel: float = 1e-13) -> np.ndarray:
    """Components below ``rel`` of the largest set to zero (rounding of a rotation)."""
    v = np.array(v, dtype=float)
    v[np.abs(v) < rel * np.abs(v).max()] = 0.0
    return v


def _normal_basis(e: np.ndarray) -> np.ndarray:
    """An orthonormal basis (2, 3) of the plane normal to ``e``, with as many zeros as
    possible: coordinate axes where ``e`` has zero components."""
    e = _clean(e)
    zero = np.flatnonzero(e == 0)
    if len(zero) >= 2:
        return np.eye(3)[zero[:2]]
    if len(zero) == 1:
        k = zero[0]
        i, j = [x for x in range(3) if x != k]
        w = np.zeros(3)
        w[i], w[j] = -e[j], e[i]
        return np.vstack([np.eye(3)[k], _unit(w)])
    m = np.eye(3)[np.argmin(np.abs(e))]
    b1 = _unit(np.cross(e, m))
    return np.vstack([b1, _unit(np.cross(e, b1))])


# -- the model ----------------------------------------------------------------------------------
class _Reassign:
    """What both formulations of the optimum share: the split of the steps between a broken
    line's segments at ``t*``, the convex objective ``C_t`` evaluated directly, and the
    re-assignment of steps to their nearer segment. A model has ``problem``, ``terms``,
    ``broken`` (the broken LineDistance terms) and ``_solve_at(t, segments)`` -> (theta,
    objective)."""

    def split(self, t):
        """The segments of the split at ``t``: per broken line, True after ``t``."""
        return [np.arange(self.problem.dmp.n_steps) > t for _ in self.broken]

    def nearest(self, theta, segments):
        """Per broken line, True where the path of ``theta`` is nearer segment p-b than a-p
        (as :class:`~rcmskill.learning.costs.LineDistance` charges); ties keep ``segments``."""
        X = self.problem.rollout(theta).X[0]
        out = []
        for term, current in zip(self.broken, segments, strict=True):
            d1 = distance_to_segment(X, term.start, term.through)
            d2 = distance_to_segment(X, term.through, term.end)
            out.append(np.where(d1 == d2, current, d2 < d1))
        return out

    def convex_cost(self, theta, t, segments=None):
        """``C_t(theta)`` with ``segments`` (default: the split at ``t``), evaluated directly."""
        p = self.problem
        r = p.rollout(theta)
        X = r.X[0]
        if self.broken and segments is None:
            segments = self.split(t)
        second = {id(term): s for term, s in zip(self.broken, segments or (), strict=False)}
        total = float(p.control_cost(theta)[0])
        for term in self.terms:
            if isinstance(term, ViaPoint) and term.step is None:
                total += term.weight * float(norm(X[t] - term.point))
            elif id(term) in second:
                d1 = distance_to_segment(X, term.start, term.through)
                d2 = distance_to_segment(X, term.through, term.end)
                total += term.weight * float(np.where(second[id(term)], d2, d1).sum())
            else:
                total += float(term(r).sum())
        return total

    def evaluate(self, t, max_reassign):
        """Solve at ``t`` with the split, then re-assign steps to their nearer segment.

        Each round measures every step to the segment it is nearer for the current ``theta``
        (which cannot raise ``C`` at that ``theta``) and re-solves (which cannot raise it
        either); it stops when the assignment is the nearer one, when ``C`` no longer falls,
        when ``C`` and ``J`` agree to 1e-8 (the steps it would move are then as near one
        segment as the other), or after ``max_reassign`` rounds.

        Returns
        -------
        theta, objective, convex, segments, rounds
            The parameters, the solver's value (unscaled), ``C_t(theta)``, per broken line the
            steps measured to segment ``p``-``b``, and the re-assignments kept.
        """
        segments = self.split(t) if self.broken else None
        theta, objective = self._solve_at(t, segments)
        convex = self.convex_cost(theta, t, segments)
        rounds = 0
        for _ in range(max_reassign if self.broken else 0):
            if convex - float(self.problem.costs(theta)[0]) <= 1e-8 * abs(convex):
                break
            nearer = self.nearest(theta, segments)
            if all(np.array_equal(a, b) for a, b in zip(nearer, segments, strict=True)):
                break
            theta_new, objective_new = self._solve_at(t, nearer)
            convex_new = self.convex_cost(theta_new, t, nearer)
            if not convex_new < convex:
                break
            theta, objective, convex, segments = theta_new, objective_new, convex_new, nearer
            rounds += 1
        return theta, objective, convex, segments, rounds


class _Model(_Reassign):
    """The cone program of one task in the rotated, scaled parameters ``v``:
    ``theta = theta_p + M v``; rotated path ``X' = Q X = xq + Gq v``, accel ``ap + Ga v``."""

    def __init__(self, problem: Problem, solver_options: dict, subsample=1):
        self.problem = p = problem
        # (line, acceleration) steps kept by a surrogate: every k-th, weight k
        self.subsample = (subsample, subsample) if np.isscalar(subsample) else tuple(subsample)
        self.options = {**SOLVER_DEFAULTS, **solver_options}
        self.keep_lambda = KEEP_LAMBDA
        terms = [t for t in p.cost.terms if t.weight > 0]
        free_via = [t for t in terms if isinstance(t, ViaPoint) and t.step is None]
        if len(free_via) > 1:
            raise ValueError(
                f"the cost has {len(free_via)} ViaPoint terms without a step; the optimum "
                "scans one passage step"
            )
        self.terms = terms
        self.broken = [t for t in terms if isinstance(t, LineDistance) and t.through is not None]
        self.free_via = free_via[0] if free_via else None
        self.scanned = bool(free_via or self.broken)
        N, dim, n = p.dmp.n_steps, p.dim, p.n_params
        if dim != 3:
            raise ValueError(f"the fast optimum is written for paths in 3-D, got dim={dim}")
        self.N, self.dim, self.n = N, dim, n

        # the affine maps, read off rollouts of 0 and of each unit vector
        r = p.rollout(np.vstack([np.zeros(n), np.eye(n)]))
        gx = np.ascontiguousarray((r.X[1:] - r.X[0]).transpose(1, 2, 0))  # (N, dim, n)
        ga = np.ascontiguousarray((r.A[1:] - r.A[0]).transpose(1, 2, 0))
        # entries below TINY (m, or m/sample^2, per unit of a parameter) are rounding of the
        # differences of rollouts (the path's own rounding is 5e-17 m): zero, so that every
        # task's maps have the sparsity the new-RCM task's already have (an entry of a basis
        # function far after a step); what this drops is bounded at the solution
        # (``model_error`` in the solver's report)
        A, b = p.constraints()
        theta_p = p.theta0.copy()
        if len(A):
            theta_p -= np.linalg.lstsq(A, A @ theta_p - b, rcond=None)[0]
            if not np.allclose(A @ theta_p, b, rtol=1e-10, atol=1e-12):
                raise ValueError("the problem's constraints A theta = b have no solution")
        self.theta_p, self.A, self.b = theta_p, A, b
        xp = r.X[0] + np.einsum("sdn,n->sd", gx, theta_p)
        ap = r.A[0] + np.einsum("sdn,n->sd", ga, theta_p)
        self.affine_error = float(np.abs(xp - p.rollout(theta_p).X[0]).max())
        self._dropped = [np.where(np.abs(g) <= TINY, g, 0.0) for g in (gx, ga)]
        gx = np.where(np.abs(gx) <= TINY, 0.0, gx)
        ga = np.where(np.abs(ga) <= TINY, 0.0, ga)

        Q, T, Gq, Gaq = _frame(terms), np.eye(n), gx, ga
        built = self._rotated(gx, ga, Q)
        if built is not None:
            T, Gq, Gaq = built
        else:  # the axes do not share one response: the base frame
            Q = np.eye(dim)
        self.rotated = not np.array_equal(Q, np.eye(dim))
        self.Q = Q
        col = np.sqrt((Gq**2).sum(axis=(0, 1)))
        Dw = np.where(col > 0, 1.0 / np.where(col > 0, col, 1.0), 1.0)
        self.M = T * Dw  # theta = theta_p + M v
        self.Gq = Gq * Dw  # (N, dim, n)
        self.Gaq = Gaq * Dw
        self.xq = xp @ Q.T  # rotated base path
        self.aq = ap @ Q.T
        # control cost: 1/2 sum q_i theta_i^2 = 1/2 v' Pc v + lc' v + c0
        q = 2.0 * p.control_cost(np.eye(n))
        c0 = p.control_cost(theta_p)[0]
        if not np.isclose(0.5 * q @ theta_p**2, c0, rtol=1e-9, atol=1e-12):
            raise ValueError("the problem's control cost is not a diagonal quadratic in theta")
        Pc = self.M.T @ (q[:, None] * self.M)
        # off-diagonal rounding of the rotation (the control cost is diagonal in z exactly
        # when the axes share one response): below 1e-13 of sqrt(P_ii P_jj), dropped
        dg = np.sqrt(np.abs(np.diag(Pc)))
        off = np.abs(Pc) < 1e-13 * np.outer(dg, dg)
        np.fill_diagonal(off, False)
        Pc[off] = 0.0
        self.Pc, self.lc, self.c0 = Pc, self.M.T @ (q * theta_p), float(0.5 * q @ theta_p**2)
        self.Aeq = A @ self.M if len(A) else np.zeros((0, n))
        self.beq = b - A @ theta_p if len(A) else np.zeros(0)
        j0 = float(p.costs(p.theta0)[0])
        self.scale = 1.0 / j0 if np.isfinite(j0) and j0 > 0 else 1.0
        self.window_centre = None
        self.slopes = {}
        self._via_row = None
        self._solver, self._pattern = None, None
        self.any_x = (self.Gq != 0).any(axis=0)  # (dim, n): where any step has an entry
        self.stats = {
            "updated": [],
            "status": [],
            "iterations": [],
            "solve_times": [],
            "setup_times": [],
            "build_times": [],
            "lambda_steps": [],
            "objective": [],
        }

    def _rotated(self, gx, ga, Q):
        """``T`` and the rotated maps, or None when the axes do not share one response."""
        p = self.problem
        B, dim, a = p.dmp.n_basis, self.dim, p.scale
        n = self.n
        if np.any(a == 0):
            return None
        # check: omega_{d,j} moves axis d only, by a_d R_j; the goal g_d axis d only, by Rg
        R = gx[:, 0, :B] / a[0]
        Ra = ga[:, 0, :B] / a[0]
        for d in range(dim):
            blk = gx[:, :, d * B : (d + 1) * B]
            if not (
                np.allclose(blk[:, d] / a[d], R, rtol=0, atol=1e-14 * np.abs(R).max())
                and np.all(np.abs(np.delete(blk, d, axis=1)) <= 1e-14 * np.abs(R).max())
            ):
                return None
        goal = p.learn_goal
        if goal:
            Rg = gx[:, 0, p.n_omega]
            Rga = ga[:, 0, p.n_omega]
            for d in range(dim):
                c = gx[:, :, p.n_omega + d]
                if not (
                    np.allclose(c[:, d], Rg, rtol=0, atol=1e-14 * np.abs(Rg).max())
                    and np.all(np.abs(np.delete(c, d, axis=1)) <= 1e-14 * np.abs(Rg).max())
                ):
                    return None
        T = np.zeros((n, n))
        Gq = np.zeros_like(gx)
        Gaq = np.zeros_like(ga)
        for d in range(dim):
            for k in range(dim):
                # omega_{d,j} = sum_k Q_{k,d} / a_d z_{k,j}
                T[d * B : (d + 1) * B, k * B : (k + 1) * B] = np.eye(B) * Q[k, d] / a[d]
                if goal:
                    T[p.n_omega + d, p.n_omega + k] = Q[k, d]
        for k in range(dim):
            Gq[:, k, k * B : (k + 1) * B] = R
            Gaq[:, k, k * B : (k + 1) * B] = Ra
            if goal:
                Gq[:, k, p.n_omega + k] = Rg
                Gaq[:, k, p.n_omega + k] = Rga
        # verify: the rotated maps reproduce the original ones (rounding only)
        err = np.abs(np.einsum("kd,sdn->skn", Q, gx) @ T - Gq).max()
        if not err <= 1e-12 * np.abs(Gq).max():
            return None
        return T, Gq, Gaq

    def theta(self, v):
        return self.theta_p + self.M @ v

    def model_error(self, theta):
        """An upper bound of what the dropped entries change the cost by at ``theta``:
        ``sum_t w_line ||dGx_t theta|| + w_acc ||dGa_t theta||`` (the terminal and via terms
        are at most one step's line bound times their weight over w_line; included)."""
        dx = np.einsum("sdn,n->sd", self._dropped[0], theta - self.theta_p)
        da = np.einsum("sdn,n->sd", self._dropped[1], theta - self.theta_p)
        total = 0.0
        for term in self.terms:
            if isinstance(term, (LineDistance, PointDistance, PathDistance)):
                total += term.weight * float(np.linalg.norm(dx, axis=1).sum())
            elif isinstance(term, Acceleration):
                total += term.weight / term.sample_time**2 * float(np.linalg.norm(da, axis=1).sum())
            else:
                total += term.weight * float(np.linalg.norm(dx, axis=1).max())
        return total

    # -- segments -------------------------------------------------------------------------------
    def segments(self, term, second):
        """Per step, the segment (a, b) a step of ``term`` is measured to."""
        if term.through is None:
            a = np.broadcast_to(term.start, (self.N, 3))
            e = np.broadcast_to(term.end, (self.N, 3))
        else:
            a = np.where(second[:, None], term.through, term.start)
            e = np.where(second[:, None], term.end, term.through)
        return a, e

    def default_lambda(self, t):
        """Steps that keep lambda from the start: both ends and, for a broken line, a window
        around t. The window is centred on the first t solved and kept while t stays within
        ``WINDOW_SLACK`` of it, so that neighbouring t* have the same sparsity pattern (the
        solver's data are then updated in place, no new symbolic factorisation)."""
        keep = np.zeros(self.N, bool)
        k = self.keep_lambda
        keep[:k] = keep[-k:] = True
        if self.broken and t is not None:
            c = self.window_centre
            if c is None or abs(t - c) > WINDOW_SLACK:
                c = self.window_centre = t
            w = k + WINDOW_SLACK
            keep[max(c - w, 0) : c + w + 1] = True
        return keep

    # -- assembly -------------------------------------------------------------------------------
    def build(self, t, seconds, lam):
        """Clarabel's ``P, q, A, b, cones`` for passage ``t``, assignment ``seconds`` (one per
        broken line), ``lam`` (per LineDistance term, bool per step: measured to the segment
        with lambda; else to its line)."""
        N, n, Q = self.N, self.n, self.Q
        sc = self.scale
        rows, cols, vals, bs, cones, qlin = [], [], [], [], [], []
        state = {"row": 0, "col": n}

        def add(r, c, v):
            rows.append(np.asarray(r).ravel())
            cols.append(np.asarray(c).ravel())
            vals.append(np.broadcast_to(np.asarray(v, float), np.shape(r)).ravel())

        def new_cols(k, weight=None):
            c0 = state["col"]
            state["col"] += k
            qlin.append(np.zeros(k) if weight is None else np.broadcast_to(weight, k).astype(float))
            return c0 + np.arange(k)

        def add_lin(rr, steps, W, G):
            """rows rr (m, k) receive -(W_s @ G_s) v, W (m, k, 3), G (N, 3, n)."""
            Mx = np.einsum("skd,sdn->skn", W, G[steps])
            si, ki, ni = np.nonzero(Mx)
            add(rr[si, ki], ni, -Mx[si, ki, ni])

        def point_cones(steps, targets, weight, G=None, base=None, full=False):
            """(r_s, X'_s - c_s) for the given steps, c_s rotated targets (m, 3); ``full``:
            every entry any step could have (a pattern independent of the step)."""
            G = self.Gq if G is None else G
            base = self.xq if base is None else base
            m = len(steps)
            rc = new_cols(m, weight * sc)
            rr = state["row"] + 4 * np.arange(m)[:, None] + np.arange(4)
            add(rr[:, 0], rc, -1.0)
            if full:
                ki, ni = np.nonzero(self.any_x)
                for i, st_ in enumerate(steps):
                    add(rr[i, 1 + ki], ni, -G[st_][ki, ni])
            else:
                add_lin(rr[:, 1:], steps, np.broadcast_to(np.eye(3), (m, 3, 3)), G)
            bs.append(np.c_[np.zeros(m), base[steps] - targets].ravel())
            cones.append(("soc", 4, m))
            state["row"] += 4 * m

        # equality A theta = b
        if len(self.Aeq):
            i, j = np.nonzero(self.Aeq)
            add(i, j, self.Aeq[i, j])
            bs.append(self.beq)
            state["row"] += len(self.Aeq)
            cones.append(("zero", len(self.Aeq), 1))
        # the box rows of every lambda come next: collect lambda cones first, emit boxes,
        # then the cones (Clarabel wants each cone's rows contiguous, any order of cones)
        soc_jobs = []
        lam_cols = []
        line_terms = [x for x in self.terms if isinstance(x, LineDistance)]
        second_of = {id(term): s for term, s in zip(self.broken, seconds or [], strict=False)}
        sub, sub_a = self.subsample
        on = np.zeros(N, bool)
        on[::sub] = True
        for term, lmask in zip(line_terms, lam, strict=True):
            a, e = self.segments(term, second_of.get(id(term)))
            aq, eq = a @ Q.T, (e - a) @ Q.T
            w = term.weight * sc * sub
            lam_idx = np.flatnonzero(lmask & on)
            line_idx = np.flatnonzero(~lmask & on)
            if len(lam_idx):
                mu = new_cols(len(lam_idx))
                lam_cols.append(mu)
                soc_jobs.append(("seg", lam_idx, aq[lam_idx], eq[lam_idx], mu, w))
            if len(line_idx):
                soc_jobs.append(("line", line_idx, aq[line_idx], eq[line_idx], None, w))
        if lam_cols:
            mu = np.concatenate(lam_cols)
            m = len(mu)
            r0 = state["row"]
            add(r0 + np.arange(m), mu, -1.0)
            add(r0 + m + np.arange(m), mu, 1.0)
            bs.append(np.r_[np.zeros(m), np.ones(m)])
            cones.append(("nonneg", 2 * m, 1))
            state["row"] += 2 * m
        for kind, idx, aq, eq, mu, w in soc_jobs:
            m = len(idx)
            rc = new_cols(m, w)
            if kind == "seg":
                rr = state["row"] + 4 * np.arange(m)[:, None] + np.arange(4)
                add(rr[:, 0], rc, -1.0)
                add_lin(rr[:, 1:], idx, np.broadcast_to(np.eye(3), (m, 3, 3)), self.Gq)
                add(rr[:, 1:], np.repeat(mu[:, None], 3, 1), eq)
                bs.append(np.c_[np.zeros(m), self.xq[idx] - aq].ravel())
                cones.append(("soc", 4, m))
                state["row"] += 4 * m
            else:
                # group steps by segment direction: one normal basis each
                E = np.empty((m, 2, 3))
                keys, inv = np.unique(eq, axis=0, return_inverse=True)
                for k, key in enumerate(keys):
                    E[inv.ravel() == k] = _normal_basis(key)
                rr = state["row"] + 3 * np.arange(m)[:, None] + np.arange(3)
                add(rr[:, 0], rc, -1.0)
                add_lin(rr[:, 1:], idx, E, self.Gq)
                off = np.einsum("skd,sd->sk", E, self.xq[idx] - aq)
                bs.append(np.c_[np.zeros(m), off].ravel())
                cones.append(("soc", 3, m))
                state["row"] += 3 * m
        for term in self.terms:
            if isinstance(term, LineDistance):
                continue
            w = term.weight
            if isinstance(term, Acceleration):
                steps = np.arange(0, N, sub_a)
                point_cones(
                    steps,
                    np.zeros((len(steps), 3)),
                    sub_a * w / term.sample_time**2,
                    self.Gaq,
                    self.aq,
                )
            elif isinstance(term, TerminalGoal):
                point_cones(np.array([N - 1]), (term.goal @ Q.T)[None], w)
            elif isinstance(term, ViaPoint):
                step = t if term.step is None else term.step
                if not 0 <= step < N:
                    raise ValueError(f"ViaPoint.step={step} is outside 0..{N - 1}")
                if term.step is None:
                    state["via_row"] = state["row"]
                point_cones(np.array([step]), (term.point @ Q.T)[None], w, full=True)
            elif isinstance(term, PointDistance):
                point_cones(np.arange(N), np.broadcast_to(term.point @ Q.T, (N, 3)), w)
            elif isinstance(term, PathDistance):
                ref = np.asarray(term.reference, dtype=float)
                if ref.shape != (N, 3):
                    raise ValueError(f"PathDistance.reference has shape {ref.shape}")
                point_cones(np.arange(N), ref @ Q.T, w)
        nvar = state["col"]
        Am = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(state["row"], nvar),
        )
        Am.sum_duplicates()
        Am.sort_indices()
        bvec = np.concatenate(bs)
        qv = np.concatenate([self.lc * sc] + qlin)
        Pm = sp.csc_matrix(
            sp.triu(
                sp.block_diag([sp.csc_matrix(self.Pc * sc), sp.csc_matrix((nvar - n, nvar - n))])
            )
        )
        cl = []
        for kind, size, count in cones:
            if kind == "zero":
                cl.append(clarabel.ZeroConeT(size))
            elif kind == "nonneg":
                cl.append(clarabel.NonnegativeConeT(size))
            else:
                cl += [clarabel.SecondOrderConeT(size)] * count
        self._via_row = state.get("via_row")
        return Pm, qv, Am, bvec, cl

    def solve(self, t, seconds=None, lam=None):
        """Minimise the model at ``t``; returns ``theta``, the solver's objective (unscaled)."""
        if self.broken and seconds is None:
            seconds = self.split(t)
        nlines = sum(isinstance(x, LineDistance) for x in self.terms)
        if lam is None:
            lam = [self.default_lambda(t)] * nlines
        t0 = time.perf_counter()
        P, q, A, b, cones = self.build(t, seconds, lam)
        t1 = time.perf_counter()
        pattern = (
            A.shape,
            A.indptr.tobytes(),
            A.indices.tobytes(),
            P.indptr.tobytes(),
            P.indices.tobytes(),
            tuple(str(c) for c in cones),
        )
        updated = self._solver is not None and pattern == self._pattern
        if updated:
            solver = self._solver
            solver.update(q=q, A=A.data, b=b, P=P.data)
        else:
            solver = clarabel.DefaultSolver(P, q, A, b, cones, self._settings(self.options))
            self._solver, self._pattern = solver, pattern
        t2 = time.perf_counter()
        self.stats["updated"].append(updated)
        sol = solver.solve()
        if str(sol.status) != "Solved" and not self.options.get(
            "iterative_refinement_enable", True
        ):
            # the safe settings: refinement on, a fresh solver (and no reuse of this one)
            safe = {**self.options, "iterative_refinement_enable": True}
            solver = clarabel.DefaultSolver(P, q, A, b, cones, self._settings(safe))
            self._solver, self._pattern = None, None
            sol = solver.solve()
            self.stats["retried"] = self.stats.get("retried", 0) + 1
        t3 = time.perf_counter()
        st = self.stats
        st["status"].append(str(sol.status))
        st["iterations"].append(sol.iterations)
        st["build_times"].append(t1 - t0)
        st["setup_times"].append(t2 - t1)
        st["solve_times"].append(t3 - t2)
        st["lambda_steps"].append(int(sum(np.count_nonzero(x) for x in lam)))
        if str(sol.status) not in ("Solved", "AlmostSolved"):
            raise RuntimeError(f"Clarabel did not solve the convex problem at t*={t}: {sol.status}")
        v = np.array(sol.x[: self.n])
        obj = (sol.obj_val + self.c0 * self.scale) / self.scale
        st["objective"].append(obj)
        theta = self.theta(v)
        if self._via_row is not None:
            # the via cone's dual: dC/dt at fixed assignment, by the envelope theorem (the
            # passage moved along the path, X_t -> X_t + dt V_t, is a change of the cone's
            # constant by V_t): -z . V_t, unscaled. Only used to order the search.
            zv = np.array(sol.z[self._via_row + 1 : self._via_row + 4])
            X = self.problem.rollout(theta).X[0]
            Vq = (X[min(t + 1, self.N - 1)] - X[t]) @ self.Q.T
            self.slopes[t] = float(-zv @ Vq) / self.scale
        return theta, obj

    @staticmethod
    def _settings(options):
        s = clarabel.DefaultSettings()
        for k, v in options.items():
            setattr(s, k, v)
        return s

    def line_excess(self, theta, seconds, lam):
        """Per LineDistance term, the steps measured to their line whose projection falls
        outside the segment, and the total excess ``sum w (d_segment - d_line)`` there."""
        X = self.problem.rollout(theta).X[0]
        second_of = {id(term): s for term, s in zip(self.broken, seconds or [], strict=False)}
        out, total = [], 0.0
        for term, lmask in zip(
            [x for x in self.terms if isinstance(x, LineDistance)], lam, strict=True
        ):
            a, e = self.segments(term, second_of.get(id(term)))
            ab = e - a
            lamv = np.einsum("sd,sd->s", X - a, ab) / np.einsum("sd,sd->s", ab, ab)
            bad = (~lmask) & ((lamv < 0) | (lamv > 1))
            if bad.any():
                ax = X[bad] - a[bad]
                perp = ax - lamv[bad, None] * ab[bad]
                seg = ax - np.clip(lamv[bad], 0, 1)[:, None] * ab[bad]
                total += term.weight * float(
                    np.sum(np.linalg.norm(seg, axis=1) - np.linalg.norm(perp, axis=1))
                )
            out.append(bad)
        return out, total

    def solve_exact(self, t, seconds=None):
        """Solve at ``t`` with lines where allowed; steps whose projection falls outside get
        lambda and the problem is re-solved, until the line model is exact (module docstring,
        3). Returns theta, objective, lam."""
        if self.broken and seconds is None:
            seconds = self.split(t)
        nlines = sum(isinstance(x, LineDistance) for x in self.terms)
        lam = [self.default_lambda(t).copy() for _ in range(nlines)]
        for _ in range(20):
            theta, obj = self.solve(t, seconds, lam)
            bad, excess = self.line_excess(theta, seconds, lam)
            if excess <= LINE_TOLERANCE * abs(obj) or not any(b.any() for b in bad):
                return theta, obj, lam
            lam = [keep | b for keep, b in zip(lam, bad, strict=True)]
        raise RuntimeError("the line model did not settle")

    def _solve_at(self, t, seconds):
        return self.solve_exact(t, seconds)[:2]


# -- the search over t* -------------------------------------------------------------------------
def _parabola_vertex(a, b, c, fa, fb, fc) -> float | None:
    den = (b - a) * (fb - fc) - (b - c) * (fb - fa)
    if den == 0:
        return None
    return b - 0.5 * ((b - a) ** 2 * (fb - fc) - (b - c) ** 2 * (fb - fa)) / den


def _descend(
    f, lo, hi, start, values, prefer=None, max_evals=200, max_jump=16, many=None, on_round=None
):
    """From the steps ``start``, walk to an integer local minimum of ``f`` on ``lo..hi``.

    At the best step ``b`` so far: when neither neighbour is known, the one ``prefer(b)``
    (+1 or -1) names is evaluated first; when one is known, the other, unless the best and
    the two nearest known steps on the far side fit a convex parabola whose vertex lies
    further on (then a jump there, at most ``max_jump`` steps, twice that after a jump that
    landed lower, and so on: a long slope is crossed in a few jumps; the missing neighbour
    follows if the jump lands higher). Stops when both neighbours of the best step are
    evaluated and none is lower: ``b`` is then a local minimum on the integers.

    With ``many`` (``many(steps)`` values a list of steps at once, e.g. on two cores) each
    round values the step the serial walk takes and the one it would most likely take next:
    the other neighbour, or the step beyond the one it takes (after a jump, the step that
    continues the slope: the next parabola's third point). The stop rule is the same, so the
    walk still ends at a local minimum with both neighbours valued, in fewer rounds (not
    always at the serial walk's minimum on a wavy objective). ``on_round(values)`` is called
    after each round.
    """

    def value(steps):
        steps = [t for t in dict.fromkeys(steps) if lo <= t <= hi and t not in values]
        if many is None or len(steps) < 2:
            for t in steps:
                values[t] = f(t)
        else:
            values.update(zip(steps, many(steps), strict=True))
        if on_round is not None:
            on_round(values)

    value(list(start) + ([start[0] - 1] if many is not None and len(start) == 1 else []))
    streak = 0  # jumps in a row that landed lower
    while len(values) < max_evals:
        b = min(values, key=values.get)
        missing = [x for x in (b - 1, b + 1) if lo <= x <= hi and x not in values]
        if not missing:
            return values
        jumped, spare = False, None
        if len(missing) == 2:
            d = prefer(b) if prefer is not None else -1
            t, spare = b + d, b - d
        else:
            t = missing[0]
            d = t - b
            behind = sorted((x for x in values if (x - b) * d < 0), key=lambda x: abs(x - b))[:2]
            if len(behind) == 2:
                pts = sorted([behind[0], behind[1], b])
                fa, fb, fc = (values[x] for x in pts)
                v = _parabola_vertex(*pts, fa, fb, fc)
                # convex (positive curvature) and the vertex beyond b on the open side
                curv = (fc - fb) / (pts[2] - pts[1]) - (fb - fa) / (pts[1] - pts[0])
                if v is not None and np.isfinite(v) and curv > 0 and (v - b) * d > 1.5:
                    jump = int(min(round(abs(v - b)), max_jump * 2**streak))
                    cand = b + d * jump
                    if lo <= cand <= hi and cand not in values:
                        t, jumped = cand, True
            spare = t + d
        value([t] + ([spare] if many is not None else []))
        if jumped:  # the steps between jumps (a neighbour's) leave the streak as it is
            streak = streak + 1 if values[t] < values[b] else 0
    raise RuntimeError(f"the search over t* did not settle in {max_evals} solves")


def _clone(model):
    """A copy of ``model`` with a solver of its own (the maps shared, read only; the slopes
    shared, so that the search reads every copy's)."""
    m = copy.copy(model)
    m.stats = {k: [] for k in model.stats}
    m._solver, m._pattern, m.window_centre = None, None, None
    return m


def _threads(models, solutions, max_reassign):
    """``many(steps)`` for :func:`_descend`: step ``i`` of a round solved by ``models[i]``
    (a fixed assignment, so the same call gives the same numbers), in threads."""
    from concurrent.futures import ThreadPoolExecutor

    def one(m, t):
        solutions[t] = m.evaluate(t, max_reassign)
        return solutions[t][2]

    def many(steps):
        out = []
        for i in range(0, len(steps), len(models)):
            chunk = steps[i : i + len(models)]
            pool = ThreadPoolExecutor(len(chunk))
            try:
                out += list(pool.map(one, models[: len(chunk)], chunk))
            finally:
                # on an error or Ctrl-C, do not wait for the other solve: it ends on its own
                # (within a solve, some 0.3 s) and writes only into this search's dicts
                pool.shutdown(wait=False, cancel_futures=True)
        return out

    return many


def _coarse(model, grid, subsample):
    """The values at the steps ``grid`` of a cheap surrogate (every ``subsample[0]``-th step's
    line distance, every ``subsample[1]``-th step's acceleration, weights scaled up; the maps are
    ``model``'s): only to pick the basin the exact search starts in."""
    m = _clone(model)
    m.subsample, m.slopes = tuple(subsample), {}
    return {t: m.solve(t)[1] for t in grid}


def solve(
    problem: Problem,
    *,
    passage_step: int | None = None,
    n_coarse: int = 5,
    max_reassign: int = 10,
    solver_options: dict | None = None,
    workers: int = 1,
    callback=None,
) -> Optimum:
    """The optimum of ``problem``'s cost over its parameters, keeping its constraints.

    Parameters
    ----------
    problem : Problem
        The task: its cost (terms of :mod:`rcmskill.learning.costs`), its parameters
        ``theta`` and constraints ``A theta = b``.
    passage_step : int, optional
        Solve at this ``t*`` only (no scan); for a cost with a via point or a broken line.
    n_coarse : int
        Steps of the coarse grid of ``t*``, evenly inside ``0..n_steps - 1``, whose best is
        where the search starts (module docstring, 6).
    max_reassign : int
        Rounds of re-assignment at each ``t*`` for a broken line (:meth:`_Model.evaluate`);
        0 keeps the split at ``t*``.
    solver_options : dict, optional
        Clarabel settings over :data:`SOLVER_DEFAULTS`.
    workers : int
        Threads that solve steps of the search over ``t*`` side by side (Clarabel releases
        the GIL), each with its own copy of the model: 2 values the next two steps a walk may
        need in each round (:func:`_descend`), for an interactive view on two cores. 1, the
        default, is the serial walk every saved result is made with; 2 ends at a local
        minimum too, as a rule the same one, in fewer rounds.
    callback : callable, optional
        ``callback(passage_step, convex_cost, theta)`` with the best step so far after each
        round of the search over ``t*`` (not called without a search): to show the search as
        it goes; an exception it raises stops the search (how a newer choice in an
        interactive view cancels an older one).

    Returns
    -------
    Optimum
        ``cost`` is ``problem.costs(theta)``, the project's own cost at the returned
        parameters; ``convex_cost`` the convex objective there, an upper bound that is tight
        when the path passes the via point at a sample and every step is measured to its
        nearer segment.

    Raises
    ------
    ValueError
        For a cost term this module cannot write as a cone (named), more than one ViaPoint
        without a step, inconsistent constraints, or settings out of range.
    RuntimeError
        When Clarabel fails on one of the convex problems (the ``t*`` and status named).

    Examples
    --------
    >>> skill = learn_skill(demos.synthesize(seed=0))  # doctest: +SKIP
    >>> opt = solve(new_problem(skill))       # doctest: +SKIP
    >>> opt.cost, opt.passage_step, opt.n_solves  # doctest: +SKIP
    (1440782.89..., 498, 4)
    """
    start_time = time.perf_counter()
    if not (isinstance(workers, (int, np.integer)) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    model, solutions, evaluate = _begin(
        _Model, problem, passage_step, n_coarse, max_reassign, solver_options
    )
    N = model.N
    clones = [_clone(model) for _ in range(int(workers) - 1)]

    def prefer(t):
        """The neighbour the first-order model says is lower: the via dual's slope plus the
        change of the split (step t+1 to segment a-p, or step t to p-b)."""
        slope = model.slopes.get(t)
        if slope is None or not model.broken:
            return -1 if slope is None or slope > 0 else 1
        X = problem.rollout(solutions[t][0]).X[0]
        L = model.broken[0]
        after, here = X[min(t + 1, N - 1)], X[t]
        up = slope + L.weight * float(
            distance_to_segment(after, L.start, L.through)
            - distance_to_segment(after, L.through, L.end)
        )
        down = -slope + L.weight * float(
            distance_to_segment(here, L.through, L.end)
            - distance_to_segment(here, L.start, L.through)
        )
        return 1 if up < down else -1

    coarse_values: dict = {}
    fixed = _unscanned(model, passage_step, evaluate)
    if fixed is not None:
        best, steps = fixed
    else:
        grid = [int(round(x)) for x in np.linspace(0, N - 1, n_coarse + 2)[1:-1]]
        many = _threads([model, *clones], solutions, max_reassign) if clones else None
        if N >= SURROGATE_STEPS:
            coarse_values = _coarse(model, grid, (100, 10))
            start, values = [min(coarse_values, key=coarse_values.get)], {}
        elif many is not None:  # exactly valued, side by side
            grid = list(dict.fromkeys(grid))  # each once (a short movement repeats grid steps)
            values = dict(zip(grid, many(grid), strict=True))
            start = [min(values, key=values.get)]
        else:  # exactly valued: the search starts from the best of them
            values = {t: evaluate(t) for t in grid}
            start = [min(values, key=values.get)]

        def on_round(values):
            if callback is not None:
                b = min(values, key=values.get)
                callback(b, values[b], solutions[b][0])

        values = _descend(
            evaluate, 0, N - 1, start, values, prefer=prefer, many=many, on_round=on_round
        )
        best = min(values, key=values.get)
        steps = np.array(list(values), dtype=int)
    for clone in clones:  # one report of every solve (the main copy's first, then each clone's)
        for k, v in clone.stats.items():
            model.stats[k] = model.stats.get(k, 0 if np.isscalar(v) else []) + v
    solver = {
        **{k: np.asarray(v) for k, v in model.stats.items()},
        "name": "CLARABEL",
        "objective": solutions[best][1],
        "rotated": model.rotated,
        "affine_error": model.affine_error,
        "coarse_surrogate": coarse_values,
    }
    return _finish(problem, model, solutions, best, steps, solver, start_time)


def _begin(model_class, problem, passage_step, n_coarse, max_reassign, solver_options):
    """The arguments of :func:`solve` checked; the problem's model, the dict of its solutions
    by ``t*``, and the function that solves at a ``t*`` (into the dict; its convex cost)."""
    _check_arguments(problem, n_coarse, max_reassign)
    model = model_class(problem, dict(solver_options or {}))
    _check_passage_step(model, passage_step, problem.dmp.n_steps)
    solutions: dict = {}

    def evaluate(t):
        solutions[t] = model.evaluate(t, max_reassign)
        return solutions[t][2]

    return model, solutions, evaluate


def _check_arguments(problem, n_coarse, max_reassign) -> None:
    """Refuse what :func:`solve` cannot take (the argument named)."""
    if not isinstance(problem, Problem):
        raise ValueError(
            f"problem must be a rcmskill.learning.problem.Problem, got {type(problem)!r}"
        )
    for term in problem.cost.terms:
        if not isinstance(term, TERMS):
            raise ValueError(
                f"cost term {type(term).__name__} is not one the optimum can write as a "
                f"cone; known: {', '.join(t.__name__ for t in TERMS)}"
            )
    if not (isinstance(n_coarse, (int, np.integer)) and n_coarse >= 1):
        raise ValueError(f"n_coarse must be an integer >= 1, got {n_coarse!r}")
    if not (isinstance(max_reassign, (int, np.integer)) and max_reassign >= 0):
        raise ValueError(f"max_reassign must be an integer >= 0, got {max_reassign!r}")


def _check_passage_step(model, passage_step, n_steps: int) -> None:
    if passage_step is None:
        return
    if not model.scanned:
        raise ValueError(
            "passage_step given, but the cost has no ViaPoint without a step and no "
            "broken LineDistance"
        )
    if not (isinstance(passage_step, (int, np.integer)) and 0 <= passage_step < n_steps):
        raise ValueError(f"passage_step={passage_step!r} is outside 0..{n_steps - 1}")


def _unscanned(model, passage_step, evaluate):
    """``(best, steps)`` where no scan over ``t*`` is needed (no free via point or broken line,
    or ``passage_step`` given), its one problem evaluated; None else."""
    if not model.scanned:
        evaluate(None)
        return None, np.array([-1])
    if passage_step is not None:
        evaluate(int(passage_step))
        return int(passage_step), np.array([int(passage_step)])
    return None


def _finish(problem, model, solutions, best, steps, solver, start_time) -> Optimum:
    """The :class:`Optimum` of the scan's ``solutions`` (t* -> (theta, objective, convex cost,
    segments, rounds)) at ``best``, measured with the project's own cost."""
    theta, _, convex, segments, _ = solutions[best]
    reassigned = 0
    if model.broken:
        reassigned = sum(
            int(np.count_nonzero(s != c)) for s, c in zip(segments, model.split(best), strict=True)
        )
    r = problem.rollout(theta)
    breakdown = {k: float(v[0]) for k, v in problem.cost.breakdown(r).items()}
    breakdown["control"] = float(problem.control_cost(theta)[0])
    residual = float(np.abs(model.A @ theta - model.b).max()) if len(model.A) else 0.0
    if hasattr(model, "model_error"):
        solver["model_error"] = model.model_error(theta)
    return Optimum(
        cost=float(problem.costs(theta, r)[0]),
        theta=theta,
        path=r.X[0].copy(),
        passage_step=best,
        convex_cost=convex,
        scan_steps=steps,
        scan_costs=np.array([solutions[None if t < 0 else int(t)][2] for t in steps]),
        scan_rounds=np.array([solutions[None if t < 0 else int(t)][4] for t in steps]),
        reassigned=reassigned,
        control_cost=breakdown["control"],
        breakdown=breakdown,
        constraint_residual=residual,
        solve_time=time.perf_counter() - start_time,
        solver=solver,
    )
