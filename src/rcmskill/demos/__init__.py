"""Demonstrations of the puncture: the synthetic demonstrator and real recordings from files.

Every demonstration is a tool-tip path, metres in the robot base frame, normalised to a common
number of samples: an array ``X`` of shape (n_demos, n_samples, 3).

- :mod:`~rcmskill.demos.synthetic`: :func:`synthesize` the paper's seven (:class:`SyntheticDemos`);
- :mod:`~rcmskill.demos.files`: :func:`load` CSV or NPZ files (:class:`FileDemos`), units and the
  sensor's pose;
- :mod:`~rcmskill.demos.recording`: :func:`check_recording`, :func:`normalise`;
- :mod:`~rcmskill.demos.incision`: :func:`estimate_rcm`, where the demonstrations come together.
"""

from __future__ import annotations

import numpy as np

from .files import FileDemos, Units, load, load_recordings, save_csv, sensor_to_base
from .incision import estimate_rcm
from .recording import MAX_DISTANCE, check_recording, normalise
from .synthetic import SyntheticDemos, record, synthesize

__all__ = [
    "MAX_DISTANCE",
    "FileDemos",
    "SyntheticDemos",
    "Units",
    "check_recording",
    "estimate_rcm",
    "from_settings",
    "load",
    "load_recordings",
    "normalise",
    "record",
    "save_csv",
    "sensor_to_base",
    "synthesize",
]


def from_settings(settings: SyntheticDemos | FileDemos, *, rcm, goal, seed) -> np.ndarray:
    """The demonstrations a settings object names: synthetic, or read from files.

    Parameters
    ----------
    settings : SyntheticDemos or FileDemos
    rcm, goal : array_like, shape (3,)
        Incision and target of the synthetic demonstrator (unused for files).
    seed : int or numpy.random.Generator
        Seeds the synthetic demonstrator.

    Returns
    -------
    ndarray, shape (n_demos, n_samples, 3)
    """
    if isinstance(settings, FileDemos):
        if settings.path in (None, "", "???"):
            raise ValueError("demos.path is missing: demos=file needs demos.path=FILE, DIR or GLOB")
        return load(
            settings.path,
            int(settings.n_samples),
            rate=float(settings.rate),
            units=settings.units,
            transform=settings.transform,
        )
    if not isinstance(settings, SyntheticDemos):
        raise ValueError(
            f"demos must be SyntheticDemos or FileDemos settings, got {type(settings).__name__}"
        )
    return synthesize(settings, rcm=rcm, goal=goal, seed=seed)
