"""Whitened coordinates of the set ``A theta = b``: where every learner's Gaussian lives.

A learner explores ``theta = theta0 + B z`` with ``B = diag(s) Q``: ``s`` the initial
per-parameter standard deviations (:meth:`rcmskill.learning.problem.Problem.exploration`) and ``Q``
an orthonormal basis of the null space of ``A diag(s)``. Then ``A B = 0``: every ``z`` keeps the
held start, and ``z ~ N(0, I)`` is exactly PI2's initial exploration, ``eps ~ N(0, diag(s)^2)``
projected onto ``A eps = 0`` in the metric ``diag(s)^-2`` (:meth:`Problem.null_space_projector`).
A covariance of ``z`` is therefore measured in units of the initial exploration: ``I`` at the
start, whatever the parameters' units.

``Q`` is built per DMP dimension (a block: the weights of axis ``d`` and, where the goal is
learned, ``g_d``), so that a block-diagonal covariance of ``z`` is one covariance per axis.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Subspace"]


class Subspace:
    """The affine set ``A theta = b`` in coordinates whitened by the initial exploration.

    Parameters
    ----------
    problem : rcmskill.learning.problem.Problem
    scales : ndarray, shape (n_params,)
        Initial standard deviation of every parameter (> 0).

    Attributes
    ----------
    origin : ndarray, shape (n_params,)
        ``problem.theta0``, which satisfies ``A theta0 = b``.
    basis : ndarray, shape (n_params, n_free)
        ``B = diag(scales) Q``.
    blocks : list of ndarray of int
        Indices into ``z`` of each DMP dimension's coordinates.
    columns : list of ndarray of int
        Indices into ``theta`` of each block's parameters (``B`` is zero outside them).
    dim : int
        ``n_free = n_params - rank(A)``.
    """

    def __init__(self, problem, scales: np.ndarray) -> None:
        scales = np.asarray(scales, dtype=float)
        if scales.shape != (problem.n_params,) or not np.all(np.isfinite(scales) & (scales > 0)):
            raise ValueError(
                f"scales must be {problem.n_params} finite values > 0 (the initial exploration), "
                f"got shape {scales.shape}"
            )
        A, _ = problem.constraints()
        n, nb = problem.n_params, problem.dmp.n_basis
        columns = [np.arange(d * nb, (d + 1) * nb) for d in range(problem.dim)]
        if problem.learn_goal:
            columns = [np.r_[c, problem.n_omega + d] for d, c in enumerate(columns)]
        support = A != 0
        inside = [np.isin(np.arange(n), c) for c in columns]
        covered = np.zeros(len(A), dtype=bool)
        for m in inside:
            covered |= ~np.any(support & ~m, axis=1)  # every nonzero of the row in the block
        if not covered.all():  # a constraint across axes: one block for everything
            columns, inside = [np.arange(n)], [np.ones(n, dtype=bool)]
        parts, blocks, start = [], [], 0
        for c, m in zip(columns, inside, strict=True):
            rows = A[np.any(support & m, axis=1)][:, c] * scales[c]
            q = _null_space(rows)
            full = np.zeros((n, q.shape[1]))
            full[c] = q
            parts.append(full)
            blocks.append(np.arange(start, start + q.shape[1]))
            start += q.shape[1]
        Q = np.hstack(parts)
        self.origin = np.array(problem.theta0, dtype=float)
        self.scales = scales
        self.basis = scales[:, None] * Q
        self._inverse = Q.T / scales  # B^+ = Q^T diag(s)^-1, B^+ B = I
        self.blocks = blocks
        self.columns = [np.asarray(c) for c in columns]
        self.dim = Q.shape[1]

    @classmethod
    def of(cls, problem, noise: float, goal_noise: float) -> Subspace:
        """The whitened coordinates of ``problem``'s initial exploration ``(noise, goal_noise)``.

        Raises
        ------
        ValueError
            If ``noise`` is not > 0 (every weight is explored), naming it.
        """
        if not noise > 0:
            raise ValueError(
                f"noise={noise!r} must be > 0: the learner explores every weight of the DMP"
            )
        return cls(problem, problem.exploration(noise, goal_noise))

    def theta(self, z: np.ndarray) -> np.ndarray:
        """Parameters of coordinates ``z`` (..., n_free): shape (..., n_params)."""
        return self.origin + np.asarray(z) @ self.basis.T

    def step(self, z: np.ndarray) -> np.ndarray:
        """The parameter change ``B z`` (..., n_params) of a coordinate change ``z``."""
        return np.asarray(z) @ self.basis.T

    def coordinates(self, delta: np.ndarray) -> np.ndarray:
        """``z`` (..., n_free) of a parameter change ``delta`` (..., n_params).

        Exact for a change that keeps ``A theta = b``; any other is first projected onto
        ``A delta = 0`` in the metric ``diag(scales)^-2`` (how PI2 holds the start).
        """
        return np.asarray(delta) @ self._inverse.T

    def covariance(self, sigma: np.ndarray) -> np.ndarray:
        """``B^+ Sigma B^+T``: a covariance of ``theta`` (n_params, n_params) in ``z`` units."""
        return self._inverse @ sigma @ self._inverse.T

    def variances(self, sigma: np.ndarray) -> np.ndarray:
        """The diagonal of :meth:`covariance`, shape (n_free,)."""
        return np.einsum("ip,ip->i", self._inverse @ sigma, self._inverse)

    def block_variances(self, sigmas) -> np.ndarray:
        """The diagonal of :meth:`covariance` from the diagonal blocks of ``Sigma`` alone.

        ``B^+`` is block diagonal (:attr:`blocks` by :attr:`columns`), so the diagonal of
        ``B^+ Sigma B^+T`` needs only ``Sigma[columns_b][:, columns_b]`` of every block.

        Parameters
        ----------
        sigmas : sequence of ndarray, shape (len(columns_b), len(columns_b))
            Those blocks, in the order of :attr:`columns`.

        Returns
        -------
        ndarray, shape (n_free,)
        """
        out = np.empty(self.dim)
        for z, c, sigma in zip(self.blocks, self.columns, sigmas, strict=True):
            inv = self._inverse[np.ix_(z, c)]
            out[z] = np.einsum("ip,ip->i", inv @ sigma, inv)
        return out


def _null_space(rows: np.ndarray) -> np.ndarray:
    """An orthonormal basis of ``{x : rows x = 0}``, shape (n, n - rank).

    The trailing columns of the complete QR factor of ``rows^T`` (Householder reflections): for
    a constraint concentrated on a few coordinates (the held start weighs the first basis
    functions) the columns stay close to the unit vectors of the other coordinates.
    """
    n = rows.shape[1]
    if len(rows) == 0:
        return np.eye(n)
    q, r = np.linalg.qr(rows.T, mode="complete")
    tol = max(rows.shape) * np.finfo(float).eps * max(np.abs(r).max(), 1.0)
    rank = int(np.sum(np.abs(np.diag(r)) > tol))
    return q[:, rank:]
