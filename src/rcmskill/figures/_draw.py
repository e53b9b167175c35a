"""Drawing helpers the figures share: the phantom, the RCM and goal markers, 3-D and side views."""

from __future__ import annotations

import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ._style import GOAL_COLOUR, NEW_RCM_COLOUR, RCM_COLOUR

__all__ = [
    "axes3d",
    "equal",
    "phantom_walls",
    "points",
    "side",
    "side_point",
    "side_points",
    "thin",
]

# the six faces of a box from its corners ordered (x, y, z) in {-1, 1}^3, x slowest
_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))


def phantom_walls(ax, phantom, port, alpha=0.12):
    """The phantom's walls (:meth:`rcmskill.sim.phantom.Phantom.boxes`), the port open at
    ``port``."""
    corners = phantom.boxes(port).corners()
    faces = [[c[i] for i in face] for c in corners for face in _FACES]
    ax.add_collection3d(
        Poly3DCollection(faces, facecolor="tan", edgecolor="sienna", linewidth=0.2, alpha=alpha)
    )
    return corners.reshape(-1, 3)


def points(ax, rcm, goal, new_rcm=None):
    ax.scatter(*rcm, color=RCM_COLOUR, s=30, depthshade=False, label="P_RCM (incision)", zorder=5)
    if new_rcm is not None:
        ax.scatter(
            *new_rcm,
            color=NEW_RCM_COLOUR,
            s=30,
            depthshade=False,
            marker="D",
            label="P_RCM new",
            zorder=5,
        )
    ax.scatter(
        *goal, color=GOAL_COLOUR, s=30, marker="*", depthshade=False, label="goal g", zorder=5
    )


def axes3d(fig, pos=111, view=(18, -60)):
    ax = fig.add_subplot(*(pos if isinstance(pos, tuple) else (pos,)), projection="3d")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(*view)
    return ax


def equal(ax, P):
    P = np.asarray(P).reshape(-1, 3)
    mid, half = (P.max(0) + P.min(0)) / 2, (P.max(0) - P.min(0)).max() / 2 * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(max(mid[2] - half, 0.0), mid[2] + half)
    ax.set_box_aspect((1, 1, 1))


def thin(P, every: int = 4):
    """Every ``every``-th sample of paths (..., n, 3), the last one kept: what a line plot of a
    thousand samples per path shows anyway, at a quarter of the drawing time."""
    P = np.asarray(P)
    idx = np.r_[np.arange(0, P.shape[-2] - 1, every), P.shape[-2] - 1]
    return P[..., idx, :]


def side(ax, P, rcm, **kw):
    ax.plot(1e3 * (P[..., 0] - rcm[0]).T, 1e3 * (P[..., 2] - rcm[2]).T, **kw)


def side_point(ax, point, target, marker, colour, label, **kw):
    """One point in a side view (x-z) centred on ``target``, mm."""
    x, z = 1e3 * (point[0] - target[0]), 1e3 * (point[2] - target[2])
    ax.plot(x, z, marker, color=colour, label=label, **kw)


def side_points(ax, rcm, goal, target, new_rcm=None):
    """P_RCM, P_RCM new and the goal in a side view centred on ``target`` (mm)."""
    side_point(ax, rcm, target, "o", RCM_COLOUR, "P_RCM")
    if new_rcm is not None:
        side_point(ax, new_rcm, target, "D", NEW_RCM_COLOUR, "P_RCM new")
    side_point(ax, goal, target, "*", GOAL_COLOUR, "goal", ms=10)
