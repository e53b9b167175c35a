"""The arms: their URDFs with the tool appended, loaded into a PyBullet client.

This module is the package's one import of PyBullet: it silences the "pybullet build time"
banner that PyBullet's C code prints when it is imported (set ``RCMSKILL_VERBOSE`` to a value
other than ``""`` or ``"0"`` to see it). The other modules import ``pybullet`` from here.
"""

from __future__ import annotations

import contextlib
import ctypes
import enum
import os
import re
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data  # (a folder of data files: it does not import pybullet)

__all__ = ["ROBOTS", "Arm", "RobotModel", "bullet", "load_robot", "reach", "urdf_with_tool"]


def _import_pybullet():
    """``import pybullet`` without its C-level banner, unless RCMSKILL_VERBOSE is set.

    The banner is printed by C code when the module initialises (to descriptor 1 or 2, by
    build), so both descriptors point at /dev/null during the import; Python's own messages
    (warnings, a traceback's text) still reach the original streams.
    """
    verbose = os.environ.get("RCMSKILL_VERBOSE", "") not in ("", "0")
    if verbose or "pybullet" in sys.modules:
        import pybullet

        return pybullet
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = []
    try:
        for fd in (1, 2):
            saved.append(os.dup(fd))
    except OSError:  # a descriptor is closed: nothing to silence
        for fd in saved:
            os.close(fd)
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        with (
            open(saved[0], "w", closefd=False) as out,
            open(saved[1], "w", closefd=False) as err,
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
        ):
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            import pybullet

            # a printf'd banner still sits in C's buffer when descriptor 1 is a pipe or a file
            with contextlib.suppress(Exception):
                ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)
    return pybullet


pybullet = _import_pybullet()
p = pybullet  # the short name, as in PyBullet's examples

_DATA = Path(__file__).resolve().parent / "data"
_IIWA = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"


class Arm(enum.StrEnum):
    """The arms (:data:`ROBOTS`)."""

    #: The paper's KUKA LWR4+, this project's URDF.
    lwr4plus = "lwr4plus"
    #: The KUKA LBR iiwa of pybullet_data.
    iiwa = "iiwa"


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

# a file name relative to the URDF's folder: not absolute, no drive, no URL scheme (package://)
_RELATIVE_MESH = re.compile(r'filename="(?![/\\]|\w+:)([^"]+)"')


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
    elbow : int
        Link index of the elbow (the start-posture search keeps it up).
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


def _check_robot(robot: str, name: str = "robot") -> None:
    if robot not in ROBOTS:
        raise ValueError(f"{name} must be one of {sorted(ROBOTS)}, got {robot!r}")


def _check_tool(
    robot: str,
    tool_length: float,
    tool_diameter: float,
    names: tuple[str, str, str] = ("robot", "tool_length", "tool_diameter"),
) -> None:
    """Refuse an unknown arm or a tool out of range, naming the settings ``names``."""
    _check_robot(robot, names[0])
    if not (np.isfinite(tool_length) and 0.0 < tool_length <= 1.0):
        raise ValueError(f"{names[1]} must be in (0, 1] m, got {tool_length}")
    if not (np.isfinite(tool_diameter) and 0.0 < tool_diameter <= 0.05):
        raise ValueError(f"{names[2]} must be in (0, 0.05] m, got {tool_diameter}")


def urdf_with_tool(
    robot: str,
    *,
    tool_length: float,
    tool_diameter: float,
    mesh_dir: str | os.PathLike | None = None,
) -> str:
    """The arm's URDF with a straight tool appended to its flange.

    The tool is two links: ``tool_shaft`` (a cylinder of the tool's diameter, frame at the
    flange, z along the shaft) and ``tool_tip`` (a frame at the tip, no geometry), joined to the
    arm's mount link (``ROBOTS[robot]["mount"]``) by fixed joints. The shaft and its grip weigh
    50 g per 0.25 m.

    Parameters
    ----------
    robot : {"lwr4plus", "iiwa"}
        Which arm.
    tool_length, tool_diameter : float
        Shaft length from the flange to the tip and its diameter, m.
    mesh_dir : str or path-like, optional
        Folder to resolve the URDF's relative mesh file names against (the iiwa's meshes are
        relative to its own folder, ``ROBOTS["iiwa"]["urdf"].parent``): they are rewritten as
        absolute paths, so the text can be loaded from anywhere. None leaves them as written,
        for a file exported next to a copy of the meshes.

    Returns
    -------
    urdf : str
        The full URDF text.
    """
    _check_tool(robot, tool_length, tool_diameter)
    spec = ROBOTS[robot]
    text = Path(spec["urdf"]).read_text()
    if mesh_dir is not None:
        folder = Path(mesh_dir).resolve()
        text = _RELATIVE_MESH.sub(lambda m: f'filename="{(folder / m[1]).as_posix()}"', text)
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
    return head + tool + "\n"


def reach(robot: str) -> float:
    """The farthest distance from the base the arm's flange reaches, m (read from its URDF).

    The sum of the lengths of the joint-origin offsets from the base link to the mount link,
    plus the flange's offset (``ROBOTS[robot]["offset"]``): the flange's distance with the arm
    stretched, which both arms are at their zero pose. 1.1785 m for the LWR4+ and 1.306 m for
    the iiwa.

    Parameters
    ----------
    robot : {"lwr4plus", "iiwa"}
        Which arm.

    Returns
    -------
    reach : float
    """
    _check_robot(robot)
    spec = ROBOTS[robot]
    root = ET.parse(spec["urdf"]).getroot()
    parent = {}  # child link -> (parent link, offset length)
    for joint in root.iter("joint"):
        origin = joint.find("origin")
        xyz = [0.0, 0.0, 0.0] if origin is None else origin.get("xyz", "0 0 0").split()
        length = float(np.linalg.norm(np.asarray(xyz, dtype=float)))
        parent[joint.find("child").get("link")] = (joint.find("parent").get("link"), length)
    total, link = float(spec["offset"]), spec["mount"]
    while link in parent:
        link, length = parent[link]
        total += length
    return total


def load_robot(
    client: int,
    robot: str,
    *,
    tool_length: float,
    tool_diameter: float,
) -> RobotModel:
    """Load an arm with a straight tool of the given size (:func:`urdf_with_tool`), base at 0.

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
    # loaded from a temporary folder: the meshes' paths are made absolute
    text = urdf_with_tool(
        robot,
        tool_length=tool_length,
        tool_diameter=tool_diameter,
        mesh_dir=Path(ROBOTS[robot]["urdf"]).parent,
    )
    with tempfile.TemporaryDirectory() as tmp:
        urdf = Path(tmp) / f"{robot}_tool.urdf"
        urdf.write_text(text)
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
        forces=np.asarray(ROBOTS[robot]["forces"], dtype=float),
    )
