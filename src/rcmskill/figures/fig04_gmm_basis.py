"""Fig. 4: the GMM activations of eq. (9) along the movement."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._style import style

__all__ = ["gmm_basis"]


def gmm_basis(t, h, phase):
    """Fig. 4: the GMM activations ``h_k`` of eq. (9) along the movement.

    t : ndarray, shape (n,) time steps; h : ndarray, shape (n, K); phase : shape (n,).
    """
    with style():
        fig = Figure(figsize=(6.5, 3.4))
        ax = fig.subplots()
        for k in range(h.shape[1]):
            ax.plot(t, h[:, k], label=f"h_{k + 1}")
        ax.set_xlabel("time step t (samples)")
        ax.set_ylabel("activation h_k(t)")
        ax.set_ylim(-0.02, 1.05)
        ticks = np.linspace(t[0], t[-1], 6)
        top = ax.secondary_xaxis("top", functions=(lambda x: x, lambda x: x))
        top.set_xticks(ticks)
        top.set_xticklabels([f"{np.interp(v, t, phase):.2g}" for v in ticks])
        top.set_xlabel("phase s = exp(-alpha_s t)")
        ax.set_title(f"Fig. 4: basis functions of the K = {h.shape[1]} component GMM", pad=28)
        ax.legend(ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.22), fontsize=7)
    return fig
