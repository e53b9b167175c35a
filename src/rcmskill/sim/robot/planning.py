"""The tool axis along a tip path through the RCM: what the inverse kinematics is asked for."""

from __future__ import annotations

import numpy as np

from ...core.geometry import closest_approach

__all__ = ["rcm_axes"]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-300)


def rcm_axes(
    path: np.ndarray,
    rcm: np.ndarray,
    *,
    aim: float = 0.03,
    near: float = 2e-3,
) -> tuple[np.ndarray, np.ndarray]:
    """The desired tool axis along a tip path, and which samples are past the incision.

    Past the incision the axis is the unit vector from the RCM to the tip, so the shaft passes
    through the RCM. Over the last ``aim`` metres of path before the incision the tool is aimed at
    it (the unit vector from the tip to the RCM), so the tip enters along the shaft; before that
    the axis turns gradually (smoothstep in arc length from the path's start) from the orientation
    it has at the passage to that aim. For a smooth path through the RCM both rules turn the axis
    at the same rate at the passage. Where they are ill-defined, within ``r = max(near,
    5 * miss)`` of the passage (``miss``: the path's closest approach to the RCM), the axis turns
    linearly in arc length from the one to the other. Nothing turns abruptly.

    Parameters
    ----------
    path : ndarray, shape (n_steps, 3)
        Tip path, m.
    rcm : ndarray, shape (3,)
        The RCM point, m.
    aim, near : float
        Arc length before the passage over which the tool is aimed at the RCM, and the smallest
        radius of the passage zone, m. (``near`` = 2 mm: with 0.5 mm the zone spanned about two
        samples of a path that bends 1 deg per sample at the passage, the planned axis turned
        1.3 deg per sample there, and the executed tip jumped 1.4 mm with a joint torque at its
        limit; with 2 mm the turn is 0.6 deg per sample and the tip stays within 0.04 mm,
        measured on the quick profile's learned path.)

    Returns
    -------
    axes : ndarray, shape (n_steps, 3)
        Unit tool axes (pointing from the flange to the tip).
    inserted : ndarray of bool, shape (n_steps,)
        True for the samples after the path's closest approach to the RCM.
    """
    X, c = np.asarray(path, dtype=float), np.asarray(rcm, dtype=float)
    miss, index = closest_approach(X, c)
    r = max(near, 5.0 * float(miss))
    inserted = np.arange(len(X)) > index
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))]
    to_go = s[index] - s  # arc length left to the passage
    axes = _unit(np.where(inserted[:, None], X - c, c - X))
    before, after = ~inserted & (to_go > r), inserted & (np.linalg.norm(X - c, axis=1) >= r)
    if not (before.any() and after.any()):
        # the path never passes the incision: aim at it throughout (held where the tip is on it)
        valid = np.linalg.norm(X - c, axis=1) > 1e-9
        if valid.any() and not valid.all():
            last = np.maximum.accumulate(np.where(valid, np.arange(len(X)), -1))
            axes = axes[np.where(last >= 0, last, np.flatnonzero(valid)[0])]
        return axes, inserted
    k0, k1 = np.flatnonzero(before)[-1], np.flatnonzero(after)[0]
    if to_go[0] > aim:
        t = np.clip(-(to_go[~inserted] - to_go[0]) / (to_go[0] - aim), 0.0, 1.0)[:, None]
        w = t * t * (3.0 - 2.0 * t)
        axes[~inserted] = _unit((1.0 - w) * axes[k1] + w * axes[~inserted])
    zone = slice(k0 + 1, k1)
    w = ((s[zone] - s[k0]) / max(s[k1] - s[k0], 1e-12))[:, None]
    turned = (1.0 - w) * axes[k0] + w * axes[k1]
    ok = np.linalg.norm(turned, axis=1, keepdims=True) > 1e-6
    axes[zone] = _unit(np.where(ok, turned, axes[k1]))
    return axes, inserted
