"""Figs. 6 and 7: the rollouts at chosen updates, in 3-D and from the side."""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from ..core.geometry import polyline_distance
from ._draw import axes3d, equal, points, side, side_points, thin
from ._style import style

__all__ = ["learning_process"]


def learning_process(
    samples, means, updates, demos, rcm, goal, new_rcm=None, title="", reference=None, control=None
):
    """Figs. 6 and 7: the rollouts at chosen updates, in 3-D and from the side.

    samples : shape (n_snap, K, n, 3); means : shape (n_snap, n, 3); updates : shape (n_snap,);
    reference : the undisturbed skill's path, shape (n, 3), drawn dashed (Fig. 6), with a third
    panel: each shown mean's distance from it as a curve over the movement, and the last one's
    to its sample at the same time step; control : the final mean path of the control run
    without learning, shape (n, 3), drawn dotted.
    """
    target = rcm if new_rcm is None else new_rcm
    cols = 3 if reference is not None else 2
    with style():
        fig = Figure(figsize=(5.75 * cols, 4.8))
        fig.subplots_adjust(wspace=0.4)
        ax = axes3d(fig, (1, cols, 1))
        colours = mpl.colormaps["plasma"](np.linspace(0.0, 0.85, len(updates)))
        for d in demos:
            ax.plot(*d.T, color="0.6", lw=0.6)
        for S, m, u, c in zip(samples, means, updates, colours, strict=True):
            for s in thin(S):
                ax.plot(*s.T, color=c, lw=0.4, alpha=0.5)
            ax.plot(*m.T, color=c, lw=1.6, label=f"update {u + 1}")
        points(ax, rcm, goal, new_rcm)
        equal(ax, np.concatenate([samples.reshape(-1, 3), demos.reshape(-1, 3)]))
        ax.legend(loc="upper left", fontsize=6)
        ax.set_title(title)
        ax2 = fig.add_subplot(1, cols, 2)
        side(ax2, thin(demos), target, color="0.6", lw=0.6)
        for S, m, u, c in zip(samples, means, updates, colours, strict=True):
            side(ax2, thin(S), target, color=c, lw=0.4, alpha=0.5)
            side(ax2, m[None], target, color=c, lw=1.6, label=f"update {u + 1}")
        if reference is not None:
            side(
                ax2, reference[None], target, color="k", lw=1.0, ls="--", label="demonstrated skill"
            )
        if control is not None:
            side(
                ax2,
                control[None],
                target,
                color="tab:gray",
                lw=1.2,
                ls=":",
                label="control: no learning",
            )
        side_points(ax2, rcm, goal, target, new_rcm)
        ax2.set_xlabel("x - x_target RCM (mm)")
        ax2.set_ylabel("z - z_target RCM (mm)")
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.set_title("side view (x-z); grey: demonstrations")
        ax2.legend(loc="upper right", fontsize=6)
        if reference is not None:
            ax3 = fig.add_subplot(1, cols, 3)
            t = np.arange(len(reference))
            for m, u, c in zip(means, updates, colours, strict=True):
                d = 1e3 * polyline_distance(m, reference)
                rms = np.sqrt(np.mean(d**2))
                ax3.plot(t, d, color=c, lw=1.2, label=f"update {u + 1}: RMS {rms:.2f} mm")
            last = means[-1]
            per_step = 1e3 * np.linalg.norm(last - reference, axis=1)
            ax3.plot(
                t,
                per_step,
                color=colours[-1],
                lw=0.8,
                ls="--",
                label=f"update {updates[-1] + 1}, at the same time step: RMS "
                f"{np.sqrt(np.mean(per_step**2)):.2f} mm",
            )
            if control is not None:
                d = 1e3 * polyline_distance(control, reference)
                ax3.plot(
                    t,
                    d,
                    color="tab:gray",
                    lw=1.2,
                    ls=":",
                    label=f"control, last: RMS {np.sqrt(np.mean(d**2)):.2f} mm",
                )
            ax3.set_yscale("log")
            ax3.set_xlabel("time step t (samples)")
            ax3.set_ylabel("distance from the demonstrated path (mm)")
            ax3.set_title(
                "distance to the demonstrated path as a curve (the claim);\n"
                "dashed: to its sample at the same time step",
                fontsize=9,
            )
            ax3.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=6, ncol=2)
    return fig
