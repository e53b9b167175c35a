"""The model of the skill: the DMP of eq. (1), the GMM/GMR of eqs. (3)-(10), eq. (2), geometry.

- :mod:`~rcmskill.core.dmp`: :class:`DMP`, the DMP of eq. (1), batched over rollouts;
- :mod:`~rcmskill.core.gmr`: :func:`fit_gmm` (EM, scikit-learn) and :class:`GMR` (eqs. 7-10);
- :mod:`~rcmskill.core.skill`: :func:`learn_skill`, demonstrations to a skill (sec. III.A-C);
- :mod:`~rcmskill.core.attractors`: eq. (2), the mixture of attractors of Fig. 3;
- :mod:`~rcmskill.core.geometry`: distances between paths, points and segments;
- :mod:`~rcmskill.core.export`: the skill as a documented JSON file (``rcmskill.skill/1``);
- :mod:`~rcmskill.core.paper`: the paper's scene (P_RCM, P_RCM_new, the goal).

Each class keeps its defaults in a settings dataclass (:class:`DMPSettings`,
:class:`SkillSettings`, :class:`AttractorSettings`), whose fields carry their rules
(:mod:`._settings`); the pipeline's config is composed from them.
"""

from __future__ import annotations

from .attractors import Attractors, AttractorSettings, Reading, fit_attractors, fit_position
from .dmp import DMP, DMPSettings, Rollout, Scaling, integrate
from .geometry import closest_approach, distance_to_segment, norm
from .gmr import GMR, Covariance, GMMSettings, Init, MixtureFit, fit_gmm
from .paper import GOAL, N_STEPS, P_RCM, P_RCM_NEW
from .skill import Skill, SkillSettings, learn_skill

__all__ = [
    "DMP",
    "GMR",
    "GOAL",
    "N_STEPS",
    "P_RCM",
    "P_RCM_NEW",
    "AttractorSettings",
    "Attractors",
    "Covariance",
    "DMPSettings",
    "GMMSettings",
    "Init",
    "MixtureFit",
    "Reading",
    "Rollout",
    "Scaling",
    "Skill",
    "SkillSettings",
    "closest_approach",
    "distance_to_segment",
    "fit_attractors",
    "fit_gmm",
    "fit_position",
    "integrate",
    "learn_skill",
    "norm",
]
