"""Pictures of a run (Fig. 10): the samples to show, and PyBullet's TinyRenderer images of them."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..phantom import TABLE_TOP
from .execution import RobotRun
from .model import RobotModel, bullet, load_robot
from .model import pybullet as p
from .scene import build_scene

__all__ = ["key_samples", "render"]

#: The camera's direction and vertical field of view (deg): from +y, nearly level, across the
#: phantom (through its cut-away wall) at the arm.
YAW, PITCH, FOV = 180.0, -8.0, 45.0
#: Fraction of the half-image left free beyond the framed scene, at its binding edges.
MARGIN = 0.05
_NEAR, _FAR = 0.05, 10.0
_GOAL_RADIUS = 0.006
_GOAL_RGBA = (0.1, 0.7, 0.2, 1.0)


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


def _link_radii(model: RobotModel) -> np.ndarray:
    """How far each link's geometry reaches sideways from the arm's axis at the zero pose, m.

    Shape (1 + n_links,): the base first, then link ``j`` at ``1 + j``. Both arms stand straight
    up at the zero pose with every link frame on the base's z axis, so the corners of a link's
    bounding box bound its geometry's distance from the line through its frame origins.
    """
    model.set_q(np.zeros(len(model.joints)))
    n = p.getNumJoints(model.body, physicsClientId=model.client)
    boxes = np.array(
        [p.getAABB(model.body, j, physicsClientId=model.client) for j in range(-1, n)]
    )  # (1 + n, 2, 3): min and max corners
    side = np.abs(boxes[:, :, :2]).max(axis=1)  # (1 + n, 2): the farthest x and y
    return np.hypot(side[:, 0], side[:, 1])


def _half_tangent(u: np.ndarray, depth: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Tangent of the half-angle towards +u a view needs to hold each ball, shape (n,).

    For a ball at ``u`` across and ``depth`` along the view from the eye, the plane through the
    eye with slope ``t`` touches it where ``(depth t - u)^2 = radius^2 (1 + t^2)``: the larger
    root.
    """
    d2 = depth * depth - radii * radii
    return (depth * u + radii * np.sqrt(np.maximum(d2 + u * u, 0.0))) / d2


def _centre(u: np.ndarray, depth: np.ndarray, radii: np.ndarray) -> float:
    """The eye's offset across the view that leaves as much room on either side, m."""
    lo, hi = float(u.min()), float(u.max())
    for _ in range(60):  # bisection: the room towards +u grows with the offset
        mid = (lo + hi) / 2.0
        plus, minus = _half_tangent(u - mid, depth, radii), _half_tangent(mid - u, depth, radii)
        lo, hi = (mid, hi) if plus.max() > minus.max() else (lo, mid)
    return (lo + hi) / 2.0


def _frame(points: np.ndarray, radii: np.ndarray, aspect: float) -> tuple[np.ndarray, float]:
    """Camera target and distance that show every ball (points, radii) as large as fits.

    With the view direction fixed (``YAW``, ``PITCH``), a ball lies inside the view when it is
    ``radius`` inside each of the four side planes of the view pyramid (narrowed by
    ``MARGIN``), one linear inequality in the eye's position per plane. The eye goes as far
    forward along the view as those allow (where the binding balls at both edges of one image
    axis touch their planes), and across the view where the scene has as much room on either
    side on both image axes.

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Centres, m.
    radii : ndarray, shape (n,)
        Radii, m.
    aspect : float
        Image width over height.

    Returns
    -------
    target : ndarray, shape (3,)
        The point the camera looks at (on the view axis, amid the scene's depth), m.
    distance : float
        From the eye to ``target``, m.
    """
    view = np.array(p.computeViewMatrixFromYawPitchRoll([0.0] * 3, 1.0, YAW, PITCH, 0.0, 2))
    rows = view.reshape(4, 4).T[:3, :3]  # the camera's right, up and backward axes in the world
    right, up, forward = rows[0], rows[1], -rows[2]
    depth = points @ forward
    tan = np.tan(np.radians(FOV) / 2.0)  # vertical; the horizontal is aspect times it
    across, farthest = [], []
    for axis, t in ((right, (1.0 - MARGIN) * aspect * tan), (up, (1.0 - MARGIN) * tan)):
        u = points @ axis
        clear = radii * np.sqrt(1.0 + t * t) / t  # radius over the sine of the half angle
        # eye at (e, ez) on this axis: ez - e / t <= a and ez + e / t <= b for every ball
        a, b = np.min(depth - u / t - clear), np.min(depth + u / t - clear)
        farthest.append((a + b) / 2.0)
        across.append(u)
    ez = min(farthest)
    offsets = [_centre(u, depth - ez, radii) for u in across]
    eye = offsets[0] * right + offsets[1] * up + ez * forward
    distance = float((depth.min() + depth.max()) / 2.0 - ez)
    return eye + distance * forward, distance


def _in_view(model: RobotModel, result: RobotRun) -> tuple[np.ndarray, np.ndarray]:
    """What every image of a run must show, as balls: centres (n, 3) and radii (n,), m.

    The base and every link frame at every sample of :attr:`RobotRun.link_poses`, each grown by
    how far its link and its parent reach off the arm's axis (a frame is the parent's far end
    as well as the link's near one); the phantom's box corners, above the table top; the goal.
    """
    side = _link_radii(model)
    parents = [
        p.getJointInfo(model.body, j, physicsClientId=model.client)[16]
        for j in range(len(side) - 1)
    ]
    grown = np.maximum(side[1:], side[np.asarray(parents) + 1])
    links = result.link_poses[:, :, :3]
    corners = result.phantom.boxes(result.rcm).corners().reshape(-1, 3)
    corners[:, 2] = np.maximum(corners[:, 2], TABLE_TOP)  # below, the table hides them
    points = np.concatenate(
        [np.zeros((1, 3)), links.reshape(-1, 3), corners, result.tip_planned[-1:]]
    )
    radii = np.concatenate(
        [side[:1], np.tile(grown, len(links)), np.zeros(len(corners)), [_GOAL_RADIUS]]
    )
    return points, radii


def render(
    result: RobotRun,
    samples: Sequence[int],
    *,
    width: int,
    height: int,
    cutaway: bool = True,
) -> list[np.ndarray]:
    """RGB images of a run's scene at chosen samples, by PyBullet's TinyRenderer (no display).

    The camera looks from +y, nearly level (yaw ``YAW``, pitch ``PITCH``, vertical field of view
    ``FOV``), across the phantom at the arm. It is placed from the run's own geometry, the same
    for every sample: the whole arm over the whole run (the link frames of
    :attr:`RobotRun.link_poses`, each grown by how far its link reaches from the arm's axis), the
    phantom's walls above the table and the goal are in view, with ``MARGIN`` to spare.

    Parameters
    ----------
    result : RobotRun
        The run; the arm is posed at its executed joint angles.
    samples : sequence of int
        Sample indices to render.
    width, height : int
        Image size, pixels (at least 8 each).
    cutaway : bool
        Leave out the phantom wall facing the camera so the tip shows inside.

    Returns
    -------
    images : list of ndarray of uint8, shape (height, width, 3)
    """
    n = len(result.q)
    samples = [int(k) for k in samples]
    if any(not -n <= k < n for k in samples):
        raise ValueError(f"samples must index the run's {n} samples, got {samples}")
    if int(width) != width or int(height) != height or width < 8 or height < 8:
        raise ValueError(f"width and height must be at least 8 pixels, got {width} x {height}")
    width, height = int(width), int(height)
    goal = result.tip_planned[-1]
    images = []
    with bullet() as client:
        model = load_robot(
            client, result.robot, tool_length=result.tool_length, tool_diameter=result.tool_diameter
        )
        build_scene(client, result.phantom, result.rcm, cutaway=cutaway)
        sphere = p.createVisualShape(
            p.GEOM_SPHERE, radius=_GOAL_RADIUS, rgbaColor=_GOAL_RGBA, physicsClientId=client
        )
        p.createMultiBody(0.0, -1, sphere, basePosition=goal.tolist(), physicsClientId=client)
        target, distance = _frame(*_in_view(model, result), width / height)
        view = p.computeViewMatrixFromYawPitchRoll(
            target.tolist(), distance, YAW, PITCH, 0.0, 2, physicsClientId=client
        )
        proj = p.computeProjectionMatrixFOV(
            FOV, width / height, _NEAR, _FAR, physicsClientId=client
        )
        for k in samples:
            model.set_q(result.q[k])
            img = p.getCameraImage(
                width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=client
            )[2]
            images.append(np.asarray(img, dtype=np.uint8).reshape(height, width, 4)[..., :3])
    return images
