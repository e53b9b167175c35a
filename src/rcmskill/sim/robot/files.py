"""A robot run as files for a real controller: the joint trajectory, the tip path, the URDF.

``export/joint_trajectory.csv`` (``t,q1..q7,qd1..qd7,tau1..tau7``: s, rad, rad/s, N m at
``robot.rate``), ``export/tip_path.csv`` (``t,x,y,z,x_executed,y_executed,z_executed``: m, base
frame; ``x,y,z`` the planned tip) and ``export/robot.urdf`` (the arm with the tool exactly as
simulated, the tip the link ``tool_tip``; the iiwa's meshes beside it).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .model import ROBOTS, urdf_with_tool

__all__ = ["robot_files"]


def _csv(header: list[str], columns: list[np.ndarray]) -> str:
    buf = io.StringIO()
    buf.write(",".join(header) + "\n")
    data = np.column_stack(columns)
    for row in data:
        buf.write(",".join(repr(float(v)) for v in row) + "\n")
    return buf.getvalue()


def robot_files(arm) -> dict[str, str]:
    """``export/joint_trajectory.csv``, ``export/tip_path.csv`` and ``export/robot.urdf`` of a
    :class:`rcmskill.sim.robot.RobotRun`, as text (or bytes) by relative path."""
    t = np.arange(len(arm.q)) / arm.rate
    j = range(1, arm.q.shape[1] + 1)
    joints = _csv(
        ["t", *(f"q{i}" for i in j), *(f"qd{i}" for i in j), *(f"tau{i}" for i in j)],
        [t, arm.q, arm.qd, arm.torques],
    )
    tip = _csv(
        ["t", "x", "y", "z", "x_executed", "y_executed", "z_executed"],
        [t, arm.tip_planned, arm.tip_executed],
    )
    urdf = urdf_with_tool(arm.robot, tool_length=arm.tool_length, tool_diameter=arm.tool_diameter)
    files = {
        "export/joint_trajectory.csv": joints,
        "export/tip_path.csv": tip,
        "export/robot.urdf": urdf,
    }
    if 'filename="meshes/' in urdf:  # the iiwa's meshes, beside the URDF that names them
        meshes = Path(ROBOTS[arm.robot]["urdf"]).parent / "meshes"
        for f in sorted(meshes.iterdir()):
            if f'meshes/{f.name}"' in urdf:
                files[f"export/meshes/{f.name}"] = f.read_bytes()
    return files
