"""rcmskill: learning a surgical puncture through a remote centre of motion.

A reproduction of "Reinforcement Learning Based Manipulation Skill Transferring
for Robot-assisted Minimally Invasive Surgery": demonstrations are encoded by a
dynamic movement primitive whose forcing term is a GMM/GMR regression, and PI2
adapts it offline so that the tool passes a remote centre of motion (RCM)
that was never demonstrated.

Notation (used by every module):

- ``t``: time step, in samples (``dt = 1``, about 1000 samples a movement);
- ``s``: phase of the canonical system, ``s_t = exp(-alpha_s t)``, from 1 towards 0;
- ``X``, ``V``, ``A``: position (m), velocity and acceleration of the tool tip,
  arrays of shape (n_rollouts, n_steps, 3) in the robot base frame;
- ``g``: goal; ``X_0``: start; ``P_RCM``: the incision;
- ``h(s)``: the DMP's normalised basis, shape (n_steps, n_basis); ``omega``: its
  weights, shape (dim, n_basis) or (n_rollouts, dim, n_basis);
- ``theta``: what a learner changes, omega flattened row-major, then g where it is learned;
- ``h_k``: GMR activations of eq. (9), shape (n, K);
- ``F``: forcing term of eq. (1), shape (..., n_steps, dim).

The library is layered; imports point down only (the README's layout; import-linter checks it):

- the science, usable alone in a few lines and with the paper's defaults:
  :mod:`~rcmskill.core` (DMP, GMM/GMR, eq. 2), :mod:`~rcmskill.demos` (demonstrations),
  :mod:`~rcmskill.learning` (the tasks, PI2 and the other learners, the optimum),
  :mod:`~rcmskill.sim` (the phantom and the robot);
- :mod:`~rcmskill.figures`: one module per figure;
- :mod:`~rcmskill.experiments`: one module per notebook, a config to an outcome;
- :mod:`~rcmskill.pipeline`: the config, the app, the notebooks' kernels, the results folder;
- :mod:`~rcmskill.reporting`: statistics over seeds, the README's tables, the benchmark.

Names are imported when first used, so that ``import rcmskill`` stays cheap and a notebook pays
only for what it uses (scikit-learn for EM, cvxpy for the optimum, PyBullet for the robot)::

    from rcmskill import demos, learn, learn_skill, new_problem, run_robot, solve_optimum

    X = demos.synthesize(seed=0)                  # the paper's seven demonstrations
    skill = learn_skill(X)                        # eqs. (1)-(10)
    result = learn(new_problem(skill), rng=0)     # PI2 through P_RCM_new
"""

from __future__ import annotations

import importlib

__version__ = "0.3.0"

#: Top-level name -> (module, attribute).
_NAMES = {
    "DMP": ("core.dmp", "DMP"),
    "DMPSettings": ("core.dmp", "DMPSettings"),
    "SkillSettings": ("core.skill", "SkillSettings"),
    "GMR": ("core.gmr", "GMR"),
    "Skill": ("core.skill", "Skill"),
    "fit_gmm": ("core.gmr", "fit_gmm"),
    "learn_skill": ("core.skill", "learn_skill"),
    "fit_attractors": ("core.attractors", "fit_attractors"),
    "GOAL": ("core.paper", "GOAL"),
    "P_RCM": ("core.paper", "P_RCM"),
    "P_RCM_NEW": ("core.paper", "P_RCM_NEW"),
    "Problem": ("learning.problem", "Problem"),
    "new_problem": ("learning.tasks", "new_problem"),
    "original_problem": ("learning.tasks", "original_problem"),
    "learn": ("learning.tasks", "learn"),
    "PI2": ("learning.pi2", "PI2"),
    "PIBB": ("learning.pibb", "PIBB"),
    "PI2CMA": ("learning.pi2_cma", "PI2CMA"),
    "CMAES": ("learning.cma_es", "CMAES"),
    "solve_optimum": ("learning.optimum", "solve"),
    "Phantom": ("sim.phantom", "Phantom"),
    "PhantomSettings": ("sim.phantom", "PhantomSettings"),
    "RobotSettings": ("sim.robot.execution", "RobotSettings"),
    "run_robot": ("sim.robot.execution", "run"),
}
_PACKAGES = (
    "core",
    "demos",
    "experiments",
    "figures",
    "learning",
    "pipeline",
    "reporting",
    "sim",
)

__all__ = sorted([*_NAMES, *_PACKAGES])


def __getattr__(name: str):
    if name in _NAMES:
        module, attr = _NAMES[name]
        return getattr(importlib.import_module(f".{module}", __name__), attr)
    if name in _PACKAGES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'rcmskill' has no attribute {name!r}")


def __dir__():
    return __all__
