"""3-D views you can turn: the scene of any set of paths as a plotly figure.

The static figures (Figs. 2-13) show a path from one angle; these show it from any. :func:`scene`
draws the phantom (its walls, with the port's hole), the ports, the goal, the demonstrations, any
named paths and the robot's arm at a few samples (from its own link frames). :func:`interactive`
draws a results folder's figure ``name`` that way. Every trace has a stable name
(:data:`TRACES`), so that a view can be updated in place (the explore app,
:mod:`rcmskill.pipeline.explore`). Units: metres, the robot's base frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["TRACES", "arm_segments", "axes", "focus", "interactive", "scene"]

#: The traces every scene has, in this order (empty where there is nothing to draw).
TRACES = ("phantom", "demonstrations", "P_RCM (incision)", "new port", "goal", "robot")
#: Colours of the named paths of the explore view (others take plotly's cycle).
PATH_COLOURS = {
    "before": "rgb(120,120,120)",
    "adapted": "rgb(214,39,40)",
    "optimum": "rgb(31,119,180)",
}

_BOX_FACES = np.array(
    [  # the 12 triangles of a box over its corners (signs in the order of Boxes.corners)
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ]
)  # fmt: skip


def _lines(paths) -> tuple[list, list, list]:
    """Polylines (each (n, 3)) as one trace's x, y, z, separated by None."""
    xs, ys, zs = [], [], []
    for p in paths:
        p = np.asarray(p, dtype=float)
        xs += [*p[:, 0], None]
        ys += [*p[:, 1], None]
        zs += [*p[:, 2], None]
    return xs, ys, zs


def arm_segments(run, samples) -> list[np.ndarray]:
    """The arm at ``samples`` of a :class:`~rcmskill.sim.robot.RobotRun`: for each, the polyline
    from the base through every link frame's origin to the tool tip, shape (n_links + 2, 3)."""
    out = []
    for k in samples:
        frames = np.asarray(run.link_poses[k, :, :3], dtype=float)
        out.append(np.vstack([np.zeros(3), frames, run.tip_executed[k]]))
    return out


def focus(*points, margin: float = 0.15) -> tuple[np.ndarray, np.ndarray]:
    """The box around ``points`` (arrays whose last axis is x, y, z), widened on every side by
    ``margin`` times its longest side: ``(lo, hi)``, each shape (3,)."""
    xyz = np.concatenate([np.asarray(p, dtype=float).reshape(-1, 3) for p in points])
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    pad = margin * max(float((hi - lo).max()), 1e-3)
    return lo - pad, hi + pad


def axes(lo, hi) -> dict:
    """A plotly scene's axis ranges ``lo``-``hi`` (each shape (3,)) at true scale."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    side = hi - lo
    out = {f"{a}axis_range": [float(lo[i]), float(hi[i])] for i, a in enumerate("xyz")}
    ratio = {a: float(side[i] / side.max()) for i, a in enumerate("xyz")}
    return {**out, "aspectmode": "manual", "aspectratio": ratio}


def _phantom(phantom, port) -> dict:
    boxes = phantom.boxes(port)
    corners = boxes.corners().reshape(-1, 3)
    faces = np.concatenate([_BOX_FACES + 8 * b for b in range(len(boxes.centres))])
    return {
        "x": corners[:, 0],
        "y": corners[:, 1],
        "z": corners[:, 2],
        "i": faces[:, 0],
        "j": faces[:, 1],
        "k": faces[:, 2],
    }


def scene(
    *,
    phantom=None,
    port=None,
    rcm=None,
    goal=None,
    demos=None,
    paths: dict | None = None,
    arm=None,
    bounds=None,
    title: str = "",
):
    """A rotatable 3-D figure of a scene (plotly).

    Parameters
    ----------
    phantom : rcmskill.sim.phantom.Phantom, optional
        Drawn with its port's hole at ``port`` (or at ``rcm``).
    port, rcm, goal : array_like, shape (3,), optional
        The new port, the original RCM, the goal.
    demos : ndarray, shape (n_demos, n_steps, 3), optional
    paths : dict of str to ndarray, optional
        Named paths, each (n_steps, 3) or a set (n, n_steps, 3); one trace each.
    arm : list of ndarray, optional
        Polylines of the arm (:func:`arm_segments`).
    bounds : tuple of array_like, optional
        The axes' ranges ``(lo, hi)``, each shape (3,): what the view shows at first (the
        phantom is cut there). Default: everything drawn but the phantom (:func:`bounds`).
    title : str

    Returns
    -------
    plotly.graph_objects.Figure
        Traces :data:`TRACES`, then one per path in ``paths``' order.
    """
    import plotly.graph_objects as go

    def point(name, p, colour, symbol):
        xyz = [] if p is None else [[float(v)] for v in np.asarray(p, dtype=float)]
        x, y, z = xyz if xyz else ([], [], [])
        return go.Scatter3d(
            x=x, y=y, z=z, mode="markers", name=name,
            marker={"size": 6, "color": colour, "symbol": symbol},
        )  # fmt: skip

    box = _phantom(phantom, port if port is not None else rcm) if phantom is not None else {}
    traces = [
        go.Mesh3d(**box, name="phantom", color="rgb(230,200,160)", opacity=0.25, flatshading=True),
        go.Scatter3d(
            **dict(zip("xyz", _lines(() if demos is None else demos), strict=True)),
            mode="lines",
            name="demonstrations",
            line={"color": "rgb(170,170,170)", "width": 2},
        ),  # fmt: skip
        point("P_RCM (incision)", rcm, "rgb(214,39,40)", "circle"),
        point("new port", port, "rgb(148,103,189)", "diamond"),
        point("goal", goal, "rgb(44,160,44)", "square"),
        go.Scatter3d(
            **dict(zip("xyz", _lines(arm or ()), strict=True)),
            mode="lines+markers",
            name="robot",
            line={"color": "rgb(60,60,60)", "width": 6},
            marker={"size": 3},
        ),  # fmt: skip
    ]
    for name, p in (paths or {}).items():
        p = np.asarray(p, dtype=float)
        many = p if p.ndim == 3 else p[None]
        line = {"width": 5 if p.ndim == 2 else 2}
        if name in PATH_COLOURS:
            line["color"] = PATH_COLOURS[name]
        traces.append(
            go.Scatter3d(
                **dict(zip("xyz", _lines(many), strict=True)), mode="lines", name=name, line=line
            )
        )
    if bounds is None:
        drawn = [*(paths or {}).values(), *(arm or ())]
        drawn += [p for p in (demos, rcm, port, goal) if p is not None]
        bounds = focus(*drawn) if drawn else None
    fig = go.Figure(traces)
    fig.update_layout(
        title=title,
        scene={
            **(axes(*bounds) if bounds is not None else {"aspectmode": "data"}),
            "xaxis_title": "x (m)",
            "yaxis_title": "y (m)",
            "zaxis_title": "z (m)",
        },
        margin={"l": 0, "r": 0, "t": 40 if title else 10, "b": 0},
        legend={"x": 0.0, "y": 1.0, "font": {"size": 10}},
        uirevision="keep",  # an update keeps the camera the user turned to
    )
    return fig


#: What :func:`interactive` draws of each notebook's arrays: name -> (key, path array or set).
_PATHS = {
    "demonstrations": ("reproductions_eq2_box1", "reproductions_tracking_box1"),
    "gmr_regression": ("dmp_path",),
    "pi2_original_rcm": ("means", "final_trajectory", "reference", "control_trajectory"),
    "pi2_new_rcm": ("means", "final_trajectory", "optimum_path", "per_step_trajectory"),
    "robot_run": ("tip_planned", "tip_executed"),
    "rcm_map": ("paths",),
}


def interactive(results_dir: str | Path, name: str):
    """The 3-D scene of notebook ``name``'s paths in a results folder.

    Parameters
    ----------
    results_dir : path
        A folder a run wrote (``data/<name>.npz``, ``config.yaml``).
    name : str
        A notebook with paths: a key of :data:`_PATHS` (``demonstrations``,
        ``pi2_new_rcm``, ...), or ``learners`` (each learner's final mean paths).

    Returns
    -------
    plotly.graph_objects.Figure

    Raises
    ------
    ValueError
        If ``name`` draws no paths, or the folder has not its arrays (naming the file).
    """
    import yaml

    from ..sim.phantom import Phantom, PhantomSettings

    root = Path(results_dir)
    if name not in _PATHS and name != "learners":
        raise ValueError(f"{name} has no paths to draw; choose from {[*_PATHS, 'learners']}")
    data_path = root / "data" / f"{name}.npz"
    if not data_path.exists():
        raise ValueError(f"{data_path} does not exist: run the notebook {name} into {root} first")
    config = root / "config.yaml"
    cfg = yaml.safe_load(config.read_text()) if config.exists() else {}
    rcm = (cfg.get("rcm") or {}).get("original")
    new = (cfg.get("rcm") or {}).get("new")
    goal = cfg.get("goal")
    phantom = None
    if rcm is not None:
        phantom = Phantom(rcm, PhantomSettings(**(cfg.get("phantom") or {})))
    demos = None
    demo_file = root / "data" / "demonstrations.npz"
    if demo_file.exists():
        with np.load(demo_file) as z:
            demos = z["demos"]
    paths = {}
    with np.load(data_path) as z:
        if name == "learners":
            for task in ("new_rcm", "original_rcm"):
                base, jac = z[f"{task}_path_base"], z[f"{task}_path_jacobian"]
                for learner, thetas in zip(z["learners"], z[f"{task}_theta_final"], strict=True):
                    paths[f"{task}: {learner}"] = base + np.tensordot(thetas, jac, 1)
                paths[f"{task}: optimum"] = base + np.tensordot(z[f"{task}_theta_optimum"], jac, 1)
        else:
            for key in _PATHS[name]:
                if key in z.files:
                    paths[key] = z[key]
    port = new if name in ("pi2_new_rcm", "robot_run", "learners") else None
    return scene(
        phantom=phantom, port=port, rcm=rcm, goal=goal, demos=demos, paths=paths, title=name
    )
