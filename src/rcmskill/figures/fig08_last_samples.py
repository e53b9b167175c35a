"""Fig. 8: every sample of the last update via the new RCM."""

from __future__ import annotations

from matplotlib.figure import Figure

from ._draw import axes3d, equal, points, thin
from ._style import NEW_RCM_COLOUR, style

__all__ = ["last_samples"]


def last_samples(samples, mean, rcm, new_rcm, goal):
    """Fig. 8: every sample of the last update, and their mean, via the new RCM.

    samples : shape (K, n, 3); mean : shape (n, 3).
    """
    with style():
        fig = Figure(figsize=(11.5, 4.8))
        fig.subplots_adjust(wspace=0.4)
        ax = axes3d(fig, 121)
        many = len(samples) > 10  # one legend entry for them all
        for i, s in enumerate(samples):
            label = (
                f"sample {i + 1}" if not many else (f"{len(samples)} samples" if i == 0 else None)
            )
            ax.plot(*thin(s).T, lw=0.7, label=label)
        ax.plot(*mean.T, color="k", lw=1.4, ls="--", label="mean")
        points(ax, rcm, goal, new_rcm)
        equal(ax, samples)
        ax.set_title("Fig. 8: the last update's samples via the new RCM")
        ax.legend(loc="upper left", fontsize=6, ncol=2)
        ax2 = fig.add_subplot(122)
        zoom = 1e3 * (samples - new_rcm)
        for s in zoom:
            ax2.plot(s[:, 0], s[:, 2], lw=0.7)
        ax2.plot(0, 0, "D", color=NEW_RCM_COLOUR, label="P_RCM new")
        ax2.set_xlim(-6, 6)
        ax2.set_ylim(-6, 6)
        ax2.set_aspect("equal")
        ax2.set_xlabel("x - x_RCM new (mm)")
        ax2.set_ylabel("z - z_RCM new (mm)")
        ax2.set_title("at the port (12 mm window)")
        ax2.legend(loc="upper right")
    return fig
