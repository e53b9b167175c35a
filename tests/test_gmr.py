"""GMM by EM and the GMR of eqs. (7)-(10), against the gmr package."""

from __future__ import annotations

import numpy as np
import pytest
from gmr import GMM
from sklearn.mixture import GaussianMixture

from rcmskill.gmr import GMR, fit_gmm


def random_mixture(rng, K=10, d=4):
    means = rng.normal(size=(K, d))
    A = rng.normal(size=(K, d, d))
    cov = A @ A.transpose(0, 2, 1) + 0.1 * np.eye(d)
    return rng.dirichlet(np.ones(K)), means, cov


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
    for i in range(len(x)):
        mvn = ref.condition(np.array(in_dims), x[i]).to_mvn()
        np.testing.assert_allclose(c[i], mvn.covariance, atol=1e-8)


def test_paper_covariance_is_eq_10():
    rng = np.random.default_rng(3)
    priors, means, cov = random_mixture(rng, K=3, d=3)
    g = GMR(priors, means, cov, [0])
    x = rng.normal(size=(5, 1))
    h = g.activations(x)
    _, c = g.predict(x)  # the default
    for i in range(5):
        expected = sum(h[i, k] ** 2 * g.cond_covariances[k] for k in range(3))
        np.testing.assert_allclose(c[i], expected, atol=1e-12)
    # and it is narrower than the law of total variance
    _, exact = g.predict(x, covariance="exact")
    assert np.all(np.trace(exact, axis1=1, axis2=2) >= np.trace(c, axis1=1, axis2=2))


def test_activations_sum_to_one_and_stay_finite_far_away():
    rng = np.random.default_rng(4)
    priors, means, cov = random_mixture(rng)
    g = GMR(priors, means, cov, [0])
    x = rng.normal(size=(100, 1))
    np.testing.assert_allclose(g.activations(x).sum(axis=1), 1.0)
    far = means[:, :1].mean() + 1000 * np.sqrt(cov[:, 0, 0].max()) * np.array([[1.0], [-1.0]])
    h = g.activations(far)
    mean, c = g.predict(far)
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(mean)) and np.all(np.isfinite(c))
    np.testing.assert_allclose(h.sum(axis=1), 1.0)


def test_from_mixture_reads_a_fitted_gaussian_mixture():
    rng = np.random.default_rng(5)
    data = rng.normal(size=(500, 3))
    gm = GaussianMixture(3, random_state=0).fit(data)
    g = GMR.from_mixture(gm, [1])
    np.testing.assert_allclose(g.priors, gm.weights_)
    with pytest.raises(ValueError, match="covariance_type='full'"):
        GMR.from_mixture(GaussianMixture(2, covariance_type="diag").fit(data), [0])


def test_fit_gmm_recovers_a_known_mixture_and_reports_em():
    rng = np.random.default_rng(6)
    centres = np.array([[0.0, 0.0], [5.0, 5.0]])
    data = np.concatenate([rng.normal(c, 0.1, size=(300, 2)) for c in centres])
    fit = fit_gmm(data, 2, seed=0)
    np.testing.assert_allclose(np.sort(fit.means[:, 0]), [0.0, 5.0], atol=0.05)
    np.testing.assert_allclose(fit.covariances[:, 0, 0], 0.01, rtol=0.3)
    assert 1 <= fit.n_iter < 500 and fit.converged
    # average log-likelihood in the data's units: about that of the true mixture
    true = np.mean(
        np.log(
            0.5
            * np.exp(-np.sum((data[:, None] - centres) ** 2, -1) / 0.02).sum(1)
            / (2 * np.pi * 0.01)
        )
    )
    assert abs(fit.log_likelihood - true) < 0.05
    again = fit_gmm(data, 2, seed=0)
    np.testing.assert_array_equal(again.means, fit.means)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="in_dims"):
        GMR(np.ones(2) / 2, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), [3])
    with pytest.raises(ValueError, match="covariance"):
        GMR(np.ones(2) / 2, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)), [0]).predict(
            np.zeros((1, 1)), covariance="nope"
        )
    with pytest.raises(ValueError, match="NaN"):
        fit_gmm(np.full((20, 2), np.nan), 2)
