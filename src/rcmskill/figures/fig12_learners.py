"""Fig. 12 (beyond the paper): the learners against each task's optimum."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._draw import side, side_point
from ._style import GOAL_COLOUR, NEW_RCM_COLOUR, RCM_COLOUR, style

__all__ = ["learners"]


_LEARNER_COLOURS = {
    "pi2": "tab:blue",
    "pibb": "tab:orange",
    "pi2_cma": "tab:green",
    "cma_es": "tab:red",
}
_TASK_TITLES = {
    "new_rcm": "new RCM (Figs. 7-9's task)",
    "original_rcm": "original RCM (Fig. 6's task)",
}


def learners(rollouts, ratios, names, paths, rcms, goal, targets=None):
    """Fig. 12: each learner's cost over the optimum against rollouts, and its final path.

    Parameters
    ----------
    rollouts : ndarray, shape (C,)
        The checkpoints.
    ratios : dict of task -> ndarray, shape (L, S, C)
        Cost of the mean over the task's optimum, per learner, seed and checkpoint.
    names : list of str, length L
    paths : dict of task -> dict of name -> ndarray, shape (n, 3)
        The optimum's path (``"optimum"``) and each learner's final mean path (median seed).
    rcms : dict of task -> ndarray, shape (3,)
        Each task's RCM.
    goal : ndarray, shape (3,)
    targets : dict of task -> (int, float), optional
        The claims: rollouts and ratio, drawn as a point on the panel of the task they are
        about.
    """
    tasks_ = list(ratios)
    with style():
        fig = Figure(figsize=(11.5, 4.2 * len(tasks_)))
        axes = fig.subplots(len(tasks_), 2, gridspec_kw={"width_ratios": (1.4, 1.0)}, squeeze=False)
        fig.subplots_adjust(wspace=0.25, hspace=0.35)
        for row, task in zip(axes, tasks_, strict=True):
            ax, view = row
            r = ratios[task]
            for i, name in enumerate(names):
                c = _LEARNER_COLOURS.get(name, None)
                q25, med, q75 = np.nanpercentile(r[i], [25, 50, 75], axis=0)
                ax.fill_between(rollouts, q25, q75, color=c, alpha=0.2, lw=0)
                ax.plot(
                    rollouts,
                    med,
                    color=c,
                    lw=1.5,
                    label=f"{name} (median, IQR over {r.shape[1]} seeds)",
                )
            ax.axhline(1.0, color="k", lw=0.9, label="the task's optimum")
            target = (targets or {}).get(task)
            if target is not None:
                ax.plot(
                    *target, "k*", ms=9, label=f"claim: {target[1]:g}x within {target[0]} rollouts"
                )
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("exploration rollouts used")
            ax.set_ylabel("cost of the mean / optimum")
            ax.set_title(f"Fig. 12: {_TASK_TITLES.get(task, task)}")
            ax.legend(fontsize=6, loc="upper right")
            rcm = rcms[task]
            for name, path in paths[task].items():
                if name == "optimum":
                    side(view, path[None], rcm, color="k", lw=2.2, alpha=0.5, label="optimum")
                else:
                    side(
                        view, path[None], rcm, color=_LEARNER_COLOURS.get(name), lw=1.0, label=name
                    )
            view.plot(
                0, 0, "D", color=NEW_RCM_COLOUR if task == "new_rcm" else RCM_COLOUR, label="RCM"
            )
            side_point(view, goal, rcm, "*", GOAL_COLOUR, "goal", ms=10)
            view.set_xlabel("x - x_RCM (mm)")
            view.set_ylabel("z - z_RCM (mm)")
            view.set_aspect("equal", adjustable="datalim")
            view.set_title("final mean paths (median seed), side view")
            view.legend(fontsize=6, loc="upper right")
    return fig
