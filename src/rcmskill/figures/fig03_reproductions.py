"""Fig. 3: eq. (2)'s reproductions from random starts, per reading and start box."""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from ._draw import axes3d, equal, phantom_walls, points, side, side_points, thin
from ._style import style

__all__ = ["reproductions"]


_READING_TITLES = {
    "eq2": "eq. (2) as written: per-component stiffness, F kept",
    "tracking": "tracking reading: one isotropic gain, F dropped",
}


def reproductions(X, R, boxes, rcm, goal, phantom):
    """Fig. 3: reproductions of eq. (2) from random starts, per reading and start box.

    Parameters
    ----------
    X : ndarray, shape (n_demos, n_samples, 3)
        The demonstrations (black).
    R : dict of (reading, box scale) to ndarray, shape (n, n_samples, 3)
        The reproductions.
    boxes : dict of box scale to (lo, hi), each shape (3,)
        The start boxes (drawn in the side views).
    rcm, goal : ndarray, shape (3,)
    phantom : rcmskill.sim.phantom.Phantom
    """
    readings = list(dict.fromkeys(r for r, _ in R))
    scales = list(dict.fromkeys(s for _, s in R))
    rows, cols = len(readings), 1 + len(scales)
    with style():
        fig = Figure(figsize=(4.2 * cols, 4.0 * rows))
        fig.subplots_adjust(wspace=0.5, hspace=0.35)
        for i, reading in enumerate(readings):
            ax = axes3d(fig, (rows, cols, i * cols + 1))
            corners = phantom_walls(ax, phantom, rcm, alpha=0.06)
            for demo in X:
                ax.plot(*thin(demo).T, color="k", lw=0.8)
            paths = thin(R[reading, scales[0]])
            colours = mpl.colormaps["viridis"](np.linspace(0, 1, len(paths)))
            for r, c in zip(paths, colours, strict=True):
                ax.plot(*r.T, color=c, lw=0.7, alpha=0.9)
                ax.scatter(*r[0], color=c, s=5)
            points(ax, rcm, goal)
            equal(ax, np.concatenate([X.reshape(-1, 3), paths.reshape(-1, 3), corners[:2]]))
            ax.set_title(_READING_TITLES.get(reading, reading), fontsize=8)
            if i == 0:
                ax.legend(loc="upper left", fontsize=6)
            for j, scale in enumerate(scales):
                a = fig.add_subplot(rows, cols, i * cols + 2 + j)
                side(a, thin(X), rcm, color="k", lw=0.8)
                paths = thin(R[reading, scale])
                for r, c in zip(
                    paths, mpl.colormaps["viridis"](np.linspace(0, 1, len(paths))), strict=True
                ):
                    side(a, r, rcm, color=c, lw=0.7)
                lo, hi = boxes[scale]
                a.add_patch(
                    Rectangle(
                        (1e3 * (lo[0] - rcm[0]), 1e3 * (lo[2] - rcm[2])),
                        1e3 * (hi[0] - lo[0]),
                        1e3 * (hi[2] - lo[2]),
                        fill=False,
                        ls="--",
                        color="0.4",
                        lw=0.8,
                        label=f"start box x{scale:g}",
                    )
                )
                side_points(a, rcm, goal, rcm)
                a.axhline(0.0, color="sienna", lw=3, alpha=0.3, label="abdominal wall")
                a.set_xlabel("x - x_RCM (mm)")
                a.set_ylabel("z - z_RCM (mm)")
                a.set_title(f"side view, starts from the box x{scale:g}", fontsize=8)
                a.set_aspect("equal", adjustable="datalim")
                a.legend(loc="upper right", fontsize=6)
        fig.suptitle("Fig. 3: reproductions from random starts; black: the demonstrations")
    return fig
