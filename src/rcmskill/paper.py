"""The paper's numbers, in one place (sec. IV and METHOD.md).

Positions are metres in the robot base frame. These are the defaults of the
library's functions and of the structured configs under ``conf/``; a run
changes them through the config, never by editing code.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "P_RCM",
    "P_RCM_NEW",
    "GOAL_BELOW_RCM",
    "START_ABOVE_RCM",
    "START_RADIUS",
    "N_DEMOS",
    "N_SAMPLES",
    "RATE_HZ",
    "K_P",
    "ALPHA_S",
    "N_GMM",
    "ETA",
    "LAMBDA",
    "LWR_LINKS",
    "REACH",
    "default_goal",
    "default_start",
]

#: The original remote centre of motion (the incision), sec. IV.B.
P_RCM = np.array([-0.438, 0.4349, 0.2429])
#: The new RCM, never demonstrated, sec. IV.B.
P_RCM_NEW = np.array([-0.345, 0.4342, 0.2521])
#: The goal inside the cavity, relative to P_RCM (METHOD.md: 8 cm below the incision).
GOAL_BELOW_RCM = np.array([0.0, 0.0, -0.08])
#: Centre of the demonstrations' starts, relative to P_RCM (15 cm above it).
START_ABOVE_RCM = np.array([0.0, 0.0, 0.15])
#: Radius of the ball the demonstrations start in, in metres.
START_RADIUS = 0.05
#: Number of demonstrations (sec. IV.A).
N_DEMOS = 7
#: Common number of samples of a normalised demonstration (time is counted in samples).
N_SAMPLES = 1000
#: Recording rate of the demonstrations, in Hz.
RATE_HZ = 1000.0
#: Stiffness, per sample squared; K_v = sqrt(2 K_p) (sec. IV.B).
K_P = 1.0
#: Canonical system decay per sample (sec. IV.B).
ALPHA_S = 0.01
#: Number of GMM components (sec. IV.B).
N_GMM = 10
#: Cost weights eta_1 (distance to the start-goal line), eta_2 (acceleration), eta_3 (new RCM).
ETA = (1e6, 1e3, 1e10)
#: Inverse temperature of PI2's probabilities (the paper's 1/gamma).
LAMBDA = 10.0
#: KUKA LWR4+ lengths: base-shoulder, shoulder-elbow, elbow-wrist, wrist-flange (m).
LWR_LINKS = (0.3105, 0.4, 0.39, 0.078)
#: Farthest point from the base the arm's flange reaches (m): the sum of its lengths.
REACH = float(sum(LWR_LINKS))


def default_goal(rcm: np.ndarray = P_RCM) -> np.ndarray:
    """The goal g for an RCM: 8 cm below it. Returns ndarray, shape (3,)."""
    return np.asarray(rcm, dtype=float) + GOAL_BELOW_RCM


def default_start(rcm: np.ndarray = P_RCM) -> np.ndarray:
    """The centre of the demonstrations' starts: 15 cm above the RCM. Returns shape (3,)."""
    return np.asarray(rcm, dtype=float) + START_ABOVE_RCM
