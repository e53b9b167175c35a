"""Figs. 10-11: the robot executes the path learned for the new RCM.

The LWR4+ (:mod:`rcmskill.sim.robot`) with a straight tool follows the path learned in Figs.
7-9 through P_RCM_new, the tool axis through the port while inserted, in PyBullet; what a surgeon
would ask is measured (tip tracking, the shaft's distance from the RCM, joint margins, contacts).
"""

from __future__ import annotations

import numpy as np

from .. import figures
from ..learning.result import LearningResult
from ._common import SKILL_SECTIONS, Learned, Outcome, learn, learn_new_rcm, passage, phantom_of
from .claims import Claim

__all__ = ["SECTIONS", "execute", "outcome", "run"]

#: The config sections this experiment reads.
SECTIONS = (*SKILL_SECTIONS, "pi2", "learner", "robot", "phantom")


def execute(cfg, path: np.ndarray):
    """Execute a tip path through ``rcm.new`` on the configured arm (PyBullet, DIRECT mode).

    Returns
    -------
    rcmskill.sim.robot.RobotRun
    """
    from ..sim import robot  # PyBullet only where the robot is needed

    return robot.run(
        path, np.asarray(cfg.rcm.new, dtype=float), phantom=phantom_of(cfg), settings=cfg.robot
    )


def outcome(cfg, learned: Learned, learning: LearningResult, arm) -> Outcome:
    """Figs. 10-11 and the GIF, the recorded arrays, and what a surgeon would ask."""
    from ..sim import robot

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
        **arm.metrics(),
        **passage(learning.trajectory, cfg.rcm.new, g, prefix="path_"),
    }
    c = cfg.claims
    claims = [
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
