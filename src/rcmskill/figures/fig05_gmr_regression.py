"""Fig. 5: the forcing term's GMR mean and its 2-sigma band (eq. 10)."""

from __future__ import annotations

from matplotlib.figure import Figure

from ._style import style

__all__ = ["forcing_regression"]


def forcing_regression(t, F, mean, sd):
    """Fig. 5: the demonstrations' forcing term, the GMR mean and its 2-sigma band.

    t : shape (n,); F : shape (n_demos, n, 3); mean, sd : shape (n, 3), metres.
    """
    with style():
        fig = Figure(figsize=(6.5, 6.4))
        axes = fig.subplots(3, 1, sharex=True)
        for d, ax in enumerate(axes):
            for i, f in enumerate(F):
                ax.plot(
                    t,
                    1e3 * f[:, d],
                    color="k",
                    lw=0.6,
                    alpha=0.6,
                    label="demonstrations" if i == 0 else None,
                )
            ax.fill_between(
                t,
                1e3 * (mean[:, d] - 2 * sd[:, d]),
                1e3 * (mean[:, d] + 2 * sd[:, d]),
                color="tab:blue",
                alpha=0.3,
                label="GMR mean +- 2 sigma",
            )
            ax.plot(t, 1e3 * mean[:, d], color="tab:blue", lw=1.5, label="GMR mean")
            ax.set_ylabel(f"F_{'xyz'[d]} (mm)")
        axes[0].legend(loc="upper right")
        axes[-1].set_xlabel("time step t (samples)")
        axes[0].set_title("Fig. 5: GMR of the forcing term F (eqs. 8-10)")
    return fig
