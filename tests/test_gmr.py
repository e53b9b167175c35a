"""GMM by EM and the GMR of eqs. (7)-(10), against the gmr package."""

from __future__ import annotations

import numpy as np
import pytest
from gmr import GMM
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture

from rcmskill.core.gmr import GMR, fit_gmm


def random_mixture(rng, K=10, d=4):
    means = rng.normal(size=(K, d))
    A = rng.normal(size=(K, d, d))
    cov = A @ A.transpose(0, 2, 1) + 0.1 * np.eye(d)
    return rng.dirichlet(np.ones(K)), means, cov


def em(cfg, data, n_components, seed=0, **changes):
    """``fit_gmm`` with the paper's EM settings (``cfg.gmm``) unless changed."""
    settings = {
        "tol": cfg.gmm.tol,
        "max_iter": cfg.gmm.max_iter,
        "reg_covar": cfg.gmm.reg_covar,
        "init": cfg.gmm.init,
        **changes,
    }
    return fit_gmm(data, n_components, seed=seed, **settings)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("in_dims", [[0], [0, 2]])
def test_mean_and_exact_covariance_match_the_gmr_package(seed, in_dims):
    rng = np.random.default_rng(seed)
    priors, means, cov = random_mixture(rng)
    ours = GMR(priors, means, cov, in_dims)
    ref = GMM(len(priors), priors, means, cov)
    x = rng.normal(size=(40, len(in_dims)))
    mean, c = ours.predict(x, covariance="exact")
    np.testing.assert_allclose(mean, ref.predict(np.array(in_dims), x), atol=1e-8)
    for i in range(0, len(x), 4):  # the gmr package conditions one point at a time
        cond = ref.condition(np.array(in_dims), x[i])
        mvn = cond.to_mvn()
        np.testing.assert_allclose(c[i], mvn.covariance, atol=1e-8)
        # eq. (9): the activations are the conditional mixture's priors
        np.testing.assert_allclose(ours.activations(x[i : i + 1])[0], cond.priors, atol=1e-10)


def test_paper_covariance_is_eq_10():
    rng = np.random.default_rng(3)
    priors, means, cov = random_mixture(rng, K=3, d=3)
    g = GMR(priors, means, cov, [0])
    x = rng.normal(size=(5, 1))
    h = g.activations(x)
    mean, c = g.predict(x, covariance="paper")
    for i in range(5):
        expected = sum(h[i, k] ** 2 * g.cond_covariances[k] for k in range(3))
        np.testing.assert_allclose(c[i], expected, atol=1e-12)
        # eq. (8): each component's conditional mean, weighted by h_k (eq. 10)
        m_k = [
            means[k, 1:] + cov[k, 1:, :1] @ np.linalg.solve(cov[k, :1, :1], x[i] - means[k, :1])
            for k in range(3)
        ]
        np.testing.assert_allclose(mean[i], sum(h[i, k] * m_k[k] for k in range(3)), atol=1e-12)
    # the same mean either way, and eq. (10)'s band is narrower than the law of total variance
    mean_exact, exact = g.predict(x, covariance="exact")
    np.testing.assert_array_equal(mean_exact, mean)
    assert np.all(np.trace(exact, axis1=1, axis2=2) >= np.trace(c, axis1=1, axis2=2))


def test_activations_sum_to_one_and_stay_finite_far_away():
    rng = np.random.default_rng(4)
    priors, means, cov = random_mixture(rng)
    g = GMR(priors, means, cov, [0])
    x = rng.normal(size=(100, 1))
    np.testing.assert_allclose(g.activations(x).sum(axis=1), 1.0)
    far = means[:, :1].mean() + 1000 * np.sqrt(cov[:, 0, 0].max()) * np.array([[1.0], [-1.0]])
    h = g.activations(far)
    mean, c = g.predict(far, covariance="paper")
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(mean)) and np.all(np.isfinite(c))
    np.testing.assert_allclose(h.sum(axis=1), 1.0)
    # a 1-D input may be given flat
    np.testing.assert_array_equal(g.activations(x[:, 0]), g.activations(x))


def test_from_mixture_reads_a_fitted_gaussian_mixture():
    rng = np.random.default_rng(5)
    data = rng.normal(size=(500, 3))
    gm = GaussianMixture(3, random_state=0).fit(data)
    g = GMR.from_mixture(gm, [1])
    np.testing.assert_allclose(g.priors, gm.weights_)
    direct = GMR(gm.weights_, gm.means_, gm.covariances_, [1])
    x = rng.normal(size=(7, 1))
    for a, b in zip(
        g.predict(x, covariance="exact"), direct.predict(x, covariance="exact"), strict=True
    ):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(g.out_dims, [0, 2])
    with pytest.raises(ValueError, match="covariance_type='full'"):
        GMR.from_mixture(GaussianMixture(2, covariance_type="diag").fit(data), [0])


@pytest.mark.parametrize("init", ["time", "kmeans"])
def test_fit_gmm_recovers_a_known_mixture_and_reports_em(cfg, init):
    rng = np.random.default_rng(6)
    centres = np.array([[0.0, 0.0], [5.0, 5.0]])
    data = np.concatenate([rng.normal(c, 0.1, size=(300, 2)) for c in centres])
    fit = em(cfg, data, 2, init=init)
    np.testing.assert_allclose(np.sort(fit.means[:, 0]), [0.0, 5.0], atol=0.05)
    np.testing.assert_allclose(fit.covariances[:, 0, 0], 0.01, rtol=0.3)
    np.testing.assert_allclose(fit.priors, 0.5, atol=1e-6)
    assert 1 <= fit.n_iter < cfg.gmm.max_iter and fit.converged
    # average log-likelihood in the data's units: about that of the true mixture
    true = np.mean(
        np.log(
            0.5
            * np.exp(-np.sum((data[:, None] - centres) ** 2, -1) / 0.02).sum(1)
            / (2 * np.pi * 0.01)
        )
    )
    assert abs(fit.log_likelihood - true) < 0.05
    again = em(cfg, data, 2, init=init)
    np.testing.assert_array_equal(again.means, fit.means)


def test_em_stops_at_max_iter_and_says_it_did_not_converge(cfg):
    rng = np.random.default_rng(7)
    data = rng.normal(size=(400, 3))
    with pytest.warns(ConvergenceWarning):
        fit = em(cfg, data, 5, max_iter=2, tol=1e-12)
    assert fit.n_iter == 2 and not fit.converged


def test_bad_input_is_refused(cfg):
    with pytest.raises(ValueError, match="in_dims"):
        GMR(np.ones(2) / 2, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), [3])
    with pytest.raises(ValueError, match="disagree"):
        GMR(np.ones(3) / 3, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), [0])
    g = GMR(np.ones(2) / 2, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), [0])
    with pytest.raises(ValueError, match="covariance"):
        g.predict(np.zeros((1, 1)), covariance="nope")
    with pytest.raises(ValueError, match=r"x must have shape \(n, 1\)"):
        g.predict(np.zeros((4, 2)), covariance="paper")
    with pytest.raises(ValueError, match="NaN"):
        em(cfg, np.full((20, 2), np.nan), 2)
    with pytest.raises(ValueError, match="n_samples >= 5"):
        em(cfg, np.zeros((4, 2)), 5)
    with pytest.raises(ValueError, match="init"):
        em(cfg, np.random.default_rng(0).normal(size=(20, 2)), 2, init="random")
