"""The robot: an arm with a straight tool that follows a tip path through a remote centre of motion.

Figs. 10-11 of the paper. The tip follows the learned path; once it is past the incision the shaft
passes through the RCM point, so the tool axis is the line from the RCM to the tip, and before that
the tool is already aimed at the incision (METHOD.md, "Robot"). The joint path is found by damped
least squares on PyBullet's Jacobian and then executed with physics (joint position control,
gravity on) in DIRECT mode, in a scene of a table and a phantom abdomen whose upper wall has a
port at the RCM.

Two arms: ``"lwr4plus"``, the paper's KUKA LWR4+ (``data/lwr4plus.urdf``, written for this project),
and ``"iiwa"``, the KUKA LBR iiwa of ``pybullet_data``. The tool is appended to either URDF at load
time, so the shaft and its tip are links of the robot.
"""

from __future__ import annotations

import contextlib
import gc
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data

from .geometry import closest_approach
from .scene import TABLE_TOP, phantom_boxes

__all__ = [
    "ROBOTS",
    "RobotModel",
    "RobotRun",
    "bullet",
    "build_scene",
    "check_options",
    "key_samples",
    "load_robot",
    "rcm_axes",
    "render",
    "run",
    "solve_ik",
]

_DATA = Path(__file__).resolve().parent / "data"
_IIWA = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"

#: Per arm: URDF, the link the tool is mounted on, the flange's offset along that link's z (m),
#: and the joint torques of the position controller (N m; LWR4+ rated torques, iiwa URDF effort).
ROBOTS = {
    "lwr4plus": dict(
        urdf=_DATA / "lwr4plus.urdf",
        mount="lwr_flange",
        offset=0.0,
        forces=(176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0),
    ),
    "iiwa": dict(
        urdf=_IIWA,
        mount="lbr_iiwa_link_7",
        offset=0.045,  # LBR iiwa media flange: 0.126 m from A6
        forces=(300.0,) * 7,
    ),
}

_TOOL = """
  <joint name="tool_mount" type="fixed">
    <parent link="{mount}"/><child link="tool_shaft"/><origin xyz="0 0 {offset}" rpy="0 0 0"/>
  </joint>
  <link name="tool_shaft">
    <inertial><origin xyz="0 0 {half}"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{ixx}" iyz="0" izz="{izz}"/></inertial>
    <visual><origin xyz="0 0 {half}"/><geometry><cylinder radius="{radius}" length="{length}"/>
      </geometry><material name="tool_steel"><color rgba="0.8 0.8 0.85 1"/></material></visual>
    <collision><origin xyz="0 0 {half}"/><geometry><capsule radius="{radius}" length="{core}"/>
      </geometry></collision>
  </link>
  <joint name="tool_tip_joint" type="fixed">
    <parent link="tool_shaft"/><child link="tool_tip"/><origin xyz="0 0 {length}" rpy="0 0 0"/>
  </joint>
  <link name="tool_tip">
    <inertial><origin xyz="0 0 0"/><mass value="1e-4"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/></inertial>
  </link>
</robot>"""


@contextlib.contextmanager
def bullet() -> Iterator[int]:
    """A PyBullet client in DIRECT mode with gravity on, disconnected on exit.

    Yields
    ------
    client : int
        The physics client id.
    """
    client = p.connect(p.DIRECT)
    try:
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=client)
        yield client
    finally:
        p.disconnect(physicsClientId=client)


@dataclass
class RobotModel:
    """An arm with the tool loaded into a PyBullet client.

    Attributes
    ----------
    client, body : int
        Physics client and body id.
    joints : list of int, length 7
        The revolute joints, base to flange.
    tip, shaft : int
        Link indices of the tool tip frame (origin at the tip, z along the shaft towards the tip)
        and of the shaft.
    q_limits : ndarray, shape (7, 2)
        Lower and upper joint limits, rad.
    qd_limits : ndarray, shape (7,)
        Joint speed limits of the URDF, rad/s (not enforced by the simulation).
    forces : ndarray, shape (7,)
        Joint torques for the position controller, N m.
    """

    client: int
    body: int
    joints: list[int]
    tip: int
    shaft: int
    q_limits: np.ndarray
    qd_limits: np.ndarray
    forces: np.ndarray
    elbow: int = 3

    def set_q(self, q: np.ndarray | list[float]) -> None:
        """Reset the joints to ``q`` (shape (7,)), without physics."""
        p.resetJointStatesMultiDof(
            self.body, self.joints, [[x] for x in q], physicsClientId=self.client
        )

    def tip_pose(self, q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Tip position and tool axis (unit, shape (3,) each), at ``q`` or at the current state."""
        if q is not None:
            self.set_q(q)
        pos, axis = self._tip()
        return np.array(pos), np.array(axis)

    def _tip(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        s = p.getLinkState(
            self.body, self.tip, computeForwardKinematics=1, physicsClientId=self.client
        )
        x, y, z, w = s[5]  # the tip frame's z axis, from its quaternion
        return s[4], (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))


def _check_tool(robot: str, tool_length: float, tool_diameter: float) -> None:
    if robot not in ROBOTS:
        raise ValueError(f"robot must be one of {sorted(ROBOTS)}, got {robot!r}")
    if not (np.isfinite(tool_length) and 0.0 < tool_length <= 1.0):
        raise ValueError(f"tool_length must be in (0, 1] m, got {tool_length}")
    if not (np.isfinite(tool_diameter) and 0.0 < tool_diameter <= 0.05):
        raise ValueError(f"tool_diameter must be in (0, 0.05] m, got {tool_diameter}")


#: Side of the phantom's square port, m (the default of :func:`run`).
PORT_WIDTH = 0.025


def check_options(
    *,
    robot: str,
    tool_length: float,
    tool_diameter: float,
    rate: float,
    substeps: int,
    port_width: float = PORT_WIDTH,
) -> None:
    """Refuse a bad robot setting, naming it (the checks :func:`run` makes before it starts).

    Parameters are those of :func:`run`.

    Raises
    ------
    ValueError
        Naming the setting and what it must be.
    """
    _check_tool(robot, tool_length, tool_diameter)
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"rate must be positive, got {rate}")
    if int(substeps) != substeps or substeps < 1:
        raise ValueError(f"substeps must be a positive integer, got {substeps}")
    if tool_diameter >= port_width:
        raise ValueError(
            f"tool_diameter {tool_diameter} must be smaller than port_width {port_width}"
        )


def load_robot(
    client: int,
    robot: str = "lwr4plus",
    *,
    tool_length: float = 0.25,
    tool_diameter: float = 0.006,
) -> RobotModel:
    """Load an arm with a straight tool of the given size, base at the origin.

    Parameters
    ----------
    client : int
        PyBullet client (see :func:`bullet`).
    robot : {"lwr4plus", "iiwa"}
        Which arm.
    tool_length, tool_diameter : float
        Shaft length from the flange to the tip and its diameter, m.

    Returns
    -------
    model : RobotModel
    """
    _check_tool(robot, tool_length, tool_diameter)
    spec = ROBOTS[robot]
    text = Path(spec["urdf"]).read_text()
    # the iiwa's meshes are relative to its own folder; the URDF is loaded from a temp folder
    text = text.replace('filename="meshes/', f'filename="{Path(spec["urdf"]).parent}/meshes/')
    r, mass = tool_diameter / 2.0, 0.05 * tool_length / 0.25  # a 0.25 m shaft with grip: 50 g
    tool = _TOOL.format(
        mount=spec["mount"],
        offset=spec["offset"],
        half=tool_length / 2.0,
        length=tool_length,
        core=tool_length - 2.0 * r,
        radius=r,
        mass=mass,
        ixx=mass * (3 * r * r + tool_length**2) / 12.0,
        izz=mass * r * r / 2.0,
    )
    head, _, _ = text.rpartition("</robot>")
    with tempfile.TemporaryDirectory() as tmp:
        urdf = Path(tmp) / f"{robot}_tool.urdf"
        urdf.write_text(head + tool + "\n")
        body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
    info = [
        p.getJointInfo(body, j, physicsClientId=client)
        for j in range(p.getNumJoints(body, physicsClientId=client))
    ]
    joints = [i[0] for i in info if i[2] == p.JOINT_REVOLUTE]
    links = {i[12].decode(): i[0] for i in info}
    return RobotModel(
        client=client,
        body=body,
        joints=joints,
        tip=links["tool_tip"],
        shaft=links["tool_shaft"],
        q_limits=np.array([info[j][8:10] for j in joints]),
        qd_limits=np.array([info[j][11] for j in joints]),
        forces=np.asarray(spec["forces"]),
    )


def build_scene(
    client: int,
    rcm: np.ndarray,
    goal: np.ndarray,
    *,
    port_width: float = 0.025,
    cutaway: bool = False,
) -> dict[str, int]:
    """A table and a phantom abdomen whose upper wall has a square port at the RCM.

    The phantom is a closed box of walls 1 cm thick standing on the table (top at z = 0); its
    upper wall is centred on the RCM height and has a square hole of side ``port_width`` around
    the RCM; its footprint covers the RCM and the goal with 8 cm to spare (at least 24 x 20 cm).

    Parameters
    ----------
    client : int
        PyBullet client.
    rcm, goal : ndarray, shape (3,)
        The incision and the target inside the cavity, m.
    port_width : float
        Side of the port, m.
    cutaway : bool
        Leave out the visual (not the collision) of the wall facing +y, so a camera there sees
        inside.

    Returns
    -------
    bodies : dict
        ``{"table": id, "phantom": id}``.
    """
    a, b = phantom_boxes(rcm, goal, port_width)
    ext, mid = ((b - a) / 2.0).tolist(), ((a + b) / 2.0).tolist()
    shown = [i for i in range(len(a)) if not (cutaway and i == 3)]  # box 3: the +y wall
    col = p.createCollisionShapeArray(
        [p.GEOM_BOX] * len(a),
        halfExtents=ext,
        collisionFramePositions=mid,
        physicsClientId=client,
    )
    vis = p.createVisualShapeArray(
        [p.GEOM_BOX] * len(shown),
        halfExtents=[ext[i] for i in shown],
        visualFramePositions=[mid[i] for i in shown],
        rgbaColors=[[0.93, 0.72, 0.65, 1.0]] * len(shown),
        physicsClientId=client,
    )
    phantom = p.createMultiBody(0.0, col, vis, physicsClientId=client)
    t_half, t_mid = [0.7, 0.6, 0.02], [-0.3, 0.3, TABLE_TOP - 0.02]
    table = p.createMultiBody(
        0.0,
        p.createCollisionShape(p.GEOM_BOX, halfExtents=t_half, physicsClientId=client),
        p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=t_half,
            rgbaColor=[0.55, 0.45, 0.35, 1.0],
            physicsClientId=client,
        ),
        basePosition=t_mid,
        physicsClientId=client,
    )
    return {"table": table, "phantom": phantom}


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-300)


def rcm_axes(
    path: np.ndarray,
    rcm: np.ndarray,
    *,
    aim: float = 0.03,
    near: float = 5e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """The desired tool axis along a tip path, and which samples are past the incision.

    Past the incision the axis is the unit vector from the RCM to the tip, so the shaft passes
    through the RCM. Over the last ``aim`` metres of path before the incision the tool is aimed at
    it (the unit vector from the tip to the RCM), so the tip enters along the shaft; before that
    the axis turns gradually (smoothstep in arc length from the path's start) from the orientation
    it has at the passage to that aim. For a smooth path through the RCM both rules turn the axis
    at the same rate at the passage. Where they are ill-defined, within ``r = max(near,
    5 * miss)`` of the passage (``miss``: the path's closest approach to the RCM), the axis turns
    linearly in arc length from the one to the other. Nothing turns abruptly.

    Parameters
    ----------
    path : ndarray, shape (n_steps, 3)
        Tip path, m.
    rcm : ndarray, shape (3,)
        The RCM point, m.
    aim, near : float
        Arc length before the passage over which the tool is aimed at the RCM, and the smallest
        radius of the passage zone, m.

    Returns
    -------
    axes : ndarray, shape (n_steps, 3)
        Unit tool axes (pointing from the flange to the tip).
    inserted : ndarray of bool, shape (n_steps,)
        True for the samples after the path's closest approach to the RCM.
    """
    X, c = np.asarray(path, dtype=float), np.asarray(rcm, dtype=float)
    miss, index = closest_approach(X, c)
    r = max(near, 5.0 * float(miss))
    inserted = np.arange(len(X)) > index
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))]
    to_go = s[index] - s  # arc length left to the passage
    axes = _unit(np.where(inserted[:, None], X - c, c - X))
    before, after = ~inserted & (to_go > r), inserted & (np.linalg.norm(X - c, axis=1) >= r)
    if not (before.any() and after.any()):
        # the path never passes the incision: aim at it throughout (held where the tip is on it)
        valid = np.linalg.norm(X - c, axis=1) > 1e-9
        if valid.any() and not valid.all():
            last = np.maximum.accumulate(np.where(valid, np.arange(len(X)), -1))
            axes = axes[np.where(last >= 0, last, np.flatnonzero(valid)[0])]
        return axes, inserted
    k0, k1 = np.flatnonzero(before)[-1], np.flatnonzero(after)[0]
    if to_go[0] > aim:
        t = np.clip(-(to_go[~inserted] - to_go[0]) / (to_go[0] - aim), 0.0, 1.0)[:, None]
        w = t * t * (3.0 - 2.0 * t)
        axes[~inserted] = _unit((1.0 - w) * axes[k1] + w * axes[~inserted])
    zone = slice(k0 + 1, k1)
    w = ((s[zone] - s[k0]) / max(s[k1] - s[k0], 1e-12))[:, None]
    turned = (1.0 - w) * axes[k0] + w * axes[k1]
    ok = np.linalg.norm(turned, axis=1, keepdims=True) > 1e-6
    axes[zone] = _unit(np.where(ok, turned, axes[k1]))
    return axes, inserted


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


def _start_posture(model: RobotModel, tip: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """An elbow-up posture for the first sample, chosen among a few seeds."""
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


@dataclass
class RobotRun:
    """What a robot run recorded (sample ``k`` is time ``k / rate``).

    Attributes
    ----------
    tip_planned, tip_executed : ndarray, shape (n, 3)
        Tip path asked for, and the simulated tip after each sample's last physics step, m.
    tool_axis, axis_planned : ndarray, shape (n, 3)
        Executed and planned unit tool axes (flange to tip), base frame.
    inserted : ndarray of bool, shape (n,)
        Tip past the incision (after the path's closest approach to the RCM).
    rcm : ndarray, shape (3,)
        The RCM point, m.
    q, q_planned : ndarray, shape (n, 7)
        Executed and planned joint angles, rad.
    q_limits : ndarray, shape (7, 2)
        Joint limits, rad.
    qd_limits : ndarray, shape (7,)
        Joint speed limits of the URDF, rad/s.
    torques, torque_limits : ndarray, shape (n, 7) and (7,)
        Joint torques the position controller applied, and their limits, N m.
    link_poses : ndarray, shape (n, n_links, 7)
        World position and quaternion (x, y, z, w) of every link frame.
    contacts, shaft_contacts : ndarray of int, shape (n,)
        Contact points with the phantom or table per sample, by links other than the shaft (the
        base, bolted to the table, does not collide with it), and by the shaft.
    ik_time, wall_time : float
        Seconds spent in the inverse kinematics and in the simulation loop.
    """

    robot: str
    tool_length: float
    tool_diameter: float
    port_width: float
    rate: float
    tip_planned: np.ndarray
    tip_executed: np.ndarray
    tool_axis: np.ndarray
    axis_planned: np.ndarray
    inserted: np.ndarray
    rcm: np.ndarray
    q: np.ndarray
    q_planned: np.ndarray
    q_limits: np.ndarray
    qd_limits: np.ndarray = field(repr=False)
    torques: np.ndarray = field(repr=False)
    torque_limits: np.ndarray = field(repr=False)
    link_poses: np.ndarray = field(repr=False)
    contacts: np.ndarray = field(repr=False)
    shaft_contacts: np.ndarray = field(repr=False)
    ik_time: float = 0.0
    wall_time: float = 0.0

    def shaft_rcm_distance(self) -> np.ndarray:
        """Distance of the executed shaft (flange to tip) from the RCM, m, shape (n,)."""
        # the RCM projected on each shaft, clipped to the shaft (tip minus along the axis)
        back = np.clip(
            np.sum((self.tip_executed - self.rcm) * self.tool_axis, axis=1), 0.0, self.tool_length
        )
        closest = self.tip_executed - back[:, None] * self.tool_axis
        return np.linalg.norm(closest - self.rcm, axis=1)

    def shaft_segments(self, samples: Sequence[int]) -> np.ndarray:
        """The executed shaft at chosen samples: tip and flange end, shape (len(samples), 2, 3)."""
        k = np.asarray(samples, dtype=int)
        tip = self.tip_executed[k]
        return np.stack([tip, tip - self.tool_length * self.tool_axis[k]], axis=1)

    def metrics(self) -> dict[str, float | int]:
        """What a surgeon would ask, as plain numbers.

        Returns
        -------
        metrics : dict
            ``tip_rms_mm``, ``tip_max_mm`` (executed against planned tip), ``shaft_rcm_max_mm``
            (largest distance of the shaft from the RCM while inserted), ``joint_margin_deg``
            (smallest distance of an executed joint from its limit), ``contacts`` (samples in
            which anything but the shaft touched the phantom or table), ``shaft_contacts``
            (samples in which the shaft touched them), ``realtime_factor`` (simulated time over
            wall time of the simulation loop), ``ik_ms_per_sample`` (the IK's time per sample),
            ``joint_speed_max_deg_s`` and ``joint_speed_ratio`` (the largest executed joint speed,
            and the largest ratio of a joint's speed to its URDF limit).
        """
        err = np.linalg.norm(self.tip_executed - self.tip_planned, axis=1)
        d = self.shaft_rcm_distance()[self.inserted]
        margin = np.minimum(self.q - self.q_limits[:, 0], self.q_limits[:, 1] - self.q)
        n, qd = len(err), np.abs(np.diff(self.q, axis=0)) * self.rate
        return {
            "tip_rms_mm": float(np.sqrt(np.mean(err**2)) * 1e3),
            "tip_max_mm": float(err.max() * 1e3),
            "shaft_rcm_max_mm": float(d.max() * 1e3) if d.size else 0.0,
            "joint_margin_deg": float(np.degrees(margin.min())),
            "contacts": int(np.count_nonzero(self.contacts)),
            "shaft_contacts": int(np.count_nonzero(self.shaft_contacts)),
            "realtime_factor": float(n / self.rate / self.wall_time),
            "ik_ms_per_sample": float(self.ik_time / n * 1e3),
            "joint_speed_max_deg_s": float(np.degrees(qd.max())),
            "joint_speed_ratio": float((qd / self.qd_limits).max()),
        }


def _check_path(path: np.ndarray, rcm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    X, c = np.asarray(path, dtype=float), np.asarray(rcm, dtype=float)
    if X.ndim != 2 or X.shape[1] != 3 or len(X) < 2:
        raise ValueError(f"path must have shape (n_steps >= 2, 3), got {X.shape}")
    if c.shape != (3,):
        raise ValueError(f"rcm must have shape (3,), got {c.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(c))):
        raise ValueError("path and rcm must be finite")
    return X, c


def run(
    path: np.ndarray,
    rcm: np.ndarray,
    *,
    robot: str = "lwr4plus",
    tool_length: float = 0.25,
    tool_diameter: float = 0.006,
    rate: float = 50.0,
    substeps: int = 20,
    port_width: float = PORT_WIDTH,
    port_tolerance: float = 0.005,
    solver_iterations: int = 10,
    position_gain: float = 1.0,
    velocity_gain: float = 1.0,
    q0: np.ndarray | None = None,
) -> RobotRun:
    """Execute a tip path through an RCM on a simulated arm.

    Solves the RCM-constrained inverse kinematics for every sample (:func:`rcm_axes`,
    :func:`solve_ik`), then runs the physics in DIRECT mode with gravity: ``substeps`` physics
    steps of ``1 / (rate * substeps)`` s per sample, each after a joint-position command
    (``setJointMotorControlArray``, POSITION_CONTROL, the arm's joint torques) on the line from the
    previous sample's joint angles to this one's, with that line's velocity; the last substep's
    set point is the sample's own. Tracking is measured at the samples.

    Parameters
    ----------
    path : ndarray, shape (n_steps, 3)
        Tip path in the base frame, m, one sample per ``1 / rate`` s.
    rcm : ndarray, shape (3,)
        The incision, m; the phantom's port is built there.
    robot : {"lwr4plus", "iiwa"}
        Which arm.
    tool_length, tool_diameter : float
        The shaft, m.
    rate : float
        Sample rate of the path, Hz: the default plays a 1000-sample path in 20 s (at the
        demonstrations' 1 kHz the joints of the LWR4+ would need more than their torques).
    substeps : int
        Physics steps per sample (the default: 1 kHz physics at 50 Hz).
    port_width : float
        Side of the square port, m (2.5 cm leaves a 6 mm shaft 3 mm at 45 deg through the 1 cm
        wall).
    port_tolerance : float
        How close the path must come to the RCM, m.
    solver_iterations : int
        PyBullet constraint-solver iterations per step.
    position_gain, velocity_gain : float
        PyBullet's position-control gains; with both 1 the servo reaches each set point in one
        physics step as far as the joint torques allow.
    q0 : ndarray, shape (7,), optional
        Start of the IK search for the first sample (default: the best of a few elbow-up seeds).

    Returns
    -------
    run : RobotRun
    """
    X, c = _check_path(path, rcm)
    check_options(
        robot=robot,
        tool_length=tool_length,
        tool_diameter=tool_diameter,
        rate=rate,
        substeps=substeps,
        port_width=port_width,
    )
    miss, _ = closest_approach(X, c)
    if miss > port_tolerance:
        raise ValueError(
            f"the path misses the RCM by {miss * 1e3:.2f} mm "
            f"(port_tolerance {port_tolerance * 1e3:.2f} mm)"
        )
    axes, inserted = rcm_axes(X, c)
    with bullet() as client:
        model = load_robot(client, robot, tool_length=tool_length, tool_diameter=tool_diameter)
        scene = build_scene(client, c, X[-1], port_width=port_width)
        # the base is bolted to the table: no contact between them (it would cost a solver row)
        p.setCollisionFilterPair(model.body, scene["table"], -1, -1, 0, physicsClientId=client)
        t0 = time.perf_counter()
        seed = _start_posture(model, X[0], axes[0]) if q0 is None else np.asarray(q0, float)
        q_plan = solve_ik(model, X, axes, seed)
        ik_time = time.perf_counter() - t0

        dt = 1.0 / (rate * substeps)
        p.setPhysicsEngineParameter(
            fixedTimeStep=dt, numSolverIterations=solver_iterations, physicsClientId=client
        )
        model.set_q(q_plan[0])
        n, body, joints = len(X), model.body, model.joints
        contacts, shaft_contacts = np.zeros(n, dtype=int), np.zeros(n, dtype=int)
        tool, others, states = {model.shaft, model.tip}, set(scene.values()), []
        kp, kd, forces = [position_gain] * 7, [velocity_gain] * 7, model.forces.tolist()
        # the servo's set points at the physics rate: linear in time between the samples, with
        # their velocity (as an arm's controller interpolates a slower trajectory)
        step = np.diff(q_plan, axis=0, prepend=q_plan[:1])  # (n, 7)
        frac = np.arange(1, substeps + 1)[:, None, None] / substeps
        commands = (q_plan[None] - (1.0 - frac) * step[None]).transpose(1, 0, 2).tolist()
        speeds = (step * rate).tolist()
        gc_was_on = gc.isenabled()
        gc.disable()  # no collector pauses in the timed loop
        try:
            t0 = time.perf_counter()
            for k in range(n):
                for target in commands[k]:
                    p.setJointMotorControlArray(
                        body,
                        joints,
                        p.POSITION_CONTROL,
                        targetPositions=target,
                        targetVelocities=speeds[k],
                        forces=forces,
                        positionGains=kp,
                        velocityGains=kd,
                        physicsClientId=client,
                    )
                    p.stepSimulation(physicsClientId=client)
                states.append(p.getJointStates(body, joints, physicsClientId=client))
                for cp in p.getContactPoints(body, physicsClientId=client):
                    if cp[8] > 0.0 or cp[2] not in others:
                        continue  # not touching (speculative), or not the scene
                    if cp[3] in tool:
                        shaft_contacts[k] += 1
                    else:
                        contacts[k] += 1
            wall = time.perf_counter() - t0
        finally:
            if gc_was_on:
                gc.enable()
        q_exec = np.array([[x[0] for x in st] for st in states])
        tau = np.array([[x[3] for x in st] for st in states])
        # link poses from the executed joint angles (forward kinematics, outside the timed loop)
        links = list(range(p.getNumJoints(body, physicsClientId=client)))
        poses = np.empty((n, len(links), 7))
        for k in range(n):
            model.set_q(q_exec[k])
            poses[k] = [
                x[4] + x[5]
                for x in p.getLinkStates(
                    body, links, computeForwardKinematics=1, physicsClientId=client
                )
            ]
    tip = poses[:, model.tip]
    rot = np.array([p.getMatrixFromQuaternion(x) for x in tip[:, 3:]])
    return RobotRun(
        robot=robot,
        tool_length=tool_length,
        tool_diameter=tool_diameter,
        port_width=port_width,
        rate=rate,
        tip_planned=X,
        tip_executed=tip[:, :3].copy(),
        tool_axis=rot[:, 2::3].copy(),
        axis_planned=axes,
        inserted=inserted,
        rcm=c,
        q=q_exec,
        q_planned=q_plan,
        q_limits=model.q_limits,
        qd_limits=model.qd_limits,
        torques=tau,
        torque_limits=model.forces,
        link_poses=poses,
        contacts=contacts,
        shaft_contacts=shaft_contacts,
        ik_time=ik_time,
        wall_time=wall,
    )


def key_samples(inserted: np.ndarray, n: int = 6) -> np.ndarray:
    """Samples to show a run by (Fig. 10): evenly over the approach and over the insertion.

    Parameters
    ----------
    inserted : ndarray of bool, shape (n_steps,)
        Tip past the incision (:attr:`RobotRun.inserted`).
    n : int
        How many (>= 2): ``n // 2`` from the start to the passage, the passage included, the
        rest evenly after it up to the last sample.

    Returns
    -------
    samples : ndarray of int, shape (n,)
    """
    inserted = np.asarray(inserted, dtype=bool)
    if n < 2 or len(inserted) < n:
        raise ValueError(f"n must be in [2, {len(inserted)}], got {n}")
    last = len(inserted) - 1
    k = max(int(np.argmax(inserted)) - 1, 0) if inserted.any() else last // 2
    before = np.linspace(0, k, n // 2)
    after = np.linspace(k, last, n - n // 2 + 1)[1:]
    samples = np.round(np.r_[before, after]).astype(int)
    if len(np.unique(samples)) < n:
        raise ValueError(
            f"the passage at sample {k} of {len(inserted)} leaves no room for {n // 2} distinct "
            f"samples before it and {n - n // 2} after"
        )
    return samples


def render(
    result: RobotRun,
    samples: Sequence[int],
    *,
    width: int = 480,
    height: int = 360,
    target: Sequence[float] | None = None,
    distance: float = 1.1,
    yaw: float = 180.0,
    pitch: float = -8.0,
    fov: float = 45.0,
    cutaway: bool = True,
) -> list[np.ndarray]:
    """RGB images of a run's scene at chosen samples, by PyBullet's TinyRenderer (no display).

    Parameters
    ----------
    result : RobotRun
        The run; the arm is posed at its executed joint angles.
    samples : sequence of int
        Sample indices to render.
    width, height : int
        Image size, pixels.
    target : sequence of float, shape (3,), optional
        The point the camera looks at (default: between the shoulder and the RCM).
    distance, yaw, pitch, fov : float
        Camera distance (m), yaw, pitch and vertical field of view (deg); the default looks
        from +y, nearly level, across the phantom (through its cut-away wall) at the arm.
    cutaway : bool
        Leave out the phantom wall facing the default camera so the tip shows inside.

    Returns
    -------
    images : list of ndarray of uint8, shape (height, width, 3)
    """
    n = len(result.q)
    samples = [int(k) for k in samples]
    if any(not -n <= k < n for k in samples):
        raise ValueError(f"samples must index the run's {n} samples, got {samples}")
    if width < 8 or height < 8:
        raise ValueError(f"width and height must be at least 8 pixels, got {width} x {height}")
    if target is None:
        target = (result.rcm + np.array([0.0, 0.0, 0.31])) / 2.0 + np.array([0.0, 0.0, 0.13])
    images = []
    with bullet() as client:
        model = load_robot(
            client, result.robot, tool_length=result.tool_length, tool_diameter=result.tool_diameter
        )
        build_scene(
            client,
            result.rcm,
            result.tip_planned[-1],
            port_width=result.port_width,
            cutaway=cutaway,
        )
        goal = p.createVisualShape(
            p.GEOM_SPHERE, radius=0.006, rgbaColor=[0.1, 0.7, 0.2, 1.0], physicsClientId=client
        )
        p.createMultiBody(
            0.0, -1, goal, basePosition=result.tip_planned[-1].tolist(), physicsClientId=client
        )
        view = p.computeViewMatrixFromYawPitchRoll(
            list(target), distance, yaw, pitch, 0.0, 2, physicsClientId=client
        )
        proj = p.computeProjectionMatrixFOV(fov, width / height, 0.05, 10.0, physicsClientId=client)
        for k in samples:
            model.set_q(result.q[k])
            img = p.getCameraImage(
                width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=client
            )[2]
            images.append(np.asarray(img, dtype=np.uint8).reshape(height, width, 4)[..., :3])
    return images
