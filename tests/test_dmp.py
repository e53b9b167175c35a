"""The DMP of eq. (1): basis, batch rollout against a plain Euler loop, imitation, settings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rcmskill import demos
from rcmskill.core.dmp import DMP, DMPSettings, _flush_subnormals, integrate


def euler_loop(dmp: DMP, omega, goal, x0, scale):
    """Eq. (1) by explicit Euler, one rollout and one step at a time."""
    n_steps = dmp.n_steps
    X, V, A = (np.zeros((len(omega), n_steps, len(x0[0]))) for _ in range(3))
    for k in range(len(omega)):
        x, v = x0[k].copy(), np.zeros_like(x0[k])
        for t in range(n_steps):
            s = np.exp(-dmp.alpha_s * dmp.dt * t)
            psi = np.exp(-((s - dmp.centers) ** 2) / (2 * dmp.widths))
            h = psi * s / psi.sum()
            f = (omega[k] @ h) * scale[k]
            a = dmp.k_p * (goal[k] - x) - dmp.k_v * v + f
            X[k, t], V[k, t], A[k, t] = x, v, a
            x, v = x + dmp.dt * v, v + dmp.dt * a
    return X, V, A


def one_demo(cfg, seed: int, **changes) -> np.ndarray:
    """Demonstrations of the default demonstrator with ``changes``, shape (n_demos, 1000, 3)."""
    settings = dataclasses.replace(cfg.demos, **changes)
    return demos.synthesize(settings, rcm=cfg.rcm.original, goal=cfg.goal, seed=seed)


def test_phase_and_basis_follow_eq_1(make_dmp):
    dmp = make_dmp(20, 1000, alpha_s=0.01)
    assert dmp.phase[0] == 1.0
    np.testing.assert_allclose(dmp.phase, np.exp(-0.01 * np.arange(1000)))
    act = dmp.activations()
    np.testing.assert_allclose(act.sum(axis=1), 1.0)
    # each basis function peaks near its own centre, in order, and the centres span the movement
    peaks = np.argmax(act, axis=0)
    assert np.all(np.diff(peaks) > 0) and peaks[0] == 0 and peaks[-1] == 999
    np.testing.assert_allclose(dmp.basis, act * dmp.phase[:, None])
    np.testing.assert_allclose(dmp.basis_at(dmp.phase), dmp.basis)


def test_from_settings_and_settings_rebuild_the_same_dmp(cfg):
    dmp = DMP.from_settings(cfg.dmp, 1000)
    s = dmp.settings()
    assert s == {
        "n_basis": cfg.dmp.n_basis,
        "n_steps": 1000,
        "alpha_s": cfg.dmp.alpha_s,
        "k_p": cfg.dmp.k_p,
        "k_v": np.sqrt(2.0 * cfg.dmp.k_p),  # k_v null: sqrt(2 k_p)
        "dt": cfg.dmp.dt,
        "width": cfg.dmp.width,
        "scaling": cfg.dmp.scaling,
        "scale_floor": cfg.dmp.scale_floor,
    }
    again = DMP(**s)
    np.testing.assert_array_equal(again.basis, dmp.basis)
    np.testing.assert_array_equal(again._response, dmp._response)
    stiff = DMP.from_settings(dataclasses.replace(cfg.dmp, k_v=1.9), 100)
    assert stiff.k_v == 1.9


@pytest.mark.parametrize("scaling", ["none", "goal"])
def test_batch_rollout_equals_a_plain_euler_loop(make_dmp, scaling):
    rng = np.random.default_rng(0)
    dmp = make_dmp(15, 300, scaling=scaling)
    omega = rng.normal(size=(4, 3, 15))
    goal = rng.normal(size=(4, 3))
    x0 = rng.normal(size=(4, 3))
    r = dmp.rollout(omega, goal, x0)
    X, V, A = euler_loop(dmp, omega, goal, x0, dmp.scale(x0, goal))
    for ours, ref in ((r.X, X), (r.V, V), (r.A, A)):
        assert ours.shape == (4, 300, 3)
        np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-9)


def test_rollout_with_a_finer_step_equals_the_euler_loop_coordinate_by_coordinate(make_dmp):
    rng = np.random.default_rng(7)
    dmp = make_dmp(8, 200, dt=0.5)
    omega, goal, x0 = rng.normal(size=(3, 2, 8)), rng.normal(size=(3, 2)), rng.normal(size=2)
    r = dmp.rollout(omega, goal, x0)
    ref = euler_loop(dmp, omega, goal, np.tile(x0, (3, 1)), dmp.scale(x0, goal))
    for ours, expected in zip((r.X, r.V, r.A), ref, strict=True):
        np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-9)
        # laid out by axis: each coordinate is one contiguous (n_rollouts, n_steps) block
        assert all(ours[..., d].flags.c_contiguous for d in range(2))


def test_a_start_velocity_and_a_given_scale_enter_as_in_eq_1(make_dmp):
    rng = np.random.default_rng(8)
    dmp = make_dmp(6, 120, scaling="goal")
    omega, goal, x0 = rng.normal(size=(2, 3, 6)), rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    v0, a = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    r = dmp.rollout(omega, goal, x0, scale=a, v0=v0)
    F = dmp.forcing(omega, a)
    ref = integrate(x0, dmp.k_p * goal[:, None, :] + F, k_p=dmp.k_p, k_v=dmp.k_v, dt=1.0, v0=v0)
    for ours, expected in zip((r.X, r.V, r.A), (ref.X, ref.V, ref.A), strict=True):
        np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-9)


def test_subnormal_entries_are_flushed_to_zero_and_nothing_else(make_dmp):
    M = np.array([1e-310, -4e-320, 2.3e-308, 0.0, -1.0])
    np.testing.assert_array_equal(_flush_subnormals(M), [0.0, 0.0, 2.3e-308, 0.0, -1.0])
    dmp = make_dmp(30, 10000)  # the far basis functions underflow
    response = dmp._response
    assert not np.any((response != 0) & (np.abs(response) < np.finfo(float).tiny))
    assert np.count_nonzero(response == 0) > 0  # there was something to flush


def test_integrate_equals_euler_for_any_input():
    rng = np.random.default_rng(1)
    u = rng.normal(size=(2, 50, 2))
    x0, v0 = rng.normal(size=(2, 2)), rng.normal(size=(2, 2))
    r = integrate(x0, u, k_p=0.5, k_v=1.0, dt=0.7, v0=v0)
    x, v = x0.copy(), v0.copy()
    for t in range(50):
        a = u[:, t] - 0.5 * x - 1.0 * v
        np.testing.assert_allclose(r.X[:, t], x, atol=1e-12)
        np.testing.assert_allclose(r.V[:, t], v, atol=1e-12)
        np.testing.assert_allclose(r.A[:, t], a, atol=1e-12)
        x, v = x + 0.7 * v, v + 0.7 * a


def test_rollouts_converge_to_the_goal_and_moving_the_goal_moves_the_end(cfg):
    rng = np.random.default_rng(2)
    dmp = DMP.from_settings(cfg.dmp, 1000)
    omega = rng.normal(size=(5, 3, dmp.n_basis))
    goal = rng.normal(size=(5, 3))
    r = dmp.rollout(omega, goal, np.zeros(3))
    np.testing.assert_allclose(r.X[:, -1], goal, atol=1e-3)
    assert np.all(np.abs(r.V[:, -1]) < 1e-4)
    moved = dmp.rollout(omega, goal + [0.1, -0.2, 0.05], np.zeros(3))
    np.testing.assert_allclose(
        moved.X[:, -1] - r.X[:, -1], np.tile([0.1, -0.2, 0.05], (5, 1)), atol=1e-3
    )


def test_forcing_targets_reproduce_a_demonstration_exactly(cfg):
    X = one_demo(cfg, 3, n_demos=1)
    dmp = DMP.from_settings(cfg.dmp, X.shape[1])
    F = dmp.forcing_targets(X)
    v0 = X[:, 1] - X[:, 0]
    u = dmp.k_p * X[:, -1][:, None, :] + F
    r = integrate(X[:, 0], u, k_p=dmp.k_p, k_v=dmp.k_v, dt=dmp.dt, v0=v0)
    np.testing.assert_allclose(r.X, X, atol=1e-12)


@pytest.mark.parametrize("scaling", ["none", "goal"])
def test_omega_learned_from_one_demonstration_reproduces_it_within_1_mm(cfg, scaling):
    X = one_demo(cfg, 4)
    dmp = DMP.from_settings(dataclasses.replace(cfg.dmp, scaling=scaling), X.shape[1])
    for demo in X:
        omega = dmp.imitate(demo)
        r = dmp.rollout(omega, demo[-1], demo[0])
        assert np.linalg.norm(r.X[0] - demo, axis=-1).max() < 1e-3


def test_goal_scaling_generalises_a_shape_to_a_new_goal(cfg):
    dmp = DMP.from_settings(dataclasses.replace(cfg.dmp, scaling="goal"), 1000)
    X = one_demo(cfg, 5, n_demos=1, start_radius=0.0)[0]
    omega = dmp.imitate(X)
    far = dmp.rollout(omega, X[-1] + [0.0, 0.0, -0.05], X[0])
    # the movement stretches along z: start kept, end moved, shape scaled
    np.testing.assert_allclose(far.X[0, 0], X[0], atol=1e-12)
    assert abs(far.X[0, -1, 2] - (X[-1, 2] - 0.05)) < 1e-3


def test_goal_scale_floors_small_components(make_dmp):
    dmp = make_dmp(5, 50, scaling="goal", scale_floor=0.02)
    a = dmp.scale(np.zeros(3), np.array([0.1, -0.005, -0.3]))
    np.testing.assert_array_equal(a, [0.1, 0.02, -0.3])
    np.testing.assert_array_equal(make_dmp(5, 50).scale(np.zeros(3), np.ones(3)), np.ones(3))


@pytest.mark.parametrize(("width", "tol"), [(1.3, 1e-6), (2.0, 1e-4)])
def test_fit_forcing_recovers_weights_from_their_own_forcing_term(make_dmp, width, tol):
    # wider basis functions overlap more: the weights are less well determined (the ridge of
    # 1e-10 shows), the forcing term they make is reproduced all the same
    rng = np.random.default_rng(6)
    dmp = make_dmp(12, 400, width=width)
    omega = rng.normal(size=(2, 12))
    F = dmp.forcing(omega[None], np.ones((1, 2)))[0]
    fitted = dmp.fit_forcing(F, np.ones(2))
    np.testing.assert_allclose(fitted, omega, rtol=tol, atol=tol)
    np.testing.assert_allclose(dmp.forcing(fitted[None], np.ones((1, 2)))[0], F, atol=1e-7)


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"n_basis": 0}, "n_basis"),
        ({"n_steps": 2}, "n_steps"),
        ({"alpha_s": -1.0}, "alpha_s"),
        ({"dt": 3.0}, "unstable"),
        ({"scaling": "weird"}, "scaling"),
        ({"k_p": 0.0}, "k_p"),
        ({"k_v": -1.0}, "k_v"),
        ({"width": 0.0}, "width"),
        ({"scale_floor": 0.0}, "scale_floor"),
    ],
)
def test_bad_settings_are_refused_by_name(changes, name):
    s = {**dataclasses.asdict(DMPSettings()), "n_steps": 100, **changes}
    with pytest.raises(ValueError, match=name):
        DMP(**s)


def test_the_paper_dmp_needs_no_argument():
    """``DMP()`` is the paper's: its settings are DMPSettings' defaults, over 1000 samples."""
    dmp = DMP()
    assert dmp.n_steps == 1000
    assert {k: v for k, v in dmp.settings().items() if k != "n_steps"} == {
        **dataclasses.asdict(DMPSettings()),
        "k_v": np.sqrt(2.0),
        "scaling": "none",
    }
    other = DMP(n_basis=12, alpha_s=0.02)
    assert other.n_basis == 12 and other.alpha_s == 0.02 and other.k_p == DMPSettings.k_p


def test_rollout_and_imitation_check_shapes(make_dmp):
    dmp = make_dmp(10, 100)
    with pytest.raises(ValueError, match="omega"):
        dmp.rollout(np.zeros((3, 9)), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r"\(n, 100, dim\)"):
        dmp.imitate(np.zeros((99, 3)))
    with pytest.raises(ValueError, match="NaN"):
        dmp.imitate(np.full((100, 3), np.nan))
