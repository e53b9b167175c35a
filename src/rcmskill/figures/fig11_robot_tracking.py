"""Fig. 11: the planned and executed tip, and the shaft's distance from the RCM."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._draw import axes3d, equal
from ._style import GOAL_COLOUR, NEW_RCM_COLOUR, style

__all__ = ["robot_tracking"]


def robot_tracking(planned, executed, inserted, rcm, goal, rate, shaft_distance, shafts=()):
    """Fig. 11: the planned and the executed tip path, in 3-D and per axis over time.

    planned, executed : shape (n, 3), m; inserted : bool, shape (n,); rate : samples per second;
    shaft_distance : the shaft's distance from the RCM, shape (n,), m; shafts : the executed
    shaft at a few samples, shape (m, 2, 3) (tip, flange end), drawn in 3-D.
    """
    t = np.arange(len(planned)) / rate
    with style():
        fig = Figure(figsize=(11.5, 5.6))
        grid = fig.add_gridspec(4, 2, width_ratios=(1.0, 1.15), wspace=0.25, hspace=0.15)
        ax = axes3d(fig, grid[:, 0])
        for i, seg in enumerate(shafts):
            ax.plot(*np.asarray(seg).T, color="0.55", lw=0.8, label="shaft" if i == 0 else None)
        ax.plot(*planned.T, color="k", lw=2.4, alpha=0.35, label="planned (learned path)")
        ax.plot(*executed.T, color="tab:blue", lw=1.0, label="executed (PyBullet)")
        ax.scatter(*rcm, color=NEW_RCM_COLOUR, marker="D", s=30, depthshade=False, label="RCM")
        ax.scatter(*goal, color=GOAL_COLOUR, marker="*", s=40, depthshade=False, label="goal g")
        equal(ax, np.concatenate([planned, executed, np.reshape(shafts, (-1, 3))]))
        ax.legend(loc="upper left", fontsize=7)
        ax.set_title("Fig. 11: planned and executed tip path")
        entry = t[np.argmax(inserted)] if inserted.any() else None
        rows = []
        for d in range(3):
            a = fig.add_subplot(grid[d, 1], sharex=rows[0] if rows else None)
            a.plot(t, 1e3 * planned[:, d], color="k", lw=2.4, alpha=0.35, label="planned")
            a.plot(t, 1e3 * executed[:, d], color="tab:blue", lw=1.0, label="executed")
            a.axhline(1e3 * rcm[d], color=NEW_RCM_COLOUR, lw=0.8, ls=":", label="RCM")
            a.set_ylabel(f"{'xyz'[d]} (mm)")
            rows.append(a)
        err = fig.add_subplot(grid[3, 1], sharex=rows[0])
        err.semilogy(t, 1e3 * np.linalg.norm(executed - planned, axis=1), label="tip error")
        shaft = np.where(inserted, shaft_distance, np.nan)
        err.semilogy(t, 1e3 * shaft, color=NEW_RCM_COLOUR, label="shaft to RCM, inserted")
        err.set_ylabel("mm")
        err.set_xlabel("time (s)")
        err.legend(loc="best", fontsize=7, ncol=2)
        rows.append(err)
        for a in rows:
            if entry is not None:
                a.axvline(entry, color="0.5", lw=0.8, ls="--")
            if a is not err:
                a.tick_params(labelbottom=False)
        rows[0].legend(loc="lower left", fontsize=7, ncol=3)
        rows[0].set_title("per axis over time (dashed: the tip passes the RCM)")
    return fig
