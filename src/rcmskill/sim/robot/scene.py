"""The scene around the arm: a table and the phantom abdomen with a port, as static bodies."""

from __future__ import annotations

import numpy as np

from ..phantom import TABLE_TOP, Phantom
from .model import pybullet as p

__all__ = ["build_scene"]

#: Half size and centre of the table top's slab, m (its top at ``TABLE_TOP``, under the base).
_TABLE_HALF = (0.7, 0.6, 0.02)
_TABLE_CENTRE = (-0.3, 0.3, TABLE_TOP - 0.02)
_TABLE_RGBA = (0.55, 0.45, 0.35, 1.0)
_PHANTOM_RGBA = (0.93, 0.72, 0.65, 1.0)
#: The box of :meth:`rcmskill.sim.phantom.Phantom.boxes` left out of the visual by ``cutaway``: the
#: side wall at +v (+y for a slope without a y component), which faces the renders' camera.
_CUTAWAY_BOX = 3


def build_scene(
    client: int,
    phantom: Phantom,
    port: np.ndarray,
    *,
    cutaway: bool,
) -> dict[str, int]:
    """A table and the phantom abdomen, its upper wall with a square port at ``port``.

    The phantom is one static body of the boxes of :meth:`rcmskill.sim.phantom.Phantom.boxes`
    (four side walls and the upper wall's four pieces around the port, all in the tilted frame
    of the upper wall); the table is a slab whose top is ``TABLE_TOP``.

    Parameters
    ----------
    client : int
        PyBullet client.
    phantom : rcmskill.sim.phantom.Phantom
        The phantom's geometry.
    port : ndarray, shape (3,)
        Where the port is, m: a point of the upper wall (checked by
        :meth:`~rcmskill.sim.phantom.Phantom.check_port`).
    cutaway : bool
        Leave out the visual (not the collision) of the side wall facing +y, so that a camera
        there sees inside.

    Returns
    -------
    bodies : dict
        ``{"table": id, "phantom": id}``.
    """
    boxes = phantom.boxes(phantom.check_port(port, "port"))
    ext, mid = boxes.half_extents.tolist(), boxes.centres.tolist()
    turn = [boxes.quaternion().tolist()] * len(ext)
    shown = [i for i in range(len(ext)) if not (cutaway and i == _CUTAWAY_BOX)]
    col = p.createCollisionShapeArray(
        [p.GEOM_BOX] * len(ext),
        halfExtents=ext,
        collisionFramePositions=mid,
        collisionFrameOrientations=turn,
        physicsClientId=client,
    )
    vis = p.createVisualShapeArray(
        [p.GEOM_BOX] * len(shown),
        halfExtents=[ext[i] for i in shown],
        visualFramePositions=[mid[i] for i in shown],
        visualFrameOrientations=[turn[i] for i in shown],
        rgbaColors=[list(_PHANTOM_RGBA)] * len(shown),
        physicsClientId=client,
    )
    body = p.createMultiBody(0.0, col, vis, physicsClientId=client)
    table = p.createMultiBody(
        0.0,
        p.createCollisionShape(p.GEOM_BOX, halfExtents=_TABLE_HALF, physicsClientId=client),
        p.createVisualShape(
            p.GEOM_BOX, halfExtents=_TABLE_HALF, rgbaColor=_TABLE_RGBA, physicsClientId=client
        ),
        basePosition=_TABLE_CENTRE,
        physicsClientId=client,
    )
    return {"table": table, "phantom": body}
