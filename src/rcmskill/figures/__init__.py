"""The paper's figures: one module per figure, one shared style.

Every function takes arrays (positions in metres, base frame) and returns a
:class:`matplotlib.figure.Figure`, made without pyplot; plots show millimetres relative to the
RCM where that reads better, with units on every axis. :func:`save_figure` writes one with the
code's version in its metadata; :func:`show_in_notebooks` lets IPython show them (a notebook's
setup calls it; importing this package changes nothing). :func:`interactive` and :func:`scene`
draw the same data as 3-D views you can turn (plotly).
"""

from __future__ import annotations

from ._style import STYLE, save_figure, show_in_notebooks, style
from .fig02_demonstrations import demonstrations_3d
from .fig03_reproductions import reproductions
from .fig04_gmm_basis import gmm_basis
from .fig05_gmr_regression import forcing_regression
from .fig06_fig07_learning import learning_process
from .fig08_last_samples import last_samples
from .fig09_cost import cost_by_iteration
from .fig10_robot_snapshots import robot_snapshots
from .fig11_robot_tracking import robot_tracking
from .fig12_learners import learners
from .fig13_rcm_map import VERDICT_COLOURS, rcm_map
from .interactive import interactive, scene
from .seeds_summary import claims_over_seeds

__all__ = [
    "STYLE",
    "VERDICT_COLOURS",
    "claims_over_seeds",
    "cost_by_iteration",
    "demonstrations_3d",
    "forcing_regression",
    "gmm_basis",
    "interactive",
    "last_samples",
    "learners",
    "learning_process",
    "rcm_map",
    "reproductions",
    "robot_snapshots",
    "robot_tracking",
    "save_figure",
    "scene",
    "show_in_notebooks",
    "style",
]
