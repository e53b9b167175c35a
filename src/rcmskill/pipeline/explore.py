"""The explore view of notebook ``09_explore``: move the port on the phantom's wall, pick a
learner, and watch the skill adapt in a 3-D view you can turn.

Widgets (ipywidgets) choose the port (two sliders in the wall's plane, offsets from
``rcm.original`` within ``rcm_map.extent``: every choice is a valid port), the learner
(:data:`rcmskill.experiments.explore.LEARNERS`), its budget and the seed; a plotly
``FigureWidget`` (:func:`rcmskill.figures.scene`) shows the phantom, both ports, the goal, the
demonstrations, the skill before adaptation, the adapted path and the task's optimum; a panel
beside it the choice's numbers, and whether the robot executes it; a button draws the arm at a
few samples of that run, from its own link frames.

Every change is computed by :class:`rcmskill.experiments.explore.Explorer` (the other notebooks'
functions) in a thread of its own, so that the view stays live: a learner shows its progress,
the optimum's search its best path so far after each round, and a newer change cancels an
older one at the older's next update or round (the callback raises); one choice computes at a
time, so a burst of changes costs the last one the rest of the older's round or robot stage.
The path and numbers are drawn first, then the robot's verdict from its plan (reach, joint
limits, contact of the planned postures), then the executed run's verdict and tracking.
"""

from __future__ import annotations

import html
import threading
import time

import numpy as np

from ..experiments.explore import LEARNERS, Choice, Explorer

__all__ = ["ExploreApp", "app"]


class _Stale(Exception):
    """A newer choice was made: this one's work is dropped."""


def _row(label: str, value: str) -> str:
    return f"<tr><td style='padding-right:1em'>{label}</td><td><b>{value}</b></td></tr>"


def _status(learner: str, timings: dict, then: str = "") -> str:
    """The status line of a choice: its stages' times so far, then what comes next."""
    done = [f"drawn in {timings['drawn_s']:.1f} s"]
    if "verdict_s" in timings:
        done.append(f"the robot's verdict from its plan in {timings['verdict_s']:.1f} s")
    if "robot_s" in timings:
        done.append(f"from its run in {timings['robot_s']:.1f} s")
    return f"{html.escape(learner)}: " + ", ".join(done) + then


class ExploreApp:
    """The widgets, the 3-D view and the computation behind them.

    Parameters
    ----------
    cfg : rcmskill.pipeline.config.Config
        The checked config (``rcm.new`` is where the port starts).
    learner : str
        The learner chosen first (``optimum``: no learning, about a second a change).
    budget : int, optional
        Exploration rollouts (default: the paper's PI2 budget, ``pi2.new``'s).
    """

    def __init__(self, cfg, learner: str = "optimum", budget: int | None = None) -> None:
        import ipywidgets as w
        import plotly.graph_objects as go

        self.explorer = Explorer(cfg)
        task = cfg.pi2.new
        budget = int(task.n_updates) * int(task.n_rollouts) if budget is None else int(budget)
        ex, ey = (float(v) for v in cfg.rcm_map.extent)
        start = np.asarray(cfg.rcm.new, dtype=float) - np.asarray(cfg.rcm.original, dtype=float)
        start = np.clip(start[:2], [-ex, -ey], [ex, ey])

        def slider(label, value, half):
            return w.FloatSlider(
                value=float(value), min=-half, max=half, step=0.001, description=label,
                readout_format=".3f", continuous_update=False, style={"description_width": "6em"},
            )  # fmt: skip

        self.x = slider("port Δx (m)", start[0], ex)
        self.y = slider("port Δy (m)", start[1], ey)
        self.x.tooltip = self.y.tooltip = (
            "the new port's offset from rcm.original in the upper wall's plane"
        )
        self.learner = w.Dropdown(options=list(LEARNERS), value=learner, description="learner")
        self.budget = w.BoundedIntText(
            value=budget, min=100, max=1_000_000, step=1000, description="rollouts"
        )
        self.seed = w.BoundedIntText(value=int(cfg.seed), min=0, max=2**31 - 1, description="seed")
        self.show_robot = w.ToggleButton(value=False, description="show the robot", icon="android")
        self.progress = w.FloatProgress(value=0.0, min=0.0, max=1.0, description="working")
        self.status = w.HTML()
        self.numbers = w.HTML()
        # The view's box: every port the sliders reach, the goal (and, once known, the paths).
        corners = [self.explorer.port((sx * ex, sy * ey)) for sx in (-1, 1) for sy in (-1, 1)]
        self._reach = [np.asarray(corners), np.asarray(cfg.goal, dtype=float)]
        self.figure = go.FigureWidget(self._scene(None))
        self.figure.update_layout(width=600, height=600)
        side = w.VBox(
            [self.x, self.y, self.learner, self.budget, self.seed, self.show_robot,
             self.progress, self.status, self.numbers],
            layout={"width": "27em", "flex": "0 0 auto"},
        )  # fmt: skip
        view = w.Box([self.figure], layout={"flex": "1 1 auto", "min_width": "24em"})
        self.widget = w.HBox([side, view])
        self._generation = 0
        self._lock = threading.Lock()
        # one choice computes at a time: a newer one waits for the older to stop (at its next
        # update or round) instead of sharing the cores with it
        self._busy = threading.Lock()
        self._thread: threading.Thread | None = None
        self.result = None
        #: Seconds of the last choice, from the change: ``first_s`` (the search's first path,
        #: a port not solved before), ``drawn_s`` (the path and numbers), ``verdict_s`` (the
        #: robot's verdict from its plan), ``robot_s`` (the executed run's).
        self.timings: dict[str, float] = {}
        for control in (self.x, self.y, self.learner, self.budget, self.seed):
            control.observe(lambda change: self.update(), names="value")
        self.show_robot.observe(lambda change: self._draw_robot(), names="value")

    # -- what the widgets ask for ---------------------------------------------------------
    def choice(self) -> Choice:
        """The choice the widgets show."""
        return Choice(
            offset=(float(self.x.value), float(self.y.value)),
            learner=str(self.learner.value),
            budget=int(self.budget.value),
            seed=int(self.seed.value),
        )

    def update(self, wait: bool = False) -> None:
        """Compute the widgets' choice in a new thread (cancelling the older one's work)."""
        with self._lock:
            self._generation += 1
            generation = self._generation
        thread = threading.Thread(target=self._work, args=(generation, self.choice()), daemon=True)
        self._thread = thread
        thread.start()
        if wait:
            self.wait()

    def wait(self, timeout: float | None = None) -> None:
        """Wait for the latest choice's work (and its robot run) to finish. An interrupt while
        waiting (Ctrl-C, the kernel's interrupt) cancels that work, which stops at its next
        learner update or search round (a robot plan or run under way ends first, some 0.1-0.6
        s), and is raised."""
        if self._thread is None:
            return
        end = None if timeout is None else time.monotonic() + timeout
        try:
            # in slices: a join that waits for good is not woken by an interrupt
            while self._thread.is_alive():
                left = 0.1 if end is None else min(0.1, end - time.monotonic())
                if left <= 0:
                    return
                self._thread.join(left)
        except KeyboardInterrupt:
            self.cancel()
            raise

    def cancel(self) -> None:
        """Drop the current choice's work: it stops at its next update or round."""
        with self._lock:
            self._generation += 1
        self.progress.bar_style = "warning"
        self.status.value = "stopped"

    def _current(self, generation: int) -> None:
        if generation != self._generation:
            raise _Stale

    def _work(self, generation: int, choice: Choice) -> None:
        t0 = time.perf_counter()  # the change's time counts the wait for an older one
        with self._busy:
            if generation == self._generation:  # else a newer choice came while it waited
                self._compute(generation, choice, t0)

    def _compute(self, generation: int, choice: Choice, t0: float) -> None:
        timings: dict[str, float] = {}
        self.progress.value, self.progress.bar_style = 0.0, "info"
        self.status.value = f"computing {html.escape(choice.learner)}..."

        def callback(update, n_updates, cost):
            self._current(generation)
            self.progress.value = update / n_updates

        def searching(step, cost, path):
            self._current(generation)
            if self._draw_path(path):
                timings.setdefault("first_s", time.perf_counter() - t0)
            self.status.value = (
                f"the optimum: searching the passage step, best so far t* = {step} "
                f"({time.perf_counter() - t0:.1f} s)..."
            )

        try:
            result = self.explorer.compute(choice, callback=callback, searching=searching)
            self._current(generation)
            timings["drawn_s"] = time.perf_counter() - t0
            self.result = result
            self._draw(result)
            self.status.value = _status(choice.learner, timings, "; the robot plans...")
            stages = (
                ("verdict_s", self.explorer.plan, "; the robot runs..."),
                ("robot_s", self.explorer.execute, ""),
            )
            for key, stage, then in stages:
                stage(result)
                self._current(generation)
                timings[key] = time.perf_counter() - t0
                self.timings = dict(timings)
                self._show_numbers(result)
                if result.plan is None:  # no posture reaches it: there is no run to make
                    self.status.value = _status(choice.learner, timings, "; nothing to run")
                    break
                self.status.value = _status(choice.learner, timings, then)
            self._draw_robot()
            self._current(generation)
            self.progress.value, self.progress.bar_style = 1.0, "success"
        except _Stale:
            return
        except Exception as e:  # noqa: BLE001 - shown, never swallowed
            if generation == self._generation:
                self.progress.bar_style = "danger"
                self.status.value = (
                    f"<span style='color:#c00'>{html.escape(type(e).__name__)}: "
                    f"{html.escape(str(e))}</span>"
                )

    # -- drawing --------------------------------------------------------------------------
    def _scene(self, result):
        from ..figures.interactive import focus, scene

        e = self.explorer
        if result is None:
            port = np.asarray(e.cfg.rcm.new, dtype=float)
            return scene(
                phantom=e.phantom, port=port, rcm=e.origin, goal=e.cfg.goal, paths={},
                bounds=focus(*self._reach, e.origin),
            )  # fmt: skip
        learned = e.skill(result.choice.seed)
        drawn = [*self._reach, learned.demos, result.before, result.path]
        if self.show_robot.value and result.robot is not None:
            drawn.append(np.zeros(3))  # the arm from its base
        return scene(
            bounds=focus(*drawn),
            phantom=e.phantom,
            port=result.port,
            rcm=e.origin,
            goal=learned.goal,
            demos=learned.demos,
            paths={
                "before": result.before,
                "optimum": result.optimum_path,
                "adapted": result.path,
            },
        )

    def _draw(self, result) -> None:
        """Put ``result``'s traces into the figure in place (the camera stays)."""
        new = self._scene(result)
        with self.figure.batch_update():
            if len(self.figure.data) != len(new.data):
                self.figure.data = ()
                for trace in new.data:
                    self.figure.add_trace(trace)
            else:
                for old, trace in zip(self.figure.data, new.data, strict=True):
                    for key in ("x", "y", "z", "i", "j", "k"):
                        if key in trace and trace[key] is not None:
                            old[key] = trace[key]
            self._frame(new)
        self._show_numbers(result)

    def _draw_path(self, path) -> bool:
        """Put ``path`` into the adapted path's trace, if the view has one (True then)."""
        from ..figures.interactive import _lines

        trace = next((t for t in self.figure.data if t.name == "adapted"), None)
        if trace is None:
            return False
        xs, ys, zs = _lines([np.asarray(path)])
        with self.figure.batch_update():
            trace.x, trace.y, trace.z = xs, ys, zs
        return True

    def _draw_robot(self) -> None:
        from ..figures.interactive import _lines, arm_segments
        from ..sim.robot.render import key_samples

        result = self.result
        robot = next(t for t in self.figure.data if t.name == "robot")
        run = None if result is None else result.robot
        shown = self.show_robot.value and run is not None
        xs, ys, zs = _lines(arm_segments(run, key_samples(run.inserted, 4)) if shown else ())
        with self.figure.batch_update():
            robot.x, robot.y, robot.z = xs, ys, zs
            if result is not None:
                self._frame(self._scene(result))

    def _frame(self, new) -> None:
        """Take ``new``'s axis ranges where they differ (a turned camera stays)."""
        for axis in ("xaxis", "yaxis", "zaxis"):
            if self.figure.layout.scene[axis].range != new.layout.scene[axis].range:
                self.figure.layout.scene[axis].range = new.layout.scene[axis].range
        if self.figure.layout.scene.aspectratio != new.layout.scene.aspectratio:
            self.figure.layout.scene.aspectratio = new.layout.scene.aspectratio

    def _show_numbers(self, result) -> None:
        n = result.numbers
        rows = [
            _row("port (m)", ", ".join(f"{v:.4f}" for v in result.port)),
            _row("passage (mm)", f"{n['passage_mm']:.3f}"),
            _row("goal error (mm)", f"{n['goal_mm']:.3f}"),
            _row("cost / the task's optimum", f"{n['cost_over_optimum']:.3f}"),
            _row("largest distance from the broken line (mm)", f"{n['line_distance_max_mm']:.2f}"),
        ]
        if "robot" in n:
            verdict = "executes it" if n["robot"] else "cannot: " + html.escape(n["robot_reason"])
            if n.get("robot_stage") == "planned" and result.plan is not None:
                verdict = ("can execute it" if n["robot"] else verdict) + " (planned; it runs...)"
            rows.append(_row("robot", verdict))
            if n.get("robot_note"):
                rows.append(_row("robot, noted", html.escape(n["robot_note"])))
            if "tip_rms_mm" in n:
                rows.append(_row("robot tip RMS (mm)", f"{n['tip_rms_mm']:.3f}"))
                rows.append(_row("shaft from the RCM, largest (mm)", f"{n['shaft_rcm_mm']:.3f}"))
                rows.append(_row("joint margin (deg)", f"{n['joint_margin_deg']:.1f}"))
        self.numbers.value = "<table>" + "".join(rows) + "</table>"

    def _ipython_display_(self) -> None:
        from IPython.display import display

        display(self.widget)


def app(cfg, learner: str = "optimum", budget: int | None = None) -> ExploreApp:
    """The explore view of ``cfg``, its first choice computed (so that a notebook run without a
    browser, papermill's, holds the view's data too)."""
    view = ExploreApp(cfg, learner=learner, budget=budget)
    view.update(wait=True)
    return view
