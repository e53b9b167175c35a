"""Over unseen seeds: every claim's metric against its threshold (``results/seeds/summary.png``)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._style import style

__all__ = ["claims_over_seeds"]


def claims_over_seeds(rows: list[dict], runs: list[dict]) -> Figure:
    """Every claim's metric over the seeds, as a multiple of its threshold (log axis).

    Parameters
    ----------
    rows : list of dict
        :func:`rcmskill.reporting.summarize.summarize`'s rows (a claim's row has ``claim``,
        ``op``, ``threshold``).
    runs : list of dict
        The runs, each with its ``metrics`` (a ``metrics.json``).
    """
    claimed = [r for r in rows if "claim" in r and r["threshold"] and r["op"] != "=="]
    others = [r for r in rows if "claim" in r and r not in claimed]
    with style():
        fig = Figure(figsize=(7.5, 0.32 * len(claimed) + 1.4 + 0.16 * len(others)))
        ax = fig.subplots()
        top = max([r["max"] / r["threshold"] for r in claimed] + [1.0])
        for i, r in enumerate(claimed):
            v = np.array(
                [
                    np.nan if (x := run["metrics"][r["notebook"]].get(r["metric"])) is None else x
                    for run in runs
                    if r["notebook"] in run["metrics"]
                ],
                dtype=float,
            )
            lacking = int(np.count_nonzero(np.isnan(v)))
            v = np.maximum(v[~np.isnan(v)] / r["threshold"], 1e-3)  # the plot's floor
            ax.plot(v, np.full(len(v), i), "o", ms=3, alpha=0.6, color="tab:blue")
            if len(v):
                ax.plot([np.median(v)] * 2, [i - 0.3, i + 0.3], color="k", lw=1.5)
            if lacking:  # a seed with no value misses the claim: shown at the right edge
                ax.plot([1.8 * top], [i], "x", color="tab:red", ms=6)
                ax.annotate(
                    f"{lacking} seed(s): no value", (1.8 * top, i), xytext=(-4, 5),
                    textcoords="offset points", ha="right", fontsize=6, color="tab:red",
                )  # fmt: skip
        ax.axvline(1.0, color="tab:red", lw=1.0, label="threshold")
        ax.set_yticks(range(len(claimed)))
        ax.set_yticklabels(
            [f"{r['notebook']}: {r['metric']} ({r['op']})" for r in claimed], fontsize=7
        )
        ax.set_xscale("log")
        ax.set_xlim(1e-3, 2.0 * top)
        ax.set_xlabel("value / claim threshold (dots: seeds, bar: median; x: no value, missed)")
        ax.set_title(f"Claims over {len(runs)} seeds")
        ax.legend(loc="lower right")
        if others:  # the claims a ratio cannot show (== or against 0): their misses, in words
            text = "; ".join(
                f"{r['notebook']}: {r['metric']} {r['op']} {r['threshold']:g}: missed "
                f"{r['n_missed']}/{r['n']}"
                for r in others
            )
            fig.text(0.01, 0.005, "not drawn: " + text, fontsize=6, wrap=True, va="bottom")
    return fig
