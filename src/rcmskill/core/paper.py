"""The numbers the paper gives for its scene (sec. IV.B), in metres in the robot base frame.

``P_RCM`` is the demonstrated incision, ``P_RCM_NEW`` the port the skill is adapted to, never
demonstrated; ``GOAL`` the target inside the phantom, 8 cm below ``P_RCM`` (the paper gives no
goal; it stays where it is when the port moves). ``N_STEPS`` is the number of samples of a
movement: time is counted in samples, about a thousand per movement (docs/method.md).
"""

from __future__ import annotations

__all__ = ["GOAL", "N_STEPS", "P_RCM", "P_RCM_NEW"]

#: The original remote centre of motion (the demonstrated incision), m.
P_RCM = (-0.438, 0.4349, 0.2429)
#: The new remote centre of motion, never demonstrated, m.
P_RCM_NEW = (-0.345, 0.4342, 0.2521)
#: The target inside the cavity, 8 cm below P_RCM, m.
GOAL = (P_RCM[0], P_RCM[1], P_RCM[2] - 0.08)
#: Samples of a movement.
N_STEPS = 1000
