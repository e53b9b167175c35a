"""The phantom abdomen: a box of walls on the table whose upper wall holds the ports.

The upper wall is a plane through the original RCM ``P_RCM`` (the demonstrated incision, at the
middle of the wall's thickness) rising with ``slope`` = (dz/dx, dz/dy); its default is the slope
from P_RCM to P_RCM_new, so that both of the paper's ports lie on it (the phantom of the paper is
3-D printed and curved; a plane through both ports is the simplest surface that holds them).
The footprint, ``half_extent`` around P_RCM, covers a map of ports 10 cm around it. Every wall is
a box in the frame of the upper wall (axes ``e_u``, ``e_v`` in the plane, ``n`` its upward
normal), so the side walls stand perpendicular to it and reach down into the table.

Shared by the PyBullet scene (:func:`rcmskill.sim.robot.build_scene`), the figures and the checks
that come before a run: a port must lie on the wall, the goal inside the cavity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core._settings import Rule, between, check, setting
from ..core.paper import P_RCM

__all__ = ["TABLE_TOP", "Boxes", "Phantom", "PhantomSettings"]

#: Height of the table top the robot base and the phantom stand on (m): the base frame's z = 0.
TABLE_TOP = 0.0


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _fmt(p) -> str:
    return "[" + ", ".join(f"{float(x):.4f}" for x in p) + "]"


def _pair(lo: float, hi: float, need: str) -> Rule:
    return Rule(lambda v: len(v) == 2 and all(lo < float(x) < hi for x in v), need)


@dataclass
class PhantomSettings:
    """The phantom abdomen's geometry (:class:`Phantom`), the ``phantom`` section's defaults.

    Attributes
    ----------
    wall : float
        Wall thickness, m.
    port_width : float
        Side of a square port, m (the oblique shaft touched a 2.5 cm port's rim on the tilted
        wall).
    slope : [float, float]
        dz/dx and dz/dy of the upper wall: the slope from P_RCM to P_RCM_new, so both of the
        paper's ports lie on it.
    half_extent : [float, float]
        Half the footprint in x and y, m, around the original RCM (covers a map of ports 10 cm
        around it).
    wall_tolerance : float
        How far from the wall's mid-plane a port may lie, m.
    """

    wall: float = setting(0.01, rule=between(0.0, 0.05, open_lo=True, open_hi=True))
    port_width: float = setting(0.03, rule=between(0.0, 0.1, open_lo=True, open_hi=True))
    slope: list[float] = setting(
        factory=lambda: [0.0989, 0.0], rule=_pair(-1.0, 1.0, "two slopes in (-1, 1)")
    )
    half_extent: list[float] = setting(
        factory=lambda: [0.16, 0.15], rule=_pair(0.05, 2.0, "two half-widths in (0.05, 2) m")
    )
    wall_tolerance: float = setting(0.005, rule=between(0.0, 0.05, open_hi=True))


@dataclass(frozen=True)
class Boxes:
    """Oriented boxes: ``centres`` (M, 3) m, ``half_extents`` (M, 3) m, ``rotation`` (3, 3).

    Every box has the same orientation: its local axes are the columns of ``rotation``.
    """

    centres: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray

    def corners(self) -> np.ndarray:
        """The eight corners of every box, shape (M, 8, 3)."""
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        local = signs[None] * self.half_extents[:, None, :]
        return self.centres[:, None, :] + local @ self.rotation.T

    def quaternion(self) -> np.ndarray:
        """The boxes' orientation as a unit quaternion (x, y, z, w), PyBullet's order.

        Shepperd's method: from the largest of the four diagonal combinations, so that no
        square root of a difference near zero is taken.
        """
        R = self.rotation
        tr = np.trace(R)
        k = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
        if k == 0:
            r = np.sqrt(1.0 + tr)
            q = [
                (R[2, 1] - R[1, 2]) / (2 * r),
                (R[0, 2] - R[2, 0]) / (2 * r),
                (R[1, 0] - R[0, 1]) / (2 * r),
                r / 2,
            ]
        else:
            i, j, m = (k - 1), k % 3, (k + 1) % 3
            r = np.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m])
            q = [0.0, 0.0, 0.0, (R[m, j] - R[j, m]) / (2 * r)]
            q[i], q[j], q[m] = r / 2, (R[j, i] + R[i, j]) / (2 * r), (R[m, i] + R[i, m]) / (2 * r)
        q = np.asarray(q)
        return q / np.linalg.norm(q)


class Phantom:
    """The phantom: its upper wall through ``origin`` (the original RCM), its walls around it.

    Parameters
    ----------
    origin : array_like, shape (3,)
        ``rcm.original``: the wall plane passes through it, the footprint is centred on it;
        default the paper's P_RCM.
    settings : PhantomSettings, optional
        The geometry; default the project's.

    Attributes
    ----------
    origin, slope, half_extent : ndarray, shapes (3,), (2,), (2,)
    wall, port_width, wall_tolerance : float
    settings : PhantomSettings
    """

    def __init__(self, origin=P_RCM, settings: PhantomSettings | None = None) -> None:
        settings = check(PhantomSettings() if settings is None else settings, "phantom.")
        self.settings = settings
        self.origin = np.asarray(origin, dtype=float)
        if self.origin.shape != (3,) or not np.all(np.isfinite(self.origin)):
            raise ValueError(f"rcm.original={origin!r} is out of range: a finite point [x, y, z]")
        self.slope = np.asarray(settings.slope, dtype=float)
        self.half_extent = np.asarray(settings.half_extent, dtype=float)
        self.wall = float(settings.wall)
        self.port_width = float(settings.port_width)
        self.wall_tolerance = float(settings.wall_tolerance)
        if self.origin[2] <= TABLE_TOP + 3 * self.wall:
            raise ValueError(
                f"rcm.original={_fmt(self.origin)} must lie above the table (z = {TABLE_TOP})"
                f" by more than three wall thicknesses ({3 * self.wall} m)"
            )

    def __repr__(self) -> str:
        return f"Phantom(origin={_fmt(self.origin)}, settings={self.settings})"

    # -- the frame of the upper wall ----------------------------------------------------------
    @property
    def rotation(self) -> np.ndarray:
        """Columns ``e_u``, ``e_v``, ``n``: the upper wall's axes (``n`` up), shape (3, 3)."""
        sx, sy = self.slope
        n = _unit(np.array([-sx, -sy, 1.0]))
        e_u = _unit(np.array([1.0, 0.0, sx]))
        return np.column_stack([e_u, np.cross(n, e_u), n])

    def local(self, points: np.ndarray) -> np.ndarray:
        """Points in the wall frame (u, v, w) about ``origin``, shape (..., 3)."""
        return (np.asarray(points, dtype=float) - self.origin) @ self.rotation

    def wall_height(self, xy: np.ndarray) -> np.ndarray:
        """z of the upper wall's mid-plane above ``xy`` (shape (..., 2)), shape (...)."""
        xy = np.asarray(xy, dtype=float)
        return self.origin[2] + (xy - self.origin[:2]) @ self.slope

    def on_wall(self, xy: np.ndarray) -> np.ndarray:
        """The points of the mid-plane above ``xy`` (shape (..., 2)), shape (..., 3)."""
        xy = np.asarray(xy, dtype=float)
        return np.concatenate([xy, self.wall_height(xy)[..., None]], axis=-1)

    @property
    def _half_uv(self) -> np.ndarray:
        R = self.rotation
        return self.half_extent / np.array([R[0, 0], R[1, 1]])

    # -- checks that come before a run ----------------------------------------------------------
    def check_port(self, point, name: str) -> np.ndarray:
        """Refuse a port that is not on the upper wall, naming the setting ``name``.

        Returns the point, shape (3,).
        """
        p = np.asarray(point, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"{name} must be a finite point [x, y, z] in metres, got {point!r}")
        u, v, w = self.local(p)
        if abs(w) > self.wall_tolerance:
            z = float(self.wall_height(p[:2]))
            side = "above" if w > 0 else "below"
            raise ValueError(
                f"{name}={_fmt(p)} is {abs(w) * 1e3:.1f} mm {side} the phantom's upper wall "
                f"(the plane through rcm.original with phantom.slope={self.slope.tolist()}); a "
                f"port must lie within phantom.wall_tolerance={self.wall_tolerance * 1e3:.1f} mm "
                f"of it: at x, y = {p[0]:.4f}, {p[1]:.4f} set its z to {z:.4f}"
            )
        room = self._half_uv - self.wall - self.port_width / 2.0
        if abs(u) > room[0] or abs(v) > room[1]:
            lim = room * np.array([self.rotation[0, 0], self.rotation[1, 1]])
            raise ValueError(
                f"{name}={_fmt(p)} lies outside the phantom's upper wall: a "
                f"{self.port_width * 1e3:.0f} mm port needs |x - {self.origin[0]:.4f}| <= "
                f"{lim[0]:.3f} m and |y - {self.origin[1]:.4f}| <= {lim[1]:.3f} m; move it "
                "within, or widen phantom.half_extent"
            )
        return p

    def check_goal(self, goal, name: str = "goal") -> np.ndarray:
        """Refuse a goal that is not inside the cavity, naming the setting ``name``."""
        g = np.asarray(goal, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"{name} must be a finite point [x, y, z] in metres, got {goal!r}")
        u, v, w = self.local(g)
        inner = self._half_uv - self.wall
        top = float(self.wall_height(g[:2])) - self.wall / 2.0 / self.rotation[2, 2]
        floor = TABLE_TOP + self.wall
        if abs(u) >= inner[0] or abs(v) >= inner[1] or not floor < g[2] < top:
            raise ValueError(
                f"{name}={_fmt(g)} is not inside the phantom's cavity: above x, y = "
                f"{g[0]:.4f}, {g[1]:.4f} its z must lie between {floor:.4f} and {top:.4f} m "
                f"(the upper wall's underside), within the walls around rcm.original "
                f"(phantom.half_extent={self.half_extent.tolist()})"
            )
        return g

    # -- geometry ---------------------------------------------------------------------------------
    def boxes(self, port) -> Boxes:
        """The walls as boxes, with a square hole at ``port`` in the upper wall.

        Returns
        -------
        Boxes
            Eight boxes, in the wall frame: the side walls at -u, +u, -v, +v (reaching from
            the upper wall down into the table), then the four pieces of the upper wall around
            the port.
        """
        R = self.rotation
        hu, hv = self._half_uv
        t, pw = self.wall, self.port_width / 2.0
        up, vp, _ = self.local(port)
        corners = self.on_wall(
            self.origin[:2]
            + np.array([[a, b] for a in (-1, 1) for b in (-1, 1)]) * self.half_extent
        )
        depth = float(np.max(corners[:, 2] - TABLE_TOP) / R[2, 2]) + t
        # (u0, u1, v0, v1, w0, w1) in the wall frame, w = 0 the mid-plane
        wt, wb = t / 2.0, -t / 2.0
        spans = [
            (-hu, -hu + t, -hv, hv, -depth, wt),
            (hu - t, hu, -hv, hv, -depth, wt),
            (-hu, hu, -hv, -hv + t, -depth, wt),
            (-hu, hu, hv - t, hv, -depth, wt),
            (-hu, up - pw, -hv, hv, wb, wt),
            (up + pw, hu, -hv, hv, wb, wt),
            (up - pw, up + pw, -hv, vp - pw, wb, wt),
            (up - pw, up + pw, vp + pw, hv, wb, wt),
        ]
        s = np.array(spans)
        lo, hi = s[:, 0::2], s[:, 1::2]
        centres = self.origin + ((lo + hi) / 2.0) @ R.T
        return Boxes(centres, (hi - lo) / 2.0, R)
