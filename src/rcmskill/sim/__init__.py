"""The simulated world: the phantom abdomen, and the arms in PyBullet.

- :mod:`~rcmskill.sim.phantom`: :class:`Phantom`, a box of walls whose upper wall holds the ports;
- :mod:`~rcmskill.sim.robot`: the LWR4+ (and the iiwa) with a straight tool executing a tip path
  through a remote centre of motion (Figs. 10-11); imported when first used (PyBullet).
"""

from __future__ import annotations

from .phantom import TABLE_TOP, Boxes, Phantom, PhantomSettings

__all__ = ["TABLE_TOP", "Boxes", "Phantom", "PhantomSettings"]
