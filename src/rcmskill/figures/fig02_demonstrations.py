"""Fig. 2: the demonstrations in 3-D, with the phantom and the incision."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._draw import axes3d, equal, phantom_walls, points
from ._style import style

__all__ = ["demonstrations_3d"]


def demonstrations_3d(X, phantom, rcm, goal):
    """Fig. 2: the demonstrations in 3-D with the phantom and the incision.

    X : ndarray, shape (n_demos, n_samples, 3); phantom : rcmskill.sim.phantom.Phantom.
    """
    with style():
        fig = Figure(figsize=(5.5, 5.0))
        ax = axes3d(fig)
        corners = phantom_walls(ax, phantom, rcm)
        for i, demo in enumerate(X):
            ax.plot(*demo.T, lw=1.0, label=f"demonstration {i + 1}")
            ax.scatter(*demo[0], s=8, color="k")
        points(ax, rcm, goal)
        equal(ax, np.concatenate([X.reshape(-1, 3), corners[corners[:, 2] > 0]]))
        ax.set_title(f"Fig. 2: {len(X)} hands-on demonstrations of the puncture")
        ax.legend(loc="upper left", ncol=2, fontsize=6)
    return fig
