"""Inverse kinematics of the tip and the tool axis: damped least squares on PyBullet's Jacobian."""

from __future__ import annotations

import numpy as np

from .model import RobotModel
from .model import pybullet as p
from .planning import _unit

__all__ = ["solve_ik", "start_posture"]


def solve_ik(
    model: RobotModel,
    tips: np.ndarray,
    axes: np.ndarray,
    q0: np.ndarray,
    *,
    damping: float = 1e-3,
    iterations: int = 8,
    tol: float = 1e-6,
    fail_tol: float = 1e-4,
    null_gain: float = 0.02,
    q_rest: np.ndarray | None = None,
) -> np.ndarray:
    """Joint angles that put the tip on each target with the tool along each axis.

    Damped least squares on the 6-row task (tip position, tool axis), warm-started from the
    previous sample; each step is clamped to the joint limits. Once per sample a step in the null
    space of the task pulls towards ``q_rest`` and away from the limits. A sample gets up to
    ``50 * iterations`` steps (the first ``200 * iterations``).

    Parameters
    ----------
    model : RobotModel
        The arm (its joint state is overwritten).
    tips : ndarray, shape (n, 3)
        Tip targets, m.
    axes : ndarray, shape (n, 3)
        Unit tool axes (flange to tip).
    q0 : ndarray, shape (7,)
        Start of the search for the first sample, rad.
    damping : float
        Damping of the least squares (units of the Jacobian's singular values).
    iterations : int
        Scale of the number of steps a sample may take (a warm-started sample takes one to three).
    tol, fail_tol : float
        Converged when the tip is within ``tol`` m and the axis within ``tol`` rad; a sample
        whose best solution is farther than ``fail_tol`` (m or rad) raises. PyBullet computes in
        single precision: ``tol`` much below 1e-6 is not reached.
    null_gain : float
        Gain of the null-space term, per sample.
    q_rest : ndarray, shape (7,), optional
        Preferred posture (default ``q0``).

    Returns
    -------
    q : ndarray, shape (n, 7)

    Raises
    ------
    ValueError
        If a target is out of reach within the joint limits: names the sample and how far the
        best solution found leaves the tip from it.
    """
    tips, axes = np.asarray(tips, dtype=float), _unit(np.asarray(axes, dtype=float))
    if tips.ndim != 2 or tips.shape[1] != 3 or axes.shape != tips.shape:
        raise ValueError(f"tips and axes must have shape (n, 3), got {tips.shape}, {axes.shape}")
    if np.shape(q0) != (len(model.joints),):
        raise ValueError(f"q0 must have shape ({len(model.joints)},), got {np.shape(q0)}")
    lo, hi = model.q_limits[:, 0] + 1e-6, model.q_limits[:, 1] - 1e-6
    q = np.clip(np.asarray(q0, dtype=float), lo, hi)
    q_rest = q.copy() if q_rest is None else np.asarray(q_rest, dtype=float)
    span, tol2 = hi - lo, tol * tol
    damp, zero = (damping**2) * np.eye(6), [0.0] * 7
    body, tip, client = model.body, model.tip, model.client
    out = np.empty((len(tips), 7))
    for k, (t, a) in enumerate(zip(tips.tolist(), axes.tolist(), strict=True)):
        for it in range(iterations * (50 if k else 200)):
            ql = q.tolist()
            model.set_q(ql)
            pos, u = model._tip()
            e = np.array(
                (t[0] - pos[0], t[1] - pos[1], t[2] - pos[2], a[0] - u[0], a[1] - u[1], a[2] - u[2])
            )
            if e[:3] @ e[:3] < tol2 and e[3:] @ e[3:] < tol2:
                break
            lin, ang = p.calculateJacobian(
                body, tip, (0.0, 0.0, 0.0), ql, zero, zero, physicsClientId=client
            )
            J = np.array((*lin, *ang))
            # the axis moves as du = omega x u = -[u]x omega
            J[3:] = np.array(((0.0, u[2], -u[1]), (-u[2], 0.0, u[0]), (u[1], -u[0], 0.0))) @ J[3:]
            JJt = J @ J.T + damp
            if it == 0 and null_gain:
                # once per sample, in the null space: towards q_rest, away from the limits
                pinv = J.T @ np.linalg.inv(JJt)
                # (the push starts within 10 % of a joint's range from its limit)
                near_lo = np.maximum(0.1 - (q - lo) / span, 0.0)
                near_hi = np.maximum(0.1 - (hi - q) / span, 0.0)
                dq0 = null_gain * ((q_rest - q) + 10.0 * span * (near_lo**2 - near_hi**2))
                dq = pinv @ e + dq0 - pinv @ (J @ dq0)
            else:
                dq = J.T @ np.linalg.solve(JJt, e)
            q = np.minimum(np.maximum(q + dq, lo), hi)
        else:
            pos, u = model.tip_pose(q)
            dist, ang_err = np.linalg.norm(t - pos), np.linalg.norm(a - u)
            if dist > fail_tol or ang_err > fail_tol:
                raise ValueError(
                    f"sample {k}: target {np.round(t, 4).tolist()} is out of reach; the "
                    f"nearest solution found leaves the tip {dist * 1e3:.1f} mm from it and the "
                    f"tool axis {np.degrees(ang_err):.2f} deg off"
                )
        out[k] = q
    return out


def start_posture(model: RobotModel, tip: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """An elbow-up posture that puts the tip at ``tip`` with the tool along ``axis``.

    :func:`solve_ik` from eight seeds (the base turned towards the tip; shoulder, elbow and
    wrist bent either way); of the solutions, the one with the highest elbow, plus a tenth of
    its smallest distance from a joint limit (rad), is kept.

    Parameters
    ----------
    model : RobotModel
        The arm (its joint state is overwritten).
    tip, axis : ndarray, shape (3,)
        The first sample's tip target (m) and unit tool axis.

    Returns
    -------
    q : ndarray, shape (7,)

    Raises
    ------
    ValueError
        If no seed reaches the target (as :func:`solve_ik` does).
    """
    azimuth = np.arctan2(tip[1], tip[0])
    best, best_score = None, -np.inf
    for s2 in (0.6, -0.6):
        for s4 in (1.2, -1.2):
            for s6 in (0.8, -0.8):
                seed = np.array([azimuth, s2, 0.0, s4, 0.0, s6, 0.0])
                try:
                    q = solve_ik(model, tip[None], axis[None], seed, null_gain=0.0)[0]
                except ValueError:
                    continue
                model.set_q(q)
                elbow = p.getLinkState(
                    model.body,
                    model.elbow,
                    computeForwardKinematics=1,
                    physicsClientId=model.client,
                )[4][2]
                margin = np.min(np.minimum(q - model.q_limits[:, 0], model.q_limits[:, 1] - q))
                score = elbow + 0.1 * margin
                if score > best_score:
                    best, best_score = q, score
    if best is None:
        q = np.array([azimuth, 0.6, 0.0, 1.2, 0.0, 0.8, 0.0])
        solve_ik(model, tip[None], axis[None], q, null_gain=0.0)  # raises with the distance
    return best
