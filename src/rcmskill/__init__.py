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
- ``h_k``: GMR activations of eq. (9), shape (n, K);
- ``F``: forcing term of eq. (1), shape (..., n_steps, dim).

Modules: :mod:`~rcmskill.demos` (demonstrations), :mod:`~rcmskill.dmp` (eq. 1-2),
:mod:`~rcmskill.gmr` (eqs. 3-10), :mod:`~rcmskill.skill` (demonstrations to a
skill), :mod:`~rcmskill.costs` and :mod:`~rcmskill.pi2` (eqs. 11-15),
:mod:`~rcmskill.tasks` (sec. IV.B), :mod:`~rcmskill.geometry`,
:mod:`~rcmskill.paper` (the paper's numbers).
"""

from . import costs, demos, dmp, geometry, gmr, paper, pi2, skill, tasks
from .dmp import DMP, Rollout
from .gmr import GMR, fit_gmm
from .pi2 import PI2
from .skill import Skill, learn_skill

__all__ = [
    "DMP",
    "GMR",
    "PI2",
    "Rollout",
    "Skill",
    "costs",
    "demos",
    "dmp",
    "fit_gmm",
    "geometry",
    "gmr",
    "learn_skill",
    "paper",
    "pi2",
    "skill",
    "tasks",
]

__version__ = "0.1.0"
