"""The mixture of attractors of eq. (2), and Fig. 3's reproductions from random starts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill.core.attractors import Reading, fit_attractors
from rcmskill.core.dmp import integrate
from rcmskill.core.geometry import closest_approach


@pytest.fixture(scope="module")
def fitted(cfg, demonstrations):
    """Eq. (2) fitted to the default demonstrations in each reading, default settings."""
    assert tuple(cfg.reproduction.readings) == tuple(Reading)
    return {
        reading: fit_attractors(
            demonstrations,
            reading=reading,
            settings=cfg.reproduction,
            gmm=cfg.gmm,
            seed=np.random.default_rng(0),
        )
        for reading in Reading
    }


@pytest.fixture(scope="module")
def starts(cfg, demonstrations):
    """``reproduction.n`` starts uniform in the demonstrations' start box."""
    lo, hi = demonstrations[:, 0].min(axis=0), demonstrations[:, 0].max(axis=0)
    return np.random.default_rng(1).uniform(lo, hi, size=(cfg.reproduction.n, 3))


@pytest.mark.parametrize("reading", list(Reading))
def test_the_fields_parts_have_their_shapes_and_symmetry(cfg, fitted, reading):
    a = fitted[reading]
    K, N = cfg.gmm.n_components, 1000
    assert a.reading == reading and a.n_steps == N
    assert a.h.shape == (N, K) and a.targets.shape == (N, K, 3) and a.forcing.shape == (N, 3)
    assert a.stiffness.shape == a.damping.shape == (K, 3, 3)
    np.testing.assert_allclose(a.h.sum(axis=1), 1.0)
    np.testing.assert_allclose(a.h, a.position.gmr([0]).activations(np.arange(N, dtype=float)))
    for M in (a.stiffness, a.damping):
        np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-15)
        assert np.all(np.linalg.eigvalsh(M) > 0)  # positive definite
    Kt, Dt, b = a.field()
    assert Kt.shape == Dt.shape == (N, 3, 3) and b.shape == (N, 3)
    np.testing.assert_allclose(Kt[123], np.einsum("k,kij->ij", a.h[123], a.stiffness))
    pull = sum(a.h[500, k] * a.stiffness[k] @ a.targets[500, k] for k in range(K))
    np.testing.assert_allclose(b[500], pull + a.forcing[500], rtol=1e-12)


def test_eq2_stiffness_is_the_inverse_conditional_covariance_capped_at_k_max(cfg, fitted):
    """K_k^p = kappa hat Sigma_XX,k^-1: the spread across demonstrations at a given time,
    Sigma_XX - Sigma_Xt Sigma_tt^-1 Sigma_tX, not the marginal Sigma_XX (which also holds the
    movement along the component's time window)."""
    a, rep = fitted["eq2"], cfg.reproduction
    c = a.position.covariances  # the (t, X) mixture, time first
    S = c[:, 1:, 1:] - np.einsum("ki,kj->kij", c[:, 1:, 0], c[:, 0, 1:]) / c[:, :1, :1]
    along = np.linalg.eigvalsh(c[:, 1:, 1:]).max(axis=1)
    assert np.all(np.linalg.eigvalsh(S).max(axis=1) < along)  # conditioning removes spread
    w, V = np.linalg.eigh(S)
    uncapped = rep.stiffness_scale / w
    expected = (V * np.minimum(uncapped, rep.k_max)[:, None, :]) @ np.swapaxes(V, 1, 2)
    np.testing.assert_allclose(a.stiffness, expected, rtol=1e-9, atol=1e-15)
    eig = np.linalg.eigvalsh(a.stiffness)
    assert eig.max() <= rep.k_max * (1 + 1e-12)
    # the cap binds for some directions and not for others: both branches are exercised
    assert np.any(uncapped > rep.k_max) and np.any(uncapped < 0.5 * rep.k_max)
    np.testing.assert_allclose(a.targets, np.broadcast_to(a.position.means[:, 1:], a.targets.shape))
    assert a.forcing_fit is not None and np.abs(a.forcing).max() > 0


@pytest.mark.parametrize("reading", list(Reading))
def test_damping_is_critical(fitted, reading):
    a = fitted[reading]
    if reading == "eq2":  # K_v = 2 sqrt(K_p), as matrices
        np.testing.assert_allclose(a.damping @ a.damping, 4.0 * a.stiffness, rtol=1e-9, atol=1e-15)
    else:  # the DMP's sqrt(2 k_p) (one isotropic gain, README)
        np.testing.assert_allclose(a.damping, np.sqrt(2.0 * a.stiffness), atol=1e-15)


def test_tracking_is_a_pd_tracker_of_the_gmr_position_mean(cfg, fitted, starts):
    a, k_p = fitted["tracking"], cfg.reproduction.k_p
    np.testing.assert_array_equal(a.stiffness, np.broadcast_to(k_p * np.eye(3), a.stiffness.shape))
    np.testing.assert_array_equal(a.forcing, 0.0)
    assert a.forcing_fit is None
    t = np.arange(a.n_steps, dtype=float)
    xhat, _ = a.position.gmr([0]).predict(t, covariance="paper")
    np.testing.assert_allclose(np.einsum("tk,tkd->td", a.h, a.targets), xhat, atol=1e-12)
    r = a.reproduce(starts)
    u = np.broadcast_to(k_p * xhat, (len(starts), *xhat.shape))
    ref = integrate(starts, u, k_p=k_p, k_v=np.sqrt(2.0 * k_p), dt=1.0)
    for ours, expected in zip((r.X, r.V, r.A), (ref.X, ref.V, ref.A), strict=True):
        np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("reading", list(Reading))
def test_reproductions_from_the_start_box_pass_the_rcm_and_reach_the_goal(
    cfg, fitted, starts, reading
):
    """Fig. 3's claim on the default demonstrations, with the default settings."""
    r = fitted[reading].reproduce(starts)
    assert r.X.shape == (cfg.reproduction.n, 1000, 3)
    np.testing.assert_array_equal(r.X[:, 0], starts)
    np.testing.assert_array_equal(r.V[:, 0], 0.0)  # from rest
    d, _ = closest_approach(r.X, cfg.rcm.original)
    assert np.all(d < 1e-3), d
    assert np.all(np.linalg.norm(r.X[:, -1] - cfg.goal, axis=1) < 1e-3)


@pytest.mark.parametrize("seed", [101, 105])
def test_eq2_passes_the_rcm_on_the_seeds_the_marginal_stiffness_missed(seed):
    """With the marginal Sigma_XX,k these seeds' worst reproductions passed the RCM at 3.45 and
    1.34 mm (the along-path stiffness was soft, and the forcing term's regression error became
    a timing error of the passage); with the conditional covariance, within the claim's 1 mm."""
    from rcmskill.experiments import demonstrations
    from rcmskill.pipeline.config import compose

    cfg = compose([f"seed={seed}"])
    X = demonstrations.load_demonstrations(cfg)
    starts = demonstrations.random_starts(cfg, X)
    models = demonstrations.fit_readings(cfg, X)
    for scale, x0 in starts.items():
        d, _ = closest_approach(models["eq2"].reproduce(x0).X, cfg.rcm.original)
        assert d.max() <= cfg.claims.passage_mm * 1e-3, (scale, 1e3 * d.max())


def test_the_same_seed_gives_the_same_field(cfg, demonstrations):
    X = demonstrations[:, ::20]
    a, b = (
        fit_attractors(X, reading="tracking", settings=cfg.reproduction, gmm=cfg.gmm, seed=3)
        for _ in range(2)
    )
    np.testing.assert_array_equal(a.targets, b.targets)


@pytest.mark.parametrize(
    ("reading", "changes", "name"),
    [
        ("eq1", {}, "reading='eq1'"),
        ("eq2", {"stiffness_scale": 0.0}, "stiffness_scale=0.0"),
        ("eq2", {"stiffness_scale": np.nan}, "stiffness_scale=nan"),
        ("eq2", {"k_max": 1.5}, "k_max=1.5"),
        ("eq2", {"k_max": -0.1}, "k_max=-0.1"),
        ("tracking", {"k_p": 0.0}, "k_p=0.0"),
        ("tracking", {"k_p": 2.0}, "k_p=2.0"),
    ],
)
def test_a_bad_reading_or_setting_is_refused_by_name(cfg, demonstrations, reading, changes, name):
    X = demonstrations[:, ::20]  # a quick EM, should a check come after it
    settings = dataclasses.replace(cfg.reproduction, **changes)
    with pytest.raises(ValueError, match=name):
        fit_attractors(X, reading=reading, settings=settings, gmm=cfg.gmm)


def test_bad_demonstrations_and_starts_are_refused(cfg, demonstrations, fitted):
    with pytest.raises(ValueError, match="demos must have shape"):
        fit_attractors(demonstrations[0], settings=cfg.reproduction, gmm=cfg.gmm)
    with pytest.raises(ValueError, match="x0 must be finite"):
        fitted["tracking"].reproduce(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="x0 must be finite"):
        fitted["tracking"].reproduce([[np.nan, 0.0, 0.0]])
