"""Fig. 10: the autonomous puncture, snapshots of the robot run."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._style import style

__all__ = ["robot_snapshots"]


def robot_snapshots(images, times, title="Fig. 10: the autonomous puncture"):
    """Fig. 10: rendered snapshots of the robot run, numbered 1-6 as in the paper.

    images : sequence of uint8 arrays, shape (height, width, 3); times : seconds, shape (n,).
    """
    n = len(images)
    cols = min(3, n)
    rows = -(-n // cols)
    h, w = np.shape(images[0])[:2]
    with style():
        fig = Figure(figsize=(3.4 * cols, 3.4 * rows * h / w))
        axes = fig.subplots(rows, cols)
        axes = np.atleast_1d(axes).ravel()
        for i, ax in enumerate(axes):
            ax.axis("off")
            if i >= n:
                continue
            ax.imshow(images[i])
            ax.text(
                0.03,
                0.95,
                str(i + 1),
                transform=ax.transAxes,
                va="top",
                ha="left",
                fontsize=13,
                fontweight="bold",
                color="white",
                bbox={"boxstyle": "circle", "facecolor": "k", "alpha": 0.7},
            )
            ax.set_title(f"t = {times[i]:.2f} s", fontsize=8)
        fig.suptitle(title)
        fig.tight_layout()
    return fig
