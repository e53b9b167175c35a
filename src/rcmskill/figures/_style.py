"""The one style of every figure, its colours, and showing figures in a notebook."""

from __future__ import annotations

from contextlib import contextmanager

import matplotlib as mpl
from matplotlib.figure import Figure

__all__ = [
    "GOAL_COLOUR",
    "NEW_RCM_COLOUR",
    "RCM_COLOUR",
    "STYLE",
    "save_figure",
    "show_in_notebooks",
    "style",
    "tight_bbox",
]

#: The one style of every figure.
STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.2,
}
RCM_COLOUR, NEW_RCM_COLOUR, GOAL_COLOUR = "tab:red", "tab:purple", "tab:green"


def show_in_notebooks() -> None:
    """Show this package's figures in IPython (a notebook): as PNG, in the shared style.

    The figures are made without pyplot (no global state, no figure shown twice); a notebook's
    setup calls this once (:func:`rcmskill.pipeline.notebook.setup`), nothing does on import.
    """
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is None:
        return
    from IPython.core.pylabtools import print_figure

    def png(fig):
        with style():
            return print_figure(fig, "png", bbox_inches="tight")

    shell.display_formatter.formatters["image/png"].for_type(Figure, png)


@contextmanager
def style():
    """Apply :data:`STYLE` inside a ``with`` block."""
    with mpl.rc_context(STYLE):
        yield


def _metadata(ext: str, version: str) -> dict:
    """Fixed metadata: the code's version, no creation date (so reruns are byte-identical)."""
    if ext == "pdf":
        return {"Creator": version, "Producer": "matplotlib", "CreationDate": None}
    return {"Software": version, "Source": version}


def tight_bbox(fig: Figure):
    """The bounding box (inches) ``savefig(bbox_inches="tight")`` would crop ``fig`` to.

    Computed once, it saves the layout pass of every later save of the same figure
    (:func:`save_figure`'s ``bbox``): half the time of a PNG and a PDF of one figure.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    with style():
        dpi = fig.dpi
        fig.dpi = mpl.rcParams["savefig.dpi"]  # measured as the PNG is drawn
        try:
            renderer = FigureCanvasAgg(fig).get_renderer()
            bbox = fig.get_tightbbox(renderer)
        finally:
            fig.dpi = dpi
        return bbox.padded(mpl.rcParams["savefig.pad_inches"])


def save_figure(fig: Figure, path, version: str, ext: str | None = None, bbox=None) -> None:
    """Save ``fig`` in the shared style with the code's ``version`` in its metadata.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or path-like or file object
    version : str
        ``rcmskill <version> <commit>``, written into the file (no date: the same figure gives
        the same bytes).
    ext : {"png", "pdf"}, optional
        Default: the suffix of ``path``.
    bbox : matplotlib.transforms.Bbox, optional
        :func:`tight_bbox` of ``fig``, when it is saved more than once; default: computed.
    """
    from pathlib import Path

    ext = ext or Path(path).suffix.lstrip(".")
    with style():  # the shared style's dpi and tight bounding box
        fig.savefig(path, format=ext, metadata=_metadata(ext, version), bbox_inches=bbox or "tight")
