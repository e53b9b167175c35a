"""Learning the skill: the tasks of sec. IV.B, PI2 and the other learners, and each task's optimum.

- :mod:`~rcmskill.learning.costs`: the cost terms of eqs. (11)-(12) and sec. IV.B;
- :mod:`~rcmskill.learning.problem`: a task in the parameters a learner changes
  (``theta = (omega, g)``), its rollouts, cost and held start;
- :mod:`~rcmskill.learning.tasks`: the original-RCM task (Fig. 6) and the new-RCM task
  (Figs. 7-9), their settings, and :func:`learn`;
- :mod:`~rcmskill.learning.base`: the :class:`Learner` contract and the loop every learner runs;
- :mod:`~rcmskill.learning.pi2`: the paper's per-time-step PI2 (eqs. 11-15, Algorithm 1);
- :mod:`~rcmskill.learning.pibb`, :mod:`~rcmskill.learning.pi2_cma`,
  :mod:`~rcmskill.learning.cma_es`: PI-BB, PI2-CMA and CMA-ES (Fig. 12);
- :mod:`~rcmskill.learning.optimum`: the optimum of a task's cost (Clarabel; global at each
  passage step);
- :mod:`~rcmskill.learning.result`: what every learner returns.

Notation: ``K`` rollouts per update, ``N`` steps, ``theta`` of ``n_params`` entries; ``z`` the
whitened coordinates of ``A theta = b`` (``n_free`` of them) in which the model-free learners'
Gaussians live: ``theta = theta0 + B z``, ``z ~ N(0, I)`` being the initial exploration
``problem.exploration(noise, goal_noise)`` held to the start (:mod:`._subspace`).
"""

from __future__ import annotations

import enum

from .base import Learner
from .cma_es import CMAES, CMAESSettings
from .pi2 import PI2, PI2Settings
from .pi2_cma import PI2CMA, PI2CMASettings
from .pibb import PIBB, PIBBSettings, pibb_weights
from .problem import Problem
from .result import LearningResult, cost_at
from .tasks import CostSettings, NewTask, OriginalTask, learn, new_problem, original_problem

__all__ = [
    "CMAES",
    "LEARNERS",
    "PI2",
    "PI2CMA",
    "PIBB",
    "CMAESSettings",
    "CostSettings",
    "Learner",
    "LearnerName",
    "LearningResult",
    "NewTask",
    "OriginalTask",
    "PI2CMASettings",
    "PI2Settings",
    "PIBBSettings",
    "Problem",
    "cost_at",
    "learn",
    "make",
    "new_problem",
    "original_problem",
    "pibb_weights",
]

#: Every learner, by name: the one list of them.
LEARNERS: dict[str, type[Learner]] = {cls.name: cls for cls in (PI2, PIBB, PI2CMA, CMAES)}
#: The learners' names as a choice (for settings that name a learner).
LearnerName = enum.StrEnum("LearnerName", {name: name for name in LEARNERS})
LearnerName.__doc__ = "A learner's name (a key of :data:`LEARNERS`)."


def make(name: str, settings=None) -> Learner:
    """The learner ``name`` with ``settings``.

    Parameters
    ----------
    name : str
        A key of :data:`LEARNERS`.
    settings : settings dataclass, dict or None
        The learner's settings object, a dict of its fields (each checked), or None for the
        defaults.

    Returns
    -------
    Learner
    """
    if name not in LEARNERS:
        raise ValueError(f"unknown learner {name!r}; known: {list(LEARNERS)}")
    cls = LEARNERS[name]
    if isinstance(settings, dict):
        fields = set(cls.Settings.__dataclass_fields__)
        unknown = sorted(set(settings) - fields)
        if unknown:
            raise ValueError(
                f"{cls.Settings.__name__} has no setting {unknown}; known: {sorted(fields)}"
            )
        settings = cls.Settings(**settings)
    elif settings is not None and not isinstance(settings, cls.Settings):
        raise ValueError(
            f"settings of {name!r} must be a {cls.Settings.__name__} or a dict, "
            f"got {type(settings).__name__}"
        )
    return cls(settings)
