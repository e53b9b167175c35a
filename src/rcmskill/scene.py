"""The phantom abdomen: walls as boxes, shared by the PyBullet scene and the figures."""

from __future__ import annotations

import numpy as np

__all__ = ["TABLE_TOP", "WALL", "phantom_boxes"]

#: Height of the table top the robot base and the phantom stand on (m).
TABLE_TOP = 0.0
#: Thickness of the phantom's walls (m); the upper wall is centred on the RCM height.
WALL = 0.01


def phantom_boxes(
    rcm: np.ndarray, goal: np.ndarray, port_width: float = 0.02
) -> tuple[np.ndarray, np.ndarray]:
    """The phantom's walls: four sides and an upper wall with a square port at the RCM.

    A closed box of walls ``WALL`` thick standing on the table; its upper wall
    is centred on the RCM height and has a square hole of side ``port_width``
    around the RCM; its footprint covers the RCM and the goal with 8 cm to
    spare (at least 24 x 20 cm).

    Parameters
    ----------
    rcm, goal : ndarray, shape (3,)
        The incision and the target inside the cavity, m.
    port_width : float
        Side of the port, m.

    Returns
    -------
    lo, hi : ndarray, shape (8, 3)
        Min and max corners of each box: the side walls at -x, +x, -y, +y,
        then the four pieces of the upper wall around the port.
    """
    rcm, goal = np.asarray(rcm, dtype=float), np.asarray(goal, dtype=float)
    top = rcm[2] - WALL / 2.0
    if not (TABLE_TOP + WALL < goal[2] < top):
        raise ValueError(
            f"the goal {goal.tolist()} must lie in the cavity, between z = {TABLE_TOP + WALL}"
            f" and the upper wall's underside z = {top:.4f}"
        )
    if not 0.0 < port_width < 0.1:
        raise ValueError(f"port_width must be in (0, 0.1) m, got {port_width}")
    centre = (rcm[:2] + goal[:2]) / 2.0
    half = np.maximum(np.abs(rcm[:2] - goal[:2]) / 2.0 + 0.08, (0.12, 0.10))
    (x0, y0), (x1, y1) = centre - half, centre + half
    z0, z1, w = TABLE_TOP, rcm[2] + WALL / 2.0, port_width / 2.0
    zt = z1 - WALL
    boxes = [
        ((x0, y0, z0), (x0 + WALL, y1, z1)),
        ((x1 - WALL, y0, z0), (x1, y1, z1)),
        ((x0, y0, z0), (x1, y0 + WALL, z1)),
        ((x0, y1 - WALL, z0), (x1, y1, z1)),
        ((x0, y0, zt), (rcm[0] - w, y1, z1)),
        ((rcm[0] + w, y0, zt), (x1, y1, z1)),
        ((rcm[0] - w, y0, zt), (rcm[0] + w, rcm[1] - w, z1)),
        ((rcm[0] - w, rcm[1] + w, zt), (rcm[0] + w, y1, z1)),
    ]
    return np.array([b[0] for b in boxes]), np.array([b[1] for b in boxes])
