"""Gaussian mixture model (eqs. 3-6) fitted by EM, and Gaussian mixture regression (eqs. 7-10).

EM is scikit-learn's :class:`~sklearn.mixture.GaussianMixture` (full
covariances; imported only where EM runs, so that a skill loaded from a file needs no
scikit-learn); the regression is written here, vectorised over query points,
with the activations ``h_k`` of eq. (9) computed in the log domain.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ._settings import integer, positive, setting

__all__ = ["GMR", "Covariance", "GMMSettings", "Init", "MixtureFit", "fit_gmm"]


class Init(enum.StrEnum):
    """How EM starts (:func:`fit_gmm`)."""

    #: The samples sorted by the first feature (the time step) and cut into K equal bins.
    time = "time"
    #: scikit-learn's k-means initialisation.
    kmeans = "kmeans"


class Covariance(enum.StrEnum):
    """The GMR covariance (:meth:`GMR.predict`)."""

    #: Eq. (10): ``sum_k h_k^2 hat Sigma_k``.
    paper = "paper"
    #: The law of total variance.
    exact = "exact"


@dataclass
class GMMSettings:
    """EM and GMR (eqs. 3-10): the defaults of :func:`fit_gmm` and :meth:`GMR.predict`.

    Attributes
    ----------
    n_components : int
        The paper's K.
    tol : float
        EM stops when the average log-likelihood of the standardised data changes by less than
        this (the reading of the paper's stopping rule, docs/method.md).
    max_iter : int
        Most EM iterations.
    reg_covar : float
        Added to the diagonal of the standardised covariances.
    init : Init
        ``time`` (time bins) or ``kmeans``.
    covariance : Covariance
        Eq. (10) (``paper``) or the law of total variance (``exact``).
    """

    n_components: int = setting(10, rule=integer(1, 1000))
    tol: float = setting(1e-4, rule=positive)
    max_iter: int = setting(500, rule=integer(1, 1_000_000))
    reg_covar: float = setting(1e-6, rule=positive)
    init: Init = Init.time
    covariance: Covariance = Covariance.paper


_G = GMMSettings


@dataclass(frozen=True)
class MixtureFit:
    """A GMM fitted by EM, in the data's own units.

    Attributes
    ----------
    priors : ndarray, shape (K,)
        ``lambda_k = p(k)`` of eq. (4).
    means : ndarray, shape (K, n_features)
    covariances : ndarray, shape (K, n_features, n_features)
    n_iter : int
        EM iterations used.
    converged : bool
        Whether the change of the average log-likelihood fell below ``tol``.
    log_likelihood : float
        Average log-likelihood ``L_Theta`` of eq. (6) of the training data.
    """

    priors: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    n_iter: int
    converged: bool
    log_likelihood: float

    def gmr(self, in_dims) -> GMR:
        """The regression conditioned on the features ``in_dims``."""
        return GMR(self.priors, self.means, self.covariances, in_dims)


def fit_gmm(
    data: np.ndarray,
    n_components: int = _G.n_components,
    *,
    tol: float = _G.tol,
    max_iter: int = _G.max_iter,
    reg_covar: float = _G.reg_covar,
    init: Init | str = _G.init,
    seed: int | np.random.Generator = 0,
) -> MixtureFit:
    """Fit a full-covariance GMM by EM.

    The data are standardised per feature before EM (so that ``reg_covar`` and
    ``tol`` mean the same for a phase in [0, 1] and a forcing term in metres)
    and the mixture is mapped back to the data's units.

    Parameters
    ----------
    data : ndarray, shape (n_samples, n_features)
        Pooled samples, e.g. ``(s_t, F_t)`` of every demonstration.
    n_components : int
        ``K``; 10 in the paper.
    tol : float
        EM stops when the average log-likelihood (of the standardised data)
        changes by less than this between iterations (the reading of the
        paper's stopping rule, docs/method.md).
    max_iter : int
        Most EM iterations.
    reg_covar : float
        Added to the diagonal of the standardised covariances.
    init : Init or {"kmeans", "time"}
        ``"kmeans"``: scikit-learn's k-means initialisation. ``"time"``: the
        samples sorted by the first feature (the time step) and cut into ``K``
        equal bins, each bin's mean and covariance the start of one component
        (the time-based initialisation usual for trajectory GMMs): the
        components then tile the movement in time instead of splitting the
        demonstrations from one another.
    seed : int or numpy.random.Generator
        Seeds k-means initialisation (the time bins need none).

    Returns
    -------
    MixtureFit
    """
    from sklearn.mixture import GaussianMixture  # scikit-learn only where EM runs
    from threadpoolctl import threadpool_limits

    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[0] < n_components:
        raise ValueError(
            f"data must have shape (n_samples >= {n_components}, n_features), got {data.shape}"
        )
    if not np.all(np.isfinite(data)):
        raise ValueError("data hold NaN or inf")
    if isinstance(seed, np.random.Generator):
        seed = int(seed.integers(2**31 - 1))
    mean, sd = data.mean(axis=0), data.std(axis=0)
    sd = np.where(sd > 0, sd, 1.0)
    z = (data - mean) / sd
    start = {}
    if init == "time":
        bins = np.array_split(z[np.argsort(z[:, 0], kind="stable")], n_components)
        cov = np.stack([np.cov(b, rowvar=False) + reg_covar * np.eye(z.shape[1]) for b in bins])
        start = {
            "weights_init": np.array([len(b) for b in bins], dtype=float) / len(z),
            "means_init": np.stack([b.mean(axis=0) for b in bins]),
            "precisions_init": np.linalg.inv(cov),
        }
    elif init != "kmeans":
        raise ValueError(f"init must be one of {[m.value for m in Init]}, got {init!r}")
    # one thread for every BLAS and OpenMP library scikit-learn loads: the same numbers
    # everywhere, and no oversubscription beside another notebook
    with threadpool_limits(limits=1):
        gm = GaussianMixture(
            n_components,
            covariance_type="full",
            tol=tol,
            max_iter=max_iter,
            reg_covar=reg_covar,
            random_state=seed,
            **start,
        ).fit(z)
        log_likelihood = gm.score(z) - np.sum(np.log(sd))
    return MixtureFit(
        priors=gm.weights_.copy(),
        means=gm.means_ * sd + mean,
        covariances=gm.covariances_ * sd[:, None] * sd[None, :],
        n_iter=int(gm.n_iter_),
        converged=bool(gm.converged_),
        log_likelihood=float(log_likelihood),
    )


class GMR:
    """Gaussian mixture regression, eqs. (7)-(10).

    Parameters
    ----------
    priors : ndarray, shape (K,)
    means : ndarray, shape (K, n_features)
    covariances : ndarray, shape (K, n_features, n_features)
    in_dims : sequence of int
        The conditioning features (``s_t``); the others are predicted.
    """

    def __init__(self, priors, means, covariances, in_dims) -> None:
        self.priors = np.asarray(priors, dtype=float)
        self.means = np.asarray(means, dtype=float)
        self.covariances = np.asarray(covariances, dtype=float)
        K, d = self.means.shape
        if self.priors.shape != (K,) or self.covariances.shape != (K, d, d):
            raise ValueError(
                f"priors (K,), means (K, d), covariances (K, d, d) disagree: "
                f"{self.priors.shape}, {self.means.shape}, {self.covariances.shape}"
            )
        self.in_dims = np.atleast_1d(np.asarray(in_dims, dtype=int))
        if (
            np.any(self.in_dims < 0)
            or np.any(self.in_dims >= d)
            or len(set(self.in_dims)) != len(self.in_dims)
        ):
            raise ValueError(
                f"in_dims {self.in_dims.tolist()} must be distinct features of 0..{d - 1}"
            )
        self.out_dims = np.setdiff1d(np.arange(d), self.in_dims)
        i, o = self.in_dims, self.out_dims
        s_ii = self.covariances[:, i[:, None], i]
        s_oi = self.covariances[:, o[:, None], i]
        s_oo = self.covariances[:, o[:, None], o]
        chol = np.linalg.cholesky(s_ii)  # (K, n_in, n_in)
        prec = np.linalg.inv(s_ii)
        m_i = self.means[:, i]
        # log lambda_k N(x; mu_k, S_k) = c_k + b_k.x - 1/2 (x x^T) : P_k, as matrix products
        self._quad = prec.reshape(len(prec), -1).T  # (n_in^2, K)
        self._lin = np.einsum("kij,kj->ik", prec, m_i)  # (n_in, K)
        self._const = (
            np.log(self.priors)
            - 0.5 * len(i) * np.log(2 * np.pi)
            - np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(1)
            - 0.5 * np.einsum("ki,ki->k", m_i, self._lin.T)
        )
        #: Regression matrices Sigma_Xt Sigma_tt^-1 of eq. (8), shape (K, n_out, n_in).
        self.gains = np.linalg.solve(s_ii, np.swapaxes(s_oi, 1, 2)).swapaxes(1, 2)
        #: Conditional covariances hat Sigma_XX,k of eq. (8), shape (K, n_out, n_out).
        self.cond_covariances = s_oo - self.gains @ np.swapaxes(s_oi, 1, 2)
        # hat s_X,k = offsets_k + gains_k x
        self._offsets = self.means[:, o] - np.einsum("koi,ki->ko", self.gains, m_i)

    @classmethod
    def from_mixture(cls, mixture, in_dims) -> GMR:
        """Regression from a fitted scikit-learn ``GaussianMixture`` (full covariances)."""
        if getattr(mixture, "covariance_type", None) != "full" or not hasattr(mixture, "means_"):
            raise ValueError("from_mixture needs a fitted GaussianMixture(covariance_type='full')")
        return cls(mixture.weights_, mixture.means_, mixture.covariances_, in_dims)

    def _check(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1 and len(self.in_dims) == 1:
            x = x[:, None]
        if x.ndim != 2 or x.shape[1] != len(self.in_dims):
            raise ValueError(f"x must have shape (n, {len(self.in_dims)}), got {x.shape}")
        return x

    def activations(self, x) -> np.ndarray:
        """The weights ``h_k`` of eq. (9).

        Parameters
        ----------
        x : ndarray, shape (n, n_in) (or (n,) for one input)

        Returns
        -------
        h : ndarray, shape (n, K)
            Rows sum to one, also far from every component (log-sum-exp).
        """
        return self._activations(self._check(x))

    def _activations(self, x: np.ndarray) -> np.ndarray:
        xx = (x[:, :, None] * x[:, None, :]).reshape(len(x), -1)
        log_w = self._const + x @ self._lin - 0.5 * (xx @ self._quad)  # (n, K)
        log_w -= log_w.max(axis=1, keepdims=True)
        w = np.exp(log_w)
        return w / w.sum(axis=1, keepdims=True)

    def _component_means(self, x: np.ndarray) -> np.ndarray:
        """hat s_X,k of eq. (8) at every query, shape (K, n, n_out)."""
        return self._offsets[:, None, :] + np.einsum("koi,ni->kno", self.gains, x)

    def predict(
        self, x, *, covariance: Covariance | str = _G.covariance
    ) -> tuple[np.ndarray, np.ndarray]:
        """Conditional mean and covariance of the outputs given ``x``.

        Parameters
        ----------
        x : ndarray, shape (n, n_in) (or (n,) for one input)
        covariance : Covariance or {"paper", "exact"}
            ``"paper"``: ``sum_k h_k^2 hat Sigma_k`` (eq. 10). ``"exact"``: the
            law of total variance, ``sum_k h_k (hat Sigma_k + m_k m_k^T) - m m^T``.

        Returns
        -------
        mean : ndarray, shape (n, n_out)
            ``sum_k h_k hat s_X,k`` (eqs. 8 and 10).
        cov : ndarray, shape (n, n_out, n_out)
        """
        if covariance not in ("paper", "exact"):
            raise ValueError(
                f"covariance must be one of {[m.value for m in Covariance]}, got {covariance!r}"
            )
        x = self._check(x)
        h = self._activations(x)  # (n, K)
        K, n_out, n_in = self.gains.shape
        gain = (h @ self.gains.reshape(K, -1)).reshape(-1, n_out, n_in)
        mean = h @ self._offsets + np.einsum("noi,ni->no", gain, x)
        w = h * h if covariance == "paper" else h
        cov = (w @ self.cond_covariances.reshape(K, -1)).reshape(-1, n_out, n_out)
        if covariance == "exact":
            m_k = self._component_means(x)
            cov += np.einsum("nk,kno,knp->nop", h, m_k, m_k, optimize=True)
            cov -= mean[:, :, None] * mean[:, None, :]
        return mean, cov
