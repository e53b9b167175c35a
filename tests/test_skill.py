"""From the demonstrations to the skill: Figs. 3-5's data."""

from __future__ import annotations

import numpy as np
import pytest

from rcmskill import paper
from rcmskill.geometry import closest_approach


def test_gmm_fit_reports_em(skill):
    for fit in (skill.forcing, skill.position):
        assert fit.converged and 1 <= fit.n_iter < 500
        assert len(fit.priors) == 10 and fit.means.shape == (10, 4)


def test_gmr_forcing_regression_follows_the_demonstrations(skill, demonstrations):
    from rcmskill.skill import learn_skill

    F = skill.dmp.forcing_targets(demonstrations, np.broadcast_to(skill.goal, (7, 3)))
    rms = np.sqrt(np.mean((skill.forcing_mean - F.mean(axis=0)) ** 2, axis=0))
    assert np.all(rms < 5e-3), rms  # metres of forcing term, per axis
    exact = learn_skill(demonstrations, skill.dmp, goal=skill.goal, covariance="exact")
    sd = np.sqrt(np.diagonal(exact.forcing_cov, axis1=1, axis2=2))
    assert np.mean(np.abs(F - exact.forcing_mean) <= 2 * sd) > 0.9  # the 2-sigma band of Fig. 5
    sd_paper = np.sqrt(np.diagonal(skill.forcing_cov, axis1=1, axis2=2))
    assert np.all(sd_paper <= sd + 1e-12)  # eq. (10)'s sum of h_k^2 is the narrower band


def test_the_dmp_learned_from_the_gmr_passes_the_rcm_and_ends_at_the_goal(skill):
    r = skill.rollout(skill.start)
    d, _ = closest_approach(r.X[0], paper.P_RCM)
    assert d < 1e-3
    assert np.linalg.norm(r.X[0, -1] - skill.goal) < 1e-3
    # the skill's start is where eq. (1) rests at t = 0: no jump (from elsewhere, mm a sample)
    np.testing.assert_allclose(r.X[0, 0], skill.start)
    assert np.linalg.norm(np.diff(r.X[0, :50], axis=0), axis=1).max() < 5e-4


@pytest.mark.parametrize("k_p", [1.0, 1e-3])  # the DMP's stiffness, and Fig. 3's
def test_fig3_reproductions_from_20_random_starts(skill, demonstrations, k_p):
    rng = np.random.default_rng(0)
    lo, hi = demonstrations[:, 0].min(axis=0), demonstrations[:, 0].max(axis=0)
    starts = rng.uniform(lo, hi, size=(20, 3))
    r = skill.reproduce(starts, k_p=k_p)
    np.testing.assert_allclose(r.X[:, 0], starts)
    d, _ = closest_approach(r.X, paper.P_RCM)
    assert np.all(d < 1e-3), d
    assert np.all(np.linalg.norm(r.X[:, -1] - paper.default_goal(), axis=1) < 1e-3)


def test_the_same_seed_gives_the_same_skill(demonstrations, skill):
    from rcmskill.skill import learn_skill

    again = learn_skill(demonstrations, skill.dmp, goal=paper.default_goal(), seed=0)
    np.testing.assert_array_equal(again.omega, skill.omega)
