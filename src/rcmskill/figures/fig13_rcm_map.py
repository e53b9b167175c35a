"""Fig. 13 (beyond the paper): where the skill transfers, over the phantom's wall."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import FuncFormatter, NullFormatter

from ._style import NEW_RCM_COLOUR, RCM_COLOUR, style

__all__ = ["VERDICT_COLOURS", "rcm_map"]


# -- Fig. 13 -----------------------------------------------------------------------------------
#: The colour of each verdict, by code (transfers, misses a threshold, the robot cannot execute
#: the path, the port is not on the wall).
VERDICT_COLOURS = ("#4daf4a", "#ffb000", "#d7301f", "#bdbdbd")
#: The heat maps: (key of ``values``, title, colour-bar label, log scale).
_PANELS = (
    ("passage_mm", "passage of the port", "closest approach (mm)", True),
    ("goal_mm", "end at the goal", "goal error (mm)", True),
    ("cost_ratio", "cost over the port's optimum", "J / J* (learned mean)", True),
    ("joint_margin_deg", "robot: joint margin", "smallest margin to a limit (deg)", False),
    ("shaft_rcm_mm", "robot: shaft at the port", "max shaft-RCM distance (mm)", True),
)
#: Cells with a number printed in them, at most (more would not be legible).
_ANNOTATE_UP_TO = 100


def _edges(centres: np.ndarray, other: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres; one centre gets the other axis' spacing (or 10 mm)."""
    c = np.asarray(centres, dtype=float)
    if len(c) > 1:
        mid = (c[1:] + c[:-1]) / 2
        return np.r_[2 * c[0] - mid[0], mid, 2 * c[-1] - mid[-1]]
    width = float(np.min(np.diff(other))) if len(other) > 1 else 10.0
    return np.array([c[0] - width / 2, c[0] + width / 2])


def _outline(ax, xe: np.ndarray, ye: np.ndarray, mask: np.ndarray, **kw) -> None:
    """The boundary of the union of the cells where ``mask`` (ny, nx) holds."""
    m = np.pad(np.asarray(mask, dtype=bool), 1)
    segments = []
    for j, i in zip(*np.nonzero(m[1:-1, 1:-1]), strict=True):
        a, b = j + 1, i + 1  # in the padded mask
        x0, x1, y0, y1 = xe[i], xe[i + 1], ye[j], ye[j + 1]
        if not m[a, b - 1]:
            segments.append(((x0, x0), (y0, y1)))
        if not m[a, b + 1]:
            segments.append(((x1, x1), (y0, y1)))
        if not m[a - 1, b]:
            segments.append(((x0, x1), (y0, y0)))
        if not m[a + 1, b]:
            segments.append(((x0, x1), (y1, y1)))
    for xs, ys in segments:
        ax.plot(xs, ys, solid_capstyle="projecting", **kw)


def _marks(ax, new_rcm_mm, xe, ye) -> None:
    ax.plot(0, 0, "o", ms=7, mfc="none", mec=RCM_COLOUR, mew=2.0, zorder=6)
    if new_rcm_mm is not None:
        x, y = new_rcm_mm
        if xe[0] <= x <= xe[-1] and ye[0] <= y <= ye[-1]:
            ax.plot(x, y, "D", ms=6, mfc="none", mec=NEW_RCM_COLOUR, mew=2.0, zorder=6)


def _annotate(ax, x_mm, y_mm, ye, z) -> None:
    """Each finite value printed in the lower part of its cell (the marks take the centre)."""
    if z.size > _ANNOTATE_UP_TO:
        return
    below = 0.3 * float(np.min(np.diff(ye)))
    for j, y in enumerate(y_mm):
        for i, x in enumerate(x_mm):
            if np.isfinite(z[j, i]):
                ax.text(
                    x,
                    y - below,
                    _fmt(z[j, i]),
                    ha="center",
                    va="center",
                    fontsize=6.5,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7},
                    zorder=8,
                )


def _fmt(v: float) -> str:
    """Short enough for a cell of a 7 x 7 map: 12, 4.6, 0.31, 0.012, 5e-4."""
    if abs(v) >= 10:
        return f"{v:.0f}"
    if v == 0 or abs(v) >= 0.01:
        return f"{v:.2g}"
    mantissa, exponent = f"{v:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _g(v, _=None) -> str:
    return f"{v:g}"


def _not_measured(ax, xe, ye) -> None:
    """Hatched grey under every cell: what shows where a value is NaN."""
    ax.add_patch(
        Rectangle(
            (xe[0], ye[0]),
            xe[-1] - xe[0],
            ye[-1] - ye[0],
            facecolor="#e8e8e8",
            edgecolor="#b0b0b0",
            hatch="///",
            lw=0.0,
            zorder=0,
        )
    )


def _heat(fig, ax, xe, ye, z, *, log, label, threshold, cmap):
    """A heat map with its colour bar (the claim's threshold drawn on it, inside its range)."""
    finite = z[np.isfinite(z)]
    if log:
        pos = finite[finite > 0]
        lo = float(pos.min()) if pos.size else 1e-3
        hi = float(pos.max()) if pos.size else 1.0
        if threshold is not None:
            lo, hi = min(lo, threshold), max(hi, threshold)
        norm = LogNorm(lo, max(hi, 2 * lo))
        shown = np.where(np.isfinite(z) & (z <= 0), lo, z)
    else:
        lo = float(finite.min()) if finite.size else 0.0
        hi = float(finite.max()) if finite.size else 1.0
        if threshold is not None:
            lo, hi = min(lo, threshold), max(hi, threshold)
        norm = Normalize(lo, hi if hi > lo else lo + 1.0)
        shown = z
    mesh = ax.pcolormesh(
        xe,
        ye,
        np.ma.masked_invalid(shown),
        norm=norm,
        cmap=cmap,
        edgecolor="white",
        lw=0.6,
        zorder=1,
    )
    bar = fig.colorbar(mesh, ax=ax, shrink=0.92, pad=0.03)
    bar.set_label(label + ("; line: claim" if threshold is not None else ""))
    if log:
        bar.ax.yaxis.set_major_formatter(FuncFormatter(_g))
        few = np.log10(norm.vmax / norm.vmin) < 1.3
        bar.ax.yaxis.set_minor_formatter(FuncFormatter(_g) if few else NullFormatter())
    bar.ax.tick_params(labelsize=7, which="both")
    if threshold is not None:
        bar.ax.axhline(threshold, color="k", lw=2.0)
    if not finite.size:
        bar.ax.set_visible(False)


def rcm_map(
    x_mm,
    y_mm,
    values: dict,
    verdict,
    contacts,
    transferred,
    verdicts,
    *,
    new_rcm_mm=None,
    thresholds: dict | None = None,
    title: str = "",
) -> Figure:
    """Fig. 13: per port, the learned path's errors, its cost over the optimum and the robot's run.

    Every panel is a map over the ports (their offsets from ``rcm.original``); the black outline
    is the region where the skill transfers (every threshold met); the red circle is
    ``rcm.original``, the purple diamond the paper's P_RCM_new (where inside the map). Grey
    hatched cells were not measured (the port is not on the wall, the learner did not reach it
    or the robot could not execute it); an ``x`` marks a robot run in which something other
    than the shaft touched the phantom or the table.

    Parameters
    ----------
    x_mm : ndarray, shape (nx,)
        The ports' x offsets from ``rcm.original``, mm (sorted).
    y_mm : ndarray, shape (ny,)
        Their y offsets, mm (sorted).
    values : dict of str to ndarray, shape (ny, nx)
        ``passage_mm``, ``goal_mm``, ``cost_ratio``, ``joint_margin_deg``, ``shaft_rcm_mm``
        (NaN where not measured).
    verdict : ndarray of int, shape (ny, nx)
        Each port's verdict, an index into ``verdicts`` (and :data:`VERDICT_COLOURS`).
    contacts : ndarray, shape (ny, nx)
        Samples of the robot run with a contact other than the shaft's (NaN: no run).
    transferred : ndarray of bool, shape (ny, nx)
    verdicts : sequence of str
        The verdicts' names, by code (at most four).
    new_rcm_mm : array_like, shape (2,), optional
        The paper's P_RCM_new as an offset from ``rcm.original``, mm.
    thresholds : dict of str to float, optional
        A threshold per panel (same keys as ``values``), drawn on its colour bar.
    title : str
        Appended to the figure's title (e.g. the learner and budget).
    """
    x_mm, y_mm = np.asarray(x_mm, dtype=float), np.asarray(y_mm, dtype=float)
    xe, ye = _edges(x_mm, y_mm), _edges(y_mm, x_mm)
    verdict = np.asarray(verdict, dtype=int)
    transferred = np.asarray(transferred, dtype=bool)
    contacts = np.asarray(contacts, dtype=float)
    thresholds = thresholds or {}
    with style():
        fig = Figure(figsize=(12.5, 7.6))
        axes = fig.subplots(2, 3, sharex=True, sharey=True)
        fig.subplots_adjust(left=0.06, right=0.97, top=0.9, bottom=0.13, wspace=0.3, hspace=0.22)
        crosses = np.nonzero(np.nan_to_num(contacts) > 0)
        for ax, (key, name, label, log) in zip(axes.flat, _PANELS, strict=False):
            z = np.asarray(values[key], dtype=float)
            _not_measured(ax, xe, ye)
            # dark is good on every panel: small errors, a cost near the optimum, a wide margin
            cmap = "viridis_r" if key == "joint_margin_deg" else "viridis"
            _heat(
                fig, ax, xe, ye, z, log=log, label=label, threshold=thresholds.get(key), cmap=cmap
            )
            _annotate(ax, x_mm, y_mm, ye, z)
            ax.set_title(name)
            if key in ("joint_margin_deg", "shaft_rcm_mm"):
                ax.plot(x_mm[crosses[1]], y_mm[crosses[0]], "x", color="k", ms=9, mew=2.0, zorder=5)
        ax = axes.flat[-1]
        colours = ListedColormap(VERDICT_COLOURS[: len(verdicts)])
        mesh = ax.pcolormesh(
            xe,
            ye,
            verdict,
            cmap=colours,
            edgecolor="white",
            lw=0.6,
            norm=BoundaryNorm(np.arange(len(verdicts) + 1) - 0.5, len(verdicts)),
        )
        fig.colorbar(mesh, ax=ax, shrink=0.92, pad=0.03).ax.set_visible(False)  # same size
        ax.plot(x_mm[crosses[1]], y_mm[crosses[0]], "x", color="k", ms=9, mew=2.0, zorder=5)
        ax.set_title(f"verdict: {int(transferred.sum())} of {transferred.size} ports transfer")
        for ax in axes.flat:
            _outline(ax, xe, ye, transferred, color="k", lw=2.4, zorder=7)
            _marks(ax, new_rcm_mm, xe, ye)
            ax.set_aspect("equal")
            ax.set_xlim(xe[0], xe[-1])
            ax.set_ylim(ye[0], ye[-1])
            ax.grid(False)
            if len(x_mm) <= 9:
                ax.set_xticks(x_mm, [_g(round(v, 1)) for v in x_mm])
            if len(y_mm) <= 9:
                ax.set_yticks(y_mm, [_g(round(v, 1)) for v in y_mm])
            ax.tick_params(labelsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("x - x_RCM (mm)")
        for ax in axes[:, 0]:
            ax.set_ylabel("y - y_RCM (mm)")
        handles = [Patch(color=c, label=t) for t, c in zip(verdicts, VERDICT_COLOURS, strict=False)]
        handles += [
            Patch(
                facecolor="#e8e8e8", edgecolor="#b0b0b0", hatch="///", lw=0.0, label="not measured"
            ),
            Line2D([], [], color="k", lw=2.4, label="where the skill transfers"),
            Line2D(
                [], [], ls="none", marker="x", color="k", mew=2.0, label="contact (not the shaft)"
            ),
            Line2D(
                [],
                [],
                ls="none",
                marker="o",
                mfc="none",
                mec=RCM_COLOUR,
                mew=2.0,
                label="rcm.original (demonstrated)",
            ),
            Line2D(
                [],
                [],
                ls="none",
                marker="D",
                mfc="none",
                mec=NEW_RCM_COLOUR,
                mew=2.0,
                label="the paper's P_RCM_new",
            ),
        ]
        fig.legend(
            handles=handles,
            loc="lower center",
            ncol=5,
            fontsize=7.5,
            frameon=False,
            bbox_to_anchor=(0.5, 0.0),
        )
        fig.suptitle(
            "Fig. 13: where the skill transfers: new ports on the phantom's upper wall"
            + (f" ({title})" if title else "")
        )
    return fig
