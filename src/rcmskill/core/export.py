"""The learned skill and the robot trajectory, as documented files for another implementation.

``export/skill.json`` (schema ``rcmskill.skill/1``, every run writes it) holds everything a
controller needs to roll out the skill of eq. (1) independently:

- ``dmp``: ``n_steps``, ``dt`` (samples), ``k_p``, ``k_v``, ``alpha_s``, ``sample_time`` (s: the
  nominal time base of the learning's acceleration cost, not a playback rate);
- ``basis``: ``kind`` = ``"normalised_gaussian_times_phase"``, ``centers`` ``c_i`` and
  ``sigmas`` ``sigma_i`` (standard deviations, in phase):
  ``s_t = exp(-alpha_s dt t)``, ``psi_i(s) = exp(-(s - c_i)^2 / (2 sigma_i^2))``,
  ``h_i(s) = psi_i(s) s / sum_j psi_j(s)``;
- ``forcing_scale``: ``a`` per axis (the paper's ``g - X_0``; ones with ``scaling = "none"``):
  ``F_t = a * (omega h(s_t))``, omega of shape (3, n_basis);
- ``start``, ``goal`` (m, base frame); ``omega`` (the demonstrated skill);
- ``tasks``: per learned task, its ``omega``, ``goal`` (the rollout's attractor), ``rcm`` and the
  ``final_trajectory`` it produced, for checking;
- ``integration``: explicit Euler from rest at ``start``: ``A_t = k_p (g - X_t) - k_v V_t + F_t``,
  ``X_{t+1} = X_t + dt V_t``, ``V_{t+1} = V_t + dt A_t``, ``n_steps`` samples;
- ``forcing_gmm``: the GMM of eqs. (3)-(6) on ``(t, F)``: ``priors``, ``means``, ``covariances``.

:func:`load_skill` reads it back into the project's objects; :func:`rollout` implements the
formulas above with nothing but numpy, as another implementation would.

The robot run's files are :func:`rcmskill.sim.robot.robot_files`'s; the pipeline writes the
run's ``export/skill.json``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .dmp import DMP

__all__ = ["SCHEMA", "load_skill", "rollout", "skill_document"]

SCHEMA = "rcmskill.skill/1"


def skill_document(
    dmp, *, start, goal, omega, forcing_gmm=None, tasks=None, sample_time=None
) -> dict:
    """The ``skill.json`` document (see the module docstring).

    Parameters
    ----------
    dmp : rcmskill.core.dmp.DMP
    start, goal : array_like, shape (3,)
    omega : array_like, shape (3, n_basis)
        The demonstrated skill's weights.
    forcing_gmm : dict, optional
        ``priors``, ``means``, ``covariances`` of the forcing term's GMM.
    tasks : dict, optional
        Task name -> ``{"omega", "goal", "rcm", "final_trajectory"}``.
    sample_time : float, optional
        The seconds one sample stood for in the learning's acceleration cost
        (``pi2.sample_time``, a nominal time base): not a playback rate. The robot run plays
        a sample every ``1 / robot.rate`` s (the ``t`` column of ``export/joint_trajectory.csv``).
    """
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    doc = {
        "schema": SCHEMA,
        "description": "DMP of eq. (1) learned by rcmskill (formulas: rcmskill.core.export)",
        "dmp": {
            "n_steps": dmp.n_steps,
            "dt": dmp.dt,
            "k_p": dmp.k_p,
            "k_v": dmp.k_v,
            "alpha_s": dmp.alpha_s,
            "n_basis": dmp.n_basis,
            "sample_time": sample_time,
        },
        "basis": {
            "kind": "normalised_gaussian_times_phase",
            "formula": "s_t = exp(-alpha_s*dt*t); psi_i(s) = exp(-(s - c_i)^2 / (2 sigma_i^2)); "
            "h_i(s) = psi_i(s) * s / sum_j psi_j(s)",
            "centers": dmp.centers.tolist(),
            "sigmas": np.sqrt(dmp.widths).tolist(),
        },
        "forcing_scale": dmp.scale(start, goal).tolist(),
        "forcing": "F_t = forcing_scale * (omega @ h(s_t)), omega of shape (3, n_basis)",
        "integration": "from rest at start: A_t = k_p (g - X_t) - k_v V_t + F_t; "
        "X_{t+1} = X_t + dt V_t; V_{t+1} = V_t + dt A_t; t = 0 .. n_steps - 1",
        "start": start.tolist(),
        "goal": goal.tolist(),
        "omega": np.asarray(omega, dtype=float).tolist(),
        "tasks": {},
        "forcing_gmm": None,
        "project": {"dmp_settings": dmp.settings()},
    }
    for name, t in (tasks or {}).items():
        doc["tasks"][name] = {k: np.asarray(v, dtype=float).tolist() for k, v in t.items()}
    if forcing_gmm is not None:
        doc["forcing_gmm"] = {
            k: np.asarray(v, dtype=float).tolist() for k, v in forcing_gmm.items()
        }
    return doc


def rollout(doc: dict, omega=None, goal=None) -> np.ndarray:
    """The path of the exported skill, from the document alone (numpy only).

    Parameters
    ----------
    doc : dict
        A ``skill.json`` document.
    omega : array_like, shape (3, n_basis), optional
        Default: the demonstrated skill's.
    goal : array_like, shape (3,), optional
        Default: the document's goal.

    Returns
    -------
    X : ndarray, shape (n_steps, 3)
    """
    if doc.get("schema") != SCHEMA:
        raise ValueError(f"not a {SCHEMA} document (schema {doc.get('schema')!r})")
    d, b = doc["dmp"], doc["basis"]
    if b["kind"] != "normalised_gaussian_times_phase":
        raise ValueError(f"unknown basis kind {b['kind']!r}")
    c, sig = np.asarray(b["centers"]), np.asarray(b["sigmas"])
    n, dt, k_p, k_v = int(d["n_steps"]), float(d["dt"]), float(d["k_p"]), float(d["k_v"])
    s = np.exp(-float(d["alpha_s"]) * dt * np.arange(n))
    logpsi = -((s[:, None] - c) ** 2) / (2.0 * sig**2)
    psi = np.exp(logpsi - logpsi.max(axis=1, keepdims=True))
    h = psi * s[:, None] / psi.sum(axis=1, keepdims=True)
    w = np.asarray(doc["omega"] if omega is None else omega, dtype=float)
    g = np.asarray(doc["goal"] if goal is None else goal, dtype=float)
    F = np.asarray(doc["forcing_scale"]) * (h @ w.T)
    X, x, v = np.empty((n, 3)), np.asarray(doc["start"], dtype=float).copy(), np.zeros(3)
    for t in range(n):
        X[t] = x
        a = k_p * (g - x) - k_v * v + F[t]
        x, v = x + dt * v, v + dt * a
    return X


def load_skill(path: str | Path):
    """A ``skill.json`` read back: ``(dmp, document)``, the project's DMP rebuilt exactly.

    ``dmp.rollout(task["omega"], task["goal"], doc["start"], scale=doc["forcing_scale"])``
    reproduces each task's ``final_trajectory`` to the last bit.
    """
    doc = json.loads(Path(path).read_text())
    if doc.get("schema") != SCHEMA:
        raise ValueError(f"{path}: not a {SCHEMA} document (schema {doc.get('schema')!r})")
    return DMP(**doc["project"]["dmp_settings"]), doc
