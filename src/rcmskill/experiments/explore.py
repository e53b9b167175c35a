"""What notebook ``09_explore`` computes for one choice of port, learner, budget and seed.

The port is a point of the phantom's upper wall, given by its offset in x and y from
``rcm.original`` within ``rcm_map.extent`` (so that every choice is a valid port, as the map's
are). The skill is the seed's (:func:`rcmskill.experiments.learn`); the task is Figs. 7-9's with
that port (:func:`rcmskill.experiments.new_rcm_problem`). The path is

- ``optimum``: the task's optimum (:func:`rcmskill.experiments.solve_optimum`), no learning;
- ``pi2``: the paper's PI2 exactly as notebook 05 runs it (``pi2.new``'s settings and its seed's
  generator), with ``budget`` rollouts (``pi2.new.n_updates = budget // n_rollouts``): at the
  task's own budget the very path ``python -m rcmskill.run pi2_new_rcm rcm.new=PORT`` learns;
- ``pibb``, ``pi2_cma``, ``cma_es``: the learner with ``learners.<name>``'s settings, as
  notebook 07 runs it (:func:`rcmskill.experiments.learners.run_learner`), learner seed
  ``seed``.

Its numbers are the other notebooks': the passage and the goal error (mm), the cost over the
task's optimum, the largest distance from the line broken at the port (mm), and whether the robot
executes it, in two stages: the plan (:func:`rcmskill.sim.robot.plan`: reach, joint limits and
contacts of the planned postures, a tenth of a second) and the physics run
(:func:`rcmskill.sim.robot.run` of that plan: the executed verdict and tracking). Nothing here
draws: the explore app (:mod:`rcmskill.pipeline.explore`) and
:func:`rcmskill.figures.interactive` do.

The optimum is searched with two threads (``workers``, :func:`rcmskill.learning.optimum.solve`),
the view's two cores; the saved results' optimum is the serial search's, which ends at the same
passage step on the ports measured (its cost the same to Clarabel's tolerance).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..core._settings import integer
from ..core.geometry import closest_approach, distance_to_segment
from ..learning import LearnerName, cost_at
from ._common import SKILL_SECTIONS, Learned, learn, learn_new_rcm, new_rcm_problem, phantom_of
from ._optimum import solve_optimum
from .learners import run_learner

__all__ = ["LEARNERS", "SECTIONS", "Choice", "Explored", "Explorer"]

SECTIONS = (*SKILL_SECTIONS, "pi2", "learner", "learners", "rcm_map", "robot", "phantom")
#: What the learner menu offers: the task's optimum, then every learner.
LEARNERS = ("optimum", *(str(n) for n in LearnerName))


@dataclass(frozen=True)
class Choice:
    """One choice of the explore view.

    Attributes
    ----------
    offset : (float, float)
        The port's x and y from ``rcm.original``, m, within ``rcm_map.extent``.
    learner : str
        One of :data:`LEARNERS`.
    budget : int
        Exploration rollouts (not read for ``optimum``).
    seed : int
        The run's seed (the demonstrations, the skill, the learner's draws).
    """

    offset: tuple[float, float]
    learner: str = "optimum"
    budget: int = 24_000
    seed: int = 0


@dataclass
class Explored:
    """The result of one :class:`Choice`.

    Attributes
    ----------
    choice : Choice
    port : ndarray, shape (3,)
    before, path : ndarray, shape (n_steps, 3)
        The demonstrated skill's path (the task's ``theta0``) and the adapted one.
    optimum_path : ndarray, shape (n_steps, 3)
    numbers : dict
        ``passage_mm``, ``goal_mm``, ``cost``, ``optimum``, ``cost_over_optimum``,
        ``line_distance_max_mm``; after :meth:`Explorer.plan` also ``robot`` (True when the
        robot can execute it), ``robot_reason`` (why not, '' if it can) and ``robot_stage``
        (``planned``); after :meth:`Explorer.execute` the executed run's verdict in those
        (``robot_stage`` ``executed``; the rule of the transfer map: joints inside their limits,
        no contact), ``robot_note`` (the plan's objection where the run has none, else '') and
        ``tip_rms_mm``, ``shaft_rcm_mm``, ``joint_margin_deg``, ``contacts``.
    plan : rcmskill.sim.robot.RobotPlan or None
        The joint path (:meth:`Explorer.plan`).
    robot : rcmskill.sim.robot.RobotRun or None
        The executed run (:meth:`Explorer.execute`).
    """

    choice: Choice
    port: np.ndarray
    before: np.ndarray
    path: np.ndarray
    optimum_path: np.ndarray
    numbers: dict
    plan: object = field(default=None, repr=False)
    robot: object = field(default=None, repr=False)


class Explorer:
    """The computations of the explore view, with what every choice shares kept.

    Parameters
    ----------
    cfg : rcmskill.pipeline.config.Config
        The checked config (its ``rcm_map.extent`` bounds the offsets).
    workers : int
        Threads of the optimum's search over the passage step.
    """

    def __init__(self, cfg, workers: int = 2) -> None:
        self.cfg = cfg
        self.workers = int(workers)
        self.phantom = phantom_of(cfg)
        self.origin = np.asarray(cfg.rcm.original, dtype=float)
        self.extent = np.asarray(cfg.rcm_map.extent, dtype=float)
        self._skills: dict[int, Learned] = {}
        self._optima: dict[tuple, dict] = {}

    def port(self, offset) -> np.ndarray:
        """The port on the upper wall at ``offset`` (x, y) from ``rcm.original``.

        Raises
        ------
        ValueError
            If the offset lies outside ``rcm_map.extent`` (naming it).
        """
        offset = np.asarray(offset, dtype=float)
        if offset.shape != (2,) or not np.all(np.abs(offset) <= self.extent + 1e-12):
            raise ValueError(
                f"offset={offset.tolist()} must be two numbers within rcm_map.extent="
                f"{self.extent.tolist()} (m from rcm.original)"
            )
        return self.phantom.on_wall((self.origin[:2] + offset)[None])[0]

    def config(self, choice: Choice):
        """The config of ``choice``: its seed and its port as ``rcm.new``."""
        port = self.port(choice.offset)
        rcm = dataclasses.replace(self.cfg.rcm, new=[float(x) for x in port])
        return dataclasses.replace(self.cfg, seed=int(choice.seed), rcm=rcm)

    def skill(self, seed: int) -> Learned:
        """The seed's skill (learned once)."""
        if seed not in self._skills:
            self._skills[seed] = learn(dataclasses.replace(self.cfg, seed=int(seed)))
        return self._skills[seed]

    def optimum(self, cfg, learned: Learned, problem, searching=None) -> dict:
        """The task's optimum (solved once per seed and port); ``searching`` as for
        :meth:`compute`."""
        key = (int(cfg.seed), tuple(cfg.rcm.new))
        if key not in self._optima:
            callback = None
            if searching is not None:

                def callback(step, cost, theta):
                    searching(step, cost, problem.rollout(np.asarray(theta)[None]).X[0])

            self._optima[key] = solve_optimum(
                cfg, "new_rcm", problem, workers=self.workers, callback=callback
            )
        return self._optima[key]

    def compute(self, choice: Choice, callback=None, searching=None) -> Explored:
        """The path and numbers of ``choice``.

        Parameters
        ----------
        choice : Choice
        callback : callable, optional
            ``callback(update, n_updates, mean_cost)`` after every update of a learner
            (:meth:`rcmskill.learning.base.Learner.run`); an exception it raises stops the run,
            which is how a newer choice cancels this one.
        searching : callable, optional
            ``searching(passage_step, convex_cost, path)`` with the best path so far after
            each round of the optimum's search (a port not solved before); an exception it
            raises stops the search.
        """
        if choice.learner not in LEARNERS:
            raise ValueError(f"learner={choice.learner!r} must be one of {list(LEARNERS)}")
        if not integer(0, 2**63 - 1).holds(choice.seed):  # the config's seed rule
            raise ValueError(f"seed={choice.seed!r} must be an integer in [0, 2**63)")
        cfg = self.config(choice)
        k = int(cfg.pi2.new.n_rollouts)
        if choice.learner == "pi2" and not integer(k).holds(choice.budget):  # the others check
            raise ValueError(  # their budgets themselves
                f"budget={choice.budget!r} must be an integer >= {k} for pi2 (one update of "
                f"pi2.new.n_rollouts={k} rollouts)"
            )
        learned = self.skill(choice.seed)
        port = np.asarray(cfg.rcm.new, dtype=float)
        problem = new_rcm_problem(cfg, learned)
        optimum = self.optimum(cfg, learned, problem, searching)
        if choice.learner == "optimum":
            path, cost = np.asarray(optimum["path"]), float(optimum["cost"])
        elif choice.learner == "pi2":
            task = cfg.pi2.new
            n_updates = max(1, int(choice.budget) // int(task.n_rollouts))
            pi2 = dataclasses.replace(cfg.pi2, new=dataclasses.replace(task, n_updates=n_updates))
            result = learn_new_rcm(dataclasses.replace(cfg, pi2=pi2), learned, callback=callback)
            path, cost = result.trajectory, float(result.final_cost)
        else:
            budget = dataclasses.replace(cfg.learners, budget=int(choice.budget))
            run_cfg = dataclasses.replace(cfg, learners=budget)
            result = run_learner(
                run_cfg, choice.learner, problem, "new_rcm", choice.seed, callback=callback
            )
            path, cost = result.trajectory, float(cost_at(result, [choice.budget])[0])
        start, goal = learned.start, learned.goal
        line = np.minimum(
            distance_to_segment(path, start, port), distance_to_segment(path, port, goal)
        )
        numbers = {
            "passage_mm": 1e3 * float(closest_approach(path, port)[0]),
            "goal_mm": 1e3 * float(np.linalg.norm(path[-1] - goal)),
            "cost": cost,
            "optimum": float(optimum["cost"]),
            "cost_over_optimum": cost / float(optimum["cost"]),
            "line_distance_max_mm": 1e3 * float(line.max()),
        }
        before = problem.rollout(problem.theta0[None]).X[0]
        return Explored(
            choice, port, before, np.asarray(path), np.asarray(optimum["path"]), numbers
        )

    def plan(self, explored: Explored) -> Explored:
        """Plan the adapted path on the robot (no physics): whether it can execute it, and why
        not (reach, joint limits, contact of the planned postures), into ``numbers``."""
        from ..sim import robot  # PyBullet only where the robot is needed

        n = explored.numbers
        cfg = self.config(explored.choice)
        try:
            plan = robot.plan(
                explored.path, explored.port, phantom=self.phantom, settings=cfg.robot
            )
        except ValueError as e:  # no posture reaches the path, or the path misses the port
            n.update(robot=False, robot_reason=str(e), robot_stage="planned")
            explored.plan = explored.robot = None
            return explored
        m = plan.metrics()
        reasons = []
        if m["at_limit"] > 0:
            reasons.append(f"a joint is held at its limit in {m['at_limit']} samples")
        if m["contacts"] > 0:
            reasons.append(f"the arm touches the phantom or the table in {m['contacts']} samples")
        n.update(robot=not reasons, robot_reason="; ".join(reasons), robot_stage="planned")
        explored.plan = plan
        return explored

    def execute(self, explored: Explored) -> Explored:
        """Run the adapted path on the robot (its plan, :meth:`plan`, first if not made); its
        numbers (or why it cannot) into ``numbers``."""
        from ..sim import robot  # PyBullet only where the robot is needed

        if explored.numbers.get("robot_stage") is None:
            self.plan(explored)
        n = explored.numbers
        if explored.plan is None:  # the plan found no posture: nothing to execute
            return explored
        planned = n["robot_reason"]
        cfg = self.config(explored.choice)
        run = robot.run(
            explored.path,
            explored.port,
            phantom=self.phantom,
            settings=cfg.robot,
            plan=explored.plan,
        )
        m = run.metrics()
        reasons = []
        if m["joint_margin_deg"] <= 0:
            reasons.append(f"a joint leaves its limits by {-m['joint_margin_deg']:.1f} deg")
        if m["contacts"] > 0:
            reasons.append(f"the arm touches the phantom or the table in {m['contacts']} samples")
        n.update(
            robot=not reasons,
            robot_reason="; ".join(reasons),
            robot_stage="executed",
            # the run's verdict is the map's rule (rcm_map); where the plan's differs, it shows
            robot_note=f"the plan: {planned}" if planned and not reasons else "",
            tip_rms_mm=float(m["tip_rms_mm"]),
            shaft_rcm_mm=float(m["shaft_rcm_max_mm"]),
            joint_margin_deg=float(m["joint_margin_deg"]),
            contacts=int(m["contacts"]),
        )
        explored.robot = run
        return explored
