"""Executing a tip path on the simulated arm: the settings' checks, the plan (inverse kinematics
and the planned postures' contacts), the physics run, their records."""

from __future__ import annotations

import gc
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ...core._settings import Rule, between, check, integer, nonnegative, positive, setting
from ...core.geometry import closest_approach
from ..phantom import Phantom
from .ik import solve_ik, start_posture
from .model import Arm, bullet, load_robot
from .model import pybullet as p
from .planning import rcm_axes
from .scene import build_scene

__all__ = ["RobotPlan", "RobotRun", "RobotSettings", "check_options", "plan", "run"]


@dataclass
class RobotSettings:
    """The robot run of Figs. 10-11 (:func:`run`), the ``robot`` section's defaults.

    Attributes
    ----------
    name : Arm
        ``lwr4plus`` (the paper's, modelled here) or ``iiwa`` (pybullet_data).
    tool_length, tool_diameter : float
        The straight tool's shaft, m.
    rate : float
        The learned path's samples are played at this rate, Hz (the paper gives no speed).
    substeps : int
        Physics steps per sample, the joint set points moving linearly between samples.
    port_tolerance : float
        The path must pass the RCM within this, m.
    solver_iterations : int
        PyBullet's constraint solver iterations per step.
    position_gain, velocity_gain : float
        Gains of PyBullet's position control.
    frames : int
        Evenly spaced samples that make the GIF.
    fps : float
        The GIF's frame rate (its frame times are in 10 ms units).
    image : [int, int]
        Image width and height, pixels.
    """

    name: Arm = Arm.lwr4plus
    tool_length: float = setting(0.25, rule=between(0.0, 1.0, open_lo=True))
    tool_diameter: float = setting(0.006, rule=between(0.0, 0.05, open_lo=True))
    rate: float = setting(50.0, rule=between(0.0, 10_000.0, open_lo=True))
    substeps: int = setting(20, rule=integer(1, 1000))
    port_tolerance: float = setting(0.005, rule=positive)
    solver_iterations: int = setting(10, rule=integer(1, 1000))
    position_gain: float = setting(1.0, rule=positive)
    velocity_gain: float = setting(1.0, rule=nonnegative)
    frames: int = setting(60, rule=integer(2, 10_000))
    fps: float = setting(10.0, rule=between(0.0, 100.0, open_lo=True))
    image: list[int] = setting(
        factory=lambda: [480, 360],
        rule=Rule(
            lambda v: len(v) == 2 and all(integer(8, 4096).holds(x) for x in v),
            "[width, height], each an integer in [8, 4096] pixels",
        ),
    )


#: How close to a limit (rad) a planned joint counts as at it: the inverse kinematics clamps
#: every joint 1e-6 rad inside its limits (:func:`~rcmskill.sim.robot.ik.solve_ik`).
AT_LIMIT = 2e-6


@dataclass
class RobotPlan:
    """The joint path of a tip path, before any physics: what decides whether the arm can
    execute it (reach, joint limits, contact of the planned postures), in a tenth of the run's
    time.

    Attributes
    ----------
    tip, axis : ndarray, shape (n, 3)
        The tip path and the planned unit tool axes (flange to tip), base frame, m.
    inserted : ndarray of bool, shape (n,)
        Tip past the incision.
    rcm : ndarray, shape (3,)
        The RCM point, m.
    q : ndarray, shape (n, 7)
        Planned joint angles, rad (:func:`~rcmskill.sim.robot.ik.solve_ik`).
    q_limits : ndarray, shape (7, 2)
        Joint limits, rad.
    contacts, shaft_contacts : ndarray of int, shape (n,)
        Contact points of the planned postures with the phantom or table, by links other than
        the shaft and by the shaft (as :class:`RobotRun` counts the executed ones).
    settings : RobotSettings
        The settings it was planned with (:func:`run` executes it only with the same).
    phantom : rcmskill.sim.phantom.Phantom
        The phantom it was planned in (likewise).
    ik_time : float
        Seconds spent in the inverse kinematics.
    """

    tip: np.ndarray
    axis: np.ndarray
    inserted: np.ndarray
    rcm: np.ndarray
    q: np.ndarray
    q_limits: np.ndarray
    contacts: np.ndarray = field(repr=False)
    shaft_contacts: np.ndarray = field(repr=False)
    settings: RobotSettings = field(repr=False)
    phantom: Phantom = field(repr=False)
    ik_time: float = 0.0

    def made_for(self, path: np.ndarray, port: np.ndarray, phantom: Phantom, settings) -> bool:
        """Whether this plan is of ``path`` through ``port`` in ``phantom`` with ``settings``."""
        same_phantom = phantom is self.phantom or (
            np.array_equal(phantom.origin, self.phantom.origin)
            and phantom.settings == self.phantom.settings
        )
        return (
            self.tip.shape == np.shape(path)
            and np.array_equal(self.tip, path)
            and np.array_equal(self.rcm, port)
            and settings == self.settings
            and same_phantom
        )

    def metrics(self) -> dict[str, float | int]:
        """``joint_margin_deg`` (smallest distance of a planned joint from its limit),
        ``at_limit`` (samples with a joint within :data:`AT_LIMIT` of its limit: held there by
        the inverse kinematics, so the target needs more than the joint's range),
        ``contacts`` and ``shaft_contacts`` (samples in which the planned posture touches the
        phantom or table, by anything but the shaft and by the shaft)."""
        margin = np.minimum(self.q - self.q_limits[:, 0], self.q_limits[:, 1] - self.q)
        return {
            "joint_margin_deg": float(np.degrees(margin.min())),
            "at_limit": int(np.count_nonzero(margin.min(axis=1) <= AT_LIMIT)),
            "contacts": int(np.count_nonzero(self.contacts)),
            "shaft_contacts": int(np.count_nonzero(self.shaft_contacts)),
        }


@dataclass
class RobotRun:
    """What a robot run recorded (sample ``k`` is time ``k / rate``).

    Attributes
    ----------
    robot : str
        The arm, a key of :data:`~rcmskill.sim.robot.ROBOTS`.
    tool_length, tool_diameter : float
        The shaft, m.
    port_width : float
        Side of the phantom's port, m (that of ``phantom``).
    rate : float
        Sample rate of the path, Hz.
    tip_planned, tip_executed : ndarray, shape (n, 3)
        Tip path asked for, and the simulated tip after each sample's last physics step, m.
    tool_axis, axis_planned : ndarray, shape (n, 3)
        Executed and planned unit tool axes (flange to tip), base frame.
    inserted : ndarray of bool, shape (n,)
        Tip past the incision (after the path's closest approach to the RCM).
    rcm : ndarray, shape (3,)
        The RCM point, m: where the phantom's port is.
    phantom : rcmskill.sim.phantom.Phantom
        The phantom the scene was built from (with ``rcm``, all :func:`render` needs to rebuild
        the scene).
    q, q_planned : ndarray, shape (n, 7)
        Executed and planned joint angles, rad.
    qd : ndarray, shape (n, 7)
        Executed joint velocities, rad/s (PyBullet's joint states at each sample).
    q_limits : ndarray, shape (7, 2)
        Joint limits, rad.
    qd_limits : ndarray, shape (7,)
        Joint speed limits of the URDF, rad/s.
    torques, torque_limits : ndarray, shape (n, 7) and (7,)
        Joint torques the position controller applied, and their limits, N m.
    link_poses : ndarray, shape (n, n_links, 7)
        World position and quaternion (x, y, z, w) of every link frame (the base's excluded:
        it is the world origin).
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
    phantom: Phantom = field(repr=False)
    q: np.ndarray
    qd: np.ndarray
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
        """What a surgeon would ask, as plain numbers (the same for the same run's inputs).

        Returns
        -------
        metrics : dict
            ``tip_rms_mm``, ``tip_max_mm`` (executed against planned tip), ``shaft_rcm_max_mm``
            (largest distance of the shaft from the RCM while inserted), ``joint_margin_deg``
            (smallest distance of an executed joint from its limit), ``contacts`` (samples in
            which anything but the shaft touched the phantom or table), ``shaft_contacts``
            (samples in which the shaft touched them), ``joint_speed_max_deg_s`` and
            ``joint_speed_ratio`` (the largest executed joint speed, and the largest ratio of a
            joint's speed to its URDF limit), ``torque_ratio`` (the largest joint torque as a
            fraction of its limit, over samples and joints; PyBullet caps it at 1).
        """
        err = np.linalg.norm(self.tip_executed - self.tip_planned, axis=1)
        d = self.shaft_rcm_distance()[self.inserted]
        margin = np.minimum(self.q - self.q_limits[:, 0], self.q_limits[:, 1] - self.q)
        qd = np.abs(np.diff(self.q, axis=0)) * self.rate
        return {
            "tip_rms_mm": float(np.sqrt(np.mean(err**2)) * 1e3),
            "tip_max_mm": float(err.max() * 1e3),
            "shaft_rcm_max_mm": float(d.max() * 1e3) if d.size else 0.0,
            "joint_margin_deg": float(np.degrees(margin.min())),
            "contacts": int(np.count_nonzero(self.contacts)),
            "shaft_contacts": int(np.count_nonzero(self.shaft_contacts)),
            "joint_speed_max_deg_s": float(np.degrees(qd.max())),
            "joint_speed_ratio": float((qd / self.qd_limits).max()),
            "torque_ratio": float((np.abs(self.torques) / self.torque_limits).max()),
        }

    def timings(self) -> dict[str, float]:
        """How long the run took (a measurement: it varies from run to run).

        Returns
        -------
        timings : dict
            ``realtime_factor`` (simulated time over wall time of the simulation loop),
            ``ik_ms_per_sample`` (the inverse kinematics' time per sample), ``wall_time_s`` and
            ``ik_time_s`` (seconds in the simulation loop and in the inverse kinematics).
        """
        n = len(self.q)
        return {
            "realtime_factor": float(n / self.rate / self.wall_time),
            "ik_ms_per_sample": float(self.ik_time / n * 1e3),
            "wall_time_s": float(self.wall_time),
            "ik_time_s": float(self.ik_time),
        }


def check_options(
    settings: RobotSettings, phantom: Phantom, *, n_samples: int | None = None
) -> RobotSettings:
    """Refuse a bad robot setting before anything runs, naming it ``robot.<field>``.

    The rules of :class:`RobotSettings`, then what depends on more than one field: the tool
    must fit the phantom's port, and ``frames`` (one GIF frame per chosen sample) at most the
    samples of the path.

    Parameters
    ----------
    settings : RobotSettings
        The ``robot`` section.
    phantom : rcmskill.sim.phantom.Phantom
        The phantom whose port the tool must fit through.
    n_samples : int, optional
        Samples of the path to execute, which bound ``robot.frames``; None leaves ``frames``
        to its own rule.

    Returns
    -------
    RobotSettings
        The settings, checked.

    Raises
    ------
    ValueError
        Naming the setting, what it must be and its value.
    """
    s = check(settings, "robot.")
    if s.tool_diameter >= phantom.port_width:
        raise ValueError(
            f"robot.tool_diameter {s.tool_diameter} must be smaller than phantom.port_width "
            f"{phantom.port_width}"
        )
    if n_samples is not None and s.frames > n_samples:
        raise ValueError(
            f"robot.frames must be in [2, {n_samples}] (one GIF frame per chosen sample of the "
            f"path), got {s.frames}"
        )
    return s


def _check_path(path: np.ndarray, port: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    X, c = np.asarray(path, dtype=float), np.asarray(port, dtype=float)
    if X.ndim != 2 or X.shape[1] != 3 or len(X) < 2:
        raise ValueError(f"path must have shape (n_steps >= 2, 3), got {X.shape}")
    if c.shape != (3,):
        raise ValueError(f"port must have shape (3,), got {c.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(c))):
        raise ValueError("path and port must be finite")
    return X, c


def _checked(path, port, phantom, settings):
    """The path, port, phantom and settings of a run, checked (each named)."""
    X, c = _check_path(path, port)
    phantom = Phantom() if phantom is None else phantom
    settings = check_options(RobotSettings() if settings is None else settings, phantom)
    phantom.check_port(c, "port")
    phantom.check_goal(X[-1], "path[-1]")
    miss, _ = closest_approach(X, c)
    if miss > settings.port_tolerance:
        raise ValueError(
            f"the path misses the RCM by {miss * 1e3:.2f} mm "
            f"(robot.port_tolerance {settings.port_tolerance * 1e3:.2f} mm)"
        )
    return X, c, phantom, settings


def _load(client, settings, phantom, c):
    """The arm with its tool and the scene with its port at ``c``, in ``client``."""
    model = load_robot(
        client,
        str(settings.name),
        tool_length=float(settings.tool_length),
        tool_diameter=float(settings.tool_diameter),
    )
    scene = build_scene(client, phantom, c, cutaway=False)
    # the base is bolted to the table: no contact between them (it would cost a solver row)
    p.setCollisionFilterPair(model.body, scene["table"], -1, -1, 0, physicsClientId=client)
    return model, scene


def _joint_path(model, X, axes, q0):
    """The inverse kinematics of the whole path (from ``q0``, else the best start posture) and
    the seconds it took."""
    t0 = time.perf_counter()
    seed = start_posture(model, X[0], axes[0]) if q0 is None else np.asarray(q0, float)
    q = solve_ik(model, X, axes, seed)
    return q, time.perf_counter() - t0


def _count_contacts(client, body, tool, others):
    """Contact points of ``body`` with the scene, by links other than ``tool`` and by them."""
    arm = shaft = 0
    for cp in p.getContactPoints(body, physicsClientId=client):
        if cp[8] > 0.0 or cp[2] not in others:
            continue  # not touching (speculative), or not the scene
        if cp[3] in tool:
            shaft += 1
        else:
            arm += 1
    return arm, shaft


def plan(
    path: np.ndarray,
    port: np.ndarray,
    *,
    phantom: Phantom | None = None,
    settings: RobotSettings | None = None,
    q0: np.ndarray | None = None,
) -> RobotPlan:
    """The joint path of a tip path through an RCM and the contacts of its postures, no physics.

    The first half of :func:`run` (the same checks, the same inverse kinematics), then each
    planned posture set and its contacts with the scene detected: whether the arm reaches the
    path (else ``ValueError``), within its joint limits, without touching the phantom or the
    table, known before the physics runs. :func:`run` with ``plan=`` executes it.

    Parameters
    ----------
    path, port, phantom, settings, q0
        As for :func:`run`.

    Returns
    -------
    RobotPlan

    Raises
    ------
    ValueError
        As :func:`run`: a bad input (named), a path that misses the port, a sample out of reach.
    """
    X, c, phantom, settings = _checked(path, port, phantom, settings)
    axes, inserted = rcm_axes(X, c)
    with bullet() as client:
        model, scene = _load(client, settings, phantom, c)
        q, ik_time = _joint_path(model, X, axes, q0)
        tool, others = {model.shaft, model.tip}, set(scene.values())
        contacts, shaft_contacts = np.zeros(len(X), dtype=int), np.zeros(len(X), dtype=int)
        for k in range(len(X)):
            model.set_q(q[k])
            p.performCollisionDetection(physicsClientId=client)
            contacts[k], shaft_contacts[k] = _count_contacts(client, model.body, tool, others)
    return RobotPlan(
        tip=X.copy(),  # the caller's array may change after: the plan keeps what it planned
        axis=axes,
        inserted=inserted,
        rcm=c.copy(),
        q=q,
        q_limits=model.q_limits,
        contacts=contacts,
        shaft_contacts=shaft_contacts,
        settings=settings,
        phantom=phantom,
        ik_time=ik_time,
    )


def run(
    path: np.ndarray,
    port: np.ndarray,
    *,
    phantom: Phantom | None = None,
    settings: RobotSettings | None = None,
    q0: np.ndarray | None = None,
    plan: RobotPlan | None = None,
) -> RobotRun:
    """Execute a tip path through an RCM on a simulated arm.

    Solves the RCM-constrained inverse kinematics for every sample (:func:`rcm_axes`,
    :func:`solve_ik`), then runs the physics in DIRECT mode with gravity: ``settings.substeps``
    physics steps of ``1 / (rate * substeps)`` s per sample, each after a joint-position command
    (``setJointMotorControlArray``, POSITION_CONTROL, the arm's joint torques) on the line from the
    previous sample's joint angles to this one's, with that line's velocity; the last substep's
    set point is the sample's own. Tracking is measured at the samples.

    Parameters
    ----------
    path : ndarray, shape (n_steps, 3)
        Tip path in the base frame, m, one sample per ``1 / settings.rate`` s; it must end inside
        the phantom's cavity.
    port : ndarray, shape (3,)
        The RCM the path must pass within ``settings.port_tolerance``, m: the phantom's port is
        built there (it must lie on the upper wall).
    phantom : rcmskill.sim.phantom.Phantom, optional
        The phantom abdomen of the scene; default the paper's, around P_RCM.
    settings : RobotSettings, optional
        The arm (``name``), the tool, the rate and the physics (checked by
        :func:`check_options`); default the LWR4+ at 50 Hz.
    q0 : ndarray, shape (7,), optional
        Start of the IK search for the first sample (default: the best of a few elbow-up seeds,
        :func:`~rcmskill.sim.robot.ik.start_posture`).
    plan : RobotPlan, optional
        The joint path :func:`plan` found for this path, port and settings: executed as it is
        (no inverse kinematics again, ``q0`` not read; the same run as without it).

    Returns
    -------
    run : RobotRun

    Raises
    ------
    ValueError
        A bad input (named), a path that misses the port, a sample out of reach, or a ``plan``
        made for another path, port, phantom or settings.
    """
    X, c, phantom, settings = _checked(path, port, phantom, settings)
    if plan is not None and not plan.made_for(X, c, phantom, settings):
        raise ValueError("plan was made for another path, port, phantom or robot settings")
    robot, rate, substeps = str(settings.name), float(settings.rate), int(settings.substeps)
    tool_length, tool_diameter = float(settings.tool_length), float(settings.tool_diameter)
    axes, inserted = rcm_axes(X, c) if plan is None else (plan.axis, plan.inserted)
    with bullet() as client:
        model, scene = _load(client, settings, phantom, c)
        if plan is None:
            q_plan, ik_time = _joint_path(model, X, axes, q0)
        else:
            q_plan, ik_time = plan.q, plan.ik_time

        dt = 1.0 / (rate * substeps)
        p.setPhysicsEngineParameter(
            fixedTimeStep=dt,
            numSolverIterations=int(settings.solver_iterations),
            physicsClientId=client,
        )
        model.set_q(q_plan[0])
        n, body, joints = len(X), model.body, model.joints
        contacts, shaft_contacts = np.zeros(n, dtype=int), np.zeros(n, dtype=int)
        tool, others, states = {model.shaft, model.tip}, set(scene.values()), []
        kp = [float(settings.position_gain)] * 7
        kd = [float(settings.velocity_gain)] * 7
        forces = model.forces.tolist()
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
                contacts[k], shaft_contacts[k] = _count_contacts(client, body, tool, others)
            wall = time.perf_counter() - t0
        finally:
            if gc_was_on:
                gc.enable()
        q_exec = np.array([[x[0] for x in st] for st in states])
        qd_exec = np.array([[x[1] for x in st] for st in states])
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
        port_width=phantom.port_width,
        rate=rate,
        tip_planned=X,
        tip_executed=tip[:, :3].copy(),
        tool_axis=rot[:, 2::3].copy(),
        axis_planned=axes,
        inserted=inserted,
        rcm=c,
        phantom=phantom,
        q=q_exec,
        qd=qd_exec,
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
