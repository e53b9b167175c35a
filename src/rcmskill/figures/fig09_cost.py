"""Fig. 9: the cost by iteration, beside the task's optimum."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._style import style

__all__ = ["cost_by_iteration"]


def cost_by_iteration(cost, label="mean rollout", others=None, optimum=None):
    """Fig. 9: the cost of the mean rollout at every update (log scale).

    cost : shape (n_updates,); others : optional dict label -> cost array; optimum : the global
    optimum of the task's cost (:mod:`rcmskill.learning.optimum`), drawn as a horizontal line.
    """
    with style():
        fig = Figure(figsize=(6.0, 3.4))
        ax = fig.subplots()
        ax.semilogy(np.arange(1, len(cost) + 1), cost, label=label)
        for name, c in (others or {}).items():
            ax.semilogy(np.arange(1, len(c) + 1), c, label=name, lw=0.9)
        if optimum is not None:
            ax.axhline(
                optimum,
                color="k",
                ls="--",
                lw=0.9,
                label=f"the task's optimum {optimum:.3g} "
                f"(final / optimum {cost[-1] / optimum:.2f})",
            )
        ax.set_xlabel("iteration (PI2 update)")
        ax.set_ylabel("cost S of the mean rollout")
        ax.set_title("Fig. 9: cost by iteration, new RCM task")
        ax.legend()
    return fig
