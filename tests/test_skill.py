"""From the demonstrations to the skill: Figs. 4-5's data, and the skill's JSON form."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from rcmskill.core.dmp import DMP
from rcmskill.core.geometry import closest_approach
from rcmskill.core.skill import Skill, learn_skill


def test_gmm_fit_reports_em(cfg, skill):
    fit = skill.forcing
    assert fit.converged and 1 <= fit.n_iter < cfg.gmm.max_iter
    K = cfg.gmm.n_components
    assert fit.priors.shape == (K,) and fit.means.shape == (K, 4)  # features (t, F)
    assert fit.covariances.shape == (K, 4, 4)
    np.testing.assert_allclose(fit.priors.sum(), 1.0)
    # the time-based initialisation: the components tile the movement in time
    assert np.ptp(fit.means[:, 0]) > 0.7 * skill.dmp.n_steps


def test_gmr_forcing_regression_follows_the_demonstrations(skill, demonstrations):
    F = skill.dmp.forcing_targets(demonstrations, np.broadcast_to(skill.goal, (7, 3)))
    rms = np.sqrt(np.mean((skill.forcing_mean - F.mean(axis=0)) ** 2, axis=0))
    assert np.all(rms < 5e-3), rms  # metres of forcing term, per axis
    mean, exact = skill.forcing_gmr().predict(skill.time, covariance="exact")
    np.testing.assert_array_equal(mean, skill.forcing_mean)
    sd = np.sqrt(np.diagonal(exact, axis1=1, axis2=2))
    assert np.mean(np.abs(F - skill.forcing_mean) <= 2 * sd) > 0.9  # the 2-sigma band of Fig. 5
    sd_paper = np.sqrt(np.diagonal(skill.forcing_cov, axis1=1, axis2=2))
    assert np.all(sd_paper <= sd + 1e-12)  # eq. (10)'s sum of h_k^2 is the narrower band
    assert np.mean(sd_paper < 0.99 * sd) > 0.1  # and not the same band


def test_the_covariance_setting_chooses_the_band(cfg, skill, demonstrations):
    gmr = skill.forcing_gmr()
    np.testing.assert_array_equal(skill.forcing_cov, gmr.predict(skill.time, covariance="paper")[1])
    # a quarter of the samples, for a quick EM: only the band's reading is under test
    X = demonstrations[:, ::4]
    dmp = DMP(**{**skill.dmp.settings(), "n_steps": X.shape[1]})
    gmm = dataclasses.replace(cfg.gmm, covariance="exact")
    exact = learn_skill(X, dmp=dmp, settings=gmm, goal=skill.goal, seed=0)
    t = dmp.dt * np.arange(dmp.n_steps)
    mean, cov = exact.forcing_gmr().predict(t, covariance="exact")
    np.testing.assert_array_equal(exact.forcing_cov, cov)
    np.testing.assert_array_equal(exact.forcing_mean, mean)


def test_the_dmp_learned_from_the_gmr_passes_the_rcm_and_ends_at_the_goal(cfg, skill):
    r = skill.rollout(skill.start)
    d, _ = closest_approach(r.X[0], cfg.rcm.original)
    assert d < 1e-3
    assert np.linalg.norm(r.X[0, -1] - cfg.goal) < 1e-3
    # the skill's start is where eq. (1) rests at t = 0: no jump (from elsewhere, mm a sample)
    np.testing.assert_allclose(r.X[0, 0], skill.start)
    assert np.linalg.norm(np.diff(r.X[0, :50], axis=0), axis=1).max() < 5e-4


def test_the_start_blend_joins_the_gmr_mean(cfg, skill, demonstrations):
    np.testing.assert_allclose(skill.start, demonstrations[:, 0].mean(axis=0))
    F = skill.dmp.forcing(skill.omega[None], np.ones((1, 3)))[0]
    # at t = 0 the forcing term holds eq. (1) at rest on the start, F_0 = K_p (X_0 - g) ...
    np.testing.assert_allclose(F[0], skill.dmp.k_p * (skill.start - skill.goal), atol=2e-4)
    # ... and after the blend it is the GMR mean (the least-squares fit of 30 basis functions)
    after = slice(2 * cfg.gmm.start_blend, None)
    assert np.abs(F[after] - skill.forcing_mean[after]).max() < 2e-3


def test_the_same_seed_gives_the_same_skill(cfg, demonstrations, skill):
    # k-means initialisation, which draws from the seed (time bins do not); a quarter of the
    # samples for a quick EM: only the seeding is under test
    X = demonstrations[:, ::4]
    dmp = DMP(**{**skill.dmp.settings(), "n_steps": X.shape[1]})
    gmm = dataclasses.replace(cfg.gmm, init="kmeans")
    a, b = (learn_skill(X, dmp=dmp, settings=gmm, goal=skill.goal, seed=0) for _ in range(2))
    np.testing.assert_array_equal(a.omega, b.omega)
    np.testing.assert_array_equal(a.forcing.means, b.forcing.means)
    c = learn_skill(X, dmp=dmp, settings=gmm, goal=skill.goal, seed=np.random.default_rng(1))
    assert not np.array_equal(c.forcing.means, a.forcing.means)


def test_a_skill_round_trips_through_json_exactly(skill):
    text = json.dumps(skill.to_dict())
    back = Skill.from_dict(json.loads(text))
    x0 = skill.start + [0.01, -0.02, 0.005]
    for a, b in (
        (skill.rollout(skill.start), back.rollout(back.start)),
        (skill.rollout(x0, skill.goal + 0.01), back.rollout(x0, back.goal + 0.01)),
    ):
        for u, v in zip((a.X, a.V, a.A), (b.X, b.V, b.A), strict=True):
            np.testing.assert_array_equal(u, v)
    for name in ("goal", "start", "omega", "forcing_mean", "forcing_cov"):
        np.testing.assert_array_equal(getattr(back, name), getattr(skill, name))
    for name in ("priors", "means", "covariances", "n_iter", "converged", "log_likelihood"):
        np.testing.assert_array_equal(getattr(back.forcing, name), getattr(skill.forcing, name))
    assert back.dmp.settings() == skill.dmp.settings()
    t = skill.time
    np.testing.assert_array_equal(
        back.forcing_gmr().predict(t, covariance="exact")[1],
        skill.forcing_gmr().predict(t, covariance="exact")[1],
    )


@pytest.mark.slow
def test_a_loaded_skill_runs_without_scikit_learn_or_scipy(skill, tmp_path):
    path = tmp_path / "skill.json"
    path.write_text(json.dumps(skill.to_dict()))
    code = (
        "import json, sys\n"
        "from rcmskill.core.skill import Skill\n"
        f"s = Skill.from_dict(json.loads(open({str(path)!r}).read()))\n"
        "X = s.rollout(s.start).X\n"
        "s.forcing_gmr().predict(s.time, covariance='paper')\n"
        "assert not {'sklearn', 'scipy'} & set(sys.modules), sorted(sys.modules)\n"
        "print(json.dumps(X[0, -1].tolist()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == skill.rollout(skill.start).X[0, -1].tolist()


def test_learn_skill_checks_the_demonstrations_shape(cfg, skill, demonstrations):
    with pytest.raises(ValueError, match=r"\(n_demos, 1000, dim\)"):
        learn_skill(demonstrations[:, :999], dmp=skill.dmp, settings=cfg.gmm)
