"""The exploration covariance of PI-BB and PI2-CMA, with the guards of covariance adaptation.

The covariance ``C`` is that of the whitened coordinates ``z`` (:class:`Subspace`): ``C = I``
is the initial exploration. An adapted estimate ``C_hat`` enters through a low-pass filter,
``C <- (1 - eta) C + eta C_hat`` (``eta`` the learning rate); then every eigenvalue is clipped
to ``[min_std^2, max_std^2]``. In ``theta`` this bounds the covariance between ``min_std^2``
and ``max_std^2`` times the initial one (``B C B^T`` against ``B B^T``), and so in particular
every diagonal entry: the lower bound against premature collapse, the upper against blow-up.
Clipping eigenvalues, unlike clipping diagonal entries, keeps ``C`` positive semi-definite.
"""

from __future__ import annotations

import enum

import numpy as np

from ..core._settings import Rule

__all__ = ["AT_LEAST_ONE", "Exploration", "Structure"]


class Structure(enum.StrEnum):
    """The structure of an exploration covariance."""

    #: One full covariance over every coordinate.
    full = "full"
    #: One covariance per DMP dimension (cross-dimension entries held at 0).
    blocks = "blocks"
    #: A variance per coordinate.
    diagonal = "diagonal"


#: The rule of an upper bound in units of the initial exploration.
AT_LEAST_ONE = Rule(lambda v: float(v) >= 1 and v == v and v != float("inf"), "finite and >= 1")


class Exploration:
    """A zero-mean Gaussian on ``z`` whose covariance decays or adapts within bounds.

    Parameters
    ----------
    dim : int
        Dimension of ``z``.
    blocks : list of ndarray of int
        Each DMP dimension's coordinates (used by ``structure="blocks"``).
    structure : Structure
        One full covariance, one per DMP dimension (cross-dimension entries held at 0), or a
        variance per coordinate.
    min_std, max_std : float
        Bounds on the standard deviation in every direction, in units of the initial one.

    Attributes
    ----------
    cov : ndarray, shape (dim, dim)
    """

    def __init__(self, dim: int, blocks, *, structure: str, min_std: float, max_std: float):
        self.dim, self.structure = int(dim), structure
        self.min_std, self.max_std = float(min_std), float(max_std)
        self._mask = None
        if structure == "blocks":
            self._mask = np.zeros((self.dim, self.dim), dtype=bool)
            for b in blocks:
                self._mask[np.ix_(b, b)] = True
        elif structure == "diagonal":
            self._mask = np.eye(self.dim, dtype=bool)
        self.cov = np.eye(self.dim)
        self._set(self.cov)

    def _set(self, cov: np.ndarray) -> None:
        if self.structure == "diagonal":  # the variances alone: bounded, no decomposition
            self._set_variances(np.diagonal(cov))
            return
        cov = 0.5 * (cov + cov.T)
        if self._mask is not None:
            cov = np.where(self._mask, cov, 0.0)
        cov[np.abs(cov) < 1e-150] = 0.0  # no subnormal products: they slow eigh 30-fold
        lam, vec = np.linalg.eigh(cov)
        lam = np.clip(lam, self.min_std**2, self.max_std**2)
        cov = (vec * lam) @ vec.T
        if self._mask is not None:
            cov = np.where(self._mask, cov, 0.0)
        self.cov = cov
        self._factor, self._std = vec * np.sqrt(lam), None  # cov = factor factor^T

    def _set_variances(self, variances: np.ndarray) -> None:
        var = np.clip(np.asarray(variances, dtype=float), self.min_std**2, self.max_std**2)
        self.cov = np.diag(var)
        self._factor, self._std = None, np.sqrt(var)

    def snapshot(self) -> tuple:
        """The covariance as it is (for :meth:`restore`)."""
        copy = lambda a: None if a is None else a.copy()  # noqa: E731
        return self.cov.copy(), copy(self._factor), copy(self._std)

    def restore(self, snapshot: tuple) -> None:
        """Back to a :meth:`snapshot`."""
        cov, factor, std = snapshot
        copy = lambda a: None if a is None else a.copy()  # noqa: E731
        self.cov, self._factor, self._std = cov.copy(), copy(factor), copy(std)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` draws of ``N(0, C)``, shape (n, dim)."""
        if self._std is not None:
            return rng.standard_normal((n, self.dim)) * self._std
        return rng.standard_normal((n, self.dim)) @ self._factor.T

    def adapt(self, estimate: np.ndarray, learning_rate: float) -> None:
        """``C <- (1 - eta) C + eta C_hat``, then the bounds.

        Parameters
        ----------
        estimate : ndarray, shape (dim, dim), or (dim,) for ``structure="diagonal"``
            ``C_hat``, e.g. ``sum_k P_k z_k z_k^T`` around the old mean (its diagonal: the
            variances, all a diagonal covariance keeps).
        learning_rate : float
            ``eta`` in (0, 1].
        """
        estimate = np.asarray(estimate, dtype=float)
        if self.structure == "diagonal":
            if estimate.ndim == 2:
                estimate = np.diagonal(estimate)
            var = np.diagonal(self.cov)
            self._set_variances((1.0 - learning_rate) * var + learning_rate * estimate)
            return
        self._set((1.0 - learning_rate) * self.cov + learning_rate * estimate)

    def decay(self, factor: float) -> None:
        """``C <- factor^2 C`` (``factor`` scales the standard deviations), then the bounds."""
        self._set(factor**2 * self.cov)

    @property
    def diagonal(self) -> bool:
        """Whether only variances are kept (then an estimate's diagonal is all :meth:`adapt`
        needs)."""
        return self.structure == "diagonal"

    @property
    def rms(self) -> float:
        """Root-mean-square standard deviation, ``sqrt(trace C / dim)``, in initial units."""
        return float(np.sqrt(np.trace(self.cov) / self.dim))
