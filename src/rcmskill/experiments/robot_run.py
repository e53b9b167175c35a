"""Figs. 10-11: the robot executes the path learned for the new RCM.

The LWR4+ (:mod:`rcmskill.sim.robot`) with a straight tool follows the path learned in Figs.
7-9 through P_RCM_new, the tool axis through the port while inserted, in PyBullet; what a surgeon
would ask is measured (tip tracking, the shaft's distance from the RCM, joint margins, contacts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from .. import figures
from ..figures._style import NEW_RCM_COLOUR
from ..learning.result import LearningResult
from ._common import SKILL_SECTIONS, Learned, Outcome, learn, learn_new_rcm, passage, phantom_of
from .claims import Claim

__all__ = ["SECTIONS", "Unexecuted", "execute", "outcome", "run"]

#: The config sections this experiment reads.
SECTIONS = (*SKILL_SECTIONS, "pi2", "learner", "robot", "phantom")


@dataclass(frozen=True)
class Unexecuted:
    """A path the robot cannot execute (out of reach within the joint limits, or missing the
    port), and why: a measurement like any other, reported as the claims it misses."""

    robot: str
    reason: str

    def metrics(self) -> dict:
        return {"executed": 0, "robot_error": self.reason}


def execute(cfg, path: np.ndarray):
    """Execute a tip path through ``rcm.new`` on the configured arm (PyBullet, DIRECT mode).

    Returns
    -------
    rcmskill.sim.robot.RobotRun or Unexecuted
        The run, or why there is none (the inverse kinematics finds no posture for a sample
        within the joint limits, or the path misses the port).
    """
    from ..sim import robot  # PyBullet only where the robot is needed

    try:
        return robot.run(
            path, np.asarray(cfg.rcm.new, dtype=float), phantom=phantom_of(cfg), settings=cfg.robot
        )
    except ValueError as e:
        return Unexecuted(str(cfg.robot.name), str(e))


def _claims(c) -> list[Claim]:
    return [
        Claim(
            "executes",
            "the robot executes the learned path (every sample within reach and joint limits)",
            "executed",
            "==",
            1,
        ),
        Claim(
            "tip_tracking",
            "the robot performs the learned puncture (Figs. 10-11): tip RMS",
            "tip_rms_mm",
            "<=",
            c.tip_rms_mm,
        ),
        Claim(
            "shaft_in_port",
            "the shaft passes the new RCM while inserted",
            "shaft_rcm_max_mm",
            "<=",
            c.shaft_rcm_mm,
        ),
        Claim(
            "no_contact",
            "nothing but the shaft touches the phantom or the table",
            "contacts",
            "==",
            0,
        ),
        Claim("within_limits", "the joints stay within their limits", "joint_margin_deg", ">", 0.0),
    ]


def _unexecuted(cfg, learned: Learned, learning: LearningResult, arm: Unexecuted) -> Outcome:
    """Figs. 10-11 as what they cannot show: the planned path and why the robot cannot run it."""
    import textwrap

    rcm = np.asarray(cfg.rcm.new, dtype=float)
    path = learning.trajectory
    figs = {}
    for name, title in (
        ("fig10_robot_snapshots", "Fig. 10"),
        ("fig11_robot_tracking", "Fig. 11"),
    ):
        with figures.style():
            fig = Figure(figsize=(7.0, 4.0))
            ax = fig.subplots()
            ax.plot(1e3 * (path[:, 0] - rcm[0]), 1e3 * (path[:, 2] - rcm[2]), color="tab:red")
            ax.plot(0.0, 0.0, "o", color=NEW_RCM_COLOUR)
            ax.set_xlabel("x - x_RCM_new (mm)")
            ax.set_ylabel("z - z_RCM_new (mm)")
            ax.set_title(f"{title}: the {arm.robot} cannot execute the learned path", fontsize=9)
            ax.text(
                0.02, 0.02, "\n".join(textwrap.wrap(arm.reason, 80)), transform=ax.transAxes,
                fontsize=7, color="tab:red", va="bottom",
            )  # fmt: skip
            figs[name] = fig
    metrics = {"robot": arm.robot, **arm.metrics(), **passage(path, rcm, learned.goal, "path_")}
    return Outcome("robot_run", figures=figs, metrics=metrics).check(_claims(cfg.claims))


def outcome(cfg, learned: Learned, learning: LearningResult, arm) -> Outcome:
    """Figs. 10-11 and the GIF, the recorded arrays, and what a surgeon would ask (or, for an
    :class:`Unexecuted` path, why the robot cannot run it, every claim of the robot missed)."""
    from ..sim import robot

    if isinstance(arm, Unexecuted):
        return _unexecuted(cfg, learned, learning, arm)
    g = learned.goal
    width, height = cfg.robot.image
    shots = robot.key_samples(arm.inserted)
    images = robot.render(arm, shots, width=width, height=height)
    frames = np.linspace(0, len(arm.q) - 1, int(cfg.robot.frames)).round().astype(int)
    movie = robot.render(arm, frames, width=width, height=height)
    metrics = {
        "robot": arm.robot,
        "tool_length_m": arm.tool_length,
        "rate_hz": arm.rate,
        "executed": 1,
        **arm.metrics(),
        **passage(learning.trajectory, cfg.rcm.new, g, prefix="path_"),
    }
    claims = _claims(cfg.claims)
    data = {
        "tip_planned": arm.tip_planned,
        "tip_executed": arm.tip_executed,
        "tool_axis": arm.tool_axis,
        "axis_planned": arm.axis_planned,
        "inserted": arm.inserted,
        "rcm": arm.rcm,
        "goal": g,
        "q": arm.q,
        "q_planned": arm.q_planned,
        "q_limits": arm.q_limits,
        "torques": arm.torques,
        "torque_limits": arm.torque_limits,
        "time": np.arange(len(arm.q)) / arm.rate,
        "snapshots": shots,
    }
    figs = {
        "fig10_robot_snapshots": figures.robot_snapshots(images, shots / arm.rate),
        "fig11_robot_tracking": figures.robot_tracking(
            arm.tip_planned,
            arm.tip_executed,
            arm.inserted,
            arm.rcm,
            g,
            arm.rate,
            arm.shaft_rcm_distance(),
            shafts=arm.shaft_segments(shots),
        ),
    }
    outcome = Outcome(
        "robot_run",
        figures=figs,
        data=data,
        metrics=metrics,
        animations={"fig10_robot_run": (movie, float(cfg.robot.fps))},
        timings=arm.timings(),
        files=robot.robot_files(arm),
    )
    return outcome.check(claims)


def run(cfg, cache=None, progress=None) -> Outcome:
    """Notebook ``robot_run`` (Figs. 10-11) in one call."""
    learned = learn(cfg, cache)
    learning = learn_new_rcm(cfg, learned, cache)
    return outcome(cfg, learned, learning, execute(cfg, learning.trajectory))
