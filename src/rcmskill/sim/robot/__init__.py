"""The robot: an arm with a straight tool that follows a tip path through a remote centre of motion.

Figs. 10-11 of the paper. The tip follows the learned path; once it is past the incision the shaft
passes through the RCM point, so the tool axis is the line from the RCM to the tip, and before that
the tool is already aimed at the incision (docs/method.md, "Robot"). The joint path is found by
damped least squares on PyBullet's Jacobian and then executed with physics (joint position control,
gravity on) in DIRECT mode, in a scene of a table and the phantom abdomen of
:class:`rcmskill.sim.phantom.Phantom`, whose tilted upper wall has a port at the RCM.

Two arms: ``"lwr4plus"``, the paper's KUKA LWR4+ (``robot/data/lwr4plus.urdf``, written for this
project), and ``"iiwa"``, the KUKA LBR iiwa of ``pybullet_data``. The tool is appended to either
URDF (:func:`urdf_with_tool`), so the shaft and its tip are links of the robot. The settings are
:class:`RobotSettings`.

Notation: ``q`` joint angles (n, 7), rad; ``tip`` the tool tip's position and ``axis`` the unit
tool axis from the flange to the tip, (n, 3), in the base frame (m), the frame of the paths; ``rcm``
or ``port`` the incision (3,), where the phantom's port is built.

Modules, one concern each: :mod:`~rcmskill.sim.robot.model` (the arms, PyBullet's one import),
:mod:`~rcmskill.sim.robot.scene` (table and phantom), :mod:`~rcmskill.sim.robot.planning` (the tool
axis along a path), :mod:`~rcmskill.sim.robot.ik` (inverse kinematics),
:mod:`~rcmskill.sim.robot.execution` (the physics run and its record),
:mod:`~rcmskill.sim.robot.render` (images), :mod:`~rcmskill.sim.robot.files` (the run as files
for a real controller).
"""

from .execution import RobotPlan, RobotRun, RobotSettings, check_options, plan, run
from .files import robot_files
from .ik import solve_ik
from .model import ROBOTS, Arm, RobotModel, bullet, load_robot, reach, urdf_with_tool
from .planning import rcm_axes
from .render import key_samples, render
from .scene import build_scene

__all__ = [
    "ROBOTS",
    "Arm",
    "RobotModel",
    "RobotPlan",
    "RobotRun",
    "RobotSettings",
    "bullet",
    "build_scene",
    "check_options",
    "key_samples",
    "load_robot",
    "plan",
    "rcm_axes",
    "reach",
    "render",
    "robot_files",
    "run",
    "solve_ik",
    "urdf_with_tool",
]
