"""Shared fixtures: the paper's config, its default synthetic demonstrations and their skill.

``make_dmp`` builds the small DMPs of the fast tests (every setting not given is the DMP's own
default); ``make_problem`` a :class:`rcmskill.learning.problem.Problem` on such a DMP, every field
given.

The tests run with one BLAS and OpenMP thread, as the app and the notebooks do
(:func:`rcmskill.pipeline.environment.single_threaded`): the numbers then do not depend on which
test modules were collected (a matrix product's rounding
depends on how many threads share it), and EM is not slowed by threads competing for a busy
machine's cores (on two busy cores the skill's EM took 8 s with threads, 1.2 s without).
scikit-learn (and with it SciPy's own OpenBLAS) is imported first: a limit covers only the
libraries already loaded.
"""

from __future__ import annotations

import numpy as np
import pytest
import sklearn.mixture  # noqa: F401  (loads SciPy's OpenBLAS before the limit below)
from threadpoolctl import threadpool_limits

from rcmskill import demos
from rcmskill.core.dmp import DMP
from rcmskill.core.skill import learn_skill
from rcmskill.learning.problem import Problem
from rcmskill.pipeline.config import Config

_THREADS = threadpool_limits(limits=1)


def _make_dmp(n_basis: int, n_steps: int, **settings) -> DMP:
    """``DMP(n_basis, n_steps, **settings)``: the DMP's own defaults for the rest."""
    return DMP(n_basis, n_steps, **settings)


@pytest.fixture(scope="session")
def make_dmp():
    """The factory ``make_dmp(n_basis, n_steps, **settings) -> DMP``."""
    return _make_dmp


def _make_problem(
    dmp: DMP,
    cost,
    *,
    x0,
    goal,
    theta0=None,
    learn_goal: bool,
    control_weight: float,
    fix_start: bool,
    rcm=None,
) -> Problem:
    """A task on ``dmp``: the forcing factor of ``x0`` and ``goal``; ``theta0`` zeros (and the
    goal, where it is learned) unless given."""
    x0, goal = np.asarray(x0, dtype=float), np.asarray(goal, dtype=float)
    if theta0 is None:
        theta0 = np.zeros(len(x0) * dmp.n_basis)
        if learn_goal:
            theta0 = np.r_[theta0, goal]
    return Problem(
        "test",
        dmp,
        cost,
        x0,
        goal,
        dmp.scale(x0, goal),
        theta0,
        learn_goal=learn_goal,
        control_weight=control_weight,
        fix_start=fix_start,
        rcm=rcm,
    )


@pytest.fixture(scope="session")
def make_problem():
    """The factory ``make_problem(dmp, cost, *, x0, goal, theta0=None, learn_goal,
    control_weight, fix_start, rcm=None) -> Problem``."""
    return _make_problem


@pytest.fixture(scope="session")
def cfg() -> Config:
    """The paper profile."""
    return Config()


@pytest.fixture(scope="session")
def demonstrations(cfg) -> np.ndarray:
    """The default synthetic demonstrations, seed 0: shape (7, 1000, 3)."""
    return demos.synthesize(cfg.demos, rcm=cfg.rcm.original, goal=cfg.goal, seed=0)


@pytest.fixture(scope="session")
def skill(cfg, demonstrations):
    """The skill learned from them with the paper's DMP and GMM, seed 0."""
    dmp = DMP.from_settings(cfg.dmp, demonstrations.shape[1])
    return learn_skill(demonstrations, dmp=dmp, settings=cfg.gmm, goal=np.asarray(cfg.goal))
